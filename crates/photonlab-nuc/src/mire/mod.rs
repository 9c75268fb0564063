//! MIRE, the midway infrared equalisation (thesis Part II §4.3).
//!
//! For each column j (or row, see [`Axis`]) let `S_j` be its sorted values, the empirical
//! quantile function `H_j⁻¹` (no binning: float and 16-bit data keep their full precision).
//! The local midway target of column j at scale s is
//!
//! ```text
//! T_j = Σ_{|k| ≤ n} g_s(k) S_{j+k},   g_s(k) ∝ exp(−k² / 2s²),  Σ g_s = 1,  n = ⌊4s⌋     (§4.3, step 2)
//! ```
//!
//! with columns beyond the image mirrored (half-sample symmetric: …, c1, c0 | c0, c1, …).
//! The pixel of rank r in column j gets `T_j[r]` (§4.3, step 3); tied pixels get the mean of
//! the targets of their tied ranks, so the result does not depend on pixel order. The scale is
//! `s* = argmin_s TV-line(MIRE_s)` over `s ∈ {0, s_step, …, s_max}` (§4.3, "Automatically
//! fitting the perfect parameter"); `s = 0` is the identity, so a clean image is left as is.
//! Two safeguards keep the identity although another scale has less TV-line (variants of
//! the thesis' rule, named as such): the decrease must exceed [`MireConfig::margin`], and
//! the column pattern must repeat along the columns ([`MireConfig::coherence`], the
//! [`line_coherence`](crate::metrics::line_coherence) test), since equalising the columns of
//! a vertical object (a pole, a rocket, a wall of vertical bricks) also lowers TV-line.
//!
//! Implementation: the lines are sorted once (the sort does not depend on s; a stable radix
//! sort on the `total_cmp` order, on keys shortened to the line's own range, so a column of
//! 16-bit counts takes two small passes) into a matrix of quantile functions, one contiguous
//! row per line, and a line-major table of ranks (`u16` for lines up to 65536 samples; tied
//! pixels point to the first rank of their group, which receives the group's mean). Each
//! target is a weighted sum of whole neighbouring rows, in register blocks of ranks (AVX2
//! where the CPU has it, without FMA: the same bits as the portable path). The scan over the
//! 17 scales renders nothing: line by line, the targets of 16 scales are computed together
//! (the pair sums `S_{l+k} + S_{l−k}` are shared by all the kernels, and one rank's targets
//! at every scale fill one cache line), so that each pixel's values at all the scales are
//! one gather, and TV(MIRE_s) is summed for all of them at once, in exactly the order of
//! [`tv_line_plane`] on the rendered image (so the values are equal, not just close); only
//! MIRE_{s*} is rendered. [`MireContext`] keeps every buffer across frames for video.

use crate::axis::{Axis, Lines};
use crate::error::{NucError, Result};
use crate::input::check_input;
use crate::simd::SimdLevel;
use photonlab_core::Image;
use rayon::prelude::*;

/// The largest fixed or scanned scale accepted (the kernel spans ⌊4s⌋ lines each side).
pub const MAX_SCALE: f64 = 1024.0;
/// The largest number of scales a scan may try.
pub const MAX_SCALES: usize = 1000;

/// How MIRE's scale s (the standard deviation of the Gaussian weights, in lines) is chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scale {
    /// Scan `s = 0, s_step, 2 s_step, … ≤ s_max` and keep the one of least TV-line.
    Auto {
        /// Largest scale tried (thesis default 8).
        s_max: f64,
        /// Step of the scan (thesis default 0.5).
        s_step: f64,
    },
    /// Use this scale.
    Fixed(f64),
}

/// The largest scale of the default scan, in lines (the thesis' 8).
pub const DEFAULT_S_MAX: f64 = 8.0;
/// The step of the default scan, in lines (the thesis' 0.5).
pub const DEFAULT_S_STEP: f64 = 0.5;

impl Default for Scale {
    fn default() -> Self {
        Scale::Auto {
            s_max: DEFAULT_S_MAX,
            s_step: DEFAULT_S_STEP,
        }
    }
}

impl Scale {
    /// The scales this choice tries, in increasing order (validated).
    ///
    /// ```
    /// use photonlab_nuc::Scale;
    /// assert_eq!(Scale::Auto { s_max: 1.0, s_step: 0.5 }.scales()?, vec![0.0, 0.5, 1.0]);
    /// assert_eq!(Scale::Fixed(2.5).scales()?, vec![2.5]);
    /// assert!(Scale::Fixed(-1.0).scales().is_err());
    /// # Ok::<(), photonlab_nuc::NucError>(())
    /// ```
    pub fn scales(&self) -> Result<Vec<f64>> {
        match *self {
            Scale::Fixed(s) => {
                if !(s.is_finite() && (0.0..=MAX_SCALE).contains(&s)) {
                    return Err(NucError::param(
                        "s",
                        format!("{s}: use a scale in 0..={MAX_SCALE} lines"),
                    ));
                }
                Ok(vec![s])
            }
            Scale::Auto { s_max, s_step } => {
                if !(s_max.is_finite() && (0.0..=MAX_SCALE).contains(&s_max)) {
                    return Err(NucError::param(
                        "s_max",
                        format!("{s_max}: use a value in 0..={MAX_SCALE}"),
                    ));
                }
                if !(s_step.is_finite() && s_step > 0.0) {
                    return Err(NucError::param(
                        "s_step",
                        format!("{s_step}: use a positive step"),
                    ));
                }
                // Counted in f64 first: `as usize` saturates, and the `+ 1` then wrapped to an
                // empty scan for a tiny step (`--s-step 1e-300` read "no scale to try").
                let steps = (s_max / s_step + 1e-9).floor();
                if steps + 1.0 > MAX_SCALES as f64 {
                    return Err(NucError::param(
                        "s_step",
                        format!(
                            "{s_step:?}: {:.3e} scales from 0 to {s_max}, at most {MAX_SCALES}: \
                             use a step of at least {:.3e}",
                            steps + 1.0,
                            s_max / (MAX_SCALES - 1) as f64
                        ),
                    ));
                }
                let count = steps as usize + 1;
                Ok((0..count).map(|i| i as f64 * s_step).collect())
            }
        }
    }
}

/// The default relative TV-line decrease the automatic scan needs to leave the identity:
/// above the fraction of a percent by which a clean textured image's TV-line dips at a small
/// scale, well below the decrease of the weakest simulated non-uniformity and of the real
/// frames (`experiments/src/bin/nuc_decrease.rs`).
pub const DEFAULT_MARGIN: f64 = 0.005;

/// The identity scale of a scan (`s < 1/4`, a one-tap kernel), if it has one: what the
/// identity rules fall back to.
fn identity_scale(tv_by_s: &[(f64, f64)]) -> Option<f64> {
    tv_by_s
        .iter()
        .map(|&(s, _)| s)
        .find(|&s| gaussian_weights(s).len() == 1)
}

/// The coherence rule of [`MireConfig::coherence`]: the identity scale of the scan when
/// there is one and the input's line coherence, measured, is below `coherence`.
pub(crate) fn coherence_keeps_identity(
    tv_by_s: &[(f64, f64)],
    line_coherence: Option<f64>,
    coherence: f64,
) -> Option<f64> {
    let s0 = identity_scale(tv_by_s)?;
    line_coherence.is_some_and(|c| c < coherence).then_some(s0)
}

/// The margin rule of [`MireConfig::margin`]: the identity scale of the scan when there is
/// one and the least TV-line `tv_star` is not below `(1 − margin)` times the input's.
pub(crate) fn margin_keeps_identity(
    tv_by_s: &[(f64, f64)],
    tv_star: f64,
    tv_before: f64,
    margin: f64,
) -> Option<f64> {
    let s0 = identity_scale(tv_by_s)?;
    (tv_star >= (1.0 - margin) * tv_before).then_some(s0)
}

/// MIRE's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MireConfig {
    /// Which lines carry their own transfer function.
    pub axis: Axis,
    /// The scale, fixed or automatic.
    pub scale: Scale,
    /// The relative TV-line decrease `1 − TV(MIRE_{s*}) / TV(input)` below which the
    /// automatic scan keeps the identity (s = 0): the safety check of §4.3 (Fig. A.3) made
    /// robust to textures whose TV-line dips by a fraction of a percent at a small scale.
    /// 0 is the thesis' literal argmin. A fixed scale is always applied.
    pub margin: f64,
    /// The least [`line_coherence`](crate::metrics::line_coherence) the automatic scan
    /// needs to leave the identity, in [0, 1): a variant of §4.3's rule, so that vertical
    /// objects, whose columns lower TV-line when equalised but do not differ along their
    /// whole length, are not taken for stripes (a rocket or a wall of bricks would be
    /// flattened). 0 turns the test off (the thesis' rule, with the margin). A fixed scale is
    /// always applied.
    pub coherence: f64,
}

impl Default for MireConfig {
    fn default() -> Self {
        MireConfig {
            axis: Axis::default(),
            scale: Scale::default(),
            margin: DEFAULT_MARGIN,
            coherence: crate::metrics::DEFAULT_COHERENCE,
        }
    }
}

/// The corrected image and the scale scan (serialised with these field names).
#[derive(Clone, Debug, serde::Serialize)]
pub struct MireResult {
    /// The corrected image, in the input's range.
    #[serde(skip)]
    pub image: Image,
    /// The chosen scale s*.
    pub s_star: f64,
    /// TV-line of the input.
    pub tv_before: f64,
    /// TV-line of the output.
    pub tv_after: f64,
    /// `[s, TV-line(MIRE_s)]` for every scale tried.
    pub tv_by_s: Vec<(f64, f64)>,
    /// The input's [`line_coherence`](crate::metrics::line_coherence) (`None`: not
    /// measured: the test is off, or the image is too small).
    pub line_coherence: Option<f64>,
    /// The correction axis.
    pub axis: Axis,
    /// Image width in pixels.
    pub width: usize,
    /// Image height in pixels.
    pub height: usize,
}

/// The half Gaussian kernel `[g(0), g(1), …, g(n)]`, `n = ⌊4s⌋`, normalised so that
/// `g(0) + 2 Σ_{k≥1} g(k) = 1` (a constant image stays constant). `s = 0` gives `[1]`.
///
/// ```
/// use photonlab_nuc::mire::gaussian_weights;
/// assert_eq!(gaussian_weights(0.0), vec![1.0]);
/// let g = gaussian_weights(1.5); // n = ⌊4 · 1.5⌋ = 6
/// assert_eq!(g.len(), 7);
/// let total = g[0] + 2.0 * g[1..].iter().sum::<f32>();
/// assert!((total - 1.0).abs() < 1e-6);
/// assert!(g.windows(2).all(|w| w[0] > w[1])); // decreasing away from the centre
/// ```
pub fn gaussian_weights(s: f64) -> Vec<f32> {
    // §4.3 step 2: g_s(k) = exp(−k²/2s²)/(s√(2π)), truncated at n = ⌊4s⌋ and renormalised.
    let n = (4.0 * s).floor() as usize;
    if n == 0 {
        return vec![1.0];
    }
    let raw: Vec<f64> = (0..=n)
        .map(|k| (-((k * k) as f64) / (2.0 * s * s)).exp())
        .collect();
    let total = raw[0] + 2.0 * raw[1..].iter().sum::<f64>();
    raw.into_iter().map(|g| (g / total) as f32).collect()
}

/// The half-sample symmetric mirror of line index `i` into `0..n`: …, 1, 0 | 0, 1, … | n−1, n−2, …
pub(crate) fn mirror(i: isize, n: usize) -> usize {
    if (0..n as isize).contains(&i) {
        return i as usize;
    }
    let period = 2 * n as isize;
    let m = i.rem_euclid(period) as usize;
    if m < n {
        m
    } else {
        2 * n - 1 - m
    }
}

mod avx2;
mod choice;
mod context;
mod kernels;
mod ranks;
mod scan;
#[cfg(test)]
mod tests;
mod tracked;
mod tv;

pub use choice::ScaleChoice;
pub use context::MireContext;
pub(crate) use context::MireScan;
pub(crate) use scan::{Lanes, ScanScratch, SortedLines, GROUP};
pub(crate) use tracked::IdentityRule;
pub use tv::{tv_line, tv_line_plane};
#[allow(unused_imports)]
use {avx2::*, context::*, kernels::*, ranks::*, scan::*, tv::*};

/// MIRE: corrects the stripes of `image` (each plane separately, one common scale).
///
/// The scan computes TV(MIRE_s) straight from the targets and the ranks and renders only
/// MIRE_{s*}. Fails on non-finite samples and on images with fewer than two lines along the
/// axis.
///
/// ```
/// use photonlab_core::Image;
/// use photonlab_nuc::{mire, tv_line, Axis, MireConfig};
/// // A smooth ramp with a fixed offset on every third column: vertical stripes.
/// let (w, h) = (48, 32);
/// let data: Vec<f32> = (0..w * h)
///     .map(|i| (i / w) as f32 * 2.0 + (i % w) as f32 + if i % w % 3 == 0 { 12.0 } else { 0.0 })
///     .collect();
/// let frame = Image::grey(w, h, data).unwrap();
/// let r = mire(&frame, &MireConfig::default()).unwrap();
/// assert!(r.s_star > 0.0); // the scan left the identity
/// assert!(tv_line(&r.image, Axis::Columns) < tv_line(&frame, Axis::Columns));
/// ```
pub fn mire(image: &Image, config: &MireConfig) -> Result<MireResult> {
    MireContext::new().mire(image, config)
}

/// MIRE at one given scale, without the TV-line figures: the fast path of video NUC, where
/// the scale is frozen and nothing else is reported.
///
/// ```
/// use photonlab_core::Image;
/// use photonlab_nuc::{mire_at, Axis};
/// // A smooth ramp with a fixed offset on every third column: vertical stripes.
/// let (w, h) = (48, 32);
/// let data: Vec<f32> = (0..w * h)
///     .map(|i| (i / w) as f32 * 2.0 + (i % w) as f32 + if i % w % 3 == 0 { 12.0 } else { 0.0 })
///     .collect();
/// let frame = Image::grey(w, h, data).unwrap();
/// // s = 0 is the identity (thesis §4.3): a frame is returned unchanged.
/// assert_eq!(mire_at(&frame, Axis::Columns, 0.0).unwrap(), frame);
/// let corrected = mire_at(&frame, Axis::Columns, 2.0).unwrap();
/// assert_eq!(corrected.width(), 48);
/// ```
pub fn mire_at(image: &Image, axis: Axis, s: f64) -> Result<Image> {
    MireContext::new().mire_at(image, axis, s)
}

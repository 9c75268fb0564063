//! ADMIRE, the adaptive and denoising midway equalisation (thesis Part II §5), with the
//! adaptive rule of issue 17.
//!
//! 1. Locally adaptive MIRE (§5.1). The thesis keeps, for every sliding 8x8 patch, the scale
//!    s of least patch TV-line among the MIRE_s of the scan and averages the overlapping
//!    patches ([`AdmireConfig::thesis`]). Measured over 486 simulated cases (9 scenes, 6 NU
//!    families, 3 strengths, σ 0/2/6; `examples/nuc_experiments.rs adaptive`) that rule is
//!    9% *worse* than one global scale on average and up to 3x worse on textured scenes,
//!    and it alters clean images: an 8x8 patch holds 56 column differences, too few for its
//!    TV-line to tell stripes from content, so textured patches choose scales by chance and
//!    content-rich ones large scales that flatten them. The issue-6 safeguards (scales
//!    s ≤ s*, the identity unless a patch gains 5%; [`AdmireConfig::issue6`]) fix clean
//!    images and gain 2.1% on average, but lose up to 14% on textured cases (132 of 486
//!    cases above +2%): on texture the 5% margin keeps the identity, leaving the stripes.
//!
//!    The default rule, **column-strip ADMIRE** (a variant of the thesis, named as such):
//!    the non-uniformity is one transfer function per column, so the patches are strips
//!    [`DEFAULT_PATCH`] lines wide and as long as the lines ([`AdmireConfig::patch_along`]),
//!    every position; a strip keeps the global s* unless a scale s ≤ s* lowers its TV-line
//!    by [`DEFAULT_MARGIN`] ([`Anchor::Global`]); each line averages the scales of the
//!    strips that cover it. Over the 2592 cases of the benchmark (docs/nuc_benchmark.md) it
//!    is 0.6% better than MIRE on average and at most 1.56% worse on any case, where the
//!    thesis rule is 13.9% worse on average (up to 4.6x) and the issue-6 rule 3.0% better
//!    on average but up to 14.5% worse. Every output line is a convex combination of the
//!    MIRE_s of that line, each a non-decreasing map of the input line, so the output is a
//!    non-decreasing, tie-keeping map of every input line: no seam can appear along a line;
//!    across the lines, away from the first and last 31, the weights move by at most 1/32
//!    from one line to the next (each strip position enters or leaves one at a time); and a
//!    clean image (s* = 0) is returned unchanged.
//! 2. Anisotropic DCT denoising (§5.2) after the correction, which whitens the noise:
//!    `T = 3σ` on all coefficients except those that vary only across the stripes, which get
//!    `γ T` ([`DEFAULT_GAMMA`], chosen on simulated non-uniformity, see the crate's
//!    `examples/nuc_experiments.rs gamma`). σ is given or estimated on the corrected image
//!    by [`estimate_sigma`] (the texture- and stripe-robust estimator of [`crate::noise`]).

use crate::axis::Axis;
use crate::dct::{dct_denoise, estimate_sigma, DctConfig, DEFAULT_THRESHOLD_FACTOR};
use crate::error::{NucError, Result};
use crate::input::check_input;
use crate::mire::{tv_line, MireConfig, MireContext, MireScan, Scale};
use photonlab_core::Image;
use rayon::prelude::*;

/// The default relative TV-line decrease a patch needs before it leaves its anchor (the
/// global s*, [`Anchor::Global`]).
///
/// Chosen on the whole benchmark grid (2592 cases, `examples/nuc_experiments.rs adaptive
/// --grid`; RMSE^CI of the adaptive step / MIRE's, mean, worst, cases above +2%), 32-line
/// strips, s ≤ s*: margin 0.005 → 0.9857, 1.0311, 4 cases; 0.01 → 0.9891, 1.0210, 2;
/// **0.02 → 0.9940, 1.0156, 0**. Wider strips are not safer (64 lines, 0.02: 0.9973, 1.0211,
/// 1); 32x32 squares at 0.02: 0.9857, 1.0389, 2. Issue 6 used 0.05 with the identity as
/// anchor and 8x8 patches ([`AdmireConfig::issue6`]).
pub const DEFAULT_MARGIN: f64 = 0.02;

/// The default width of the adaptive step's strips, in lines (columns for
/// [`Axis::Columns`]); along the lines they span the whole image ([`DEFAULT_PATCH_ALONG`]).
/// From the adaptive study (486 cases, no margin): 24 / 32 / 48 lines → mean 0.9795 /
/// 0.9812 / 0.9834 of MIRE's RMSE^CI, worst 1.042 / 1.027 / 1.026; 8x8 squares anchored at
/// s* (5% margin): 0.9710, worst 1.059.
pub const DEFAULT_PATCH: usize = 32;

/// The default patch extent along the lines: the whole line (strips).
pub const DEFAULT_PATCH_ALONG: usize = usize::MAX;

/// The default cap on a patch's scale, as a multiple of the global MIRE scale s*.
///
/// The non-uniformity is a per-column transfer function, the same over the whole column, so
/// the global scan measures how far the columns must be mixed; a patch that prefers a larger
/// scale does so because of its content (equalising the histograms of columns that differ
/// by nature flattens it), not because of stripes. With the cap, a clean image (s* = 0) is
/// left unchanged by the adaptive step. Without it, 32-line strips lose 1.3% to MIRE on
/// average and up to 2.3x on brick (adaptive study, 486 cases); with it they gain 1.9%.
pub const DEFAULT_CAP_FACTOR: f64 = 1.0;

/// The stripe-threshold multiplier γ (`T_j = γ T`), from the γ sweep on simulated NU at
/// σ = 6 (mean RMSE^CI over camera/moon/brick/astronaut 512², strengths 0.5/1/2, seeds 1/2):
/// γ = 1 / 2 / 2.5 / 3 / 3.5 / 4 / 6 → 7.626 / 7.459 / 7.423 / 7.413 / 7.426 / 7.458 / 7.695.
/// γ > 1 pays because stripe residues concentrate in the coefficients that vary only across
/// the stripes; the textured brick prefers smaller γ (best 1.5), the smooth moon larger (4).
pub const DEFAULT_GAMMA: f32 = 3.0;

/// The scale a patch of the adaptive step falls back to when no scale is clearly better.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Anchor {
    /// The identity s = 0 (when the scan has it): a patch is corrected only if that lowers
    /// its TV-line by the margin (issue 6).
    Identity,
    /// The global MIRE scale s*: a patch departs from MIRE only if another scale lowers its
    /// TV-line by the margin relative to s* (the default).
    #[default]
    Global,
}

/// ADMIRE's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdmireConfig {
    /// Which lines carry their own transfer function.
    pub axis: Axis,
    /// The scales of the scan (a fixed scale makes the adaptive step plain MIRE).
    pub scale: Scale,
    /// Patch side of the adaptive step across the lines ([`DEFAULT_PATCH`]), and along them
    /// unless [`AdmireConfig::patch_along`] says otherwise.
    pub patch: usize,
    /// Patch extent along the lines (down the columns for [`Axis::Columns`]), clamped to the
    /// image; `None`: square patches of side [`AdmireConfig::patch`], as the thesis.
    /// `Some(usize::MAX)` (the default): strips as long as the lines.
    pub patch_along: Option<usize>,
    /// The scale a patch keeps unless another lowers its TV-line by [`AdmireConfig::margin`].
    pub anchor: Anchor,
    /// Step between patch positions of the adaptive step (1 = every position).
    pub stride: usize,
    /// The relative TV-line decrease a patch must show over its anchor's before it takes
    /// another scale: `TV(MIRE_s) < (1 − margin) TV(MIRE_anchor)` on the patch (see
    /// [`DEFAULT_MARGIN`]).
    pub margin: f64,
    /// The global scan's margin, as [`crate::MireConfig::margin`].
    pub scan_margin: f64,
    /// The global scan's least line coherence, as [`crate::MireConfig::coherence`] (0: off).
    pub scan_coherence: f64,
    /// Patches choose among the scales `s ≤ cap_factor · s*` of the global scan
    /// (see [`DEFAULT_CAP_FACTOR`]; `f64::INFINITY`: every scale, the thesis' literal rule).
    pub cap_factor: f64,
    /// Whether to run the denoising step.
    pub denoise: bool,
    /// Noise standard deviation (`None`: estimated after the correction).
    pub sigma: Option<f64>,
    /// Stripe-threshold multiplier γ of the denoiser.
    pub gamma: f32,
    /// Patch side of the denoiser (8 or 16).
    pub dct_patch: usize,
}

impl Default for AdmireConfig {
    fn default() -> Self {
        AdmireConfig {
            axis: Axis::Columns,
            scale: Scale::default(),
            patch: DEFAULT_PATCH,
            patch_along: Some(DEFAULT_PATCH_ALONG),
            anchor: Anchor::Global,
            stride: 1,
            margin: DEFAULT_MARGIN,
            cap_factor: DEFAULT_CAP_FACTOR,
            scan_margin: crate::mire::DEFAULT_MARGIN,
            scan_coherence: crate::metrics::DEFAULT_COHERENCE,
            denoise: true,
            sigma: None,
            gamma: DEFAULT_GAMMA,
            dct_patch: 8,
        }
    }
}

impl AdmireConfig {
    /// The thesis' literal adaptive rule (§5.1) with the other fields of `self`: 8x8 patches,
    /// every scale of the scan, the least patch TV-line wins, no margin on the patches nor on
    /// the global scan, no coherence test. It alters clean images (content-driven patches choose large scales)
    /// and loses to MIRE on textured scenes (`examples/nuc_experiments.rs adaptive`).
    ///
    /// ```
    /// use photonlab_nuc::{AdmireConfig, Anchor};
    /// let c = AdmireConfig::default().thesis();
    /// assert_eq!((c.patch, c.patch_along, c.anchor), (8, None, Anchor::Identity));
    /// assert_eq!((c.margin, c.scan_margin, c.scan_coherence), (0.0, 0.0, 0.0));
    /// assert!(c.cap_factor.is_infinite()); // every scale of the scan
    /// ```
    pub fn thesis(self) -> Self {
        AdmireConfig {
            patch: 8,
            patch_along: None,
            anchor: Anchor::Identity,
            margin: 0.0,
            scan_margin: 0.0,
            scan_coherence: 0.0,
            cap_factor: f64::INFINITY,
            ..self
        }
    }

    /// The issue-6 rule with the other fields of `self`: 8x8 patches, scales up to s*, the
    /// identity unless a scale lowers the patch TV-line by 5%. It leaves stripes in textured
    /// patches, where the TV-line of 8x8 patches does not tell the scales apart.
    ///
    /// ```
    /// use photonlab_nuc::{AdmireConfig, Anchor};
    /// let c = AdmireConfig::default().issue6();
    /// assert_eq!((c.patch, c.patch_along, c.anchor), (8, None, Anchor::Identity));
    /// assert_eq!((c.margin, c.cap_factor), (0.05, 1.0)); // 5% gain needed, scales up to s*
    /// ```
    pub fn issue6(self) -> Self {
        AdmireConfig {
            patch: 8,
            patch_along: None,
            anchor: Anchor::Identity,
            margin: 0.05,
            scan_margin: crate::mire::DEFAULT_MARGIN,
            cap_factor: 1.0,
            ..self
        }
    }

    /// The patch the adaptive step (§5.1) actually slides over a `width` x `height` frame,
    /// `(across, along)` the lines: [`AdmireConfig::patch`] across and
    /// [`AdmireConfig::patch_along`] (or the patch side) along, each clamped to the frame.
    ///
    /// ```
    /// use photonlab_nuc::{AdmireConfig, Axis};
    /// // Column strips: 32 columns wide, as long as the columns of a 640x480 frame.
    /// assert_eq!(AdmireConfig::default().patch_extent(640, 480), (32, 480));
    /// // The thesis' 8x8 patches, along rows of a 4-pixel-high frame: clamped to 4 across.
    /// let rows = AdmireConfig { axis: Axis::Rows, ..AdmireConfig::default().thesis() };
    /// assert_eq!(rows.patch_extent(100, 4), (4, 8));
    /// ```
    pub fn patch_extent(&self, width: usize, height: usize) -> (usize, usize) {
        let (across_len, along_len) = match self.axis {
            Axis::Columns => (width, height),
            Axis::Rows => (height, width),
        };
        (
            self.patch.min(across_len),
            self.patch_along.unwrap_or(self.patch).min(along_len),
        )
    }
}

/// The corrected image, the scan and the patch choices (serialised with these field names).
#[derive(Clone, Debug, serde::Serialize)]
pub struct AdmireResult {
    /// The corrected (and denoised) image.
    #[serde(skip)]
    pub image: Image,
    /// The global MIRE scale s* of the same scan.
    pub s_star: f64,
    /// TV-line of the input.
    pub tv_before: f64,
    /// TV-line of the output.
    pub tv_after: f64,
    /// `[s, TV-line(MIRE_s)]` for every scale tried.
    pub tv_by_s: Vec<(f64, f64)>,
    /// The input's line coherence, as [`crate::MireResult::line_coherence`].
    pub line_coherence: Option<f64>,
    /// The correction axis.
    pub axis: Axis,
    /// Image width in pixels.
    pub width: usize,
    /// Image height in pixels.
    pub height: usize,
    /// The noise σ used by the denoiser (given or estimated), `None` without denoising.
    pub sigma: Option<f64>,
    /// Whether σ was estimated from the image.
    pub sigma_estimated: bool,
    /// `[s, number of patches that chose s]` for every scale tried.
    pub s_histogram: Vec<(f64, usize)>,
}

/// Patch start positions along a side of `len` pixels: `0, stride, …` plus the last one.
fn positions(len: usize, patch: usize, stride: usize) -> Vec<usize> {
    let last = len - patch;
    let mut p: Vec<usize> = (0..=last).step_by(stride).collect();
    if p.last() != Some(&last) {
        p.push(last);
    }
    p
}

/// Box sums of size `bh x bw` of a `dh x dw` map, at every position (f64 running sums), into
/// `out` (`(dh − bh + 1) x (dw − bw + 1)`), with `horiz` as scratch (reused across scales).
fn box_sums(
    d: &[f32],
    dw: usize,
    dh: usize,
    bw: usize,
    bh: usize,
    horiz: &mut Vec<f64>,
    out: &mut Vec<f64>,
) {
    let ow = dw - bw + 1;
    horiz.resize(dh * ow, 0.0);
    horiz
        .par_chunks_mut(ow)
        .zip(d.par_chunks(dw))
        .for_each(|(hrow, row)| {
            let mut s: f64 = row[..bw].iter().map(|&v| f64::from(v)).sum();
            hrow[0] = s;
            for x in 1..ow {
                s += f64::from(row[x + bw - 1]) - f64::from(row[x - 1]);
                hrow[x] = s;
            }
        });
    let oh = dh - bh + 1;
    out.clear();
    out.resize(ow * oh, 0.0);
    for y in 0..bh {
        for x in 0..ow {
            out[x] += horiz[y * ow + x];
        }
    }
    for y in 1..oh {
        let (prev, cur) = out.split_at_mut(y * ow);
        let prev = &prev[(y - 1) * ow..];
        let (add, sub) = (
            &horiz[(y + bh - 1) * ow..(y + bh) * ow],
            &horiz[(y - 1) * ow..y * ow],
        );
        for x in 0..ow {
            cur[x] = prev[x] + add[x] - sub[x];
        }
    }
}

/// ADMIRE: locally adaptive MIRE followed by anisotropic DCT denoising.
///
/// ```
/// use photonlab_core::Image;
/// use photonlab_nuc::{admire, AdmireConfig};
/// // A smooth ramp with a fixed offset on every third column: vertical stripes.
/// let (w, h) = (48, 32);
/// let data: Vec<f32> = (0..w * h)
///     .map(|i| (i / w) as f32 * 2.0 + (i % w) as f32 + if i % w % 3 == 0 { 12.0 } else { 0.0 })
///     .collect();
/// let frame = Image::grey(w, h, data).unwrap();
/// let r = admire(&frame, &AdmireConfig::default()).unwrap();
/// assert_eq!((r.image.width(), r.image.height()), (48, 32));
/// assert!(r.tv_after < r.tv_before);
/// ```
pub fn admire(image: &Image, config: &AdmireConfig) -> Result<AdmireResult> {
    // Hundreds of parallel loops follow: start them from a rayon worker (core::parallel).
    photonlab_core::parallel::on_worker(|| admire_on_worker(image, config))
}

fn admire_on_worker(image: &Image, config: &AdmireConfig) -> Result<AdmireResult> {
    check_input(image, config.axis)?;
    if config.patch < 2 {
        return Err(NucError::param(
            "patch",
            format!("{}: use a patch side >= 2", config.patch),
        ));
    }
    crate::mire::IdentityRule {
        margin: config.scan_margin,
        coherence: config.scan_coherence,
    }
    .validate_as("scan_margin", "scan_coherence")?;
    if !(config.margin.is_finite() && (0.0..1.0).contains(&config.margin)) {
        return Err(NucError::param(
            "margin",
            format!("{}: use a relative decrease in 0..1", config.margin),
        ));
    }
    if config.cap_factor.is_nan() || config.cap_factor < 0.0 {
        return Err(NucError::param(
            "cap_factor",
            format!("{}: use a factor >= 0 (inf: no cap)", config.cap_factor),
        ));
    }
    // A stride beyond the patch side would leave pixels that no patch covers.
    if config.stride == 0 || config.stride > config.patch {
        return Err(NucError::param(
            "stride",
            format!(
                "{}: use a stride from 1 to the patch side {} (a larger one leaves pixels \
                 that no patch covers)",
                config.stride, config.patch
            ),
        ));
    }
    if config.patch_along == Some(0) || config.patch_along == Some(1) {
        return Err(NucError::param(
            "patch_along",
            "use a patch length >= 2 along the lines",
        ));
    }
    // Checked here, not left to the denoiser: its message named `anisotropic`, a flag
    // `nuc admire` does not have.
    if config.denoise && !(config.gamma.is_finite() && config.gamma > 0.0) {
        return Err(NucError::param(
            "gamma",
            format!(
                "{:?}: use a positive stripe-threshold factor (the DCT threshold along the \
                 stripes is gamma x 3 sigma)",
                config.gamma
            ),
        ));
    }
    if let Some(s) = config.sigma {
        if !(s.is_finite() && s >= 0.0) {
            return Err(NucError::param(
                "sigma",
                format!("{s}: use a finite value >= 0"),
            ));
        }
    }
    let scales = config.scale.scales()?;
    let (w, h, axis, ch) = (image.width(), image.height(), config.axis, image.channels());

    // The global scan, exactly MIRE's (same TV sums, same margin): both agree on s*, and on
    // a clean image.
    let global = MireContext::new().mire(
        image,
        &MireConfig {
            axis,
            scale: config.scale,
            margin: config.scan_margin,
            coherence: config.scan_coherence,
        },
    )?;
    let (s_star, tv_by_s, tv_before) = (global.s_star, global.tv_by_s, global.tv_before);
    let line_coherence = global.line_coherence;
    let cap = if config.cap_factor.is_infinite() {
        f64::INFINITY
    } else {
        s_star * config.cap_factor
    };
    let anchor = match config.anchor {
        Anchor::Identity => scales.iter().position(|&s| s == 0.0),
        Anchor::Global => scales.iter().position(|&s| s == s_star),
    };
    // A patch with no allowed scale (a cap below every scale of a fixed list) keeps s*.
    let star = scales.iter().position(|&s| s == s_star);
    // MIRE_s for the scales a patch may choose (s ≤ cap), the anchor and s*; MIRE_{s*} is the
    // global result already rendered.
    let allowed: Vec<bool> = scales.iter().map(|&s| s <= cap + 1e-12).collect();
    let mut scan: Option<MireScan> = None;
    let mut global_image = Some(global.image);
    let mut outputs: Vec<Option<Vec<Vec<f32>>>> = Vec::with_capacity(scales.len());
    for (si, &s) in scales.iter().enumerate() {
        if !allowed[si] && Some(si) != anchor && Some(si) != star {
            outputs.push(None);
            continue;
        }
        if s == s_star {
            if let Some(g) = global_image.take() {
                outputs.push(Some(g.into_planes()));
                continue;
            }
        }
        let scan = scan.get_or_insert_with(|| MireScan::new(image, axis));
        let planes = (0..ch)
            .map(|c| {
                let mut out = vec![0.0f32; w * h];
                scan.apply(c, image.plane(c), s, &mut out);
                out
            })
            .collect();
        outputs.push(Some(planes));
    }
    drop(scan);

    // §5.1: per patch, the scale of least patch TV-line.
    let (across, along) = config.patch_extent(w, h);
    let (pw, ph) = match axis {
        Axis::Columns => (across, along),
        Axis::Rows => (along, across),
    };
    let pys = positions(h, ph, config.stride);
    let pxs = positions(w, pw, config.stride);
    // The differences map D and the box of differences inside a patch.
    let (dw, dh, bw, bh) = match axis {
        Axis::Columns => (w - 1, h, pw - 1, ph),
        Axis::Rows => (w, h - 1, pw, ph - 1),
    };
    let ow = dw - bw + 1;
    let mut best_tv = vec![f64::INFINITY; pys.len() * pxs.len()];
    let mut anchor_tv = vec![f64::INFINITY; pys.len() * pxs.len()];
    let mut choice = vec![star.unwrap_or(0) as u16; pys.len() * pxs.len()];
    let mut d = vec![0.0f32; dw * dh];
    let (mut horiz, mut sums) = (Vec::new(), Vec::new());
    for (si, planes) in outputs.iter().enumerate() {
        let Some(planes) = planes else {
            continue;
        };
        let is_anchor = Some(si) == anchor;
        let allowed = allowed[si];
        d.fill(0.0);
        for p in planes {
            d.par_chunks_mut(dw)
                .enumerate()
                .for_each(|(y, row)| match axis {
                    Axis::Columns => {
                        for (x, v) in row.iter_mut().enumerate() {
                            *v += (p[y * w + x + 1] - p[y * w + x]).abs();
                        }
                    }
                    Axis::Rows => {
                        for (x, v) in row.iter_mut().enumerate() {
                            *v += (p[(y + 1) * w + x] - p[y * w + x]).abs();
                        }
                    }
                });
        }
        box_sums(&d, dw, dh, bw.max(1), bh.max(1), &mut horiz, &mut sums);
        for (a, &py) in pys.iter().enumerate() {
            for (b, &px) in pxs.iter().enumerate() {
                let tv = if bw == 0 || bh == 0 {
                    0.0
                } else {
                    sums[py * ow + px]
                };
                let k = a * pxs.len() + b;
                if is_anchor {
                    anchor_tv[k] = tv;
                }
                if allowed && tv < best_tv[k] {
                    best_tv[k] = tv;
                    choice[k] = si as u16;
                }
            }
        }
    }
    // The anchor wins unless the best scale lowers the patch's TV-line by the margin
    // (strictly), so a patch that is already clean keeps s = 0 (the safety check of §4.3,
    // Fig. A.3): with 16 candidate scales, the least patch TV is otherwise below the anchor's
    // by chance alone on textured patches.
    if let Some(id) = anchor {
        for ((c, &b), &t0) in choice.iter_mut().zip(&best_tv).zip(&anchor_tv) {
            if b >= (1.0 - config.margin) * t0 {
                *c = id as u16;
            }
        }
    }
    let mut s_histogram: Vec<(f64, usize)> = scales.iter().map(|&s| (s, 0)).collect();
    for &c in &choice {
        s_histogram[usize::from(c)].1 += 1;
    }

    // Aggregation: every pixel is the mean of the chosen MIRE_s over the patches covering it.
    // (A convex combination per pixel; with strips as long as the lines the weights depend
    // on the line only, so every output line is a non-decreasing map of its input line.)
    let count_along = |pos: &[usize], len: usize, p: usize| {
        let mut n = vec![0u32; len];
        for &q in pos {
            n[q..q + p].iter_mut().for_each(|v| *v += 1);
        }
        n
    };
    let cy = count_along(&pys, h, ph);
    let cx = count_along(&pxs, w, pw);
    // Per output row: how many covering patches chose each s, at every column (a difference
    // array over the patch columns), then Σ_s count_s · MIRE_s / count.
    let ns = scales.len();
    let npx = pxs.len();
    let mut planes: Vec<Vec<f32>> = vec![vec![0.0f32; w * h]; ch];
    let rows_of: Vec<Vec<usize>> = (0..h)
        .map(|i| {
            (0..pys.len())
                .filter(|&a| pys[a] <= i && i < pys[a] + ph)
                .collect()
        })
        .collect();
    let mut views: Vec<&mut [f32]> = planes.iter_mut().map(|p| p.as_mut_slice()).collect();
    let mut row_chunks: Vec<Vec<&mut [f32]>> = (0..h).map(|_| Vec::with_capacity(ch)).collect();
    for v in views.iter_mut() {
        for (i, r) in std::mem::take(v).chunks_mut(w).enumerate() {
            row_chunks[i].push(r);
        }
    }
    row_chunks.par_iter_mut().enumerate().for_each(|(i, rows)| {
        let mut count = vec![0u32; ns * npx];
        let mut used = vec![false; ns];
        for &a in &rows_of[i] {
            for b in 0..npx {
                let s = usize::from(choice[a * npx + b]);
                count[s * npx + b] += 1;
                used[s] = true;
            }
        }
        let mut diff = vec![0i64; w + 1];
        let mut cs = vec![0.0f32; w];
        for s in (0..ns).filter(|&s| used[s]) {
            diff.fill(0);
            for (b, &px) in pxs.iter().enumerate() {
                let n = i64::from(count[s * npx + b]);
                diff[px] += n;
                diff[px + pw] -= n;
            }
            // The weight of MIRE_s at every column: its share of the covering patches
            // (exactly 1 where all of them chose s, so a pixel whose patches agree is that
            // MIRE_s value bit for bit).
            let mut run = 0i64;
            for ((c, &d), &n) in cs.iter_mut().zip(&diff).zip(&cx) {
                run += d;
                *c = run as f32 / (n * cy[i]) as f32;
            }
            for (c, row) in rows.iter_mut().enumerate() {
                let Some(out) = &outputs[s] else {
                    continue;
                };
                let src = &out[c][i * w..(i + 1) * w];
                for ((o, &v), &k) in row.iter_mut().zip(src).zip(&cs) {
                    *o += k * v;
                }
            }
        }
    });
    drop(row_chunks);
    drop(outputs);
    let adaptive = Image::new(w, h, planes)?;

    // §5.2: anisotropic DCT denoising.
    let (image_out, sigma, sigma_estimated) = if config.denoise {
        let (sigma, estimated) = match config.sigma {
            Some(s) => (s, false),
            None => (estimate_sigma(&adaptive), true),
        };
        let dct = DctConfig {
            sigma: sigma as f32,
            patch: config.dct_patch,
            threshold_factor: DEFAULT_THRESHOLD_FACTOR,
            anisotropy: Some((axis, config.gamma)),
        };
        (dct_denoise(&adaptive, &dct)?, Some(sigma), estimated)
    } else {
        (adaptive, None, false)
    };
    Ok(AdmireResult {
        tv_after: tv_line(&image_out, axis),
        tv_before,
        image: image_out,
        s_star,
        tv_by_s,
        line_coherence,
        axis,
        width: w,
        height: h,
        sigma,
        sigma_estimated,
        s_histogram,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_cover_the_side() {
        assert_eq!(positions(10, 8, 1), vec![0, 1, 2]);
        assert_eq!(positions(20, 8, 5), vec![0, 5, 10, 12]);
        assert_eq!(positions(8, 8, 3), vec![0]);
    }

    #[test]
    fn box_sums_match_brute_force() {
        let (dw, dh) = (7, 5);
        let d: Vec<f32> = (0..dw * dh).map(|i| (i * 3 % 7) as f32).collect();
        let (mut hz, mut s) = (Vec::new(), Vec::new());
        box_sums(&d, dw, dh, 3, 2, &mut hz, &mut s);
        for y in 0..4 {
            for x in 0..5 {
                let want: f32 = (0..2)
                    .flat_map(|a| (0..3).map(move |b| (a, b)))
                    .map(|(a, b)| d[(y + a) * dw + x + b])
                    .sum();
                assert_eq!(s[y * 5 + x], f64::from(want));
            }
        }
    }

    #[test]
    fn a_fixed_scale_without_denoising_is_mire() {
        let data: Vec<f32> = (0..40 * 30)
            .map(|i| ((i * 13) % 17 + (i % 40) % 3 * 5) as f32)
            .collect();
        let im = Image::grey(40, 30, data).unwrap();
        let cfg = AdmireConfig {
            scale: Scale::Fixed(2.0),
            denoise: false,
            ..AdmireConfig::default()
        };
        let a = admire(&im, &cfg).unwrap();
        let m = crate::mire::mire(
            &im,
            &MireConfig {
                axis: Axis::Columns,
                scale: Scale::Fixed(2.0),
                ..MireConfig::default()
            },
        )
        .unwrap();
        for (x, y) in a.image.plane(0).iter().zip(m.image.plane(0)) {
            assert!((x - y).abs() < 1e-3);
        }
        // One scale, every strip position (32-column strips as long as the columns).
        assert_eq!(a.s_histogram, vec![(2.0, 40 - 32 + 1)]);
    }

    #[test]
    fn the_global_scan_rules_are_validated_with_their_names() {
        let img = Image::grey(40, 40, (0..1600).map(|i| (i % 37) as f32).collect()).unwrap();
        for bad in [-0.1, 1.0, f64::NAN] {
            for (cfg, expected) in [
                (
                    AdmireConfig {
                        scan_coherence: bad,
                        ..AdmireConfig::default()
                    },
                    "scan_coherence",
                ),
                (
                    AdmireConfig {
                        scan_margin: bad,
                        ..AdmireConfig::default()
                    },
                    "scan_margin",
                ),
            ] {
                match admire(&img, &cfg) {
                    Err(NucError::Parameter { name, .. }) => assert_eq!(name, expected),
                    other => panic!("{other:?}"),
                }
            }
        }
    }
}

//! ADMIRE, the adaptive and denoising midway equalisation (thesis Part II §5).
//!
//! 1. Locally adaptive MIRE (§5.1): every patch of the frame takes its own scale among the
//!    MIRE_s of the global scan, and each pixel averages the MIRE_s its patches chose. The
//!    thesis keeps, for every sliding 8x8 patch, the scale of least patch TV-line
//!    ([`AdmireRule::Thesis`]); an 8x8 patch holds too few column differences for its TV-line
//!    to tell stripes from content, so textured patches choose scales by chance, content-rich
//!    ones large scales that flatten them, and clean images are altered. The 8x8 patch rule
//!    ([`AdmireRule::Patch`]: scales s ≤ s*, the identity unless a patch gains 5%) leaves
//!    clean images alone, but on texture its margin keeps the identity and the stripes.
//!
//!    The default rule, **column-strip ADMIRE** ([`AdmireRule::ColumnStrip`], a variant of
//!    the thesis, named as such): the non-uniformity is one transfer function per column, so
//!    the patches are strips [`DEFAULT_PATCH`] lines wide and as long as the lines
//!    ([`AdmireConfig::patch_along`]), every position; a strip keeps the global s* unless a
//!    scale s ≤ s* lowers its TV-line by [`DEFAULT_MARGIN`] ([`Anchor::Global`]); each line
//!    averages the scales of the strips that cover it (docs/nuc/benchmark.md compares the
//!    rules). Every output line is a convex combination of the MIRE_s of that line, each a
//!    non-decreasing map of the input line, so the output is a non-decreasing, tie-keeping
//!    map of every input line: no seam can appear along a line; across the lines, away from
//!    the first and last 31, the weights move by at most 1/32 from one line to the next (each
//!    strip position enters or leaves one at a time); and a clean image (s* = 0) is returned
//!    unchanged.
//! 2. Anisotropic DCT denoising (§5.2) after the correction, which whitens the noise:
//!    `T = 3σ` on all coefficients except those that vary only across the stripes, which get
//!    `γ T` ([`DEFAULT_GAMMA`]). σ is given or estimated on the corrected image by
//!    [`estimate_sigma`] (the texture- and stripe-robust estimator of [`crate::noise`]).

mod config;

pub use config::{
    parse_cap_factor, AdmireConfig, AdmireOverrides, AdmireRule, Anchor, PatchAlong,
    DEFAULT_CAP_FACTOR, DEFAULT_GAMMA, DEFAULT_MARGIN, DEFAULT_PATCH, DEFAULT_PATCH_ALONG,
    MAX_CAP_FACTOR, MAX_PATCH_ALONG,
};

use crate::axis::Axis;
use crate::dct::{dct_denoise, estimate_sigma, DctConfig, DEFAULT_THRESHOLD_FACTOR};
use crate::error::{NucError, Result};
use crate::input::check_input;
use crate::mire::{tv_line, MireConfig, MireContext, MireScan};
use photonlab_core::Image;
use rayon::prelude::*;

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
    use crate::mire::Scale;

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

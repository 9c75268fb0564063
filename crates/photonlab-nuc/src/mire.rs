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
//!
//! Implementation: the lines are sorted once (the sort does not depend on s) into a rank-major
//! matrix, row r holding the r-th smallest value of every line, mirror-padded. Each target is
//! then a 1-D symmetric convolution of contiguous rows, the same for every rank, which
//! vectorises; a precomputed per-pixel lookup turns targets into the image. The scan over 17
//! scales is 17 weighted sums of sorted lines, one lookup pass and one TV pass each.

use crate::{check_input, Axis, Lines, NucError, Result};
use photonlab_core::midway::Ranking;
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

impl Default for Scale {
    fn default() -> Self {
        Scale::Auto {
            s_max: 8.0,
            s_step: 0.5,
        }
    }
}

impl Scale {
    /// The scales this choice tries, in increasing order (validated).
    pub fn scales(&self) -> Result<Vec<f64>> {
        match *self {
            Scale::Fixed(s) => {
                if !(s.is_finite() && (0.0..=MAX_SCALE).contains(&s)) {
                    return Err(NucError::param("s", format!("{s}: use a scale in 0..={MAX_SCALE} lines")));
                }
                Ok(vec![s])
            }
            Scale::Auto { s_max, s_step } => {
                if !(s_max.is_finite() && (0.0..=MAX_SCALE).contains(&s_max)) {
                    return Err(NucError::param("s-max", format!("{s_max}: use a value in 0..={MAX_SCALE}")));
                }
                if !(s_step.is_finite() && s_step > 0.0) {
                    return Err(NucError::param("s-step", format!("{s_step}: use a positive step")));
                }
                let count = (s_max / s_step + 1e-9).floor() as usize + 1;
                if count > MAX_SCALES {
                    return Err(NucError::param(
                        "s-step",
                        format!("{count} scales from 0 to {s_max} by {s_step}: at most {MAX_SCALES}"),
                    ));
                }
                Ok((0..count).map(|i| i as f64 * s_step).collect())
            }
        }
    }
}

/// MIRE's parameters.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MireConfig {
    /// Which lines carry their own transfer function.
    pub axis: Axis,
    /// The scale, fixed or automatic.
    pub scale: Scale,
}

/// The corrected image and the scale scan (the JSON field names of the CLI).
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
    /// The correction axis.
    pub axis: Axis,
    /// Image width in pixels.
    pub width: usize,
    /// Image height in pixels.
    pub height: usize,
}

/// The half Gaussian kernel `[g(0), g(1), …, g(n)]`, `n = ⌊4s⌋`, normalised so that
/// `g(0) + 2 Σ_{k≥1} g(k) = 1` (a constant image stays constant). `s = 0` gives `[1]`.
pub fn gaussian_weights(s: f64) -> Vec<f32> {
    // §4.3 step 2: g_s(k) = exp(−k²/2s²)/(s√(2π)), truncated at n = ⌊4s⌋ and renormalised.
    let n = (4.0 * s).floor() as usize;
    if n == 0 {
        return vec![1.0];
    }
    let raw: Vec<f64> = (0..=n).map(|k| (-((k * k) as f64) / (2.0 * s * s)).exp()).collect();
    let total = raw[0] + 2.0 * raw[1..].iter().sum::<f64>();
    raw.into_iter().map(|g| (g / total) as f32).collect()
}

/// The half-sample symmetric mirror of line index `i` into `0..n`: …, 1, 0 | 0, 1, … | n−1, n−2, …
pub(crate) fn mirror(i: isize, n: usize) -> usize {
    let period = 2 * n as isize;
    let m = i.rem_euclid(period) as usize;
    if m < n {
        m
    } else {
        2 * n - 1 - m
    }
}

/// TV-line of one plane: Σ |I(i, j+1) − I(i, j)| across the lines of `axis` (thesis §4.3);
/// for [`Axis::Rows`] the differences are between consecutive rows. Deterministic: rows are
/// summed in order whatever the thread count.
pub fn tv_line_plane(plane: &[f32], width: usize, height: usize, axis: Axis) -> f64 {
    let per_row: Vec<f64> = match axis {
        Axis::Columns => plane
            .par_chunks(width)
            .map(|row| row.windows(2).map(|p| f64::from((p[1] - p[0]).abs())).sum())
            .collect(),
        Axis::Rows => (0..height.saturating_sub(1))
            .into_par_iter()
            .map(|i| {
                let a = &plane[i * width..(i + 1) * width];
                let b = &plane[(i + 1) * width..(i + 2) * width];
                a.iter().zip(b).map(|(x, y)| f64::from((y - x).abs())).sum()
            })
            .collect(),
    };
    per_row.iter().sum()
}

/// TV-line of an image, summed over its planes.
pub fn tv_line(image: &Image, axis: Axis) -> f64 {
    (0..image.channels())
        .map(|c| tv_line_plane(image.plane(c), image.width(), image.height(), axis))
        .sum()
}

/// One plane ranked once for every scale: the mirror-padded rank-major matrix of sorted lines,
/// the tie groups and the pixel → target lookup.
pub(crate) struct SortedLines {
    lines: Lines,
    width: usize,
    /// Lines of mirror padding on each side of every rank row.
    pad: usize,
    /// `len` rank rows of `count + 2 pad` values: row r holds the r-th smallest value of every line.
    padded: Vec<f32>,
    /// Tie groups of two or more pixels: (line, first rank, number of ranks).
    groups: Vec<(u32, u32, u32)>,
    /// For each pixel (row-major), its index in the target buffer `[T (len·count) | group means]`.
    lookup: Vec<u32>,
}

impl SortedLines {
    /// Ranks every line of `plane` (finite samples) for kernels of up to `pad` lines each side.
    pub(crate) fn new(plane: &[f32], width: usize, height: usize, axis: Axis, pad: usize) -> Self {
        let lines = axis.lines(width, height);
        let (nl, nr) = (lines.count, lines.len);
        // The sort of each line (the expensive part) does not depend on s.
        let rankings: Vec<Ranking> = (0..nl)
            .into_par_iter()
            .map(|l| Ranking::strided(plane, l * lines.line_stride, lines.pos_stride, nr))
            .collect();
        let stride = nl + 2 * pad;
        let mut padded = vec![0.0f32; nr * stride];
        padded.par_chunks_mut(stride).enumerate().for_each(|(r, row)| {
            for (l, ranking) in rankings.iter().enumerate() {
                row[pad + l] = ranking.sorted()[r];
            }
            for m in 0..pad {
                // Left: index −1−m; right: index nl + m.
                row[pad - 1 - m] = row[pad + mirror(-1 - m as isize, nl)];
                row[pad + nl + m] = row[pad + mirror((nl + m) as isize, nl)];
            }
        });
        let mut groups = Vec::new();
        let mut lookup = vec![0u32; width * height];
        let base = nr * nl;
        for (l, ranking) in rankings.iter().enumerate() {
            let (sorted, order) = (ranking.sorted(), ranking.order());
            let pixel = |r: usize| l * lines.line_stride + order[r] as usize * lines.pos_stride;
            let mut r0 = 0;
            while r0 < nr {
                let mut r1 = r0 + 1;
                while r1 < nr && sorted[r1] == sorted[r0] {
                    r1 += 1;
                }
                if r1 - r0 == 1 {
                    lookup[pixel(r0)] = (r0 * nl + l) as u32;
                } else {
                    let g = (base + groups.len()) as u32;
                    groups.push((l as u32, r0 as u32, (r1 - r0) as u32));
                    for r in r0..r1 {
                        lookup[pixel(r)] = g;
                    }
                }
                r0 = r1;
            }
        }
        SortedLines {
            lines,
            width,
            pad,
            padded,
            groups,
            lookup,
        }
    }

    /// The length of the target buffer [`Self::targets`] fills.
    pub(crate) fn buffer_len(&self) -> usize {
        self.lines.len * self.lines.count + self.groups.len()
    }

    /// Fills `buf` with the midway targets `T_j[r]` (rank-major) for the half kernel `g`,
    /// followed by the mean target of every tie group.
    pub(crate) fn targets(&self, g: &[f32], buf: &mut [f32]) {
        let (nl, nr) = (self.lines.count, self.lines.len);
        let stride = nl + 2 * self.pad;
        let n = g.len() - 1;
        debug_assert!(n <= self.pad && buf.len() == self.buffer_len());
        let (t, means) = buf.split_at_mut(nr * nl);
        // Rank rows are independent: one parallel loop over blocks of rows.
        const ROWS: usize = 8;
        t.par_chunks_mut(nl * ROWS).enumerate().for_each(|(b, chunk)| {
            for (q, dst) in chunk.chunks_mut(nl).enumerate() {
                let r = b * ROWS + q;
                convolve_row(&self.padded[r * stride..(r + 1) * stride], self.pad, g, dst);
            }
        });
        let t: &[f32] = t;
        means.par_chunks_mut(1024).enumerate().for_each(|(b, chunk)| {
            for (k, m) in chunk.iter_mut().enumerate() {
                let (l, r0, len) = self.groups[b * 1024 + k];
                let (l, r0, len) = (l as usize, r0 as usize, len as usize);
                let sum: f64 = (r0..r0 + len).map(|r| f64::from(t[r * nl + l])).sum();
                *m = (sum / len as f64) as f32;
            }
        });
    }

    /// Writes the specified plane (row-major) from a target buffer.
    pub(crate) fn render(&self, buf: &[f32], out: &mut [f32]) {
        out.par_chunks_mut(self.width)
            .zip(self.lookup.par_chunks(self.width))
            .for_each(|(o, idx)| {
                for (v, &i) in o.iter_mut().zip(idx) {
                    *v = buf[i as usize];
                }
            });
    }
}

/// `dst[l] = g[0] x[l] + Σ_{k=1..n} g[k] (x[l+k] + x[l−k])` on the padded row `src` whose
/// sample l sits at `src[pad + l]`. Blocks of 16 outputs stay in registers over all taps.
fn convolve_row(src: &[f32], pad: usize, g: &[f32], dst: &mut [f32]) {
    const B: usize = 16;
    let nl = dst.len();
    let n = g.len() - 1;
    let full = nl - nl % B;
    for l0 in (0..full).step_by(B) {
        let mut acc = [0.0f32; B];
        let c = &src[pad + l0..pad + l0 + B];
        for t in 0..B {
            acc[t] = g[0] * c[t];
        }
        for (k, &gk) in g.iter().enumerate().skip(1) {
            let a = &src[pad + l0 + k..pad + l0 + k + B];
            let b = &src[pad + l0 - k..pad + l0 - k + B];
            for t in 0..B {
                acc[t] += gk * (a[t] + b[t]);
            }
        }
        dst[l0..l0 + B].copy_from_slice(&acc);
    }
    for l in full..nl {
        let mut acc = g[0] * src[pad + l];
        for k in 1..=n {
            acc += g[k] * (src[pad + l + k] + src[pad + l - k]);
        }
        dst[l] = acc;
    }
}

/// All MIRE outputs of one image for a list of scales, computed from one sort per line.
pub(crate) struct MireScan {
    sorted: Vec<SortedLines>,
    buffers: Vec<Vec<f32>>,
}

impl MireScan {
    /// Ranks every plane of `image` for scales up to `s_max`.
    pub(crate) fn new(image: &Image, axis: Axis, s_max: f64) -> Self {
        let pad = (4.0 * s_max).floor() as usize;
        let sorted: Vec<SortedLines> = (0..image.channels())
            .map(|c| SortedLines::new(image.plane(c), image.width(), image.height(), axis, pad))
            .collect();
        let buffers = sorted.iter().map(|s| vec![0.0; s.buffer_len()]).collect();
        MireScan { sorted, buffers }
    }

    /// Writes MIRE_s of plane `c` into `out` (`s = 0` copies `plane`, the identity).
    pub(crate) fn apply(&mut self, c: usize, plane: &[f32], s: f64, out: &mut [f32]) {
        let g = gaussian_weights(s);
        if g.len() == 1 {
            out.copy_from_slice(plane);
            return;
        }
        self.sorted[c].targets(&g, &mut self.buffers[c]);
        self.sorted[c].render(&self.buffers[c], out);
    }
}

/// MIRE: corrects the stripes of `image` (each plane separately, one common scale).
///
/// Fails on non-finite samples and on images with fewer than two lines along the axis.
pub fn mire(image: &Image, config: &MireConfig) -> Result<MireResult> {
    check_input(image, config.axis)?;
    let scales = config.scale.scales()?;
    let s_max = scales.iter().copied().fold(0.0, f64::max);
    let (w, h, axis) = (image.width(), image.height(), config.axis);
    let mut scan = MireScan::new(image, axis, s_max);
    let tv_before = tv_line(image, axis);
    let mut scratch: Vec<Vec<f32>> = vec![vec![0.0; w * h]; image.channels()];
    let mut planes = scratch.clone();
    let mut best: Option<(f64, f64)> = None;
    let mut tv_by_s = Vec::with_capacity(scales.len());
    for &s in &scales {
        let mut tv = 0.0;
        for (c, out) in scratch.iter_mut().enumerate() {
            scan.apply(c, image.plane(c), s, out);
            tv += tv_line_plane(out, w, h, axis);
        }
        tv_by_s.push((s, tv));
        // Strictly smaller: ties go to the smaller scale (s = 0 on a constant image).
        if best.is_none_or(|(_, b)| tv < b) {
            std::mem::swap(&mut scratch, &mut planes);
            best = Some((s, tv));
        }
    }
    let (s_star, tv_after) = best.ok_or_else(|| NucError::param("s", "no scale to try"))?;
    Ok(MireResult {
        image: Image::new(w, h, planes)?,
        s_star,
        tv_before,
        tv_after,
        tv_by_s,
        axis,
        width: w,
        height: h,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use photonlab_core::midway::Ties;

    #[test]
    fn weights_are_normalised_and_truncated() {
        assert_eq!(gaussian_weights(0.0), vec![1.0]);
        assert_eq!(gaussian_weights(0.2), vec![1.0]);
        let g = gaussian_weights(2.0);
        assert_eq!(g.len(), 9);
        let total: f64 = f64::from(g[0]) + 2.0 * g[1..].iter().map(|&v| f64::from(v)).sum::<f64>();
        assert!((total - 1.0).abs() < 1e-6);
        assert!(g.windows(2).all(|p| p[0] > p[1]));
    }

    #[test]
    fn mirror_is_half_sample_symmetric() {
        let m: Vec<usize> = (-4..7).map(|i| mirror(i, 3)).collect();
        assert_eq!(m, vec![2, 2, 1, 0, 0, 1, 2, 2, 1, 0, 0]);
        assert_eq!(mirror(-1, 1), 0);
    }

    #[test]
    fn scales_of_the_default_scan() {
        let s = Scale::default().scales().unwrap();
        assert_eq!(s.len(), 17);
        assert_eq!((s[0], s[16]), (0.0, 8.0));
        assert!(Scale::Fixed(-1.0).scales().is_err());
        assert!(Scale::Auto { s_max: 8.0, s_step: 0.0 }.scales().is_err());
        assert!(Scale::Auto { s_max: 8.0, s_step: 1e-6 }.scales().is_err());
    }

    /// The direct definition: per-column specification onto the weighted midway, through the
    /// core's `Ranking::specify` with averaged ties.
    fn reference(image: &Image, s: f64) -> Vec<f32> {
        let (w, h) = (image.width(), image.height());
        let p = image.plane(0);
        let g = gaussian_weights(s);
        let n = g.len() as isize - 1;
        let ranks: Vec<Ranking> = (0..w).map(|j| Ranking::strided(p, j, w, h)).collect();
        let mut out = vec![0.0; w * h];
        for j in 0..w {
            let target: Vec<f32> = (0..h)
                .map(|r| {
                    let mut acc = g[0] * ranks[j].sorted()[r];
                    for k in 1..=n {
                        let a = ranks[mirror(j as isize + k, w)].sorted()[r];
                        let b = ranks[mirror(j as isize - k, w)].sorted()[r];
                        acc += g[k as usize] * (a + b);
                    }
                    acc
                })
                .collect();
            ranks[j]
                .specify_with(&target, Ties::Average, |i, v| out[i * w + j] = v)
                .unwrap();
        }
        out
    }

    #[test]
    fn matches_the_direct_definition_with_ties() {
        // 13x11 with many ties (values 0..5) and a column of 3 (narrower than the kernel).
        let data: Vec<f32> = (0..13 * 11).map(|i| ((i * 7 + i / 13) % 6) as f32).collect();
        let im = Image::grey(13, 11, data).unwrap();
        for s in [0.5, 1.0, 2.5, 8.0] {
            let cfg = MireConfig {
                axis: Axis::Columns,
                scale: Scale::Fixed(s),
            };
            let got = mire(&im, &cfg).unwrap();
            assert_eq!(got.image.plane(0), reference(&im, s).as_slice(), "s = {s}");
        }
        let narrow = Image::grey(3, 4, (0..12).map(|v| v as f32).collect()).unwrap();
        let cfg = MireConfig {
            axis: Axis::Columns,
            scale: Scale::Fixed(3.0),
        };
        assert_eq!(mire(&narrow, &cfg).unwrap().image.plane(0), reference(&narrow, 3.0).as_slice());
    }

    #[test]
    fn refuses_bad_input() {
        let one_col = Image::grey(1, 5, vec![0.0; 5]).unwrap();
        let e = mire(&one_col, &MireConfig::default()).unwrap_err();
        assert!(matches!(e, NucError::TooFewLines { .. }) && e.is_input_error());
        let rows = MireConfig {
            axis: Axis::Rows,
            ..MireConfig::default()
        };
        assert!(mire(&one_col, &rows).is_ok());
        let nan = Image::grey(2, 2, vec![0.0, f32::NAN, 1.0, 2.0]).unwrap();
        assert!(mire(&nan, &MireConfig::default()).unwrap_err().is_input_error());
    }
}

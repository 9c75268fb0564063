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
//! Implementation: the lines are sorted once (the sort does not depend on s; a stable radix
//! sort on the `total_cmp` order) into a matrix of quantile functions, one contiguous row per
//! line. Each target is a weighted sum of whole neighbouring rows, computed in register blocks
//! of 32 ranks, so the work vectorises; tied ranks are averaged in place while the row is hot,
//! and a precomputed per-pixel lookup turns targets into the image. The scan over 17 scales is
//! 17 weighted sums of sorted lines, one lookup pass and one TV pass each.

use crate::{check_input, Axis, Lines, NucError, Result};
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
                        "s-max",
                        format!("{s_max}: use a value in 0..={MAX_SCALE}"),
                    ));
                }
                if !(s_step.is_finite() && s_step > 0.0) {
                    return Err(NucError::param(
                        "s-step",
                        format!("{s_step}: use a positive step"),
                    ));
                }
                let count = (s_max / s_step + 1e-9).floor() as usize + 1;
                if count > MAX_SCALES {
                    return Err(NucError::param(
                        "s-step",
                        format!(
                            "{count} scales from 0 to {s_max} by {s_step}: at most {MAX_SCALES}"
                        ),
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
    let raw: Vec<f64> = (0..=n)
        .map(|k| (-((k * k) as f64) / (2.0 * s * s)).exp())
        .collect();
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
            .map(|row| abs_diff_sum(&row[..width - 1], &row[1..]))
            .collect(),
        Axis::Rows => (0..height.saturating_sub(1))
            .into_par_iter()
            .map(|i| {
                abs_diff_sum(
                    &plane[i * width..(i + 1) * width],
                    &plane[(i + 1) * width..(i + 2) * width],
                )
            })
            .collect(),
    };
    per_row.iter().sum()
}

/// Σ |b − a| in a fixed order: eight f32 lanes over blocks of 8 (vectorises), each block's
/// lanes added into an f64 total, so long rows keep their precision.
fn abs_diff_sum(a: &[f32], b: &[f32]) -> f64 {
    let mut total = 0.0f64;
    let mut ca = a.chunks_exact(64);
    let mut cb = b.chunks_exact(64);
    for (x, y) in ca.by_ref().zip(cb.by_ref()) {
        let mut lanes = [0.0f32; 8];
        for (xs, ys) in x.chunks_exact(8).zip(y.chunks_exact(8)) {
            for t in 0..8 {
                lanes[t] += (ys[t] - xs[t]).abs();
            }
        }
        total += lanes.iter().map(|&v| f64::from(v)).sum::<f64>();
    }
    total
        + ca.remainder()
            .iter()
            .zip(cb.remainder())
            .map(|(x, y)| f64::from((y - x).abs()))
            .sum::<f64>()
}

/// TV-line of an image, summed over its planes.
pub fn tv_line(image: &Image, axis: Axis) -> f64 {
    (0..image.channels())
        .map(|c| tv_line_plane(image.plane(c), image.width(), image.height(), axis))
        .sum()
}

/// A total order on finite `f32` as `u32` (the order of `f32::total_cmp`).
fn order_key(v: f32) -> u32 {
    let b = v.to_bits();
    if b >> 31 == 1 {
        !b
    } else {
        b | 0x8000_0000
    }
}

fn from_order_key(k: u32) -> f32 {
    f32::from_bits(if k >> 31 == 1 { k & 0x7fff_ffff } else { !k })
}

/// Stable LSD radix sort of `(key << 32 | position)` words by their key (4 passes of 8 bits,
/// passes where every key shares the byte skipped). The result is the order of the core's
/// `midway::Ranking` (stable sort by `total_cmp`), at a fraction of the cost for 16-bit data.
fn radix_sort(words: &mut Vec<u64>, tmp: &mut Vec<u64>) {
    let n = words.len();
    tmp.resize(n, 0);
    // All four byte histograms in one pass.
    let mut count = [[0u32; 256]; 4];
    for &w in words.iter() {
        let k = (w >> 32) as u32;
        count[0][(k & 0xff) as usize] += 1;
        count[1][((k >> 8) & 0xff) as usize] += 1;
        count[2][((k >> 16) & 0xff) as usize] += 1;
        count[3][(k >> 24) as usize] += 1;
    }
    for (pass, hist) in count.iter().enumerate() {
        if hist.iter().any(|&c| c as usize == n) {
            continue;
        }
        let shift = 32 + 8 * pass;
        let mut start = [0u32; 256];
        let mut acc = 0;
        for (s, &c) in start.iter_mut().zip(hist) {
            *s = acc;
            acc += c;
        }
        for &w in words.iter() {
            let b = ((w >> shift) & 0xff) as usize;
            tmp[start[b] as usize] = w;
            start[b] += 1;
        }
        std::mem::swap(words, tmp);
    }
}

/// One plane ranked once for every scale: the sorted lines (line-major: line l's quantile
/// function is contiguous), the tie groups of each line and the pixel → target lookup.
pub(crate) struct SortedLines {
    lines: Lines,
    width: usize,
    /// `count` lines of `len` sorted values.
    sorted: Vec<f32>,
    /// Tie groups of two or more pixels, line by line: (first rank, number of ranks).
    groups: Vec<(u32, u32)>,
    /// Line l's groups are `groups[group_start[l]..group_start[l + 1]]`.
    group_start: Vec<usize>,
    /// For each pixel (row-major), its index `l * len + rank` in the target buffer.
    lookup: Vec<u32>,
}

/// What sorting a block of lines yields: its tie groups, the number of groups of each line,
/// and the rank of every position (`ranks[q * len + p]`).
type SortedBlock = (Vec<(u32, u32)>, Vec<usize>, Vec<u32>);

/// Lines per parallel task.
const LINES_PER_TASK: usize = 16;

impl SortedLines {
    /// Ranks every line of `plane` (finite samples).
    pub(crate) fn new(plane: &[f32], width: usize, height: usize, axis: Axis) -> Self {
        let lines = axis.lines(width, height);
        let (nl, nr) = (lines.count, lines.len);
        let mut sorted = vec![0.0f32; nl * nr];
        // The sort of each line (the expensive part) does not depend on s; one parallel loop
        // over blocks of lines, each returning its tie groups and (position, rank) pairs.
        let per_task: Vec<SortedBlock> = sorted
            .par_chunks_mut(nr * LINES_PER_TASK)
            .enumerate()
            .map(|(t, chunk)| {
                let nq = chunk.len() / nr;
                let l0 = t * LINES_PER_TASK;
                // Gather the block's lines position by position: for column lines, each image
                // row contributes a contiguous run of `nq` samples (cache-friendly).
                let mut all = vec![0u64; nq * nr];
                for p in 0..nr {
                    for q in 0..nq {
                        let v = plane[(l0 + q) * lines.line_stride + p * lines.pos_stride];
                        all[q * nr + p] = (u64::from(order_key(v)) << 32) | p as u64;
                    }
                }
                let (mut words, mut tmp) = (Vec::with_capacity(nr), Vec::with_capacity(nr));
                let mut groups = Vec::new();
                let mut counts = Vec::new();
                let mut ranks = vec![0u32; chunk.len()];
                for (q, line) in chunk.chunks_mut(nr).enumerate() {
                    words.clear();
                    words.extend_from_slice(&all[q * nr..(q + 1) * nr]);
                    radix_sort(&mut words, &mut tmp);
                    let rk = &mut ranks[q * nr..(q + 1) * nr];
                    for (r, (&w, v)) in words.iter().zip(line.iter_mut()).enumerate() {
                        *v = from_order_key((w >> 32) as u32);
                        rk[(w & 0xffff_ffff) as usize] = r as u32;
                    }
                    let before = groups.len();
                    let mut r0 = 0;
                    while r0 < nr {
                        let mut r1 = r0 + 1;
                        while r1 < nr && line[r1] == line[r0] {
                            r1 += 1;
                        }
                        if r1 - r0 > 1 {
                            groups.push((r0 as u32, (r1 - r0) as u32));
                        }
                        r0 = r1;
                    }
                    counts.push(groups.len() - before);
                }
                (groups, counts, ranks)
            })
            .collect();
        let mut groups = Vec::new();
        let mut group_start = vec![0usize];
        let mut lookup = vec![0u32; width * height];
        for (t, (g, counts, ranks)) in per_task.into_iter().enumerate() {
            groups.extend(g);
            for c in counts {
                group_start.push(group_start[group_start.len() - 1] + c);
            }
            // Position-major over the block's lines: for column lines the writes of one
            // position are contiguous.
            let nq = ranks.len() / nr;
            let l0 = t * LINES_PER_TASK;
            for p in 0..nr {
                for q in 0..nq {
                    let l = l0 + q;
                    lookup[l * lines.line_stride + p * lines.pos_stride] =
                        (l * nr) as u32 + ranks[q * nr + p];
                }
            }
        }
        SortedLines {
            lines,
            width,
            sorted,
            groups,
            group_start,
            lookup,
        }
    }

    /// The length of the target buffer [`Self::targets`] fills.
    pub(crate) fn buffer_len(&self) -> usize {
        self.sorted.len()
    }

    /// Fills `buf` (line-major) with the midway targets `T_l[r]` for the half kernel `g`,
    /// tied ranks replaced by the mean of their targets.
    pub(crate) fn targets(&self, g: &[f32], buf: &mut [f32]) {
        let (nl, nr) = (self.lines.count, self.lines.len);
        debug_assert_eq!(buf.len(), nl * nr);
        buf.par_chunks_mut(nr * LINES_PER_TASK)
            .enumerate()
            .for_each(|(t, chunk)| {
                let mut taps: Vec<(usize, usize)> = Vec::with_capacity(g.len());
                for (q, dst) in chunk.chunks_mut(nr).enumerate() {
                    let l = t * LINES_PER_TASK + q;
                    taps.clear();
                    taps.extend((1..g.len()).map(|k| {
                        (
                            mirror(l as isize + k as isize, nl),
                            mirror(l as isize - k as isize, nl),
                        )
                    }));
                    convolve_line(&self.sorted, nr, l, g, &taps, dst);
                    for &(r0, len) in &self.groups[self.group_start[l]..self.group_start[l + 1]] {
                        let part = &mut dst[r0 as usize..(r0 + len) as usize];
                        let sum: f64 = part.iter().map(|&v| f64::from(v)).sum();
                        part.fill((sum / f64::from(len)) as f32);
                    }
                }
            });
    }

    /// Writes the specified plane (row-major) from a target buffer.
    ///
    /// Bands of rows in parallel; inside a band, tiles of 16 columns, so that for column lines
    /// the targets read (16 lines of sorted values) stay in the L1 cache across the band.
    pub(crate) fn render(&self, buf: &[f32], out: &mut [f32]) {
        const ROWS: usize = 32;
        const TILE: usize = 16;
        let w = self.width;
        out.par_chunks_mut(w * ROWS)
            .zip(self.lookup.par_chunks(w * ROWS))
            .for_each(|(o, idx)| {
                for j0 in (0..w).step_by(TILE) {
                    let j1 = (j0 + TILE).min(w);
                    for (orow, irow) in o.chunks_mut(w).zip(idx.chunks(w)) {
                        for (v, &i) in orow[j0..j1].iter_mut().zip(&irow[j0..j1]) {
                            *v = buf[i as usize];
                        }
                    }
                }
            });
    }
}

/// `dst[r] = g[0] S_l[r] + Σ_{k=1..n} g[k] (S_{l+k}[r] + S_{l−k}[r])` with the mirrored line
/// indices `taps[k − 1] = (l + k, l − k)`. Blocks of 32 ranks stay in registers over all taps.
fn convolve_line(
    sorted: &[f32],
    nr: usize,
    l: usize,
    g: &[f32],
    taps: &[(usize, usize)],
    dst: &mut [f32],
) {
    const B: usize = 32;
    let row = |i: usize| &sorted[i * nr..(i + 1) * nr];
    let centre = row(l);
    let full = nr - nr % B;
    for r0 in (0..full).step_by(B) {
        let mut acc = [0.0f32; B];
        let c = &centre[r0..r0 + B];
        for t in 0..B {
            acc[t] = g[0] * c[t];
        }
        for (&gk, &(ia, ib)) in g[1..].iter().zip(taps) {
            let a = &row(ia)[r0..r0 + B];
            let b = &row(ib)[r0..r0 + B];
            for t in 0..B {
                acc[t] += gk * (a[t] + b[t]);
            }
        }
        dst[r0..r0 + B].copy_from_slice(&acc);
    }
    for r in full..nr {
        let mut acc = g[0] * centre[r];
        for (&gk, &(ia, ib)) in g[1..].iter().zip(taps) {
            acc += gk * (sorted[ia * nr + r] + sorted[ib * nr + r]);
        }
        dst[r] = acc;
    }
}

/// All MIRE outputs of one image for a list of scales, computed from one sort per line.
pub(crate) struct MireScan {
    sorted: Vec<SortedLines>,
    buffers: Vec<Vec<f32>>,
}

impl MireScan {
    /// Ranks every plane of `image`.
    pub(crate) fn new(image: &Image, axis: Axis) -> Self {
        let sorted: Vec<SortedLines> = (0..image.channels())
            .map(|c| SortedLines::new(image.plane(c), image.width(), image.height(), axis))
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
    let (w, h, axis) = (image.width(), image.height(), config.axis);
    let mut scan = MireScan::new(image, axis);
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

/// MIRE at one given scale, without the TV-line figures: the fast path of video NUC, where
/// the scale is frozen and nothing else is reported.
pub fn mire_at(image: &Image, axis: Axis, s: f64) -> Result<Image> {
    check_input(image, axis)?;
    Scale::Fixed(s).scales()?;
    let (w, h) = (image.width(), image.height());
    let mut scan = MireScan::new(image, axis);
    let mut planes = Vec::with_capacity(image.channels());
    for c in 0..image.channels() {
        let mut out = vec![0.0; w * h];
        scan.apply(c, image.plane(c), s, &mut out);
        planes.push(out);
    }
    Ok(Image::new(w, h, planes)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use photonlab_core::midway::{Ranking, Ties};

    #[test]
    fn mire_at_equals_mire_with_a_fixed_scale() {
        let data: Vec<f32> = (0..40 * 30)
            .map(|i| ((i * 7919) % 251) as f32 + (i % 40) as f32)
            .collect();
        let img = Image::grey(40, 30, data).unwrap();
        for s in [0.0, 1.5, 4.0] {
            let cfg = MireConfig {
                axis: Axis::Columns,
                scale: Scale::Fixed(s),
            };
            assert_eq!(
                mire_at(&img, Axis::Columns, s).unwrap(),
                mire(&img, &cfg).unwrap().image
            );
        }
    }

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
        assert!(Scale::Auto {
            s_max: 8.0,
            s_step: 0.0
        }
        .scales()
        .is_err());
        assert!(Scale::Auto {
            s_max: 8.0,
            s_step: 1e-6
        }
        .scales()
        .is_err());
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
        let data: Vec<f32> = (0..13 * 11)
            .map(|i| ((i * 7 + i / 13) % 6) as f32)
            .collect();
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
        assert_eq!(
            mire(&narrow, &cfg).unwrap().image.plane(0),
            reference(&narrow, 3.0).as_slice()
        );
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
        assert!(mire(&nan, &MireConfig::default())
            .unwrap_err()
            .is_input_error());
    }
}

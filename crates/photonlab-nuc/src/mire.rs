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

use crate::simd::SimdLevel;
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

/// The default relative TV-line decrease the automatic scan needs to leave the identity.
///
/// Measured (`examples/nuc_experiments.rs decrease`): clean brick and astronaut 512² reach
/// their least TV-line at s = 0.5 with decreases of 0.17% and 0.066%, which would change them
/// by 0.53 and 0.55 grey levels RMSE for nothing; the weakest simulated NU (strength 0.25,
/// every image, seed and noise level) decreases it by 4.5% at least, the real FLIR T420 frame
/// by 3.8% and the MegaWave line-artefact image by 20%. 0.5% sits well between.
pub const DEFAULT_MARGIN: f64 = 0.005;

/// The margin rule of [`MireConfig::margin`]: the identity scale of the scan (`s < 1/4`, a
/// one-tap kernel) when there is one and the least TV-line `tv_star` is not below
/// `(1 − margin)` times the input's.
pub(crate) fn margin_keeps_identity(
    tv_by_s: &[(f64, f64)],
    tv_star: f64,
    tv_before: f64,
    margin: f64,
) -> Option<f64> {
    let s0 = tv_by_s
        .iter()
        .map(|&(s, _)| s)
        .find(|&s| gaussian_weights(s).len() == 1)?;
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
}

impl Default for MireConfig {
    fn default() -> Self {
        MireConfig {
            axis: Axis::default(),
            scale: Scale::default(),
            margin: DEFAULT_MARGIN,
        }
    }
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

/// Line differences summed in f32 before they join the f64 total of TV-line (the order of
/// [`tv_line_plane`], which the fused scan reproduces).
const TV_RUN: usize = 8;

/// The mirrored neighbours `(l + k, l − k)`, k = 1..=n, of line l among `nl` lines: the taps of
/// a half kernel of n + 1 weights.
fn neighbour_pairs(l: usize, n: usize, nl: usize) -> impl Iterator<Item = (usize, usize)> {
    (1..=n).map(move |k| {
        (
            mirror(l as isize + k as isize, nl),
            mirror(l as isize - k as isize, nl),
        )
    })
}

/// TV-line of one plane: Σ |I(i, j+1) − I(i, j)| across the lines of `axis` (thesis §4.3);
/// for [`Axis::Rows`] the differences are between consecutive rows.
///
/// The order of the sum is fixed, whatever the thread count, and shared with the fused scan
/// of MIRE (so both give the same bits): the line differences are taken in runs of 8
/// consecutive ones; at each position along the lines a run is summed in f32, in
/// line order; the run's total is the f64 sum of these over the positions, in order; TV-line
/// is the f64 sum of the runs' totals, in order. A run of 8 f32 terms keeps f32 precision;
/// the long sums are in f64.
pub fn tv_line_plane(plane: &[f32], width: usize, height: usize, axis: Axis) -> f64 {
    let lines = axis.lines(width, height);
    let diffs = lines.count.saturating_sub(1);
    let per_run: Vec<f64> = (0..diffs.div_ceil(TV_RUN))
        .into_par_iter()
        .map(|b| {
            let (d0, d1) = (b * TV_RUN, ((b + 1) * TV_RUN).min(diffs));
            match axis {
                // Rows are the lines: each position's run is a lane of a vector sum.
                Axis::Rows => {
                    let mut acc = vec![0.0f32; width];
                    for d in d0..d1 {
                        let (a, b) = (&plane[d * width..][..width], &plane[(d + 1) * width..]);
                        for ((s, x), y) in acc.iter_mut().zip(a).zip(b) {
                            *s += (y - x).abs();
                        }
                    }
                    acc.iter().fold(0.0f64, |t, &v| t + f64::from(v))
                }
                // Columns are the lines: a run is a few neighbours inside one row.
                Axis::Columns => plane.chunks_exact(width).fold(0.0f64, |t, row| {
                    let run = &row[d0..=d1];
                    let s = run.windows(2).fold(0.0f32, |s, p| s + (p[1] - p[0]).abs());
                    t + f64::from(s)
                }),
            }
        })
        .collect();
    per_run.iter().fold(0.0, |t, &v| t + v)
}

/// TV-line of an image, summed over its planes.
pub fn tv_line(image: &Image, axis: Axis) -> f64 {
    (0..image.channels())
        .map(|c| tv_line_plane(image.plane(c), image.width(), image.height(), axis))
        .fold(0.0, |t, v| t + v)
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
/// passes where every key shares the byte skipped): the general path of [`sort_line`].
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

/// Stable LSD radix sort of `(key << 16 | position)` words by keys of `bits` bits (at most
/// 16), in as few passes of at most 8 bits as possible, the digits balanced (11 bits: two
/// passes of 6 bits, so the bucket tables stay small next to a 512-sample line).
fn radix_sort_short(words: &mut Vec<u32>, tmp: &mut Vec<u32>, bits: u32) {
    if bits == 0 {
        return;
    }
    tmp.resize(words.len(), 0);
    let passes = bits.div_ceil(8);
    let digit = bits.div_ceil(passes);
    let mask = (1u32 << digit) - 1;
    let mut count = [[0u32; 256]; 2];
    for &w in words.iter() {
        let k = w >> 16;
        count[0][(k & mask) as usize] += 1;
        if passes == 2 {
            count[1][((k >> digit) & mask) as usize] += 1;
        }
    }
    for (pass, hist) in count.iter().take(passes as usize).enumerate() {
        let shift = 16 + digit * pass as u32;
        let mut start = [0u32; 256];
        let mut acc = 0;
        for (s, &c) in start.iter_mut().zip(&hist[..=mask as usize]) {
            *s = acc;
            acc += c;
        }
        for &w in words.iter() {
            let b = ((w >> shift) & mask) as usize;
            tmp[start[b] as usize] = w;
            start[b] += 1;
        }
        std::mem::swap(words, tmp);
    }
}

/// The rank of a sample inside its line: `u16` for lines of at most 65536 samples (half the
/// memory traffic of the scan's gathers), `u32` beyond.
trait Rank: Copy + Default + Send + Sync {
    fn new(r: usize) -> Self;
    fn get(self) -> usize;
}

impl Rank for u16 {
    fn new(r: usize) -> Self {
        r as u16
    }
    fn get(self) -> usize {
        usize::from(self)
    }
}

impl Rank for u32 {
    fn new(r: usize) -> Self {
        r as u32
    }
    fn get(self) -> usize {
        self as usize
    }
}

/// Line-major ranks: `ranks[l * len + p]` is the rank of position p in line l (for tied
/// pixels, the first rank of their tie group).
enum Ranks {
    Short(Vec<u16>),
    Long(Vec<u32>),
}

impl Ranks {
    /// The table resized to `n` ranks, `u16` if `short` (lines of at most 65536 samples) and
    /// `u32` otherwise; the buffer is kept when the width does not change.
    fn sized(&mut self, n: usize, short: bool) -> &mut Self {
        match (&*self, short) {
            (Ranks::Short(_), true) | (Ranks::Long(_), false) => {}
            (_, true) => *self = Ranks::Short(Vec::new()),
            (_, false) => *self = Ranks::Long(Vec::new()),
        }
        match self {
            Ranks::Short(r) => r.resize(n, 0),
            Ranks::Long(r) => r.resize(n, 0),
        }
        self
    }
}

/// Reusable per-task buffers of the sort.
#[derive(Default)]
struct SortScratch {
    keys: Vec<u32>,
    short: (Vec<u32>, Vec<u32>),
    long: (Vec<u64>, Vec<u64>),
}

/// Sorts one line given as `total_cmp` order keys: writes its sorted values, the rank of each
/// position (the first rank of its tie group) and appends its tie groups. The order is the stable sort by `total_cmp` (that of
/// the core's `midway::Ranking`), whatever path is taken.
fn sort_line<R: Rank>(
    keys: &[u32],
    sorted: &mut [f32],
    ranks: &mut [R],
    groups: &mut Vec<(u32, u32)>,
    scratch: &mut (Vec<u32>, Vec<u32>),
    long: &mut (Vec<u64>, Vec<u64>),
) {
    let nr = keys.len();
    let (mut kmin, mut kmax) = (u32::MAX, 0u32);
    for &k in keys {
        kmin = kmin.min(k);
        kmax = kmax.max(k);
    }
    // 16-bit counts stored as f32 share their exponent bytes and low mantissa bits: the keys
    // minus the line's minimum, shifted by their common trailing zeros, are an order-preserving
    // bijection onto a short range (about 11 bits for a column of raw infrared counts).
    let spread = keys.iter().fold(0u32, |acc, &k| acc | (k - kmin));
    let shift = if spread == 0 {
        0
    } else {
        spread.trailing_zeros()
    };
    let bits = 32 - ((kmax - kmin) >> shift).leading_zeros();
    if nr <= 1 << 16 && bits <= 16 {
        let (words, tmp) = scratch;
        words.clear();
        words.extend(
            keys.iter()
                .enumerate()
                .map(|(p, &k)| (((k - kmin) >> shift) << 16) | p as u32),
        );
        radix_sort_short(words, tmp, bits);
        for (r, (&w, v)) in words.iter().zip(sorted.iter_mut()).enumerate() {
            *v = from_order_key(kmin + ((w >> 16) << shift));
            ranks[(w & 0xffff) as usize] = R::new(r);
        }
        record_ties(sorted, |r| (words[r] & 0xffff) as usize, ranks, groups);
    } else {
        let (words, tmp) = long;
        words.clear();
        words.extend(
            keys.iter()
                .enumerate()
                .map(|(p, &k)| (u64::from(k) << 32) | p as u64),
        );
        radix_sort(words, tmp);
        for (r, (&w, v)) in words.iter().zip(sorted.iter_mut()).enumerate() {
            *v = from_order_key((w >> 32) as u32);
            ranks[(w & 0xffff_ffff) as usize] = R::new(r);
        }
        record_ties(sorted, |r| (words[r] & 0xffff_ffff) as usize, ranks, groups);
    }
}

/// Appends the tie groups of a sorted line, (first rank, count) for runs of two or more
/// equal values, and points the ranks of all their pixels to the group's first rank: only
/// that target receives the group's mean, so the averaging writes one value per group.
fn record_ties<R: Rank>(
    sorted: &[f32],
    position: impl Fn(usize) -> usize,
    ranks: &mut [R],
    groups: &mut Vec<(u32, u32)>,
) {
    let nr = sorted.len();
    let mut r0 = 0;
    while r0 < nr {
        let mut r1 = r0 + 1;
        while r1 < nr && sorted[r1] == sorted[r0] {
            r1 += 1;
        }
        if r1 - r0 > 1 {
            groups.push((r0 as u32, (r1 - r0) as u32));
            for r in r0 + 1..r1 {
                ranks[position(r)] = R::new(r0);
            }
        }
        r0 = r1;
    }
}

/// One plane ranked once for every scale: the sorted lines (line-major: line l's quantile
/// function is contiguous), the tie groups of each line and the rank of every pixel.
pub(crate) struct SortedLines {
    lines: Lines,
    width: usize,
    height: usize,
    /// Distance between consecutive lines in `sorted` and in the target buffers: the line
    /// length padded by 16 samples, so that the same ranks of neighbouring lines do not all
    /// fall into the same few L1 cache sets (a 512-sample line is 2 KiB, a power of two).
    pitch: usize,
    /// `count` lines of `len` sorted values, `pitch` apart.
    sorted: Vec<f32>,
    /// Tie groups of two or more pixels, line by line: (first rank, number of ranks).
    groups: Vec<(u32, u32)>,
    /// Line l's groups are `groups[group_start[l]..group_start[l + 1]]`.
    group_start: Vec<usize>,
    /// Line-major ranks, so that the sort writes them in parallel and the scan's blocks of
    /// lines read them contiguously.
    ranks: Ranks,
}

/// Lines per parallel task of the sort and of the targets.
const LINES_PER_TASK: usize = 16;

impl SortedLines {
    /// An empty ranking, filled by [`Self::rank`] (its buffers are kept across frames).
    pub(crate) fn empty() -> Self {
        SortedLines {
            lines: Axis::Columns.lines(0, 0),
            width: 0,
            height: 0,
            pitch: 0,
            sorted: Vec::new(),
            groups: Vec::new(),
            group_start: Vec::new(),
            ranks: Ranks::Short(Vec::new()),
        }
    }

    /// Ranks every line of `plane` (finite samples).
    pub(crate) fn new(plane: &[f32], width: usize, height: usize, axis: Axis) -> Self {
        let mut s = Self::empty();
        s.rank(plane, width, height, axis);
        s
    }

    /// Ranks every line of `plane` (finite samples), reusing the buffers.
    pub(crate) fn rank(&mut self, plane: &[f32], width: usize, height: usize, axis: Axis) {
        let lines = axis.lines(width, height);
        let n = lines.count * lines.len;
        self.lines = lines;
        self.width = width;
        self.height = height;
        self.pitch = lines.len.next_multiple_of(16) + 16;
        self.sorted.resize(lines.count * self.pitch, 0.0);
        let per_task = match self.ranks.sized(n, lines.len <= 1 << 16) {
            Ranks::Short(r) => sort_lines(plane, lines, self.pitch, &mut self.sorted, r),
            Ranks::Long(r) => sort_lines(plane, lines, self.pitch, &mut self.sorted, r),
        };
        self.groups.clear();
        self.group_start.clear();
        self.group_start.push(0);
        for (g, counts) in per_task {
            self.groups.extend(g);
            for c in counts {
                let last = self.group_start[self.group_start.len() - 1];
                self.group_start.push(last + c);
            }
        }
    }

    /// The length of the target buffer [`Self::targets`] fills.
    pub(crate) fn buffer_len(&self) -> usize {
        self.sorted.len()
    }

    /// The targets `T_l[r]` of the consecutive lines `l0, l0 + 1, …` into `dsts` (one slice
    /// per line) for the half kernel `g`, the first rank of each tie group holding the mean of
    /// the group's targets.
    fn target_lines(&self, l0: usize, g: &[f32], dsts: &mut [&mut [f32]]) {
        let nl = self.lines.count;
        let taps: Vec<(usize, usize)> = (l0..l0 + dsts.len())
            .flat_map(|l| neighbour_pairs(l, g.len() - 1, nl))
            .collect();
        let groups: Vec<&[(u32, u32)]> = (l0..l0 + dsts.len())
            .map(|l| &self.groups[self.group_start[l]..self.group_start[l + 1]])
            .collect();
        let job = LineJob {
            sorted: &self.sorted,
            pitch: self.pitch,
            nr: self.lines.len,
            l0,
            g,
            taps: &taps,
            groups: &groups,
        };
        target_lines(&job, dsts);
    }

    /// Fills `buf` (line-major) with the midway targets `T_l[r]` for the half kernel `g`,
    /// the first rank of each tie group holding the mean of the group's targets (the other
    /// ranks of a group are read by no pixel).
    pub(crate) fn targets(&self, g: &[f32], buf: &mut [f32]) {
        let pitch = self.pitch;
        debug_assert_eq!(buf.len(), self.sorted.len());
        buf.par_chunks_mut(pitch * LINES_PER_TASK)
            .enumerate()
            .for_each(|(t, chunk)| {
                let mut dsts: Vec<&mut [f32]> = chunk.chunks_mut(pitch).collect();
                self.target_lines(t * LINES_PER_TASK, g, &mut dsts);
            });
    }

    /// Writes the specified plane (row-major) from a target buffer.
    pub(crate) fn render(&self, buf: &[f32], out: &mut [f32]) {
        match &self.ranks {
            Ranks::Short(r) => self.render_with(r, buf, out),
            Ranks::Long(r) => self.render_with(r, buf, out),
        }
    }

    fn render_with<R: Rank>(&self, ranks: &[R], buf: &[f32], out: &mut [f32]) {
        let (w, h, pitch) = (self.width, self.height, self.pitch);
        match self.lines.pos_stride {
            // Rows: pixel (i, p) reads rank (i, p) and target (i, rank), all in row i.
            1 => out.par_chunks_mut(w).enumerate().for_each(|(i, o)| {
                let (t, rk) = (&buf[i * pitch..][..w], &ranks[i * w..(i + 1) * w]);
                for (v, &r) in o.iter_mut().zip(rk) {
                    *v = t[r.get()];
                }
            }),
            // Columns: bands of rows, tiles of 16 columns, so that the ranks and targets read
            // (16 lines) stay in the L1 cache across the band.
            _ => {
                const ROWS: usize = 32;
                const TILE: usize = 16;
                out.par_chunks_mut(w * ROWS).enumerate().for_each(|(b, o)| {
                    let i0 = b * ROWS;
                    for j0 in (0..w).step_by(TILE) {
                        for (di, orow) in o.chunks_mut(w).enumerate() {
                            let i = i0 + di;
                            for (j, v) in
                                orow.iter_mut().enumerate().take(w.min(j0 + TILE)).skip(j0)
                            {
                                *v = buf[j * pitch + ranks[j * h + i].get()];
                            }
                        }
                    }
                });
            }
        }
    }

    /// TV-line of MIRE_s for every half kernel of `kernels` (at most [`GROUP`], each of two
    /// taps or more), without rendering any of them (thesis §4.3: the scan only needs
    /// TV(MIRE_s)).
    ///
    /// Line by line, the targets of all the scales are computed together (the pair sums
    /// `S_{l+k} + S_{l−k}` are shared) into one cache line per rank, so that each pixel's
    /// values at every scale are one gather; the differences with the previous line are
    /// summed at once. The per-scale operations are those of [`Self::targets`] and the sum is
    /// that of [`tv_line_plane`] on the rendered plane, term by term and in the same order, so
    /// the values are equal to it bit for bit, whatever the thread count.
    pub(crate) fn tv_scan(&self, kernels: &[Vec<f32>], scratch: &mut Vec<ScanScratch>) -> Vec<f64> {
        match &self.ranks {
            Ranks::Short(r) => self.tv_scan_with(r, kernels, scratch),
            Ranks::Long(r) => self.tv_scan_with(r, kernels, scratch),
        }
    }

    fn tv_scan_with<R: Rank>(
        &self,
        ranks: &[R],
        kernels: &[Vec<f32>],
        scratch: &mut Vec<ScanScratch>,
    ) -> Vec<f64> {
        debug_assert!(kernels.len() <= GROUP && kernels.iter().all(|g| g.len() > 1));
        let (nl, nr) = (self.lines.count, self.lines.len);
        let diffs = nl - 1;
        // Task t owns the differences `span t..` (whole runs of TV_RUN) and returns the f64
        // total of each of its runs, per scale; the runs are added in order, so the split,
        // sized to the thread count (each task computes one line more than it owns, and
        // keeps buffers of three lines), does not change the result.
        let runs = diffs.div_ceil(TV_RUN);
        let span =
            runs.div_ceil(runs.min(TASKS_PER_THREAD * rayon::current_num_threads())) * TV_RUN;
        let tasks = diffs.div_ceil(span);
        if scratch.len() < tasks {
            scratch.resize_with(tasks, ScanScratch::default);
        }
        let per_task: Vec<Vec<[f64; GROUP]>> = scratch[..tasks]
            .par_iter_mut()
            .enumerate()
            .map(|(t, sc)| {
                let (d0, d1) = (t * span, ((t + 1) * span).min(diffs));
                sc.slot.resize(nr, Lanes::default());
                sc.prev.resize(nr, Lanes::default());
                sc.acc.clear();
                sc.acc.resize(nr, Lanes::default());
                self.multi_targets(d0, kernels, sc);
                for (p, &r) in sc.prev.iter_mut().zip(&ranks[d0 * nr..][..nr]) {
                    *p = sc.slot[r.get()];
                }
                let mut totals = Vec::with_capacity((d1 - d0).div_ceil(TV_RUN));
                for l in d0 + 1..=d1 {
                    self.multi_targets(l, kernels, sc);
                    let ScanScratch {
                        slot, prev, acc, ..
                    } = sc;
                    let rk = &ranks[l * nr..][..nr];
                    for ((pv, a), &r) in prev.iter_mut().zip(acc.iter_mut()).zip(rk) {
                        let v = slot[r.get()];
                        for s in 0..GROUP {
                            a.0[s] += (v.0[s] - pv.0[s]).abs();
                        }
                        *pv = v;
                    }
                    // Difference l − 1 ends a run.
                    if l % TV_RUN == 0 || l == diffs {
                        let mut total = [0.0f64; GROUP];
                        for a in acc.iter_mut() {
                            for s in 0..GROUP {
                                total[s] += f64::from(a.0[s]);
                            }
                            *a = Lanes::default();
                        }
                        totals.push(total);
                    }
                }
                totals
            })
            .collect();
        let mut tv = vec![0.0f64; kernels.len()];
        for total in per_task.iter().flatten() {
            for (t, &v) in tv.iter_mut().zip(total) {
                *t += v;
            }
        }
        tv
    }

    /// The targets of line `l` for every kernel of `kernels` into `sc.slot` (lane s of rank r
    /// is `T_l[r]` at scale s), tie groups averaged.
    fn multi_targets(&self, l: usize, kernels: &[Vec<f32>], sc: &mut ScanScratch) {
        let nl = self.lines.count;
        let n = kernels.iter().map(|g| g.len() - 1).max().unwrap_or(0);
        sc.taps.clear();
        sc.taps.extend(neighbour_pairs(l, n, nl));
        let job = ScalesJob {
            sorted: &self.sorted,
            pitch: self.pitch,
            nr: self.lines.len,
            l,
            kernels,
            taps: &sc.taps,
        };
        run_kernel(Kernel::Scales(&job, &mut sc.pairs, &mut sc.slot));
        let groups = &self.groups[self.group_start[l]..self.group_start[l + 1]];
        average_tie_lanes(groups, &mut sc.slot);
    }
}

/// The number of scales the fused scan computes together: the targets of one rank at every
/// scale fill one 64-byte cache line, so one gather per pixel reads them all.
pub(crate) const GROUP: usize = 16;
/// Tasks per thread of the fused scan (load balance against one redundant line per task).
const TASKS_PER_THREAD: usize = 4;

/// The targets of one rank at the [`GROUP`] scales of a scan (one cache line).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(64))]
pub(crate) struct Lanes([f32; GROUP]);

/// Per-task buffers of the fused scan, kept across frames by [`MireContext`].
#[derive(Default)]
pub(crate) struct ScanScratch {
    /// The mirrored neighbour lines `(l + k, l − k)` of the current line.
    taps: Vec<(usize, usize)>,
    /// The pair sums of a block of ranks.
    pairs: Vec<f32>,
    /// The targets of the current line.
    slot: Vec<Lanes>,
    /// The rendered values of the previous line, per position.
    prev: Vec<Lanes>,
    /// The running f32 sums of the current run of differences, per position.
    acc: Vec<Lanes>,
}

/// The tie groups of a block of lines and the number of groups of each of its lines.
type BlockTies = (Vec<(u32, u32)>, Vec<usize>);

/// Sorts every line of `plane` into `sorted` and `ranks` (line-major), in parallel blocks of
/// lines; returns each block's tie groups and the number of groups of each of its lines.
fn sort_lines<R: Rank>(
    plane: &[f32],
    lines: Lines,
    pitch: usize,
    sorted: &mut [f32],
    ranks: &mut [R],
) -> Vec<BlockTies> {
    let nr = lines.len;
    sorted
        .par_chunks_mut(pitch * LINES_PER_TASK)
        .zip(ranks.par_chunks_mut(nr * LINES_PER_TASK))
        .enumerate()
        .map_init(SortScratch::default, |scratch, (t, (chunk, rk))| {
            let nq = rk.len() / nr;
            let l0 = t * LINES_PER_TASK;
            let keys = &mut scratch.keys;
            keys.resize(nq * nr, 0);
            let at =
                |q: usize, p: usize| plane[(l0 + q) * lines.line_stride + p * lines.pos_stride];
            if lines.pos_stride == 1 {
                for q in 0..nq {
                    for p in 0..nr {
                        keys[q * nr + p] = order_key(at(q, p));
                    }
                }
            } else {
                // Column lines: each image row contributes a contiguous run of `nq` samples.
                for p in 0..nr {
                    for q in 0..nq {
                        keys[q * nr + p] = order_key(at(q, p));
                    }
                }
            }
            let mut groups = Vec::new();
            let mut counts = Vec::with_capacity(nq);
            for q in 0..nq {
                let before = groups.len();
                sort_line(
                    &scratch.keys[q * nr..(q + 1) * nr],
                    &mut chunk[q * pitch..q * pitch + nr],
                    &mut rk[q * nr..(q + 1) * nr],
                    &mut groups,
                    &mut scratch.short,
                    &mut scratch.long,
                );
                counts.push(groups.len() - before);
            }
            (groups, counts)
        })
        .collect()
}

/// For each line l = l0 + q: `dsts[q][r] = g[0] S_l[r] + Σ_{k=1..n} g[k] (S_{l+k}[r] + S_{l−k}[r])`
/// with the mirrored line indices `taps[q n + k − 1] = (l + k, l − k)` (thesis Part II §4.3,
/// step 2), then the ranks of each tie group `groups[q]` = (first rank, count) replaced by
/// the mean of their targets (step 3).
fn target_lines(job: &LineJob<'_>, dsts: &mut [&mut [f32]]) {
    run_kernel(Kernel::Lines(job, dsts));
}

/// One call of a target kernel: a run of lines at one scale, or one line at a group of
/// scales.
enum Kernel<'j, 'a, 'd, 'e> {
    /// [`convolve_lines`] and the tie means of each line.
    Lines(&'j LineJob<'a>, &'d mut [&'e mut [f32]]),
    /// [`convolve_scales`]: the job, the pair-sum buffer and the line's targets.
    Scales(&'j ScalesJob<'a>, &'d mut Vec<f32>, &'d mut [Lanes]),
}

/// Runs a target kernel at the process' [`simd::level`](crate::simd::level) (detected once,
/// not per call): the AVX2 build where the CPU has it, eight lanes instead of four and without
/// FMA, so every lane performs the very operations of the portable build in the same order
/// and both give the same bits (tested).
fn run_kernel(kernel: Kernel<'_, '_, '_, '_>) {
    run_kernel_at(crate::simd::level(), kernel);
}

/// Runs a target kernel in the build `level`; returns the build that ran (the portable one
/// when AVX2 is asked for on a CPU without it).
fn run_kernel_at(level: SimdLevel, kernel: Kernel<'_, '_, '_, '_>) -> SimdLevel {
    #[cfg(target_arch = "x86_64")]
    if level == SimdLevel::Avx2 && crate::simd::avx2_available() {
        // SAFETY: `run_kernel_avx2` only needs AVX2, which the CPU was found to have.
        #[allow(unsafe_code)]
        unsafe {
            run_kernel_avx2(kernel);
        }
        return SimdLevel::Avx2;
    }
    let _ = level;
    run_kernel_portable(kernel);
    SimdLevel::Portable
}

/// [`run_kernel`] for any CPU.
fn run_kernel_portable(kernel: Kernel<'_, '_, '_, '_>) {
    match kernel {
        Kernel::Lines(job, dsts) => job.run::<32>(dsts),
        Kernel::Scales(job, pairs, slot) => {
            convolve_scales::<16>(job, pairs, slot, transpose_tile::<16>)
        }
    }
}

/// [`run_kernel`] compiled for AVX2 (no FMA: no contraction, identical results).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn run_kernel_avx2(kernel: Kernel<'_, '_, '_, '_>) {
    match kernel {
        Kernel::Lines(job, dsts) => job.run::<64>(dsts),
        // The closure inherits AVX2, so the shuffles are safe to call in it.
        Kernel::Scales(job, pairs, slot) => {
            convolve_scales::<32>(job, pairs, slot, |tile, out| transpose_tile_avx2(tile, out))
        }
    }
}

/// The inputs of [`target_lines`] for a run of consecutive lines `l0, l0 + 1, …`.
struct LineJob<'a> {
    /// The sorted lines, `pitch` apart.
    sorted: &'a [f32],
    pitch: usize,
    /// Samples per line.
    nr: usize,
    l0: usize,
    /// The half kernel.
    g: &'a [f32],
    /// `taps[q n + k − 1] = (l + k, l − k)`, mirrored.
    taps: &'a [(usize, usize)],
    /// The tie groups of each line.
    groups: &'a [&'a [(u32, u32)]],
}

impl LineJob<'_> {
    /// The weighted sums in blocks of `B` ranks, then the tie means.
    #[inline(always)]
    fn run<const B: usize>(&self, dsts: &mut [&mut [f32]]) {
        convolve_lines::<B>(self, dsts);
        for (gr, dst) in self.groups.iter().zip(dsts.iter_mut()) {
            average_ties(gr, dst);
        }
    }
}

/// The inputs of [`convolve_scales`]: one line at up to [`GROUP`] scales.
struct ScalesJob<'a> {
    /// The sorted lines, `pitch` apart.
    sorted: &'a [f32],
    pitch: usize,
    /// Samples per line.
    nr: usize,
    /// The line.
    l: usize,
    /// The half kernels, each of two taps or more.
    kernels: &'a [Vec<f32>],
    /// `taps[k − 1] = (l + k, l − k)`, mirrored, up to the longest kernel.
    taps: &'a [(usize, usize)],
}

/// The targets of line l at every scale of `job`: `slot[r].0[s]` gets exactly the value
/// [`convolve_lines`] computes for rank r with kernel s (the same operations in the same
/// order), but the pair sums `S_{l+k}[r] + S_{l−k}[r]` of a block of `B` ranks are computed
/// once for all the scales, and the neighbouring lines are read once.
/// `store` writes a block of targets, scale-major (`tile[s][t]`: scale s, rank r0 + t), into
/// the rank-major `slot[r0..r0 + B]`: a transposition, plain or in AVX2 shuffles.
#[inline(always)]
fn convolve_scales<const B: usize>(
    job: &ScalesJob<'_>,
    pairs: &mut Vec<f32>,
    slot: &mut [Lanes],
    store: impl Fn(&[[f32; B]; GROUP], &mut [Lanes]),
) {
    let ScalesJob {
        sorted,
        pitch,
        nr,
        l,
        kernels,
        taps,
    } = *job;
    pairs.resize(taps.len() * B, 0.0);
    let full = nr - nr % B;
    let centre = &sorted[l * pitch..][..nr];
    for r0 in (0..full).step_by(B) {
        let (pair_blocks, _) = pairs.as_chunks_mut::<B>();
        for (p, &(ia, ib)) in pair_blocks.iter_mut().zip(taps) {
            let a = &sorted[ia * pitch + r0..][..B];
            let b = &sorted[ib * pitch + r0..][..B];
            // A local array: written straight into `p`, the sums were not vectorised.
            let mut sum = [0.0f32; B];
            for t in 0..B {
                sum[t] = a[t] + b[t];
            }
            *p = sum;
        }
        let c = &centre[r0..r0 + B];
        let mut tile = [[0.0f32; B]; GROUP];
        for (row, g) in tile.iter_mut().zip(kernels) {
            let mut acc = [0.0f32; B];
            for t in 0..B {
                acc[t] = g[0] * c[t];
            }
            for (&gk, p) in g[1..].iter().zip(pair_blocks.iter()) {
                for t in 0..B {
                    acc[t] += gk * p[t];
                }
            }
            *row = acc;
        }
        store(&tile, &mut slot[r0..r0 + B]);
    }
    for r in full..nr {
        for (s, g) in kernels.iter().enumerate() {
            let mut acc = g[0] * centre[r];
            for (&gk, &(ia, ib)) in g[1..].iter().zip(taps) {
                acc += gk * (sorted[ia * pitch + r] + sorted[ib * pitch + r]);
            }
            slot[r].0[s] = acc;
        }
    }
}

/// `out[t].0[s] = tile[s][t]`, lane by lane.
#[inline(always)]
fn transpose_tile<const B: usize>(tile: &[[f32; B]; GROUP], out: &mut [Lanes]) {
    for (t, o) in out.iter_mut().enumerate().take(B) {
        for s in 0..GROUP {
            o.0[s] = tile[s][t];
        }
    }
}

/// [`transpose_tile`] in 8x8 blocks of AVX2 shuffles (data movement only: the same bits).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn transpose_tile_avx2<const B: usize>(tile: &[[f32; B]; GROUP], out: &mut [Lanes]) {
    use std::arch::x86_64::{
        __m256, _mm256_permute2f128_ps, _mm256_shuffle_ps, _mm256_unpackhi_ps, _mm256_unpacklo_ps,
    };
    const { assert!(B.is_multiple_of(8)) };
    for c in 0..B / 8 {
        for h in 0..GROUP / 8 {
            let row =
                |i: usize| -> __m256 { bytemuck::cast(tile[h * 8 + i].as_chunks::<8>().0[c]) };
            let r: [__m256; 8] = std::array::from_fn(row);
            // Interleave pairs of rows, then pairs of pairs, then swap 128-bit halves.
            let t0 = _mm256_unpacklo_ps(r[0], r[1]);
            let t1 = _mm256_unpackhi_ps(r[0], r[1]);
            let t2 = _mm256_unpacklo_ps(r[2], r[3]);
            let t3 = _mm256_unpackhi_ps(r[2], r[3]);
            let t4 = _mm256_unpacklo_ps(r[4], r[5]);
            let t5 = _mm256_unpackhi_ps(r[4], r[5]);
            let t6 = _mm256_unpacklo_ps(r[6], r[7]);
            let t7 = _mm256_unpackhi_ps(r[6], r[7]);
            let u0 = _mm256_shuffle_ps::<0x44>(t0, t2);
            let u1 = _mm256_shuffle_ps::<0xee>(t0, t2);
            let u2 = _mm256_shuffle_ps::<0x44>(t1, t3);
            let u3 = _mm256_shuffle_ps::<0xee>(t1, t3);
            let u4 = _mm256_shuffle_ps::<0x44>(t4, t6);
            let u5 = _mm256_shuffle_ps::<0xee>(t4, t6);
            let u6 = _mm256_shuffle_ps::<0x44>(t5, t7);
            let u7 = _mm256_shuffle_ps::<0xee>(t5, t7);
            let cols = [
                _mm256_permute2f128_ps::<0x20>(u0, u4),
                _mm256_permute2f128_ps::<0x20>(u1, u5),
                _mm256_permute2f128_ps::<0x20>(u2, u6),
                _mm256_permute2f128_ps::<0x20>(u3, u7),
                _mm256_permute2f128_ps::<0x31>(u0, u4),
                _mm256_permute2f128_ps::<0x31>(u1, u5),
                _mm256_permute2f128_ps::<0x31>(u2, u6),
                _mm256_permute2f128_ps::<0x31>(u3, u7),
            ];
            for (t, col) in cols.into_iter().enumerate() {
                let v: [f32; 8] = bytemuck::cast(col);
                out[c * 8 + t].0[h * 8..h * 8 + 8].copy_from_slice(&v);
            }
        }
    }
}

/// [`average_ties`] for every scale of a line's targets: the same f64 sums in rank order.
fn average_tie_lanes(groups: &[(u32, u32)], slot: &mut [Lanes]) {
    for &(r0, len) in groups {
        let (r0, r1) = (r0 as usize, (r0 + len) as usize);
        // −0.0: the neutral element `Sum for f64` starts from.
        let mut sum = [-0.0f64; GROUP];
        for v in &slot[r0..r1] {
            for s in 0..GROUP {
                sum[s] += f64::from(v.0[s]);
            }
        }
        for s in 0..GROUP {
            slot[r0].0[s] = (sum[s] / f64::from(len)) as f32;
        }
    }
}

/// Puts the mean of the targets of each tie group `(first rank, count)` at its first rank
/// (an f64 sum in rank order divided by the count, as the core's `Ranking::specify_with`);
/// the pixels of the group all point to that rank (see [`record_ties`]).
#[inline(always)]
fn average_ties(groups: &[(u32, u32)], dst: &mut [f32]) {
    for &(r0, len) in groups {
        let sum: f64 = dst[r0 as usize..(r0 + len) as usize]
            .iter()
            .map(|&v| f64::from(v))
            .sum();
        dst[r0 as usize] = (sum / f64::from(len)) as f32;
    }
}

/// The weighted sums of [`target_lines`], line by line: a block of `B` ranks stays in
/// registers over all taps while the input lines stream through in order (the hardware
/// prefetchers follow them; looping over the lines of a block inside each rank block was
/// measured slower). The block size changes the speed, not the operations of any one rank.
#[inline(always)]
fn convolve_lines<const B: usize>(job: &LineJob<'_>, dsts: &mut [&mut [f32]]) {
    let LineJob {
        sorted,
        pitch,
        nr,
        l0,
        g,
        taps,
        ..
    } = *job;
    let n = g.len() - 1;
    let full = nr - nr % B;
    for (q, dst) in dsts.iter_mut().enumerate() {
        let taps = &taps[q * n..(q + 1) * n];
        for r0 in (0..full).step_by(B) {
            let c = &sorted[(l0 + q) * pitch + r0..][..B];
            let mut acc = [0.0f32; B];
            for t in 0..B {
                acc[t] = g[0] * c[t];
            }
            for (&gk, &(ia, ib)) in g[1..].iter().zip(taps) {
                let a = &sorted[ia * pitch + r0..][..B];
                let b = &sorted[ib * pitch + r0..][..B];
                for t in 0..B {
                    acc[t] += gk * (a[t] + b[t]);
                }
            }
            dst[r0..r0 + B].copy_from_slice(&acc);
        }
    }
    for (q, dst) in dsts.iter_mut().enumerate() {
        let l = l0 + q;
        for r in full..nr {
            let mut acc = g[0] * sorted[l * pitch + r];
            for (&gk, &(ia, ib)) in g[1..].iter().zip(&taps[q * n..(q + 1) * n]) {
                acc += gk * (sorted[ia * pitch + r] + sorted[ib * pitch + r]);
            }
            dst[r] = acc;
        }
    }
}

/// The rankings of every plane of an image and the target buffers of the scan: everything
/// MIRE allocates, kept across frames by video NUC (no per-frame allocation but the output).
#[derive(Default)]
pub struct MireContext {
    sorted: Vec<SortedLines>,
    buffers: Vec<Vec<f32>>,
    scan: Vec<ScanScratch>,
}

impl std::fmt::Debug for MireContext {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "MireContext({} planes)", self.sorted.len())
    }
}

impl MireContext {
    /// An empty context; its buffers grow to the first image's size.
    pub fn new() -> Self {
        Self::default()
    }

    /// Ranks every plane of `image` along `axis`, reusing the buffers.
    fn rank(&mut self, image: &Image, axis: Axis) {
        let ch = image.channels();
        self.sorted.truncate(ch);
        while self.sorted.len() < ch {
            self.sorted.push(SortedLines::empty());
        }
        self.buffers.resize_with(ch, Vec::new);
        for c in 0..ch {
            let s = &mut self.sorted[c];
            s.rank(image.plane(c), image.width(), image.height(), axis);
            self.buffers[c].resize(s.buffer_len(), 0.0);
        }
    }

    /// [`mire`] with this context's buffers.
    pub fn mire(&mut self, image: &Image, config: &MireConfig) -> Result<MireResult> {
        check_input(image, config.axis)?;
        if !(config.margin.is_finite() && (0.0..1.0).contains(&config.margin)) {
            return Err(NucError::param(
                "margin",
                format!("{}: use a relative decrease in 0..1", config.margin),
            ));
        }
        let scales = config.scale.scales()?;
        let (w, h, axis) = (image.width(), image.height(), config.axis);
        self.rank(image, axis);
        let tv_before = tv_line(image, axis);
        // s = 0 (and s < 1/4, a one-tap kernel) is the identity, whose TV is the input's; the
        // other scales are scanned GROUP at a time, their TV summed over the planes in order.
        let mut tv_by_s: Vec<(f64, f64)> = scales.iter().map(|&s| (s, tv_before)).collect();
        let scanned: Vec<(usize, Vec<f32>)> = scales
            .iter()
            .enumerate()
            .map(|(i, &s)| (i, gaussian_weights(s)))
            .filter(|(_, g)| g.len() > 1)
            .collect();
        for group in scanned.chunks(GROUP) {
            let kernels: Vec<Vec<f32>> = group.iter().map(|(_, g)| g.clone()).collect();
            let mut tv = vec![0.0f64; kernels.len()];
            for sl in &self.sorted {
                for (t, v) in tv.iter_mut().zip(sl.tv_scan(&kernels, &mut self.scan)) {
                    *t += v;
                }
            }
            for (&(i, _), v) in group.iter().zip(tv) {
                tv_by_s[i].1 = v;
            }
        }
        // Strictly smaller: ties go to the smaller scale (s = 0 on a constant image).
        let (mut s_star, mut tv_after) = tv_by_s
            .iter()
            .copied()
            .reduce(|best, cur| if cur.1 < best.1 { cur } else { best })
            .ok_or_else(|| NucError::param("s", "no scale to try"))?;
        let mut g = gaussian_weights(s_star);
        if g.len() > 1 {
            if let Some(s0) = margin_keeps_identity(&tv_by_s, tv_after, tv_before, config.margin) {
                (s_star, tv_after, g) = (s0, tv_before, vec![1.0]);
            }
        }
        // Only MIRE_{s*} is rendered (its targets again: one scale of the scan's work).
        let planes = (0..image.channels())
            .map(|c| {
                if g.len() == 1 {
                    image.plane(c).to_vec()
                } else {
                    let mut out = vec![0.0; w * h];
                    self.sorted[c].targets(&g, &mut self.buffers[c]);
                    self.sorted[c].render(&self.buffers[c], &mut out);
                    out
                }
            })
            .collect();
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

    /// [`mire_at`] with this context's buffers.
    pub fn mire_at(&mut self, image: &Image, axis: Axis, s: f64) -> Result<Image> {
        check_input(image, axis)?;
        Scale::Fixed(s).scales()?;
        let (w, h) = (image.width(), image.height());
        let g = gaussian_weights(s);
        if g.len() == 1 {
            return Ok(image.clone());
        }
        self.rank(image, axis);
        let mut planes = Vec::with_capacity(image.channels());
        for c in 0..image.channels() {
            let mut out = vec![0.0; w * h];
            self.sorted[c].targets(&g, &mut self.buffers[c]);
            self.sorted[c].render(&self.buffers[c], &mut out);
            planes.push(out);
        }
        Ok(Image::new(w, h, planes)?)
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
/// The scan computes TV(MIRE_s) straight from the targets and the ranks and renders only
/// MIRE_{s*}. Fails on non-finite samples and on images with fewer than two lines along the
/// axis.
pub fn mire(image: &Image, config: &MireConfig) -> Result<MireResult> {
    MireContext::new().mire(image, config)
}

/// MIRE at one given scale, without the TV-line figures: the fast path of video NUC, where
/// the scale is frozen and nothing else is reported.
pub fn mire_at(image: &Image, axis: Axis, s: f64) -> Result<Image> {
    MireContext::new().mire_at(image, axis, s)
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
                ..MireConfig::default()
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
                ..MireConfig::default()
            };
            let got = mire(&im, &cfg).unwrap();
            assert_eq!(got.image.plane(0), reference(&im, s).as_slice(), "s = {s}");
        }
        let narrow = Image::grey(3, 4, (0..12).map(|v| v as f32).collect()).unwrap();
        let cfg = MireConfig {
            axis: Axis::Columns,
            scale: Scale::Fixed(3.0),
            ..MireConfig::default()
        };
        assert_eq!(
            mire(&narrow, &cfg).unwrap().image.plane(0),
            reference(&narrow, 3.0).as_slice()
        );
    }

    /// A 16-bit-like frame with stripes and ties, `w` x `h`.
    fn striped(w: usize, h: usize, levels: usize) -> Image {
        let data = (0..w * h)
            .map(|i| {
                let (x, y) = (i % w, i / w);
                (17000 + ((x * 37 + y * 11 + (x * y) % 7) % levels) + 3 * (x % 5)) as f32
            })
            .collect();
        Image::grey(w, h, data).unwrap()
    }

    #[test]
    fn fused_tv_equals_the_tv_of_the_rendered_image() {
        // Line counts around the runs of 8 differences and the tasks of 32 (full, a remainder,
        // a single run), both axes.
        for (w, h) in [
            (130, 40),
            (129, 33),
            (65, 17),
            (200, 70),
            (3, 5),
            (2, 2),
            (9, 2),
            (2, 9),
        ] {
            let img = striped(w, h, 300);
            for axis in [Axis::Columns, Axis::Rows] {
                let plane = img.plane(0);
                let sl = SortedLines::new(plane, w, h, axis);
                let mut buf = vec![0.0; sl.buffer_len()];
                let mut out = vec![0.0; w * h];
                let scales = [0.5, 1.0, 3.5, 8.0];
                let kernels: Vec<Vec<f32>> = scales.iter().map(|&s| gaussian_weights(s)).collect();
                let tvs = sl.tv_scan(&kernels, &mut Vec::new());
                for (&s, &tv) in scales.iter().zip(&tvs) {
                    let g = gaussian_weights(s);
                    sl.targets(&g, &mut buf);
                    sl.render(&buf, &mut out);
                    let direct = tv_line_plane(&out, w, h, axis);
                    // The same terms in the same order: equal, not just close.
                    assert_eq!(tv, direct, "{w}x{h} {axis} s = {s}");
                    assert!((tv - direct).abs() <= 1e-9 * direct.abs());
                    let mut again = vec![0.0; w * h];
                    let mut scan = MireScan::new(&img, axis);
                    scan.apply(0, plane, s, &mut again);
                    assert_eq!(again, out);
                }
                let cfg = MireConfig {
                    axis,
                    scale: Scale::default(),
                    ..MireConfig::default()
                };
                let r = mire(&img, &cfg).unwrap();
                assert_eq!(tv_line(&r.image, axis), r.tv_after);
                for &(s, tv) in &r.tv_by_s {
                    let one = mire_at(&img, axis, s).unwrap();
                    assert_eq!(tv_line(&one, axis), tv, "{w}x{h} {axis} s = {s}");
                }
            }
        }
    }

    #[test]
    fn rows_equal_columns_of_the_transpose() {
        let img = striped(70, 45, 200);
        let t = img.transpose();
        for s in [0.0, 1.5, 6.0] {
            let rows = mire_at(&t, Axis::Rows, s).unwrap();
            let cols = mire_at(&img, Axis::Columns, s).unwrap();
            assert_eq!(rows, cols.transpose(), "s = {s}");
        }
        let cfg = |axis| MireConfig {
            axis,
            scale: Scale::default(),
            ..MireConfig::default()
        };
        let (r, c) = (
            mire(&t, &cfg(Axis::Rows)).unwrap(),
            mire(&img, &cfg(Axis::Columns)).unwrap(),
        );
        assert_eq!(r.s_star, c.s_star);
        assert_eq!(r.image, c.image.transpose());
    }

    /// True when the AVX2 build can be tested here. A CPU without AVX2 fails the test that
    /// asks, unless `PHOTONLAB_ALLOW_NO_AVX2=1`: then the skip is written straight to standard
    /// error (past the test harness' capture) with a `PHOTONLAB-SKIPPED` tag to count.
    fn avx2_or_skip(test: &str) -> bool {
        if crate::simd::avx2_available() {
            return true;
        }
        if std::env::var("PHOTONLAB_ALLOW_NO_AVX2").as_deref() == Ok("1") {
            use std::io::Write;
            let _ = writeln!(
                std::io::stderr(),
                "PHOTONLAB-SKIPPED {test}: this CPU has no AVX2 (PHOTONLAB_ALLOW_NO_AVX2=1)"
            );
            return false;
        }
        panic!(
            "{test}: this CPU has no AVX2, so the AVX2 kernels cannot be compared with the \
             portable ones; set PHOTONLAB_ALLOW_NO_AVX2=1 to skip (the skip is printed)"
        );
    }

    /// The line kernel's targets of every line of `sl` at scale `s`, in the build `level`;
    /// returns them with the build that ran.
    fn line_targets_at(sl: &SortedLines, s: f64, level: SimdLevel) -> (Vec<f32>, SimdLevel) {
        let g = gaussian_weights(s);
        let n = g.len() - 1;
        let count = sl.lines.count;
        let taps: Vec<(usize, usize)> = (0..count)
            .flat_map(|l| neighbour_pairs(l, n, count))
            .collect();
        let groups: Vec<&[(u32, u32)]> = (0..count)
            .map(|l| &sl.groups[sl.group_start[l]..sl.group_start[l + 1]])
            .collect();
        let mut out = vec![0.0f32; count * sl.pitch];
        let mut dsts: Vec<&mut [f32]> = out.chunks_mut(sl.pitch).collect();
        let job = LineJob {
            sorted: &sl.sorted,
            pitch: sl.pitch,
            nr: sl.lines.len,
            l0: 0,
            g: &g,
            taps: &taps,
            groups: &groups,
        };
        let ran = run_kernel_at(level, Kernel::Lines(&job, &mut dsts));
        (out, ran)
    }

    #[test]
    fn the_portable_line_kernel_is_the_direct_definition() {
        // 77 ranks: two full blocks of 32 (portable) and a remainder; ties everywhere.
        let img = striped(90, 77, 500);
        let sl = SortedLines::new(img.plane(0), 90, 77, Axis::Columns);
        for s in [0.5, 2.0, 8.0] {
            let (targets, ran) = line_targets_at(&sl, s, SimdLevel::Portable);
            assert_eq!(ran, SimdLevel::Portable);
            let mut out = vec![0.0; 90 * 77];
            sl.render(&targets, &mut out);
            assert_eq!(out, reference(&img, s), "s = {s}");
        }
    }

    #[test]
    fn avx2_and_portable_targets_agree_bit_for_bit() {
        if !avx2_or_skip("avx2_and_portable_targets_agree_bit_for_bit") {
            return;
        }
        // 77 ranks: one full block of 64 (AVX2), two of 32 (portable) and remainders.
        for axis in [Axis::Columns, Axis::Rows] {
            let img = striped(90, 77, 500);
            let sl = SortedLines::new(img.plane(0), 90, 77, axis);
            for s in [0.5, 2.0, 8.0] {
                let (portable, p) = line_targets_at(&sl, s, SimdLevel::Portable);
                let (avx2, a) = line_targets_at(&sl, s, SimdLevel::Avx2);
                assert_eq!((p, a), (SimdLevel::Portable, SimdLevel::Avx2));
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&portable), bits(&avx2), "{axis} s = {s}");
            }
        }
    }

    #[test]
    fn the_scales_kernel_gives_the_targets_of_each_scale() {
        // 77 ranks: two full blocks of 32 (AVX2), four of 16 (portable) and a remainder.
        let mut levels = vec![SimdLevel::Portable];
        if avx2_or_skip("the_scales_kernel_gives_the_targets_of_each_scale (AVX2 part)") {
            levels.push(SimdLevel::Avx2);
        }
        for axis in [Axis::Columns, Axis::Rows] {
            let img = striped(90, 77, 500);
            let sl = SortedLines::new(img.plane(0), 90, 77, axis);
            let nr = sl.lines.len;
            let scales = [0.5, 1.0, 2.0, 3.5, 8.0, 30.0];
            let kernels: Vec<Vec<f32>> = scales.iter().map(|&s| gaussian_weights(s)).collect();
            let mut bufs: Vec<Vec<f32>> = Vec::new();
            for g in &kernels {
                let mut buf = vec![0.0; sl.buffer_len()];
                sl.targets(g, &mut buf);
                bufs.push(buf);
            }
            let mut sc = ScanScratch::default();
            sc.slot.resize(nr, Lanes::default());
            for l in 0..sl.lines.count {
                sl.multi_targets(l, &kernels, &mut sc);
                for (s, buf) in bufs.iter().enumerate() {
                    for r in 0..nr {
                        assert_eq!(
                            sc.slot[r].0[s].to_bits(),
                            buf[l * sl.pitch + r].to_bits(),
                            "{axis} line {l} rank {r} s = {}",
                            scales[s]
                        );
                    }
                }
                // Each build, called explicitly, gives the bits of the per-scale line kernel.
                let job = ScalesJob {
                    sorted: &sl.sorted,
                    pitch: sl.pitch,
                    nr,
                    l,
                    kernels: &kernels,
                    taps: &sc.taps,
                };
                for &level in &levels {
                    let mut slot = vec![Lanes::default(); nr];
                    let mut pairs = Vec::new();
                    let ran = run_kernel_at(level, Kernel::Scales(&job, &mut pairs, &mut slot));
                    assert_eq!(ran, level);
                    let groups = &sl.groups[sl.group_start[l]..sl.group_start[l + 1]];
                    average_tie_lanes(groups, &mut slot);
                    for (s, buf) in bufs.iter().enumerate() {
                        for r in 0..nr {
                            assert_eq!(
                                slot[r].0[s].to_bits(),
                                buf[l * sl.pitch + r].to_bits(),
                                "{level} {axis} line {l} rank {r} s = {}",
                                scales[s]
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn scans_of_many_scales_take_several_groups() {
        // 41 scales: three groups of the fused scan; each TV is that of the rendered image.
        let img = striped(50, 30, 400);
        let cfg = MireConfig {
            scale: Scale::Auto {
                s_max: 10.0,
                s_step: 0.25,
            },
            margin: 0.0,
            ..MireConfig::default()
        };
        let r = mire(&img, &cfg).unwrap();
        assert_eq!(r.tv_by_s.len(), 41);
        for &(s, tv) in &r.tv_by_s {
            let one = mire_at(&img, Axis::Columns, s).unwrap();
            assert_eq!(tv_line(&one, Axis::Columns), tv, "s = {s}");
        }
        let best = r.tv_by_s.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        assert_eq!(r.tv_after, best);
        assert!(r.tv_after < r.tv_before);
    }

    #[test]
    fn wide_keys_and_long_lines_take_the_general_sort() {
        // Float data with many exponents (keys wider than 16 bits) and negative values.
        let data: Vec<f32> = (0..23 * 19)
            .map(|i| ((i * 7919) % 1013) as f32 * 0.37 - 150.0 + (i % 3) as f32 * 1e-3)
            .collect();
        let img = Image::grey(23, 19, data).unwrap();
        for s in [0.5, 2.5] {
            let cfg = MireConfig {
                axis: Axis::Columns,
                scale: Scale::Fixed(s),
                ..MireConfig::default()
            };
            assert_eq!(
                mire(&img, &cfg).unwrap().image.plane(0),
                reference(&img, s).as_slice()
            );
        }
        // A line longer than 65536 samples: u32 ranks.
        let long =
            Image::grey(3, 70_000, (0..210_000).map(|i| (i % 4099) as f32).collect()).unwrap();
        let r = mire_at(&long, Axis::Columns, 1.0).unwrap();
        assert_eq!(r, reference_image(&long, 1.0));
        // The fused scan on u32 ranks: each TV is that of the rendered image.
        let cfg = MireConfig {
            scale: Scale::Auto {
                s_max: 1.0,
                s_step: 0.5,
            },
            ..MireConfig::default()
        };
        let scan = mire(&long, &cfg).unwrap();
        for &(s, tv) in &scan.tv_by_s[1..] {
            assert_eq!(
                tv_line(&mire_at(&long, Axis::Columns, s).unwrap(), Axis::Columns),
                tv
            );
        }
    }

    #[test]
    fn the_scan_of_a_colour_image_adds_its_planes() {
        let grey = striped(41, 23, 250);
        let planes = (0..3)
            .map(|c| {
                grey.plane(0)
                    .iter()
                    .map(|&v| v * (1.0 + 0.1 * c as f32))
                    .collect()
            })
            .collect();
        let img = Image::new(41, 23, planes).unwrap();
        let r = mire(&img, &MireConfig::default()).unwrap();
        assert_eq!(tv_line(&r.image, Axis::Columns), r.tv_after);
        for &(s, tv) in &r.tv_by_s {
            assert_eq!(
                tv_line(&mire_at(&img, Axis::Columns, s).unwrap(), Axis::Columns),
                tv
            );
        }
    }

    fn reference_image(image: &Image, s: f64) -> Image {
        Image::grey(image.width(), image.height(), reference(image, s)).unwrap()
    }

    #[test]
    fn a_reused_context_gives_the_same_results() {
        let mut ctx = MireContext::new();
        let a = striped(64, 40, 100);
        let b = striped(50, 33, 250);
        for img in [&a, &b, &a] {
            let cfg = MireConfig::default();
            let fresh = mire(img, &cfg).unwrap();
            let reused = ctx.mire(img, &cfg).unwrap();
            assert_eq!(fresh.image, reused.image);
            assert_eq!(fresh.tv_by_s, reused.tv_by_s);
            assert_eq!(
                ctx.mire_at(img, Axis::Rows, 2.0).unwrap(),
                mire_at(img, Axis::Rows, 2.0).unwrap()
            );
        }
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
        // Along rows the same image has five lines of one pixel: nothing to equalise.
        assert_eq!(mire(&one_col, &rows).unwrap().image, one_col);
        let nan = Image::grey(2, 2, vec![0.0, f32::NAN, 1.0, 2.0]).unwrap();
        assert!(mire(&nan, &MireConfig::default())
            .unwrap_err()
            .is_input_error());
    }
}

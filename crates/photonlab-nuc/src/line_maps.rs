//! MIRE's correction of one frame as one monotone map per line (value → corrected value), to
//! be applied to the frames that follow: video NUC's `map_every`, a documented approximation
//! of MIRE on every frame (issue 18, part 4).
//!
//! Why it holds: a column's non-uniformity is a fixed monotone transfer f_j (fixed-pattern
//! noise drifts over minutes, not frames), and MIRE's output on a frame is, pixel for pixel,
//! the map `v ↦ T_j[rank_j(v)]`, an estimate of `f̄ ∘ f_j⁻¹` (thesis Part II §4.3: the pixel of
//! rank r gets the r-th value of the local midway quantile function). That map belongs to the
//! camera far more than to the frame, so the map learned on a key frame corrects the next
//! frames as a camera's NUC table does: one look-up per pixel instead of a sort per column.
//! The camera's global gain and offset, which jitter from frame to frame (the flicker the
//! temporal midway removes), are not the column's: each frame is first brought to the key
//! frame's global scale by the affine map between their 10% and 90% quantiles, looked up,
//! and brought back ([`Affine`]). What stays approximate: the part of the key frame's
//! estimate that depends on its scene (it stays until the next key frame) and values beyond
//! the line's learned range. The README ("Video NUC") gives the measured cost in RMSE^CI.
//!
//! Representation: the map of line l through its distinct sorted values (u_k, t_k), t_k the
//! target of the first rank of u_k's tie group (the group's mean, what MIRE gives those
//! pixels), over the line's [`TRIM`]..1 − [`TRIM`] quantiles, sampled at `bins + 1` evenly
//! spaced values and interpolated linearly between them: a look-up is one multiply and two
//! reads from a table read in tiles that stay in the L1 cache. Beyond that range the map
//! continues as an offset (slope 1): a line's extreme order statistics are its noisiest, and
//! measured on six panning scenes the slope of the line's own map there was worse (max |Δ|
//! to MIRE 5508 against 2778 counts at `map_every` 4) and so was the untrimmed range (RMSE^CI
//! 192.98 against 191.92; README, "Key-frame column maps").

use crate::simd::SimdLevel;
use crate::Lines;
use rayon::prelude::*;

/// Evenly spaced bins of each line's map.
pub(crate) const MAP_BINS: usize = 128;

/// The fraction of each line's samples left out at either end of its map's range.
pub(crate) const TRIM: f64 = 0.02;

/// A global affine change of the sample values, `v ↦ scale · v + offset`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Affine {
    pub(crate) scale: f32,
    pub(crate) offset: f32,
}

impl Affine {
    /// No change.
    pub(crate) const IDENTITY: Affine = Affine {
        scale: 1.0,
        offset: 0.0,
    };

    /// The affine map taking the 10% and 90% quantiles of `from` (quantile knots) onto those
    /// of `to`; the identity when either spread is not positive.
    pub(crate) fn between_knots(from: &[f32], to: &[f32]) -> Affine {
        let (lo, hi) = (from.len() / 10, from.len() * 9 / 10);
        let (sf, st) = (
            f64::from(from[hi]) - f64::from(from[lo]),
            f64::from(to[hi]) - f64::from(to[lo]),
        );
        let scale = st / sf;
        if !(sf > 0.0 && st > 0.0 && scale.is_finite()) {
            return Affine::IDENTITY;
        }
        Affine {
            scale: scale as f32,
            offset: (f64::from(to[lo]) - scale * f64::from(from[lo])) as f32,
        }
    }
}

/// One monotone map per line of a plane, applied with [`LineMaps::apply`].
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct LineMaps {
    lines: Lines,
    bins: usize,
    /// The ends of each line's map range (its [`TRIM`] and 1 − [`TRIM`] quantiles).
    lo: Vec<f32>,
    hi: Vec<f32>,
    /// `bins / (hi − lo)` (0 for a line constant over that range).
    inv: Vec<f32>,
    /// The map at the left edge of each bin (`bins` per line, line-major) ...
    left: Vec<f32>,
    /// ... and its rise across the bin (right edge minus left edge).
    rise: Vec<f32>,
}

impl LineMaps {
    /// The maps of the lines `l = 0..lines.count` whose sorted values are
    /// `sorted[l * pitch..][..lines.len]` and whose targets (the first rank of each tie group
    /// holding the group's value) are `targets[l * pitch..][..lines.len]`.
    pub(crate) fn from_sorted(
        lines: Lines,
        pitch: usize,
        sorted: &[f32],
        targets: &[f32],
        bins: usize,
    ) -> Self {
        let (nl, nr) = (lines.count, lines.len);
        let bins = bins.max(1);
        let mut left = vec![0.0f32; nl * bins];
        let mut rise = vec![0.0f32; nl * bins];
        let ends: Vec<(f32, f32, f32)> = left
            .par_chunks_mut(bins)
            .zip(rise.par_chunks_mut(bins))
            .enumerate()
            // One scratch per task (the bin edges and the line's knots), not per line.
            .map_init(
                || (vec![0.0f32; bins + 1], Vec::with_capacity(nr)),
                |(edges, knots), (l, (a, d))| {
                    let u = &sorted[l * pitch..][..nr];
                    let ends = line_map(u, &targets[l * pitch..][..nr], edges, knots);
                    for (k, w) in edges.windows(2).enumerate() {
                        a[k] = w[0];
                        d[k] = w[1] - w[0];
                    }
                    ends
                },
            )
            .collect();
        LineMaps {
            lines,
            bins,
            lo: ends.iter().map(|e| e.0).collect(),
            hi: ends.iter().map(|e| e.1).collect(),
            inv: ends.iter().map(|e| e.2).collect(),
            left,
            rise,
        }
    }

    /// The map of line `l` at value `v`: inside the line's range the linear interpolation of
    /// its bin, beyond it the end value plus the overshoot. The AVX2 build performs these
    /// very operations, in this order (no FMA).
    #[inline(always)]
    fn at(&self, l: usize, v: f32) -> f32 {
        // The clamps as `maxps`/`minps` compute them (the second operand unless the first
        // is strictly beyond it), so that both builds agree on every input, signed zeros
        // included.
        let (lo, hi) = (self.lo[l], self.hi[l]);
        let m = if v > lo { v } else { lo };
        let vc = if m < hi { m } else { hi };
        let x = (vc - lo) * self.inv[l];
        // The bin, clamped to 0..=bins − 1 before the cast (a line spanning more than f32's
        // range gives x = ∞ or NaN), which then truncates as `cvttps` does.
        let top = (self.bins - 1) as f32;
        let xk = if x > 0.0 { x } else { 0.0 };
        let k = (if xk < top { xk } else { top }) as i32;
        let f = x - k as f32;
        let i = l * self.bins + k as usize;
        (self.left[i] + f * self.rise[i]) + (v - vc)
    }

    /// Maps every sample of `plane` (row-major, the geometry the maps were learned on) into
    /// `out`: `(map(scale · v + offset) − offset) / scale` with `frame`'s scale and offset,
    /// each sample by its own line's map, with the build `level` (the portable and AVX2
    /// builds give the same bits). Every sample is computed alone, so the result does not
    /// depend on the thread count.
    pub(crate) fn apply_at(&self, level: SimdLevel, frame: Affine, plane: &[f32], out: &mut [f32]) {
        let Lines {
            count,
            len,
            pos_stride,
            ..
        } = self.lines;
        assert_eq!((plane.len(), out.len()), (count * len, count * len));
        // The gathers index the tables with i32.
        let avx2 = level == SimdLevel::Avx2
            && crate::simd::avx2_available()
            && i32::try_from(self.left.len()).is_ok();
        let back = Affine {
            scale: 1.0 / frame.scale,
            offset: frame.offset,
        };
        let job = Job {
            maps: self,
            frame,
            back,
        };
        if pos_stride == 1 {
            // Rows are the lines: one map for a whole row.
            out.par_chunks_mut(len)
                .zip(plane.par_chunks(len))
                .enumerate()
                .for_each(|(l, (o, p))| job.run(avx2, p, o, Run::One(l)));
            return;
        }
        // Columns: bands of rows, tiles of columns inside a band, so that the tables of a
        // tile (16 columns, 16 KiB at 128 bins) stay in the L1 cache down the band; row by
        // row the whole table (1.3 MB for 1280 columns) was read from beyond the L2 cache.
        const ROWS: usize = 64;
        const TILE: usize = 16;
        let width = count;
        out.par_chunks_mut(width * ROWS)
            .zip(plane.par_chunks(width * ROWS))
            .for_each(|(o, p)| {
                for j0 in (0..width).step_by(TILE) {
                    let j1 = (j0 + TILE).min(width);
                    for (orow, prow) in o.chunks_mut(width).zip(p.chunks(width)) {
                        job.run(avx2, &prow[j0..j1], &mut orow[j0..j1], Run::Consecutive(j0));
                    }
                }
            });
    }

    /// [`Self::apply_at`] with the build of [`crate::simd::level`].
    pub(crate) fn apply(&self, frame: Affine, plane: &[f32], out: &mut [f32]) {
        self.apply_at(crate::simd::level(), frame, plane, out);
    }
}

/// The maps and the frame's global scale, to and back.
struct Job<'a> {
    maps: &'a LineMaps,
    frame: Affine,
    /// `1 / scale` and the offset, to bring a mapped value back.
    back: Affine,
}

impl Job<'_> {
    /// One sample: to the key frame's scale, the line's map, back.
    #[inline(always)]
    fn sample(&self, l: usize, v: f32) -> f32 {
        let y = self.maps.at(l, self.frame.scale * v + self.frame.offset);
        (y - self.back.offset) * self.back.scale
    }

    /// Maps the run `p` into `o`: sample q by line `l0 + q` (a tile of columns) or by line
    /// `l0` for all (a row).
    #[inline(always)]
    fn run(&self, avx2: bool, p: &[f32], o: &mut [f32], run: Run) {
        #[cfg(target_arch = "x86_64")]
        if avx2 {
            // SAFETY: `run_avx2` only needs AVX2, which the CPU was found to have.
            #[allow(unsafe_code)]
            unsafe {
                self.run_avx2(p, o, run)
            };
            return;
        }
        let _ = avx2;
        for (q, (y, &v)) in o.iter_mut().zip(p).enumerate() {
            *y = self.sample(run.line(q), v);
        }
    }

    /// The AVX2 build of [`Self::run`]: eight samples at a time, the operations of
    /// [`Self::sample`]; the samples of a run's tail (fewer than eight) take it.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn run_avx2(&self, p: &[f32], o: &mut [f32], run: Run) {
        use std::arch::x86_64::*;
        let maps = self.maps;
        let top = _mm256_set1_ps((maps.bins - 1) as f32);
        let bins = _mm256_set1_epi32(maps.bins as i32);
        let (scale, offset) = (
            _mm256_set1_ps(self.frame.scale),
            _mm256_set1_ps(self.frame.offset),
        );
        let (back_scale, back_offset) = (
            _mm256_set1_ps(self.back.scale),
            _mm256_set1_ps(self.back.offset),
        );
        let full = p.len() - p.len() % 8;
        let lanes = match run {
            Run::Consecutive(_) => _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7),
            Run::One(_) => _mm256_setzero_si256(),
        };
        for q0 in (0..full).step_by(8) {
            let l0 = run.line(q0);
            // The parameters of the eight lanes' lines: consecutive lines are contiguous.
            let param = |table: &[f32]| -> __m256 {
                match run {
                    Run::Consecutive(_) => {
                        let t: [f32; 8] = table[l0..l0 + 8].try_into().unwrap_or([0.0; 8]);
                        bytemuck::cast(t)
                    }
                    Run::One(_) => _mm256_set1_ps(table[l0]),
                }
            };
            let (lo, hi, inv) = (param(&maps.lo), param(&maps.hi), param(&maps.inv));
            let v: [f32; 8] = p[q0..q0 + 8].try_into().unwrap_or([0.0; 8]);
            let v = _mm256_add_ps(_mm256_mul_ps(scale, bytemuck::cast(v)), offset);
            // max(v, lo) then min(., hi), the operand order of `at`.
            let vc = _mm256_min_ps(_mm256_max_ps(v, lo), hi);
            let x = _mm256_mul_ps(_mm256_sub_ps(vc, lo), inv);
            let xk = _mm256_max_ps(x, _mm256_setzero_ps());
            let k = _mm256_cvttps_epi32(_mm256_min_ps(xk, top));
            let f = _mm256_sub_ps(x, _mm256_cvtepi32_ps(k));
            let line = _mm256_add_epi32(_mm256_set1_epi32(l0 as i32), lanes);
            let idx = _mm256_add_epi32(_mm256_mullo_epi32(line, bins), k);
            // SAFETY: every lane's line is below `count` (the slices above are in bounds)
            // and 0 <= k <= bins − 1 (clamped in f32 above; `max_ps` maps NaN to 0), so
            // line · bins + k < count · bins = left.len() = rise.len(), which fits an i32
            // (checked by `apply_at`).
            #[allow(unsafe_code)]
            let (a, d) = unsafe {
                (
                    _mm256_i32gather_ps::<4>(maps.left.as_ptr(), idx),
                    _mm256_i32gather_ps::<4>(maps.rise.as_ptr(), idx),
                )
            };
            let y = _mm256_add_ps(_mm256_add_ps(a, _mm256_mul_ps(f, d)), _mm256_sub_ps(v, vc));
            let y = _mm256_mul_ps(_mm256_sub_ps(y, back_offset), back_scale);
            o[q0..q0 + 8].copy_from_slice(&bytemuck::cast::<__m256, [f32; 8]>(y));
        }
        for q in full..p.len() {
            o[q] = self.sample(run.line(q), p[q]);
        }
    }
}

/// Which lines a run of samples belongs to.
#[derive(Clone, Copy)]
enum Run {
    /// Sample q of the run is on line `l0 + q` (a tile of columns).
    Consecutive(usize),
    /// Every sample is on this line (a row).
    One(usize),
}

impl Run {
    #[inline(always)]
    fn line(self, q: usize) -> usize {
        match self {
            Run::Consecutive(l0) => l0 + q,
            Run::One(l) => l,
        }
    }
}

/// Fills `row` (`bins + 1` values) with line (u, t)'s map at evenly spaced values of its
/// [`TRIM`]..1 − [`TRIM`] quantile range; returns (lo, hi, inv) of [`LineMaps`].
fn line_map(u: &[f32], t: &[f32], row: &mut [f32], knots: &mut Vec<(f64, f64)>) -> (f32, f32, f32) {
    let bins = row.len() - 1;
    let n = u.len();
    let cut = (n as f64 * TRIM) as usize;
    let (r0, r1) = (
        cut.min(n - 1),
        (n - 1).saturating_sub(cut).max(cut.min(n - 1)),
    );
    let (lo, hi) = (u[r0], u[r1]);
    // The distinct values of the range and their targets: the first rank of each tie group
    // (a group cut by the range's end keeps its first rank's target, its mean).
    knots.clear();
    for r in 0..n {
        if (r == 0 || u[r] != u[r - 1]) && u[r] >= lo && u[r] <= hi {
            knots.push((f64::from(u[r]), f64::from(t[r])));
        }
    }
    if knots.len() < 2 {
        let t0 = knots.first().map_or(f64::from(t[r0]), |k| k.1);
        row.fill(t0 as f32);
        return (lo, hi, 0.0);
    }
    let (u0, u1) = (knots[0].0, knots[knots.len() - 1].0);
    let mut k = 0;
    for (i, y) in row.iter_mut().enumerate() {
        let x = u0 + (u1 - u0) * i as f64 / bins as f64;
        while k + 2 < knots.len() && knots[k + 1].0 <= x {
            k += 1;
        }
        let ((xa, ya), (xb, yb)) = (knots[k], knots[k + 1]);
        let f = ((x - xa) / (xb - xa)).clamp(0.0, 1.0);
        *y = (ya + f * (yb - ya)) as f32;
    }
    (lo, hi, (bins as f64 / (u1 - u0)) as f32)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Axis;
    use proptest::prelude::*;

    /// One line: its sorted values and targets, then its maps.
    fn one_line(u: &[f32], t: &[f32], bins: usize) -> LineMaps {
        let lines = Axis::Rows.lines(u.len(), 1);
        LineMaps::from_sorted(lines, u.len(), u, t, bins)
    }

    #[test]
    fn an_affine_map_is_reproduced_inside_its_range_and_continued_as_an_offset() {
        // t = 2u + 5 on u = 10..=20 (too few samples to trim): the map inside, then the
        // end values plus the overshoot.
        let u: Vec<f32> = (10..=20).map(|v| v as f32).collect();
        let t: Vec<f32> = u.iter().map(|v| 2.0 * v + 5.0).collect();
        let m = one_line(&u, &t, 8);
        for v in [10.0f32, 12.25, 17.5, 20.0] {
            assert!(
                (m.at(0, v) - (2.0 * v + 5.0)).abs() < 1e-4,
                "{v}: {}",
                m.at(0, v)
            );
        }
        assert_eq!((m.at(0, 3.0), m.at(0, 31.0)), (25.0 - 7.0, 45.0 + 11.0));
    }

    #[test]
    fn the_range_leaves_out_the_extreme_two_percent_of_a_line() {
        // 100 samples 0..=99, t = u + 1000 except wild extremes: the range is u[2]..=u[97].
        let u: Vec<f32> = (0..100).map(|v| v as f32).collect();
        let mut t: Vec<f32> = u.iter().map(|v| v + 1000.0).collect();
        (t[0], t[1], t[98], t[99]) = (0.0, 1.0, 5000.0, 6000.0);
        let m = one_line(&u, &t, 16);
        assert_eq!((m.lo[0], m.hi[0]), (2.0, 97.0));
        // The extremes continue the offset of the range's ends, not their own targets.
        assert_eq!((m.at(0, 0.0), m.at(0, 99.0)), (1000.0, 1099.0));
    }

    #[test]
    fn the_affine_between_knots_matches_the_ten_and_ninety_percent_quantiles() {
        let from: Vec<f32> = (0..=100).map(|v| v as f32).collect();
        let to: Vec<f32> = from.iter().map(|v| 1.5 * v - 4.0).collect();
        let a = Affine::between_knots(&from, &to);
        assert!(
            (a.scale - 1.5).abs() < 1e-6 && (a.offset + 4.0).abs() < 1e-4,
            "{a:?}"
        );
        // A flat frame has no scale: the identity.
        assert_eq!(Affine::between_knots(&[3.0; 101], &to), Affine::IDENTITY);
    }

    #[test]
    fn tied_values_take_their_groups_value_and_a_constant_line_is_an_offset() {
        // u = 1, 1, 1, 4: the group's value 7 (held at its first rank), then 10.
        let m = one_line(&[1.0, 1.0, 1.0, 4.0], &[7.0, 0.0, 0.0, 10.0], 3);
        assert_eq!((m.at(0, 1.0), m.at(0, 4.0)), (7.0, 10.0));
        assert!((m.at(0, 2.5) - 8.5).abs() < 1e-5);
        let c = one_line(&[5.0; 4], &[9.0, 0.0, 0.0, 0.0], 4);
        assert_eq!((c.at(0, 5.0), c.at(0, 2.0), c.at(0, 8.0)), (9.0, 6.0, 12.0));
    }

    #[test]
    fn columns_use_their_own_maps_and_rows_theirs() {
        // Two lines of three samples: line 0 adds 1, line 1 doubles.
        let sorted = [0.0f32, 1.0, 2.0, 0.0, 1.0, 2.0];
        let targets = [1.0f32, 2.0, 3.0, 0.0, 2.0, 4.0];
        let cols = LineMaps::from_sorted(Axis::Columns.lines(2, 3), 3, &sorted, &targets, 4);
        let mut out = vec![0.0; 6];
        // Row-major 2x3 plane: columns (0, 1, 2) and (0, 1, 2).
        cols.apply(Affine::IDENTITY, &[0.0, 0.0, 1.0, 1.0, 2.0, 2.0], &mut out);
        assert_eq!(out, vec![1.0, 0.0, 2.0, 2.0, 3.0, 4.0]);
        let rows = LineMaps::from_sorted(Axis::Rows.lines(3, 2), 3, &sorted, &targets, 4);
        rows.apply(Affine::IDENTITY, &[0.0, 1.0, 2.0, 0.0, 1.0, 2.0], &mut out);
        assert_eq!(out, vec![1.0, 2.0, 3.0, 0.0, 2.0, 4.0]);
        // A frame at twice the key frame's scale: to the key's scale, mapped, back.
        let half = Affine {
            scale: 0.5,
            offset: 0.0,
        };
        cols.apply(half, &[0.0, 0.0, 2.0, 2.0, 4.0, 4.0], &mut out);
        assert_eq!(out, vec![2.0, 0.0, 4.0, 4.0, 6.0, 8.0]);
    }

    /// Maps learned on a random plane and applied to another, by both builds.
    fn both_builds(axis: Axis, w: usize, h: usize, seed: u64) -> (Vec<f32>, Vec<f32>) {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let lines = axis.lines(w, h);
        let (nl, nr) = (lines.count, lines.len);
        let mut sorted = vec![0.0f32; nl * nr];
        let mut targets = vec![0.0f32; nl * nr];
        for l in 0..nl {
            let mut u: Vec<f32> = (0..nr).map(|_| rng.random_range(0..60) as f32).collect();
            // One constant line and one with signed zeros among the others.
            if l == 1 {
                u.fill(7.0);
            }
            if l == 2 {
                u.iter_mut()
                    .for_each(|v| *v = if *v > 30.0 { 0.0 } else { -0.0 });
            }
            u.sort_by(f32::total_cmp);
            let g = rng.random_range(0.5f32..2.0);
            for r in 0..nr {
                sorted[l * nr + r] = u[r];
                targets[l * nr + r] = g * u[r] + l as f32;
            }
        }
        let maps = LineMaps::from_sorted(lines, nr, &sorted, &targets, 16);
        // New values: inside, beyond and at the ends of the learned ranges, signed zeros.
        let plane: Vec<f32> = (0..w * h)
            .map(|i| match i % 7 {
                0 => -0.0,
                1 => 0.0,
                2 => rng.random_range(-100.0f32..200.0),
                _ => rng.random_range(0..60) as f32,
            })
            .collect();
        let (mut a, mut b) = (vec![0.0; w * h], vec![0.0; w * h]);
        // A frame at another global scale than the key frame's.
        let frame = Affine {
            scale: 1.03,
            offset: -2.5,
        };
        maps.apply_at(SimdLevel::Portable, frame, &plane, &mut a);
        maps.apply_at(SimdLevel::Avx2, frame, &plane, &mut b);
        (a, b)
    }

    #[test]
    fn the_avx2_and_portable_builds_give_the_same_bits() {
        // Widths with and without a tail of fewer than 8 columns, both axes.
        for (axis, w, h) in [
            (Axis::Columns, 37, 70),
            (Axis::Columns, 64, 9),
            (Axis::Rows, 29, 13),
            (Axis::Rows, 8, 70),
        ] {
            let (a, b) = both_builds(axis, w, h, w as u64);
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&a), bits(&b), "{axis:?} {w}x{h}");
            assert!(a.iter().all(|v| v.is_finite()));
        }
    }

    proptest! {
        #[test]
        fn a_map_is_monotone_and_exact_at_its_samples(
            raw in proptest::collection::vec(-500i32..500, 2..200),
            gains in proptest::collection::vec(0.0f32..3.0, 200),
            bins in 1usize..40,
        ) {
            // A nondecreasing target curve over sorted integer values.
            let mut u: Vec<f32> = raw.iter().map(|&v| v as f32).collect();
            u.sort_by(f32::total_cmp);
            let mut t = Vec::with_capacity(u.len());
            let mut acc = 0.0f32;
            for (r, &g) in gains.iter().take(u.len()).enumerate() {
                if r > 0 && u[r] != u[r - 1] { acc += g * (u[r] - u[r - 1]); }
                t.push(acc);
            }
            let m = one_line(&u, &t, bins);
            let probe: Vec<f32> = (-1200..1200).map(|i| i as f32 * 0.5).collect();
            for w in probe.windows(2) {
                prop_assert!(m.at(0, w[0]) <= m.at(0, w[1]) + 1e-3);
            }
            // The ends of the range map to their targets (the first rank of their tie
            // groups holds the group's value here: all its targets are equal).
            let n = u.len();
            let cut = (n as f64 * TRIM) as usize;
            let (r0, r1) = (cut, n - 1 - cut);
            prop_assert!((m.at(0, u[r0]) - t[r0]).abs() < 1e-3);
            prop_assert!((m.at(0, u[r1]) - t[r1]).abs() < 1e-2);
        }
    }
}

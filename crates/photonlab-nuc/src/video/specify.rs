//! Histogram specification by quantile knots: the last step of video NUC's temporal midway
//! (each frame mapped onto the midway of its neighbours' histograms, [`super`]).
//!
//! The map is monotone and piecewise linear between the frame's knots, continued by
//! translation outside them. It runs once per pixel and frame, so it has an AVX2 build next to
//! the portable one: the knots of eight pixels are found by one table gather and a short
//! walk up (the bucket of a crowded histogram holds a few knots), checked against the knots
//! on both sides (exact whatever the rounding of the bucket arithmetic), and the eight values
//! are interpolated with the portable path's operations in the same order (no FMA), so both
//! builds give the same bits (tested equal); a lane whose walk does not end in [`WALK`]
//! steps, a sample outside the knots or a non-finite one takes the portable path.

use crate::simd::SimdLevel;
use rayon::prelude::*;

/// Specifies `plane` (whose knots are `from`) onto the knots `to`: a monotone piecewise-linear
/// map, continued by translation outside the knots. Equal knots (ties in integer data) are
/// merged and their targets averaged, so tied pixels stay tied.
///
/// ```
/// use photonlab_nuc::video::specify_by_knots;
/// // Knots 0, 1, 2 onto 10, 20, 40: 0.5 → 15, 1.5 → 30; beyond the last knot, translation.
/// let mut plane = vec![0.5f32, 1.5, 3.0, -1.0];
/// specify_by_knots(&mut plane, &[0.0, 1.0, 2.0], &[10.0, 20.0, 40.0]);
/// assert_eq!(plane, vec![15.0, 30.0, 41.0, 9.0]);
/// ```
pub fn specify_by_knots(plane: &mut [f32], from: &[f32], to: &[f32]) {
    specify_at(crate::simd::level(), plane, from, to);
}

/// [`specify_by_knots`] with the given build (AVX2 where the CPU has it; the tests compare).
pub(super) fn specify_at(level: SimdLevel, plane: &mut [f32], from: &[f32], to: &[f32]) {
    if from.is_empty() {
        return;
    }
    KnotMap::new(from, to).apply_all(level, plane);
}

/// The merged knots of a specification and their bucket table: the monotone map itself, also
/// applied after video NUC's key-frame maps ([`super::line_maps`]).
pub(super) struct KnotMap {
    /// Strictly increasing knots of the frame.
    xs: Vec<f32>,
    /// Their targets (means over merged knots).
    ys: Vec<f32>,
    /// `xs` with −∞ before and +∞ after: `padded_x[k]` and `padded_x[k + 1]` are the knots
    /// each side of a sample with `k` knots `<=` it (the AVX2 build's check).
    padded_x: Vec<f32>,
    /// `ys` with its end values repeated each side (gathered at the same indices).
    padded_y: Vec<f32>,
    index: KnotIndex,
}

impl KnotMap {
    /// The map taking the knots `from` (non-empty, non-decreasing) onto `to`.
    pub(super) fn new(from: &[f32], to: &[f32]) -> Self {
        let mut xs: Vec<f32> = Vec::with_capacity(from.len());
        let mut ys: Vec<f32> = Vec::with_capacity(from.len());
        let mut i = 0;
        while i < from.len() {
            let mut j = i + 1;
            while j < from.len() && from[j] == from[i] {
                j += 1;
            }
            xs.push(from[i]);
            ys.push(to[i..j].iter().sum::<f32>() / (j - i) as f32);
            i = j;
        }
        let last = xs.len() - 1;
        let padded_x = std::iter::once(f32::NEG_INFINITY)
            .chain(xs.iter().copied())
            .chain([f32::INFINITY])
            .collect();
        let padded_y = std::iter::once(ys[0])
            .chain(ys.iter().copied())
            .chain([ys[last]])
            .collect();
        let index = KnotIndex::new(&xs);
        KnotMap {
            xs,
            ys,
            padded_x,
            padded_y,
            index,
        }
    }

    /// The specified value of one sample (the reference every build equals).
    #[inline]
    pub(super) fn map(&self, x: f32) -> f32 {
        let (xs, ys) = (&self.xs, &self.ys);
        let last = xs.len() - 1;
        let k = self.index.count_le(xs, x);
        if k == 0 {
            ys[0] + (x - xs[0])
        } else if k > last {
            ys[last] + (x - xs[last])
        } else {
            let (x0, x1) = (xs[k - 1], xs[k]);
            let t = (x - x0) / (x1 - x0);
            ys[k - 1] + t * (ys[k] - ys[k - 1])
        }
    }

    /// The mean step between the targets of consecutive knots (the span of the targets
    /// over the number of intervals; 0 for a single knot).
    pub(super) fn mean_step(&self) -> f32 {
        let n = self.ys.len();
        if n < 2 {
            return 0.0;
        }
        (self.ys[n - 1] - self.ys[0]) / (n - 1) as f32
    }

    /// Maps every value of `plane` with the build `level` (the same bits either way).
    pub(super) fn apply_all(&self, level: SimdLevel, plane: &mut [f32]) {
        plane
            .par_chunks_mut(4096)
            .for_each(|chunk| self.apply_seq(level, chunk));
    }

    /// [`Self::apply_all`] on the calling thread (inside a parallel task).
    pub(super) fn apply_seq(&self, level: SimdLevel, values: &mut [f32]) {
        #[cfg(target_arch = "x86_64")]
        if level == SimdLevel::Avx2 && crate::simd::avx2_available() {
            // SAFETY: `apply_avx2` only needs AVX2, which the CPU was found to have.
            #[allow(unsafe_code)]
            unsafe {
                self.apply_avx2(values)
            };
            return;
        }
        let _ = level;
        self.apply(values);
    }

    /// The portable build.
    fn apply(&self, chunk: &mut [f32]) {
        for v in chunk.iter_mut() {
            *v = self.map(*v);
        }
    }

    /// The AVX2 build: eight samples at a time, the same operations as [`Self::map`].
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn apply_avx2(&self, chunk: &mut [f32]) {
        use std::arch::x86_64::*;
        let ix = &self.index;
        let (x0, scale) = (_mm256_set1_ps(ix.x0), _mm256_set1_ps(ix.scale));
        let top = _mm256_set1_ps((KnotIndex::BUCKETS - 1) as f32);
        let (zero, one) = (_mm256_setzero_si256(), _mm256_set1_epi32(1));
        let len = _mm256_set1_epi32(self.xs.len() as i32);
        let (start, px, py) = (
            ix.start.as_ptr() as *const i32,
            self.padded_x.as_ptr(),
            self.padded_y.as_ptr(),
        );
        let (blocks, tail) = chunk.as_chunks_mut::<8>();
        for block in blocks {
            let x: __m256 = bytemuck::cast(*block);
            // The bucket, as `((x − x0) · scale).clamp(0, BUCKETS − 1) as usize` (max_ps
            // returns its second operand for NaN, like the clamp-then-cast gives bucket 0;
            // NaN samples themselves go to the portable path below).
            let f = _mm256_mul_ps(_mm256_sub_ps(x, x0), scale);
            let b = _mm256_cvttps_epi32(_mm256_min_ps(_mm256_max_ps(f, _mm256_setzero_ps()), top));
            // SAFETY (every gather of this loop reads in bounds): b ≤ BUCKETS − 1 <
            // start.len() (clamped above); every entry of `start` is at most xs.len(), and
            // the walk below only moves lanes with k < xs.len() up by one, so k ≤ xs.len()
            // and k + 1 < padded_x.len() = padded_y.len().
            #[allow(unsafe_code)]
            let mut k = unsafe { _mm256_i32gather_epi32::<4>(start, b) };
            #[allow(unsafe_code)]
            let mut above = unsafe { _mm256_i32gather_ps::<4>(px, _mm256_add_epi32(k, one)) };
            // The walk up of `count_le`, in every lane at once: where the histogram is
            // crowded, a bucket holds a few knots.
            for _ in 0..WALK {
                let up = _mm256_and_si256(
                    _mm256_castps_si256(_mm256_cmp_ps::<_CMP_LE_OQ>(above, x)),
                    _mm256_cmpgt_epi32(len, k),
                );
                if _mm256_testz_si256(up, up) == 1 {
                    break;
                }
                k = _mm256_sub_epi32(k, up);
                #[allow(unsafe_code)]
                let a = unsafe { _mm256_i32gather_ps::<4>(px, _mm256_add_epi32(k, one)) };
                above = a;
            }
            let k1 = _mm256_add_epi32(k, one);
            #[allow(unsafe_code)]
            let (below, y0, y1) = unsafe {
                (
                    _mm256_i32gather_ps::<4>(px, k),
                    _mm256_i32gather_ps::<4>(py, k),
                    _mm256_i32gather_ps::<4>(py, k1),
                )
            };
            // k is the count of knots <= x exactly when below <= x < above (ordered
            // comparisons: false for NaN). Samples outside the knots (k = 0 or k = len: the
            // translations) are rare, as the knots span the frame's range: they take the
            // portable path with the lanes whose walk did not end.
            let inner = _mm256_andnot_si256(
                _mm256_or_si256(_mm256_cmpeq_epi32(k, zero), _mm256_cmpeq_epi32(k, len)),
                _mm256_set1_epi32(-1),
            );
            let ok = _mm256_and_ps(
                _mm256_and_ps(
                    _mm256_cmp_ps::<_CMP_LE_OQ>(below, x),
                    _mm256_cmp_ps::<_CMP_GT_OQ>(above, x),
                ),
                _mm256_castsi256_ps(inner),
            );
            // y0 + ((x − x0) / (x1 − x0)) · (y1 − y0), as the portable path.
            let t = _mm256_div_ps(_mm256_sub_ps(x, below), _mm256_sub_ps(above, below));
            let r = _mm256_add_ps(y0, _mm256_mul_ps(t, _mm256_sub_ps(y1, y0)));
            let mut out: [f32; 8] = bytemuck::cast(r);
            let done = _mm256_movemask_ps(ok);
            if done != 0xff {
                for (i, v) in out.iter_mut().enumerate() {
                    if done >> i & 1 == 0 {
                        *v = self.map(block[i]);
                    }
                }
            }
            *block = out;
        }
        for v in tail.iter_mut() {
            *v = self.map(*v);
        }
    }
}

/// Steps of the AVX2 build's walk before a lane takes the portable path.
const WALK: usize = 3;

/// A bucket table over the value range of strictly increasing knots, to find the number of
/// knots `<= x` (`partition_point(|q| q <= x)`) without a binary search per pixel: the
/// bucket of x gives a first guess, corrected by a short walk, so the answer is exact
/// whatever the rounding of the bucket arithmetic.
struct KnotIndex {
    x0: f32,
    scale: f32,
    /// `start[b]`: the number of knots `<=` the lower edge of bucket b (`u32`: the AVX2
    /// build gathers it).
    start: Vec<u32>,
}

impl KnotIndex {
    /// Sixteen times the 1025 quantile knots of a video frame (`video::KNOTS`; any other
    /// count works, only the speed depends on it): a bucket rarely holds more than one knot,
    /// so the search is a table look-up and one or two predictable comparisons (64 KiB of
    /// table).
    const BUCKETS: usize = 16 * 1025;

    fn new(xs: &[f32]) -> Self {
        let (x0, x1) = (xs[0], xs[xs.len() - 1]);
        let span = x1 - x0;
        let scale = if span > 0.0 && span.is_finite() {
            Self::BUCKETS as f32 / span
        } else {
            0.0
        };
        let mut start = Vec::with_capacity(Self::BUCKETS);
        let mut k = 0;
        for b in 0..Self::BUCKETS {
            let edge = x0 + b as f32 / scale.max(f32::MIN_POSITIVE);
            while k < xs.len() && xs[k] <= edge {
                k += 1;
            }
            start.push(k as u32);
        }
        KnotIndex { x0, scale, start }
    }

    /// The number of knots `<= x` (exact: the guess is only where the walk starts).
    #[inline]
    fn count_le(&self, xs: &[f32], x: f32) -> usize {
        let b = ((x - self.x0) * self.scale).clamp(0.0, (Self::BUCKETS - 1) as f32) as usize;
        let lo = self.start[b] as usize;
        let hi = self
            .start
            .get(b + 1)
            .map_or(xs.len(), |&e| e as usize)
            .max(lo);
        let mut k = lo;
        while k < hi && xs[k] <= x {
            k += 1;
        }
        while k > 0 && xs[k - 1] > x {
            k -= 1;
        }
        while k < xs.len() && xs[k] <= x {
            k += 1;
        }
        k
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn knot_sets() -> Vec<Vec<f32>> {
        vec![
            (0..1025).map(|i| 8000.0 + (i as f32).powf(1.3)).collect(),
            // Crowded knots with an outlier: most fall into the first bucket.
            (0..1024)
                .map(|i| 100.0 + i as f32 * 1e-3)
                .chain([1e9])
                .collect(),
            vec![5.0],
            vec![-3.0, -2.5, 7.0],
        ]
    }

    /// Samples around and on the knots, their neighbouring floats, the extremes.
    fn probes(xs: &[f32]) -> Vec<f32> {
        let (a, b) = (xs[0], xs[xs.len() - 1]);
        (0..5000)
            .map(|i| a - 10.0 + (b - a + 20.0) * i as f32 / 4999.0)
            .chain(xs.iter().copied())
            .chain(xs.iter().map(|&v| v.next_up()))
            .chain(xs.iter().map(|&v| v.next_down()))
            .chain([f32::NEG_INFINITY, f32::INFINITY, f32::MAX, f32::MIN])
            .collect()
    }

    #[test]
    fn knot_index_counts_like_a_binary_search() {
        for xs in &knot_sets() {
            let index = KnotIndex::new(xs);
            for x in probes(xs) {
                assert_eq!(
                    index.count_le(xs, x),
                    xs.partition_point(|&q| q <= x),
                    "x = {x}"
                );
            }
        }
    }

    /// Both builds on the same samples, as bits.
    fn both_builds(plane: &[f32], from: &[f32], to: &[f32]) -> [Vec<u32>; 2] {
        [SimdLevel::Portable, SimdLevel::Avx2].map(|level| {
            let mut p = plane.to_vec();
            specify_at(level, &mut p, from, to);
            p.iter().map(|v| v.to_bits()).collect()
        })
    }

    #[test]
    fn avx2_and_portable_specify_alike() {
        for xs in knot_sets() {
            let to: Vec<f32> = xs.iter().map(|&v| 0.7 * v + 3.0).collect();
            let mut plane = probes(&xs);
            plane.push(f32::NAN);
            let [a, b] = both_builds(&plane, &xs, &to);
            assert_eq!(a, b);
        }
        // Knots with ties (integer data), merged before the map.
        let from = [1.0, 1.0, 2.0, 5.0, 5.0, 5.0, 9.0];
        let to = [0.0, 1.0, 4.0, 6.0, 7.0, 8.0, 20.0];
        let plane: Vec<f32> = (0..200).map(|i| i as f32 * 0.05).collect();
        let [a, b] = both_builds(&plane, &from, &to);
        assert_eq!(a, b);
    }

    proptest! {
        #[test]
        fn avx2_and_portable_agree_on_random_frames(
            knots in proptest::collection::vec(-1e4f32..1e4, 1..300),
            offsets in proptest::collection::vec(-1.2e4f32..1.2e4, 0..300),
            gain in 0.1f32..3.0,
        ) {
            let mut from = knots;
            from.sort_by(f32::total_cmp);
            let to: Vec<f32> = from.iter().map(|&v| gain * v - 50.0).collect();
            let [a, b] = both_builds(&offsets, &from, &to);
            prop_assert_eq!(a, b);
        }
    }
}

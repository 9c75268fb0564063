//! MIRE's correction of a key frame as one monotone map per line (value → corrected value),
//! applied to the frames that follow it: video NUC's `map_every`, an approximation of MIRE on
//! every frame (thesis Part II §4.3: the pixel of rank r gets the r-th value of the local
//! midway quantile function, so MIRE's output on a frame is a map `v ↦ T_j[rank_j(v)]` per
//! line, an estimate of the camera's `f̄ ∘ f_j⁻¹` more than of the frame).

use super::specify::KnotMap;
use crate::axis::Lines;
use crate::mire::MireContext;
use crate::simd::SimdLevel;
use rayon::prelude::*;

/// Evenly spaced bins of each line's map: a look-up is one multiply and two reads from a
/// table that stays in the L1 cache.
const MAP_BINS: usize = 128;

/// The fraction of each line's samples left out at either end of its map's range: a line's
/// extreme order statistics are its noisiest (beyond the range the map continues as an
/// offset).
const TRIM: f64 = 0.02;

/// The per-plane maps of `mire`'s last correction at scale `s` (`None`: `s` is the identity),
/// learned from its sorted lines and targets: a key frame's maps. Valid right after
/// [`MireContext::mire_at`] or a scan that chose `s`.
pub(super) fn key_maps(mire: &MireContext, s: f64) -> Option<Vec<LineMaps>> {
    Some(
        mire.targets_at(s)?
            .map(|(lines, pitch, sorted, targets)| {
                LineMaps::from_sorted(lines, pitch, sorted, targets, MAP_BINS)
            })
            .collect(),
    )
}

/// A global affine change of the sample values, `v ↦ scale · v + offset`: the camera's global
/// gain and offset, which jitter from frame to frame (the flicker the temporal midway
/// removes) and are not the column's. Each frame is brought to the key frame's global scale
/// by the affine map between their 10% and 90% quantiles, looked up, and brought back.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Affine {
    pub(super) scale: f32,
    pub(super) offset: f32,
}

impl Affine {
    /// No change.
    pub(super) const IDENTITY: Affine = Affine {
        scale: 1.0,
        offset: 0.0,
    };

    /// What brings a value mapped at `frame`'s scale back: `(y − offset) · (1 / scale)`,
    /// stored as that offset and that factor.
    fn back(frame: Affine) -> Affine {
        Affine {
            scale: 1.0 / frame.scale,
            offset: frame.offset,
        }
    }

    /// The affine map taking the 10% and 90% quantiles of `from` (quantile knots) onto those
    /// of `to`; the identity when either spread is not positive.
    pub(super) fn between_knots(from: &[f32], to: &[f32]) -> Affine {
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

/// One monotone map per line of a plane, applied with [`LineMaps::apply_at`]: line l's map
/// through its distinct sorted values (u_k, t_k), t_k the target of the first rank of u_k's
/// tie group (the group's mean, what MIRE gives those pixels), over the line's
/// [`TRIM`]..1 − [`TRIM`] quantiles, sampled at `bins + 1` evenly spaced values and
/// interpolated linearly between them; beyond that range, continued as an offset (slope 1).
#[derive(Clone, Debug, PartialEq)]
pub(super) struct LineMaps {
    lines: Lines,
    bins: usize,
    /// The ends of each line's map range (its [`TRIM`] and 1 − [`TRIM`] quantiles).
    lo: Vec<f32>,
    hi: Vec<f32>,
    /// `bins / (hi − lo)` (0 for a line constant over that range).
    inv: Vec<f32>,
    /// The map at the `bins + 1` edges of each line's bins, line-major: a look-up reads two
    /// neighbours, mostly in one cache line.
    edges: Vec<f32>,
}

impl LineMaps {
    /// The maps of the lines `l = 0..lines.count` whose sorted values are
    /// `sorted[l * pitch..][..lines.len]` and whose targets (the first rank of each tie group
    /// holding the group's value) are `targets[l * pitch..][..lines.len]`.
    pub(super) fn from_sorted(
        lines: Lines,
        pitch: usize,
        sorted: &[f32],
        targets: &[f32],
        bins: usize,
    ) -> Self {
        let (nl, nr) = (lines.count, lines.len);
        let bins = bins.max(1);
        let mut edges = vec![0.0f32; nl * (bins + 1)];
        let ends: Vec<(f32, f32, f32)> = edges
            .par_chunks_mut(bins + 1)
            .enumerate()
            // One scratch per task (the line's knots), not per line.
            .map_init(
                || Vec::with_capacity(nr),
                |knots, (l, e)| {
                    let u = &sorted[l * pitch..][..nr];
                    line_map(u, &targets[l * pitch..][..nr], e, knots)
                },
            )
            .collect();
        LineMaps {
            lines,
            bins,
            lo: ends.iter().map(|e| e.0).collect(),
            hi: ends.iter().map(|e| e.1).collect(),
            inv: ends.iter().map(|e| e.2).collect(),
            edges,
        }
    }

    /// Where `v` falls on line `l`: its table index, its fraction across the bin and `v`
    /// clamped to the line's range. The AVX2 build performs these very operations, in this
    /// order (no FMA).
    #[inline(always)]
    fn locate(&self, l: usize, v: f32) -> (usize, f32, f32) {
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
        (l * (self.bins + 1) + k as usize, x - k as f32, vc)
    }

    /// The map of line `l` at value `v`: inside the line's range the linear interpolation of
    /// its bin, beyond it the end value plus the overshoot.
    #[cfg(test)]
    fn at(&self, l: usize, v: f32) -> f32 {
        let (i, f, vc) = self.locate(l, v);
        let e = &self.edges;
        (e[i] + f * (e[i + 1] - e[i])) + (v - vc)
    }

    /// The line of sample `q` of a row-major plane of the maps' geometry.
    fn line_of(&self, q: usize) -> usize {
        if self.lines.pos_stride == 1 {
            q / self.lines.len
        } else {
            q % self.lines.count
        }
    }

    /// Sample `q` of a plane, of value `v`, as [`Self::apply_at`] maps it with no `then`
    /// (the same bits): a frame's quantile knots from its subsample, without mapping the
    /// whole frame.
    pub(super) fn map_sample(&self, frame: Affine, q: usize, v: f32) -> f32 {
        Job::new(self, frame, None).sample(self.line_of(q), v)
    }

    /// Maps every sample of `plane` (row-major, the geometry the maps were learned on) into
    /// `out`: `(map(scale · v + offset) − offset) / scale` with `frame`'s scale and offset,
    /// each sample by its own line's map, then through the global map `then` when there is
    /// one (the temporal midway's specification of the mapped frame), with the build `level`
    /// (the portable and AVX2 builds give the same bits). Every sample is computed alone, so
    /// the result does not depend on the thread count.
    ///
    /// With `then`, the composition `then ∘ back ∘ map` is tabulated at each line's bin edges
    /// (far fewer values than pixels) and interpolated linearly inside the bins, one look-up
    /// per pixel instead of a map and a specification (a bucket table and a walk per pixel):
    /// exact at the edges, an approximation inside the bins where `then` bends (docs/video.md,
    /// "Key-frame column maps"). Samples beyond a line's range take both maps exactly.
    pub(super) fn apply_at(
        &self,
        level: SimdLevel,
        frame: Affine,
        then: Option<&KnotMap>,
        plane: &[f32],
        out: &mut [f32],
    ) {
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
            && i32::try_from(self.edges.len()).is_ok();
        let composed = then.map(|g| (g, self.composed(level, frame, g)));
        let job = Job::new(
            self,
            frame,
            composed.as_ref().map(|(g, t)| (*g, t.as_slice())),
        );
        if pos_stride == 1 {
            // Rows are the lines: one map for a whole row.
            out.par_chunks_mut(len)
                .zip(plane.par_chunks(len))
                .enumerate()
                .for_each(|(l, (o, p))| job.row(avx2, l, p, o));
            return;
        }
        // Columns: bands of rows, and down a band sixteen columns at a time (whole cache
        // lines of the plane), so that the tables of those columns stay in the L1 cache; a
        // band of 256 rows reads the whole table once.
        const ROWS: usize = 256;
        out.par_chunks_mut(count * ROWS)
            .zip(plane.par_chunks(count * ROWS))
            .for_each(|(o, p)| job.band(avx2, count, p, o));
    }

    /// [`Self::apply_at`] with the build of [`crate::simd::level`].
    #[cfg(test)]
    pub(super) fn apply(
        &self,
        frame: Affine,
        then: Option<&KnotMap>,
        plane: &[f32],
        out: &mut [f32],
    ) {
        self.apply_at(crate::simd::level(), frame, then, plane, out);
    }

    /// The edge table of `g ∘ back ∘ map` (`back` undoing `frame`): the composition at each
    /// line's `bins + 1` edges, interpolated linearly across a bin. A bin where that chord
    /// misses the composition at the bin's middle by more than [`FOLD_TOLERANCE`] mean
    /// steps of g's targets (g far from linear there: a gap of the frame's histogram that
    /// the midway fills, where the chord alone would be far off) gets NaN at its left edge:
    /// its samples, and those of the bin before it, take both maps exactly.
    fn composed(&self, level: SimdLevel, frame: Affine, g: &KnotMap) -> Vec<f32> {
        let (b, n) = (self.bins, self.lines.count);
        let back = Affine::back(frame);
        let edges = n * (b + 1);
        // The edges, then the bins' middles (the map is linear across a bin), brought back
        // to the frame's scale, all through g at once.
        let mut at = vec![0.0f32; edges + n * b];
        let (e_part, m_part) = at.split_at_mut(edges);
        e_part
            .par_iter_mut()
            .zip(&self.edges)
            .for_each(|(y, &e)| *y = (e - back.offset) * back.scale);
        m_part
            .par_chunks_mut(b)
            .zip(self.edges.par_chunks(b + 1))
            .for_each(|(m, e)| {
                for k in 0..b {
                    m[k] = ((e[k] + e[k + 1]) * 0.5 - back.offset) * back.scale;
                }
            });
        g.apply_all(level, &mut at);
        let tolerance = FOLD_TOLERANCE * g.mean_step();
        let (ge, gm) = at.split_at_mut(edges);
        ge.par_chunks_mut(b + 1)
            .zip(gm.par_chunks(b))
            .for_each(|(e, m)| {
                for k in 0..b {
                    let chord = e[k] + 0.5 * (e[k + 1] - e[k]);
                    // Bin k's left edge becomes NaN, so that bin and the one before it take
                    // both maps exactly (the later bins do not read it).
                    // (A NaN distance, from non-finite values, marks the bin too.)
                    let off = (m[k] - chord).abs();
                    if off > tolerance || off.is_nan() {
                        e[k] = f32::NAN;
                    }
                }
            });
        at.truncate(edges);
        at
    }
}

/// How far the folded table may miss the composition at a bin's middle, in mean steps of the
/// specification's targets, before the bin's samples take both maps exactly: a few steps
/// mark the gaps of a histogram and few other bins (a tighter tolerance sends many more
/// samples down the slower exact path; docs/video.md, "Key-frame column maps").
const FOLD_TOLERANCE: f32 = 4.0;

/// `e[i] + f · (e[i + 1] − e[i])` in eight lanes from the edge table `e`, at the indices
/// `idx` (each below `e.len() − 1`): bounds-checked loads rather than gathers, with no unsafe
/// reads. A macro, so that it is inlined into the AVX2 loops (a `target_feature` function is
/// compiled as a call per eight samples).
#[cfg(target_arch = "x86_64")]
macro_rules! look {
    ($e:expr, $idx:expr, $f:expr) => {{
        let e: &[f32] = $e;
        let ix: [i32; 8] = bytemuck::cast($idx);
        let mut e0 = [0.0f32; 8];
        let mut e1 = [0.0f32; 8];
        for i in 0..8 {
            let k = ix[i] as usize;
            e0[i] = e[k];
            e1[i] = e[k + 1];
        }
        let (e0, e1): (__m256, __m256) = (bytemuck::cast(e0), bytemuck::cast(e1));
        _mm256_add_ps(e0, _mm256_mul_ps($f, _mm256_sub_ps(e1, e0)))
    }};
}

/// The maps, the frame's global scale to and back, and what follows.
struct Job<'a> {
    maps: &'a LineMaps,
    frame: Affine,
    /// `1 / scale` and the offset, to bring a mapped value back.
    back: Affine,
    /// The global map after the maps (none: nothing follows) and the table of their
    /// composition ([`LineMaps::composed`]).
    then: Option<(&'a KnotMap, &'a [f32])>,
}

impl<'a> Job<'a> {
    fn new(maps: &'a LineMaps, frame: Affine, then: Option<(&'a KnotMap, &'a [f32])>) -> Self {
        Job {
            maps,
            frame,
            back: Affine::back(frame),
            then,
        }
    }

    /// One sample: to the key frame's scale, the line's map, back, and `then`. Inside the
    /// line's range with `then`, the composed table.
    #[inline(always)]
    fn sample(&self, l: usize, v: f32) -> f32 {
        let v = self.frame.scale * v + self.frame.offset;
        let (i, f, vc) = self.maps.locate(l, v);
        if let Some((_, t)) = self.then {
            if v == vc {
                let r = t[i] + f * (t[i + 1] - t[i]);
                // NaN: a bin where the fold is not close enough.
                if !r.is_nan() {
                    return r;
                }
            }
        }
        let e = &self.maps.edges;
        let y = (e[i] + f * (e[i + 1] - e[i])) + (v - vc);
        let y = (y - self.back.offset) * self.back.scale;
        self.then.map_or(y, |(g, _)| g.map(y))
    }

    /// Maps row `l` (`p`, one line) into `o`.
    fn row(&self, avx2: bool, l: usize, p: &[f32], o: &mut [f32]) {
        #[cfg(target_arch = "x86_64")]
        if avx2 {
            // SAFETY: `row_avx2` only needs AVX2, which the CPU was found to have.
            #[allow(unsafe_code)]
            unsafe {
                self.row_avx2(l, p, o)
            };
            return;
        }
        let _ = avx2;
        for (y, &v) in o.iter_mut().zip(p) {
            *y = self.sample(l, v);
        }
    }

    /// Maps a band of whole rows of a plane whose lines are its `width` columns.
    fn band(&self, avx2: bool, width: usize, p: &[f32], o: &mut [f32]) {
        #[cfg(target_arch = "x86_64")]
        if avx2 {
            // SAFETY: `band_avx2` only needs AVX2, which the CPU was found to have.
            #[allow(unsafe_code)]
            unsafe {
                self.band_avx2(width, p, o)
            };
            return;
        }
        let _ = avx2;
        for (q, (y, &v)) in o.iter_mut().zip(p).enumerate() {
            *y = self.sample(q % width, v);
        }
    }

    /// The AVX2 build of [`Self::row`]: eight samples at a time, the operations of
    /// [`Self::sample`]; the row's tail (fewer than eight samples) takes it.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn row_avx2(&self, l: usize, p: &[f32], o: &mut [f32]) {
        use std::arch::x86_64::*;
        let m = self.maps;
        let line = Lanes {
            lo: _mm256_set1_ps(m.lo[l]),
            hi: _mm256_set1_ps(m.hi[l]),
            inv: _mm256_set1_ps(m.inv[l]),
            base: _mm256_set1_epi32((l * (m.bins + 1)) as i32),
        };
        let full = p.len() - p.len() % 8;
        let mut late = Late::default();
        for q in (0..full).step_by(8) {
            self.eight(&line, p, o, q, &mut late);
        }
        for q in full..p.len() {
            o[q] = self.sample(l, p[q]);
        }
        self.finish(late, o);
    }

    /// The AVX2 build of [`Self::band`]: sixteen columns at a time down the band (eight for
    /// the last such block), then the last columns (fewer than eight) by [`Self::sample`].
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn band_avx2(&self, width: usize, p: &[f32], o: &mut [f32]) {
        let rows = p.len() / width;
        let full = width - width % 8;
        let mut late = Late::default();
        for j0 in (0..full).step_by(16) {
            let a = self.lanes(j0);
            if j0 + 16 <= full {
                let b = self.lanes(j0 + 8);
                for r in 0..rows {
                    let q = r * width + j0;
                    self.eight(&a, p, o, q, &mut late);
                    self.eight(&b, p, o, q + 8, &mut late);
                }
            } else {
                for r in 0..rows {
                    self.eight(&a, p, o, r * width + j0, &mut late);
                }
            }
        }
        for r in 0..rows {
            for j in full..width {
                let q = r * width + j;
                o[q] = self.sample(j, p[q]);
            }
        }
        self.finish(late, o);
    }

    /// The parameters of the eight columns `j0..j0 + 8`.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn lanes(&self, j0: usize) -> Lanes {
        use std::arch::x86_64::*;
        let m = self.maps;
        let param = |t: &[f32]| -> __m256 {
            bytemuck::cast(<[f32; 8]>::try_from(&t[j0..j0 + 8]).unwrap_or([0.0; 8]))
        };
        Lanes {
            lo: param(&m.lo),
            hi: param(&m.hi),
            inv: param(&m.inv),
            base: _mm256_mullo_epi32(
                _mm256_add_epi32(
                    _mm256_set1_epi32(j0 as i32),
                    _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7),
                ),
                _mm256_set1_epi32((m.bins + 1) as i32),
            ),
        }
    }

    /// Samples `q..q + 8` of `p` (on the lines of `line`) into `o`, the operations of
    /// [`Self::sample`]. With `then`, the lanes beyond their line's range get their value
    /// before `then` here and are queued in `late`, which [`Self::finish`] maps (AVX2 too).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    #[inline]
    fn eight(&self, line: &Lanes, p: &[f32], o: &mut [f32], q: usize, late: &mut Late) {
        use std::arch::x86_64::*;
        let m = self.maps;
        let v: [f32; 8] = p[q..q + 8].try_into().unwrap_or([0.0; 8]);
        let v = _mm256_add_ps(
            _mm256_mul_ps(_mm256_set1_ps(self.frame.scale), bytemuck::cast(v)),
            _mm256_set1_ps(self.frame.offset),
        );
        // max(v, lo) then min(., hi), the operand order of `locate`.
        let vc = _mm256_min_ps(_mm256_max_ps(v, line.lo), line.hi);
        let x = _mm256_mul_ps(_mm256_sub_ps(vc, line.lo), line.inv);
        let xk = _mm256_max_ps(x, _mm256_setzero_ps());
        let k = _mm256_cvttps_epi32(_mm256_min_ps(xk, _mm256_set1_ps((m.bins - 1) as f32)));
        let f = _mm256_sub_ps(x, _mm256_cvtepi32_ps(k));
        let idx = _mm256_add_epi32(line.base, k);
        let y = if let Some((_, t)) = self.then {
            let y = look!(t, idx, f);
            // Not `v == vc` in `sample` (unordered: a NaN lane is queued too), or a bin
            // marked NaN.
            let beyond = _mm256_movemask_ps(_mm256_or_ps(
                _mm256_cmp_ps::<_CMP_NEQ_UQ>(v, vc),
                _mm256_cmp_ps::<_CMP_UNORD_Q>(y, y),
            ));
            if beyond != 0 {
                // The value before `then`: the maps' own table, as below.
                let y = _mm256_add_ps(look!(&m.edges, idx, f), _mm256_sub_ps(v, vc));
                let y = _mm256_mul_ps(
                    _mm256_sub_ps(y, _mm256_set1_ps(self.back.offset)),
                    _mm256_set1_ps(self.back.scale),
                );
                late.queue(q, beyond, bytemuck::cast(y));
            }
            y
        } else {
            let y = _mm256_add_ps(look!(&m.edges, idx, f), _mm256_sub_ps(v, vc));
            _mm256_mul_ps(
                _mm256_sub_ps(y, _mm256_set1_ps(self.back.offset)),
                _mm256_set1_ps(self.back.scale),
            )
        };
        o[q..q + 8].copy_from_slice(&bytemuck::cast::<__m256, [f32; 8]>(y));
    }

    /// Maps the queued samples through `then` and writes them.
    #[cfg(target_arch = "x86_64")]
    fn finish(&self, mut late: Late, o: &mut [f32]) {
        if let Some((g, _)) = self.then {
            g.apply_seq(SimdLevel::Avx2, &mut late.value);
            for (&q, &y) in late.at.iter().zip(&late.value) {
                o[q] = y;
            }
        }
    }
}

/// Samples of a run beyond their line's range, with their value before `then`.
#[cfg(target_arch = "x86_64")]
#[derive(Default)]
struct Late {
    at: Vec<usize>,
    value: Vec<f32>,
}

#[cfg(target_arch = "x86_64")]
impl Late {
    /// Queues the lanes of `mask` of the eight samples from `q` (values `before`).
    #[cold]
    fn queue(&mut self, q: usize, mask: i32, before: [f32; 8]) {
        for (i, &b) in before.iter().enumerate() {
            if mask >> i & 1 == 1 {
                self.at.push(q + i);
                self.value.push(b);
            }
        }
    }
}

/// The parameters of eight lanes' lines.
#[cfg(target_arch = "x86_64")]
struct Lanes {
    lo: std::arch::x86_64::__m256,
    hi: std::arch::x86_64::__m256,
    inv: std::arch::x86_64::__m256,
    /// `line · (bins + 1)` in each lane.
    base: std::arch::x86_64::__m256i,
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
    use crate::axis::Axis;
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
        cols.apply(
            Affine::IDENTITY,
            None,
            &[0.0, 0.0, 1.0, 1.0, 2.0, 2.0],
            &mut out,
        );
        assert_eq!(out, vec![1.0, 0.0, 2.0, 2.0, 3.0, 4.0]);
        let rows = LineMaps::from_sorted(Axis::Rows.lines(3, 2), 3, &sorted, &targets, 4);
        rows.apply(
            Affine::IDENTITY,
            None,
            &[0.0, 1.0, 2.0, 0.0, 1.0, 2.0],
            &mut out,
        );
        assert_eq!(out, vec![1.0, 2.0, 3.0, 0.0, 2.0, 4.0]);
        // A frame at twice the key frame's scale: to the key's scale, mapped, back.
        let half = Affine {
            scale: 0.5,
            offset: 0.0,
        };
        cols.apply(half, None, &[0.0, 0.0, 2.0, 2.0, 4.0, 4.0], &mut out);
        assert_eq!(out, vec![2.0, 0.0, 4.0, 4.0, 6.0, 8.0]);
    }

    /// A smooth monotone global map over -200..400 (a specification): knots `from` onto
    /// `to`.
    fn specification() -> KnotMap {
        let from: Vec<f32> = (0..=600).map(|i| i as f32 - 200.0).collect();
        let to: Vec<f32> = from
            .iter()
            .map(|&x| 1.1 * x + 3.0 + 4.0 * (x / 40.0).sin())
            .collect();
        KnotMap::new(&from, &to)
    }

    /// Maps learned on a random plane and applied to another, by both builds, followed by
    /// `then` or not.
    fn both_builds(
        axis: Axis,
        w: usize,
        h: usize,
        seed: u64,
        then: Option<&KnotMap>,
    ) -> (Vec<f32>, Vec<f32>) {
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
        maps.apply_at(SimdLevel::Portable, frame, then, &plane, &mut a);
        maps.apply_at(SimdLevel::Avx2, frame, then, &plane, &mut b);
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
            let g = specification();
            for then in [None, Some(&g)] {
                let (a, b) = both_builds(axis, w, h, w as u64, then);
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(
                    bits(&a),
                    bits(&b),
                    "{axis:?} {w}x{h} then {}",
                    then.is_some()
                );
                assert!(a.iter().all(|v| v.is_finite()));
            }
        }
    }

    #[test]
    fn a_specification_folded_into_the_maps_is_the_two_steps_up_to_the_bins() {
        // Two lines of 2000 samples (t = 1.5u − 7 plus a wiggle), 128 bins, a frame at
        // another global scale, then a specification g: the folded table against
        // map-then-g, pixel by pixel. A smooth g, then one with a jump of 200 (a gap of the
        // frame's histogram), whose bins the midpoint test sends to the exact path.
        let n = 2000;
        let lines = Axis::Columns.lines(2, n);
        let mut sorted = vec![0.0f32; 2 * n];
        let mut targets = vec![0.0f32; 2 * n];
        for l in 0..2 {
            for r in 0..n {
                let u = r as f32 * 0.1 - 50.0 + l as f32;
                sorted[l * n + r] = u;
                targets[l * n + r] = 1.5 * u - 7.0 + (u / 9.0).sin();
            }
        }
        let maps = LineMaps::from_sorted(lines, n, &sorted, &targets, MAP_BINS);
        let frame = Affine {
            scale: 0.98,
            offset: 1.5,
        };
        let from: Vec<f32> = (0..=600).map(|i| i as f32 - 200.0).collect();
        let jump: Vec<f32> = from
            .iter()
            .map(|&x| if x < 100.0 { x } else { x + 200.0 })
            .collect();
        // Row-major 2-column plane: values inside and beyond the lines' ranges.
        let plane: Vec<f32> = (0..2 * n).map(|i| (i / 2) as f32 * 0.12 - 70.0).collect();
        // (g, the largest error allowed inside the ranges): for the smooth g, its
        // interpolation error over a bin of 1.5 (g'' ≤ 4/1600: 1.5² · 0.0025 / 8 ≈ 7e-4)
        // plus f32 rounding (the outputs span about 300); with the jump, the jump's bins
        // are exact and the others see a line of slope 1.
        for (g, allowed) in [
            (specification(), 2e-3f32),
            (KnotMap::new(&from, &jump), 2e-3),
        ] {
            let mut two = vec![0.0f32; 2 * n];
            maps.apply_at(SimdLevel::Portable, frame, None, &plane, &mut two);
            for y in two.iter_mut() {
                *y = g.map(*y);
            }
            for level in [SimdLevel::Portable, SimdLevel::Avx2] {
                let mut one = vec![0.0f32; 2 * n];
                maps.apply_at(level, frame, Some(&g), &plane, &mut one);
                let (mut inside, mut beyond) = (0.0f32, 0usize);
                for (q, (&a, &b)) in one.iter().zip(&two).enumerate() {
                    let l = q % 2;
                    let v = frame.scale * plane[q] + frame.offset;
                    if v < maps.lo[l] || v > maps.hi[l] {
                        // Beyond a line's range both maps are taken exactly.
                        assert_eq!(a.to_bits(), b.to_bits(), "sample {q}");
                        beyond += 1;
                    } else {
                        inside = inside.max((a - b).abs());
                    }
                }
                assert!(
                    inside < allowed,
                    "max |folded − two steps| inside = {inside}"
                );
                assert!(beyond > 100, "{beyond} samples beyond the ranges");
            }
        }
        // Without the midpoint test the jump's bins would be interpolated across: the
        // folded table alone is off by up to half the jump there.
        let g = KnotMap::new(&from, &jump);
        let folded = maps.composed(SimdLevel::Portable, frame, &g);
        assert!(
            folded.iter().any(|v| v.is_nan()),
            "the jump's bins are marked"
        );
        assert!(folded.iter().filter(|v| v.is_nan()).count() <= 4);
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

//! The target kernels (weighted sums of whole sorted lines, per scale or for a group of scales)
//! and their dispatch on the CPU level of [`crate::simd`]; the AVX2 builds are in `avx2`.

use super::*;

/// For each line l = l0 + q: `dsts[q][r] = g[0] S_l[r] + Σ_{k=1..n} g[k] (S_{l+k}[r] + S_{l−k}[r])`
/// with the mirrored line indices `taps[q n + k − 1] = (l + k, l − k)` (thesis Part II §4.3,
/// step 2), then the ranks of each tie group `groups[q]` = (first rank, count) replaced by
/// the mean of their targets (step 3).
pub(crate) fn target_lines(job: &LineJob<'_>, dsts: &mut [&mut [f32]]) {
    run_kernel(Kernel::Lines(job, dsts));
}

/// One call of a target kernel: a run of lines at one scale, or one line at a group of
/// scales.
pub(crate) enum Kernel<'j, 'a, 'd, 'e> {
    /// [`convolve_lines`] and the tie means of each line.
    Lines(&'j LineJob<'a>, &'d mut [&'e mut [f32]]),
    /// [`convolve_scales`]: the job, the pair-sum buffer and the line's targets.
    Scales(&'j ScalesJob<'a>, &'d mut Vec<f32>, &'d mut [Lanes]),
}

/// Runs a target kernel at the process' [`simd::level`](crate::simd::level) (detected once,
/// not per call): the AVX2 build where the CPU has it, eight lanes instead of four and without
/// FMA, so every lane performs the very operations of the portable build in the same order
/// and both give the same bits (tested).
pub(crate) fn run_kernel(kernel: Kernel<'_, '_, '_, '_>) {
    run_kernel_at(crate::simd::level(), kernel);
}

/// Runs a target kernel in the build `level`; returns the build that ran (the portable one
/// when AVX2 is asked for on a CPU without it).
pub(crate) fn run_kernel_at(level: SimdLevel, kernel: Kernel<'_, '_, '_, '_>) -> SimdLevel {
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
pub(crate) fn run_kernel_portable(kernel: Kernel<'_, '_, '_, '_>) {
    match kernel {
        Kernel::Lines(job, dsts) => job.run::<32>(dsts),
        Kernel::Scales(job, pairs, slot) => {
            convolve_scales::<16>(job, pairs, slot, transpose_tile::<16>)
        }
    }
}

/// The inputs of [`target_lines`] for a run of consecutive lines `l0, l0 + 1, …`.
pub(crate) struct LineJob<'a> {
    /// The sorted lines, `pitch` apart.
    pub(crate) sorted: &'a [f32],
    pub(crate) pitch: usize,
    /// Samples per line.
    pub(crate) nr: usize,
    pub(crate) l0: usize,
    /// The half kernel.
    pub(crate) g: &'a [f32],
    /// `taps[q n + k − 1] = (l + k, l − k)`, mirrored.
    pub(crate) taps: &'a [(usize, usize)],
    /// The tie groups of each line.
    pub(crate) groups: &'a [&'a [(u32, u32)]],
}

impl LineJob<'_> {
    /// The weighted sums in blocks of `B` ranks, then the tie means.
    #[inline(always)]
    pub(crate) fn run<const B: usize>(&self, dsts: &mut [&mut [f32]]) {
        convolve_lines::<B>(self, dsts);
        for (gr, dst) in self.groups.iter().zip(dsts.iter_mut()) {
            average_ties(gr, dst);
        }
    }
}

/// The inputs of [`convolve_scales`]: one line at up to [`GROUP`] scales.
pub(crate) struct ScalesJob<'a> {
    /// The sorted lines, `pitch` apart.
    pub(crate) sorted: &'a [f32],
    pub(crate) pitch: usize,
    /// Samples per line.
    pub(crate) nr: usize,
    /// The line.
    pub(crate) l: usize,
    /// The half kernels, each of two taps or more.
    pub(crate) kernels: &'a [Vec<f32>],
    /// `taps[k − 1] = (l + k, l − k)`, mirrored, up to the longest kernel.
    pub(crate) taps: &'a [(usize, usize)],
}

/// The targets of line l at every scale of `job`: `slot[r].0[s]` gets exactly the value
/// [`convolve_lines`] computes for rank r with kernel s (the same operations in the same
/// order), but the pair sums `S_{l+k}[r] + S_{l−k}[r]` of a block of `B` ranks are computed
/// once for all the scales, and the neighbouring lines are read once.
/// `store` writes a block of targets, scale-major (`tile[s][t]`: scale s, rank r0 + t), into
/// the rank-major `slot[r0..r0 + B]`: a transposition, plain or in AVX2 shuffles.
#[inline(always)]
pub(crate) fn convolve_scales<const B: usize>(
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
pub(crate) fn transpose_tile<const B: usize>(tile: &[[f32; B]; GROUP], out: &mut [Lanes]) {
    for (t, o) in out.iter_mut().enumerate().take(B) {
        for s in 0..GROUP {
            o.0[s] = tile[s][t];
        }
    }
}

/// [`average_ties`] for every scale of a line's targets: the same f64 sums in rank order.
pub(crate) fn average_tie_lanes(groups: &[(u32, u32)], slot: &mut [Lanes]) {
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
pub(crate) fn average_ties(groups: &[(u32, u32)], dst: &mut [f32]) {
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
/// prefetchers follow them, which they would not if the lines of a block were looped over
/// inside each rank block). The block size changes the speed, not the operations of any one rank.
#[inline(always)]
pub(crate) fn convolve_lines<const B: usize>(job: &LineJob<'_>, dsts: &mut [&mut [f32]]) {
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

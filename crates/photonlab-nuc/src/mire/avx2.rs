//! The AVX2 builds of the target kernels (no FMA: the same operations as the portable build,
//! hence the same bits; tested equal).

use super::*;

/// [`run_kernel`] compiled for AVX2 (no FMA: no contraction, identical results).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(crate) fn run_kernel_avx2(kernel: Kernel<'_, '_, '_, '_>) {
    match kernel {
        Kernel::Lines(job, dsts) => job.run::<64>(dsts),
        // The closure inherits AVX2, so the shuffles are safe to call in it.
        Kernel::Scales(job, pairs, slot) => {
            convolve_scales::<32>(job, pairs, slot, |tile, out| transpose_tile_avx2(tile, out))
        }
    }
}

/// [`transpose_tile`] in 8x8 blocks of AVX2 shuffles (data movement only: the same bits).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(crate) fn transpose_tile_avx2<const B: usize>(tile: &[[f32; B]; GROUP], out: &mut [Lanes]) {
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

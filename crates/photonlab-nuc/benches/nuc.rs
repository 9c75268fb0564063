//! Benchmarks of the speed targets (medians are what the documentation reports):
//! - automatic MIRE (17 scales) on a 640x512 16-bit frame, whole pipeline in memory: one call
//!   of `mire` (fresh buffers) and frame after frame with a reused `MireContext`;
//! - ADMIRE on the same frame, and its adaptive step and noise estimate alone;
//! - `denoise dct` (8x8, grey 512x512), to compare with OpenCV's `xphoto.dctDenoising`
//!   (`bench/dct_vs_opencv.py`).
//!
//! The 640x512 frame is the bundled FLIR T420 raw frame (320x240 u16 counts, real column
//! stripes and integer ties) mirror-tiled to 640x512.
//!
//! `cargo bench -p photonlab-nuc --bench nuc`

use criterion::{black_box, criterion_main, Criterion};
use photonlab_core::Image;
use photonlab_io::read_image;
use photonlab_nuc::{admire, dct_denoise, mire, AdmireConfig, Axis, DctConfig, MireConfig};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use std::path::Path;

fn asset(rel: &str) -> Image {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets")
        .join(rel);
    match read_image(&p) {
        Ok(l) => l.image,
        Err(e) => panic!("cannot read {}: {e}", p.display()),
    }
}

/// The T420 frame mirror-tiled to `w` x `h`.
fn frame(w: usize, h: usize) -> Image {
    let t = asset("infrared/flir_t420.fff");
    let (tw, th) = (t.width(), t.height());
    let m = |i: usize, n: usize| {
        let k = i % (2 * n);
        if k < n {
            k
        } else {
            2 * n - 1 - k
        }
    };
    let data = (0..w * h)
        .map(|i| t.get(0, m(i % w, tw), m(i / w, th)))
        .collect();
    Image::grey(w, h, data).unwrap_or_else(|e| panic!("{e}"))
}

fn benches(c: &mut Criterion) {
    let f = frame(640, 512);
    let mut g = c.benchmark_group("nuc");
    g.sample_size(30);
    g.bench_function("mire_auto_640x512_u16", |b| {
        b.iter(|| mire(black_box(&f), &MireConfig::default()).map(|r| r.s_star))
    });
    // Frame after frame, as a camera pipeline (and video NUC) runs it: the rankings and
    // target buffers are reused, so no page is faulted in per frame.
    let mut ctx = photonlab_nuc::mire::MireContext::new();
    g.bench_function("mire_auto_640x512_u16_per_frame", |b| {
        b.iter(|| {
            ctx.mire(black_box(&f), &MireConfig::default())
                .map(|r| r.s_star)
        })
    });
    g.bench_function("admire_640x512_u16", |b| {
        b.iter(|| admire(black_box(&f), &AdmireConfig::default()).map(|r| r.s_star))
    });
    // ADMIRE's two other phases alone: the adaptive step, and the noise estimate.
    let adaptive = AdmireConfig {
        denoise: false,
        ..AdmireConfig::default()
    };
    g.bench_function("admire_adaptive_step_640x512_u16", |b| {
        b.iter(|| admire(black_box(&f), &adaptive).map(|r| r.s_star))
    });
    // The coherence test of MIRE's automatic scan alone (part of mire_auto above).
    g.bench_function("line_coherence_640x512_u16", |b| {
        b.iter(|| photonlab_nuc::metrics::line_coherence(black_box(&f), Axis::Columns))
    });
    g.bench_function("estimate_sigma_640x512_u16", |b| {
        b.iter(|| photonlab_nuc::estimate_sigma(black_box(&f)))
    });
    let t420 = asset("infrared/flir_t420.fff");
    g.bench_function("mire_auto_t420_320x240", |b| {
        b.iter(|| mire(black_box(&t420), &MireConfig::default()).map(|r| r.s_star))
    });
    let clean = asset("images/camera.png");
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let noise = Normal::new(0.0f32, 20.0).unwrap_or_else(|e| panic!("{e}"));
    let noisy = clean
        .map_planes(|p| p.iter().map(|&v| v + noise.sample(&mut rng)).collect())
        .unwrap_or_else(|e| panic!("{e}"));
    g.bench_function("dct_denoise_8x8_grey_512", |b| {
        b.iter(|| dct_denoise(black_box(&noisy), &DctConfig::new(20.0)).map(|i| i.width()))
    });
    g.finish();
}

#[allow(missing_docs)]
mod group {
    criterion::criterion_group!(nuc, super::benches);
}
use group::nuc;
criterion_main!(nuc);

//! The per-frame video corrector at 1280x1024: `VideoCorrector::push` of a
//! 16-bit frame (MIRE, quantile knots, the temporal midway of the frame leaving the window)
//! with `--s auto`, `--s fixed` and `--s tracked`, in memory (the whole process with I/O:
//! `bench/video_hd.sh`).
//!
//! The frames: the bundled FLIR T420 raw frame (320x240 u16 counts, real column stripes)
//! mirror-tiled to 1280x1024 and shifted by one column per frame (a pan), with a global gain
//! jitter of ±2% (the flicker the temporal midway removes), rounded to integer counts.
//!
//! `cargo bench -p photonlab-nuc --bench video_hd`

use criterion::{black_box, criterion_main, BatchSize, Criterion};
use photonlab_core::Image;
use photonlab_io::read_image;
use photonlab_nuc::video::{ScalePolicy, VideoConfig, VideoCorrector, TRACKED_DEFAULT};
use std::path::Path;

/// Frames in the cycle pushed by the benchmark (more than 2W + 1, so the window is full).
const FRAMES: usize = 24;

fn frames(w: usize, h: usize) -> Vec<Image> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/infrared/flir_t420.fff");
    let t = match read_image(&p) {
        Ok(l) => l.image,
        Err(e) => panic!("cannot read {}: {e}", p.display()),
    };
    let (tw, th) = (t.width(), t.height());
    let m = |i: usize, n: usize| {
        let k = i % (2 * n);
        if k < n {
            k
        } else {
            2 * n - 1 - k
        }
    };
    (0..FRAMES)
        .map(|k| {
            // A deterministic jitter in [-2%, 2%].
            let gain = 1.0 + 0.02 * (((k * 7919) % 101) as f32 / 50.0 - 1.0);
            let data = (0..w * h)
                .map(|i| (gain * t.get(0, m(i % w + k, tw), m(i / w, th))).round())
                .collect();
            Image::grey(w, h, data).unwrap_or_else(|e| panic!("{e}"))
        })
        .collect()
}

fn benches(c: &mut Criterion) {
    let seq = frames(1280, 1024);
    let mut g = c.benchmark_group("video_hd");
    g.sample_size(20);
    let fixed = ScalePolicy::FixedFromFirst { frames: 1 };
    for (name, policy, map_every) in [
        ("push_1280x1024_u16_auto", ScalePolicy::PerFrame, 1),
        ("push_1280x1024_u16_fixed", fixed, 1),
        ("push_1280x1024_u16_tracked", TRACKED_DEFAULT, 1),
        // Key frames every 8 frames, their column maps in between (the mean over frames).
        (
            "push_1280x1024_u16_auto_map_every_8",
            ScalePolicy::PerFrame,
            8,
        ),
        ("push_1280x1024_u16_fixed_map_every_8", fixed, 8),
    ] {
        let mut v = VideoCorrector::new(VideoConfig {
            policy,
            map_every,
            ..VideoConfig::default()
        })
        .unwrap_or_else(|e| panic!("{e}"));
        let mut k = 0;
        // The streaming pipeline's push: the decoded frame handed over (its copy is made
        // outside the timing).
        g.bench_function(name, |b| {
            b.iter_batched(
                || {
                    k += 1;
                    seq[(k - 1) % FRAMES].clone()
                },
                |frame| v.push_owned(black_box(frame)).map(|f| f.len()),
                BatchSize::LargeInput,
            )
        });
    }
    g.finish();
}

#[allow(missing_docs)]
mod group {
    criterion::criterion_group!(video_hd, super::benches);
}
use group::video_hd;
criterion_main!(video_hd);

//! Unit tests of the parent module (kept beside it so that the module stays one concern).

use super::acquisition::{acquire_plane, mirror_into};
use super::*;
use crate::camera::deconvolve::{blur_transfer, check_invertible, deconvolve_rows};
use crate::camera::deconvolve::{Boundary, Filter};
use crate::code::catalog::BuiltinCode;
use crate::code::Code;
use crate::error::FlutterError;
use crate::theory::snr::check_analog;
use crate::theory::snr::ShutterKind;
use num_complex::Complex64;
use photonlab_core::SampleFormat;
use photonlab_core::{metrics, Image};
use photonlab_io::{read_image, write_image};
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn asset(name: &str) -> Image {
    read_image(&root().join("assets/images").join(name))
        .unwrap()
        .image
}

fn config(code: Code, velocity: f64, kind: ShutterKind, seed: u64) -> SimulationConfig {
    SimulationConfig {
        code,
        velocity,
        kind,
        snr: 100.0,
        seed,
        direction: Direction::Rows,
        boundary: Boundary::Mirror,
        filter: Filter::Inverse,
        margin: None,
        interior: None,
    }
}

fn builtin(name: &str) -> Code {
    BuiltinCode::from_name(name).unwrap().code(1.0).unwrap()
}

#[test]
fn periodic_deconvolution_of_the_expected_image_returns_the_input() {
    let u = asset("camera.png").crop(100, 100, 200, 64).unwrap();
    for (name, v) in [
        ("agrawal", 1.0),
        ("random", 0.7),
        ("mip", 1.3),
        ("sinc", 1.0),
    ] {
        let cfg = config(builtin(name), v, ShutterKind::Numerical, 0);
        let (_, expected) = acquire_plane(u.plane(0), 200, &cfg, 0).unwrap();
        // The acquisition is the periodic blur of the mirror-extended rows, cropped back...
        let mut ext = vec![0.0f32; 400 * 64];
        for (row, src) in ext.chunks_mut(400).zip(u.plane(0).chunks(200)) {
            let mut tmp = vec![0.0f64; 400];
            mirror_into(src, &mut tmp);
            row.iter_mut().zip(&tmp).for_each(|(d, &t)| *d = t as f32);
        }
        let h = blur_transfer(&cfg.code, v, 400);
        let blurred = photonlab_core::fft::filter_rows(&ext, 400, &h).unwrap();
        for (row, e) in blurred.chunks(400).zip(expected.chunks(200)) {
            for (a, b) in row[..200].iter().zip(e) {
                assert!((a - b).abs() < 1e-3, "{name}: {a} vs {b}");
            }
        }
    }
    // The production deconvolution undoes it. With an even kernel (the snapshot's box,
    // centred) the blur of a mirror-symmetric row is mirror-symmetric, so the mirror
    // boundary of `deconvolve_rows` is exact on the uncropped acquisition: it must give
    // the scene back. (For the other codes `deconvolve_rows` is checked against a dense
    // circulant solve in `deconvolve::tests`.)
    for v in [0.7, 1.0, 1.3] {
        let cfg = config(builtin("snapshot"), v, ShutterKind::Numerical, 0);
        let (_, expected) = acquire_plane(u.plane(0), 200, &cfg, 0).unwrap();
        let back = deconvolve_rows(
            &expected,
            200,
            &cfg.code,
            v,
            Filter::Inverse,
            Boundary::Mirror,
        )
        .unwrap();
        let err = back
            .iter()
            .zip(u.plane(0))
            .map(|(a, b)| (a - b).abs())
            .fold(0.0f32, f32::max);
        assert!(err < 1e-4 * 255.0, "snapshot v={v}: max error {err}");
        // Not trivially: the acquisition is blurred (a box of v pixels).
        let blur = expected
            .iter()
            .zip(u.plane(0))
            .map(|(a, b)| (a - b).abs())
            .fold(0.0f32, f32::max);
        assert!(
            blur > 1.0,
            "snapshot v={v}: blur changes the image by only {blur}"
        );
    }
}

#[test]
fn expected_image_matches_golden() {
    // Deterministic part of the simulator: the noiseless expected observation.
    let u = asset("camera.png").crop(200, 150, 96, 48).unwrap();
    let cfg = config(builtin("agrawal"), 1.0, ShutterKind::Numerical, 0);
    let (_, expected) = acquire_plane(u.plane(0), 96, &cfg, 0).unwrap();
    let got = Image::grey(96, 48, expected).unwrap();
    let path = root().join("crates/photonlab-flutter/tests/golden/expected_agrawal_v1.tiff");
    // `REGENERATE_FLUTTER_GOLDEN=1 cargo test -p photonlab-flutter --release golden`
    // rewrites the file after an intended change, and fails so that a regenerating run can
    // never pass (in CI or anywhere): rerun without the variable, review, commit.
    if std::env::var_os("REGENERATE_FLUTTER_GOLDEN").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        write_image(&path, &got, SampleFormat::F32).unwrap();
        panic!(
            "regenerated {}; rerun without REGENERATE_FLUTTER_GOLDEN",
            path.display()
        );
    }
    let loaded = read_image(&path).unwrap();
    assert_eq!(loaded.format, SampleFormat::F32);
    let golden = loaded.image;
    assert_eq!(
        (golden.width(), golden.height(), golden.channels()),
        (got.width(), got.height(), got.channels()),
        "the golden image has another size"
    );
    let err = metrics::rmse(&golden, &got, 0).unwrap();
    assert!(
        err < 1e-4,
        "expected observation drifted from the golden image: rmse {err}"
    );
    // The expected observation integrates u over 26 open slots: its mean is 26 × mean(u)
    // (DC gain α̂(0) = ΔtΣα_k), up to what the mirrored scene brings in at the edges.
    assert!((got.mean(0) - 26.0 * u.mean(0)).abs() < 2e-2 * 26.0 * u.mean(0));
}

/// Every (code, shutter, velocity) of the theory test: each invertible built-in code at
/// v ∈ {0.5, 1, 1.5}, numerical, and analog where its gains lie in [0, 1]. Pinned, so that
/// a case that silently drops out (a code that stops being invertible, an analog check
/// that starts refusing) fails the test instead of shrinking it.
/// Every (code, shutter, velocity) of the theory test: each invertible built-in code at
/// v ∈ {0.5, 1, 1.5}, numerical, and analog where its gains lie in [0, 1] (the
/// accumulation code is invertible at none of them). Pinned, so that a case that silently
/// drops out (a code that stops being invertible, an analog check that starts refusing)
/// fails the test instead of shrinking it.
const THEORY_CASES: [(&str, ShutterKind, f64); 24] = [
    ("snapshot", ShutterKind::Numerical, 0.5),
    ("snapshot", ShutterKind::Numerical, 1.0),
    ("snapshot", ShutterKind::Numerical, 1.5),
    ("snapshot", ShutterKind::Analog, 0.5),
    ("snapshot", ShutterKind::Analog, 1.0),
    ("snapshot", ShutterKind::Analog, 1.5),
    ("agrawal", ShutterKind::Numerical, 0.5),
    ("agrawal", ShutterKind::Numerical, 1.0),
    ("agrawal", ShutterKind::Numerical, 1.5),
    ("agrawal", ShutterKind::Analog, 0.5),
    ("agrawal", ShutterKind::Analog, 1.0),
    ("agrawal", ShutterKind::Analog, 1.5),
    ("random", ShutterKind::Numerical, 0.5),
    ("random", ShutterKind::Numerical, 1.0),
    ("random", ShutterKind::Numerical, 1.5),
    ("mip", ShutterKind::Numerical, 0.5),
    ("mip", ShutterKind::Numerical, 1.0),
    ("mip", ShutterKind::Numerical, 1.5),
    ("sinc", ShutterKind::Numerical, 0.5),
    ("sinc", ShutterKind::Numerical, 1.0),
    ("sinc", ShutterKind::Numerical, 1.5),
    ("mip-ideal", ShutterKind::Numerical, 0.5),
    ("mip-ideal", ShutterKind::Numerical, 1.0),
    ("mip-ideal", ShutterKind::Numerical, 1.5),
];

/// The invertible, realisable (code, shutter, velocity) cases, in the order of
/// [`BuiltinCode::ALL`].
fn theory_cases() -> Vec<(&'static str, ShutterKind, f64)> {
    let mut cases = Vec::new();
    for code in BuiltinCode::ALL {
        let c = code.code(1.0).unwrap();
        for kind in [ShutterKind::Numerical, ShutterKind::Analog] {
            if kind == ShutterKind::Analog && check_analog(&c).is_err() {
                continue;
            }
            for v in [0.5, 1.0, 1.5] {
                if check_invertible(&c, v).is_ok() {
                    cases.push((code.name(), kind, v));
                }
            }
        }
    }
    cases
}

/// The bands of the theory test: 128 full-width rows (the whole extent along the blur) of
/// camera and moon.
fn theory_images() -> [(&'static str, Image); 2] {
    let band = |name: &str| asset(name).crop(0, 0, 512, 128).unwrap();
    [("camera", band("camera.png")), ("moon", band("moon.png"))]
}

/// measured / predicted photon noise of one case, averaged over `seeds`.
fn noise_ratio(
    u: &Image,
    name: &str,
    kind: ShutterKind,
    v: f64,
    boundary: Boundary,
    seeds: &[u64],
) -> f64 {
    seeds
        .iter()
        .map(|&seed| {
            let mut cfg = config(builtin(name), v, kind, seed);
            cfg.boundary = boundary;
            let sim = simulate(u, &cfg).unwrap();
            let m = evaluate(&sim, &cfg).unwrap();
            m.noise_rmse / m.predicted_rmse
        })
        .sum::<f64>()
        / seeds.len() as f64
}

#[test]
fn photon_noise_after_deconvolution_matches_the_theory() {
    // Thm III.1.3 / IV.1.2: noise_rmse within 3% of predicted_rmse in every single case,
    // each (code, shutter, velocity) of the pinned list on each image, mirror boundary,
    // the mean of seeds 1 and 2. The images are crops: on the whole camera image the codes
    // with long inverse kernels see more of the frame than the interior whose mean the
    // prediction uses, and fall below it.
    assert_eq!(theory_cases(), THEORY_CASES, "the list of cases changed");
    let mut worst = (0.0_f64, String::new());
    for (iname, u) in &theory_images() {
        for &(name, kind, v) in &THEORY_CASES {
            let ratio = noise_ratio(u, name, kind, v, Boundary::Mirror, &[1, 2]);
            let case = format!("{name} {kind:?} v={v} {iname}");
            if (ratio - 1.0).abs() > worst.0 {
                worst = ((ratio - 1.0).abs(), case.clone());
            }
            assert!(
                (ratio - 1.0).abs() < 0.03,
                "{case}: measured/predicted = {ratio:.4}"
            );
        }
    }
    eprintln!(
        "worst |measured/predicted - 1| = {:.4} ({})",
        worst.0, worst.1
    );
}

#[test]
fn least_squares_photon_noise_matches_the_theory() {
    // The least-squares boundary restores the window with the inverse filter's noise too
    // (one seed, camera band). The 52-tap `mip` code is included: with its peak tap restored
    // it is far from singular, unlike the 51 printed values.
    let [(_, camera), _] = theory_images();
    let mut worst = (0.0_f64, String::new());
    for &(name, kind, v) in &THEORY_CASES {
        let ratio = noise_ratio(&camera, name, kind, v, Boundary::Lsq, &[1]);
        let case = format!("{name} {kind:?} v={v}");
        if (ratio - 1.0).abs() > worst.0 {
            worst = ((ratio - 1.0).abs(), case.clone());
        }
        assert!(
            (ratio - 1.0).abs() < 0.03,
            "{case}: measured/predicted = {ratio:.4}"
        );
    }
    eprintln!(
        "lsq: worst |measured/predicted - 1| = {:.4} ({})",
        worst.0, worst.1
    );
}

#[test]
fn least_squares_boundary_has_a_much_smaller_bias_than_mirror() {
    let u = asset("camera.png").crop(0, 200, 512, 64).unwrap();
    for (name, v) in [
        ("agrawal", 1.0),
        ("agrawal", 0.5),
        ("random", 1.0),
        ("mip", 1.0),
    ] {
        let mut bias = [0.0; 2];
        for (i, b) in [Boundary::Mirror, Boundary::Lsq].into_iter().enumerate() {
            let mut cfg = config(builtin(name), v, ShutterKind::Numerical, 5);
            cfg.boundary = b;
            cfg.interior = Some(16);
            let sim = simulate(&u, &cfg).unwrap();
            bias[i] = evaluate(&sim, &cfg).unwrap().bias_rmse;
        }
        // Least squares on every observed pixel vs mirror on the cropped window, same
        // interior margin (16 px). Measured: Agrawal v=1 7.76 → 1.37, v=0.5 2.79 → 0.45,
        // mip 1.87 → 0.23; the random code only 2.73 → 1.46, hence its own bound. (For the
        // symmetric sinc code the mirror extension is already exact: both ≈ 0.)
        let factor = if name == "random" { 1.5 } else { 3.0 };
        assert!(
            bias[1] * factor < bias[0],
            "{name} v={v}: mirror bias {:.3}, lsq bias {:.3}",
            bias[0],
            bias[1]
        );
    }
}

/// Runs `f` on a rayon pool of exactly `threads` workers.
fn on_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

#[test]
fn identical_at_any_thread_count_and_column_direction_is_the_transpose() {
    // Explicit pools of 1, 2 and 3 workers (not the machine's default, which is 1 on a
    // one-core runner): numerical and analog shutters, mirror and least-squares boundaries.
    let u = asset("camera.png").crop(64, 64, 240, 200).unwrap();
    let mut cases = Vec::new();
    for (name, kind, boundary) in [
        ("random", ShutterKind::Numerical, Boundary::Mirror),
        ("agrawal", ShutterKind::Analog, Boundary::Mirror),
        ("agrawal", ShutterKind::Numerical, Boundary::Lsq),
        ("mip", ShutterKind::Numerical, Boundary::Lsq),
    ] {
        let mut cfg = config(builtin(name), 0.8, kind, 9);
        cfg.boundary = boundary;
        cases.push(cfg);
    }
    for cfg in &cases {
        let runs: Vec<Simulation> = [1, 2, 3]
            .into_iter()
            .map(|t| on_threads(t, || simulate(&u, cfg).unwrap()))
            .collect();
        for r in &runs[1..] {
            assert_eq!(
                r.acquired, runs[0].acquired,
                "{:?} {:?}",
                cfg.kind, cfg.boundary
            );
            assert_eq!(
                r.restored, runs[0].restored,
                "{:?} {:?}",
                cfg.kind, cfg.boundary
            );
            assert_eq!(r.restored_noiseless, runs[0].restored_noiseless);
        }
        let m: Vec<SimulationMetrics> = runs.iter().map(|r| evaluate(r, cfg).unwrap()).collect();
        assert!(m.iter().all(|x| x.rmse.to_bits() == m[0].rmse.to_bits()));
    }
    let cfg = &cases[0];
    let a = on_threads(1, || simulate(&u, cfg).unwrap());
    let mut cols = cfg.clone();
    cols.direction = Direction::Columns;
    let t = on_threads(2, || simulate(&u.transpose(), &cols).unwrap());
    assert_eq!(t.acquired.transpose(), a.acquired);
    assert_eq!(t.restored.transpose(), a.restored);
}

/// `∫_{-π}^{π} ‖α‖₁ / |α̂(vξ)|² dξ` (Thm IV.1.2) by a plain midpoint sum of the
/// definition (III.18), independent of the library's adaptive quadrature.
fn analog_noise_by_midpoint(code: &Code, v: f64) -> f64 {
    let n = 200_000;
    let h = 2.0 * std::f64::consts::PI / n as f64;
    let l1: f64 = code.coeffs().iter().map(|a| a.abs()).sum::<f64>() * code.dt();
    (0..n)
        .map(|i| {
            let xi = -std::f64::consts::PI + (i as f64 + 0.5) * h;
            let x = v * xi * code.dt();
            let sum: Complex64 = code
                .coeffs()
                .iter()
                .enumerate()
                .map(|(k, &a)| a * Complex64::from_polar(1.0, -(k as f64) * x))
                .sum();
            let s = if x == 0.0 {
                1.0
            } else {
                (x / 2.0).sin() / (x / 2.0)
            };
            let m = code.dt() * s.abs() * sum.norm();
            l1 / (m * m) * h
        })
        .sum()
}

#[test]
fn colour_channels_are_independent_and_predicted_per_channel() {
    // Three different grey images as the channels (means ≈ 118, 55, 25). Blur and noise
    // act along rows and every row has its own photon stream (channel c, row y: stream
    // c·h + y), so each channel must be, bit for bit, the grey simulation of the three
    // images stacked vertically, rows c·h..(c+1)·h: any mixing of channels, or a stream
    // shared between them, breaks the equality.
    let (w, h) = (512usize, 40usize);
    let planes: Vec<Vec<f32>> = [
        ("camera.png", 1.0f32),
        ("moon.png", 0.5),
        ("brick.png", 0.2),
    ]
    .iter()
    .map(|&(name, k)| {
        let g = asset(name).to_grey().crop(0, 100, w, h).unwrap();
        g.plane(0).iter().map(|v| v * k).collect()
    })
    .collect();
    let colour = Image::new(w, h, planes.clone()).unwrap();
    let stacked = Image::grey(w, 3 * h, planes.concat()).unwrap();
    for kind in [ShutterKind::Analog, ShutterKind::Numerical] {
        let cfg = config(builtin("agrawal"), 1.0, kind, 2);
        let sc = simulate(&colour, &cfg).unwrap();
        let sg = simulate(&stacked, &cfg).unwrap();
        let iw = sc.restored.width();
        for c in 0..3 {
            let rows = c * h * iw..(c + 1) * h * iw;
            assert_eq!(
                sc.restored.plane(c),
                &sg.restored.plane(0)[rows.clone()],
                "{kind:?} channel {c}"
            );
            assert_eq!(
                sc.restored_noiseless.plane(c),
                &sg.restored_noiseless.plane(0)[rows],
                "{kind:?} channel {c}"
            );
            let full = c * h * w..(c + 1) * h * w;
            assert_eq!(
                sc.acquired.plane(c),
                &sg.acquired.plane(0)[full],
                "{kind:?} channel {c}"
            );
        }
    }
    // The prediction is per channel, from that channel's mean: Thm IV.1.2 with the noise
    // integral summed directly, sqrt(mean_c (100/K²) N / 2π), averaged over the channels.
    let cfg = config(builtin("agrawal"), 1.0, ShutterKind::Analog, 2);
    let sim = simulate(&colour, &cfg).unwrap();
    let m = evaluate(&sim, &cfg).unwrap();
    let n = analog_noise_by_midpoint(&cfg.code, 1.0);
    let b = sim.interior;
    let truth = sim.truth.crop(b, 0, sim.truth.width() - 2 * b, h).unwrap();
    let per: Vec<f64> = (0..3)
        .map(|c| {
            (truth.mean(c) * 100.0 / (100.0 * 100.0) * n / (2.0 * std::f64::consts::PI)).sqrt()
        })
        .collect();
    assert!(per[0] > 1.5 * per[1] && per[1] > 1.3 * per[2], "{per:?}");
    let mean_pred = per.iter().sum::<f64>() / 3.0;
    assert!(
        (m.predicted_rmse - mean_pred).abs() < 1e-6 * mean_pred,
        "{} vs {mean_pred}",
        m.predicted_rmse
    );
    // And each channel's measured photon noise follows its own prediction.
    for c in 0..3 {
        let crop = |img: &Image| {
            let p = Image::grey(img.width(), h, img.plane(c).to_vec()).unwrap();
            p.crop(b, 0, p.width() - 2 * b, h).unwrap()
        };
        let noise = metrics::rmse(&crop(&sim.restored_noiseless), &crop(&sim.restored), 0).unwrap();
        eprintln!("channel {c}: noise {noise:.4}, predicted {:.4}", per[c]);
        assert!(
            (noise / per[c] - 1.0).abs() < 0.03,
            "channel {c}: {noise} vs {}",
            per[c]
        );
    }
}

#[test]
fn bad_requests_are_refused_with_reasons() {
    let u = asset("camera.png").crop(0, 0, 128, 16).unwrap();
    let mut cfg = config(builtin("agrawal"), 0.0, ShutterKind::Numerical, 0);
    assert!(simulate(&u, &cfg).is_err());
    cfg.velocity = 1.0;
    // 128 pixels cannot hold two 52-pixel margins, two interiors and a window.
    assert!(matches!(
        simulate(&u, &cfg),
        Err(FlutterError::Parameter { name: "input", .. })
    ));
    let cfg = config(builtin("accumulation"), 1.0, ShutterKind::Numerical, 0);
    assert!(matches!(
        simulate(&asset("camera.png"), &cfg),
        Err(FlutterError::NotInvertible { .. })
    ));
    let cfg = config(builtin("random"), 1.0, ShutterKind::Analog, 0);
    assert!(simulate(&asset("camera.png"), &cfg).is_err());
    let cfg = config(builtin("snapshot"), 2.5, ShutterKind::Numerical, 0);
    assert!(simulate(&asset("camera.png"), &cfg).is_err());
}

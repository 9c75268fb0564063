//! The camera simulator on the bundled 512x512 camera image: numerical (Agrawal and random
//! codes) and analog shutters, v = 1, Δt = 1, SNR 100, mirror and least-squares boundaries,
//! and the least-squares restoration alone (plan + rows, noisy and noiseless) (no file IO; the
//! CLI's end-to-end time with PNG IO is measured with hyperfine, see docs/performance.md), and the
//! velocity estimation on its acquisition.
#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion};
use photonlab_flutter::deconvolve::{
    deconvolve_rows, deconvolve_rows_lsq_reference, Boundary, Filter, LsqPlan,
};
use photonlab_flutter::estimate::{estimate_velocity, EstimateOptions};
use photonlab_flutter::simulate::{evaluate, simulate, Direction, SimulationConfig};
use photonlab_flutter::{BuiltinCode, ShutterKind};
use photonlab_io::read_image;
use std::path::Path;

fn bench_simulate(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/images/camera.png");
    let u = read_image(&path).expect("bundled camera image").image;
    let mut group = c.benchmark_group("simulate 512x512 v=1 dt=1 snr=100");
    group.sample_size(20);
    // Each lsq case is benchmarked right after its mirror twin, so that the ratio lsq/mirror
    // is measured under the same load (the machine is shared).
    for (name, kind, boundary) in [
        (
            BuiltinCode::Agrawal,
            ShutterKind::Numerical,
            Boundary::Mirror,
        ),
        (BuiltinCode::Agrawal, ShutterKind::Numerical, Boundary::Lsq),
        (
            BuiltinCode::Random,
            ShutterKind::Numerical,
            Boundary::Mirror,
        ),
        (BuiltinCode::Random, ShutterKind::Numerical, Boundary::Lsq),
        (BuiltinCode::Agrawal, ShutterKind::Analog, Boundary::Mirror),
        (BuiltinCode::Agrawal, ShutterKind::Analog, Boundary::Lsq),
    ] {
        let cfg = SimulationConfig {
            code: name.code(1.0).expect("built-in code"),
            velocity: 1.0,
            kind,
            snr: 100.0,
            seed: 1,
            direction: Direction::Rows,
            boundary,
            filter: Filter::Inverse,
            margin: None,
            interior: None,
        };
        // The mirror cases keep their historical names.
        let label = match boundary {
            Boundary::Mirror => format!("{} {}", name.name(), kind.name()),
            Boundary::Lsq => format!("{} {} lsq", name.name(), kind.name()),
        };
        group.bench_function(label, |b| {
            b.iter(|| {
                let sim = simulate(&u, &cfg).expect("simulation");
                evaluate(&sim, &cfg).expect("metrics")
            })
        });
    }
    group.finish();
}

/// The restoration step alone on the camera image's Agrawal acquisition (v = 1): both the
/// noisy and the noiseless planes, as `simulate` does; the dense f64 solver lsq replaced is
/// the "before" figure.
fn bench_restore(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/images/camera.png");
    let u = read_image(&path).expect("bundled camera image").image;
    let code = BuiltinCode::Agrawal.code(1.0).expect("built-in code");
    let cfg = SimulationConfig {
        code: code.clone(),
        velocity: 1.0,
        kind: ShutterKind::Numerical,
        snr: 100.0,
        seed: 1,
        direction: Direction::Rows,
        boundary: Boundary::Mirror,
        filter: Filter::Inverse,
        margin: None,
        interior: None,
    };
    let sim = simulate(&u, &cfg).expect("simulation");
    let (w, m) = (u.width(), sim.margin);
    let crop = |img: &photonlab_core::Image| {
        img.crop(m, 0, w - 2 * m, img.height())
            .expect("crop")
            .plane(0)
            .to_vec()
    };
    let (acq, exp) = (crop(&sim.acquired), crop(&sim.expected));
    let mut group = c.benchmark_group("restore 512x512 agrawal v=1, noisy + noiseless");
    group.sample_size(10);
    group.bench_function("mirror", |b| {
        b.iter(|| {
            for o in [&acq, &exp] {
                deconvolve_rows(o, w - 2 * m, &code, 1.0, Filter::Inverse, Boundary::Mirror)
                    .expect("mirror");
            }
        })
    });
    group.bench_function("lsq (plan + rows)", |b| {
        b.iter(|| {
            let plan = LsqPlan::new(&code, 1.0, w, m, Filter::Inverse).expect("plan");
            for o in [sim.acquired.plane(0), sim.expected.plane(0)] {
                plan.restore(o).expect("lsq");
            }
        })
    });
    group.bench_function("lsq plan only", |b| {
        b.iter(|| LsqPlan::new(&code, 1.0, w, m, Filter::Inverse).expect("plan"))
    });
    group.bench_function("dense f64 reference (before)", |b| {
        b.iter(|| {
            for o in [sim.acquired.plane(0), sim.expected.plane(0)] {
                deconvolve_rows_lsq_reference(o, w, m, &code, 1.0, Filter::Inverse)
                    .expect("reference");
            }
        })
    });
    group.finish();
}

fn bench_estimate(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/images/camera.png");
    let u = read_image(&path).expect("bundled camera image").image;
    let cfg = SimulationConfig {
        code: BuiltinCode::Agrawal.code(1.0).expect("built-in code"),
        velocity: 1.3,
        kind: ShutterKind::Numerical,
        snr: 100.0,
        seed: 1,
        direction: Direction::Rows,
        boundary: Boundary::Mirror,
        filter: Filter::Inverse,
        margin: None,
        interior: None,
    };
    let sim = simulate(&u, &cfg).expect("simulation");
    let mut group = c.benchmark_group("estimate velocity 512x512 agrawal");
    group.sample_size(20);
    group.bench_function("range 0.1:3", |b| {
        b.iter(|| {
            estimate_velocity(&sim.acquired, &cfg.code, EstimateOptions::default())
                .expect("estimate")
        })
    });
    group.finish();
}

criterion_group!(benches, bench_simulate, bench_restore, bench_estimate);
criterion_main!(benches);

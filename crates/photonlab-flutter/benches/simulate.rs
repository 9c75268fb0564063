//! The camera simulator on the bundled 512x512 camera image: numerical (Agrawal and random
//! codes) and analog shutters, v = 1, Δt = 1, SNR 100, mirror boundary (no file IO; the
//! CLI's end-to-end time with PNG IO is measured with hyperfine, see the README), and the
//! velocity estimation on its acquisition.
#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion};
use photonlab_core::io::read_image;
use photonlab_flutter::deconvolve::{Boundary, Filter};
use photonlab_flutter::estimate::{estimate_velocity, EstimateOptions};
use photonlab_flutter::simulate::{evaluate, simulate, Direction, SimulationConfig};
use photonlab_flutter::{BuiltinCode, ShutterKind};
use std::path::Path;

fn bench_simulate(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/images/camera.png");
    let u = read_image(&path).expect("bundled camera image").image;
    let mut group = c.benchmark_group("simulate 512x512 v=1 dt=1 snr=100");
    group.sample_size(20);
    for (name, kind) in [
        (BuiltinCode::Agrawal, ShutterKind::Numerical),
        (BuiltinCode::Random, ShutterKind::Numerical),
        (BuiltinCode::Agrawal, ShutterKind::Analog),
    ] {
        let cfg = SimulationConfig {
            code: name.code(1.0).expect("built-in code"),
            velocity: 1.0,
            kind,
            snr: 100.0,
            seed: 1,
            direction: Direction::Rows,
            boundary: Boundary::Mirror,
            filter: Filter::Inverse,
            margin: None,
            interior: None,
        };
        group.bench_function(format!("{} {}", name.name(), kind.name()), |b| {
            b.iter(|| {
                let sim = simulate(&u, &cfg).expect("simulation");
                evaluate(&sim, &cfg).expect("metrics")
            })
        });
    }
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

criterion_group!(benches, bench_simulate, bench_estimate);
criterion_main!(benches);

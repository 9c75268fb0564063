//! One design: best snapshot on average, the optimal code (Cor VII.1.2) and its
//! efficiency figures (VIII.1-3), for the thesis' densities; analog and binary designs.
#![allow(missing_docs)]

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use photonlab_flutter::{design, Constraint, DesignConfig, VelocityDensity};

fn config(constraint: Constraint) -> DesignConfig {
    DesignConfig {
        length: 52,
        exposure_factor: 5.0,
        constraint,
        seed: 0,
    }
}

fn bench_design(c: &mut Criterion) {
    let gaussian = VelocityDensity::gaussian(0.25).expect("density");
    let uniform = VelocityDensity::uniform(1.0).expect("density");
    let trimodal = VelocityDensity::trimodal(0.99, 15.0).expect("density");
    for (name, d) in [
        ("gaussian sigma=0.25", &gaussian),
        ("uniform vmax=1", &uniform),
        ("trimodal p0=0.99 S=15", &trimodal),
    ] {
        c.bench_function(&format!("design numerical {name} L=52 c=5"), |b| {
            b.iter(|| design(black_box(d), &config(Constraint::Numerical)))
        });
    }
    let mut slow = c.benchmark_group("constrained");
    slow.sample_size(10);
    slow.bench_function("design analog gaussian sigma=0.25 L=52 c=5", |b| {
        b.iter(|| design(black_box(&gaussian), &config(Constraint::Analog)))
    });
    slow.bench_function("design binary gaussian sigma=0.25 L=52 c=5", |b| {
        b.iter(|| design(black_box(&gaussian), &config(Constraint::Binary)))
    });
    slow.finish();
}

criterion_group!(benches, bench_design);
criterion_main!(benches);

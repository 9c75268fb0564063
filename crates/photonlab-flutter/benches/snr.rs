//! SNR of a 52-tap code: invertibility search plus the noise integral.
#![allow(missing_docs)]

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use photonlab_flutter::{snr_report, BuiltinCode, ShutterKind};

fn bench_snr(c: &mut Criterion) {
    let agrawal = BuiltinCode::Agrawal.code(1.0).expect("built-in code");
    let random = BuiltinCode::Random.code(1.0).expect("built-in code");
    // Warm the best-snapshot cache so that the benchmark measures one code.
    let _ = snr_report(&agrawal, 1.0, ShutterKind::Numerical);
    c.bench_function("snr agrawal 52 taps v=1 dt=1", |b| {
        b.iter(|| snr_report(black_box(&agrawal), black_box(1.0), ShutterKind::Numerical))
    });
    c.bench_function("snr random 52 taps v=1 dt=1", |b| {
        b.iter(|| snr_report(black_box(&random), black_box(1.0), ShutterKind::Numerical))
    });
    c.bench_function("sinc code generation (Thm III.2.1, 52 taps)", |b| {
        b.iter(|| BuiltinCode::Sinc.coeffs())
    });
}

criterion_group!(benches, bench_snr);
criterion_main!(benches);

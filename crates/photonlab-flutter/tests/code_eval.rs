//! Any code against a density, and the thesis' Tables VIII.A.2–A.3.
#![allow(clippy::unwrap_used)]

use photonlab_flutter::design::{design_time_step, numerical_code};
use photonlab_flutter::{
    best_snapshot_on_average, evaluate, evaluate_code_against, evaluate_code_on_density,
    snapshot_on_average_at, BuiltinCode, CodeTiming, ShutterKind, VelocityDensity,
};

#[test]
fn any_code_is_evaluated_against_a_density() {
    let d = VelocityDensity::gaussian(0.25).unwrap();
    let agr = BuiltinCode::Agrawal.code(1.0).unwrap();
    let e = evaluate_code_on_density(
        &agr,
        ShutterKind::Numerical,
        &d,
        CodeTiming::ExposureFactor(5.0),
        41,
    )
    .unwrap();
    assert!((e.exposure_factor - 5.0).abs() < 1e-12);
    assert!((e.code.dt() * 52.0 - 5.0 * e.snapshot.best_exposure).abs() < 1e-12);
    let p = evaluate(&e.code, ShutterKind::Numerical, &d, &e.snapshot).unwrap();
    assert_eq!(p, e.performance);
    assert!((e.variance - p.risk * p.risk).abs() < 1e-15);
    assert_eq!(e.curve.len(), 41);
    for (a, b) in e.curve.iter().zip(e.curve.iter().rev()) {
        assert!((a.v + b.v).abs() < 1e-12 && (a.efficiency - b.efficiency).abs() < 1e-9);
    }
    // Analog: the Agrawal code is binary, so both shutters agree; the random code is refused.
    let a =
        evaluate_code_on_density(&agr, ShutterKind::Analog, &d, CodeTiming::AsGiven, 11).unwrap();
    let n = evaluate_code_on_density(&agr, ShutterKind::Numerical, &d, CodeTiming::AsGiven, 11)
        .unwrap();
    assert!((a.performance.average_gain - n.performance.average_gain).abs() < 1e-9);
    let rnd = BuiltinCode::Random.code(1.0).unwrap();
    assert!(
        evaluate_code_on_density(&rnd, ShutterKind::Analog, &d, CodeTiming::AsGiven, 11).is_err()
    );
    // A code that is not invertible somewhere: R = 0 there, an infinite expected noise.
    let acc = BuiltinCode::Accumulation.code(1.0).unwrap();
    let e = evaluate_code_on_density(
        &acc,
        ShutterKind::Numerical,
        &d,
        CodeTiming::ExposureFactor(5.0),
        21,
    )
    .unwrap();
    assert!(e.performance.expected_noise.is_infinite());
    assert!(e.curve.iter().any(|p| p.efficiency == 0.0));
    // Atomic densities: one row per point mass.
    let t = VelocityDensity::trimodal(0.5, 2.0).unwrap();
    let e =
        evaluate_code_on_density(&agr, ShutterKind::Numerical, &t, CodeTiming::AsGiven, 5).unwrap();
    assert_eq!(e.curve.len(), 3);
    assert!(evaluate_code_on_density(
        &agr,
        ShutterKind::Numerical,
        &t,
        CodeTiming::ExposureFactor(0.0),
        5
    )
    .is_err());
}

/// Gain, std and variance of the closed-form codes at exposure factors `cs`.
fn closed_forms(d: &VelocityDensity, exposure: Option<f64>, cs: &[f64]) -> Vec<(f64, f64, f64)> {
    let snap = match exposure {
        Some(e) => snapshot_on_average_at(d, e).unwrap(),
        None => best_snapshot_on_average(d).unwrap(),
    };
    cs.iter()
        .map(|&c| {
            let dt = design_time_step(&snap, 52, c).unwrap();
            let code = numerical_code(d, 52, dt).unwrap();
            let e = evaluate_code_against(
                &code,
                ShutterKind::Numerical,
                d,
                &snap,
                CodeTiming::AsGiven,
                3,
            )
            .unwrap();
            (e.performance.average_gain, e.performance.risk, e.variance)
        })
        .collect()
}

#[test]
fn table_viii_a_2_is_reproduced_at_the_thesis_best_blur_with_the_variance_as_risk() {
    // Truncated Gaussian σ = 1/4, L = 52, c = 1, 2, 5, 10, the snapshot at the printed best
    // blur on average 1.96 (Cor VII.3.2). Gains within 0.5% of the printed row; the printed
    // "Std-dev" row is the variance ∫(R - m)²ρ: within 2% for c = 2, 5, 10, and within the
    // printed value's one digit at c = 1. The standard deviation (VIII.3) is several times
    // the printed values.
    let d = VelocityDensity::gaussian(0.25).unwrap();
    let cs = [1.0, 2.0, 5.0, 10.0];
    let gains = [0.9899, 1.1737, 1.2554, 1.2705];
    let printed = [0.0003, 0.0062, 0.0290, 0.0392];
    let rows = closed_forms(&d, Some(1.96), &cs);
    for (i, &(g, std, var)) in rows.iter().enumerate() {
        assert!((g / gains[i] - 1.0).abs() < 5e-3, "c = {}: {g}", cs[i]);
        let tol = if i == 0 { 0.25 } else { 0.02 };
        assert!((var / printed[i] - 1.0).abs() < tol, "c = {}: {var}", cs[i]);
        assert!(std > 4.0 * printed[i]);
    }
    // At photonlab's own best blur on average the gains are slightly lower.
    let ours = closed_forms(&d, None, &cs);
    for (i, &(g, _, _)) in ours.iter().enumerate() {
        assert!(g < gains[i] && g / gains[i] > 0.985, "c = {}: {g}", cs[i]);
    }
}

#[test]
fn table_viii_a_3_gains_are_within_two_percent() {
    // Uniform on [-1, 1]: gains within 1.7% at photonlab's best blur, within 0.8% at the
    // printed 1.44; no risk definition tried reproduces the printed column
    // (docs/flutter/fidelity.md).
    let d = VelocityDensity::uniform(1.0).unwrap();
    let cs = [1.0, 2.0, 5.0, 10.0];
    let gains = [1.01162, 1.0584, 1.0798, 1.0846];
    for (exposure, tol) in [(None, 0.017), (Some(1.44), 0.008)] {
        for (i, &(g, _, _)) in closed_forms(&d, exposure, &cs).iter().enumerate() {
            assert!(
                (g / gains[i] - 1.0).abs() < tol,
                "{exposure:?} c = {}: {g}",
                cs[i]
            );
        }
    }
}

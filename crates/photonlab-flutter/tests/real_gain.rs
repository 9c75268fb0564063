//! The real-gain optimiser of the expected noise (Table VIII.A.4).
#![allow(clippy::unwrap_used)]

use photonlab_flutter::design::{design_time_step, numerical_code};
use photonlab_flutter::real_gain::{
    lbfgs_minimise, optimise_real_code, LbfgsOptions, OPTIMISED_MIN_GAIN,
};
use photonlab_flutter::{
    best_snapshot_on_average, design, evaluate, Constraint, DesignConfig, ExpectedNoiseModel,
    NumericalMethod, ShutterKind, VelocityDensity,
};

#[test]
fn lbfgs_finds_the_rosenbrock_minimum() {
    // The extended Rosenbrock function (independent pairs), unique minimum at (1, …, 1),
    // from the classical start (-1.2, 1, -1.2, 1, …).
    let n = 8;
    let f = |x: &[f64], g: &mut [f64]| {
        let mut v = 0.0;
        for i in (0..n).step_by(2) {
            let (a, b) = (x[i], x[i + 1]);
            v += 100.0 * (b - a * a).powi(2) + (1.0 - a).powi(2);
            g[i] = -400.0 * a * (b - a * a) - 2.0 * (1.0 - a);
            g[i + 1] = 200.0 * (b - a * a);
        }
        v
    };
    let x0: Vec<f64> = (0..n)
        .map(|i| if i % 2 == 0 { -1.2 } else { 1.0 })
        .collect();
    let r = lbfgs_minimise(f, &x0, &LbfgsOptions::default());
    assert!(r.converged && r.value < 1e-12, "{r:?}");
    for xi in &r.x {
        assert!((xi - 1.0).abs() < 1e-6, "{:?}", r.x);
    }
}

fn model(d: &VelocityDensity, len: usize, c: f64) -> (f64, ExpectedNoiseModel) {
    let snap = best_snapshot_on_average(d).unwrap();
    let dt = design_time_step(&snap, len, c).unwrap();
    (dt, ExpectedNoiseModel::new(d, len, dt).unwrap())
}

#[test]
fn poor_starts_reach_the_same_expected_noise() {
    // From a single open slot (a snapshot), an alternating code and a ramp, the minimiser
    // reaches the expected noise of the run started from the closed form (within 0.5%) and
    // always improves on its start.
    for d in [
        VelocityDensity::gaussian(0.25).unwrap(),
        VelocityDensity::trimodal(0.9, 3.0).unwrap(),
    ] {
        let len = 24;
        let (dt, m) = model(&d, len, 4.0);
        let closed = numerical_code(&d, len, dt).unwrap();
        let opts = LbfgsOptions::default();
        let (_, best) = optimise_real_code(&m, closed.coeffs(), dt, &opts).unwrap();
        let mut snapshot = vec![0.0; len];
        snapshot[len / 2] = 1.0;
        let alternating: Vec<f64> = (0..len)
            .map(|k| if k % 2 == 0 { 1.0 } else { -0.5 })
            .collect();
        let ramp: Vec<f64> = (0..len).map(|k| 0.1 + k as f64 / len as f64).collect();
        for start in [snapshot, alternating, ramp] {
            let j0 = m.value(&start, ShutterKind::Numerical);
            let (code, r) = optimise_real_code(&m, &start, dt, &opts).unwrap();
            let j = m.value(code.coeffs(), ShutterKind::Numerical);
            assert!(j < j0, "{}: no descent {j} >= {j0}", d.label());
            assert!(
                j <= best.value.exp() * 1.005,
                "{}: {j} vs {} (from the closed form), {} iterations",
                d.label(),
                best.value.exp(),
                r.iterations
            );
        }
        assert!(best.value.exp() <= m.value(closed.coeffs(), ShutterKind::Numerical));
    }
}

fn numerical_design(d: &VelocityDensity, c: f64) -> photonlab_flutter::Design {
    design(
        d,
        &DesignConfig {
            length: 52,
            exposure_factor: c,
            constraint: Constraint::Numerical,
            seed: 0,
        },
    )
    .unwrap()
}

#[test]
fn trimodal_designs_use_the_optimiser_and_reach_table_viii_a_4() {
    // ρ = 0.99 δ_0 + 0.005 (δ_15 + δ_-15), L = 52 (Table VIII.A.4, printed 2.7360 and 3.8404).
    let d = VelocityDensity::trimodal(0.99, 15.0).unwrap();
    for (c, ours, thesis, closed) in [
        (9.0, 2.6209, 2.7360, 0.7347),
        (25.0, 3.8766, 3.8404, 0.6722),
    ] {
        let des = numerical_design(&d, c);
        assert_eq!(des.numerical_method, Some(NumericalMethod::Optimised));
        let g = des.performance.average_gain;
        assert!((g - ours).abs() < 2e-3, "c = {c}: {g}");
        let cf = des.closed_form.as_ref().unwrap();
        assert!((cf.performance.average_gain - closed).abs() < 1e-3);
        if c == 25.0 {
            // Within 2% of the printed value.
            assert!((g / thesis - 1.0).abs() < 0.02, "{g} vs {thesis}");
        } else {
            // Below the printed value: the expected-noise optimum has a lower R(0) than the
            // printed average needs (docs/flutter/fidelity.md).
            assert!(g < thesis && g / thesis > 0.95);
        }
        // The numerical optimum is at least as good as the analog and binary designs
        // (their codes are real codes with ‖α‖₂² ≤ ‖α‖₁, Thm IV.2.2).
        for constraint in [Constraint::Analog, Constraint::Binary] {
            let other = design(
                &d,
                &DesignConfig {
                    length: 52,
                    exposure_factor: c,
                    constraint,
                    seed: 0,
                },
            )
            .unwrap();
            assert!(des.performance.expected_noise <= other.performance.expected_noise);
            assert!(other.numerical_method.is_none());
        }
    }
}

#[test]
fn continuous_densities_keep_the_closed_form_unless_it_is_beaten() {
    let d = VelocityDensity::uniform(1.0).unwrap();
    let snap = best_snapshot_on_average(&d).unwrap();
    for c in [1.0, 2.0] {
        let des = numerical_design(&d, c);
        let cf = des.closed_form.as_ref().unwrap();
        let dt = design_time_step(&snap, 52, c).unwrap();
        assert_eq!(cf.code, numerical_code(&d, 52, dt).unwrap());
        let p = evaluate(&cf.code, ShutterKind::Numerical, &d, &snap).unwrap();
        assert_eq!(p, cf.performance);
        match des.numerical_method.unwrap() {
            NumericalMethod::ClosedForm => assert_eq!(des.code, cf.code),
            NumericalMethod::Optimised => assert!(
                des.performance.expected_noise
                    < cf.performance.expected_noise * (1.0 - OPTIMISED_MIN_GAIN)
            ),
        }
    }
    // Uniform, c = 1: the optimiser gains less than OPTIMISED_MIN_GAIN, the closed form stays;
    // c = 2: more, the optimised code is kept.
    assert_eq!(
        numerical_design(&d, 1.0).numerical_method,
        Some(NumericalMethod::ClosedForm)
    );
    assert_eq!(
        numerical_design(&d, 2.0).numerical_method,
        Some(NumericalMethod::Optimised)
    );
}

#[test]
fn optimised_designs_are_identical_at_any_thread_count() {
    let d = VelocityDensity::trimodal(0.9, 2.0).unwrap();
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| numerical_design(&d, 6.0))
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.code, b.code);
    assert_eq!(a.numerical_method, Some(NumericalMethod::Optimised));
}

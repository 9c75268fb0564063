//! The accelerating (motion-invariant) camera for any sweep: Fresnel
//! transform, averaged noise integral, the 5x5 grid of Table V.A.1.
#![allow(clippy::unwrap_used)]

use photonlab_core::quad::{integrate_with, QuadOptions};
use photonlab_flutter::mip_analytic::{
    fresnel, kernel_ft_abs_analytic, mip_band_integral, mip_band_integral_with,
    mip_camera_report_analytic, mip_camera_table, MipIntegration, MipIntegrationOptions,
    MipTableParametrisation, THESIS_MIP_EXPOSURES, THESIS_MIP_RATIOS, THESIS_TABLE_V_A_1,
};
use photonlab_flutter::{best_snapshot, mip_camera_report, mip_camera_report_direct, MipCamera};
use std::f64::consts::PI;

#[test]
fn fresnel_integrals_match_quadrature_and_tables() {
    // Abramowitz–Stegun Table 7.7: C(1) = 0.7798934004, S(1) = 0.4382591474; Φ = C - iS.
    let f1 = fresnel(1.0);
    assert!((f1.re - 0.779_893_400_4).abs() < 1e-10 && (f1.im + 0.438_259_147_4).abs() < 1e-10);
    let o = QuadOptions {
        rel_tol: 1e-13,
        abs_tol: 1e-14,
        max_intervals: 4000,
    };
    for x in [0.3, 2.4, 2.6, 4.0, 7.5, -3.3] {
        let c = integrate_with(|u| (PI * u * u / 2.0).cos(), 0.0, x, o)
            .unwrap()
            .value;
        let s = integrate_with(|u| (PI * u * u / 2.0).sin(), 0.0, x, o)
            .unwrap()
            .value;
        let f = fresnel(x);
        assert!(
            (f.re - c).abs() < 1e-11 && (f.im + s).abs() < 1e-11,
            "x = {x}: {f} vs {c} {s}"
        );
    }
    // Large arguments: Φ(x) → (1 - i)/2 with the tail ≈ e^{-iπx²/2}(-i/(πx)).
    let f = fresnel(1000.0);
    assert!((f.re - 0.5).abs() < 4e-4 && (f.im + 0.5).abs() < 4e-4);
}

#[test]
fn closed_form_transform_matches_the_direct_quadrature() {
    for (a, t, v) in [
        (1.0, 1.0, 1.0),
        (10.0, 1.0, 1.0),
        (3.0, 2.0, 0.0),
        (0.5, 3.0, -2.0),
        (-30.0, 2.0, 5.0),
        (0.0, 1.3, 0.9),
        // Nearer uniform motion, deeper minima of |K̂| (3.2e-3 T, 3.2e-4 T, 3.5e-6 T).
        (1.0, 1.0, 10.0),
        (0.1, 1.0, 10.0),
        (0.01, 1.0, 30.0),
    ] {
        let cam = MipCamera::new(a, t, v).unwrap();
        for xi in [0.0, 0.3, 1.7, 3.1] {
            let k = cam.kernel_ft(xi).unwrap().norm();
            let ka = kernel_ft_abs_analytic(&cam, xi);
            assert!(
                (k - ka).abs() < 1e-10 * t,
                "a {a} T {t} v {v} xi {xi}: {k} vs {ka}"
            );
        }
        // Below the direct path's limit both reports agree.
        let q = mip_camera_report_direct(&cam, 1.0).unwrap();
        let (r, b) = mip_camera_report_analytic(&cam, 1.0).unwrap();
        assert_eq!(b.integration, MipIntegration::Exact);
        let (nq, na) = (q.noise_integral.unwrap(), r.noise_integral.unwrap());
        assert!(
            (nq / na - 1.0).abs() < 1e-9,
            "a {a} T {t} v {v}: {nq} vs {na}"
        );
    }
}

#[test]
fn averaged_integrals_agree_with_the_exact_ones_in_every_regime() {
    // Each regime with thresholds low enough that it is used, against the exact integral
    // (thresholds high enough to resolve every oscillation).
    let exact = MipIntegrationOptions {
        exact_cycles: 1e7,
        average_after_cycles: 100.0,
    };
    let averaged = MipIntegrationOptions {
        exact_cycles: 100.0,
        average_after_cycles: 100.0,
    };
    for (a, t, v, regime) in [
        (10.0, 30.0, 0.2, MipIntegration::CommonPhase),
        (1200.0, 2.0, 1080.0, MipIntegration::FasterEnd),
        (2000.0, 2.0, 1000.0, MipIntegration::BothEnds),
        (2000.0, 1.0, 2000.0, MipIntegration::RelativePhase),
        (-2000.0, 1.0, 2000.0, MipIntegration::RelativePhase),
    ] {
        let cam = MipCamera::new(a, t, v).unwrap();
        let e = mip_band_integral_with(&cam, &exact).unwrap();
        let m = mip_band_integral_with(&cam, &averaged).unwrap();
        assert_eq!(e.integration, MipIntegration::Exact);
        assert_eq!(m.integration, regime, "a {a} T {t} v {v}");
        let rel = m.half_band_integral / e.half_band_integral - 1.0;
        assert!(rel.abs() < 1e-5, "a {a} T {t} v {v} {regime:?}: {rel:e}");
        assert!((m.min_abs_ft / e.min_abs_ft - 1.0).abs() < 0.05);
    }
}

#[test]
fn the_whole_grid_of_table_v_a_1_is_computed() {
    // 19 of the 25 cells used to be refused (sweep > 256 px); the largest sweeps 10^11 px.
    let t = mip_camera_table(
        &THESIS_MIP_EXPOSURES,
        &THESIS_MIP_RATIOS,
        MipTableParametrisation::FixedVelocity { velocity: 1.0 },
    )
    .unwrap();
    assert_eq!(t.len(), 5);
    let n_star = best_snapshot(1.0).unwrap().noise_integral;
    for row in &t {
        assert_eq!(row.len(), 5);
        for c in row {
            assert!(c.report.invertible);
            let g = c.report.gain_vs_best_snapshot.unwrap();
            // Lemma V.2.3 made quantitative: for a long sweep |K̂|² → 2π/(|a|ξ), the analog
            // noise T∫dξ/|K̂|² → π|a|T/2 and the gain → √(2N*(v)/(π|a|T)) = 2.3431√(r/T).
            let asym = (2.0 * n_star * c.ratio / (PI * c.exposure)).sqrt();
            if c.path_length > 1e3 {
                assert!(
                    (g / asym - 1.0).abs() < 1e-4,
                    "T {} r {}: {g} vs {asym}",
                    c.exposure,
                    c.ratio
                );
            }
            assert!(g < 1.0);
        }
    }
    let g11 = t[0][0].report.gain_vs_best_snapshot.unwrap();
    assert!((g11 - 0.99296).abs() < 1e-5, "{g11}");
    assert!(t[4][4].path_length > 1e11);
    // The printed grid is not this one: the (1, 1) cell reads 0.6233 against 0.9930, and
    // the printed values fall far below the closed-form limit for long sweeps (T = 10^4,
    // |v/a| = 10^-4: 2.44e-11 against 2.34e-4). docs/flutter/fidelity.md.
    assert!(THESIS_TABLE_V_A_1[4][4] < 1e-6 * t[4][4].report.gain_vs_best_snapshot.unwrap());
}

#[test]
fn long_sweeps_are_no_longer_refused_and_decrease_with_the_exposure() {
    let mut last = f64::INFINITY;
    for t in [1.0, 10.0, 100.0, 1000.0] {
        let cam = MipCamera::new(100.0, t, 1.0).unwrap();
        let r = mip_camera_report(&cam, 1.0).unwrap();
        let g = r.gain_vs_best_snapshot.unwrap();
        assert!(g < last, "T {t}: {g} >= {last}");
        last = g;
    }
    // The band integral of a still landscape (v = 0, symmetric sweep).
    let b = mip_band_integral(&MipCamera::new(1e4, 10.0, 0.0).unwrap()).unwrap();
    assert_eq!(b.integration, MipIntegration::CommonPhase);
    assert!(b.half_band_integral.is_finite());
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(16))]

    #[test]
    fn band_integral_never_panics_and_is_positive(
        log_a in -3.0f64..6.0,
        sign in proptest::bool::ANY,
        log_t in -1.0f64..3.0,
        v in -50.0f64..50.0,
    ) {
        let a = if sign { 10f64.powf(log_a) } else { -(10f64.powf(log_a)) };
        let cam = MipCamera::new(a, 10f64.powf(log_t), v).unwrap();
        if let Ok(b) = mip_band_integral(&cam) {
            proptest::prop_assert!(b.half_band_integral > 0.0);
            proptest::prop_assert!(b.min_abs_ft >= 0.0 && b.min_abs_ft <= cam.exposure * (1.0 + 1e-9));
        }
    }
}

#[test]
fn near_uniform_motions_are_reported_not_invertible_never_a_bare_quadrature_limit() {
    // |a| ≪ |v|: the sinc zeros of the uniform sweep (|v|T ≥ 2) are barely lifted by the
    // acceleration, 1/|K̂|² has peaks no adaptive rule resolves. These cameras once ended in
    // "limit exceeded: quadrature did not reach relative tolerance", naming no parameter.
    // Monotone motion (speeds s₁ = v - aT/2 and s₂ = v + aT/2 of one sign): integrating K̂
    // by parts leaves the two end terms e^{-iξp(±T/2)}/(iξ s), so the least |K̂| on the band,
    // near ξ = π where the phases align, is |1/s₁ - 1/s₂|/π to leading order in 1/(ξ|v|T).
    for (accel, exposure, velocity, invertible) in [
        (1e-6, 1.0, 1e3, false),
        (1e-3, 10.0, 1e3, false),
        (1e-3, 100.0, 1e4, false),
        (1.0, 1.0, 1e5, false),
        (1.0, 1.0, 1e4, true),
        (1.0, 1000.0, 1e3, true),
    ] {
        let cam = MipCamera::new(accel, exposure, velocity).unwrap();
        let r = mip_camera_report(&cam, velocity).unwrap();
        assert_eq!(r.invertible, invertible, "{cam:?}");
        assert_eq!(r.invertible, r.min_abs_ft > 1e-9 * exposure, "{cam:?}");
        assert_eq!(r.invertible, r.noise_integral.is_some(), "{cam:?}");
        assert_eq!(r.invertible, r.gain_vs_best_snapshot.is_some(), "{cam:?}");
        let (s1, s2) = (
            velocity - accel * exposure / 2.0,
            velocity + accel * exposure / 2.0,
        );
        let end_terms = (1.0 / s1 - 1.0 / s2).abs() / PI;
        assert!(
            (r.min_abs_ft / end_terms - 1.0).abs() < 0.02,
            "{cam:?}: least |K̂| {:e} vs {end_terms:e}",
            r.min_abs_ft
        );
        if let Some(n) = r.noise_integral {
            assert!(n.is_finite() && n > 0.0, "{cam:?}: {n}");
        }
    }
    // Invertible by the criterion (least |K̂| ≈ 3.2e-9 T > 1e-9 T) but too close to zero for
    // either transform to integrate 1/|K̂|² to tolerance: refused, naming the parameters.
    let cam = MipCamera::new(1e-6, 1.0, 10.0).unwrap();
    match mip_camera_report(&cam, 10.0) {
        Err(photonlab_flutter::FlutterError::Parameter {
            name: "accel",
            reason,
        }) => {
            assert!(reason.contains("`velocity` = 10") && reason.contains("larger |`accel`|"));
        }
        other => panic!("{other:?}"),
    }
}

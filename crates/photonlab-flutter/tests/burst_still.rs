//! Multi-image fusion (Thm II.7.1), the still scene (Thm II.5.1) and the still background
//! with a moving fraction.
#![allow(clippy::unwrap_used)]

use photonlab_core::poisson::{chunk_rng, poisson};
use photonlab_flutter::burst::MAX_FRAMES;
use photonlab_flutter::design::snapshot_noise;
use photonlab_flutter::{
    best_snapshot, burst_report, compare_still_mixture, still_scene_report, BuiltinCode, Burst,
    Code, DensityKind, ShutterKind, VelocityDensity,
};
use std::f64::consts::PI;

#[test]
fn a_burst_of_best_snapshots_gains_sqrt_l() {
    for v in [0.3, 1.0, -4.0] {
        for l in [1usize, 2, 7, 52, 1000] {
            let r = burst_report(&Burst::best_for(l, v).unwrap(), v).unwrap();
            let g = r.gain_vs_best_snapshot.unwrap();
            assert!(
                (g - (l as f64).sqrt()).abs() < 1e-10 * g,
                "v {v} L {l}: {g}"
            );
            assert!((r.gain_vs_frame - (l as f64).sqrt()).abs() < 1e-12);
        }
    }
    // Any frame exposure: √L times the frame's own gain; a frame blur ≥ 2 px is not
    // invertible (no gain).
    let v = 1.0;
    let n_star = best_snapshot(v).unwrap().noise_integral;
    for dt in [0.2, 0.7, 1.5] {
        let r = burst_report(&Burst::new(9, dt).unwrap(), v).unwrap();
        let frame = (n_star / snapshot_noise(v, dt).unwrap()).sqrt();
        assert!((r.gain_vs_best_snapshot.unwrap() - 3.0 * frame).abs() < 1e-12);
    }
    let r = burst_report(&Burst::new(9, 2.5).unwrap(), 1.0).unwrap();
    assert!(r.noise_integral.is_none() && r.gain_vs_best_snapshot.is_none());
    assert!(Burst::new(0, 1.0).is_err() && Burst::new(MAX_FRAMES + 1, 1.0).is_err());
    assert!(Burst::new(3, 0.0).is_err() && Burst::new(3, f64::NAN).is_err());
}

#[test]
fn a_burst_at_v_0_is_an_accumulation_with_no_best_snapshot() {
    let r = burst_report(&Burst::new(52, 1.0).unwrap(), 0.0).unwrap();
    assert!((r.noise_integral.unwrap() - 2.0 * PI / 52.0).abs() < 1e-12);
    assert!(r.gain_vs_best_snapshot.is_none());
}

#[test]
fn still_scene_snr_of_codes() {
    // Thm II.5.1 and ch. III §1.1: a code on a still scene keeps (Σα)²/Σα² of the L slots;
    // the Agrawal code (26 open of 52) loses √2.
    let agr = still_scene_report(
        &BuiltinCode::Agrawal.code(1.0).unwrap(),
        ShutterKind::Numerical,
    )
    .unwrap();
    assert!((agr.gain_vs_accumulation.unwrap() - 0.5f64.sqrt()).abs() < 1e-12);
    assert!((agr.snr_per_sqrt_intensity.unwrap() - 26f64.sqrt()).abs() < 1e-12);
    assert!((agr.accumulation_snr_per_sqrt_intensity - 52f64.sqrt()).abs() < 1e-12);
    assert!(agr.best_snapshot_exposure.is_none() && agr.gain_vs_best_snapshot.is_none());
    let acc = still_scene_report(
        &BuiltinCode::Accumulation.code(0.5).unwrap(),
        ShutterKind::Analog,
    )
    .unwrap();
    assert!((acc.gain_vs_accumulation.unwrap() - 1.0).abs() < 1e-12);
    assert!((acc.noise_integral.unwrap() - 2.0 * PI / 26.0).abs() < 1e-12);
    // A code whose gains cancel loses a still scene entirely: undefined, not an error.
    let z = still_scene_report(
        &Code::new(vec![1.0, -1.0], 1.0).unwrap(),
        ShutterKind::Numerical,
    )
    .unwrap();
    assert!(z.noise_integral.is_none() && z.snr_per_sqrt_intensity.is_none());
    // Analog use of a code outside [0, 1] is refused as for moving scenes.
    assert!(
        still_scene_report(&BuiltinCode::Random.code(1.0).unwrap(), ShutterKind::Analog).is_err()
    );
}

#[test]
fn still_scene_snr_matches_monte_carlo() {
    // obs = Σ α_k P(Δt u) (numerical) or P(Δt u Σα_k) (analog), u_est = obs/(Δt Σα): the
    // measured SNR of u_est against √u · snr_per_sqrt_intensity.
    let u: f64 = 40.0;
    let n = 20_000;
    for (name, kind) in [
        ("agrawal", ShutterKind::Numerical),
        ("random", ShutterKind::Numerical),
        ("agrawal", ShutterKind::Analog),
    ] {
        let code = BuiltinCode::from_name(name).unwrap().code(0.1).unwrap();
        let predicted = still_scene_report(&code, kind)
            .unwrap()
            .snr_per_sqrt_intensity
            .unwrap()
            * u.sqrt();
        let sum: f64 = code.coeffs().iter().sum();
        let mut rng = chunk_rng(7, 0);
        let samples: Vec<f64> = (0..n)
            .map(|_| {
                let obs = match kind {
                    ShutterKind::Numerical => code
                        .coeffs()
                        .iter()
                        .map(|a| a * poisson(code.dt() * u, &mut rng))
                        .sum::<f64>(),
                    ShutterKind::Analog => poisson(code.dt() * u * sum, &mut rng),
                };
                obs / (code.dt() * sum)
            })
            .collect();
        let mean = samples.iter().sum::<f64>() / n as f64;
        let var = samples.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        let snr = mean / var.sqrt();
        // The SNR estimate's standard error is about SNR/√(2n), well inside the tolerance.
        assert!(
            (snr / predicted - 1.0).abs() < 0.03,
            "{name} {kind:?}: {snr} vs {predicted}"
        );
        assert!((mean / u - 1.0).abs() < 0.02);
    }
}

#[test]
fn still_mixture_density() {
    let d = VelocityDensity::still_mixture(0.2, -3.0).unwrap();
    assert!((d.mass_at_zero() - 0.8).abs() < 1e-15);
    assert_eq!(d.v_max(), 3.0);
    assert_eq!(d.atom_speeds(), vec![(3.0, 0.2)]);
    assert!(matches!(d.kind(), DensityKind::StillMixture { .. }));
    assert!(d.label().starts_with("still-mixture"));
    let s = d.scaled(2.0).unwrap();
    assert!(matches!(s.kind(), DensityKind::StillMixture { speed, .. } if *speed == -1.5));
    assert_eq!(
        VelocityDensity::still_mixture(1.0, 2.0)
            .unwrap()
            .mass_at_zero(),
        0.0
    );
    for (e, v) in [
        (0.0, 1.0),
        (1.5, 1.0),
        (f64::NAN, 1.0),
        (0.5, 0.0),
        (0.5, f64::INFINITY),
    ] {
        assert!(VelocityDensity::still_mixture(e, v).is_err(), "{e} {v}");
    }
}

#[test]
fn flutter_shutter_against_the_burst_on_a_still_mixture() {
    let (eps, v0, c) = (0.01, 15.0, 9.0);
    let m = compare_still_mixture(eps, v0, 52, c, 0).unwrap();
    // The burst registered on the background sees it as the accumulation of LΔt = cΔt*.
    assert!((m.burst_still - c.sqrt()).abs() < 1e-9);
    // Registered moving part (Thm II.7.1): √(L N_snap(v0, Δt*)/N_snap(v0, Δt)).
    let dt = m.flutter.dt;
    let expect = (52.0 * snapshot_noise(v0, m.snapshot.best_exposure).unwrap()
        / snapshot_noise(v0, dt).unwrap())
    .sqrt();
    assert!((m.burst_moving_registered - expect).abs() < 1e-9 * expect);
    // Registered on the background only, the moving part is blurred over 52Δt·15 ≈ 16 px:
    // not invertible, R = 0 and an infinite expected noise.
    assert!(52.0 * v0 * dt > 2.0);
    assert_eq!(m.burst_moving_blurred, 0.0);
    assert!(m.burst_expected_noise_blurred.is_infinite());
    assert!((m.burst_average_gain_blurred - (1.0 - eps) * c.sqrt()).abs() < 1e-9);
    // The flutter shutter's figures are its design's (the optimised code, mass at 0).
    assert!((m.flutter_average_gain - 2.6209).abs() < 2e-3);
    assert!(
        ((1.0 - eps) * m.flutter_still + eps * m.flutter_moving - m.flutter_average_gain).abs()
            < 1e-6
    );
    // The blur over the whole burst is c·(v0 Δt*) = c × the best blur on average (< 2 px):
    // at c = 1 the moving part stays invertible once blurred over the burst.
    let slow = compare_still_mixture(0.5, 0.03, 52, 1.0, 0).unwrap();
    assert!(52.0 * 0.03 * slow.flutter.dt < 2.0);
    assert!(slow.burst_moving_blurred > 0.0 && slow.burst_expected_noise_blurred.is_finite());
}

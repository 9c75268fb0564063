//! The 52-tap motion-invariant code: the printed table's 51 values with the
//! peak 1 restored at index 26, checked against an independent construction (Thm III.2.1)
//! and against the thesis' own figures.
#![allow(clippy::unwrap_used)]

use photonlab_flutter::catalog::MIP_RESTORED_INDEX;
use photonlab_flutter::discretize::{discretize, mip_ideal_beta_hat};
use photonlab_flutter::{snr_report, BuiltinCode, Code, ShutterKind, SlotPhase};

#[test]
fn mip_has_52_taps_with_the_peak_restored() {
    let m = BuiltinCode::Mip.coeffs().unwrap();
    assert_eq!(m.len(), 52);
    assert_eq!(MIP_RESTORED_INDEX, 26);
    assert_eq!(m[26], 1.0);
    assert_eq!((m[25], m[27]), (0.21912, 0.29949));
    // The peak is the largest tap.
    assert!(m.iter().all(|&a| a.abs() <= 1.0));
    assert!(BuiltinCode::Mip.description().contains("index 26"));
}

#[test]
fn thm_iii_2_1_with_the_half_slot_phase_reproduces_every_printed_value() {
    // III.22 for β̂(ξ) = |ξ|^{-1/2} e^{-iπ/4 sign ξ} (Lemma V.2.2, a = 1), v = 1, Δt = 1,
    // slots k = -26..=25, half-slot phase kept, divided by the k = 0 tap: the thesis' table
    // to within one unit of its 5th significant digit (its own quadrature had a relative
    // precision of 1e-3, Algorithm 3), and the k = 0 tap is the restored 1.
    let d = discretize(mip_ideal_beta_hat(1.0), 1.0, 1.0, 52, SlotPhase::Keep).unwrap();
    let peak = d.coeffs()[26];
    let m = BuiltinCode::Mip.coeffs().unwrap();
    for (k, (a, p)) in d.coeffs().iter().zip(&m).enumerate() {
        let r = a / peak;
        assert!(
            (r - p).abs() <= 1e-4 * p.abs() && (r - p).abs() < 5e-6,
            "k = {k}: Thm III.2.1 gives {r}, the table {p}"
        );
    }
}

#[test]
fn gain_at_unit_velocity_and_slot() {
    // Numerical, v = 1, Δt = 1: the restored peak gives the 52 taps a gain far above that
    // of the 51 printed values.
    let r = snr_report(
        &BuiltinCode::Mip.code(1.0).unwrap(),
        1.0,
        ShutterKind::Numerical,
    )
    .unwrap();
    let g = r.gain_vs_best_snapshot.unwrap();
    assert!((g - 0.6185).abs() < 5e-5, "{g}");
    assert!((r.noise_integral.unwrap() - 22.5414).abs() < 1e-4);
    assert!((r.l2_norm_sq - 1.9191).abs() < 1e-4 && (r.l1_norm - 6.0031).abs() < 1e-4);
    assert!((r.min_abs_ft - 0.3385).abs() < 1e-4);
    let mut printed = BuiltinCode::Mip.coeffs().unwrap();
    printed.remove(26);
    let old = snr_report(
        &Code::new(printed, 1.0).unwrap(),
        1.0,
        ShutterKind::Numerical,
    )
    .unwrap();
    assert!((old.gain_vs_best_snapshot.unwrap() - 0.1459).abs() < 5e-5);
}

#[test]
fn thesis_rmse_ratios_confirm_the_restored_peak() {
    // Table VIII.A.1 (boat): RMSE 2.31 for the M.I.P. code against 1.47 for the snapshot
    // (ratio 1.571; house 2.11/1.34 = 1.575). For an unbiased estimator the RMSE scales
    // like √N (Prop II.4.1, Thm III.1.3), whatever the image: √(N_mip/N_snap) with the 52
    // taps is close to the thesis' ratios, with the 51 printed values far from them.
    let n = |c: &Code| {
        snr_report(c, 1.0, ShutterKind::Numerical)
            .unwrap()
            .noise_integral
            .unwrap()
    };
    let snap = n(&BuiltinCode::Snapshot.code(1.0).unwrap());
    let mip = n(&BuiltinCode::Mip.code(1.0).unwrap());
    let ratio = (mip / snap).sqrt();
    for measured in [2.31 / 1.47, 2.11 / 1.34] {
        assert!(
            (ratio / measured - 1.0).abs() < 0.03,
            "{ratio} vs {measured}"
        );
    }
    let mut printed = BuiltinCode::Mip.coeffs().unwrap();
    printed.remove(26);
    let old = (n(&Code::new(printed, 1.0).unwrap()) / snap).sqrt();
    assert!(old > 4.0 * ratio, "{old}");
}

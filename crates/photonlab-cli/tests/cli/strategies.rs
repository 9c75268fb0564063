//! The thesis' acquisition strategies from the command line: the burst and still-scene strategies, the snapshot blur
//! sweep, Table V.A.1, the motion direction and sign, per-line velocities and their density,
//! any code against a density, the still-mixture comparison, acquisition-only simulation and
//! the least-squares default boundary.
#![allow(clippy::unwrap_used)]

use crate::cli_support::{fails, json, num, ok};
use std::path::Path;

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn snr_burst_gains_sqrt_l_over_the_best_snapshot() {
    for (l, v) in [(1.0, "1"), (4.0, "2.5"), (16.0, "1"), (52.0, "-0.5")] {
        let r = json(&["snr", "--burst", &format!("{l}"), "--velocity", v, "--json"]);
        // Thm II.7.1: L best snapshots fused have N*/L, so the gain is exactly √L.
        assert!(
            (num(&r, "gain_vs_best_snapshot") - f64::sqrt(l)).abs() < 1e-9,
            "{r}"
        );
        assert!((num(&r, "gain_vs_frame") - f64::sqrt(l)).abs() < 1e-12);
        assert!((num(&r, "frame_blur") - 1.0903).abs() < 1e-3, "{r}");
        assert_eq!(num(&r, "frames"), l);
    }
    let text = ok(&["snr", "--burst", "16"]);
    assert!(text.contains("gain vs best snapshot = 4.0000"), "{text}");
    let e = fails(&["snr", "--burst", "0"], 2);
    assert!(e.contains("--burst"), "{e}");
    fails(&["snr", "--burst", "4", "--code", "agrawal"], 2);
    // At v = 0 the burst has no best snapshot to beat: the gain is undefined, not a number.
    let r = json(&["snr", "--burst", "4", "--velocity", "0", "--json"]);
    assert!(r["gain_vs_best_snapshot"].is_null(), "{r}");
}

#[test]
fn snr_at_velocity_zero_is_the_still_scene() {
    // Thm II.5.1 / ch. III §1.1: the Agrawal code keeps half the light, SNR 1/√2 of the
    // accumulation of the same 52 slots, whose SNR per √u is √52.
    let r = json(&["snr", "--code", "agrawal", "--velocity", "0", "--json"]);
    assert!(
        (num(&r, "gain_vs_accumulation") - 0.5f64.sqrt()).abs() < 1e-12,
        "{r}"
    );
    assert!((num(&r, "accumulation_snr_per_sqrt_intensity") - 52f64.sqrt()).abs() < 1e-12);
    assert!((num(&r, "snr_per_sqrt_intensity") - 26f64.sqrt()).abs() < 1e-12);
    assert!(r["gain_vs_best_snapshot"].is_null());
    assert!(r["best_snapshot_exposure"].is_null());
    let all = json(&["snr", "--all", "--velocity", "0", "--json"]);
    let rows = all.as_array().unwrap();
    assert_eq!(rows.len(), 7);
    let acc = rows.iter().find(|r| r["code"] == "accumulation").unwrap();
    assert!((num(acc, "gain_vs_accumulation") - 1.0).abs() < 1e-12);
    let text = ok(&["snr", "--all", "--velocity", "0"]);
    assert!(text.contains("undefined at v = 0"), "{text}");
    // Refused before: "--velocity 0: expected a number ... other than 0".
    let e = fails(
        &[
            "snr",
            "--code",
            "agrawal",
            "--velocity",
            "0",
            "--spectrum",
            "x.csv",
        ],
        2,
    );
    assert!(e.contains("--spectrum"), "{e}");
}

#[test]
fn snapshot_sweep_measures_the_theory_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("sweep.png");
    let r = json(&[
        "snapshot",
        "--sweep",
        "0.3:1.8",
        "--points",
        "6",
        "--plot",
        s(&png),
        "--json",
    ]);
    let pts = r["points"].as_array().unwrap();
    assert_eq!(pts.len(), 6);
    let mut rmse = Vec::new();
    for p in pts {
        // Monte-Carlo (exact Poisson photons on camera.png) against Thm III.1.3 with N = |v|E(b).
        let (m, t) = (num(p, "rmse"), num(p, "predicted_rmse"));
        assert!(
            (m / t - 1.0).abs() < 0.03,
            "blur {}: {m} vs {t}",
            num(p, "blur")
        );
        rmse.push(m);
    }
    // Least RMSE inside the sweep, near b* ≈ 1.09 (blurs 0.9 and 1.2 of the grid).
    let best = (0..6).min_by(|&i, &j| rmse[i].total_cmp(&rmse[j])).unwrap();
    assert!(best == 2 || best == 3, "{rmse:?}");
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
    let e = fails(&["snapshot", "--sweep", "1.5:0.5"], 2);
    assert!(e.contains("--sweep"), "{e}");
    fails(&["snapshot", "--plot", s(&png)], 2);
}

#[test]
fn mip_camera_table_is_the_whole_grid() {
    let cells = json(&["mip-camera", "--table", "--json"]);
    let cells = cells.as_array().unwrap();
    assert_eq!(
        cells.len(),
        25,
        "19 of these cells were refused before (sweep > 256 px)"
    );
    let first = &cells[0];
    assert!(
        (num(first, "gain_vs_best_snapshot") - 0.99296).abs() < 1e-4,
        "{first}"
    );
    assert_eq!(num(first, "thesis_gain"), 0.6233);
    // Long sweeps: the ideal motion-invariant law 2.3431 √(|v/a|/T) (Lemma V.2.3).
    for c in cells {
        if num(c, "path_length") > 1000.0 {
            let law = 2.3431 * (num(c, "ratio") / num(c, "exposure")).sqrt();
            assert!(
                (num(c, "gain_vs_best_snapshot") / law - 1.0).abs() < 1e-3,
                "{c}"
            );
        }
    }
    let text = ok(&["mip-camera", "--table"]);
    assert!(text.contains("(0.62330)"), "{text}");
    fails(&["mip-camera", "--table", "--accel", "1"], 2);
    fails(
        &[
            "mip-camera",
            "--fixed",
            "accel",
            "--accel",
            "1",
            "--exposure",
            "1",
        ],
        2,
    );
}

fn simulated(dir: &Path, name: &str, extra: &[&str]) -> std::path::PathBuf {
    let out = dir.join(name);
    let mut args = vec![
        "simulate",
        "--code",
        "agrawal",
        "--seed",
        "8",
        "--out",
        s(&out),
    ];
    args.extend_from_slice(extra);
    args.push("--json");
    json(&args);
    out.join("acquired.tiff")
}

#[test]
fn estimate_velocity_finds_the_axis_and_the_sign() {
    let dir = tempfile::tempdir().unwrap();
    let cols = simulated(
        dir.path(),
        "cols",
        &["--velocity", "-1.3", "--direction", "columns"],
    );
    let e = json(&[
        "estimate-velocity",
        "--input",
        s(&cols),
        "--code",
        "agrawal",
        "--json",
    ]);
    assert_eq!(e["direction"], "columns", "{e}");
    assert_eq!(e["direction_estimated"], true);
    assert!((num(&e, "velocity") + 1.3).abs() < 0.05 * 1.3, "{e}");
    assert!((num(&e, "speed") - 1.3).abs() < 0.05 * 1.3);
    assert_eq!(e["sign_determined"], true);
    assert!(
        num(&e, "contrast") > 10.0 * num(&e, "other_contrast"),
        "{e}"
    );
    // Forcing the wrong axis used to return 0.1000 (the bottom of the range) silently.
    let err = fails(
        &[
            "estimate-velocity",
            "--input",
            s(&cols),
            "--code",
            "agrawal",
            "--direction",
            "rows",
        ],
        2,
    );
    assert!(err.contains("no clear minimum"), "{err}");
    let rows = simulated(dir.path(), "rows", &["--velocity", "0.8"]);
    let e = json(&[
        "estimate-velocity",
        "--input",
        s(&rows),
        "--code",
        "agrawal",
        "--json",
    ]);
    assert_eq!(e["direction"], "rows");
    assert!((num(&e, "velocity") - 0.8).abs() < 0.04, "{e}");
}

#[test]
fn per_line_estimates_round_trip_to_design() {
    let dir = tempfile::tempdir().unwrap();
    let acq = simulated(dir.path(), "v1", &["--velocity", "1"]);
    let csv = dir.path().join("lines.csv");
    let r = json(&[
        "estimate-velocity",
        "--input",
        s(&acq),
        "--code",
        "agrawal",
        "--per-line",
        s(&csv),
        "--lines-per-region",
        "32",
        "--json",
    ]);
    let bands = r["bands"].as_array().unwrap();
    // 16 bands of 32 lines; a band none of whose lines carries signal is left out.
    assert!(bands.len() >= 14, "{r}");
    let mut kept = 0.0;
    for b in bands {
        assert!((num(b, "velocity") - 1.0).abs() < 0.05, "{b}");
        if num(b, "contrast") >= 0.004 {
            kept += num(b, "lines");
        }
    }
    assert!(kept >= 14.0 * 32.0, "{r}");
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("velocity,weight\n"), "{text}");
    let weight: f64 = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse::<f64>().unwrap())
        .sum();
    assert_eq!(weight, kept);
    // The documented round trip: the file is a density `design` reads.
    let d = json(&[
        "design",
        "--density",
        &format!("file:{}", s(&csv)),
        "--exposure-factor",
        "5",
        "--json",
    ]);
    assert!(num(&d, "average_gain") > 1.0, "{d}");
    // Every mass lies in [0.95, 1.05]: the best snapshot on average is that of v ≈ 1,
    // b*/v with b* = 1.0903 (Thm V.1.2).
    let dt_star = num(&d, "best_snapshot_dt");
    assert!(dt_star > 1.0903 / 1.06 && dt_star < 1.0903 / 0.99, "{d}");
}

#[test]
fn design_evaluate_any_code_against_a_density() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("eval.png");
    let eff = dir.path().join("eff.csv");
    let e = json(&[
        "design",
        "--density",
        "gaussian",
        "--sigma",
        "0.25",
        "--evaluate",
        "agrawal",
        "--exposure-factor",
        "5",
        "--plot",
        s(&png),
        "--efficiency",
        s(&eff),
        "--json",
    ]);
    assert!((num(&e, "average_gain") - 0.9194).abs() < 1e-3, "{e}");
    assert!((num(&e, "risk") - 0.4913).abs() < 1e-3, "{e}");
    assert!((num(&e, "variance") - num(&e, "risk").powi(2)).abs() < 1e-12);
    assert!((num(&e, "exposure_factor") - 5.0).abs() < 1e-12);
    assert!(e["curve"].as_array().unwrap().len() >= 201);
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
    assert!(std::fs::read_to_string(&eff)
        .unwrap()
        .starts_with("v,efficiency"));
    // An independent path to the same number: a designed code written to a file and
    // evaluated at its own dt has the design's average gain and risk.
    let code = dir.path().join("code.txt");
    let d = json(&[
        "design",
        "--density",
        "uniform",
        "--vmax",
        "1",
        "--exposure-factor",
        "2",
        "--out",
        s(&code),
        "--json",
    ]);
    let dt = format!("{}", num(&d, "dt"));
    let e = json(&[
        "design",
        "--density",
        "uniform",
        "--vmax",
        "1",
        "--evaluate",
        s(&code),
        "--dt",
        &dt,
        "--json",
    ]);
    assert!(
        (num(&e, "average_gain") / num(&d, "average_gain") - 1.0).abs() < 1e-9,
        "{e} {d}"
    );
    assert!((num(&e, "risk") - num(&d, "risk")).abs() < 1e-9);
    assert!(d["numerical_method"].is_string(), "{d}");
    fails(
        &[
            "design",
            "--density",
            "uniform",
            "--vmax",
            "1",
            "--evaluate",
            "agrawal",
            "--constraint",
            "binary",
        ],
        2,
    );
}

#[test]
fn design_still_mixture_compares_the_flutter_shutter_with_a_burst() {
    let r = json(&[
        "design",
        "--density",
        "still-mixture",
        "--epsilon",
        "0.01",
        "--speed",
        "15",
        "--exposure-factor",
        "9",
        "--json",
    ]);
    // The burst of L frames of the code's dt = c dt*/L: R(0) = √c on the still part.
    assert!((num(&r, "burst_still") - 3.0).abs() < 1e-9, "{r}");
    assert!(
        (num(&r, "flutter_average_gain") - 2.6209).abs() < 2e-3,
        "{r}"
    );
    assert!(
        (num(&r, "burst_average_gain_registered") - 3.0580).abs() < 2e-3,
        "{r}"
    );
    // Registered on the background only, the moving part is blurred over 52 frames
    // (52 · 15 · dt ≥ 2 px): lost, R = 0, infinite expected noise (JSON null).
    assert_eq!(num(&r, "burst_moving_blurred"), 0.0);
    assert!((num(&r, "burst_average_gain_blurred") - 0.99 * 3.0).abs() < 1e-9);
    assert!(r["burst_expected_noise_blurred"].is_null(), "{r}");
    assert!(num(&r, "flutter_expected_noise").is_finite());
    let e = fails(
        &["design", "--density", "still-mixture", "--speed", "15"],
        2,
    );
    assert!(e.contains("--epsilon"), "{e}");
    let e = fails(
        &[
            "design",
            "--density",
            "gaussian",
            "--sigma",
            "1",
            "--epsilon",
            "0.1",
        ],
        2,
    );
    assert!(e.contains("--epsilon"), "{e}");
}

#[test]
fn acquire_only_simulates_any_code() {
    let dir = tempfile::tempdir().unwrap();
    let acc = dir.path().join("acc");
    // The accumulation code is not invertible at v = 1: refused by the full simulation…
    fails(&["simulate", "--code", "accumulation", "--out", s(&acc)], 2);
    assert!(!acc.exists());
    // …but its acquisition, the companion image of the two-image scheme, can be simulated.
    let r = json(&[
        "simulate",
        "--code",
        "accumulation",
        "--acquire-only",
        "--out",
        s(&acc),
        "--json",
    ]);
    assert_eq!(r["acquire_only"], true);
    assert_eq!(num(&r, "alpha_integral"), 52.0);
    for f in [
        "acquired.png",
        "acquired.tiff",
        "expected.tiff",
        "report.json",
    ] {
        assert!(acc.join(f).is_file(), "{f}");
    }
    // Same model, same seeds: the acquisition alone is the full simulation's acquisition.
    let a = dir.path().join("a");
    let b = dir.path().join("b");
    ok(&[
        "simulate",
        "--code",
        "agrawal",
        "--seed",
        "3",
        "--acquire-only",
        "--out",
        s(&a),
    ]);
    ok(&[
        "simulate",
        "--code",
        "agrawal",
        "--seed",
        "3",
        "--out",
        s(&b),
    ]);
    assert_eq!(
        std::fs::read(a.join("acquired.tiff")).unwrap(),
        std::fs::read(b.join("acquired.tiff")).unwrap()
    );
    // The velocity can be read off the accumulation image too (its spectrum's zeros).
    let e = json(&[
        "estimate-velocity",
        "--input",
        s(&acc.join("acquired.tiff")),
        "--code",
        "accumulation",
        "--range",
        "0.5:2",
        "--json",
    ]);
    assert!((num(&e, "speed") - 1.0).abs() < 0.05, "{e}");
    fails(
        &[
            "simulate",
            "--code",
            "agrawal",
            "--acquire-only",
            "--wiener",
            "0.1",
            "--out",
            s(&a),
        ],
        2,
    );
}

#[test]
fn the_default_boundary_agrees_with_the_theory() {
    let dir = tempfile::tempdir().unwrap();
    for (code, v) in [
        ("agrawal", "1"),
        ("random", "1"),
        ("snapshot", "0.5"),
        ("mip", "1.5"),
    ] {
        let out = dir.path().join(format!("{code}{v}"));
        let r = json(&[
            "simulate",
            "--code",
            code,
            "--velocity",
            v,
            "--out",
            s(&out),
            "--json",
        ]);
        assert_eq!(r["boundary"], "lsq");
        let ratio = num(&r, "rmse") / num(&r, "predicted_rmse");
        assert!((ratio - 1.0).abs() < 0.05, "{code} v={v}: {r}");
    }
    // The thesis' mirror boundary stays available; on camera.png its bias dominates.
    let out = dir.path().join("mirror");
    let r = json(&[
        "simulate",
        "--code",
        "agrawal",
        "--boundary",
        "mirror",
        "--out",
        s(&out),
        "--json",
    ]);
    assert_eq!(r["boundary"], "mirror");
    assert!(num(&r, "rmse") > 1.2 * num(&r, "predicted_rmse"), "{r}");
}

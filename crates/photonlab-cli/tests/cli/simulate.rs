//! `photonlab simulate` and `photonlab metrics` (issue 3).
#![allow(clippy::unwrap_used)]

use crate::cli_support::{fails, json, num};

const REPORT_FIELDS: [&str; 18] = [
    "input",
    "width",
    "height",
    "code",
    "kind",
    "velocity",
    "dt",
    "snr",
    "seed",
    "rmse",
    "psnr",
    "rmse_ci",
    "psnr_ci",
    "predicted_rmse",
    "noise_rmse",
    "bias_rmse",
    "boundary",
    "margin",
];

fn asset(name: &str) -> String {
    format!("{}/../../assets/images/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn simulate_writes_every_output_and_agrees_with_the_theory() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sim");
    let out_s = out.to_str().unwrap();
    let v = json(&[
        "simulate", "--code", "agrawal", "--seed", "3", "--out", out_s, "--json",
    ]);
    for f in REPORT_FIELDS {
        assert!(v.get(f).is_some(), "missing field {f} in {v}");
    }
    assert_eq!(v["input"], "bundled:camera.png");
    assert_eq!((num(&v, "width"), num(&v, "margin")), (512.0, 52.0));
    let ratio = num(&v, "noise_rmse") / num(&v, "predicted_rmse");
    assert!((ratio - 1.0).abs() < 0.05, "noise/theory = {ratio}");
    for f in [
        "acquired.png",
        "restored.png",
        "residual.png",
        "restored.tiff",
        "report.json",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["rmse"], v["rmse"]);
    // Same seed, same output, whatever the thread count.
    let out2 = dir.path().join("sim2");
    let w = json(&[
        "--threads",
        "1",
        "simulate",
        "--code",
        "agrawal",
        "--seed",
        "3",
        "--out",
        out2.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(v["rmse"], w["rmse"]);
    assert_eq!(
        std::fs::read(out.join("restored.tiff")).unwrap(),
        std::fs::read(out2.join("restored.tiff")).unwrap()
    );
    // The metrics subcommand reproduces the restored image's error on the same pixels.
    let m = json(&[
        "metrics",
        "--reference",
        out.join("restored.tiff").to_str().unwrap(),
        "--estimate",
        out2.join("restored.tiff").to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(num(&m, "rmse"), 0.0);
}

#[test]
fn simulate_runs_report_mean_and_spread() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("runs");
    let v = json(&[
        "simulate",
        "--input",
        &asset("moon.png"),
        "--code",
        "random",
        "--velocity",
        "0.5",
        "--runs",
        "3",
        "--boundary",
        "lsq",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(num(&v, "runs"), 3.0);
    assert!(num(&v["std"], "noise_rmse") > 0.0);
    assert_eq!(v["boundary"], "lsq");
}

#[test]
fn simulate_refuses_bad_requests_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("never");
    let o = out.to_str().unwrap();
    let e = fails(&["simulate", "--code", "accumulation", "--out", o], 2);
    assert!(e.contains("not invertible"), "{e}");
    let e = fails(
        &[
            "simulate",
            "--code",
            "agrawal",
            "--velocity",
            "0",
            "--out",
            o,
        ],
        2,
    );
    assert!(e.contains("velocity"), "{e}");
    let e = fails(&["simulate", "--code", "random", "--analog", "--out", o], 2);
    assert!(e.contains("[0, 1]"), "{e}");
    let e = fails(
        &[
            "simulate",
            "--code",
            "agrawal",
            "--velocity",
            "4",
            "--out",
            o,
        ],
        2,
    );
    assert!(!e.is_empty());
    let bad = dir.path().join("bad.png");
    std::fs::write(&bad, b"not an image").unwrap();
    fails(
        &[
            "simulate",
            "--input",
            bad.to_str().unwrap(),
            "--code",
            "agrawal",
            "--out",
            o,
        ],
        2,
    );
    // An image narrower than the blur support.
    let small = dir.path().join("small.png");
    std::fs::write(
        &small,
        include_bytes!("../../../../assets/images/clock_motion.png"),
    )
    .unwrap();
    let e = fails(
        &[
            "simulate",
            "--input",
            small.to_str().unwrap(),
            "--code",
            "agrawal",
            "--velocity",
            "1.9",
            "--out",
            o,
        ],
        2,
    );
    assert!(e.contains("pixels along the blur"), "{e}");
    assert!(!out.exists(), "a refused run left an output directory");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
}

#[test]
fn metrics_compare_images() {
    let m = json(&[
        "metrics",
        "--reference",
        &asset("camera.png"),
        "--estimate",
        &asset("camera.png"),
        "--json",
    ]);
    assert_eq!(num(&m, "rmse"), 0.0);
    let m = json(&[
        "metrics",
        "--reference",
        &asset("camera.png"),
        "--estimate",
        &asset("moon.png"),
        "--border",
        "8",
        "--json",
    ]);
    assert!(num(&m, "rmse") > num(&m, "rmse_ci"));
    let e = fails(
        &[
            "metrics",
            "--reference",
            &asset("camera.png"),
            "--estimate",
            &asset("clock_motion.png"),
        ],
        2,
    );
    assert!(e.contains("same size"), "{e}");
}

#[test]
fn simulate_refuses_to_replace_a_foreign_directory() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("notes.txt"), "keep").unwrap();
    let err = fails(
        &[
            "simulate",
            "--input",
            &asset("camera.png"),
            "--code",
            "agrawal",
            "--out",
            d.path().to_str().unwrap(),
        ],
        2,
    );
    assert!(err.contains("not a photonlab output"), "{err}");
    assert_eq!(
        std::fs::read_to_string(d.path().join("notes.txt")).unwrap(),
        "keep"
    );
}

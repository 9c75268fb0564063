//! `photonlab simulate` and `photonlab metrics`: the camera simulator against the theory.
#![allow(clippy::unwrap_used)]

use crate::cli_support::{fails, json, num};
use photonlab_core::SampleFormat;
use photonlab_io::{read_image, write_image};
use std::path::Path;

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
    // Same seed, same output, whatever the thread count: explicit counts 1, 2 and 3 (the
    // default is 1 on a one-core runner).
    let run_with = |threads: &str| {
        let o = dir.path().join(format!("sim_t{threads}"));
        let w = json(&[
            "--threads",
            threads,
            "simulate",
            "--code",
            "agrawal",
            "--seed",
            "3",
            "--out",
            o.to_str().unwrap(),
            "--json",
        ]);
        (w, o)
    };
    let (one, out1) = run_with("1");
    assert_eq!(one, v);
    for t in ["2", "3"] {
        let (w, o) = run_with(t);
        assert_eq!(w, one, "report with {t} threads");
        for f in ["restored.tiff", "acquired.tiff", "report.json"] {
            assert!(
                std::fs::read(out1.join(f)).unwrap() == std::fs::read(o.join(f)).unwrap(),
                "{f} differs with {t} threads"
            );
        }
    }
    // `metrics` reproduces the report's errors from the files: the restored window against
    // the scene on the same pixels (the interior along the blur, here the rows).
    let (margin, interior) = (
        num(&v, "margin") as usize,
        num(&v, "interior_margin") as usize,
    );
    let restored = read_image(&out.join("restored.tiff")).unwrap().image;
    let scene = read_image(Path::new(&asset("camera.png"))).unwrap().image;
    let (w, h) = (restored.width(), restored.height());
    assert_eq!(w, 512 - 2 * margin);
    let inner = w - 2 * interior;
    let reference = dir.path().join("reference.tiff");
    let estimate = dir.path().join("estimate.tiff");
    write_image(
        &reference,
        &scene.crop(margin + interior, 0, inner, h).unwrap(),
        SampleFormat::F32,
    )
    .unwrap();
    write_image(
        &estimate,
        &restored.crop(interior, 0, inner, h).unwrap(),
        SampleFormat::F32,
    )
    .unwrap();
    let m = json(&[
        "metrics",
        "--reference",
        reference.to_str().unwrap(),
        "--estimate",
        estimate.to_str().unwrap(),
        "--json",
    ]);
    for k in ["rmse", "psnr", "rmse_ci", "psnr_ci"] {
        let (got, want) = (num(&m, k), num(&v, k));
        assert!(
            (got - want).abs() <= 1e-12 * want.abs(),
            "{k}: metrics {got}, report {want}"
        );
    }
    assert!(num(&m, "rmse") > 1.0, "{m}");
}

#[test]
fn simulate_runs_report_the_mean_of_the_single_runs() {
    // `--runs 3 --seed 5` is the mean (and sample standard deviation) of the single runs with
    // seeds 5, 6 and 7, run here one by one. A 256x64 crop of the moon keeps the least-squares
    // boundary cheap.
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("moon.png");
    let moon = read_image(Path::new(&asset("moon.png"))).unwrap().image;
    write_image(
        &input,
        &moon.crop(100, 200, 256, 64).unwrap(),
        SampleFormat::U8,
    )
    .unwrap();
    let args = |seed: &str, runs: &str, out: &str| -> Vec<String> {
        [
            "simulate",
            "--input",
            input.to_str().unwrap(),
            "--code",
            "agrawal",
            "--boundary",
            "lsq",
            "--snr",
            "50",
            "--seed",
            seed,
            "--runs",
            runs,
            "--out",
            out,
            "--json",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect()
    };
    let call = |a: Vec<String>| json(&a.iter().map(String::as_str).collect::<Vec<_>>());
    let mean = call(args("5", "3", dir.path().join("runs").to_str().unwrap()));
    assert_eq!(num(&mean, "runs"), 3.0);
    assert_eq!(mean["boundary"], "lsq");
    let singles: Vec<serde_json::Value> = (5..8)
        .map(|seed| {
            let o = dir.path().join(format!("seed{seed}"));
            call(args(&seed.to_string(), "1", o.to_str().unwrap()))
        })
        .collect();
    for k in [
        "rmse",
        "psnr",
        "rmse_ci",
        "psnr_ci",
        "predicted_rmse",
        "noise_rmse",
        "bias_rmse",
    ] {
        let x: Vec<f64> = singles.iter().map(|s| num(s, k)).collect();
        let m = x.iter().sum::<f64>() / 3.0;
        let sd = (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / 2.0).sqrt();
        let (got, got_sd) = (num(&mean, k), num(&mean["std"], k));
        assert!(
            (got - m).abs() <= 1e-12 * m.abs(),
            "{k}: {got} vs the mean {m} of {x:?}"
        );
        assert!(
            (got_sd - sd).abs() <= 1e-9 * sd.abs().max(1e-300),
            "{k}: std {got_sd} vs {sd}"
        );
    }
    // The photon noise differs from seed to seed; the bias (noiseless) does not.
    assert!(num(&mean["std"], "noise_rmse") > 0.0);
    assert!(num(&mean["std"], "bias_rmse") <= 1e-12 * num(&mean, "bias_rmse"));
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
    assert!(e.contains("slot blur") && e.contains(">= 2"), "{e}");
    // A slot of 1e-300 time units: refused naming --dt (it wrote all-NaN restorations, or
    // blamed the scene), on both boundaries, for simulate and deblur.
    for boundary in ["lsq", "mirror"] {
        let args = [
            "--code",
            "agrawal",
            "--dt",
            "1e-300",
            "--boundary",
            boundary,
        ];
        let e = fails(&[&["simulate", "--out", o][..], &args].concat(), 2);
        assert!(
            e.contains("invalid --dt") && e.contains("longer --dt"),
            "{e}"
        );
        assert_eq!(e.lines().count(), 1, "{e}");
        let restored = dir.path().join("restored.tiff");
        let input = asset("moon.png");
        let r = restored.to_str().unwrap();
        let e = fails(
            &[
                &["deblur", "--input", &input, "--velocity", "1", "--out", r][..],
                &args,
            ]
            .concat(),
            2,
        );
        assert!(
            e.contains("invalid --dt") && e.contains("longer --dt"),
            "{e}"
        );
        assert!(!restored.exists());
    }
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

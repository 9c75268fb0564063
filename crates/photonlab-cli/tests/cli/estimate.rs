//! `photonlab estimate-velocity` and `photonlab deblur`: velocity from one coded image.
#![allow(clippy::unwrap_used)]

use crate::cli_support::{fails, json, num};

fn simulated(dir: &std::path::Path, code: &str, v: &str) -> std::path::PathBuf {
    let out = dir.join(format!("{code}-{v}"));
    json(&[
        "simulate",
        "--code",
        code,
        "--velocity",
        v,
        "--seed",
        "8",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    out
}

#[test]
fn estimates_the_velocity_of_simulated_acquisitions() {
    let dir = tempfile::tempdir().unwrap();
    for (code, v) in [("agrawal", 1.7), ("random", 0.5)] {
        let sim = simulated(dir.path(), code, &v.to_string());
        let acq = sim.join("acquired.tiff");
        let e = json(&[
            "estimate-velocity",
            "--input",
            acq.to_str().unwrap(),
            "--code",
            code,
            "--json",
        ]);
        let est = num(&e, "velocity");
        assert!(
            (est - v).abs() < 0.05 * v,
            "{code}: estimated {est}, true {v}"
        );
        assert!(e["curve"].as_array().unwrap().len() > 10);
        assert!(num(&e, "lines_used") > 100.0);
        assert!(e.get("spread").is_some());
    }
}

#[test]
fn deblur_with_the_true_velocity_reproduces_the_simulator() {
    let dir = tempfile::tempdir().unwrap();
    let sim = simulated(dir.path(), "agrawal", "1");
    let out = dir.path().join("r.tiff");
    let acq = sim.join("acquired.tiff");
    let r = json(&[
        "deblur",
        "--input",
        acq.to_str().unwrap(),
        "--code",
        "agrawal",
        "--velocity",
        "1",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(num(&r, "margin"), 52.0);
    let m = json(&[
        "metrics",
        "--reference",
        sim.join("restored.tiff").to_str().unwrap(),
        "--estimate",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert!(
        num(&m, "rmse") < 0.05,
        "deblur differs from the simulator's restoration: {m}"
    );
    let auto = dir.path().join("auto.tiff");
    let a = json(&[
        "deblur",
        "--input",
        acq.to_str().unwrap(),
        "--code",
        "agrawal",
        "--out",
        auto.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(a["estimated"], true);
    assert!((num(&a, "velocity") - 1.0).abs() < 0.05);
}

#[test]
fn smooth_codes_and_bad_ranges_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let sim = simulated(dir.path(), "agrawal", "1");
    let acq = sim.join("acquired.tiff");
    let e = fails(
        &[
            "estimate-velocity",
            "--input",
            acq.to_str().unwrap(),
            "--code",
            "sinc",
        ],
        2,
    );
    assert!(e.contains("too smooth"), "{e}");
    let e = fails(
        &[
            "estimate-velocity",
            "--input",
            acq.to_str().unwrap(),
            "--code",
            "agrawal",
            "--range",
            "3:1",
        ],
        2,
    );
    assert!(e.contains("--range"), "{e}");
    let out = dir.path().join("x.png");
    fails(
        &[
            "deblur",
            "--input",
            acq.to_str().unwrap(),
            "--code",
            "agrawal",
            "--velocity",
            "zero",
            "--out",
            out.to_str().unwrap(),
        ],
        2,
    );
    assert!(!out.exists());
}

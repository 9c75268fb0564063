//! `photonlab code|snr|snapshot|mip-camera`: the closed-form theory from the command line.

use crate::cli_support::{fails, json, num, ok, run};

const SNR_FIELDS: [&str; 11] = [
    "code",
    "length",
    "dt",
    "velocity",
    "kind",
    "invertible",
    "min_abs_ft",
    "l1_norm",
    "l2_norm_sq",
    "noise_integral",
    "gain_vs_best_snapshot",
];

fn assert_snr_fields(v: &serde_json::Value) {
    let obj = v.as_object().expect("an object");
    let mut keys: Vec<&str> = obj.keys().map(String::as_str).collect();
    keys.sort_unstable();
    let mut expected = SNR_FIELDS.to_vec();
    expected.sort_unstable();
    assert_eq!(keys, expected);
}

#[test]
fn code_list_names_every_builtin() {
    let out = ok(&["code", "list"]);
    for name in [
        "snapshot",
        "accumulation",
        "agrawal",
        "random",
        "mip",
        "sinc",
        "mip-ideal",
    ] {
        assert!(
            out.lines().any(|l| l.starts_with(name)),
            "{name} missing:\n{out}"
        );
    }
    let v = json(&["code", "list", "--json"]);
    assert_eq!(v.as_array().map(Vec::len), Some(7));
}

#[test]
fn code_show_json_spectrum_and_plots() {
    let dir = tempfile::tempdir().expect("tempdir");
    let csv = dir.path().join("s.csv");
    let png = dir.path().join("p.png");
    let svg = dir.path().join("p.svg");
    let v = json(&[
        "code",
        "show",
        "agrawal",
        "--json",
        "--spectrum",
        csv.to_str().expect("utf-8 path"),
        "--plot",
        png.to_str().expect("utf-8 path"),
    ]);
    assert_eq!(v["length"], 52);
    assert_eq!(num(&v, "l1_norm"), 26.0);
    assert_eq!(num(&v, "l2_norm_sq"), 26.0);
    assert_eq!(v["invertible"], true);
    let text = std::fs::read_to_string(&csv).expect("csv written");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("xi,abs_ft"));
    let rows: Vec<(f64, f64)> = lines
        .map(|l| {
            let (a, b) = l.split_once(',').expect("two columns");
            (a.parse().expect("xi"), b.parse().expect("abs_ft"))
        })
        .collect();
    assert_eq!(rows.len(), 513);
    assert!((rows[0].0 + std::f64::consts::PI).abs() < 1e-12);
    // |α̂(0)| = Δt Σα_k = 26 at the centre sample.
    assert!((rows[256].1 - 26.0).abs() < 1e-9);
    let bytes = std::fs::read(&png).expect("png written");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    ok(&[
        "code",
        "show",
        "sinc",
        "--plot",
        svg.to_str().expect("utf-8 path"),
    ]);
    let s = std::fs::read_to_string(&svg).expect("svg written");
    assert!(s.contains("<svg"));
}

#[test]
fn code_from_file_and_inline() {
    let dir = tempfile::tempdir().expect("tempdir");
    let p = dir.path().join("code.txt");
    std::fs::write(&p, "# a test code\n1, 0.5; 0.25\n1\n").expect("write");
    let v = json(&[
        "code",
        "show",
        p.to_str().expect("utf-8 path"),
        "--dt",
        "0.5",
        "--json",
    ]);
    assert_eq!(v["length"], 4);
    assert!((num(&v, "l1_norm") - 0.5 * 2.75).abs() < 1e-15);
    let v = json(&["snr", "--code", "1,0,1,1", "--json"]);
    assert_eq!(v["code"], "inline");
    assert_eq!(v["length"], 4);
    // A leading minus sign is a code, not a flag.
    let v = json(&["snr", "--code", "-1,2,-1,3", "--json"]);
    assert_eq!(v["length"], 4);
}

#[test]
fn snr_all_table_and_json() {
    let table = ok(&["snr", "--all", "--velocity", "1", "--dt", "1"]);
    assert!(
        table.contains("agrawal") && table.contains("gain"),
        "{table}"
    );
    let v = json(&["snr", "--all", "--json"]);
    let rows = v.as_array().expect("array");
    assert_eq!(rows.len(), 7);
    for r in rows {
        assert_snr_fields(r);
        assert_eq!(r["kind"], "numerical");
    }
    let acc = rows
        .iter()
        .find(|r| r["code"] == "accumulation")
        .expect("row");
    assert_eq!(acc["invertible"], false);
    assert!(acc["gain_vs_best_snapshot"].is_null() && acc["noise_integral"].is_null());
    let agrawal = rows.iter().find(|r| r["code"] == "agrawal").expect("row");
    // Thesis Table A.2: 0.5636 for Agrawal et al. at v = 1, dt = 1.
    assert!((num(agrawal, "gain_vs_best_snapshot") - 0.5636).abs() < 1e-3);
}

#[test]
fn snr_single_code_text_and_spectrum() {
    let dir = tempfile::tempdir().expect("tempdir");
    let csv = dir.path().join("random.csv");
    let out = ok(&[
        "snr",
        "--code",
        "random",
        "--dt",
        "0.5",
        "--spectrum",
        csv.to_str().expect("utf-8 path"),
    ]);
    assert!(out.contains("random") && out.contains("gain"), "{out}");
    let text = std::fs::read_to_string(&csv).expect("csv written");
    assert!(text.starts_with("xi,abs_ft\n"));
    assert!(text.lines().count() > 100);
    let shown = ok(&["code", "show", "snapshot"]);
    assert!(
        shown.contains("invertible") && shown.contains("coefficients"),
        "{shown}"
    );
}

#[test]
fn snr_analog() {
    let v = json(&["snr", "--all", "--analog", "--json"]);
    let rows = v.as_array().expect("array");
    let random = rows.iter().find(|r| r["code"] == "random").expect("row");
    assert_eq!(random["kind"], "analog");
    assert!(random["gain_vs_best_snapshot"].is_null());
    let err = fails(&["snr", "--code", "random", "--analog"], 2);
    assert!(err.contains("[0, 1]"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1);
    let a = json(&["snr", "--code", "0.5,1,0,0.25,1", "--analog", "--json"]);
    let n = json(&["snr", "--code", "0.5,1,0,0.25,1", "--json"]);
    assert_snr_fields(&a);
    assert!(num(&a, "gain_vs_best_snapshot") <= num(&n, "gain_vs_best_snapshot"));
}

/// What the user typed is echoed as written: a misspelt code name or a bad token of a list
/// must not come out as a flag (`agrawl` once read `--agrawl`, because the CLI turns the
/// libraries' backticked parameter names into flags).
#[test]
fn a_misspelt_code_is_echoed_as_typed_not_as_a_flag() {
    let err = fails(&["snr", "--code", "agrawl"], 2);
    assert!(err.contains("\"agrawl\" is not a built-in code"), "{err}");
    assert!(err.contains("line 1: \"agrawl\" is not a number"), "{err}");
    assert!(!err.contains("--agrawl"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1);
    let err = fails(&["snr", "--code", "1,x,nan"], 2);
    assert!(err.contains("line 1: \"x\" is not a number"), "{err}");
    assert!(!err.contains("--x"), "{err}");
}

#[test]
fn snapshot_and_best_exposure() {
    let v = json(&["snapshot", "--json"]);
    assert!((num(&v, "best_blur") - 1.0903).abs() < 1e-3);
    assert!((num(&v, "snr_constant") - 0.1359).abs() < 1e-4);
    assert!((num(&v, "ideal_flutter_gain") - 1.17).abs() < 0.01);
    let dt = format!("{}", num(&v, "best_exposure"));
    let s = json(&["snr", "--code", "snapshot", "--dt", &dt, "--json"]);
    assert!((num(&s, "gain_vs_best_snapshot") - 1.0).abs() < 1e-8);
    let v2 = json(&["snapshot", "--velocity", "-2", "--json"]);
    assert!((num(&v2, "best_exposure") * 2.0 - num(&v, "best_blur")).abs() < 1e-12);
    assert!(ok(&["snapshot"]).contains("1.0903"));
}

#[test]
fn mip_camera() {
    let v = json(&[
        "mip-camera",
        "--accel",
        "1",
        "--exposure",
        "1",
        "--velocity",
        "1",
        "--json",
    ]);
    assert_eq!(v["invertible"], true);
    // The library's figures for the same camera.
    let lib = photonlab_flutter::mip_camera_report(
        &photonlab_flutter::MipCamera::new(1.0, 1.0, 1.0).unwrap(),
        1.0,
    )
    .unwrap();
    // (To 1e-12: the binary and this test may be built with other optimisations.)
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    let g = num(&v, "gain_vs_best_snapshot");
    assert!(
        close(g, lib.gain_vs_best_snapshot.unwrap()),
        "{g} vs {lib:?}"
    );
    assert!(g > 0.0 && g < 1.0, "{g}");
    assert!(
        close(num(&v, "min_abs_ft"), lib.min_abs_ft),
        "{v} vs {lib:?}"
    );
    assert!(lib.min_abs_ft > 1e-3 * lib.l1_norm, "{}", lib.min_abs_ft);
    let v0 = json(&["mip-camera", "--accel", "2", "--exposure", "1", "--json"]);
    assert_eq!(num(&v0, "reference_velocity"), 1.0);
    fails(&["mip-camera", "--accel", "1", "--exposure", "0"], 2);
}

#[test]
fn a_near_uniform_mip_camera_is_reported_or_refused_naming_its_flags() {
    // Once "limit exceeded: quadrature did not reach relative tolerance", naming no flag.
    let camera = |velocity: &'static str| {
        vec![
            "mip-camera",
            "--accel",
            "1e-6",
            "--exposure",
            "1",
            "--velocity",
            velocity,
        ]
    };
    let v = json(&[camera("1000"), vec!["--json"]].concat());
    assert_eq!(v["invertible"], false);
    assert!(num(&v, "min_abs_ft") <= 1e-9, "{v}");
    let err = fails(&camera("10"), 2);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("photonlab: error: invalid --accel: ")
            && err.contains("--velocity = 10")
            && err.contains("use a larger |--accel|"),
        "{err}"
    );
}

#[test]
fn bad_inputs_exit_2_with_one_line() {
    let cases: &[&[&str]] = &[
        &["snr", "--code", ""],
        &["snr", "--code", "1,x,2"],
        &["snr", "--code", "nan"],
        &["snr", "--code", "1,NaN"],
        &["snr", "--code", "0,0,0"],
        &["snr", "--code", "agrawal", "--dt", "0"],
        &["snr", "--code", "agrawal", "--dt", "-1"],
        &["snr", "--code", "agrawal", "--dt", "2"],
        &["snr", "--code", "agrawal", "--velocity", "nan"],
        &["snr", "--code", "accumulation"],
        &["code", "show", "no-such-code"],
        &["code", "show", "agrawal", "--plot", "out.jpg"],
        &["snapshot", "--velocity", "0"],
    ];
    for args in cases {
        let err = fails(args, 2);
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("photonlab: error: "), "{args:?}: {err}");
    }
    let err = fails(&["snr", "--code", "accumulation"], 2);
    assert!(err.contains("not invertible"), "{err}");
    let err = fails(&["snr", "--code", "agrawal", "--dt", "2"], 2);
    assert!(err.contains(">= 2"), "{err}");
}

#[test]
fn help_has_examples() {
    for sub in ["code", "snr", "snapshot", "mip-camera"] {
        let out = run(&[sub, "--help"]);
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(
            text.contains("Examples:") && text.contains("photonlab "),
            "{sub}: {text}"
        );
    }
}

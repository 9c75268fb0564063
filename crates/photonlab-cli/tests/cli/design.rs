//! `photonlab design|reverse`: optimal codes for a velocity density and reverse engineering.

use crate::cli_support::{fails, json, num, ok};

const DESIGN_FIELDS: [&str; 13] = [
    "density",
    "constraint",
    "length",
    "exposure_factor",
    "best_snapshot_dt",
    "best_blur_on_average",
    "dt",
    "code",
    "average_gain",
    "risk",
    "variance",
    "expected_noise",
    "numerical_method",
];

fn keys(v: &serde_json::Value) -> Vec<String> {
    let mut k: Vec<String> = v.as_object().expect("an object").keys().cloned().collect();
    k.sort_unstable();
    k
}

fn sorted(fields: &[&str]) -> Vec<String> {
    let mut f: Vec<String> = fields.iter().map(|s| s.to_string()).collect();
    f.sort_unstable();
    f
}

#[test]
fn design_json_code_file_efficiency_and_plot() {
    let dir = tempfile::tempdir().expect("tempdir");
    let code = dir.path().join("code.txt");
    let eff = dir.path().join("eff.csv");
    let png = dir.path().join("design.png");
    let v = json(&[
        "design",
        "--density",
        "gaussian",
        "--sigma",
        "0.25",
        "--length",
        "52",
        "--exposure-factor",
        "5",
        "--out",
        code.to_str().unwrap(),
        "--efficiency",
        eff.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
        "--points",
        "41",
        "--json",
    ]);
    assert_eq!(keys(&v), sorted(&DESIGN_FIELDS));
    assert_eq!(v["density"], "gaussian");
    assert_eq!(v["constraint"], "numerical");
    assert_eq!(v["length"], 52);
    let (dt_star, blur, dt) = (
        num(&v, "best_snapshot_dt"),
        num(&v, "best_blur_on_average"),
        num(&v, "dt"),
    );
    // v_max = 4σ = 1: the best blur on average is dt*; dt = c dt*/L.
    assert!(
        (blur - dt_star).abs() < 1e-12 && (blur - 1.9972).abs() < 1e-3,
        "{blur}"
    );
    assert!((dt - 5.0 * dt_star / 52.0).abs() < 1e-12);
    assert_eq!(v["code"].as_array().map(Vec::len), Some(52));
    assert!(num(&v, "average_gain") > 1.2, "{v}");
    // The code file is readable by --code everywhere.
    let dts = format!("{dt}");
    let s = json(&[
        "snr",
        "--code",
        code.to_str().unwrap(),
        "--dt",
        &dts,
        "--velocity",
        "0.25",
        "--json",
    ]);
    assert_eq!(s["length"], 52);
    assert!(num(&s, "gain_vs_best_snapshot") > 0.5);
    let csv = std::fs::read_to_string(&eff).expect("efficiency csv");
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("v,efficiency,density,mass"));
    assert_eq!(lines.count(), 41);
    let bytes = std::fs::read(&png).expect("png");
    assert_eq!(&bytes[..4], b"\x89PNG");
}

#[test]
fn constrained_designs_satisfy_their_constraints() {
    for (c, check) in [
        (
            "analog",
            (|x: f64| (0.0..=1.0).contains(&x)) as fn(f64) -> bool,
        ),
        ("binary", |x: f64| x == 0.0 || x == 1.0),
    ] {
        let v = json(&[
            "design",
            "--density",
            "uniform",
            "--vmax",
            "2",
            "--exposure-factor",
            "2",
            "--constraint",
            c,
            "--seed",
            "5",
            "--json",
        ]);
        assert_eq!(v["constraint"], c);
        let code = v["code"].as_array().expect("code");
        assert!(code.iter().all(|x| check(x.as_f64().unwrap())), "{c}: {v}");
    }
    let text = ok(&[
        "design",
        "--density",
        "uniform",
        "--vmax",
        "1",
        "--exposure-factor",
        "2",
        "--constraint",
        "binary",
    ]);
    assert!(
        text.contains("agrawal") && text.contains("best of 1000 random"),
        "{text}"
    );
    assert!(text.contains("% lower"), "{text}");
}

#[test]
fn delta_trimodal_and_histogram_densities() {
    // A known velocity: the best blur on average is the best snapshot's 1.09.
    let v = json(&[
        "design",
        "--density",
        "delta",
        "--speed",
        "2",
        "--length",
        "100",
        "--exposure-factor",
        "20",
        "--json",
    ]);
    assert!((num(&v, "best_blur_on_average") - 1.0903).abs() < 1e-3);
    assert!(
        num(&v, "average_gain") > 1.1 && num(&v, "risk") < 1e-9,
        "{v}"
    );
    let t = json(&[
        "design",
        "--density",
        "trimodal",
        "--p0",
        "0.9",
        "--speed",
        "3",
        "--json",
    ]);
    // The library's design of the same density (the CLI's defaults: L = 52, c = 5, seed 0).
    let lib = photonlab_flutter::design::design(
        &photonlab_flutter::VelocityDensity::trimodal(0.9, 3.0).unwrap(),
        &photonlab_flutter::design::DesignConfig {
            length: 52,
            exposure_factor: 5.0,
            constraint: photonlab_flutter::design::Constraint::Numerical,
            seed: 0,
        },
    )
    .unwrap();
    // (To 1e-9: the binary and this test may be built with other optimisations.)
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs();
    assert!(
        close(num(&t, "average_gain"), lib.performance.average_gain),
        "{t}"
    );
    assert!(close(num(&t, "risk"), lib.performance.risk), "{t}");
    assert!(close(num(&t, "dt"), lib.dt), "{t}");

    let dir = tempfile::tempdir().expect("tempdir");
    let h = dir.path().join("h.csv");
    std::fs::write(&h, "v,weight\n0,0.9\n3,0.05\n-3,0.05\n").expect("write");
    let spec = format!("file:{}", h.display());
    let f = json(&["design", "--density", &spec, "--json"]);
    assert_eq!(f["density"], spec.as_str());
    // The same density as trimodal(0.9, 3): the same design.
    assert!((num(&f, "average_gain") - num(&t, "average_gain")).abs() < 1e-6);
    assert!((num(&f, "dt") / num(&t, "dt") - 1.0).abs() < 1e-6);
}

#[test]
fn bad_design_inputs_exit_2_with_the_reason() {
    let e = fails(&["design", "--density", "gaussian", "--sigma", "0"], 2);
    assert!(e.contains("sigma"), "{e}");
    let e = fails(&["design", "--density", "gaussian", "--sigma", "-1"], 2);
    assert!(e.contains("sigma"), "{e}");
    let e = fails(&["design", "--density", "gaussian"], 2);
    assert!(e.contains("--sigma"), "{e}");
    let e = fails(
        &[
            "design",
            "--density",
            "gaussian",
            "--sigma",
            "1",
            "--length",
            "0",
        ],
        2,
    );
    assert!(e.contains("length"), "{e}");
    let e = fails(
        &[
            "design",
            "--density",
            "gaussian",
            "--sigma",
            "1",
            "--exposure-factor",
            "40",
        ],
        2,
    );
    assert!(e.contains("exceeds 1"), "{e}");
    let e = fails(&["design", "--density", "file:/no/such/file.csv"], 2);
    assert!(e.contains("cannot read histogram"), "{e}");
    let dir = tempfile::tempdir().expect("tempdir");
    let h = dir.path().join("zero.csv");
    std::fs::write(&h, "1 0\n2 0\n").expect("write");
    let e = fails(
        &["design", "--density", &format!("file:{}", h.display())],
        2,
    );
    assert!(e.contains("no mass"), "{e}");
    std::fs::write(&h, "0 1\n").expect("write");
    let e = fails(
        &["design", "--density", &format!("file:{}", h.display())],
        2,
    );
    assert!(e.contains("v = 0"), "{e}");
    let e = fails(
        &[
            "design",
            "--density",
            "uniform",
            "--vmax",
            "1",
            "--sigma",
            "2",
        ],
        2,
    );
    assert!(e.contains("--sigma"), "{e}");
    let e = fails(&["design", "--density", "cauchy"], 2);
    assert!(e.contains("unknown --density"), "{e}");
}

#[test]
fn reverse_json_and_round_trip() {
    let v = json(&["reverse", "--code", "agrawal", "--json"]);
    assert_eq!(
        keys(&v),
        sorted(&[
            "code",
            "dt",
            "support",
            "mass_near_zero",
            "increasing_fraction"
        ])
    );
    assert_eq!(v["code"], "agrawal");
    let s = v["support"].as_array().expect("support");
    let (a, b) = (s[0].as_f64().unwrap(), s[1].as_f64().unwrap());
    assert!(a < 0.0 && (a + b).abs() < 1e-12 && b <= 2.0, "{v}");
    assert!(num(&v, "increasing_fraction") > 0.1 && num(&v, "mass_near_zero") > 0.05);
    // A designed code reverse-engineers to a density supported where it was designed for.
    let dir = tempfile::tempdir().expect("tempdir");
    let code = dir.path().join("code.txt");
    let dens = dir.path().join("density.csv");
    let d = json(&[
        "design",
        "--density",
        "uniform",
        "--vmax",
        "1",
        "--length",
        "104",
        "--exposure-factor",
        "30",
        "--out",
        code.to_str().unwrap(),
        "--json",
    ]);
    let dts = format!("{}", num(&d, "dt"));
    let r = json(&[
        "reverse",
        "--code",
        code.to_str().unwrap(),
        "--dt",
        &dts,
        "--out",
        dens.to_str().unwrap(),
        "--json",
    ]);
    let hi = r["support"][1].as_f64().unwrap();
    assert!(hi > 0.85 && hi < 1.3, "{r}");
    // density.csv is a histogram for `design --density file:`.
    let spec = format!("file:{}", dens.display());
    let f = json(&["design", "--density", &spec, "--length", "52", "--json"]);
    assert!(num(&f, "average_gain") > 0.9, "{f}");
    let e = fails(&["reverse", "--code", "agrawal", "--vmax", "0"], 2);
    assert!(e.contains("vmax"), "{e}");
}

#[test]
fn binary_design_is_identical_at_any_thread_count() {
    let args = |threads: &'static str| {
        vec![
            "--threads",
            threads,
            "design",
            "--density",
            "gaussian",
            "--sigma",
            "0.5",
            "--exposure-factor",
            "3",
            "--constraint",
            "binary",
            "--seed",
            "11",
            "--json",
        ]
    };
    // Explicit counts (the default is 1 on a one-core runner).
    let one = json(&args("1"));
    for t in ["2", "3"] {
        assert_eq!(json(&args(t)), one, "{t} threads");
    }
}

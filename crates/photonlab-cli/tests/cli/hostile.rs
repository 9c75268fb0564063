//! photonlab used as a hostile user would: output paths that collide with inputs,
//! outputs that cannot all be written, extreme numbers, interrupted runs. Every refusal exits
//! 2 with exactly one stderr line, no panic, and no file created or modified.
#![allow(clippy::unwrap_used)]

use crate::cli_support::{bin, fails, json, ok};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

fn asset(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets")
        .join(rel)
}

fn s(p: &Path) -> &str {
    p.to_str().expect("UTF-8 path")
}

/// Every file under `dir` (recursively) with its content: what "nothing changed" compares.
pub fn listing(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            let meta = std::fs::symlink_metadata(&p).unwrap();
            if meta.is_dir() {
                out.insert(
                    p.strip_prefix(dir).unwrap().to_path_buf(),
                    b"<dir>".to_vec(),
                );
                stack.push(p);
            } else if meta.file_type().is_symlink() {
                out.insert(
                    p.strip_prefix(dir).unwrap().to_path_buf(),
                    b"<link>".to_vec(),
                );
            } else {
                let bytes = std::fs::read(&p).unwrap();
                out.insert(p.strip_prefix(dir).unwrap().to_path_buf(), bytes);
            }
        }
    }
    out
}

/// Runs `args` in `dir`, asserts exit `code`, one stderr line, no panic, and an unchanged
/// directory; returns the stderr line.
pub fn refused_in(dir: &Path, args: &[&str], code: i32) -> String {
    let before = listing(dir);
    let out = Command::new(bin())
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(
        out.status.code(),
        Some(code),
        "photonlab {args:?}: expected exit {code}\nstderr: {err}"
    );
    assert_eq!(err.lines().count(), 1, "photonlab {args:?}: stderr {err:?}");
    assert!(!err.contains("panicked"), "photonlab {args:?}: {err}");
    let after = listing(dir);
    let changed: Vec<_> = after
        .keys()
        .chain(before.keys())
        .filter(|k| before.get(*k) != after.get(*k))
        .collect();
    assert!(
        changed.is_empty(),
        "photonlab {args:?} changed {changed:?} although it failed ({err})"
    );
    err
}

/// A scratch directory holding a copy of the camera image and of the FLIR frame.
fn scratch() -> tempfile::TempDir {
    let d = tempfile::tempdir().unwrap();
    std::fs::copy(asset("images/camera.png"), d.path().join("a.png")).unwrap();
    std::fs::copy(asset("infrared/flir_t420.fff"), d.path().join("f.fff")).unwrap();
    d
}

#[test]
fn no_output_ever_resolves_to_an_input() {
    let d = scratch();
    let p = d.path();
    std::fs::create_dir(p.join("sub")).unwrap();
    std::os::unix::fs::symlink(p.join("a.png"), p.join("link.png")).unwrap();
    std::fs::hard_link(p.join("a.png"), p.join("hard.png")).unwrap();
    for out in ["a.png", "./a.png", "sub/../a.png", "link.png", "hard.png"] {
        let e = refused_in(p, &["nuc", "mire", "--input", "a.png", "--out", out], 2);
        assert!(e.contains("never overwrites an input"), "{out}: {e}");
    }
    for cmd in [
        vec!["nuc", "admire", "--input", "a.png", "--out", "a.png"],
        vec!["nuc", "tvline", "--input", "a.png", "--out", "a.png"],
        vec!["nuc", "colstats", "--input", "a.png", "--out", "a.png"],
        vec!["denoise", "dct", "--input", "a.png", "--out", "a.png"],
        vec![
            "nuc", "simulate", "--input", "a.png", "--out", "n.png", "--truth", "a.png",
        ],
        vec!["nuc", "simulate", "--input", "a.png", "--out", "a.png"],
        vec![
            "nuc",
            "mire",
            "--input",
            "a.png",
            "--out",
            "o.png",
            "--display",
            "a.png",
        ],
        vec![
            "deblur",
            "--input",
            "a.png",
            "--code",
            "agrawal",
            "--velocity",
            "1",
            "--out",
            "a.png",
        ],
        vec!["nuc", "video", "--input", "a.png", "--out", "a.png"],
    ] {
        let e = refused_in(p, &cmd, 2);
        assert!(e.contains("never overwrites an input"), "{cmd:?}: {e}");
    }
    // A code file is an input too.
    std::fs::write(p.join("c.txt"), "1 0 1 1 0 1\n").unwrap();
    let e = refused_in(p, &["reverse", "--code", "c.txt", "--out", "c.txt"], 2);
    assert!(e.contains("never overwrites an input"), "{e}");
    // An output directory replaced whole may not contain an input or the current directory.
    let e = refused_in(
        p,
        &[
            "simulate",
            "--code",
            "agrawal",
            "--input",
            "sub/../a.png",
            "--out",
            ".",
        ],
        2,
    );
    assert!(e.contains("contains"), "{e}");
    let e = refused_in(
        &p.join("sub"),
        &["simulate", "--code", "agrawal", "--out", ".."],
        2,
    );
    assert!(e.contains("current directory"), "{e}");
}

#[test]
fn two_outputs_may_not_share_a_path() {
    let d = scratch();
    let p = d.path();
    let e = refused_in(
        p,
        &[
            "nuc",
            "mire",
            "--input",
            "a.png",
            "--out",
            "x.png",
            "--display",
            "x.png",
        ],
        2,
    );
    assert!(e.contains("same path"), "{e}");
    let e = refused_in(
        p,
        &[
            "design",
            "--density",
            "uniform",
            "--vmax",
            "1",
            "--out",
            "c.txt",
            "--efficiency",
            "./c.txt",
        ],
        2,
    );
    assert!(e.contains("same path"), "{e}");
}

#[test]
fn a_command_writes_all_its_outputs_or_none() {
    let d = scratch();
    let p = d.path();
    for cmd in [
        vec![
            "nuc",
            "simulate",
            "--input",
            "a.png",
            "--out",
            "n.png",
            "--truth",
            "/nonexistent/t.png",
        ],
        vec![
            "nuc",
            "mire",
            "--input",
            "a.png",
            "--out",
            "m.png",
            "--display",
            "/nonexistent/d.png",
        ],
        vec![
            "nuc",
            "mire",
            "--input",
            "a.png",
            "--out",
            "m.png",
            "--display",
            "d.xyz",
        ],
        vec![
            "design",
            "--density",
            "gaussian",
            "--sigma",
            "0.25",
            "--out",
            "c.txt",
            "--plot",
            "p.xyz",
        ],
        vec![
            "reverse", "--code", "agrawal", "--out", "r.csv", "--plot", "r.jpg",
        ],
        vec![
            "code",
            "show",
            "agrawal",
            "--spectrum",
            "s.csv",
            "--plot",
            "p.bmp",
        ],
        vec![
            "nuc",
            "video",
            "--input",
            "a.png",
            "--out",
            "v.tiff",
            "--display-video",
            "v.mp4",
        ],
        vec![
            "nuc",
            "mire",
            "--input",
            "a.png",
            "--out",
            "/nonexistent/x.png",
        ],
        vec!["nuc", "mire", "--input", "a.png", "--out", "x.jpg"],
        vec!["simulate", "--code", "agrawal", "--out", "/nonexistent/sim"],
        // The 16-bit FLIR frame's MIRE result cannot be floats in a PNG.
        vec![
            "nuc", "mire", "--input", "f.fff", "--float", "--out", "x.png",
        ],
    ] {
        let e = refused_in(p, &cmd, 2);
        assert!(!e.contains(".photonlab-"), "{cmd:?} names a temporary: {e}");
    }
    // A refusal after the work (a code the theory cannot invert) writes nothing either.
    refused_in(
        p,
        &["snr", "--code", "accumulation", "--spectrum", "s.csv"],
        2,
    );
}

#[test]
fn numbers_from_the_user_never_panic_or_overflow() {
    let d = scratch();
    let p = d.path();
    let sim = p.join("sim");
    ok(&["simulate", "--code", "agrawal", "--out", s(&sim)]);
    let acquired = sim.join("acquired.tiff");
    let acq = s(&acquired);
    for v in ["1e30", "inf", "3.6e17", "NaN", "2", "-1e300"] {
        let e = refused_in(
            p,
            &[
                "deblur",
                "--input",
                acq,
                "--code",
                "agrawal",
                "--velocity",
                v,
                "--out",
                "r.png",
            ],
            2,
        );
        assert!(e.contains("--velocity"), "{v}: {e}");
    }
    let e = refused_in(
        p,
        &[
            "deblur",
            "--input",
            acq,
            "--code",
            "agrawal",
            "--velocity",
            "1.3",
            "--dt",
            "1e308",
            "--out",
            "r.png",
        ],
        2,
    );
    assert!(e.contains("--dt"), "{e}");
    for m in [
        "9223372036854775807",
        "4611686018427387904",
        "18446744073709551615",
    ] {
        let e = refused_in(
            p,
            &["simulate", "--code", "agrawal", "--margin", m, "--out", "s"],
            2,
        );
        assert!(e.contains("--margin"), "{m}: {e}");
        let e = refused_in(
            p,
            &[
                "simulate",
                "--code",
                "agrawal",
                "--interior",
                m,
                "--out",
                "s",
            ],
            2,
        );
        assert!(e.contains("--interior"), "{m}: {e}");
    }
    let e = refused_in(
        p,
        &[
            "simulate", "--code", "agrawal", "--margin", "1e3", "--out", "s",
        ],
        2,
    );
    assert!(e.contains("--margin"), "{e}");
    // Photon counts beyond what the simulator represents: refused with the bound.
    let e = refused_in(
        p,
        &[
            "simulate", "--code", "agrawal", "--snr", "1e154", "--out", "s",
        ],
        2,
    );
    assert!(e.contains("--snr"), "{e}");
    let e = refused_in(
        p,
        &[
            "simulate", "--code", "agrawal", "--snr", "1e6", "--out", "s",
        ],
        2,
    );
    assert!(
        e.contains("--snr") && e.contains("1e12") && e.contains("86"),
        "{e}"
    );
    // Ranges where the numerics stop being meaningful: (arguments, the flag the message names).
    for (args, flag) in [
        (
            vec!["design", "--density", "delta", "--speed", "1e200"],
            "--speed",
        ),
        (
            vec!["design", "--density", "gaussian", "--sigma", "1e-300"],
            "--sigma",
        ),
        (
            vec![
                "design",
                "--density",
                "trimodal",
                "--p0",
                "1",
                "--speed",
                "1",
            ],
            "--p0",
        ),
        (
            vec![
                "design",
                "--density",
                "uniform",
                "--vmax",
                "1",
                "--exposure-factor",
                "0",
            ],
            "--exposure-factor",
        ),
        (
            vec![
                "design",
                "--density",
                "uniform",
                "--vmax",
                "1",
                "--length",
                "5000",
            ],
            "--length",
        ),
        (
            vec![
                "design",
                "--density",
                "uniform",
                "--vmax",
                "1",
                "--length",
                "1000",
                "--constraint",
                "binary",
            ],
            "--length",
        ),
        (
            vec!["reverse", "--code", "agrawal", "--vmax", "1e30"],
            "--vmax",
        ),
        (
            vec!["reverse", "--code", "agrawal", "--vmax", "2.5"],
            "--vmax",
        ),
        (vec!["snapshot", "--velocity", "1e300"], "--velocity"),
        (
            vec![
                "mip-camera",
                "--accel",
                "1",
                "--exposure",
                "1",
                "--velocity",
                "1e300",
            ],
            "--velocity",
        ),
        (
            vec![
                "metrics",
                "--reference",
                "a.png",
                "--estimate",
                "a.png",
                "--peak",
                "0",
            ],
            "--peak",
        ),
        (
            vec![
                "metrics",
                "--reference",
                "a.png",
                "--estimate",
                "a.png",
                "--peak",
                "-1",
            ],
            "--peak",
        ),
        (
            vec![
                "metrics",
                "--reference",
                "a.png",
                "--estimate",
                "a.png",
                "--peak",
                "nan",
            ],
            "--peak",
        ),
        (
            vec![
                "metrics",
                "--reference",
                "a.png",
                "--estimate",
                "a.png",
                "--border",
                "18446744073709551615",
            ],
            "--border",
        ),
        (
            vec![
                "nuc", "admire", "--input", "a.png", "--stride", "33", "--out", "x.tiff",
            ],
            "--stride",
        ),
        (
            vec![
                "nuc",
                "admire",
                "--input",
                "a.png",
                "--gamma=-1",
                "--out",
                "x.tiff",
            ],
            "--gamma",
        ),
        (
            vec![
                "nuc", "mire", "--input", "a.png", "--s", "1e9", "--out", "x.tiff",
            ],
            "--s",
        ),
        (
            vec![
                "nuc",
                "simulate",
                "--input",
                "a.png",
                "--photons",
                "1e300",
                "--out",
                "n.png",
            ],
            "--photons",
        ),
        (
            vec![
                "denoise", "dct", "--sigma", "1e300", "--input", "a.png", "--out", "o.png",
            ],
            "--sigma",
        ),
        (
            vec![
                "nuc", "video", "--input", "a.png", "--window", "100000", "--out", "v.tiff",
            ],
            "--window",
        ),
    ] {
        let e = refused_in(p, &args, 2);
        assert!(
            e.contains(flag),
            "{args:?}: the message should name {flag}: {e}"
        );
    }
    let e = refused_in(
        p,
        &[
            "estimate-velocity",
            "--input",
            acq,
            "--code",
            "agrawal",
            "--range",
            "0.1:1e30",
        ],
        2,
    );
    assert!(e.contains("--range"), "{e}");
    let e = refused_in(
        p,
        &[
            "estimate-velocity",
            "--input",
            acq,
            "--code",
            "agrawal",
            "--range",
            "0.1:100",
        ],
        2,
    );
    assert!(e.contains("--range") && e.contains("vmax <="), "{e}");
}

#[test]
fn the_density_design_is_scale_invariant_over_the_accepted_range() {
    // Why [1e-6, 1e6] is accepted: the average gain is the same at both ends (the theory is
    // invariant under a change of the time unit), so every accepted speed is meaningful.
    let gain = |sigma: &str| {
        json(&[
            "design",
            "--density",
            "gaussian",
            "--sigma",
            sigma,
            "--json",
        ])["average_gain"]
            .as_f64()
            .unwrap()
    };
    let g1 = gain("1");
    for sigma in ["1e-6", "1e6"] {
        assert!((gain(sigma) - g1).abs() < 1e-8, "sigma {sigma}");
    }
}

#[test]
fn threads_are_bounded() {
    for n in ["0", "100000", "4294967296", "-1", "two"] {
        let e = fails(&["--threads", n, "snapshot"], 2);
        assert_eq!(e.lines().count(), 1, "{e}");
        assert!(e.contains("--threads"), "{e}");
    }
    ok(&["--threads", "1", "snapshot"]);
    ok(&["--threads", "3", "snapshot"]);
}

#[test]
fn usage_errors_are_one_line_and_accept_negative_numbers() {
    for args in [
        vec!["snr", "--code"],
        vec!["snr"],
        vec!["nuc"],
        vec!["bogus"],
        vec!["nuc", "mire", "--input", "a.png", "--foo"],
        vec!["snapshot", "--velocity", "0"],
        vec![
            "nuc", "mire", "--input", "x.png", "--out", "y.png", "--s", "-1",
        ],
        vec![
            "simulate", "--code", "agrawal", "--wiener", "-1", "--out", "s",
        ],
        vec!["design", "--density", "gaussian", "--sigma", "-1"],
    ] {
        let e = fails(&args, 2);
        assert_eq!(e.lines().count(), 1, "{args:?}: {e}");
        assert!(
            e.contains("--help"),
            "{args:?}: no pointer to the help: {e}"
        );
        assert!(!e.contains("unexpected argument '-1'"), "{args:?}: {e}");
    }
    // A negative value after a space is a value, and valid negative values work.
    let v = json(&["snapshot", "--velocity", "-2", "--json"]);
    assert_eq!(v["velocity"].as_f64(), Some(-2.0));
    let e = fails(
        &[
            "nuc", "admire", "--input", "x.png", "--out", "y.png", "--gamma", "-1",
        ],
        2,
    );
    assert!(e.contains("invalid --gamma -1"), "{e}");
}

#[test]
fn sixteen_bit_landscapes_keep_sixteen_bit_pictures() {
    let d = tempfile::tempdir().unwrap();
    let src = photonlab_io::read_image(&asset("images/camera.png")).unwrap();
    let scaled = src
        .image
        .map_planes(|p| p.iter().map(|v| v * 257.0).collect())
        .unwrap();
    let input = d.path().join("g16.png");
    photonlab_io::write_image(&input, &scaled, photonlab_core::SampleFormat::U16).unwrap();
    let out = d.path().join("sim");
    ok(&[
        "simulate",
        "--input",
        s(&input),
        "--code",
        "agrawal",
        "--out",
        s(&out),
    ]);
    for name in ["acquired.png", "restored.png"] {
        let l = photonlab_io::read_image(&out.join(name)).unwrap();
        assert_eq!(l.format, photonlab_core::SampleFormat::U16, "{name}");
        let (lo, hi) = l.image.min_max();
        assert!(
            hi > 50_000.0 && lo < 10_000.0,
            "{name}: {lo}..{hi} (clipped?)"
        );
        let saturated = l.image.plane(0).iter().filter(|&&v| v >= 65535.0).count();
        assert!(
            saturated < l.image.len() / 100,
            "{name}: {saturated} saturated"
        );
    }
}

#[test]
fn outputs_respect_the_umask() {
    let d = scratch();
    let p = d.path();
    let pl = bin();
    for (umask, file_mode, dir_mode) in [("022", 0o644, 0o755), ("077", 0o600, 0o700)] {
        let script = format!(
            "umask {umask} && '{pl}' nuc mire --input a.png --out m{umask}.png && \
             '{pl}' code show agrawal --plot p{umask}.png --spectrum s{umask}.csv && \
             '{pl}' simulate --code agrawal --out sim{umask}"
        );
        let st = Command::new("sh")
            .arg("-c")
            .arg(&script)
            .current_dir(p)
            .status()
            .unwrap();
        assert!(st.success());
        use std::os::unix::fs::PermissionsExt;
        let mode = |f: &str| std::fs::metadata(p.join(f)).unwrap().permissions().mode() & 0o777;
        for f in [
            format!("m{umask}.png"),
            format!("p{umask}.png"),
            format!("s{umask}.csv"),
            format!("sim{umask}/report.json"),
            format!("sim{umask}/acquired.png"),
        ] {
            assert_eq!(mode(&f), file_mode, "{f} under umask {umask}");
        }
        assert_eq!(
            mode(&format!("sim{umask}")),
            dir_mode,
            "directory under umask {umask}"
        );
    }
}

#[test]
fn an_interrupted_run_leaves_nothing_behind() {
    let d = scratch();
    let p = d.path();
    let before = listing(p);
    for signal in ["INT", "TERM"] {
        let child = Command::new(bin())
            .args([
                "simulate", "--code", "random", "--runs", "200", "--out", "sim",
            ])
            .current_dir(p)
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        // Long enough for the staging directory to exist, far shorter than the run.
        std::thread::sleep(std::time::Duration::from_millis(700));
        let st = Command::new("kill")
            .args([format!("-{signal}"), child.id().to_string()])
            .status()
            .unwrap();
        assert!(st.success());
        let out = child.wait_with_output().unwrap();
        assert_eq!(out.status.code(), Some(130), "SIG{signal}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert_eq!(listing(p), before, "SIG{signal} left files behind");
    }
    // And an interrupted video leaves no staged TIFF.
    let frames = p.join("frames");
    std::fs::create_dir(&frames).unwrap();
    for k in 0..40 {
        std::fs::copy(
            asset("infrared/flir_t420.fff"),
            frames.join(format!("f{k:03}.fff")),
        )
        .unwrap();
    }
    let before = listing(p);
    let child = Command::new(bin())
        .args([
            "--threads",
            "1",
            "nuc",
            "video",
            "--input",
            "frames",
            "--denoise",
            "--out",
            "v.tiff",
        ])
        .current_dir(p)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(400));
    let _ = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status();
    let out = child.wait_with_output().unwrap();
    if out.status.code() == Some(130) {
        assert_eq!(listing(p), before, "SIGINT during video left files behind");
    } else {
        // Finished first on a fast machine: then everything was written.
        assert!(out.status.success() && p.join("v.tiff").is_file());
    }
}

//! How the command line reads its arguments: a negative number after a space is the value of
//! the flag before it (any spelling Rust reads as a number), a flag where a value belongs is
//! named, and an input path that names nothing readable is blamed on its own flag.

use crate::cli_support::{fails, json, ok, run};
use std::path::Path;

fn asset(rel: &str) -> String {
    format!("{}/../../assets/{rel}", env!("CARGO_MANIFEST_DIR"))
}

/// The entries of the `Commands:` section of `photonlab <path> --help` (without `help`).
fn subcommands(path: &[String]) -> Vec<String> {
    let mut args: Vec<&str> = path.iter().map(String::as_str).collect();
    args.push("--help");
    let help = ok(&args);
    help.lines()
        .skip_while(|l| l.trim() != "Commands:")
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        .filter_map(|l| l.split_whitespace().next())
        .filter(|n| *n != "help")
        .map(str::to_string)
        .collect()
}

/// Every runnable subcommand path (`["nuc", "mire"]`, `["snr"]`, …).
fn leaf_commands(path: Vec<String>, found: &mut Vec<Vec<String>>) {
    let subs = subcommands(&path);
    if subs.is_empty() {
        found.push(path);
        return;
    }
    for s in subs {
        let mut p = path.clone();
        p.push(s);
        leaf_commands(p, found);
    }
}

/// The long flags `photonlab <path> --help` lists with a value (`--reflected <CELSIUS>`).
fn value_flags(path: &[String]) -> Vec<String> {
    let mut args: Vec<&str> = path.iter().map(String::as_str).collect();
    args.push("--help");
    ok(&args)
        .lines()
        .filter_map(|l| {
            let l = l.trim_start();
            // `-h, --help`: the long name after the short one.
            let l = match l.as_bytes() {
                [b'-', c, b',', b' ', ..] if *c != b'-' => &l[4..],
                _ => l,
            };
            let (flag, rest) = l.strip_prefix("--")?.split_once(' ')?;
            rest.starts_with('<').then(|| format!("--{flag}"))
        })
        .collect()
}

#[test]
fn every_value_flag_takes_a_negative_number_after_a_space() {
    let mut commands = Vec::new();
    leaf_commands(Vec::new(), &mut commands);
    assert!(commands.len() >= 20, "{commands:?}");
    let mut cases = Vec::new();
    for path in &commands {
        let flags = value_flags(path);
        assert!(
            flags.contains(&"--threads".to_string()),
            "{path:?}: {flags:?}"
        );
        for flag in flags {
            for value in ["-.5", "-inf", "-nan", "-1e3", "-1e-3", "-0"] {
                let mut args = path.clone();
                args.extend([flag.clone(), value.to_string()]);
                // `--help` after the value: an accepted value prints the help (nothing runs),
                // a refused one stops the parse at its flag.
                args.push("--help".to_string());
                cases.push((flag.clone(), args));
            }
        }
    }
    let failures: Vec<String> = std::thread::scope(|s| {
        let workers: Vec<_> = cases
            .chunks(cases.len().div_ceil(2))
            .map(|chunk| {
                s.spawn(move || {
                    let mut bad = Vec::new();
                    for (flag, args) in chunk {
                        let argv: Vec<&str> = args.iter().map(String::as_str).collect();
                        let out = run(&argv);
                        let err = String::from_utf8_lossy(&out.stderr);
                        let named = out.status.code() == Some(2)
                            && err.lines().count() == 1
                            && err.contains(flag.as_str());
                        if err.contains("unexpected argument") || !(out.status.success() || named) {
                            bad.push(format!("{args:?}: {:?} {err}", out.status.code()));
                        }
                    }
                    bad
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|w| w.join().expect("a worker panicked"))
            .collect()
    });
    assert!(
        failures.is_empty(),
        "{} of {} cases:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}

#[test]
fn negative_numbers_after_a_space_reach_the_command() {
    for (value, expected) in [("-.5", -0.5), ("-1e-3", -0.001), ("-2.", -2.0)] {
        let v = json(&["snapshot", "--velocity", value, "--json"]);
        assert_eq!(v["velocity"].as_f64(), Some(expected), "{value}: {v}");
    }
    let d = tempfile::tempdir().expect("tempdir");
    let out = d.path().join("t.tiff");
    let v = json(&[
        "ir",
        "temperature",
        "--input",
        &asset("infrared/flir_t420.fff"),
        "--out",
        out.to_str().expect("utf-8"),
        "--reflected",
        "-.5",
        "--json",
    ]);
    let text = v.to_string();
    assert!(text.contains("-0.5"), "{text}");
    // Out of range after a space: refused by the range, with the flag named.
    let e = fails(&["snapshot", "--velocity", "-inf"], 2);
    assert!(e.contains("--velocity") && !e.contains("unexpected"), "{e}");
}

#[test]
fn a_flag_where_a_value_belongs_is_named() {
    for args in [
        &["nuc", "mire", "--input", "x.png", "--out", "--json"][..],
        &["snr", "--code", "agrawal", "--velocity", "--json"],
        &[
            "ir",
            "temperature",
            "--input",
            "x.fff",
            "--reflected",
            "--out",
            "t.tiff",
        ],
    ] {
        let e = fails(args, 2);
        assert_eq!(e.lines().count(), 1, "{args:?}: {e}");
        let flag = args
            .iter()
            .zip(&args[1..])
            .find(|(a, b)| a.starts_with("--") && b.starts_with("--"))
            .map(|(a, _)| a)
            .expect("a flag without its value");
        assert!(
            e.contains(&format!("a value is required for '{flag} <")),
            "{args:?}: {e}"
        );
    }
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

#[cfg(unix)]
#[test]
fn a_self_looping_symlink_input_is_the_users_fault() {
    let d = tempfile::tempdir().expect("tempdir");
    let dir = d.path();
    for name in ["loop.png", "loop.fff", "loop.tiff"] {
        std::os::unix::fs::symlink(name, dir.join(name)).expect("symlink");
    }
    let png = dir.join("loop.png");
    let fff = dir.join("loop.fff");
    let tiff = dir.join("loop.tiff");
    let out = dir.join("o.tiff");
    let outdir = dir.join("odir");
    for args in [
        vec!["nuc", "mire", "--input", s(&png), "--out", s(&out)],
        vec!["nuc", "admire", "--input", s(&png), "--out", s(&out)],
        vec![
            "denoise",
            "dct",
            "--sigma",
            "5",
            "--input",
            s(&png),
            "--out",
            s(&out),
        ],
        vec!["nuc", "sigma", "--input", s(&png)],
        vec!["nuc", "video", "--input", s(&tiff), "--out", s(&outdir)],
        vec!["ir", "temperature", "--input", s(&fff), "--out", s(&out)],
        vec!["ir", "info", "--input", s(&fff)],
        vec!["estimate-velocity", "--input", s(&png), "--code", "agrawal"],
        vec![
            "deblur",
            "--input",
            s(&png),
            "--code",
            "agrawal",
            "--out",
            s(&out),
        ],
    ] {
        let e = fails(&args, 2);
        assert_eq!(e.lines().count(), 1, "{args:?}: {e}");
        assert!(e.contains("--input"), "{args:?}: {e}");
        assert!(e.contains("symbolic link"), "{args:?}: {e}");
        assert!(!e.contains("os error"), "{args:?}: {e}");
    }
    assert!(!out.exists() && !outdir.exists());
}

#[test]
fn a_missing_input_folder_is_blamed_on_input() {
    let d = tempfile::tempdir().expect("tempdir");
    let dir = d.path();
    let out = dir.join("odir");
    let folder = format!("{}/missing/", s(dir));
    let pattern = format!("{}/missing/*.png", s(dir));
    let flir_pattern = format!("{}/missing/*.fff", s(dir));
    for args in [
        vec!["nuc", "mire", "--input", &folder, "--out", s(&out)],
        vec!["nuc", "mire", "--input", &pattern, "--out", s(&out)],
        vec!["nuc", "tvline", "--input", &folder, "--out", s(&out)],
        vec![
            "denoise",
            "dct",
            "--sigma",
            "5",
            "--input",
            &pattern,
            "--out",
            s(&out),
        ],
        vec!["ir", "temperature", "--input", &folder, "--out", s(&out)],
        vec![
            "ir",
            "temperature",
            "--input",
            &flir_pattern,
            "--out",
            s(&out),
        ],
        vec!["nuc", "video", "--input", &folder, "--out", s(&out)],
        vec![
            "deblur",
            "--input",
            &pattern,
            "--code",
            "agrawal",
            "--out",
            s(&out),
        ],
    ] {
        let e = fails(&args, 2);
        assert_eq!(e.lines().count(), 1, "{args:?}: {e}");
        assert!(e.contains("--input"), "{args:?}: {e}");
        assert!(!e.contains("--out"), "{args:?}: {e}");
        assert!(e.contains("does not exist"), "{args:?}: {e}");
    }
    assert!(!out.exists());
}

#[test]
fn a_missing_input_file_is_named_before_the_outputs() {
    let d = tempfile::tempdir().expect("tempdir");
    let dir = d.path();
    let missing = dir.join("missing.png");
    // An extension-less --out would be refused too; the missing input comes first.
    let out = dir.join("out");
    for args in [
        vec!["nuc", "mire", "--input", s(&missing), "--out", s(&out)],
        vec!["nuc", "simulate", "--input", s(&missing), "--out", s(&out)],
        vec![
            "deblur",
            "--input",
            s(&missing),
            "--code",
            "agrawal",
            "--out",
            s(&out),
        ],
        vec![
            "ir",
            "temperature",
            "--input",
            &format!("{}/x.fff", s(dir)),
            "--out",
            s(&out),
        ],
    ] {
        let e = fails(&args, 2);
        assert_eq!(e.lines().count(), 1, "{args:?}: {e}");
        assert!(
            e.contains("--input") && e.contains("does not exist"),
            "{args:?}: {e}"
        );
        assert!(!e.contains("--out"), "{args:?}: {e}");
    }
    assert!(!out.exists());
}

//! Every subcommand over the committed corpus of bad inputs (`tests/corpus/bad/`, made by
//! `cargo run -p photonlab-tools --bin make_bad_corpus -- tests/corpus/bad`). The corpus' MANIFEST
//! says how each file is read and what exit code a command reading it must give; this test
//! parses it (so a new corpus file is tested without touching this file) and runs every
//! command that reads that kind of input: exit code as stated, exactly one stderr line, no
//! panic, and no file created or modified.
#![allow(clippy::unwrap_used)]

use crate::cli_support::bin;
use crate::hostile::{listing, refused_in};
use std::path::{Path, PathBuf};
use std::process::Command;

fn corpus() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/corpus/bad")
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let dst = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &dst);
        } else {
            std::fs::copy(e.path(), dst).unwrap();
        }
    }
}

/// One manifest row: the file (or directory), how it is read, the expected exit code(s).
struct Entry {
    file: String,
    wrong: String,
    read_as: String,
    exit: String,
}

fn manifest() -> Vec<Entry> {
    let text = std::fs::read_to_string(corpus().join("MANIFEST.md")).unwrap();
    text.lines()
        .filter(|l| l.starts_with("| `"))
        .map(|l| {
            let cells: Vec<&str> = l.trim_matches('|').split(" | ").map(str::trim).collect();
            Entry {
                file: cells[0].trim_matches('`').to_string(),
                wrong: cells[1].to_string(),
                read_as: cells[2].to_string(),
                exit: cells[3].to_string(),
            }
        })
        .collect()
}

/// The first exit code a manifest cell states (`2`, `0`, `2 (image input), 0 (...)`).
fn first_code(cell: &str) -> i32 {
    cell.split(|c: char| !c.is_ascii_digit())
        .find(|s| !s.is_empty())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no exit code in {cell:?}"))
}

/// The frame a FLIR-sequence entry is bad at: the first `frame N` its description names.
fn bad_frame(wrong: &str) -> usize {
    wrong
        .split("frame ")
        .skip(1)
        .find_map(|rest| {
            let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
            digits.parse().ok()
        })
        .unwrap_or_else(|| panic!("no frame index in {wrong:?}"))
}

/// Every command that reads an image input, with `F` standing for the file.
fn image_commands() -> Vec<Vec<&'static str>> {
    vec![
        vec!["nuc", "mire", "--input", "F", "--out", "o.tiff"],
        vec!["nuc", "admire", "--input", "F", "--out", "o.tiff"],
        vec!["nuc", "tvline", "--input", "F", "--out", "o.tiff"],
        vec!["nuc", "colstats", "--input", "F", "--out", "o.tiff"],
        vec!["nuc", "simulate", "--input", "F", "--out", "o.tiff"],
        vec!["nuc", "sigma", "--input", "F"],
        vec!["nuc", "stripes", "--input", "F"],
        vec!["denoise", "dct", "--input", "F", "--out", "o.tiff"],
        vec![
            "simulate", "--input", "F", "--code", "agrawal", "--out", "sim",
        ],
        vec![
            "metrics",
            "--reference",
            "F",
            "--estimate",
            "valid_16bit.png",
        ],
        vec![
            "metrics",
            "--reference",
            "valid_16bit.png",
            "--estimate",
            "F",
        ],
        vec!["estimate-velocity", "--input", "F", "--code", "agrawal"],
        vec![
            "deblur",
            "--input",
            "F",
            "--code",
            "agrawal",
            "--velocity",
            "0.1",
            "--out",
            "r.tiff",
        ],
    ]
}

/// Every command that reads a code.
fn code_commands() -> Vec<Vec<&'static str>> {
    vec![
        vec!["snr", "--code", "F"],
        vec!["code", "show", "F"],
        vec!["reverse", "--code", "F"],
        vec!["simulate", "--code", "F", "--out", "sim"],
        vec![
            "estimate-velocity",
            "--input",
            "valid_16bit.png",
            "--code",
            "F",
        ],
        vec![
            "deblur",
            "--input",
            "valid_16bit.png",
            "--code",
            "F",
            "--velocity",
            "0.1",
            "--out",
            "r.tiff",
        ],
    ]
}

fn with(cmd: &[&'static str], file: &str) -> Vec<String> {
    cmd.iter()
        .map(|a| {
            if *a == "F" {
                file.to_string()
            } else if *a == "file:F" {
                format!("file:{file}")
            } else {
                a.to_string()
            }
        })
        .collect()
}

fn run_in(dir: &Path, args: &[String]) -> (Option<i32>, String) {
    let out = Command::new(bin())
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn every_subcommand_refuses_every_bad_input_cleanly() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    copy_dir(&corpus(), dir);
    let entries = manifest();
    assert!(entries.len() >= 40, "{} manifest rows", entries.len());
    let mut runs = 0;
    let mut seen_dirs = Vec::new();
    for e in &entries {
        // Files inside a directory entry (`mixed_depth/frame_000.png`) are read as that
        // directory; `dir.png/README` stands for the directory `dir.png`.
        let (file, is_dir) = match e.file.split_once('/') {
            Some((d, _)) => (d.to_string(), true),
            None => (e.file.clone(), false),
        };
        if is_dir {
            if seen_dirs.contains(&file) {
                continue;
            }
            seen_dirs.push(file.clone());
        }
        let code = first_code(&e.exit);
        let read_as = e.read_as.as_str();
        let mut commands: Vec<Vec<String>> = Vec::new();
        if read_as.contains("image input") {
            let image_code = if e.exit.contains("(image input)") || !e.exit.contains('(') {
                code
            } else {
                2
            };
            if image_code == 2 {
                commands.extend(image_commands().iter().map(|c| with(c, &file)));
            }
        }
        if read_as.contains("frame stream") || (is_dir && read_as.contains("nuc video")) {
            let stream_code = if e.exit.contains("0 (`nuc video`)") {
                0
            } else {
                code
            };
            let args = with(&["nuc", "video", "--input", "F", "--out", "v.tiff"], &file);
            if stream_code == 0 {
                let (got, err) = run_in(dir, &args);
                assert_eq!(got, Some(0), "{args:?}: {err}");
                std::fs::remove_file(dir.join("v.tiff")).unwrap();
            } else {
                commands.push(args);
            }
        }
        if read_as.contains("raw input") {
            for c in [
                vec![
                    "nuc",
                    "mire",
                    "--input",
                    "F",
                    "--raw",
                    "8x6:u16le",
                    "--out",
                    "o.tiff",
                ],
                vec![
                    "nuc",
                    "simulate",
                    "--input",
                    "F",
                    "--raw",
                    "8x6:u16le",
                    "--out",
                    "o.tiff",
                ],
            ] {
                commands.push(with(&c, &file));
            }
        }
        if read_as.contains("code file") {
            commands.extend(code_commands().iter().map(|c| with(c, &file)));
        }
        if read_as.contains("density file") {
            let args = with(&["design", "--density", "file:F"], &file);
            if code == 0 {
                let (got, err) = run_in(dir, &args);
                assert_eq!(got, Some(0), "{args:?}: {err}");
            } else {
                commands.push(args);
            }
        }
        let mut frame_named = None;
        if read_as.contains("FLIR sequence") {
            frame_named = Some(bad_frame(&e.wrong));
            if read_as.contains("`ir info --input`") {
                commands.push(with(&["ir", "info", "--input", "F"], &file));
            }
            commands.push(with(
                &["ir", "temperature", "--input", "F", "--out", "t.tiff"],
                &file,
            ));
        }
        if e.file == "nan.tiff" {
            commands = image_commands().iter().map(|c| with(c, &file)).collect();
        }
        for args in commands {
            let a: Vec<&str> = args.iter().map(String::as_str).collect();
            // Truncated streams are the one documented exception to "no file": every
            // complete frame is written, then the command exits 2.
            let truncated_stream =
                a[0] == "nuc" && a[1] == "video" && e.file.starts_with("truncated")
                    || frame_named.is_some() && a[1] == "temperature";
            if truncated_stream {
                let (got, err) = run_in(dir, &args);
                assert_eq!(got, Some(2), "{a:?}: {err}");
                assert_eq!(err.lines().count(), 1, "{a:?}: {err}");
                if let Some(k) = frame_named {
                    // A FLIR sequence bad at frame k: the message names it; the frames
                    // before it may be written, as `nuc video` writes a cut stream's.
                    assert!(err.contains(&format!("frame {k}")), "{a:?}: {err}");
                    for out in ["t.tiff", "v.tiff"] {
                        let _ = std::fs::remove_file(dir.join(out));
                    }
                    continue;
                }
                assert!(
                    err.contains("complete frames were corrected and written"),
                    "{err}"
                );
                std::fs::remove_file(dir.join("v.tiff")).unwrap();
                continue;
            }
            let err = refused_in(dir, &a, 2);
            if let Some(k) = frame_named {
                assert!(
                    err.contains(&format!("frame {k}")),
                    "{a:?}: the message does not name frame {k}: {err}"
                );
            }
            assert!(
                !err.contains(".photonlab-") && !err.contains("os error"),
                "{a:?}: the message names an internal file or leaks an OS code: {err}"
            );
            runs += 1;
        }
    }
    assert!(runs >= 300, "only {runs} refusals checked");
    // A density file of 200 001 rows (too big to commit) is refused by its row cap.
    std::fs::write(dir.join("rows.csv"), "1 1\n".repeat(200_001)).unwrap();
    let e = refused_in(dir, &["design", "--density", "file:rows.csv"], 2);
    assert!(e.contains("100000") || e.contains("100 000"), "{e}");
    // A device is refused, never read to the end.
    let before = listing(dir);
    let (got, err) = run_in(
        dir,
        &["design".into(), "--density".into(), "file:/dev/zero".into()],
    );
    assert_eq!(got, Some(2), "{err}");
    assert_eq!(listing(dir), before);
}

#[test]
fn valid_sixteen_bit_inputs_keep_sixteen_bits() {
    let d = tempfile::tempdir().unwrap();
    let input = corpus().join("valid_16bit.png");
    for cmd in ["mire", "admire", "tvline", "colstats"] {
        let out = d.path().join(format!("{cmd}.png"));
        let st = Command::new(bin())
            .args(["nuc", cmd, "--input"])
            .arg(&input)
            .arg("--out")
            .arg(&out)
            .status()
            .unwrap();
        assert!(st.success(), "{cmd}");
        let l = photonlab_io::read_image(&out).unwrap();
        assert_eq!(l.format, photonlab_core::SampleFormat::U16, "{cmd}");
        assert!(
            l.image.min_max().1 > 255.0,
            "{cmd}: values clipped to 8 bits"
        );
    }
}

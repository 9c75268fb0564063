//! FLIR files and temperatures on bad input: damaged radiometric JPEGs are refused, a bad
//! calibration value is the file's fault (`--input`, field, frame, remedy), a bad override is
//! the user's (the flag as spelled), every override range is what `--help` states.

use crate::cli_support::{fails, ok, run};
use std::path::{Path, PathBuf};

fn asset(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets")
        .join(rel)
}

fn t420() -> PathBuf {
    asset("infrared/flir_t420.fff")
}

fn rjpeg() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../photonlab-io/tests/data/rjpeg/t420_raw.jpg")
}

fn s(p: &Path) -> &str {
    p.to_str().expect("UTF-8 path")
}

/// The byte offset of the first FLIR APP1 segment (`FF E1`, length, `FLIR\0`).
fn first_flir_segment(jpg: &[u8]) -> usize {
    (0..jpg.len() - 9)
        .find(|&i| jpg[i..i + 2] == [0xFF, 0xE1] && &jpg[i + 4..i + 9] == b"FLIR\0")
        .expect("a FLIR segment")
}

/// The T420 R-JPEG with its first FLIR segment cut to 7 payload bytes: the tag and the
/// version byte, no chunk index or count.
fn short_flir_segment_jpeg() -> Vec<u8> {
    let jpg = std::fs::read(rjpeg()).expect("test step");
    let at = first_flir_segment(&jpg);
    let len = usize::from(u16::from_be_bytes([jpg[at + 2], jpg[at + 3]]));
    let mut bad = jpg[..at].to_vec();
    bad.extend_from_slice(&[0xFF, 0xE1, 0, 9]);
    bad.extend_from_slice(b"FLIR\0\x01\x00");
    bad.extend_from_slice(&jpg[at + 2 + len..]);
    bad
}

#[test]
fn a_damaged_flir_segment_is_refused_never_read_as_the_preview() {
    let d = tempfile::tempdir().expect("test step");
    let bad = d.path().join("bad.jpg");
    std::fs::write(&bad, short_flir_segment_jpeg()).expect("test step");
    let out = d.path().join("o.png");
    for cmd in [
        vec!["ir", "info", "--input", s(&bad)],
        vec!["nuc", "mire", "--input", s(&bad), "--out", s(&out)],
        vec!["nuc", "tvline", "--input", s(&bad), "--out", s(&out)],
        vec!["nuc", "sigma", "--input", s(&bad)],
        vec![
            "ir",
            "temperature",
            "--input",
            s(&bad),
            "--out",
            s(&d.path().join("t.tiff")),
        ],
    ] {
        let e = fails(&cmd, 2);
        assert!(
            e.contains("--input") && e.contains("bad.jpg") && e.contains("8-byte header"),
            "{cmd:?}: {e}"
        );
        assert_eq!(e.lines().count(), 1, "{e}");
    }
    assert!(!out.exists());
    // Cut inside the FLIR segment: refused too.
    let jpg = std::fs::read(rjpeg()).expect("test step");
    let cut = d.path().join("cut.jpg");
    std::fs::write(&cut, &jpg[..first_flir_segment(&jpg) + 100]).expect("test step");
    let e = fails(&["nuc", "mire", "--input", s(&cut), "--out", s(&out)], 2);
    assert!(e.contains("--input") && e.contains("cut.jpg"), "{e}");
    // The intact file still reads as its counts.
    ok(&["nuc", "mire", "--input", s(&rjpeg()), "--out", s(&out)]);
}

#[test]
fn numbers_in_summaries_and_messages_read_as_people_write_them() {
    let out = ok(&["snr", "--code", "agrawal", "--velocity", "1e-300"]);
    let head = out.lines().next().expect("a summary line");
    assert!(head.contains("v = 1e-300 px"), "{head}");
    assert!(out.lines().all(|l| l.len() < 200), "{out}");
    let e = fails(
        &[
            "snr",
            "--code",
            "agrawal",
            "--velocity",
            "1e6",
            "--dt",
            "1e6",
        ],
        2,
    );
    assert!(
        e.contains("--dt") && e.contains("= 1000000000000 pixels"),
        "{e}"
    );
}

#[cfg(unix)]
#[test]
fn a_device_or_directory_as_a_text_input_names_its_flag() {
    let d = tempfile::tempdir().expect("test step");
    let dir = s(d.path()).to_string();
    let sim = d.path().join("sim");
    for spec in ["/dev/zero", dir.as_str()] {
        let density = format!("file:{spec}");
        for (flag, cmd) in [
            ("--code", vec!["snr", "--code", spec]),
            ("--code", vec!["reverse", "--code", spec]),
            ("--code", vec!["simulate", "--code", spec, "--out", s(&sim)]),
            ("NAME|FILE|LIST", vec!["code", "show", spec]),
            (
                "--evaluate",
                vec![
                    "design",
                    "--density",
                    "uniform",
                    "--vmax",
                    "1",
                    "--evaluate",
                    spec,
                ],
            ),
            ("--density", vec!["design", "--density", density.as_str()]),
        ] {
            let e = fails(&cmd, 2);
            assert!(e.contains(flag) && e.contains(spec), "{cmd:?}: {e}");
            assert_eq!(e.lines().count(), 1, "{e}");
        }
    }
}

#[test]
fn a_folder_of_sequences_to_raw_is_refused_before_any_file_runs() {
    let d = tempfile::tempdir().expect("test step");
    let input = d.path().join("in");
    std::fs::create_dir(&input).expect("test step");
    std::fs::copy(t420(), input.join("a.fff")).expect("test step");
    let frame = std::fs::read(t420()).expect("test step");
    std::fs::write(input.join("b.seq"), [frame.clone(), frame].concat()).expect("test step");
    let out = d.path().join("out");
    let e = fails(
        &[
            "ir",
            "temperature",
            "--input",
            s(&input),
            "--out",
            s(&out),
            "--format",
            "raw",
        ],
        2,
    );
    assert!(
        e.contains("--format raw") && e.contains("b.seq") && e.contains("--format tiff"),
        "{e}"
    );
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(!out.join("a.raw").exists(), "no file ran");
    // Without the .seq, raw is fine.
    let r = run(&[
        "ir",
        "temperature",
        "--input",
        s(&input.join("*.fff")),
        "--out",
        s(&out),
        "--format",
        "raw",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(out.join("a.raw").exists());
}

//! FLIR files, temperatures and text inputs on bad input: damaged radiometric JPEGs are
//! refused, a bad calibration value is the file's fault (`--input`, field, frame, remedy), a
//! bad override is the user's (the flag as spelled), every override range is what `--help`
//! states, undefined pixels are reported, text inputs name their flag, numbers read well.

use crate::cli_support::{fails, json, num, ok, rjpeg, run, s, t420};
use photonlab_io::flir_meta::{parse_fff_directory, RECORD_CAMERA_INFO};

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

/// The T420 frame with the f32 at `offset` of its camera-info record replaced (offsets of
/// `flir_meta::camera_info`: 32 emissivity, 36 distance, 40 reflected temperature in K,
/// 88 Planck R1).
fn forged_t420(offset: usize, value: f32) -> Vec<u8> {
    let mut bytes = std::fs::read(t420()).expect("test step");
    let dir = parse_fff_directory(&t420(), &bytes).expect("test step");
    assert!(!dir.big_endian);
    let r = dir.find(RECORD_CAMERA_INFO).expect("test step");
    bytes[r.offset + offset..r.offset + offset + 4].copy_from_slice(&value.to_le_bytes());
    bytes
}

const EMISSIVITY: usize = 32;
const DISTANCE: usize = 36;
const REFLECTED_KELVIN: usize = 40;
const PLANCK_R1: usize = 88;

#[test]
fn a_bad_calibration_value_names_the_file_the_field_and_the_remedy() {
    let d = tempfile::tempdir().expect("test step");
    let out = d.path().join("t.tiff");
    for (name, offset, value, field, remedy) in [
        (
            "r1.fff",
            PLANCK_R1,
            0.0,
            "planck_r1",
            "cannot be overridden",
        ),
        (
            "e0.fff",
            EMISSIVITY,
            0.0,
            "emissivity",
            "override it with --emissivity",
        ),
        (
            "far.fff",
            DISTANCE,
            50_000.0,
            "object_distance",
            "override it with --distance",
        ),
        (
            "hot.fff",
            REFLECTED_KELVIN,
            2273.15,
            "reflected_temperature",
            "override it with --reflected",
        ),
    ] {
        let f = d.path().join(name);
        std::fs::write(&f, forged_t420(offset, value)).expect("test step");
        for cmd in [
            vec!["ir", "temperature", "--input", s(&f), "--out", s(&out)],
            vec![
                "nuc",
                "mire",
                "--temperature",
                "--input",
                s(&f),
                "--out",
                s(&out),
            ],
        ] {
            let e = fails(&cmd, 2);
            assert!(
                e.contains("--input")
                    && e.contains(name)
                    && e.contains(field)
                    && e.contains(remedy),
                "{cmd:?}: {e}"
            );
            // Never a flag that does not exist.
            for wrong in [
                "--planck",
                "--calibration",
                "--object-distance",
                "--reflected-temperature",
            ] {
                assert!(!e.contains(wrong), "{e}");
            }
            assert_eq!(e.lines().count(), 1, "{e}");
        }
    }
    assert!(!out.exists());
    // The override the message names is the remedy.
    let f = d.path().join("e0.fff");
    ok(&[
        "ir",
        "temperature",
        "--input",
        s(&f),
        "--out",
        s(&out),
        "--emissivity",
        "0.9",
    ]);
}

#[test]
fn a_bad_calibration_in_a_sequence_names_the_frame() {
    let d = tempfile::tempdir().expect("test step");
    let seq = d.path().join("flight.seq");
    let plain = std::fs::read(t420()).expect("test step");
    std::fs::write(
        &seq,
        [plain.clone(), forged_t420(EMISSIVITY, 0.0), plain].concat(),
    )
    .expect("test step");
    let out = d.path().join("t.tiff");
    for cmd in [
        vec!["ir", "temperature", "--input", s(&seq), "--out", s(&out)],
        vec![
            "nuc",
            "video",
            "--temperature",
            "--window",
            "1",
            "--input",
            s(&seq),
            "--out",
            s(&out),
        ],
    ] {
        let e = fails(&cmd, 2);
        assert!(
            e.contains("--input")
                && e.contains("flight.seq frame 1")
                && e.contains("emissivity is 0")
                && e.contains("override it with --emissivity"),
            "{cmd:?}: {e}"
        );
        assert_eq!(e.lines().count(), 1, "{e}");
    }
}

#[test]
fn an_override_the_model_cannot_use_names_the_flag_as_spelled() {
    let d = tempfile::tempdir().expect("test step");
    let out = d.path().join("t.tiff");
    let input = t420();
    let base = ["ir", "temperature", "--input", s(&input), "--out", s(&out)];
    for (extra, flag, why) in [
        (
            vec!["--distance", "50000"],
            "invalid --distance: 50000 m",
            "not positive",
        ),
        (
            vec!["--distance", "50000", "--humidity", "0.9"],
            "invalid --distance: 50000 m",
            "use a shorter --distance or a lower --humidity",
        ),
        (
            vec!["--reflected", "2000"],
            "invalid --reflected: 2000 °C",
            "every pixel",
        ),
    ] {
        let e = fails(&[&base[..], &extra[..]].concat(), 2);
        assert!(e.contains(flag) && e.contains(why), "{extra:?}: {e}");
        assert!(
            !e.contains("--object-distance") && !e.contains("at 0 m"),
            "{e}"
        );
        assert_eq!(e.lines().count(), 1, "{e}");
    }
    let e = fails(
        &[
            "nuc",
            "mire",
            "--temperature",
            "--reflected",
            "2000",
            "--input",
            s(&input),
            "--out",
            s(&out),
        ],
        2,
    );
    assert!(
        e.contains("invalid --reflected: 2000 °C") && e.contains("every pixel"),
        "{e}"
    );
    assert!(!out.exists());
}

/// The `[lo, hi]` range `ir temperature --help` states for `flag`.
fn help_range(help: &str, flag: &str) -> (f64, f64) {
    let line = help
        .lines()
        .find(|l| l.trim_start().starts_with(&format!("{flag} ")))
        .unwrap_or_else(|| panic!("{flag} is not in --help"));
    let at = line
        .find(", in [")
        .unwrap_or_else(|| panic!("no range for {flag}: {line}"));
    let rest = &line[at + 6..];
    let inner = &rest[..rest.find(']').expect("a closing bracket")];
    let (lo, hi) = inner.split_once(", ").expect("two ends");
    (lo.parse().expect("a number"), hi.parse().expect("a number"))
}

#[test]
fn every_override_range_in_help_is_what_is_accepted() {
    let help = ok(&["ir", "temperature", "--help"]);
    let input = t420();
    let d = tempfile::tempdir().expect("test step");
    let out = d.path().join("t.tiff");
    // Flags whose far end the T420 frame can use only with another value: 100 km of air
    // needs a dry atmosphere, a 2000 °C reflection an emissivity of 1.
    let context = |flag: &str, at_hi: bool| -> Vec<&'static str> {
        match (flag, at_hi) {
            ("--distance", true) => vec!["--humidity", "0"],
            ("--reflected", true) => vec!["--emissivity", "1"],
            _ => vec![],
        }
    };
    let flags = [
        "--emissivity",
        "--distance",
        "--reflected",
        "--atmosphere",
        "--humidity",
        "--window-temperature",
        "--window-transmission",
    ];
    for flag in flags {
        let (lo, hi) = help_range(&help, flag);
        for (end, at_hi) in [(lo, false), (hi, true)] {
            let inside = end.to_string();
            let mut args = vec!["ir", "temperature", "--input", s(&input), "--out", s(&out)];
            args.extend([flag, inside.as_str()]);
            args.extend(context(flag, at_hi));
            let v = json(&[&args[..], &["--json"]].concat());
            assert_eq!(num(&v["per_frame"][0], "undefined_pixels"), 0.0, "{args:?}");
            let step = end.abs().max(1.0) * 1e-6;
            let outside = if at_hi { end + step } else { end - step }.to_string();
            let e = fails(
                &[
                    "ir",
                    "temperature",
                    "--input",
                    s(&t420()),
                    "--out",
                    s(&out),
                    flag,
                    &outside,
                ],
                2,
            );
            assert!(e.contains(&format!("invalid {flag} {outside}")), "{e}");
        }
    }
    // The same ranges are the library's, which Python's keyword arguments meet.
    use photonlab_io::radiometry as r;
    for (flag, range) in [
        ("--emissivity", r::EMISSIVITY_RANGE),
        ("--distance", r::DISTANCE_RANGE),
        ("--reflected", r::TEMPERATURE_RANGE),
        ("--atmosphere", r::ATMOSPHERE_RANGE),
        ("--humidity", r::HUMIDITY_RANGE),
        ("--window-temperature", r::TEMPERATURE_RANGE),
        ("--window-transmission", r::WINDOW_TRANSMISSION_RANGE),
    ] {
        assert_eq!(help_range(&help, flag), range, "{flag}");
    }
}

#[test]
fn text_summaries_state_the_undefined_pixels() {
    let d = tempfile::tempdir().expect("test step");
    let out = d.path().join("t.tiff");
    // A reflection of 460 °C outshines the coldest parts of the T420 scene, not all of it.
    let hot = ["--reflected", "460"];
    let input = t420();
    let text = ok(&[
        &["ir", "temperature", "--input", s(&input), "--out", s(&out)][..],
        &hot,
    ]
    .concat());
    assert!(text.contains("undefined pixels"), "{text}");
    let text = ok(&[
        &[
            "nuc",
            "mire",
            "--temperature",
            "--input",
            s(&input),
            "--out",
            s(&out),
        ][..],
        &hot,
    ]
    .concat());
    assert!(text.contains("undefined pixels"), "{text}");
    let seq = d.path().join("f.seq");
    let plain = std::fs::read(t420()).expect("test step");
    std::fs::write(&seq, [plain.clone(), plain].concat()).expect("test step");
    let args = [
        "nuc",
        "video",
        "--temperature",
        "--window",
        "1",
        "--input",
        s(&seq),
        "--out",
        s(&out),
    ];
    let text = ok(&[&args[..], &hot].concat());
    assert!(
        text.contains("undefined pixels") && text.contains("in 2 of 2 frames"),
        "{text}"
    );
    // None undefined: nothing said.
    let text = ok(&args);
    assert!(!text.contains("undefined"), "{text}");
}

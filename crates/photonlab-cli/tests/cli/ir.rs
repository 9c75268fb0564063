//! `photonlab ir info|temperature`, `nuc mire|admire --temperature` and folder inputs:
//! FLIR files, temperatures and folder runs.

use crate::cli_support::{asset_path as asset, fails, json, num, ok, rjpeg, run, s, t420};
use photonlab_core::Image;
use photonlab_io::flir::read_flir;
use photonlab_io::flir_meta::{
    build_fff, parse_fff_directory, FffRecordData, RECORD_CAMERA_INFO, RECORD_RAW,
};
use photonlab_io::radiometry::{counts_to_temperature, TemperatureOptions};
use photonlab_io::{read_image, read_image_page};
use photonlab_nuc::{mire, MireConfig};
use std::path::{Path, PathBuf};

/// The T420 frame with the emissivity of its camera-info record replaced (a `.seq` whose
/// frames carry different calibrations).
fn t420_with_emissivity(e: f32) -> Vec<u8> {
    let mut bytes = std::fs::read(t420()).expect("test step");
    let dir = parse_fff_directory(&t420(), &bytes).expect("test step");
    assert!(!dir.big_endian);
    let r = dir.find(RECORD_CAMERA_INFO).expect("test step");
    // Camera-info offset 32: emissivity, f32 in the file's byte order (docs/formats.md).
    bytes[r.offset + 32..r.offset + 36].copy_from_slice(&e.to_le_bytes());
    bytes
}

/// An FFF with the T420's raw record and no camera-info record: counts, no calibration.
fn uncalibrated_fff() -> Vec<u8> {
    let bytes = std::fs::read(t420()).expect("test step");
    let dir = parse_fff_directory(&t420(), &bytes).expect("test step");
    let raw = dir.find(RECORD_RAW).expect("test step");
    build_fff(
        "photonlab",
        false,
        &[FffRecordData {
            record_type: RECORD_RAW,
            subtype: raw.subtype,
            version: raw.version,
            data: dir.data(&bytes, raw).to_vec(),
        }],
    )
    .expect("test step")
}

fn max_diff(a: &Image, b: &Image) -> f32 {
    assert_eq!((a.width(), a.height()), (b.width(), b.height()));
    a.plane(0)
        .iter()
        .zip(b.plane(0))
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max)
}

#[test]
fn info_reports_calibration_camera_and_date_of_fff_and_rjpeg() {
    for input in [t420(), rjpeg()] {
        let v = json(&["ir", "info", "--input", s(&input), "--json"]);
        assert_eq!(v["width"], 320);
        assert_eq!(v["height"], 240);
        assert_eq!(v["frames"], 1);
        let cam = &v["camera"];
        assert_eq!(cam["camera_model"], "FLIR T420 (with SC");
        assert_eq!(cam["lens_model"], "FOL10");
        assert_eq!(
            cam["date_time_original"]["iso8601"],
            "2024-08-23T14:29:24.092+00:00"
        );
        let cal = &cam["calibration"];
        assert_eq!(num(cal, "planck_o"), -5588.0);
        assert!((num(cal, "emissivity") - 0.95).abs() < 1e-6);
        for k in [
            "planck_r1",
            "planck_r2",
            "planck_b",
            "planck_f",
            "object_distance",
            "reflected_temperature",
            "atmospheric_temperature",
            "relative_humidity",
            "ir_window_temperature",
            "ir_window_transmission",
            "atmospheric_trans_alpha1",
            "atmospheric_trans_alpha2",
            "atmospheric_trans_beta1",
            "atmospheric_trans_beta2",
            "atmospheric_trans_x",
        ] {
            assert!(cal[k].is_number(), "{k} missing in {cal}");
        }
        assert_eq!(num(&v, "counts_min"), 17899.0);
        assert_eq!(num(&v, "counts_max"), 19192.0);
    }
    let v = json(&["ir", "info", "--input", s(&rjpeg()), "--json"]);
    assert_eq!(v["container"], "radiometric_jpeg");
    let text = ok(&["ir", "info", "--input", s(&t420())]);
    assert!(
        text.contains("Planck R1") && text.contains("FOL10"),
        "{text}"
    );
}

#[test]
fn temperature_writes_the_library_temperatures_as_float_tiff() {
    let d = tempfile::tempdir().expect("test step");
    let out = d.path().join("t.tiff");
    let v = json(&[
        "ir",
        "temperature",
        "--input",
        s(&t420()),
        "--out",
        s(&out),
        "--json",
    ]);
    let written = read_image(&out).expect("test step");
    assert_eq!(written.format, photonlab_core::SampleFormat::F32);
    let f = read_flir(&t420()).expect("test step");
    let want = counts_to_temperature(
        &f.counts,
        f.calibration().expect("test step"),
        &TemperatureOptions::default(),
    )
    .expect("test step");
    assert_eq!(max_diff(&written.image, &want.image), 0.0);
    let frame = &v["per_frame"][0];
    assert_eq!(frame["unit"], "C");
    assert!((num(frame, "min") - 22.942).abs() < 2e-3, "{frame}");
    assert!((num(frame, "max") - 29.497).abs() < 2e-3, "{frame}");
    assert_eq!(frame["parameters"]["overridden"], serde_json::json!([]));
    // The R-JPEG of the same frame gives the same temperatures.
    let out2 = d.path().join("j.tiff");
    ok(&[
        "ir",
        "temperature",
        "--input",
        s(&rjpeg()),
        "--out",
        s(&out2),
    ]);
    assert_eq!(
        max_diff(&read_image(&out2).expect("test step").image, &want.image),
        0.0
    );
}

#[test]
fn overrides_and_units_are_applied_and_reported() {
    let d = tempfile::tempdir().expect("test step");
    let (c, k, f) = (
        d.path().join("c.tiff"),
        d.path().join("k.tiff"),
        d.path().join("f.tiff"),
    );
    let flags = [
        "--emissivity",
        "0.8",
        "--distance",
        "30",
        "--humidity",
        "0.9",
        "--atmosphere",
        "30",
        "--reflected",
        "10",
    ];
    let input = t420();
    let run_unit = |out: &Path, unit: &str| {
        let mut args = vec![
            "ir",
            "temperature",
            "--input",
            s(&input),
            "--out",
            s(out),
            "--unit",
            unit,
            "--json",
        ];
        args.extend(flags);
        json(&args)
    };
    let v = run_unit(&c, "C");
    run_unit(&k, "K");
    run_unit(&f, "F");
    let p = &v["per_frame"][0]["parameters"];
    assert_eq!(num(p, "emissivity"), 0.8);
    assert_eq!(num(p, "object_distance"), 30.0);
    assert_eq!(num(p, "relative_humidity"), 0.9);
    assert_eq!(num(p, "atmospheric_temperature"), 30.0);
    assert_eq!(num(p, "reflected_temperature"), 10.0);
    assert!(num(p, "atmospheric_transmission") < 1.0);
    assert_eq!(
        p["overridden"],
        serde_json::json!([
            "emissivity",
            "object_distance",
            "reflected_temperature",
            "atmospheric_temperature",
            "relative_humidity"
        ])
    );
    let (ic, ik, if_) = (
        read_image(&c).expect("test step").image,
        read_image(&k).expect("test step").image,
        read_image(&f).expect("test step").image,
    );
    for i in 0..ic.plane(0).len() {
        let (tc, tk, tf) = (ic.plane(0)[i], ik.plane(0)[i], if_.plane(0)[i]);
        assert!((tk - 273.15 - tc).abs() < 1e-3, "{tk} K vs {tc} C");
        assert!((tf - (tc * 1.8 + 32.0)).abs() < 1e-3, "{tf} F vs {tc} C");
    }
    // Against the library with the same overrides.
    let file = read_flir(&t420()).expect("test step");
    let opts = TemperatureOptions {
        emissivity: Some(0.8),
        object_distance: Some(30.0),
        relative_humidity: Some(0.9),
        atmospheric_temperature: Some(30.0),
        reflected_temperature: Some(10.0),
        ..Default::default()
    };
    let want = counts_to_temperature(&file.counts, file.calibration().expect("test step"), &opts)
        .expect("test step");
    assert_eq!(max_diff(&ic, &want.image), 0.0);
    // And the default differs: the overrides are not ignored.
    let plain = counts_to_temperature(
        &file.counts,
        file.calibration().expect("test step"),
        &TemperatureOptions::default(),
    )
    .expect("test step");
    assert!(max_diff(&ic, &plain.image) > 0.5);
}

#[test]
fn a_seq_becomes_a_multi_page_tiff_with_per_frame_calibration() {
    let d = tempfile::tempdir().expect("test step");
    let seq = d.path().join("flight.seq");
    let half = t420_with_emissivity(0.5);
    std::fs::write(
        &seq,
        [std::fs::read(t420()).expect("test step"), half.clone()].concat(),
    )
    .expect("test step");
    let out = d.path().join("flight.tiff");
    let v = json(&[
        "ir",
        "temperature",
        "--input",
        s(&seq),
        "--out",
        s(&out),
        "--json",
    ]);
    assert_eq!(v["frames"], 2);
    assert!((num(&v["per_frame"][0]["parameters"], "emissivity") - 0.95).abs() < 1e-6);
    assert_eq!(num(&v["per_frame"][1]["parameters"], "emissivity"), 0.5);
    let p0 = read_image_page(&out, 0).expect("test step").image;
    let p1 = read_image_page(&out, 1).expect("test step").image;
    let single = d.path().join("half.fff");
    std::fs::write(&single, &half).expect("test step");
    let f = read_flir(&single).expect("test step");
    let want1 = counts_to_temperature(
        &f.counts,
        f.calibration().expect("test step"),
        &TemperatureOptions::default(),
    )
    .expect("test step");
    assert_eq!(max_diff(&p1, &want1.image), 0.0);
    // Emissivity 0.5 makes the same counts a hotter object.
    assert!(max_diff(&p0, &p1) > 1.0);
    let e = fails(
        &[
            "ir",
            "temperature",
            "--input",
            s(&seq),
            "--out",
            s(&d.path().join("x.raw")),
        ],
        2,
    );
    assert!(e.contains("multi-page"), "{e}");
}

#[test]
fn a_missing_flir_input_exits_2_naming_the_flag() {
    let d = tempfile::tempdir().expect("test step");
    let out = d.path().join("t.tiff");
    for (cmd, missing) in [
        (vec!["ir", "info"], "gone.fff"),
        (vec!["ir", "temperature"], "gone.fff"),
        (vec!["ir", "temperature"], "gone.seq"),
        (vec!["nuc", "mire", "--temperature"], "gone.jpg"),
    ] {
        let p = d.path().join(missing);
        let mut args = cmd.clone();
        args.extend(["--input", s(&p)]);
        if cmd[1] != "info" {
            args.extend(["--out", s(&out)]);
        }
        let e = fails(&args, 2);
        assert!(e.contains("--input") && e.contains(missing), "{e}");
        assert_eq!(e.lines().count(), 1, "{e}");
    }
    assert!(!out.exists());
}

#[test]
fn files_without_calibration_are_refused_with_exit_2() {
    let d = tempfile::tempdir().expect("test step");
    let bare = d.path().join("bare.fff");
    std::fs::write(&bare, uncalibrated_fff()).expect("test step");
    let out = d.path().join("t.tiff");
    for cmd in [
        vec!["ir", "temperature", "--input", s(&bare), "--out", s(&out)],
        vec![
            "nuc",
            "mire",
            "--input",
            s(&bare),
            "--temperature",
            "--out",
            s(&out),
        ],
    ] {
        let e = fails(&cmd, 2);
        assert!(
            e.contains("--input") && e.contains("no radiometric calibration"),
            "{e}"
        );
        assert_eq!(e.lines().count(), 1, "{e}");
    }
    assert!(!out.exists());
    let png = asset("infrared/megawave_infrared.png");
    let e = fails(
        &["ir", "temperature", "--input", s(&png), "--out", s(&out)],
        2,
    );
    assert!(e.contains("calibration"), "{e}");
    // Counts alone are still fine for `ir info` and for NUC without --temperature.
    let v = json(&["ir", "info", "--input", s(&bare), "--json"]);
    assert!(v["camera"].is_null());
    ok(&["nuc", "mire", "--input", s(&bare), "--out", s(&out)]);
}

#[test]
fn bad_radiometric_flags_name_the_flag() {
    let d = tempfile::tempdir().expect("test step");
    let out = d.path().join("t.tiff");
    let input = t420();
    let base = ["ir", "temperature", "--input", s(&input), "--out", s(&out)];
    for (flag, value) in [
        ("--emissivity", "0"),
        ("--emissivity", "1.5"),
        ("--humidity", "50"),
        ("--distance", "-1"),
        ("--unit", "R"),
    ] {
        let mut args = base.to_vec();
        args.extend([flag, value]);
        let e = fails(&args, 2);
        assert!(e.contains(flag) && e.contains(value), "{flag} {value}: {e}");
    }
    let e = fails(
        &[
            "nuc",
            "mire",
            "--input",
            s(&t420()),
            "--emissivity",
            "0.9",
            "--out",
            s(&out),
        ],
        2,
    );
    assert!(
        e.contains("--emissivity") && e.contains("--temperature"),
        "{e}"
    );
    let e = fails(&[&base[..], &["--jobs", "2"]].concat(), 2);
    assert!(e.contains("--jobs"), "{e}");
}

#[test]
fn nuc_temperature_corrects_counts_then_converts() {
    let d = tempfile::tempdir().expect("test step");
    let out = d.path().join("m.tiff");
    let v = json(&[
        "nuc",
        "mire",
        "--input",
        s(&t420()),
        "--temperature",
        "--out",
        s(&out),
        "--json",
    ]);
    assert_eq!(v["method"], "mire");
    assert_eq!(v["temperature"]["unit"], "C");
    let f = read_flir(&t420()).expect("test step");
    let cal = f.calibration().expect("test step");
    let corrected = mire(&f.counts, &MireConfig::default()).expect("test step");
    let want = counts_to_temperature(&corrected.image, cal, &TemperatureOptions::default())
        .expect("test step");
    let got = read_image(&out).expect("test step").image;
    assert_eq!(max_diff(&got, &want.image), 0.0);
    // Not the same as destriping temperatures.
    let t =
        counts_to_temperature(&f.counts, cal, &TemperatureOptions::default()).expect("test step");
    let wrong = mire(&t.image, &MireConfig::default()).expect("test step");
    assert!(max_diff(&got, &wrong.image) > 0.0);
    // ADMIRE too, with an override, from the R-JPEG.
    let out = d.path().join("a.tiff");
    let v = json(&[
        "nuc",
        "admire",
        "--input",
        s(&rjpeg()),
        "--temperature",
        "--unit",
        "K",
        "--emissivity",
        "0.9",
        "--no-denoise",
        "--out",
        s(&out),
        "--json",
    ]);
    assert_eq!(num(&v["temperature"]["parameters"], "emissivity"), 0.9);
    assert!(num(&v["temperature"], "min") > 273.0);
    let e = fails(
        &[
            "nuc",
            "mire",
            "--input",
            s(&t420()),
            "--temperature",
            "--out",
            s(&d.path().join("m.png")),
        ],
        2,
    );
    assert!(e.contains("--out"), "{e}");
}

/// A folder of inputs: two FLIR frames, the R-JPEG, a PNG, and a damaged PNG.
fn folder(d: &Path) -> PathBuf {
    let dir = d.join("in");
    std::fs::create_dir(&dir).expect("test step");
    std::fs::copy(t420(), dir.join("a.fff")).expect("test step");
    std::fs::write(dir.join("b.fff"), t420_with_emissivity(0.7)).expect("test step");
    std::fs::copy(rjpeg(), dir.join("c.jpg")).expect("test step");
    std::fs::copy(asset("infrared/megawave_infrared.png"), dir.join("d.png")).expect("test step");
    std::fs::write(dir.join("e.png"), b"not a png").expect("test step");
    std::fs::write(dir.join("notes.txt"), b"ignored").expect("test step");
    dir
}

/// The outputs in `dir` (its visible files: not the `.photonlab-output` marker).
fn read_all(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .expect("test step")
        .filter(|e| {
            let e = e.as_ref().expect("test step");
            !e.file_name().to_string_lossy().starts_with('.')
        })
        .map(|e| {
            let e = e.expect("test step");
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).expect("test step"),
            )
        })
        .collect();
    v.sort();
    v
}

#[test]
fn a_folder_batch_equals_one_by_one_whatever_the_jobs() {
    let d = tempfile::tempdir().expect("test step");
    let input = folder(d.path());
    let (o1, o2) = (d.path().join("o1"), d.path().join("o2"));
    let mut lines = Vec::new();
    for (out, jobs) in [(&o1, "1"), (&o2, "3")] {
        let r = run(&[
            "nuc",
            "mire",
            "--input",
            s(&input),
            "--out",
            s(out),
            "--jobs",
            jobs,
            "--json",
        ]);
        assert_eq!(r.status.code(), Some(1));
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(
            err.contains("4 done, 1 failed") && err.contains("e.png"),
            "{err}"
        );
        assert_eq!(err.lines().count(), 1, "{err}");
        lines = String::from_utf8(r.stdout)
            .expect("test step")
            .lines()
            .map(|l| serde_json::from_str::<serde_json::Value>(l).expect("test step"))
            .collect::<Vec<_>>();
    }
    assert_eq!(read_all(&o1), read_all(&o2));
    let names: Vec<String> = read_all(&o1).into_iter().map(|(n, _)| n).collect();
    assert_eq!(names, ["a.tiff", "b.tiff", "c.tiff", "d.png"]);
    // One JSON line per file, in input order.
    let inputs: Vec<&str> = lines
        .iter()
        .map(|l| l["input"].as_str().expect("test step"))
        .collect();
    assert_eq!(inputs.len(), 5);
    assert!(inputs[0].ends_with("a.fff") && inputs[4].ends_with("e.png"));
    assert_eq!(lines[4]["status"], "failed");
    assert_eq!(lines[0]["result"]["method"], "mire");
    // Each output is the single-file command's.
    for (inp, name) in [("a.fff", "a.tiff"), ("c.jpg", "c.tiff"), ("d.png", "d.png")] {
        let single = d.path().join(format!("single_{name}"));
        ok(&[
            "nuc",
            "mire",
            "--input",
            s(&input.join(inp)),
            "--out",
            s(&single),
        ]);
        assert_eq!(
            std::fs::read(&single).expect("test step"),
            std::fs::read(o1.join(name)).expect("test step"),
            "{inp}"
        );
    }
    // The input depth is kept: the PNG stays a PNG of the same depth.
    let dpng = read_image(&o1.join("d.png")).expect("test step");
    let src = read_image(&input.join("d.png")).expect("test step");
    assert_eq!(dpng.format, src.format);
}

#[test]
fn skip_existing_resumes_and_inputs_are_never_overwritten() {
    let d = tempfile::tempdir().expect("test step");
    let input = folder(d.path());
    std::fs::remove_file(input.join("e.png")).expect("test step");
    let out = d.path().join("out");
    std::fs::create_dir(&out).expect("test step");
    // A previous run's folder: marked as photonlab's, so a batch may write into it.
    std::fs::write(out.join(".photonlab-output"), b"").expect("test step");
    std::fs::write(out.join("a.tiff"), b"previous run").expect("test step");
    let stdout = ok(&[
        "nuc",
        "tvline",
        "--input",
        s(&input),
        "--out",
        s(&out),
        "--skip-existing",
        "--json",
    ]);
    let lines: Vec<serde_json::Value> = stdout
        .lines()
        .map(|l| serde_json::from_str(l).expect("test step"))
        .collect();
    assert_eq!(lines.len(), 4);
    assert_eq!(lines[0]["status"], "skipped");
    assert_eq!(lines[1]["status"], "done");
    assert_eq!(
        std::fs::read(out.join("a.tiff")).expect("test step"),
        b"previous run"
    );
    // Without --skip-existing the output is replaced.
    ok(&["nuc", "tvline", "--input", s(&input), "--out", s(&out)]);
    assert_ne!(
        std::fs::read(out.join("a.tiff")).expect("test step"),
        b"previous run"
    );
    // Writing into the input folder with the inputs' own format would overwrite them.
    let before = read_all(&input);
    let e = fails(
        &[
            "nuc",
            "tvline",
            "--input",
            s(&input.join("*.png")),
            "--out",
            s(&input),
        ],
        2,
    );
    assert!(e.contains("never overwrites an input"), "{e}");
    assert_eq!(read_all(&input), before);
    // --out must be a directory; a pattern picks files.
    let e = fails(
        &[
            "nuc",
            "tvline",
            "--input",
            s(&input),
            "--out",
            s(&input.join("a.fff")),
        ],
        2,
    );
    assert!(e.contains("--out") && e.contains("directory"), "{e}");
    let g = d.path().join("g");
    let stdout = ok(&[
        "nuc",
        "tvline",
        "--input",
        s(&input.join("?.fff")),
        "--out",
        s(&g),
        "--format",
        "png",
    ]);
    assert!(stdout.contains("2 done, 0 failed"), "{stdout}");
    let names: Vec<String> = read_all(&g).into_iter().map(|(n, _)| n).collect();
    assert_eq!(names, ["a.png", "b.png"]);
}

#[test]
fn ir_temperature_and_denoise_take_folders() {
    let d = tempfile::tempdir().expect("test step");
    let input = folder(d.path());
    let out = d.path().join("t");
    let r = run(&[
        "ir",
        "temperature",
        "--input",
        s(&input),
        "--out",
        s(&out),
        "--json",
    ]);
    // .png files are not FLIR files: only .fff/.jpg/.seq are collected.
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let names: Vec<String> = read_all(&out).into_iter().map(|(n, _)| n).collect();
    assert_eq!(names, ["a.tiff", "b.tiff", "c.tiff"]);
    let lines: Vec<serde_json::Value> = String::from_utf8(r.stdout)
        .expect("test step")
        .lines()
        .map(|l| serde_json::from_str(l).expect("test step"))
        .collect();
    // Each file with its own calibration.
    assert!(
        (num(
            &lines[1]["result"]["per_frame"][0]["parameters"],
            "emissivity"
        ) - 0.7)
            .abs()
            < 1e-6
    );
    let single = d.path().join("b.tiff");
    ok(&[
        "ir",
        "temperature",
        "--input",
        s(&input.join("b.fff")),
        "--out",
        s(&single),
    ]);
    assert_eq!(
        std::fs::read(&single).expect("test step"),
        std::fs::read(out.join("b.tiff")).expect("test step")
    );
    // denoise dct: estimated sigma per file, same as one by one.
    let dn = d.path().join("dn");
    let r = run(&[
        "denoise",
        "dct",
        "--input",
        s(&input.join("*.png")),
        "--out",
        s(&dn),
        "--jobs",
        "2",
    ]);
    assert_eq!(r.status.code(), Some(1), "e.png is damaged");
    let single = d.path().join("d.png");
    ok(&[
        "denoise",
        "dct",
        "--input",
        s(&input.join("d.png")),
        "--out",
        s(&single),
    ]);
    assert_eq!(
        std::fs::read(&single).expect("test step"),
        std::fs::read(dn.join("d.png")).expect("test step")
    );
}

#[test]
fn nuc_video_temperature_converts_each_corrected_frame_with_its_calibration() {
    let d = tempfile::tempdir().expect("test step");
    let seq = d.path().join("f.seq");
    let plain = std::fs::read(t420()).expect("test step");
    std::fs::write(
        &seq,
        [plain.clone(), t420_with_emissivity(0.6), plain].concat(),
    )
    .expect("test step");
    let (temps, counts) = (d.path().join("t.tiff"), d.path().join("c.tiff"));
    let v = json(&[
        "nuc",
        "video",
        "--input",
        s(&seq),
        "--temperature",
        "--window",
        "1",
        "--out",
        s(&temps),
        "--json",
    ]);
    let e: Vec<f64> = v["temperature"]["per_frame"]
        .as_array()
        .expect("test step")
        .iter()
        .map(|p| (num(p, "emissivity") * 1e6).round() / 1e6)
        .collect();
    assert_eq!(e, vec![0.95, 0.6, 0.95]);
    // The same correction written as (rounded) counts, converted here: equal within the
    // rounding of the counts (half a count is a few mK).
    ok(&[
        "nuc",
        "video",
        "--input",
        s(&seq),
        "--window",
        "1",
        "--out",
        s(&counts),
    ]);
    let file = read_flir(&t420()).expect("test step");
    for (k, emissivity) in [(0usize, None), (1, Some(0.6)), (2, None)] {
        let got = read_image_page(&temps, k).expect("test step");
        assert_eq!(got.format, photonlab_core::SampleFormat::F32);
        let c = read_image_page(&counts, k).expect("test step").image;
        let opts = TemperatureOptions {
            emissivity,
            ..Default::default()
        };
        let want = counts_to_temperature(&c, file.calibration().expect("test step"), &opts)
            .expect("test step");
        let diff = max_diff(&got.image, &want.image);
        assert!(diff < 0.01, "frame {k}: {diff} C");
    }
    let e = fails(
        &[
            "nuc",
            "video",
            "--input",
            s(&t420()),
            "--temperature",
            "--out",
            s(&d.path().join("x.tiff")),
        ],
        2,
    );
    assert!(e.contains(".seq"), "{e}");
}

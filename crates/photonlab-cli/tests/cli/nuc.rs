//! `photonlab nuc mire|admire|tvline|colstats|simulate` and `photonlab denoise dct` (issue 6).

use crate::cli_support::{fails, json, num, ok};
use photonlab_core::io::{read_image, write_image};
use photonlab_core::{Image, SampleFormat};
use std::path::{Path, PathBuf};

fn asset(rel: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets")
        .join(rel)
        .to_string_lossy()
        .into_owned()
}

fn tmp(dir: &tempfile::TempDir, name: &str) -> PathBuf {
    dir.path().join(name)
}

fn s(p: &Path) -> &str {
    p.to_str().expect("UTF-8 path")
}

#[test]
fn mire_on_the_flir_frame_keeps_16_bits_and_reports_the_scan() {
    let d = tempfile::tempdir().unwrap();
    let (out, view) = (tmp(&d, "m.png"), tmp(&d, "view.png"));
    let v = json(&[
        "nuc",
        "mire",
        "--input",
        &asset("infrared/flir_t420.fff"),
        "--out",
        s(&out),
        "--display",
        s(&view),
        "--json",
    ]);
    for k in [
        "s_star",
        "tv_before",
        "tv_after",
        "tv_by_s",
        "axis",
        "width",
        "height",
    ] {
        assert!(v.get(k).is_some(), "missing {k} in {v}");
    }
    assert_eq!(v["axis"], "columns");
    assert_eq!((num(&v, "width"), num(&v, "height")), (320.0, 240.0));
    let scan = v["tv_by_s"].as_array().unwrap();
    assert_eq!(scan.len(), 17);
    assert_eq!(scan[0][0].as_f64(), Some(0.0));
    assert!(num(&v, "tv_after") <= num(&v, "tv_before"));
    let written = read_image(&out).unwrap();
    assert_eq!(written.format, SampleFormat::U16);
    let (lo, hi) = written.image.min_max();
    assert!(
        lo >= 17899.0 && hi <= 19192.0,
        "output rescaled: {lo}..{hi}"
    );
    let shown = read_image(&view).unwrap();
    assert_eq!(shown.format, SampleFormat::U8);
    assert_eq!(shown.image.min_max(), (0.0, 255.0));
}

#[test]
fn rows_axis_on_the_megawave_image_and_a_fixed_scale() {
    let d = tempfile::tempdir().unwrap();
    let out = tmp(&d, "mw.png");
    let v = json(&[
        "nuc",
        "mire",
        "--input",
        &asset("infrared/megawave_infrared.img"),
        "--axis",
        "rows",
        "--out",
        s(&out),
        "--json",
    ]);
    assert_eq!(v["axis"], "rows");
    // The README's figure for this image.
    assert_eq!(num(&v, "s_star"), 2.5);
    assert!(num(&v, "tv_after") < 0.9 * num(&v, "tv_before"));
    let v = json(&[
        "nuc",
        "mire",
        "--input",
        &asset("infrared/megawave_infrared.png"),
        "--axis",
        "rows",
        "--s",
        "2",
        "--out",
        s(&out),
        "--json",
    ]);
    assert_eq!(num(&v, "s_star"), 2.0);
    assert_eq!(v["tv_by_s"].as_array().unwrap().len(), 1);
    assert_eq!(read_image(&out).unwrap().format, SampleFormat::U8);
}

#[test]
fn admire_reports_sigma_and_the_patch_histogram() {
    let d = tempfile::tempdir().unwrap();
    let out = tmp(&d, "a.tiff");
    let v = json(&[
        "nuc",
        "admire",
        "--input",
        &asset("infrared/flir_t420.fff"),
        "--out",
        s(&out),
        "--json",
    ]);
    // σ̂ is the library's estimate (median |HH| / 0.6745 of the corrected frame), and the
    // frame is noisy: σ̂ well above zero.
    let frame = read_image(Path::new(&asset("infrared/flir_t420.fff")))
        .unwrap()
        .image;
    let lib = photonlab_nuc::admire(&frame, &photonlab_nuc::AdmireConfig::default()).unwrap();
    let sigma = lib.sigma.unwrap();
    assert!(
        (num(&v, "sigma") - sigma).abs() <= 1e-9 * sigma,
        "{v} vs {sigma}"
    );
    assert!(num(&v, "sigma") > 1.0, "{v}");
    assert_eq!(
        read_image(&out).unwrap().image.to_u16_interleaved(),
        lib.image.to_u16_interleaved()
    );
    let hist = v["s_histogram"].as_array().unwrap();
    assert_eq!(hist.len(), 17);
    let patches: f64 = hist.iter().map(|p| p[1].as_f64().unwrap()).sum();
    // Issue 17: the adaptive step's patches are strips as long as the columns, every
    // position across them (320 - patch + 1 with the CLI's --patch 8; issue 6 had 313 x 233
    // square 8x8 patches).
    assert_eq!(patches, (320 - 8 + 1) as f64);
    assert_eq!(read_image(&out).unwrap().format, SampleFormat::U16);
    let v = json(&[
        "nuc",
        "admire",
        "--input",
        &asset("infrared/flir_t420.fff"),
        "--out",
        s(&out),
        "--sigma",
        "3",
        "--stride",
        "4",
        "--float",
        "--json",
    ]);
    assert_eq!(num(&v, "sigma"), 3.0);
    assert_eq!(read_image(&out).unwrap().format, SampleFormat::F32);
}

#[test]
fn baselines_and_simulation_round_trip() {
    let d = tempfile::tempdir().unwrap();
    let (nu, truth) = (tmp(&d, "nu.png"), tmp(&d, "nu_truth.png"));
    let v = json(&[
        "nuc",
        "simulate",
        "--input",
        &asset("images/moon.png"),
        "--strength",
        "1.5",
        "--seed",
        "4",
        "--noise",
        "2",
        "--out",
        s(&nu),
        "--json",
    ]);
    assert_eq!(Path::new(v["truth"].as_str().unwrap()), truth);
    assert_eq!(
        read_image(&truth).unwrap().image,
        read_image(Path::new(&asset("images/moon.png")))
            .unwrap()
            .image
    );
    for method in ["tvline", "colstats", "mire"] {
        let out = tmp(&d, &format!("{method}.png"));
        let v = json(&["nuc", method, "--input", s(&nu), "--out", s(&out), "--json"]);
        assert!(num(&v, "tv_after") < num(&v, "tv_before"), "{method}: {v}");
    }
    // The same seed gives the same frame.
    let again = tmp(&d, "again.png");
    ok(&[
        "nuc",
        "simulate",
        "--input",
        &asset("images/moon.png"),
        "--strength",
        "1.5",
        "--seed",
        "4",
        "--noise",
        "2",
        "--out",
        s(&again),
    ]);
    assert_eq!(
        read_image(&again).unwrap().image,
        read_image(&nu).unwrap().image
    );
}

#[test]
fn raw_frames_in_and_out() {
    let d = tempfile::tempdir().unwrap();
    let (raw, out) = (tmp(&d, "f.raw"), tmp(&d, "o.raw"));
    let data: Vec<u8> = (0..40u16 * 30)
        .flat_map(|i| (1000 + i % 40 * 3 + i / 40).to_be_bytes())
        .collect();
    std::fs::write(&raw, &data).unwrap();
    let v = json(&[
        "nuc",
        "mire",
        "--input",
        s(&raw),
        "--raw",
        "40x30:u16be",
        "--out",
        s(&out),
        "--json",
    ]);
    assert_eq!((num(&v, "width"), num(&v, "height")), (40.0, 30.0));
    assert_eq!(std::fs::metadata(&out).unwrap().len(), 40 * 30 * 2);
    let err = fails(
        &[
            "nuc",
            "mire",
            "--input",
            s(&raw),
            "--raw",
            "40x31:u16be",
            "--out",
            s(&out),
        ],
        2,
    );
    assert!(
        err.contains("expected 2480 bytes") && err.lines().count() == 1,
        "{err}"
    );
    let err = fails(
        &[
            "nuc",
            "mire",
            "--input",
            s(&raw),
            "--raw",
            "40x30:u17",
            "--out",
            s(&out),
        ],
        2,
    );
    assert!(err.contains("u16le"), "{err}");
}

#[test]
fn bad_input_exits_2_with_one_line() {
    let d = tempfile::tempdir().unwrap();
    let out = tmp(&d, "o.tiff");
    // NaN in float data.
    let nan = tmp(&d, "nan.tiff");
    let mut v = vec![1.0f32; 12];
    v[5] = f32::NAN;
    write_image(&nan, &Image::grey(4, 3, v).unwrap(), SampleFormat::F32).unwrap();
    let err = fails(&["nuc", "mire", "--input", s(&nan), "--out", s(&out)], 2);
    assert!(err.contains("NaN"), "{err}");
    // One column.
    let one = tmp(&d, "one.tiff");
    write_image(
        &one,
        &Image::grey(1, 5, vec![1.0; 5]).unwrap(),
        SampleFormat::F32,
    )
    .unwrap();
    for cmd in ["mire", "admire", "tvline", "colstats"] {
        let err = fails(&["nuc", cmd, "--input", s(&one), "--out", s(&out)], 2);
        assert!(err.contains("at least 2 columns"), "{cmd}: {err}");
    }
    // Unreadable and truncated files.
    let junk = tmp(&d, "junk.fff");
    std::fs::write(&junk, b"FFF\0 not really").unwrap();
    let err = fails(&["nuc", "mire", "--input", s(&junk), "--out", s(&out)], 2);
    assert!(err.contains("FFF"), "{err}");
    let fff = std::fs::read(asset("infrared/flir_t420.fff")).unwrap();
    std::fs::write(&junk, &fff[..100_000]).unwrap();
    fails(&["nuc", "mire", "--input", s(&junk), "--out", s(&out)], 2);
    let img = std::fs::read(asset("infrared/megawave_infrared.img")).unwrap();
    let cut = tmp(&d, "cut.img");
    std::fs::write(&cut, &img[..5000]).unwrap();
    let err = fails(&["nuc", "mire", "--input", s(&cut), "--out", s(&out)], 2);
    assert!(err.contains("truncated"), "{err}");
    // Bad parameters.
    fails(
        &[
            "nuc",
            "mire",
            "--input",
            &asset("infrared/flir_t420.fff"),
            "--s",
            "-1",
            "--out",
            s(&out),
        ],
        2,
    );
    fails(
        &[
            "denoise",
            "dct",
            "--input",
            &asset("images/camera.png"),
            "--patch",
            "9",
            "--out",
            s(&out),
        ],
        2,
    );
    assert!(!out.exists(), "a failed run must not leave an output");
}

#[test]
fn denoise_dct_grey_and_colour() {
    let d = tempfile::tempdir().unwrap();
    let out = tmp(&d, "dn.png");
    let v = json(&[
        "denoise",
        "dct",
        "--sigma",
        "10",
        "--input",
        &asset("images/camera.png"),
        "--out",
        s(&out),
        "--json",
    ]);
    assert_eq!(num(&v, "threshold"), 30.0);
    assert_eq!(read_image(&out).unwrap().image.width(), 512);
    let v = json(&[
        "denoise",
        "dct",
        "--input",
        &asset("images/astronaut.png"),
        "--patch",
        "16",
        "--anisotropic",
        "2",
        "--out",
        s(&out),
        "--json",
    ]);
    assert_eq!(v["sigma_estimated"], true);
    assert_eq!(num(&v, "channels"), 3.0);
    assert_eq!(read_image(&out).unwrap().image.channels(), 3);
}

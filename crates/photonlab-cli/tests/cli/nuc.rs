//! `photonlab nuc mire|admire|tvline|colstats|simulate|sigma|stripes` and `photonlab denoise dct`:
//! single-frame NUC from the command line.

use crate::cli_support::{fails, json, num, ok};
use photonlab_core::{Image, SampleFormat};
use photonlab_io::{read_image, write_image};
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
    // The figure of docs/nuc/single-frame.md for this image.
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
    // Column-strip ADMIRE: the adaptive step's patches are strips 32 columns wide and as
    // long as the columns, every position across them (320 - 32 + 1; the 8x8 patch rule has
    // 313 x 233 square patches).
    assert_eq!(patches, (320 - 32 + 1) as f64);
    assert_eq!(v["rule"], "column-strip");
    assert_eq!(num(&v, "patch"), 32.0);
    assert_eq!(num(&v, "patch_along"), 240.0);
    assert_eq!(v["anchor"], "global");
    assert_eq!(num(&v, "margin"), photonlab_nuc::admire::DEFAULT_MARGIN);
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
    for (cmd, flag) in [("mire", "--coherence"), ("admire", "--scan-coherence")] {
        for bad in ["1", "-0.1", "nan"] {
            let err = fails(
                &[
                    "nuc",
                    cmd,
                    "--input",
                    &asset("infrared/flir_t420.fff"),
                    flag,
                    bad,
                    "--out",
                    s(&out),
                ],
                2,
            );
            assert!(
                err.contains(flag) && err.lines().count() == 1,
                "{cmd} {bad}: {err}"
            );
        }
    }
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

/// A grey f32 frame: `base(x, y)` plus Gaussian noise of standard deviation `sigma` (a fixed
/// generator, so the frame is the same on every run).
fn noisy_frame(w: usize, h: usize, sigma: f64, base: impl Fn(usize, usize) -> f64) -> Image {
    // splitmix64 uniforms, Box–Muller normals.
    let mut state = 17u64;
    let mut uniform = || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    let data = (0..w * h)
        .map(|i| {
            let (u1, u2) = (1.0 - uniform(), uniform());
            let n = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
            (base(i % w, i / w) + sigma * n) as f32
        })
        .collect();
    Image::grey(w, h, data).expect("a w x h frame")
}

#[test]
fn sigma_reports_the_library_estimate_and_reads_known_noise() {
    let d = tempfile::tempdir().unwrap();
    let input = tmp(&d, "noise.tiff");
    // σ = 3 on a ramp with strong column offsets: the stripes must not enter the estimate.
    let frame = noisy_frame(200, 160, 3.0, |x, y| {
        100.0 + 0.2 * y as f64 + 12.0 * ((x * 7919) % 13) as f64
    });
    write_image(&input, &frame, SampleFormat::F32).unwrap();
    let v = json(&["nuc", "sigma", "--input", s(&input), "--json"]);
    assert_eq!(v["method"], "sigma");
    let lib =
        photonlab_nuc::estimate_noise(&frame, &photonlab_nuc::NoiseConfig::default()).unwrap();
    assert_close(num(&v, "sigma"), lib.sigma);
    assert_eq!(num(&v, "patches"), lib.patches as f64);
    assert_eq!(num(&v, "selected"), lib.selected as f64);
    assert!((num(&v, "sigma") - 3.0).abs() < 0.15, "{v}");
    assert_close(
        num(&v, "sigma_mad"),
        photonlab_nuc::estimate_sigma_mad(&frame),
    );
    // Parameters reach the library.
    let v = json(&[
        "nuc",
        "sigma",
        "--input",
        s(&input),
        "--patch",
        "8",
        "--confidence",
        "0.99",
        "--json",
    ]);
    let cfg = photonlab_nuc::NoiseConfig {
        patch: 8,
        confidence: 0.99,
        ..photonlab_nuc::NoiseConfig::default()
    };
    let lib = photonlab_nuc::estimate_noise(&frame, &cfg).unwrap();
    assert_close(num(&v, "sigma"), lib.sigma);
    let text = ok(&["nuc", "sigma", "--input", s(&input)]);
    assert!(
        text.contains(&format!("{:.4}", lib_default(&frame))),
        "{text}"
    );
    for (args, flag) in [
        (vec!["--confidence", "2"], "--confidence"),
        (vec!["--patch", "2"], "--patch"),
        (vec!["--step", "0"], "--step"),
    ] {
        let mut a = vec!["nuc", "sigma", "--input", s(&input)];
        a.extend(args);
        let e = fails(&a, 2);
        assert_eq!(e.trim_end().lines().count(), 1, "{e}");
        assert!(e.contains(flag), "{flag}: {e}");
    }
}

/// Equal up to the last bit JSON's decimal round trip may lose.
fn assert_close(json: f64, lib: f64) {
    assert!(
        (json - lib).abs() <= 1e-12 * lib.abs().max(1e-300),
        "JSON {json} vs library {lib}"
    );
}

fn lib_default(frame: &Image) -> f64 {
    photonlab_nuc::estimate_noise(frame, &photonlab_nuc::NoiseConfig::default())
        .expect("a finite frame")
        .sigma
}

#[test]
fn stripes_scores_striped_frames_above_clean_ones() {
    let d = tempfile::tempdir().unwrap();
    let (clean_p, striped_p) = (tmp(&d, "clean.tiff"), tmp(&d, "striped.tiff"));
    let clean = noisy_frame(128, 96, 1.0, |x, y| {
        100.0 + 20.0 * ((x as f64 / 9.0).sin() * (y as f64 / 7.0).cos())
    });
    let striped = clean
        .map_planes(|p| {
            p.iter()
                .enumerate()
                .map(|(i, v)| v + 4.0 * ((i % 128 * 31) % 7) as f32)
                .collect()
        })
        .unwrap();
    write_image(&clean_p, &clean, SampleFormat::F32).unwrap();
    write_image(&striped_p, &striped, SampleFormat::F32).unwrap();
    let c = json(&["nuc", "stripes", "--input", s(&clean_p), "--json"]);
    let st = json(&["nuc", "stripes", "--input", s(&striped_p), "--json"]);
    assert_eq!(c["method"], "stripes");
    assert_close(
        num(&st, "stripe_index_db"),
        photonlab_nuc::stripe_index(&striped, photonlab_nuc::Axis::Columns).unwrap(),
    );
    assert_close(
        num(&st, "tv_line"),
        photonlab_nuc::tv_line(&striped, photonlab_nuc::Axis::Columns),
    );
    assert!(num(&c, "stripe_index_db").abs() < 3.0, "{c}");
    assert!(num(&st, "stripe_index_db") > 10.0, "{st}");
    // The line coherence: the library's number, near 0 without stripes, near 1 with.
    let lc = photonlab_nuc::metrics::line_coherence(&striped, photonlab_nuc::Axis::Columns)
        .unwrap()
        .unwrap();
    assert_close(num(&st, "line_coherence"), lc);
    assert!(
        lc > 0.8 && num(&c, "line_coherence").abs() < 0.3,
        "{c} {st}"
    );
    // Column stripes are not row stripes.
    let r = json(&[
        "nuc",
        "stripes",
        "--input",
        s(&striped_p),
        "--axis",
        "rows",
        "--json",
    ]);
    assert_eq!(r["axis"], "rows");
    assert!(num(&r, "stripe_index_db").abs() < 3.0, "{r}");
    let e = fails(
        &[
            "nuc",
            "stripes",
            "--input",
            s(&striped_p),
            "--axis",
            "diagonal",
        ],
        2,
    );
    assert!(e.contains("--axis"), "{e}");
}

#[test]
fn simulate_families_are_the_librarys() {
    let d = tempfile::tempdir().unwrap();
    let camera = read_image(Path::new(&asset("images/camera.png")))
        .unwrap()
        .image;
    let mut seen = Vec::new();
    for (flag, family) in [
        ("offset", photonlab_nuc::NuFamily::Offset),
        ("gain-offset", photonlab_nuc::NuFamily::GainOffset),
        ("gamma", photonlab_nuc::NuFamily::Gamma),
        ("drift", photonlab_nuc::NuFamily::Drift),
        ("bowed", photonlab_nuc::NuFamily::Bowed),
    ] {
        let out = tmp(&d, &format!("{flag}.png"));
        let v = json(&[
            "nuc",
            "simulate",
            "--input",
            &asset("images/camera.png"),
            "--family",
            flag,
            "--strength",
            "1.5",
            "--seed",
            "2",
            "--noise",
            "1",
            "--out",
            s(&out),
            "--json",
        ]);
        assert_eq!(v["family"], flag);
        let cfg = photonlab_nuc::SimulationConfig {
            strength: 1.5,
            seed: 2,
            noise_sigma: 1.0,
            ..photonlab_nuc::SimulationConfig::default()
        };
        let lib =
            photonlab_nuc::simulate_nu_family(&camera, SampleFormat::U8, &cfg, family).unwrap();
        let got = read_image(&out).unwrap().image;
        assert_eq!(got, lib.corrupted, "{flag}");
        assert_eq!(num(&v, "clipped"), lib.clipped as f64);
        seen.push(got);
    }
    // Five different frames.
    for i in 0..seen.len() {
        for j in 0..i {
            assert_ne!(seen[i], seen[j], "families {i} and {j}");
        }
    }
    // The default family is the bowed model of `simulate_nu`.
    let def = tmp(&d, "default.png");
    ok(&[
        "nuc",
        "simulate",
        "--input",
        &asset("images/camera.png"),
        "--strength",
        "1.5",
        "--seed",
        "2",
        "--noise",
        "1",
        "--out",
        s(&def),
    ]);
    assert_eq!(read_image(&def).unwrap().image, seen[4]);
    let e = fails(
        &[
            "nuc",
            "simulate",
            "--input",
            &asset("images/camera.png"),
            "--family",
            "sine",
            "--out",
            s(&def),
        ],
        2,
    );
    assert_eq!(e.trim_end().lines().count(), 1, "{e}");
    assert!(e.contains("--family") && e.contains("sine"), "{e}");
}

#[test]
fn admire_rules_and_patch_flags_reach_the_library() {
    let d = tempfile::tempdir().unwrap();
    let (nu, out) = (tmp(&d, "nu.png"), tmp(&d, "a.tiff"));
    ok(&[
        "nuc",
        "simulate",
        "--input",
        &asset("images/camera.png"),
        "--family",
        "gamma",
        "--seed",
        "5",
        "--out",
        s(&nu),
    ]);
    let frame = read_image(&nu).unwrap().image;
    let base = photonlab_nuc::AdmireConfig {
        denoise: false,
        ..photonlab_nuc::AdmireConfig::default()
    };
    let cases: Vec<(Vec<&str>, photonlab_nuc::AdmireConfig, &str, usize, usize)> = vec![
        (vec!["--rule", "thesis"], base.thesis(), "thesis", 8, 8),
        (vec!["--rule", "patch"], base.patch_rule(), "patch", 8, 8),
        (
            vec!["--patch", "48", "--margin", "0.01"],
            photonlab_nuc::AdmireConfig {
                patch: 48,
                margin: 0.01,
                ..base
            },
            "column-strip",
            48,
            512,
        ),
        (
            vec!["--patch-along", "64", "--anchor", "identity"],
            photonlab_nuc::AdmireConfig {
                patch_along: Some(64),
                anchor: photonlab_nuc::Anchor::Identity,
                ..base
            },
            "column-strip",
            32,
            64,
        ),
        (
            vec!["--rule", "thesis", "--patch", "16", "--cap-factor", "1"],
            photonlab_nuc::AdmireConfig {
                patch: 16,
                cap_factor: 1.0,
                ..base.thesis()
            },
            "thesis",
            16,
            16,
        ),
    ];
    for (flags, cfg, rule, patch, along) in cases {
        let mut a = vec![
            "nuc",
            "admire",
            "--input",
            s(&nu),
            "--no-denoise",
            "--float",
            "--out",
            s(&out),
            "--json",
        ];
        a.extend(flags.iter().copied());
        let v = json(&a);
        let lib = photonlab_nuc::admire(&frame, &cfg).unwrap();
        assert_eq!(v["rule"], rule, "{flags:?}");
        assert_eq!(num(&v, "patch"), patch as f64, "{flags:?}");
        assert_eq!(num(&v, "patch_along"), along as f64, "{flags:?}");
        let hist: Vec<usize> = v["s_histogram"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p[1].as_u64().unwrap() as usize)
            .collect();
        let want: Vec<usize> = lib.s_histogram.iter().map(|h| h.1).collect();
        assert_eq!(hist, want, "{flags:?}");
        assert_eq!(read_image(&out).unwrap().image, lib.image, "{flags:?}");
        if rule == "thesis" && patch == 8 {
            assert!(v["cap_factor"].is_null(), "{v}");
            assert_eq!(v["anchor"], "identity");
        }
    }
    for (args, flag) in [
        (vec!["--patch-along", "1"], "--patch-along"),
        (vec!["--patch-along", "long"], "--patch-along"),
        (vec!["--rule", "best"], "--rule"),
        (vec!["--anchor", "zero"], "--anchor"),
        (vec!["--patch", "300"], "--patch"),
        (vec!["--stride", "40"], "--stride"),
        // Once "invalid --anisotropic" (the denoiser's name) and "invalid --s: no scale to
        // try" (the scale count wrapped around).
        (vec!["--gamma", "0"], "invalid --gamma 0"),
        (vec!["--gamma=-2"], "invalid --gamma -2"),
        (vec!["--s-step", "1e-300"], "invalid --s-step: 1e-300"),
    ] {
        let mut a = vec!["nuc", "admire", "--input", s(&nu), "--out", s(&out)];
        a.extend(args.iter().copied());
        let e = fails(&a, 2);
        assert_eq!(e.trim_end().lines().count(), 1, "{e}");
        assert!(e.contains(flag), "{args:?}: {e}");
    }
}

//! `photonlab nuc video`: the temporal midway's streaming corrector from the command line.
#![allow(clippy::unwrap_used)]

use crate::cli_support::{bin, fails, json, num, ok, run};
use photonlab_core::{Image, SampleFormat};
use photonlab_io::read_image;
use photonlab_io::stream::FrameSink;
use photonlab_nuc::video::simulate_sequence;
use std::path::Path;

fn sequence(path: &Path, frames: usize) -> Vec<Image> {
    let cam =
        read_image(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/images/camera.png"))
            .unwrap()
            .image
            .crop(100, 150, 300, 200)
            .unwrap();
    let (corrupted, _) = simulate_sequence(&cam, None, frames, 128, 96, None, 2).unwrap();
    let counts: Vec<Image> = corrupted
        .iter()
        .map(|f| {
            f.map_planes(|p| p.iter().map(|v| 2000.0 + 16.0 * v).collect())
                .unwrap()
        })
        .collect();
    let mut sink = FrameSink::create(path, SampleFormat::U16, "png").unwrap();
    for f in &counts {
        sink.push(f).unwrap();
    }
    sink.finish().unwrap();
    counts
}

#[test]
fn corrects_a_multipage_tiff_and_reports_the_flicker() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("seq.tiff");
    sequence(&input, 30);
    let out = dir.path().join("out.tiff");
    let v = json(&[
        "nuc",
        "video",
        "--input",
        input.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--window",
        "4",
        "--display-video",
        dir.path().join("v.gif").to_str().unwrap(),
        "--json",
    ]);
    for f in [
        "frames",
        "width",
        "height",
        "window",
        "s_per_frame",
        "fps",
        "flicker_before",
        "flicker_after",
    ] {
        assert!(v.get(f).is_some(), "missing {f}");
    }
    assert_eq!(num(&v, "frames"), 30.0);
    assert_eq!(v["s_per_frame"].as_array().unwrap().len(), 30);
    assert!(
        num(&v, "flicker_after") * 5.0 < num(&v, "flicker_before"),
        "{v}"
    );
    assert!(dir.path().join("v.gif").is_file());
    // Same bit depth out: 16-bit pages.
    let first = photonlab_io::stream::FrameSource::open(&out, None, Default::default())
        .unwrap()
        .next()
        .unwrap()
        .unwrap();
    assert_eq!(first.format, SampleFormat::U16);
    // A directory of frames in, causal mode and the fixed-scale fast path.
    let frames_dir = dir.path().join("frames");
    sequence(&frames_dir, 6);
    let out_dir = dir.path().join("out_frames");
    let v = json(&[
        "nuc",
        "video",
        "--input",
        frames_dir.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
        "--causal",
        "--s",
        "fixed",
        "--json",
    ]);
    assert_eq!(num(&v, "frames"), 6.0);
    // Six frames and the marker that makes the directory photonlab's to replace.
    let names: Vec<String> = std::fs::read_dir(&out_dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 7, "{names:?}");
    assert!(names.iter().any(|n| n == photonlab_io::OUTPUT_MARKER));
}

#[test]
fn raw_streams_truncation_and_empty_input() {
    let dir = tempfile::tempdir().unwrap();
    let frames = sequence(&dir.path().join("unused.tiff"), 4);
    let mut bytes = Vec::new();
    for f in &frames {
        for v in f.to_u16_interleaved() {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
    }
    bytes.extend_from_slice(&[0u8; 100]);
    let raw = dir.path().join("s.raw");
    std::fs::write(&raw, &bytes).unwrap();
    let out = dir.path().join("o.tiff");
    let o = run(&[
        "nuc",
        "video",
        "--input",
        raw.to_str().unwrap(),
        "--raw",
        "128x96:u16le",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "a truncated stream is the input's fault: exit 2"
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("truncated") || err.contains("ends inside frame 4"),
        "{err}"
    );
    assert!(out.is_file(), "the complete frames must be written");
    let n = photonlab_io::stream::FrameSource::open(&out, None, Default::default())
        .unwrap()
        .count();
    assert_eq!(n, 4);
    std::fs::write(&raw, b"").unwrap();
    let e = fails(
        &[
            "nuc",
            "video",
            "--input",
            raw.to_str().unwrap(),
            "--raw",
            "128x96:u16le",
            "--out",
            out.to_str().unwrap(),
        ],
        2,
    );
    assert!(e.contains("no frame"), "{e}");
}

/// Three FLIR frames back to back, as a FLIR `.seq` holds them: copies of the bundled `.fff`,
/// frame k with `k·(5 + 3·(x mod 4))` counts added to column x of the raw thermal block (so
/// the frames differ and gain stripes). Returns the bytes and the three expected images.
fn flir_seq() -> (Vec<u8>, Vec<Image>) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/infrared/flir_t420.fff");
    let bytes = std::fs::read(&path).unwrap();
    let info = photonlab_io::flir::inspect_fff(&path, &bytes).unwrap();
    let original = read_image(&path).unwrap().image;
    let (w, h) = (info.width, info.height);
    assert_eq!((w, h), (original.width(), original.height()));
    let start = info.raw_offset + 32;
    let mut seq = Vec::new();
    let mut expected = Vec::new();
    for k in 0..3u16 {
        let mut b = bytes.clone();
        let mut data = Vec::with_capacity(w * h);
        for i in 0..w * h {
            let at = start + 2 * i;
            let v = u16::from_le_bytes([b[at], b[at + 1]]) + k * (5 + 3 * (i % w % 4) as u16);
            b[at..at + 2].copy_from_slice(&v.to_le_bytes());
            data.push(v);
        }
        seq.extend_from_slice(&b);
        expected.push(Image::from_u16(w, h, 1, &data).unwrap());
    }
    assert_ne!(expected[0], expected[1]);
    assert_eq!(expected[0], original);
    (seq, expected)
}

#[test]
fn reads_a_flir_seq_through_frame_source_and_nuc_video() {
    let dir = tempfile::tempdir().unwrap();
    let (bytes, expected) = flir_seq();
    let seq = dir.path().join("three.seq");
    std::fs::write(&seq, &bytes).unwrap();
    let frames: Vec<_> = photonlab_io::stream::FrameSource::open(&seq, None, Default::default())
        .unwrap()
        .collect::<Result<Vec<_>, _>>()
        .unwrap();
    assert_eq!(frames.len(), 3);
    for (k, (f, e)) in frames.iter().zip(&expected).enumerate() {
        assert_eq!(f.format, SampleFormat::U16, "frame {k}");
        assert_eq!(&f.image, e, "frame {k}");
    }
    // Without the temporal midway each output frame is MIRE of that frame alone.
    let out = dir.path().join("out.tiff");
    let v = json(&[
        "nuc",
        "video",
        "--input",
        seq.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--window",
        "0",
        "--json",
    ]);
    assert_eq!(
        (num(&v, "frames"), num(&v, "width"), num(&v, "height")),
        (3.0, 320.0, 240.0)
    );
    let written: Vec<_> = photonlab_io::stream::FrameSource::open(&out, None, Default::default())
        .unwrap()
        .collect::<Result<Vec<_>, _>>()
        .unwrap();
    assert_eq!(written.len(), 3);
    for (k, (got, e)) in written.iter().zip(&expected).enumerate() {
        let r = photonlab_nuc::mire(e, &photonlab_nuc::MireConfig::default()).unwrap();
        assert_eq!(v["s_per_frame"][k].as_f64(), Some(r.s_star), "frame {k}");
        assert_eq!(got.format, SampleFormat::U16);
        assert_eq!(
            got.image.to_u16_interleaved(),
            r.image.to_u16_interleaved(),
            "frame {k}"
        );
    }
    assert_ne!(written[0].image, written[2].image);
}

#[test]
fn reads_a_raw_stream_from_standard_input() {
    use std::io::Write;
    use std::process::{Command, Stdio};
    let dir = tempfile::tempdir().unwrap();
    let frames = sequence(&dir.path().join("unused.tiff"), 5);
    let mut bytes = Vec::new();
    for f in &frames {
        for v in f.to_u16_interleaved() {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
    }
    let args = |input: &str, out: &Path| {
        vec![
            "nuc".to_string(),
            "video".into(),
            "--input".into(),
            input.into(),
            "--raw".into(),
            "128x96:u16le".into(),
            "--causal".into(),
            "--window".into(),
            "2".into(),
            "--out".into(),
            out.to_str().unwrap().into(),
            "--json".into(),
        ]
    };
    let piped = dir.path().join("piped.tiff");
    let mut child = Command::new(bin())
        .args(args("-", &piped))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Fed in uneven chunks, as a pipe delivers them.
    let mut stdin = child.stdin.take().unwrap();
    let feeder = std::thread::spawn(move || -> std::io::Result<()> {
        for chunk in bytes.chunks(10_007) {
            stdin.write_all(chunk)?;
        }
        Ok(())
    });
    let out = child.wait_with_output().unwrap();
    let fed = feeder.join().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    fed.unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(num(&v, "frames"), 5.0);
    // The same stream from a file gives the same corrected frames, bit for bit.
    let raw = dir.path().join("s.raw");
    let mut all = Vec::new();
    for f in &frames {
        for x in f.to_u16_interleaved() {
            all.extend_from_slice(&x.to_le_bytes());
        }
    }
    std::fs::write(&raw, &all).unwrap();
    let from_file = dir.path().join("file.tiff");
    let w = json(
        &args(raw.to_str().unwrap(), &from_file)
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    );
    assert_eq!(w["s_per_frame"], v["s_per_frame"]);
    let read = |p: &Path| -> Vec<Image> {
        photonlab_io::stream::FrameSource::open(p, None, Default::default())
            .unwrap()
            .map(|f| f.unwrap().image)
            .collect()
    };
    let (a, b) = (read(&piped), read(&from_file));
    assert_eq!(a.len(), 5);
    assert_eq!(a, b);
    // And the input really arrived: corrected frames, not the input, and not all the same.
    assert_ne!(a[0], frames[0]);
    assert_ne!(a[0], a[4]);
}

#[test]
fn a_truncated_seq_with_temperature_keeps_the_complete_frames() {
    // Three complete frames and half of a fourth: the three are corrected, converted with
    // their calibration and written, the truncation is reported, exit 2 (as without
    // --temperature); the pages equal those of the run on the three complete frames.
    let dir = tempfile::tempdir().unwrap();
    let (bytes, _) = flir_seq();
    let frame = bytes.len() / 3;
    let complete = dir.path().join("three.seq");
    std::fs::write(&complete, &bytes).unwrap();
    let cut = dir.path().join("cut.seq");
    std::fs::write(&cut, [&bytes[..], &bytes[..frame / 2]].concat()).unwrap();
    let (want, got) = (dir.path().join("want.tiff"), dir.path().join("got.tiff"));
    let args = |input: &Path, out: &Path| -> Vec<String> {
        [
            "nuc",
            "video",
            "--input",
            input.to_str().unwrap(),
            "--temperature",
            "--window",
            "1",
            "--causal",
            "--out",
            out.to_str().unwrap(),
            "--json",
        ]
        .map(String::from)
        .to_vec()
    };
    let a = args(&complete, &want);
    ok(&a.iter().map(String::as_str).collect::<Vec<_>>());
    let b = args(&cut, &got);
    let o = run(&b.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("ends inside frame 3"), "{err}");
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["frames"], 3);
    assert_eq!(v["temperature"]["per_frame"].as_array().unwrap().len(), 3);
    for page in 0..3 {
        assert_eq!(
            photonlab_io::read_image_page(&got, page).unwrap().image,
            photonlab_io::read_image_page(&want, page).unwrap().image,
            "page {page}"
        );
    }
    assert!(photonlab_io::read_image_page(&got, 3).is_err());
}

#[test]
fn map_every_reports_its_key_frames_and_refuses_bad_values_naming_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("seq.tiff");
    sequence(&input, 10);
    let out = dir.path().join("out.tiff");
    let o = out.to_str().unwrap();
    let i = input.to_str().unwrap();
    let v = json(&[
        "nuc",
        "video",
        "--input",
        i,
        "--out",
        o,
        "--s",
        "fixed",
        "--map-every",
        "4",
        "--json",
    ]);
    // Frames 0, 4 and 8 were MIRE's; the others used their key frame's column maps.
    assert_eq!((num(&v, "map_every"), num(&v, "key_frames")), (4.0, 3.0));
    assert_eq!(num(&v, "frames"), 10.0);
    let v = json(&["nuc", "video", "--input", i, "--out", o, "--json"]);
    assert_eq!((num(&v, "map_every"), num(&v, "key_frames")), (1.0, 10.0));
    std::fs::remove_file(&out).unwrap();
    for (flags, needle) in [
        (vec!["--map-every", "0"], "--map-every"),
        (vec!["--map-every", "1001"], "--map-every"),
        (vec!["--map-every", "2", "--denoise"], "--denoise"),
    ] {
        let mut args = vec!["nuc", "video", "--input", i, "--out", o];
        args.extend(flags.iter().copied());
        let err = fails(&args, 2);
        assert!(
            err.contains("--map-every") && err.contains(needle),
            "{flags:?}: {err}"
        );
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(!out.exists(), "{flags:?} left an output");
    }
}

//! `photonlab nuc video` (issue 7).
#![allow(clippy::unwrap_used)]

use crate::cli_support::{fails, json, num, run};
use photonlab_core::io::read_image;
use photonlab_core::io::stream::FrameSink;
use photonlab_core::{Image, SampleFormat};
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
    let first = photonlab_core::io::stream::FrameSource::open(&out, None, Default::default())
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
    assert!(names.iter().any(|n| n == photonlab_core::io::OUTPUT_MARKER));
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
    let n = photonlab_core::io::stream::FrameSource::open(&out, None, Default::default())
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

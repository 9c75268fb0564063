//! FLIR `.csq` sequences (JPEG-LS frames, written here from the bundled T420 counts) and
//! `--frames` ranges in `ir info`, `ir temperature` and `nuc video`.

use crate::cli_support::{fails, json, ok, ok_with_env, s, t420};
use photonlab_core::{Image, SampleFormat};
use photonlab_io::flir::read_flir;
use photonlab_io::flir_meta::{encode_fff_frame, CameraInfo, FlirDateTime, RawEncoding};
use photonlab_io::read_image_page;
use photonlab_io::stream::FrameSink;
use std::path::{Path, PathBuf};

const FRAMES: usize = 3;

/// Frame `k`: the T420 counts shifted by `7k`, its Planck O shifted by `k`, taken `k/30` s
/// after the first (`raw` chooses the record's encoding).
fn frame(k: usize, raw: RawEncoding) -> Vec<u8> {
    let t = read_flir(&t420()).expect("test step");
    let counts = Image::grey(
        t.counts.width(),
        t.counts.height(),
        t.counts
            .plane(0)
            .iter()
            .map(|v| v + 7.0 * k as f32)
            .collect(),
    )
    .expect("test step");
    let mut cal = t.calibration().expect("test step").clone();
    cal.planck_o += k as f64;
    let mut info = CameraInfo::from_calibration(cal, counts.width(), counts.height());
    let ms = 1000 * k as u64 / 30;
    info.date_time_original = Some(FlirDateTime {
        unix_seconds: 1_700_000_000 + (ms / 1000) as i64,
        milliseconds: (ms % 1000) as u16,
        utc_offset_minutes: 0,
        iso8601: String::new(),
    });
    encode_fff_frame(&info, &counts, raw).expect("test step")
}

/// A `.csq` of `FRAMES` JPEG-LS frames, and each frame as an uncompressed `.fff`.
fn inputs(dir: &Path) -> (PathBuf, Vec<PathBuf>) {
    let csq = dir.join("run.csq");
    let bytes: Vec<u8> = (0..FRAMES)
        .flat_map(|k| frame(k, RawEncoding::JpegLs))
        .collect();
    std::fs::write(&csq, bytes).expect("test step");
    let fffs = (0..FRAMES)
        .map(|k| {
            let p = dir.join(format!("frame{k}.fff"));
            std::fs::write(&p, frame(k, RawEncoding::U16Le)).expect("test step");
            p
        })
        .collect();
    (csq, fffs)
}

fn page(p: &Path, k: usize) -> Image {
    read_image_page(p, k).expect("test step").image
}

fn pages(p: &Path) -> usize {
    photonlab_io::count_tiff_pages(p).expect("test step")
}

#[test]
fn csq_temperatures_equal_the_same_frames_as_fff_page_by_page_and_range_by_range() {
    let d = tempfile::tempdir().expect("test step");
    let (csq, fffs) = inputs(d.path());
    let single: Vec<Image> = fffs
        .iter()
        .enumerate()
        .map(|(k, f)| {
            let out = d.path().join(format!("single{k}.tiff"));
            ok(&["ir", "temperature", "--input", s(f), "--out", s(&out)]);
            page(&out, 0)
        })
        .collect();
    assert_ne!(
        single[0], single[1],
        "frames differ in counts and calibration"
    );
    let mut written = Vec::new();
    for threads in ["1", "2"] {
        let out = d.path().join(format!("all{threads}.tiff"));
        ok_with_env(
            &["ir", "temperature", "--input", s(&csq), "--out", s(&out)],
            &[("RAYON_NUM_THREADS", threads)],
        );
        assert_eq!(pages(&out), FRAMES);
        for (k, want) in single.iter().enumerate() {
            assert_eq!(&page(&out, k), want, "page {k}, {threads} thread(s)");
        }
        written.push(std::fs::read(&out).expect("test step"));
    }
    assert_eq!(written[0], written[1], "the same file whatever the threads");
    for (range, want) in [("1:3", vec![1, 2]), ("0::2", vec![0, 2]), ("2", vec![2])] {
        let out = d.path().join(format!("r{}.tiff", range.replace(':', "_")));
        let r = json(&[
            "ir",
            "temperature",
            "--input",
            s(&csq),
            "--out",
            s(&out),
            "--frames",
            range,
            "--json",
        ]);
        assert_eq!(r["frames"], want.len(), "{range}");
        assert_eq!(pages(&out), want.len(), "{range}");
        for (p, k) in want.iter().enumerate() {
            assert_eq!(page(&out, p), single[*k], "{range}: page {p}");
        }
    }
}

#[test]
fn csq_ranges_outside_the_sequence_and_on_single_frames_are_refused() {
    let d = tempfile::tempdir().expect("test step");
    let (csq, fffs) = inputs(d.path());
    let out = d.path().join("t.tiff");
    for cmd in [
        vec!["ir", "temperature", "--input", s(&csq), "--out", s(&out)],
        vec!["ir", "info", "--input", s(&csq)],
        vec!["nuc", "video", "--input", s(&csq), "--out", s(&out)],
    ] {
        let mut args = cmd.clone();
        args.extend(["--frames", "5:9"]);
        let e = fails(&args, 2);
        assert!(
            e.contains("--frames") && e.contains("holds 3 frames"),
            "{cmd:?}: {e}"
        );
        assert_eq!(e.trim().lines().count(), 1, "{e}");
        assert!(!out.exists());
    }
    let e = fails(&["ir", "info", "--input", s(&csq), "--frames", "2:1"], 2);
    assert!(e.contains("--frames") && e.contains("A:B[:STEP]"), "{e}");
    // A single frame is frame 0.
    ok(&[
        "ir",
        "temperature",
        "--input",
        s(&fffs[0]),
        "--out",
        s(&out),
        "--frames",
        "0",
    ]);
    let e = fails(
        &[
            "ir",
            "temperature",
            "--input",
            s(&fffs[0]),
            "--out",
            s(&d.path().join("u.tiff")),
            "--frames",
            "1:",
        ],
        2,
    );
    assert!(e.contains("--frames") && e.contains("holds 1 frame"), "{e}");
    // A folder of single files takes no range.
    let e = fails(
        &[
            "ir",
            "temperature",
            "--input",
            s(d.path()),
            "--out",
            s(&d.path().join("o")),
            "--frames",
            "0",
        ],
        2,
    );
    assert!(e.contains("--frames"), "{e}");
}

#[test]
fn csq_nuc_video_equals_the_same_frames_as_a_tiff_and_its_range_the_cut_input() {
    let d = tempfile::tempdir().expect("test step");
    let (csq, fffs) = inputs(d.path());
    let counts: Vec<Image> = fffs
        .iter()
        .map(|f| read_flir(f).expect("test step").counts)
        .collect();
    let tiff = |name: &str, ks: &[usize]| {
        let p = d.path().join(name);
        let mut sink = FrameSink::create(&p, SampleFormat::U16, "tiff").expect("test step");
        for &k in ks {
            sink.push(&counts[k]).expect("test step");
        }
        sink.finish().expect("test step");
        p
    };
    let video = |input: &Path, out: &str, extra: &[&str], threads: &str| {
        let out = d.path().join(out);
        let mut args = vec![
            "nuc",
            "video",
            "--input",
            s(input),
            "--out",
            s(&out),
            "--window",
            "1",
        ];
        args.extend_from_slice(extra);
        ok_with_env(&args, &[("RAYON_NUM_THREADS", threads)]);
        let n = pages(&out);
        (0..n).map(|k| page(&out, k)).collect::<Vec<_>>()
    };
    let all = tiff("all.tiff", &[0, 1, 2]);
    let want = video(&all, "v_tiff.tiff", &[], "2");
    assert_eq!(want.len(), FRAMES);
    assert_eq!(video(&csq, "v_csq1.tiff", &[], "1"), want);
    assert_eq!(video(&csq, "v_csq2.tiff", &[], "2"), want);
    let cut = tiff("cut.tiff", &[1, 2]);
    let want = video(&cut, "v_cut.tiff", &[], "2");
    assert_eq!(video(&csq, "v_r.tiff", &["--frames", "1:3"], "2"), want);
    // The TIFF input skips its unselected pages to the same frames.
    assert_eq!(video(&all, "v_rt.tiff", &["--frames", "1:"], "2"), want);
    // --temperature reads a .csq, each frame with its own calibration.
    let t = d.path().join("vt.tiff");
    ok(&[
        "nuc",
        "video",
        "--input",
        s(&csq),
        "--temperature",
        "--out",
        s(&t),
        "--frames",
        "0::2",
    ]);
    assert_eq!(pages(&t), 2);
}

#[test]
fn a_cut_or_corrupt_csq_frame_is_named_by_index() {
    let d = tempfile::tempdir().expect("test step");
    let (csq, _) = inputs(d.path());
    let bytes = std::fs::read(&csq).expect("test step");
    let cut = d.path().join("cut.csq");
    std::fs::write(&cut, &bytes[..bytes.len() - 100]).expect("test step");
    let out = d.path().join("t.tiff");
    let e = fails(
        &["ir", "temperature", "--input", s(&cut), "--out", s(&out)],
        2,
    );
    assert!(e.contains("frame 2"), "{e}");
    assert_eq!(e.trim().lines().count(), 1, "{e}");
    assert!(!out.exists(), "a conversion writes all its frames or none");
    // A range that stops before the cut frame is whole.
    ok(&[
        "ir",
        "temperature",
        "--input",
        s(&cut),
        "--out",
        s(&out),
        "--frames",
        "0:2",
    ]);
    assert_eq!(pages(&out), 2);
    // nuc video streams: the complete frames are kept, the cut one is named.
    let v = d.path().join("v.tiff");
    let e = fails(
        &[
            "nuc",
            "video",
            "--input",
            s(&cut),
            "--out",
            s(&v),
            "--window",
            "1",
        ],
        2,
    );
    assert!(e.contains("frame 2"), "{e}");
    assert_eq!(pages(&v), 2);
    // Listing the whole file meets the cut frame; the complete frames list on request.
    let e = fails(&["ir", "info", "--input", s(&cut)], 2);
    assert!(e.contains("frame 2") && e.contains("--frames 0:2"), "{e}");
    let info = json(&[
        "ir",
        "info",
        "--input",
        s(&cut),
        "--frames",
        "0:2",
        "--json",
    ]);
    assert_eq!(info["frames"], 2);
    assert_eq!(info["end"]["kind"], "truncated");
    assert_eq!(info["end"]["frame"], 2);
}

#[test]
fn csq_info_lists_frames_timestamps_and_changed_calibrations_without_decoding_them() {
    let d = tempfile::tempdir().expect("test step");
    let (csq, _) = inputs(d.path());
    let r = json(&["ir", "info", "--input", s(&csq), "--json"]);
    assert_eq!(r["frames"], FRAMES);
    assert_eq!(r["raw_encoding"], "jpeg_ls");
    assert_eq!(
        (r["width"].as_u64(), r["height"].as_u64()),
        (Some(320), Some(240))
    );
    let f = r["frames_info"].as_array().expect("test step");
    assert_eq!(f.len(), FRAMES);
    assert_eq!(f[0]["offset"], 0);
    assert_eq!(f[1]["index"], 1);
    assert_eq!(
        f[0]["timestamp"]["iso8601"],
        "2023-11-14T22:13:20.000+00:00"
    );
    assert_eq!(f[2]["timestamp"]["milliseconds"], 66);
    assert!(f[0].get("calibration").is_none());
    let o0 = r["camera"]["calibration"]["planck_o"]
        .as_f64()
        .expect("test step");
    assert_eq!(f[2]["calibration"]["planck_o"].as_f64(), Some(o0 + 2.0));
    assert!((r["frame_rate"].as_f64().expect("test step") - 30.0).abs() < 0.5);
    let r = json(&["ir", "info", "--input", s(&csq), "--frames", "1:", "--json"]);
    let f = r["frames_info"].as_array().expect("test step");
    assert_eq!(f.len(), 2);
    assert_eq!(f[0]["index"], 1);
    let text = ok(&["ir", "info", "--input", s(&csq)]);
    assert!(
        text.contains("first timestamp") && text.contains("2023-11-14T22:13:20.066"),
        "{text}"
    );
}

#[test]
fn files_photonlab_does_not_read_get_the_library_refusal() {
    let d = tempfile::tempdir().expect("test step");
    // A DJI R-JPEG's layout: an APP1 naming DJI and an APP3 of thermal data.
    let seg = |marker: u8, payload: &[u8]| {
        let mut v = vec![0xFF, marker];
        v.extend(((payload.len() + 2) as u16).to_be_bytes());
        v.extend_from_slice(payload);
        v
    };
    let mut dji = vec![0xFF, 0xD8];
    dji.extend(seg(0xE1, b"Exif\0\0DJI M3T"));
    dji.extend(seg(0xE3, &[7u8; 64]));
    dji.extend([0xFF, 0xDA, 0, 2, 0xFF, 0xD9]);
    let p = d.path().join("DJI_0001_R.JPG");
    std::fs::write(&p, dji).expect("test step");
    let e = fails(&["ir", "info", "--input", s(&p)], 2);
    assert!(e.contains("DJI"), "{e}");
    let png = d.path().join("a.png");
    std::fs::write(&png, b"x").expect("test step");
    let e = fails(&["ir", "info", "--input", s(&png)], 2);
    assert!(e.contains("not a FLIR file") && e.contains(".csq"), "{e}");
}

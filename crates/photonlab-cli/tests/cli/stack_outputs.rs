//! Frame stacks to Zarr stores and TIFFs: `ir temperature` and `nuc video` with `--out x.zarr`,
//! read back from the store's own files (its `zarr.json` and one raw chunk per frame) and
//! compared with the TIFF of the same run; an existing store that is not photonlab's is kept.

use crate::cli_support::{fails, json, s, t420};
use photonlab_io::read_image_page;
use std::path::{Path, PathBuf};

/// A `.seq` of the T420 frame twice, in `dir`.
fn two_frame_seq(dir: &Path) -> PathBuf {
    let bytes = std::fs::read(t420()).expect("test step");
    let seq = dir.join("two.seq");
    std::fs::write(&seq, [bytes.clone(), bytes].concat()).expect("test step");
    seq
}

fn zarr_json(store: &Path) -> serde_json::Value {
    let text = std::fs::read(store.join("zarr.json")).expect("the store's metadata");
    serde_json::from_slice(&text).expect("zarr.json is JSON")
}

/// Frame `k` of a float32 store: the chunk `c/k/0/0`, little-endian (the `bytes` codec).
fn f32_chunk(store: &Path, k: usize) -> Vec<f32> {
    let bytes = std::fs::read(store.join(format!("c/{k}/0/0"))).expect("one chunk per frame");
    bytes
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect()
}

#[test]
fn ir_temperature_of_a_seq_to_zarr_equals_the_tiff_and_keeps_the_metadata() {
    let d = tempfile::tempdir().expect("test step");
    let seq = two_frame_seq(d.path());
    let (tiff, zarr) = (d.path().join("t.tiff"), d.path().join("t.zarr"));
    let t = json(&[
        "ir",
        "temperature",
        "--input",
        s(&seq),
        "--out",
        s(&tiff),
        "--json",
    ]);
    let z = json(&[
        "ir",
        "temperature",
        "--input",
        s(&seq),
        "--out",
        s(&zarr),
        "--json",
    ]);
    assert_eq!(t["per_frame"], z["per_frame"]);
    assert_eq!(z["output"], s(&zarr));
    // A short sequence is a classic TIFF (version 42), readable everywhere.
    assert_eq!(&std::fs::read(&tiff).expect("test step")[2..4], &[42, 0]);
    let meta = zarr_json(&zarr);
    assert_eq!(meta["zarr_format"], 3);
    assert_eq!(meta["node_type"], "array");
    assert_eq!(meta["shape"], serde_json::json!([2, 240, 320]));
    assert_eq!(meta["data_type"], "float32");
    assert_eq!(
        meta["chunk_grid"]["configuration"]["chunk_shape"],
        serde_json::json!([1, 240, 320])
    );
    assert_eq!(meta["dimension_names"], serde_json::json!(["t", "y", "x"]));
    let attrs = &meta["attributes"];
    assert_eq!(attrs["photonlab"]["quantity"], "temperature");
    assert_eq!(attrs["photonlab"]["unit"], "C");
    assert_eq!(attrs["calibration"]["planck_o"], -5588.0);
    let frames = attrs["frames"].as_array().expect("a list of frames");
    assert_eq!(frames.len(), 2);
    for (k, f) in frames.iter().enumerate() {
        assert_eq!(f["index"], k);
        assert_eq!(f["input_frame"], k);
        assert_eq!(f["calibration"], attrs["calibration"]);
        assert_eq!(f["parameters"], t["per_frame"][k]["parameters"]);
        assert_eq!(f["min"], t["per_frame"][k]["min"]);
        assert!(
            f["timestamp"].as_str().is_some_and(|s| s.starts_with("20")),
            "{f}"
        );
        // The same float32 temperatures as the TIFF's page, bit for bit.
        let page = read_image_page(&tiff, k).expect("test step");
        assert_eq!(f32_chunk(&zarr, k), page.image.plane(0));
    }
    // Nothing else beside the outputs: no staging left behind.
    let mut names: Vec<String> = std::fs::read_dir(d.path())
        .expect("test step")
        .map(|e| {
            e.expect("test step")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    names.sort();
    assert_eq!(names, ["t.tiff", "t.zarr", "two.seq"]);
    // A second run replaces photonlab's own store.
    json(&[
        "ir",
        "temperature",
        "--input",
        s(&t420()),
        "--out",
        s(&zarr),
        "--json",
    ]);
    assert_eq!(zarr_json(&zarr)["shape"], serde_json::json!([1, 240, 320]));
    assert!(
        !zarr.join("c/1/0/0").exists(),
        "the old store is replaced whole"
    );
}

#[test]
fn an_existing_store_that_photonlab_did_not_write_is_refused_and_untouched() {
    let d = tempfile::tempdir().expect("test step");
    let seq = two_frame_seq(d.path());
    let user = d.path().join("user.zarr");
    std::fs::create_dir_all(user.join("c/0/0")).expect("test step");
    std::fs::write(user.join("zarr.json"), b"{\"zarr_format\": 3}").expect("test step");
    std::fs::write(user.join("c/0/0/0"), b"precious").expect("test step");
    let err = fails(
        &["ir", "temperature", "--input", s(&seq), "--out", s(&user)],
        2,
    );
    assert!(
        err.contains("--out") && err.contains("not a photonlab output"),
        "{err}"
    );
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert_eq!(
        std::fs::read(user.join("zarr.json")).expect("test step"),
        b"{\"zarr_format\": 3}"
    );
    assert_eq!(
        std::fs::read(user.join("c/0/0/0")).expect("test step"),
        b"precious"
    );
    let err = fails(&["nuc", "video", "--input", s(&seq), "--out", s(&user)], 2);
    assert!(err.contains("--out"), "{err}");
    assert_eq!(
        std::fs::read(user.join("c/0/0/0")).expect("test step"),
        b"precious"
    );
    // A failed run leaves no store and no staging.
    let bad = d.path().join("bad.zarr");
    fails(
        &[
            "ir",
            "temperature",
            "--input",
            s(&bad.with_extension("png")),
            "--out",
            s(&bad),
        ],
        2,
    );
    assert!(!bad.exists());
    let left: Vec<_> = std::fs::read_dir(d.path())
        .expect("test step")
        .map(|e| e.expect("test step").file_name())
        .collect();
    assert_eq!(left.len(), 2, "{left:?}");
}

#[test]
fn nuc_video_to_zarr_keeps_the_input_depth_and_equals_the_tiff() {
    let d = tempfile::tempdir().expect("test step");
    let seq = two_frame_seq(d.path());
    let (tiff, zarr) = (d.path().join("v.tiff"), d.path().join("v.zarr"));
    let args = |out: &Path| {
        vec![
            "nuc".to_string(),
            "video".into(),
            "--input".into(),
            s(&seq).into(),
            "--window".into(),
            "1".into(),
            "--out".into(),
            s(out).into(),
            "--json".into(),
        ]
    };
    let strs = |v: &[String]| v.iter().map(String::clone).collect::<Vec<_>>();
    let a = strs(&args(&tiff));
    let b = strs(&args(&zarr));
    json(&a.iter().map(String::as_str).collect::<Vec<_>>());
    json(&b.iter().map(String::as_str).collect::<Vec<_>>());
    let meta = zarr_json(&zarr);
    assert_eq!(meta["data_type"], "uint16");
    assert_eq!(meta["shape"], serde_json::json!([2, 240, 320]));
    assert_eq!(meta["attributes"]["photonlab"]["command"], "nuc video");
    assert_eq!(meta["attributes"]["frames"][1]["index"], 1);
    for k in 0..2 {
        let bytes = std::fs::read(zarr.join(format!("c/{k}/0/0"))).expect("test step");
        let got: Vec<f32> = bytes
            .chunks_exact(2)
            .map(|b| f32::from(u16::from_le_bytes([b[0], b[1]])))
            .collect();
        assert_eq!(
            got,
            read_image_page(&tiff, k).expect("test step").image.plane(0)
        );
    }
    // With --temperature: float32, each frame's parameters kept.
    let tz = d.path().join("vt.zarr");
    json(&[
        "nuc",
        "video",
        "--input",
        s(&seq),
        "--window",
        "1",
        "--temperature",
        "--out",
        s(&tz),
        "--json",
    ]);
    let meta = zarr_json(&tz);
    assert_eq!(meta["data_type"], "float32");
    assert_eq!(
        meta["attributes"]["temperature"]["per_frame"]
            .as_array()
            .map(Vec::len),
        Some(2)
    );
}

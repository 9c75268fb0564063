use super::*;
use crate::stream::FrameSource;
use crate::{read_image_page, DecodeLimits, Loaded};
use std::sync::Arc;
use zarrs::array::Array;
use zarrs::filesystem::FilesystemStore;

fn frame(k: u16) -> Image {
    let d: Vec<u16> = (0..24).map(|i| i * 100 + k).collect();
    Image::from_u16(6, 4, 1, &d).unwrap()
}

#[test]
fn the_bigtiff_threshold_counts_samples_directories_and_strip_tables() {
    // A 640x512 float32 frame: 1 310 720 samples bytes + 4096 + 8 * 512 of tags and tables.
    let (page, h) = (640 * 512 * 4, 512);
    let per_page = page + 4096 + 8 * 512;
    assert_eq!(tiff_bytes(1, page, h), per_page);
    let fit = CLASSIC_TIFF_MAX_BYTES / per_page;
    assert!(!needs_big_tiff(TiffFlavour::Auto, Some(fit), page, h));
    assert!(needs_big_tiff(TiffFlavour::Auto, Some(fit + 1), page, h));
    // The limit leaves room below 4 GiB, and a count that overflows saturates.
    const { assert!(CLASSIC_TIFF_MAX_BYTES < 1 << 32) };
    const { assert!(CLASSIC_TIFF_MAX_BYTES > (1 << 32) - (64 << 20)) };
    assert!(needs_big_tiff(TiffFlavour::Auto, Some(u64::MAX), page, h));
    // Unknown length: BigTIFF, which cannot fail at 4 GiB; forced flavours win.
    assert!(needs_big_tiff(TiffFlavour::Auto, None, page, h));
    assert!(!needs_big_tiff(
        TiffFlavour::Classic,
        Some(u64::MAX),
        page,
        h
    ));
    assert!(needs_big_tiff(TiffFlavour::Big, Some(1), page, h));
}

fn tiff_version(p: &Path) -> u16 {
    let b = std::fs::read(p).unwrap();
    assert_eq!(&b[..2], b"II");
    u16::from_le_bytes([b[2], b[3]])
}

#[test]
fn a_forced_bigtiff_reads_back_through_the_tiff_crate_and_our_readers() {
    let dir = tempfile::tempdir().unwrap();
    for (flavour, expected, version) in [
        (TiffFlavour::Big, Some(5), 43),
        (TiffFlavour::Auto, None, 43),
        (TiffFlavour::Auto, Some(5), 42),
        (TiffFlavour::Classic, None, 42),
    ] {
        let p = dir.path().join("seq.tiff");
        let mut sink = FrameSink::create(&p, SampleFormat::U16, "png").unwrap();
        sink.set_tiff_flavour(flavour);
        if let Some(n) = expected {
            sink.expect_frames(n);
        }
        for k in 0..5 {
            sink.push(&frame(k)).unwrap();
        }
        sink.finish().unwrap();
        assert_eq!(tiff_version(&p), version, "{flavour:?} {expected:?}");
        // The tiff crate's own decoder, page by page.
        let mut dec = tiff::decoder::Decoder::new(std::fs::File::open(&p).unwrap()).unwrap();
        for k in 0..5u16 {
            let tiff::decoder::DecodingResult::U16(v) = dec.read_image().unwrap() else {
                panic!("not 16-bit")
            };
            assert_eq!(v, frame(k).to_u16_interleaved());
            assert_eq!(dec.more_images(), k < 4);
            if k < 4 {
                dec.next_image().unwrap();
            }
        }
        // Ours: one page, and the stream.
        assert_eq!(read_image_page(&p, 3).unwrap().image, frame(3));
        assert_eq!(crate::count_tiff_pages(&p).unwrap(), 5);
        let frames: Vec<Loaded> = FrameSource::open(&p, None, DecodeLimits::default())
            .unwrap()
            .collect::<std::result::Result<_, _>>()
            .unwrap();
        assert_eq!(frames.len(), 5);
        for (k, f) in frames.iter().enumerate() {
            assert_eq!(f.image, frame(k as u16));
        }
    }
}

#[test]
fn a_classic_tiff_refuses_the_page_that_would_pass_4_gib_and_names_the_remedy() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("long.tiff");
    let mut sink = FrameSink::create_staged(
        &p,
        &{
            let s = dir.path().join(".staged");
            std::fs::write(&s, b"").unwrap();
            s
        },
        SampleFormat::U16,
        "png",
    )
    .unwrap();
    sink.expect_frames(2);
    sink.push(&frame(0)).unwrap();
    // As if the pages so far had filled the classic TIFF.
    let SinkKind::Tiff(out) = &mut sink.kind else {
        panic!("a TIFF sink")
    };
    out.bytes = CLASSIC_TIFF_MAX_BYTES - 10;
    let e = sink.push(&frame(1)).unwrap_err().to_string();
    assert!(e.contains("frame 1") && e.contains("4 GiB"), "{e}");
    assert!(e.contains("long.zarr") && e.contains("BigTIFF"), "{e}");
    assert!(e.contains("out"), "{e}");
}

fn open_array(p: &Path) -> Array<FilesystemStore> {
    Array::open(Arc::new(FilesystemStore::new(p).unwrap()), "/").unwrap()
}

#[test]
fn a_zarr_sink_writes_one_chunk_per_frame_with_attributes_and_the_final_shape() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("t.zarr");
    let mut sink = FrameSink::create(&p, SampleFormat::F32, "tiff").unwrap();
    sink.set_attribute("unit", serde_json::json!("C"));
    let frames: Vec<Image> = (0..3)
        .map(|k| {
            let v: Vec<f32> = (0..12).map(|i| i as f32 * 0.5 - k as f32).collect();
            Image::grey(4, 3, v).unwrap()
        })
        .collect();
    for (k, f) in frames.iter().enumerate() {
        sink.push_with(f, serde_json::json!({"index": 99, "timestamp": k}))
            .unwrap();
    }
    assert!(!p.exists(), "nothing before finish");
    sink.finish().unwrap();
    assert!(p.join(crate::OUTPUT_MARKER).is_file());
    let a = open_array(&p);
    assert_eq!(a.shape(), &[3, 3, 4]);
    assert_eq!(a.chunk_grid_shape(), &[3, 1, 1]);
    assert_eq!(a.data_type(), &zarrs::array::data_type::float32());
    for (k, f) in frames.iter().enumerate() {
        let got: Vec<f32> = a.retrieve_chunk(&[k as u64, 0, 0]).unwrap();
        assert_eq!(got, f.plane(0));
    }
    let attrs = a.attributes();
    assert_eq!(attrs["unit"], "C");
    let entries = attrs["frames"].as_array().unwrap();
    assert_eq!(entries.len(), 3);
    // The sink's index wins over one in the caller's metadata.
    assert_eq!(entries[2], serde_json::json!({"index": 2, "timestamp": 2}));
    let meta: serde_json::Value =
        serde_json::from_slice(&std::fs::read(p.join("zarr.json")).unwrap()).unwrap();
    assert_eq!(meta["dimension_names"], serde_json::json!(["t", "y", "x"]));
    assert_eq!(
        meta["chunk_grid"]["configuration"]["chunk_shape"],
        serde_json::json!([1, 3, 4])
    );
}

#[test]
fn a_zarr_sink_keeps_integer_depths_and_colour_and_refuses_a_size_change() {
    let dir = tempfile::tempdir().unwrap();
    let staging = dir.path().join(".staged");
    std::fs::create_dir(&staging).unwrap();
    let target = dir.path().join("v.zarr");
    let mut sink = FrameSink::create_staged(&target, &staging, SampleFormat::U16, "tiff").unwrap();
    sink.push(&frame(1)).unwrap();
    sink.push(&frame(2)).unwrap();
    sink.finish().unwrap();
    assert!(!target.exists(), "a staged store is the caller's to move");
    let a = open_array(&staging);
    assert_eq!(a.shape(), &[2, 4, 6]);
    assert_eq!(a.data_type(), &zarrs::array::data_type::uint16());
    let got: Vec<u16> = a.retrieve_chunk(&[1, 0, 0]).unwrap();
    assert_eq!(got, frame(2).to_u16_interleaved());
    assert_eq!(a.attributes()["frames"][1], serde_json::json!({"index": 1}));

    let rgb = Image::new(2, 1, vec![vec![1.0, 2.0], vec![3.0, 4.0], vec![5.0, 6.0]]).unwrap();
    let p = dir.path().join("c.zarr");
    let mut sink = FrameSink::create(&p, SampleFormat::U8, "tiff").unwrap();
    sink.push(&rgb).unwrap();
    let e = sink.push(&frame(0)).unwrap_err().to_string();
    assert!(e.contains("frame 1") && e.contains("one size"), "{e}");
    drop(sink);
    assert!(!p.exists(), "a failed sink leaves nothing");
    let mut sink = FrameSink::create(&p, SampleFormat::U8, "tiff").unwrap();
    sink.push(&rgb).unwrap();
    sink.finish().unwrap();
    let a = open_array(&p);
    assert_eq!(a.shape(), &[1, 1, 2, 3]);
    let got: Vec<u8> = a.retrieve_chunk(&[0, 0, 0, 0]).unwrap();
    assert_eq!(got, vec![1, 3, 5, 2, 4, 6]);
}

#[test]
fn an_existing_store_that_is_not_photonlabs_is_refused_and_kept() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("user.zarr");
    std::fs::create_dir(&p).unwrap();
    std::fs::write(p.join("zarr.json"), b"{}").unwrap();
    let e = FrameSink::create(&p, SampleFormat::F32, "tiff").unwrap_err();
    assert!(e.to_string().contains("not a photonlab output"), "{e}");
    assert_eq!(std::fs::read(p.join("zarr.json")).unwrap(), b"{}");
}

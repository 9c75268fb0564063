//! Radiometric JPEGs: the committed test files (`tests/data/rjpeg/`) are what the generator
//! produces, they read back to the bundled T420 frame's counts, calibration and temperatures,
//! every malformed variant is refused with a precise error, and no mutation makes a reader
//! panic.

#[path = "common/rjpeg_testdata.rs"]
mod rjpeg_testdata;

use photonlab_core::{CoreError, Image, SampleFormat};
use photonlab_io::flir::{decode_flir, read_flir, FlirContainer};
use photonlab_io::flir_meta::RawEncoding;
use photonlab_io::radiometry::TemperatureOptions;
use photonlab_io::rjpeg::{encode_jpeg, flir_segments, MAX_FLIR_CHUNK};
use photonlab_io::{decode_image, read_image, DecodeLimits};
use proptest::prelude::*;
use std::path::{Path, PathBuf};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn data(name: &str) -> PathBuf {
    root().join("tests/data/rjpeg").join(name)
}

fn t420() -> photonlab_io::flir::FlirFile {
    read_flir(&root().join("../../assets/infrared/flir_t420.fff")).expect("the bundled T420 frame")
}

#[test]
fn committed_files_are_what_the_generator_writes() {
    let generated = rjpeg_testdata::generate(&root().join("../../assets"));
    assert_eq!(generated.len(), rjpeg_testdata::NAMES.len());
    for (name, bytes) in generated {
        let committed = std::fs::read(data(name)).unwrap();
        assert!(
            committed == bytes,
            "{name} differs from the generator's output: rerun `cargo run -p photonlab-tools --bin make_rjpeg_testdata`"
        );
    }
}

#[test]
fn t420_rjpegs_read_back_to_the_fff_frame() {
    let fff = t420();
    let t_fff = fff.temperatures(&TemperatureOptions::default()).unwrap();
    for (name, enc, segments) in [
        ("t420_raw.jpg", RawEncoding::U16Le, 3),
        ("t420_png.jpg", RawEncoding::PngSwapped, 2),
    ] {
        let bytes = std::fs::read(data(name)).unwrap();
        let segs = flir_segments(Path::new(name), &bytes).unwrap();
        assert_eq!(segs.len(), segments, "{name}");
        // Split at the APP1 limit: every segment but the last is full.
        assert!(segs[..segs.len() - 1]
            .iter()
            .all(|s| s.chunk.len() == MAX_FLIR_CHUNK));
        let f = read_flir(&data(name)).unwrap();
        assert_eq!(f.metadata.container, FlirContainer::RadiometricJpeg);
        assert_eq!(f.metadata.raw_encoding, enc, "{name}");
        assert!(f.metadata.big_endian);
        assert_eq!(f.metadata.creator, "photonlab");
        assert_eq!(f.counts, fff.counts, "{name}");
        assert_eq!(f.calibration().unwrap(), fff.calibration().unwrap());
        let cam = f.metadata.camera.as_ref().unwrap();
        assert_eq!(cam.camera_model.as_deref(), Some("FLIR T420 (with SC"));
        let t = f.temperatures(&TemperatureOptions::default()).unwrap();
        assert_eq!(t.image, t_fff.image, "{name}");
        // The visible photo: the astronaut crop, through JPEG at quality 85.
        let vis = f.visible.as_ref().expect("visible photo");
        assert_eq!((vis.width(), vis.height(), vis.channels()), (160, 120, 3));
        let src = read_image(&root().join("../../assets/images/astronaut.png"))
            .unwrap()
            .image
            .crop(180, 60, 160, 120)
            .unwrap();
        let mad: f64 = (0..3)
            .map(|c| {
                vis.plane(c)
                    .iter()
                    .zip(src.plane(c))
                    .map(|(a, b)| f64::from((a - b).abs()))
                    .sum::<f64>()
            })
            .sum::<f64>()
            / (3.0 * 160.0 * 120.0);
        assert!(mad < 6.0, "{name}: visible photo mean |diff| {mad}");
        // decode_image by extension gives the thermal counts, 16-bit.
        let l = read_image(&data(name)).unwrap();
        assert_eq!(l.format, SampleFormat::U16);
        assert_eq!(l.image, fff.counts);
    }
}

#[test]
fn the_big_endian_crop_reads_back() {
    let f = read_flir(&data("crop_be.jpg")).unwrap();
    assert_eq!(f.metadata.raw_encoding, RawEncoding::U16Be);
    assert_eq!(f.counts, t420().counts.crop(0, 0, 64, 48).unwrap());
    assert_eq!(f.calibration().unwrap(), t420().calibration().unwrap());
    assert!(f.visible.is_none());
    assert_eq!(
        flir_segments(
            Path::new("crop_be.jpg"),
            &std::fs::read(data("crop_be.jpg")).unwrap()
        )
        .unwrap()
        .len(),
        4
    );
}

#[test]
fn malformed_files_are_refused_with_the_reason() {
    for (name, says) in [
        ("bad_missing_segment.jpg", "segment 1 of 4 is missing"),
        ("bad_segment_count.jpg", "disagree on their count"),
        ("bad_duplicate_index.jpg", "segment 1 appears twice"),
        ("bad_truncated.jpg", "truncated JPEG"),
        ("bad_truncated_fff.jpg", "does not fit"),
    ] {
        for e in [
            read_flir(&data(name)).unwrap_err(),
            read_image(&data(name)).unwrap_err(),
        ] {
            assert!(matches!(e, CoreError::Decoding { .. }), "{name}: {e}");
            assert!(e.to_string().contains(says), "{name}: {e}");
        }
    }
}

#[test]
fn a_plain_jpeg_reads_as_an_8_bit_image_but_has_no_thermal_data() {
    let im = Image::new(
        16,
        8,
        vec![vec![200.0; 128], vec![100.0; 128], vec![50.0; 128]],
    )
    .unwrap();
    let jpg = encode_jpeg(&im, 95).unwrap();
    let l = decode_image(Path::new("photo.jpeg"), &jpg, DecodeLimits::default()).unwrap();
    assert_eq!(l.format, SampleFormat::U8);
    assert_eq!(l.image.channels(), 3);
    assert!((l.image.mean(0) - 200.0).abs() < 3.0);
    let e = decode_flir(Path::new("photo.jpeg"), &jpg, DecodeLimits::default()).unwrap_err();
    assert!(e.to_string().contains("not a radiometric JPEG"), "{e}");
}

#[test]
fn limits_apply_to_the_thermal_image_inside() {
    let tight = DecodeLimits {
        max_dimension: 100,
        max_bytes: 1 << 24,
    };
    for name in ["t420_raw.jpg", "t420_png.jpg"] {
        let bytes = std::fs::read(data(name)).unwrap();
        assert!(matches!(
            decode_image(Path::new(name), &bytes, tight),
            Err(CoreError::Limits(_))
        ));
    }
}

fn corpus() -> Vec<Vec<u8>> {
    rjpeg_testdata::NAMES[2..]
        .iter()
        .map(|n| std::fs::read(data(n)).expect("a committed test file"))
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]
    // Fuzz targets seeded by the committed corpus: byte mutations, insertions and cuts of the
    // small R-JPEGs never make the readers panic.
    #[test]
    fn rjpeg_readers_never_panic_on_mutations(
        which in 0usize..6,
        edits in proptest::collection::vec((any::<usize>(), any::<u8>(), 0u8..3), 1..8),
    ) {
        let mut b = corpus()[which].clone();
        for (pos, val, kind) in edits {
            if b.is_empty() {
                break;
            }
            let i = pos % b.len();
            match kind {
                0 => b[i] = val,
                1 => b.insert(i, val),
                _ => b.truncate(i),
            }
        }
        let l = DecodeLimits::default();
        let _ = decode_image(Path::new("f.jpg"), &b, l);
        let _ = decode_flir(Path::new("f.jpg"), &b, l);
    }

    #[test]
    fn rjpeg_readers_never_panic_on_arbitrary_bytes(
        tail in proptest::collection::vec(any::<u8>(), 0..600),
    ) {
        let mut b = vec![0xFF, 0xD8, 0xFF, 0xE1];
        b.extend(tail);
        let _ = decode_image(Path::new("f.jpg"), &b, DecodeLimits::default());
        let _ = decode_flir(Path::new("f.jpg"), &b, DecodeLimits::default());
    }
}

#[test]
fn a_directory_of_rjpegs_is_a_frame_stream_of_counts() {
    use photonlab_io::stream::FrameSource;
    let d = tempfile::tempdir().unwrap();
    std::fs::copy(data("t420_raw.jpg"), d.path().join("f0.jpg")).unwrap();
    std::fs::copy(data("t420_png.jpg"), d.path().join("f1.jpeg")).unwrap();
    let frames: Vec<_> = FrameSource::open(d.path(), None, DecodeLimits::default())
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap();
    assert_eq!(frames.len(), 2);
    let want = t420().counts;
    for f in &frames {
        assert_eq!(f.format, SampleFormat::U16);
        assert_eq!(f.image.plane(0), want.plane(0));
    }
}

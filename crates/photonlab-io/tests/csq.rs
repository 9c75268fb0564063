//! FLIR `.csq` sequences (JPEG-LS frames): the committed fixtures are what their writer
//! writes, decode to the counts they were made from on every frame, convert to the same
//! temperatures as the same frames written uncompressed; every malformed `.csq` of the
//! bad-input corpus is refused naming its frame; random images round-trip through the
//! encoder and photonlab's raw-record decoder.
#![allow(clippy::unwrap_used)]

#[path = "support/synth.rs"]
mod synth;

#[path = "support/csq_fixtures.rs"]
mod csq_fixtures;

use csq_fixtures::Frame;
use photonlab_core::{CoreError, Image};
use photonlab_io::flir::{decode_flir, FlirSequence, SequenceEnd};
use photonlab_io::flir_meta::{decode_raw_record, RawEncoding, IMAGE_RECORD_HEADER_LEN};
use photonlab_io::radiometry::TemperatureOptions;
use photonlab_io::stream::StreamError;
use photonlab_io::DecodeLimits;
use photonlab_io::FrameRange;
use proptest::prelude::*;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn assets() -> PathBuf {
    root().join("assets")
}

/// Every fixture with the frames it was written from.
fn fixtures() -> Vec<(PathBuf, Vec<Frame>)> {
    let dir = assets().join("infrared");
    vec![
        (
            dir.join(csq_fixtures::T420_CSQ),
            csq_fixtures::t420_frames(&assets()).unwrap(),
        ),
        (
            dir.join(csq_fixtures::SYNTHETIC_CSQ),
            csq_fixtures::synthetic_frames().unwrap(),
        ),
    ]
}

#[test]
fn the_committed_csq_fixtures_are_what_the_writer_writes() {
    let mut total = 0;
    for (name, bytes) in csq_fixtures::fixtures(&assets()).unwrap() {
        let have = std::fs::read(assets().join("infrared").join(name)).unwrap();
        assert!(
            have == bytes,
            "{name} differs from the writer's; regenerate: cargo run -p photonlab-tools --bin make_csq -- assets/infrared"
        );
        total += have.len();
    }
    assert!(total < 1_000_000, "the .csq fixtures are {total} bytes");
}

#[test]
fn the_bundled_jpeg_ls_stream_decodes_to_its_samples() {
    let (samples, w, h) = jpegls::decode(&synth::JLS_RAMP_8X6, 8, 6).unwrap();
    assert_eq!((w, h), (8, 6));
    assert_eq!(samples, synth::jls_ramp_samples());
}

#[test]
fn every_frame_round_trips_its_counts_exactly() {
    for (path, frames) in fixtures() {
        let seq = FlirSequence::open(&path).unwrap();
        assert_eq!(seq.len(), frames.len(), "{}", path.display());
        for (i, f) in frames.iter().enumerate() {
            let got = seq.frame(i).unwrap();
            assert_eq!(got.counts, f.counts, "{} frame {i}", path.display());
            assert_eq!(got.metadata.raw_encoding, RawEncoding::JpegLs);
            let cam = got.metadata.camera.as_ref().unwrap();
            assert_eq!(cam.date_time_original, f.camera.date_time_original);
            assert_eq!(cam.calibration, f.camera.calibration);
        }
        let read: Vec<_> = seq
            .frames(FrameRange::ALL)
            .unwrap()
            .map(Result::unwrap)
            .collect();
        assert_eq!(read.len(), frames.len());
        for (i, (got, f)) in read.iter().zip(&frames).enumerate() {
            assert_eq!(got.counts, f.counts, "{} read, frame {i}", path.display());
        }
    }
    // The first frame alone, as `decode_flir` reads an FFF.
    let (path, frames) = &fixtures()[0];
    let first = decode_flir(path, &std::fs::read(path).unwrap(), DecodeLimits::default()).unwrap();
    assert_eq!(first.counts, frames[0].counts);
}

/// Temperatures with NaN compared as NaN.
fn same_temperatures(a: &Image, b: &Image) -> bool {
    a.width() == b.width()
        && a.height() == b.height()
        && a.planes().iter().zip(b.planes()).all(|(p, q)| {
            p.iter()
                .zip(q.iter())
                .all(|(x, y)| x.to_bits() == y.to_bits())
        })
}

#[test]
fn every_frame_reads_the_temperatures_of_the_same_frame_as_fff() {
    let tmp = tempfile::tempdir().unwrap();
    let opts = TemperatureOptions::default();
    for (path, frames) in fixtures() {
        let seq = FlirSequence::open(&path).unwrap();
        let mut means = Vec::new();
        for (i, f) in frames.iter().enumerate() {
            let fff = tmp.path().join(format!("frame{i}.fff"));
            std::fs::write(
                &fff,
                csq_fixtures::fff_frame(f, RawEncoding::U16Le).unwrap(),
            )
            .unwrap();
            let want = photonlab_io::flir::read_flir(&fff)
                .unwrap()
                .temperatures(&opts);
            let got = seq.frame(i).unwrap().temperatures(&opts);
            match (got, want) {
                (Ok(g), Ok(w)) => {
                    assert!(
                        same_temperatures(&g.image, &w.image),
                        "{} frame {i}",
                        path.display()
                    );
                    let finite: Vec<f32> = g.image.planes()[0]
                        .iter()
                        .copied()
                        .filter(|v| v.is_finite())
                        .collect();
                    means.push(
                        finite.iter().map(|&v| f64::from(v)).sum::<f64>() / finite.len() as f64,
                    );
                }
                (Err(g), Err(w)) => assert_eq!(
                    g.to_string()
                        .replace(&path.display().to_string(), "F")
                        .replace(&format!(" frame {i}"), ""),
                    w.to_string().replace(&fff.display().to_string(), "F")
                ),
                (g, w) => panic!("{} frame {i}: {g:?} vs {w:?}", path.display()),
            }
        }
        // The calibration differs per frame, so do the temperatures.
        for pair in means.windows(2) {
            assert!(
                (pair[0] - pair[1]).abs() > 1e-3,
                "{}: {means:?}",
                path.display()
            );
        }
    }
}

/// The malformed `.csq` files of the bad-input corpus and the frame each must be refused at.
const BAD: [(&str, usize); 9] = [
    ("csq_sof_size_mismatch.csq", 1),
    ("csq_sof_huge.csq", 1),
    ("csq_truncated_scan.csq", 1),
    ("csq_lse_t1_above_t2.csq", 1),
    ("csq_lse_reset_below_3.csq", 1),
    ("csq_lse_maxval_above_precision.csq", 1),
    ("csq_lse_mapping_table.csq", 1),
    ("csq_raw_in_subtype_4.csq", 1),
    ("csq_truncated_last_frame.csq", 2),
];

#[test]
fn every_malformed_csq_is_refused_naming_its_frame() {
    let dir = root().join("tests/corpus/bad");
    for (name, bad) in BAD {
        let path = dir.join(name);
        let seq = FlirSequence::open(&path).unwrap();
        for i in 0..bad {
            assert!(seq.frame(i).is_ok(), "{name}: frame {i} is intact");
        }
        let items: Vec<_> = seq.frames(FrameRange::ALL).unwrap().collect();
        // The frames before the bad one, then its error, which ends the range.
        assert_eq!(items.len(), bad + 1, "{name}");
        assert!(items[..bad].iter().all(Result::is_ok), "{name}");
        let msg = match &items[bad] {
            Ok(_) => panic!("{name}: frame {bad} accepted"),
            Err(StreamError::Truncated { complete, .. }) => {
                assert_eq!((*complete, name), (bad, "csq_truncated_last_frame.csq"));
                assert!(matches!(seq.end(), SequenceEnd::Truncated { frame: 2, .. }));
                items[bad].as_ref().unwrap_err().to_string()
            }
            Err(StreamError::Core(e)) => {
                assert!(matches!(e, CoreError::Decoding { .. }), "{name}: {e:?}");
                let one = seq.frame(bad).unwrap_err();
                assert_eq!(one.to_string(), e.to_string(), "{name}");
                e.to_string()
            }
        };
        assert!(!msg.contains('\n'), "{name}: {msg}");
        assert!(msg.contains(&format!("frame {bad} ")), "{name}: {msg}");
    }
}

/// A raw thermal record holding `stream` for a `w`x`h` image.
fn jls_record(w: usize, h: usize, stream: &[u8]) -> Vec<u8> {
    let mut r = synth::raw_record(w as u16, h as u16, stream);
    r.truncate(IMAGE_RECORD_HEADER_LEN + stream.len());
    r
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn random_images_round_trip_through_the_record_decoder(
        w in 1usize..40,
        h in 1usize..40,
        bits in 2u8..=16,
        seed in any::<u64>(),
    ) {
        let mut x = seed | 1;
        let max = (1u32 << bits) - 1;
        let samples: Vec<u16> = (0..w * h)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                ((x >> 20) as u32 % (max + 1)) as u16
            })
            .collect();
        let mut stream = Vec::new();
        let mut opts = jpegls::EncodeOptions::default();
        opts.precision = Some(bits);
        jpegls::encode_with_options(&samples, w as u32, h as u32, &opts, &mut stream).unwrap();
        let rec = jls_record(w, h, &stream);
        let got = decode_raw_record(Path::new("p.csq"), &rec, None, DecodeLimits::default()).unwrap();
        prop_assert_eq!(got.encoding, RawEncoding::JpegLs);
        prop_assert_eq!(got.counts, Image::from_u16(w, h, 1, &samples).unwrap());
    }
}

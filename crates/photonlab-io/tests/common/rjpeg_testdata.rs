//! The generator of the radiometric-JPEG test files in `tests/data/rjpeg/`, shared by the
//! tool that writes them (`cargo run -p photonlab-tools --bin make_rjpeg_testdata`) and
//! the test that checks the committed files are what it produces.
//!
//! Inputs: the bundled FLIR T420 frame (`assets/infrared/flir_t420.fff`) and a crop of
//! `assets/images/astronaut.png` standing in for the visible photo.
//!
//! - `t420_raw.jpg`: the whole T420 frame, raw counts as uncompressed little-endian u16
//!   (subtype 2), the T420 camera-info record as is, a 160x120 visible JPEG (record type 14);
//!   FFF header and directory big-endian as cameras write them; split at the 64 KiB APP1 limit
//!   (3 FLIR segments).
//! - `t420_png.jpg`: the same with the counts as a 16-bit PNG with byte-swapped samples
//!   (subtype 3, the FLIR camera convention).
//! - `crop_be.jpg`: the 64x48 top-left crop, everything big-endian (camera-info record
//!   re-encoded, raw u16 big-endian, subtype 1), no visible photo, cut into 2000-byte chunks
//!   (4 FLIR segments).
//! - malformed variants of `crop_be.jpg` for the error tests and the fuzz corpus:
//!   `bad_missing_segment.jpg` (segment 1 removed), `bad_segment_count.jpg` (the last segment
//!   announces 5 segments, the others 4), `bad_duplicate_index.jpg` (segment 2 relabelled 1),
//!   `bad_truncated.jpg` (the file cut inside segment 2), `bad_truncated_fff.jpg` (a consistent
//!   segment set whose FFF lost its last 100 bytes).

// A generator of fixed test data: a failure is a broken checkout, reported by the panic.
#![allow(dead_code, clippy::unwrap_used)]

use photonlab_core::Image;
use photonlab_io::flir_meta::{
    build_fff, encode_camera_info, encode_embedded_image_record, encode_raw_record,
    parse_camera_info, parse_fff_directory, raw_subtype, FffRecordData, RawEncoding,
    RECORD_CAMERA_INFO, RECORD_EMBEDDED_IMAGE, RECORD_RAW,
};
use photonlab_io::rjpeg::{encode_jpeg, flir_segments, write_rjpeg, RjpegOptions};
use photonlab_io::{decode_fff, read_image, DecodeLimits};
use std::path::Path;

/// Names of the generated files, in generation order.
pub const NAMES: [&str; 8] = [
    "t420_raw.jpg",
    "t420_png.jpg",
    "crop_be.jpg",
    "bad_missing_segment.jpg",
    "bad_segment_count.jpg",
    "bad_duplicate_index.jpg",
    "bad_truncated.jpg",
    "bad_truncated_fff.jpg",
];

/// The thermal counts stretched to 0..255 for the displayed JPEG.
fn display_of(counts: &Image) -> Image {
    let (lo, hi) = counts.min_max();
    let scale = 255.0 / (hi - lo).max(1.0);
    let data = counts
        .plane(0)
        .iter()
        .map(|&v| ((v - lo) * scale).round())
        .collect();
    Image::grey(counts.width(), counts.height(), data).unwrap()
}

/// Offsets of the FLIR segments of a JPEG.
fn segment_offsets(jpg: &[u8]) -> Vec<usize> {
    flir_segments(Path::new("x.jpg"), jpg)
        .unwrap()
        .iter()
        .map(|s| s.offset)
        .collect()
}

/// Every test file, as (name, bytes), generated from the bundled assets under `assets`.
pub fn generate(assets: &Path) -> Vec<(&'static str, Vec<u8>)> {
    let fff_path = assets.join("infrared/flir_t420.fff");
    let fff = std::fs::read(&fff_path).unwrap();
    let dir = parse_fff_directory(&fff_path, &fff).unwrap();
    let camera_record = dir
        .data(&fff, dir.find(RECORD_CAMERA_INFO).unwrap())
        .to_vec();
    let counts = decode_fff(&fff_path, &fff, DecodeLimits::default())
        .unwrap()
        .image;
    let astronaut = read_image(&assets.join("images/astronaut.png"))
        .unwrap()
        .image;
    let visible = astronaut.crop(180, 60, 160, 120).unwrap();
    let visible_jpg = encode_jpeg(&visible, 85).unwrap();

    let t420 = |enc: RawEncoding| {
        let records = [
            FffRecordData {
                record_type: RECORD_CAMERA_INFO,
                subtype: 1,
                version: 100,
                data: camera_record.clone(),
            },
            FffRecordData {
                record_type: RECORD_RAW,
                subtype: raw_subtype(enc),
                version: 100,
                data: encode_raw_record(&counts, enc).unwrap(),
            },
            FffRecordData {
                record_type: RECORD_EMBEDDED_IMAGE,
                subtype: 1,
                version: 100,
                data: encode_embedded_image_record(160, 120, &visible_jpg).unwrap(),
            },
        ];
        let fff = build_fff("photonlab", true, &records).unwrap();
        write_rjpeg(&display_of(&counts), &fff, &RjpegOptions::default()).unwrap()
    };
    let raw = t420(RawEncoding::U16Le);
    let png = t420(RawEncoding::PngSwapped);

    // The big-endian crop.
    let crop = counts.crop(0, 0, 64, 48).unwrap();
    let mut info = parse_camera_info(&fff_path, &camera_record).unwrap();
    info.width = 64;
    info.height = 48;
    let crop_fff = |cut: usize| {
        let records = [
            FffRecordData {
                record_type: RECORD_CAMERA_INFO,
                subtype: 1,
                version: 100,
                data: encode_camera_info(&info, true).unwrap(),
            },
            FffRecordData {
                record_type: RECORD_RAW,
                subtype: raw_subtype(RawEncoding::U16Be),
                version: 100,
                data: encode_raw_record(&crop, RawEncoding::U16Be).unwrap(),
            },
        ];
        let mut f = build_fff("photonlab", true, &records).unwrap();
        f.truncate(f.len() - cut);
        f
    };
    let small = RjpegOptions {
        jpeg_quality: 80,
        max_chunk: 2000,
    };
    let crop_jpg = write_rjpeg(&display_of(&crop), &crop_fff(0), &small).unwrap();
    let segs = segment_offsets(&crop_jpg);
    assert_eq!(segs.len(), 4, "the crop must take 4 FLIR segments");
    // Segment layout: FF E1, u16 length, "FLIR\0", 01, index, last.
    let (index_at, last_at) = (10, 11);

    let mut missing = crop_jpg.clone();
    missing.drain(segs[1]..segs[2]);
    let mut count = crop_jpg.clone();
    count[segs[3] + last_at] = 4;
    let mut duplicate = crop_jpg.clone();
    duplicate[segs[2] + index_at] = 1;
    let truncated = crop_jpg[..segs[2] + 100].to_vec();
    let truncated_fff = write_rjpeg(&display_of(&crop), &crop_fff(100), &small).unwrap();

    vec![
        (NAMES[0], raw),
        (NAMES[1], png),
        (NAMES[2], crop_jpg),
        (NAMES[3], missing),
        (NAMES[4], count),
        (NAMES[5], duplicate),
        (NAMES[6], truncated),
        (NAMES[7], truncated_fff),
    ]
}

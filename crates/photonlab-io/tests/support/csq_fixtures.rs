//! The committed `.csq` fixtures (`assets/infrared/*.csq`) and the large benchmark sequence:
//! their frames (counts and camera-info record) and the bytes photonlab's FFF builders and
//! JPEG-LS encoder write for them.
//!
//! Written by `cargo run -p photonlab-tools --bin make_csq -- assets/infrared`;
//! `tests/csq.rs` checks that the committed files are exactly what this writes (the bytes
//! depend on the pinned `pure_jpegls` encoder: a new encoder version means regenerating).
#![allow(dead_code)]

use photonlab_core::error::Result;
use photonlab_core::Image;
use photonlab_io::flir::read_flir;
use photonlab_io::flir_meta::{
    build_fff, encode_camera_info, encode_raw_record, raw_subtype, CameraInfo, FffRecordData,
    FlirDateTime, RawEncoding, RECORD_CAMERA_INFO, RECORD_RAW,
};
use photonlab_io::radiometry::Calibration;
use std::path::Path;

/// The fixture of three frames made from the bundled T420 frame.
pub const T420_CSQ: &str = "flir_t420_3frames.csq";
/// The synthetic 16-bit fixture (near-constant, full-range noise, gradient, 12-bit scene).
pub const SYNTHETIC_CSQ: &str = "synthetic_16bit.csq";
/// Width and height of the synthetic fixture's frames.
pub const SYNTHETIC_SIZE: (usize, usize) = (64, 48);
/// Width and height of the benchmark sequence's frames.
pub const BENCH_SIZE: (usize, usize) = (640, 512);

/// One frame to write: its counts and its camera-info record.
#[derive(Clone, Debug)]
pub struct Frame {
    /// One plane of counts (u16 values).
    pub counts: Image,
    /// The frame's camera-info record (calibration, date).
    pub camera: CameraInfo,
}

/// First timestamp of the fixtures (2026-01-01T00:00:00Z); frames are 1/30 s apart.
const T0: u32 = 1_767_225_600;

fn timestamp(k: usize) -> FlirDateTime {
    let ms = (k as u32 * 1000) / 30;
    FlirDateTime::from_fields(T0 + ms / 1000, ms % 1000, 0)
}

/// Deterministic 32-bit xorshift values from a fixed seed.
fn xorshift(seed: u32) -> impl FnMut() -> u32 {
    let mut x = seed;
    move || {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        x
    }
}

/// Frame `k` of a fixture: calibration shifted per frame (Planck O by 40 k counts, the
/// atmospheric temperature by 3 k °C, the reflected temperature by 2 k °C) so every frame
/// reads different temperatures from the same counts.
fn with_frame_calibration(mut camera: CameraInfo, k: usize) -> CameraInfo {
    if let Some(c) = camera.calibration.as_mut() {
        c.planck_o += 40.0 * k as f64;
        c.atmospheric_temperature += 3.0 * k as f64;
        c.reflected_temperature += 2.0 * k as f64;
    }
    camera.date_time_original = Some(timestamp(k));
    camera
}

/// The T420 fixture's frames: the bundled frame's counts, rolled down by `8 k` rows in
/// frame `k` (so a frame read in the wrong order is seen), each with its own calibration
/// and timestamp.
pub fn t420_frames(assets: &Path) -> Result<Vec<Frame>> {
    let f = read_flir(&assets.join("infrared/flir_t420.fff"))?;
    let camera = f
        .metadata
        .camera
        .clone()
        .unwrap_or_else(|| CameraInfo::from_calibration(Calibration::example_t420(), 0, 0));
    let (w, h) = (f.counts.width(), f.counts.height());
    let counts = f.counts.to_u16_interleaved();
    (0..3)
        .map(|k| {
            let shift = (8 * k) % h;
            let rolled: Vec<u16> = (0..h)
                .flat_map(|y| {
                    let src = (y + h - shift) % h;
                    counts[src * w..(src + 1) * w].iter().copied()
                })
                .collect();
            Ok(Frame {
                counts: Image::from_u16(w, h, 1, &rolled)?,
                camera: with_frame_calibration(camera.clone(), k),
            })
        })
        .collect()
}

/// The synthetic fixture's frames, 64x48: near-constant (run mode, with a few isolated
/// pixels that interrupt runs), full-range noise over 0..=65535, a smooth gradient, and a
/// scene whose counts fit 12 bits.
pub fn synthetic_frames() -> Result<Vec<Frame>> {
    let (w, h) = SYNTHETIC_SIZE;
    let n = w * h;
    let mut rnd = xorshift(0x05EE_DC59);
    let near_constant: Vec<u16> = (0..n)
        .map(|i| if i % 397 == 11 { 18_001 } else { 18_000 })
        .collect();
    let noise: Vec<u16> = (0..n)
        .map(|i| match i {
            0 => 0,
            1 => 65_535,
            _ => (rnd() >> 16) as u16,
        })
        .collect();
    let gradient: Vec<u16> = (0..n)
        .map(|i| (15_000 + 37 * (i % w) + 53 * (i / w)) as u16)
        .collect();
    let twelve_bit: Vec<u16> = (0..n)
        .map(|i| ((i % w) * 40 + (i / w) * 30 + (rnd() % 16) as usize).min(4095) as u16)
        .collect();
    [near_constant, noise, gradient, twelve_bit]
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let mut cal = Calibration::example_t420();
            if k == 3 {
                // Counts of 12 bits read as the T420's range (about 12 000 above Planck O).
                cal.planck_o += 15_000.0;
            }
            Ok(Frame {
                counts: Image::from_u16(w, h, 1, s)?,
                camera: with_frame_calibration(CameraInfo::from_calibration(cal, w, h), k),
            })
        })
        .collect()
}

/// Frame `k` of the benchmark sequence, 640x512: a smooth scene with a warm disc moving
/// across it and sensor-like noise of a few counts (compresses like a real thermal frame).
pub fn bench_frame(k: usize) -> Result<Frame> {
    let (w, h) = BENCH_SIZE;
    let mut rnd = xorshift(0xBE7C_0000 ^ k as u32);
    let (cx, cy) = ((40 + 3 * k) % w, h / 2);
    let s: Vec<u16> = (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            let d2 = (x as i64 - cx as i64).pow(2) + (y as i64 - cy as i64).pow(2);
            let disc = if d2 < 60 * 60 { 900 } else { 0 };
            (17_500 + x + y / 2 + disc + (rnd() % 9) as usize) as u16
        })
        .collect();
    Ok(Frame {
        counts: Image::from_u16(w, h, 1, &s)?,
        camera: with_frame_calibration(
            CameraInfo::from_calibration(Calibration::example_t420(), w, h),
            k % 4,
        ),
    })
}

/// One FFF frame: the raw thermal record (`encoding`; JPEG-LS for a `.csq`, uncompressed for
/// the same frame as an `.fff`) and the camera-info record.
pub fn fff_frame(frame: &Frame, encoding: RawEncoding) -> Result<Vec<u8>> {
    let mut camera = frame.camera.clone();
    camera.width = frame.counts.width();
    camera.height = frame.counts.height();
    build_fff(
        "photonlab",
        false,
        &[
            FffRecordData {
                record_type: RECORD_RAW,
                subtype: raw_subtype(encoding),
                version: 100,
                data: encode_raw_record(&frame.counts, encoding)?,
            },
            FffRecordData {
                record_type: RECORD_CAMERA_INFO,
                subtype: 1,
                version: 100,
                data: encode_camera_info(&camera, false)?,
            },
        ],
    )
}

/// A `.csq`: the frames' FFF records back to back, JPEG-LS compressed.
pub fn csq(frames: &[Frame]) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    for f in frames {
        out.extend(fff_frame(f, RawEncoding::JpegLs)?);
    }
    Ok(out)
}

/// Every committed fixture: (file name under `assets/infrared/`, bytes).
pub fn fixtures(assets: &Path) -> Result<Vec<(&'static str, Vec<u8>)>> {
    Ok(vec![
        (T420_CSQ, csq(&t420_frames(assets)?)?),
        (SYNTHETIC_CSQ, csq(&synthetic_frames()?)?),
    ])
}

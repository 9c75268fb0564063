//! Reading and writing images by file extension, keeping the data's bit depth.
//!
//! | extension | read | write |
//! |---|---|---|
//! | `.png` | 8/16-bit grey, grey+alpha, RGB, RGBA (alpha dropped) | 8/16-bit grey or RGB |
//! | `.tif`, `.tiff` | 8/16-bit and 32-bit float grey, 8/16-bit RGB (first page) | same |
//! | `.pgm`, `.ppm`, `.pnm` | binary P5/P6, 8/16-bit | P5/P6 8/16-bit |
//! | `.fff` | FLIR radiometric frame: the raw 16-bit thermal block ([`flir`]) | - |
//! | `.jpg`, `.jpeg` | FLIR radiometric JPEG: the 16-bit thermal counts ([`rjpeg`]); a plain JPEG: 8-bit grey or RGB | - |
//! | `.img` | MegaWave IM, 8-bit grey ([`megawave`]) | - |
//! | any (`--raw WxH:TYPE`) | headerless u8/u16le/u16be/f32le ([`raw`]) | [`raw::encode_raw`] |
//! | `.gif` | - | animated grey previews of frame streams ([`gif`]) |
//!
//! Decoders run under [`DecodeLimits`] so a forged header cannot make photonlab allocate
//! gigabytes; writers go through [`write_atomic`] (temporary file + rename), so a failure
//! never leaves a half-written file behind.

mod atomic;
pub mod flir;
mod flir_file;
pub mod flir_meta;
pub mod gif;
pub mod megawave;
mod png_pnm;
pub mod raw;
pub mod rjpeg;
pub mod stream;
mod tiff_io;

pub use atomic::{write_atomic, AtomicDir, OUTPUT_MARKER};
pub use flir::decode_fff;
pub use megawave::decode_megawave;
pub use raw::{decode_raw, read_raw, RawSample, RawSpec};

use crate::error::{CoreError, Result};
use crate::image::{Image, SampleFormat};
use std::path::Path;

/// An image as read from disk, with the sample format it was stored in.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The decoded samples, as `f32` planes with their original values (no rescaling).
    pub image: Image,
    /// How they were stored.
    pub format: SampleFormat,
}

/// Safety limits applied by every decoder.
#[derive(Clone, Copy, Debug)]
pub struct DecodeLimits {
    /// The largest width or height accepted.
    pub max_dimension: u32,
    /// The largest decoded size in bytes.
    pub max_bytes: u64,
}

impl Default for DecodeLimits {
    fn default() -> Self {
        DecodeLimits {
            max_dimension: 1 << 16,
            max_bytes: 1 << 30,
        }
    }
}

/// The lower-case extension of `path`, or an error naming the supported ones.
pub fn extension(path: &Path) -> Result<String> {
    path.extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .ok_or_else(|| {
            CoreError::Unsupported(format!(
                "{}: no file extension; use .png, .tif/.tiff or .pgm",
                path.display()
            ))
        })
}

/// Reads an image, choosing the decoder by extension, under the default limits.
pub fn read_image(path: &Path) -> Result<Loaded> {
    read_image_with(path, DecodeLimits::default())
}

/// Reads an image, choosing the decoder by extension, under `limits`.
pub fn read_image_with(path: &Path, limits: DecodeLimits) -> Result<Loaded> {
    // Refuse an unknown extension before touching the file system.
    check_extension(path)?;
    let bytes = std::fs::read(path).map_err(|e| CoreError::io(path, e))?;
    decode_image(path, &bytes, limits)
}

fn check_extension(path: &Path) -> Result<()> {
    match extension(path)?.as_str() {
        "png" | "pgm" | "ppm" | "pnm" | "tif" | "tiff" | "fff" | "img" | "jpg" | "jpeg" => Ok(()),
        other => Err(CoreError::Unsupported(format!(
            "{}: unknown image extension .{other}; use .png, .tif/.tiff or .pgm",
            path.display()
        ))),
    }
}

/// Decodes in-memory file content; `path` only chooses the format and names errors.
pub fn decode_image(path: &Path, bytes: &[u8], limits: DecodeLimits) -> Result<Loaded> {
    match extension(path)?.as_str() {
        "png" | "pgm" | "ppm" | "pnm" => png_pnm::decode(path, bytes, limits),
        "tif" | "tiff" => tiff_io::decode(path, bytes, limits),
        "fff" => flir::decode_fff(path, bytes, limits),
        "img" => megawave::decode_megawave(path, bytes, limits),
        "jpg" | "jpeg" => rjpeg::decode(path, bytes, limits),
        _ => check_extension(path).and(Err(CoreError::Unsupported(String::new()))),
    }
}

/// Encodes `image` as `format` in the file type given by `path`'s extension.
pub fn encode_image(path: &Path, image: &Image, format: SampleFormat) -> Result<Vec<u8>> {
    if !matches!(image.channels(), 1 | 3) {
        return Err(CoreError::Unsupported(format!(
            "{}: cannot write an image with {} planes (1 or 3 only)",
            path.display(),
            image.channels()
        )));
    }
    match extension(path)?.as_str() {
        "png" | "pgm" | "ppm" | "pnm" => png_pnm::encode(path, image, format),
        "tif" | "tiff" => tiff_io::encode(path, image, format),
        "raw" | "bin" => raw::encode_raw(image, RawSample::for_format(format)),
        "fff" | "img" | "jpg" | "jpeg" => Err(CoreError::Unsupported(format!(
            "{}: .fff, .img and .jpg are read-only; write .tiff, .png or .raw",
            path.display()
        ))),
        _ => check_extension(path).and(Err(CoreError::Unsupported(String::new()))),
    }
}

/// Writes `image` atomically as `format` in the file type given by `path`'s extension.
///
/// Integer formats round and clamp (callers that want to preserve data check the range
/// first); PNG and PGM cannot hold floats and refuse [`SampleFormat::F32`].
pub fn write_image(path: &Path, image: &Image, format: SampleFormat) -> Result<()> {
    let bytes = encode_image(path, image, format)?;
    write_atomic(path, &bytes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn ramp(w: usize, h: usize, ch: usize, scale: f32) -> Image {
        let planes = (0..ch)
            .map(|c| {
                (0..w * h)
                    .map(|i| ((i * (c + 1)) % 256) as f32 * scale)
                    .collect()
            })
            .collect();
        Image::new(w, h, planes).unwrap()
    }

    #[test]
    fn round_trips_keep_values_and_depth() {
        let dir = tempfile::tempdir().unwrap();
        let cases = [
            ("a.png", SampleFormat::U8, 1, 1.0),
            ("b.png", SampleFormat::U16, 1, 200.0),
            ("c.png", SampleFormat::U8, 3, 1.0),
            ("d.png", SampleFormat::U16, 3, 250.0),
            ("e.tiff", SampleFormat::U8, 1, 1.0),
            ("f.tif", SampleFormat::U16, 1, 255.0),
            ("g.tiff", SampleFormat::F32, 1, -0.37),
            ("h.tiff", SampleFormat::U16, 3, 3.0),
            ("h2.tiff", SampleFormat::F32, 3, 0.25),
            ("i.pgm", SampleFormat::U8, 1, 1.0),
            ("j.pgm", SampleFormat::U16, 1, 250.0),
            ("k.ppm", SampleFormat::U8, 3, 1.0),
        ];
        for (name, fmt, ch, scale) in cases {
            let im = ramp(7, 5, ch, scale);
            let p = dir.path().join(name);
            write_image(&p, &im, fmt).unwrap();
            let back = read_image(&p).unwrap();
            assert_eq!(back.format, fmt, "{name}");
            assert_eq!(back.image, im, "{name}");
        }
    }

    #[test]
    fn float_png_is_refused_and_nothing_is_written() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("x.png");
        assert!(write_image(&p, &ramp(3, 3, 1, 0.5), SampleFormat::F32).is_err());
        assert!(!p.exists());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn clear_errors_for_bad_files() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("bad.png");
        std::fs::write(&p, b"not a png at all").unwrap();
        assert!(matches!(read_image(&p), Err(CoreError::Decoding { .. })));
        assert!(matches!(
            read_image(&dir.path().join("missing.png")),
            Err(CoreError::Io { .. })
        ));
        assert!(matches!(
            read_image(&dir.path().join("x.bmp")),
            Err(CoreError::Unsupported(_))
        ));
    }

    #[test]
    fn limits_refuse_large_images() {
        let im = ramp(300, 2, 1, 1.0);
        let bytes = encode_image(Path::new("x.png"), &im, SampleFormat::U8).unwrap();
        let limits = DecodeLimits {
            max_dimension: 100,
            max_bytes: 1 << 20,
        };
        assert!(matches!(
            decode_image(Path::new("x.png"), &bytes, limits),
            Err(CoreError::Limits(_))
        ));
        let tif = encode_image(Path::new("x.tiff"), &im, SampleFormat::U16).unwrap();
        assert!(decode_image(Path::new("x.tiff"), &tif, limits).is_err());
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]
        // The readers must never panic, whatever the bytes (a fuzz target in the test suite).
        #[test]
        fn readers_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..2048), ext in 0usize..4) {
            let name = ["f.png", "f.tiff", "f.pgm", "f.ppm"][ext];
            let _ = decode_image(Path::new(name), &bytes, DecodeLimits::default());
        }

        #[test]
        fn readers_never_panic_on_mutated_files(pos in 0usize..400, val in any::<u8>(), ext in 0usize..3) {
            let name = ["f.png", "f.tiff", "f.pgm"][ext];
            let fmt = if ext == 1 { SampleFormat::F32 } else { SampleFormat::U16 };
            let mut bytes = encode_image(Path::new(name), &ramp(9, 4, 1, 1.0), fmt).unwrap();
            let i = pos % bytes.len();
            bytes[i] = val;
            let _ = decode_image(Path::new(name), &bytes, DecodeLimits::default());
        }
    }
}

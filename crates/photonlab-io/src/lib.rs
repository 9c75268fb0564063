//! # photonlab-io
//!
//! photonlab's files: images read and written by extension, keeping the data's bit depth;
//! FLIR radiometric files (`.fff`, radiometric JPEG, `.seq`) with their calibration and the
//! counts-to-temperature chain ([`radiometry`]); frame streams and their sinks ([`stream`]);
//! atomic output ([`write_atomic`], [`AtomicDir`]). Layouts: `docs/formats.md`.
//!
//! ```
//! use photonlab_io::flir::read_flir;
//! use photonlab_io::radiometry::TemperatureOptions;
//! use std::path::Path;
//!
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff");
//! let frame = read_flir(Path::new(path))?;
//! let t = frame.temperatures(&TemperatureOptions::default())?; // °C, the file's emissivity
//! let (lo, hi) = t.finite_range().unwrap();
//! assert!((lo - 22.942).abs() < 1e-3 && (hi - 29.497).abs() < 1e-3);
//! # Ok::<(), photonlab_core::CoreError>(())
//! ```
//!
//! ## Images by extension
//!
//! | extension | read | write |
//! |---|---|---|
//! | `.png` | 8/16-bit grey, grey+alpha, RGB, RGBA (alpha dropped) | 8/16-bit grey or RGB |
//! | `.tif`, `.tiff` | 8/16-bit and 32-bit float grey, 8/16-bit RGB; one page ([`read_image_page`]) | same |
//! | `.pgm`, `.ppm`, `.pnm` | binary P5/P6 (and PAM), 8/16-bit | binary P5 (grey) / P6 (RGB), 8/16-bit big-endian |
//! | `.fff` | FLIR radiometric frame: the raw 16-bit thermal block ([`flir`]) | - |
//! | `.jpg`, `.jpeg` | FLIR radiometric JPEG: the 16-bit thermal counts ([`rjpeg`]); a plain JPEG: 8-bit grey or RGB | - |
//! | `.img` | MegaWave IM, 8-bit grey ([`megawave`]) | - |
//! | any (`--raw WxH:TYPE`) | headerless u8/u16le/u16be/f32le ([`raw`]) | [`raw::encode_raw`] |
//! | `.gif` | - | animated grey previews of frame streams ([`gif`]) |
//!
//! Inputs are read only from regular files ([`check_input_file`]): a missing path, a directory
//! or a device is refused as the user's mistake ([`CoreError::InputPath`]), before anything is
//! read. Decoders run under [`DecodeLimits`] so a forged header cannot make photonlab allocate
//! gigabytes; writers go through [`write_atomic`] (temporary file + rename), so a failure
//! never leaves a half-written file behind.

#![deny(missing_docs)]

mod atomic;
pub mod flir;
mod flir_file;
pub mod flir_meta;
mod flir_seq;
pub mod gif;
pub mod megawave;
mod photo;
mod png_pnm;
pub mod radiometry;
mod range;
pub mod raw;
mod refused;
pub mod rjpeg;
pub mod stream;
mod tiff_io;

pub use atomic::{write_atomic, AtomicDir, OUTPUT_MARKER};
pub use flir::decode_fff;
pub use megawave::decode_megawave;
pub use photonlab_core::input::{check_input_file, open_error, read_input_file};
pub use range::FrameRange;
pub use raw::{decode_raw, read_raw, RawSample, RawSpec};
pub use refused::refused_format;
pub use tiff_io::count_tiff_pages;
// Frame extents, shared by the FFF reader and the sequence index without a loop between them.
pub(crate) use flir::{fff_extent, FffExtent};

use photonlab_core::error::{CoreError, Result};
use photonlab_core::image::{Image, SampleFormat};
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
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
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

/// Refuses, from a header alone, an image whose `f32` planes would exceed `limits`
/// (`width · height · planes · 4` bytes against [`DecodeLimits::max_bytes`], each side against
/// [`DecodeLimits::max_dimension`]): a forged header must not make photonlab allocate.
pub(crate) fn check_decoded_size(
    path: &Path,
    width: usize,
    height: usize,
    planes: usize,
    limits: DecodeLimits,
) -> Result<()> {
    let bytes = width
        .checked_mul(height)
        .and_then(|n| n.checked_mul(planes))
        .and_then(|n| n.checked_mul(4));
    let side = limits.max_dimension as usize;
    if width > side || height > side || bytes.is_none_or(|b| b as u64 > limits.max_bytes) {
        return Err(CoreError::Limits(format!(
            "{}: a {width}x{height} image of {planes} plane{} exceeds the decoding limits \
             ({side} pixels per side, {} bytes decoded)",
            path.display(),
            if planes == 1 { "" } else { "s" },
            limits.max_bytes
        )));
    }
    Ok(())
}

/// The lower-case extension of `path`, or an error naming the supported ones.
///
/// ```
/// use photonlab_io::extension;
/// use std::path::Path;
/// assert_eq!(extension(Path::new("frame.TIFF"))?, "tiff");
/// assert!(extension(Path::new("no_extension")).is_err());
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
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

/// How [`read_image_with_options`] reads a file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ReadOptions {
    /// The decoder's safety limits.
    pub limits: DecodeLimits,
    /// The page of a multi-page TIFF to read, counted from 0. `None` reads files that hold
    /// one image and refuses a multi-page TIFF with [`CoreError::MultiPage`] rather than pick
    /// a page silently; `Some(0)` is also accepted for single-image files of every format.
    pub page: Option<usize>,
}

impl ReadOptions {
    /// The default limits and page `page` (counted from 0).
    ///
    /// ```
    /// use photonlab_io::{DecodeLimits, ReadOptions};
    /// let o = ReadOptions::page(2);
    /// assert_eq!((o.page, o.limits), (Some(2), DecodeLimits::default()));
    /// ```
    pub fn page(page: usize) -> Self {
        ReadOptions {
            limits: DecodeLimits::default(),
            page: Some(page),
        }
    }
}

/// Reads an image, choosing the decoder by extension, under the default limits.
///
/// A multi-page TIFF is refused with [`CoreError::MultiPage`] (it says how many pages there
/// are): use [`read_image_page`] to choose one, or [`stream::FrameSource`] to read them all.
///
/// ```
/// use photonlab_core::SampleFormat;
/// use photonlab_io::read_image;
/// let l = read_image(std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/megawave_infrared.img")))?;
/// assert_eq!(l.format, SampleFormat::U8);
/// assert_eq!(l.image.channels(), 1);
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn read_image(path: &Path) -> Result<Loaded> {
    read_image_with_options(path, ReadOptions::default())
}

/// Reads page `page` (counted from 0) of an image file: any page of a multi-page TIFF, or
/// page 0 of a single-image file.
///
/// ```
/// use photonlab_io::{read_image, read_image_page};
/// let p = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/megawave_infrared.img"));
/// // Page 0 of a single-image file is the image itself.
/// assert_eq!(read_image_page(p, 0)?.image.planes(), read_image(p)?.image.planes());
/// assert!(read_image_page(p, 1).is_err());
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn read_image_page(path: &Path, page: usize) -> Result<Loaded> {
    read_image_with_options(path, ReadOptions::page(page))
}

/// Reads an image, choosing the decoder by extension, under `limits`.
///
/// ```
/// use photonlab_io::{read_image_with, DecodeLimits};
/// let p = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"));
/// assert!(read_image_with(p, DecodeLimits::default()).is_ok());
/// // A 16-pixel cap refuses the 320x240 frame before decoding it.
/// let tiny = DecodeLimits { max_dimension: 16, ..DecodeLimits::default() };
/// assert!(read_image_with(p, tiny).is_err());
/// ```
pub fn read_image_with(path: &Path, limits: DecodeLimits) -> Result<Loaded> {
    read_image_with_options(path, ReadOptions { limits, page: None })
}

/// Reads an image, choosing the decoder by extension, as `options` say.
///
/// A path that names no regular file (missing, a directory, a device or pipe) is refused
/// with [`CoreError::InputPath`] before anything is read, and a file larger than
/// `options.limits.max_bytes` with [`CoreError::Limits`].
///
/// ```
/// use photonlab_io::{read_image_with_options, ReadOptions};
/// let p = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"));
/// let l = read_image_with_options(p, ReadOptions::default())?;
/// assert_eq!((l.image.width(), l.image.height()), (320, 240));
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn read_image_with_options(path: &Path, options: ReadOptions) -> Result<Loaded> {
    // Refuse an unknown extension before touching the file system.
    check_extension(path)?;
    let bytes = read_input_file(path, options.limits.max_bytes)?;
    decode_image_with_options(path, &bytes, options)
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
///
/// A multi-page TIFF is refused with [`CoreError::MultiPage`]; see
/// [`decode_image_with_options`] to choose a page.
///
/// ```
/// use photonlab_io::{decode_image, DecodeLimits};
/// let path = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"));
/// let bytes = std::fs::read(path).unwrap();
/// let l = decode_image(path, &bytes, DecodeLimits::default())?;
/// assert_eq!((l.image.width(), l.image.height()), (320, 240));
/// // The bytes of one format under another's extension fail cleanly.
/// assert!(decode_image("x.png".as_ref(), &bytes, DecodeLimits::default()).is_err());
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn decode_image(path: &Path, bytes: &[u8], limits: DecodeLimits) -> Result<Loaded> {
    decode_image_with_options(path, bytes, ReadOptions { limits, page: None })
}

/// Decodes in-memory file content as `options` say; `path` only chooses the format and
/// names errors.
///
/// ```
/// use photonlab_io::{decode_image_with_options, ReadOptions};
/// let path = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/megawave_infrared.img"));
/// let bytes = std::fs::read(path).unwrap();
/// let l = decode_image_with_options(path, &bytes, ReadOptions::page(0))?;
/// assert_eq!(l.image.channels(), 1);
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn decode_image_with_options(
    path: &Path,
    bytes: &[u8],
    options: ReadOptions,
) -> Result<Loaded> {
    let limits = options.limits;
    let ext = extension(path)?;
    if bytes.is_empty() {
        check_extension(path)?;
        return Err(CoreError::decoding(path, "the file is empty"));
    }
    if matches!(ext.as_str(), "tif" | "tiff") {
        return tiff_io::decode(path, bytes, limits, options.page);
    }
    if let Some(page) = options.page.filter(|&p| p > 0) {
        return Err(CoreError::param(
            "page",
            format!(
                "{} holds a single image (page 0); there is no page {page}",
                path.display()
            ),
        ));
    }
    match ext.as_str() {
        "png" | "pgm" | "ppm" | "pnm" => png_pnm::decode(path, bytes, limits),
        // The reader of every FLIR container (`flir::decode_fff`, the first one, reads
        // uncompressed little-endian records only).
        "fff" => flir_file::decode_fff_counts(path, bytes, limits),
        "img" => megawave::decode_megawave(path, bytes, limits),
        "jpg" | "jpeg" => flir_file::decode_jpeg(path, bytes, limits),
        _ => match refused::refused_format(path, bytes) {
            Some(e) => Err(e),
            None => check_extension(path).and(Err(CoreError::Unsupported(String::new()))),
        },
    }
}

/// Checks, before anything is computed, that an image of `channels` planes can be written
/// as `format` to `path` (by its extension): the checks [`encode_image`] makes.
///
/// ```
/// use photonlab_core::SampleFormat;
/// use photonlab_io::check_encodable;
/// assert!(check_encodable("a.tiff".as_ref(), 1, SampleFormat::F32).is_ok());
/// assert!(check_encodable("a.png".as_ref(), 1, SampleFormat::F32).is_err()); // PNG holds integers
/// assert!(check_encodable("a.pgm".as_ref(), 3, SampleFormat::U8).is_err()); // PGM is grey
/// ```
pub fn check_encodable(path: &Path, channels: usize, format: SampleFormat) -> Result<()> {
    if !matches!(channels, 1 | 3) {
        return Err(CoreError::Unsupported(format!(
            "{}: cannot write an image with {channels} planes (1 or 3 only)",
            path.display()
        )));
    }
    let ext = extension(path)?;
    match ext.as_str() {
        "png" | "pgm" | "ppm" | "pnm" if format == SampleFormat::F32 => {
            Err(CoreError::Unsupported(format!(
                "{}: PNG and PGM/PPM hold integers only; write float data as .tiff",
                path.display()
            )))
        }
        "pgm" if channels != 1 => Err(CoreError::Unsupported(format!(
            "{}: a PGM holds grey images and this one has 3 channels; write .ppm, .png or .tiff",
            path.display()
        ))),
        "ppm" if channels != 3 => Err(CoreError::Unsupported(format!(
            "{}: a PPM holds colour images and this one is grey; write .pgm, .png or .tiff",
            path.display()
        ))),
        "raw" | "bin" if channels != 1 => Err(CoreError::Unsupported(format!(
            "{}: raw frames hold one grey plane, this image has {channels}",
            path.display()
        ))),
        "png" | "pgm" | "ppm" | "pnm" | "tif" | "tiff" | "raw" | "bin" => Ok(()),
        "fff" | "img" | "jpg" | "jpeg" => Err(CoreError::Unsupported(format!(
            "{}: .fff, .img and .jpg are read-only; write .tiff, .png or .raw",
            path.display()
        ))),
        other => Err(CoreError::Unsupported(format!(
            "{}: unknown image extension .{other}; use .png, .tif/.tiff or .pgm",
            path.display()
        ))),
    }
}

/// Encodes `image` as `format` in the file type given by `path`'s extension (refusals as in
/// [`check_encodable`]).
///
/// ```
/// use photonlab_io::{decode_image, encode_image, DecodeLimits};
/// use photonlab_core::{Image, SampleFormat};
/// // A 16-bit PNG round trip keeps every count.
/// let img = Image::grey(3, 1, vec![0.0, 1234.0, 65535.0])?;
/// let png = encode_image("x.png".as_ref(), &img, SampleFormat::U16)?;
/// let back = decode_image("x.png".as_ref(), &png, DecodeLimits::default())?;
/// assert_eq!((back.format, back.image.plane(0)), (SampleFormat::U16, img.plane(0)));
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn encode_image(path: &Path, image: &Image, format: SampleFormat) -> Result<Vec<u8>> {
    check_encodable(path, image.channels(), format)?;
    match extension(path)?.as_str() {
        "png" => png_pnm::encode_png(path, image, format),
        "pgm" | "ppm" | "pnm" => png_pnm::encode_pnm(path, image, format),
        "tif" | "tiff" => tiff_io::encode(path, image, format),
        _ => raw::encode_raw(image, RawSample::for_format(format)),
    }
}

/// Writes `image` atomically as `format` in the file type given by `path`'s extension.
///
/// Integer formats round and clamp (callers that want to preserve data check the range
/// first); PNG and PGM cannot hold floats and refuse [`SampleFormat::F32`].
///
/// ```
/// use photonlab_io::{read_image, write_image};
/// use photonlab_core::{Image, SampleFormat};
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("frame.tiff");
/// let img = Image::grey(3, 2, vec![0.0, 1000.0, 65535.0, 7.0, 8.0, 9.0]).unwrap();
/// write_image(&path, &img, SampleFormat::U16).unwrap();
/// // 16-bit samples come back as they were, never rescaled.
/// let back = read_image(&path).unwrap();
/// assert_eq!((back.image, back.format), (img, SampleFormat::U16));
/// ```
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
            ("l.ppm", SampleFormat::U16, 3, 250.0),
            ("m.pnm", SampleFormat::U16, 1, 250.0),
            ("n.pnm", SampleFormat::U8, 3, 1.0),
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
            Err(CoreError::InputPath { .. })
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

//! PNG and binary PNM (PGM/PPM): decoding through the `image` crate; PNG encoding through it
//! too, PNM encoding here (the `image` crate writes PAM, `P7`, which most PGM readers refuse).

use super::{DecodeLimits, Loaded};
use image::{DynamicImage, ImageBuffer, ImageDecoder, ImageError, ImageFormat, Luma, Rgb};
use photonlab_core::error::{CoreError, Result};
use photonlab_core::image::{Image, SampleFormat};
use std::io::Cursor;
use std::path::Path;

fn format_of(path: &Path) -> Result<ImageFormat> {
    match super::extension(path)?.as_str() {
        "png" => Ok(ImageFormat::Png),
        _ => Ok(ImageFormat::Pnm),
    }
}

/// Maps a decoding failure. The bytes are already in memory, so an I/O error of the decoder
/// (an unexpected end of file above all) says the file is cut or corrupt: a decoding error,
/// the user's, not a failure of the operating system.
fn decode_error(path: &Path, e: ImageError) -> CoreError {
    match e {
        ImageError::Limits(l) => CoreError::Limits(format!("{}: {l}", path.display())),
        ImageError::Unsupported(u) => CoreError::Unsupported(format!("{}: {u}", path.display())),
        ImageError::IoError(io) if io.kind() == std::io::ErrorKind::UnexpectedEof => {
            CoreError::decoding(path, "the file ends early (truncated)")
        }
        ImageError::IoError(io) => CoreError::decoding(path, io.to_string()),
        other => CoreError::decoding(path, other.to_string()),
    }
}

/// Maps an encoding failure (into memory: no operating system involved).
fn encode_error(path: &Path, e: ImageError) -> CoreError {
    match e {
        ImageError::Limits(l) => CoreError::Limits(format!("{}: {l}", path.display())),
        other => CoreError::Unsupported(format!("{}: cannot encode: {other}", path.display())),
    }
}

pub(super) fn decode(path: &Path, bytes: &[u8], limits: DecodeLimits) -> Result<Loaded> {
    let mut reader = image::ImageReader::with_format(Cursor::new(bytes), format_of(path)?);
    let mut l = image::Limits::default();
    l.max_image_width = Some(limits.max_dimension);
    l.max_image_height = Some(limits.max_dimension);
    l.max_alloc = Some(limits.max_bytes);
    reader.limits(l);
    let decoder = reader.into_decoder().map_err(|e| decode_error(path, e))?;
    // The decoder's own limit bounds its buffer; the f32 planes it is converted to take
    // up to four times more: check those against the limit too, from the header alone.
    let (w, h) = decoder.dimensions();
    let planes = if decoder.color_type().has_color() {
        3
    } else {
        1
    };
    super::check_decoded_size(path, w as usize, h as usize, planes, limits)?;
    let decoded = DynamicImage::from_decoder(decoder).map_err(|e| decode_error(path, e))?;
    let (w, h) = (decoded.width() as usize, decoded.height() as usize);
    let (image, format) = match decoded {
        DynamicImage::ImageLuma8(b) => (Image::from_u8(w, h, 1, b.as_raw())?, SampleFormat::U8),
        DynamicImage::ImageLuma16(b) => (Image::from_u16(w, h, 1, b.as_raw())?, SampleFormat::U16),
        DynamicImage::ImageLumaA8(_) => (
            Image::from_u8(w, h, 1, decoded.to_luma8().as_raw())?,
            SampleFormat::U8,
        ),
        DynamicImage::ImageLumaA16(_) => (
            Image::from_u16(w, h, 1, decoded.to_luma16().as_raw())?,
            SampleFormat::U16,
        ),
        DynamicImage::ImageRgb8(b) => (Image::from_u8(w, h, 3, b.as_raw())?, SampleFormat::U8),
        DynamicImage::ImageRgb16(b) => (Image::from_u16(w, h, 3, b.as_raw())?, SampleFormat::U16),
        DynamicImage::ImageRgba16(_) => (
            Image::from_u16(w, h, 3, decoded.to_rgb16().as_raw())?,
            SampleFormat::U16,
        ),
        other => (
            Image::from_u8(w, h, 3, other.to_rgb8().as_raw())?,
            SampleFormat::U8,
        ),
    };
    Ok(Loaded { image, format })
}

pub(super) fn encode_png(path: &Path, image: &Image, format: SampleFormat) -> Result<Vec<u8>> {
    let (w, h) = (image.width() as u32, image.height() as u32);
    let bad_size = || CoreError::Limits(format!("{}: image too large to encode", path.display()));
    let dynamic = match (format, image.channels()) {
        (SampleFormat::U8, 1) => DynamicImage::ImageLuma8(
            ImageBuffer::<Luma<u8>, _>::from_raw(w, h, image.to_u8_interleaved())
                .ok_or_else(bad_size)?,
        ),
        (SampleFormat::U8, _) => DynamicImage::ImageRgb8(
            ImageBuffer::<Rgb<u8>, _>::from_raw(w, h, image.to_u8_interleaved())
                .ok_or_else(bad_size)?,
        ),
        (SampleFormat::U16, 1) => DynamicImage::ImageLuma16(
            ImageBuffer::<Luma<u16>, _>::from_raw(w, h, image.to_u16_interleaved())
                .ok_or_else(bad_size)?,
        ),
        (SampleFormat::U16, _) => DynamicImage::ImageRgb16(
            ImageBuffer::<Rgb<u16>, _>::from_raw(w, h, image.to_u16_interleaved())
                .ok_or_else(bad_size)?,
        ),
        (SampleFormat::F32, _) => {
            return Err(CoreError::Unsupported(format!(
                "{}: PNG holds integers only; write float data as .tiff",
                path.display()
            )))
        }
    };
    let mut out = Cursor::new(Vec::new());
    dynamic
        .write_to(&mut out, ImageFormat::Png)
        .map_err(|e| encode_error(path, e))?;
    Ok(out.into_inner())
}

/// Encodes binary PNM (Netpbm): `P5` for one plane, `P6` for three; maxval 255 for 8-bit,
/// 65535 for 16-bit, whose samples the Netpbm specification stores most significant byte
/// first. Samples are rounded and clamped like the other integer writers.
pub(super) fn encode_pnm(path: &Path, image: &Image, format: SampleFormat) -> Result<Vec<u8>> {
    let magic = match image.channels() {
        1 => "P5",
        3 => "P6",
        n => {
            return Err(CoreError::Unsupported(format!(
                "{}: PNM holds 1 or 3 planes, not {n}",
                path.display()
            )))
        }
    };
    let header = |maxval: u32| format!("{magic}\n{} {}\n{maxval}\n", image.width(), image.height());
    match format {
        SampleFormat::U8 => {
            let mut out = header(255).into_bytes();
            out.extend_from_slice(&image.to_u8_interleaved());
            Ok(out)
        }
        SampleFormat::U16 => {
            let samples = image.to_u16_interleaved();
            let mut out = header(65535).into_bytes();
            out.reserve(samples.len() * 2);
            for v in samples {
                out.extend_from_slice(&v.to_be_bytes());
            }
            Ok(out)
        }
        SampleFormat::F32 => Err(CoreError::Unsupported(format!(
            "{}: PGM/PPM hold integers only; write float data as .tiff",
            path.display()
        ))),
    }
}

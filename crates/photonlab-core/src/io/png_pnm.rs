//! PNG and binary PNM (PGM/PPM) through the `image` crate.

use super::{DecodeLimits, Loaded};
use crate::error::{CoreError, Result};
use crate::image::{Image, SampleFormat};
use image::{DynamicImage, ImageBuffer, ImageError, ImageFormat, Luma, Rgb};
use std::io::Cursor;
use std::path::Path;

fn format_of(path: &Path) -> Result<ImageFormat> {
    match super::extension(path)?.as_str() {
        "png" => Ok(ImageFormat::Png),
        _ => Ok(ImageFormat::Pnm),
    }
}

fn map_error(path: &Path, e: ImageError) -> CoreError {
    match e {
        ImageError::Limits(l) => CoreError::Limits(format!("{}: {l}", path.display())),
        ImageError::Unsupported(u) => CoreError::Unsupported(format!("{}: {u}", path.display())),
        ImageError::IoError(io) => CoreError::io(path, io),
        other => CoreError::decoding(path, other.to_string()),
    }
}

pub(super) fn decode(path: &Path, bytes: &[u8], limits: DecodeLimits) -> Result<Loaded> {
    let mut reader = image::ImageReader::with_format(Cursor::new(bytes), format_of(path)?);
    let mut l = image::Limits::default();
    l.max_image_width = Some(limits.max_dimension);
    l.max_image_height = Some(limits.max_dimension);
    l.max_alloc = Some(limits.max_bytes);
    reader.limits(l);
    let decoded = reader.decode().map_err(|e| map_error(path, e))?;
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

pub(super) fn encode(path: &Path, image: &Image, format: SampleFormat) -> Result<Vec<u8>> {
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
                "{}: PNG and PGM hold integers only; write float data as .tiff",
                path.display()
            )))
        }
    };
    let mut out = Cursor::new(Vec::new());
    dynamic
        .write_to(&mut out, format_of(path)?)
        .map_err(|e| map_error(path, e))?;
    Ok(out.into_inner())
}

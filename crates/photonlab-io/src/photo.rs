//! Photos (JPEG, PNG) decoded with the `image` crate under [`DecodeLimits`]: plain JPEG inputs
//! and the visible photo embedded in FLIR files. A bottom module of `io`: the FLIR readers
//! (`flir_meta`, `rjpeg`) use it and it uses none of them.

use super::{DecodeLimits, Loaded};
use image::{DynamicImage, ImageError};
use photonlab_core::error::{CoreError, Result};
use photonlab_core::image::{Image, SampleFormat};
use std::path::Path;

fn map_error(path: &Path, e: ImageError) -> CoreError {
    match e {
        ImageError::Limits(l) => CoreError::Limits(format!("{}: {l}", path.display())),
        ImageError::Unsupported(u) => CoreError::Unsupported(format!("{}: {u}", path.display())),
        ImageError::IoError(io) => CoreError::io(path, io),
        other => CoreError::decoding(path, other.to_string()),
    }
}

/// Decodes a JPEG or PNG photo with the `image` crate, under `limits`, as 8-bit (or 16-bit
/// PNG) grey or RGB.
pub(crate) fn decode_with_image_crate(
    path: &Path,
    bytes: &[u8],
    format: image::ImageFormat,
    limits: DecodeLimits,
) -> Result<Loaded> {
    let mut reader = image::ImageReader::with_format(std::io::Cursor::new(bytes), format);
    let mut l = image::Limits::default();
    l.max_image_width = Some(limits.max_dimension);
    l.max_image_height = Some(limits.max_dimension);
    l.max_alloc = Some(limits.max_bytes);
    reader.limits(l);
    let decoded = reader.decode().map_err(|e| map_error(path, e))?;
    let (w, h) = (decoded.width() as usize, decoded.height() as usize);
    Ok(match decoded {
        DynamicImage::ImageLuma8(b) => Loaded {
            image: Image::from_u8(w, h, 1, b.as_raw())?,
            format: SampleFormat::U8,
        },
        DynamicImage::ImageLuma16(b) => Loaded {
            image: Image::from_u16(w, h, 1, b.as_raw())?,
            format: SampleFormat::U16,
        },
        DynamicImage::ImageRgb16(b) => Loaded {
            image: Image::from_u16(w, h, 3, b.as_raw())?,
            format: SampleFormat::U16,
        },
        DynamicImage::ImageLumaA8(_) => Loaded {
            image: Image::from_u8(w, h, 1, decoded.to_luma8().as_raw())?,
            format: SampleFormat::U8,
        },
        other => Loaded {
            image: Image::from_u8(w, h, 3, other.to_rgb8().as_raw())?,
            format: SampleFormat::U8,
        },
    })
}

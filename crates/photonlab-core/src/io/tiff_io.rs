//! TIFF through the `tiff` crate (the `image` crate cannot read grey float TIFF).

use super::{DecodeLimits, Loaded};
use crate::error::{CoreError, Result};
use crate::image::{Image, SampleFormat};
use std::io::{Cursor, Read, Seek};
use std::path::Path;
use tiff::decoder::{Decoder, DecodingResult};
use tiff::encoder::{colortype, TiffEncoder};
use tiff::{ColorType, TiffError};

fn map_error(path: &Path, e: TiffError) -> CoreError {
    match e {
        TiffError::LimitsExceeded => CoreError::Limits(format!(
            "{}: the TIFF exceeds the decoder's size limits",
            path.display()
        )),
        TiffError::UnsupportedError(u) => {
            CoreError::Unsupported(format!("{}: {u}", path.display()))
        }
        TiffError::IoError(io) => CoreError::decoding(path, io.to_string()),
        other => CoreError::decoding(path, other.to_string()),
    }
}

/// Opens a TIFF decoder under `limits`.
pub(crate) fn open<R: Read + Seek>(path: &Path, r: R, limits: DecodeLimits) -> Result<Decoder<R>> {
    let mut l = tiff::decoder::Limits::default();
    l.decoding_buffer_size = limits.max_bytes.min(usize::MAX as u64) as usize;
    Decoder::new(r)
        .map(|d| d.with_limits(l))
        .map_err(|e| map_error(path, e))
}

/// Decodes the current page of an open decoder.
pub(crate) fn decode_page<R: Read + Seek>(
    path: &Path,
    dec: &mut Decoder<R>,
    limits: DecodeLimits,
) -> Result<Loaded> {
    let (w, h) = dec.dimensions().map_err(|e| map_error(path, e))?;
    if w > limits.max_dimension || h > limits.max_dimension {
        return Err(CoreError::Limits(format!(
            "{}: {w}x{h} exceeds the {} pixel limit per side",
            path.display(),
            limits.max_dimension
        )));
    }
    let (w, h) = (w as usize, h as usize);
    let channels = match dec.colortype().map_err(|e| map_error(path, e))? {
        ColorType::Gray(_) => 1,
        ColorType::RGB(_) => 3,
        other => {
            return Err(CoreError::Unsupported(format!(
                "{}: TIFF colour type {other:?}; grey or RGB only",
                path.display()
            )))
        }
    };
    let data = dec.read_image().map_err(|e| map_error(path, e))?;
    let wrong = |n: usize| {
        CoreError::decoding(
            path,
            format!("{n} samples decoded for a {w}x{h} image with {channels} channels"),
        )
    };
    let (image, format) = match data {
        DecodingResult::U8(v) => (
            Image::from_u8(w, h, channels, &v).map_err(|_| wrong(v.len()))?,
            SampleFormat::U8,
        ),
        DecodingResult::U16(v) => (
            Image::from_u16(w, h, channels, &v).map_err(|_| wrong(v.len()))?,
            SampleFormat::U16,
        ),
        DecodingResult::F32(v) => {
            if v.len() != w * h * channels {
                return Err(wrong(v.len()));
            }
            let planes = (0..channels)
                .map(|c| (0..w * h).map(|i| v[i * channels + c]).collect())
                .collect();
            (Image::new(w, h, planes)?, SampleFormat::F32)
        }
        _ => {
            return Err(CoreError::Unsupported(format!(
                "{}: TIFF sample type; 8/16-bit integers or 32-bit floats only",
                path.display()
            )))
        }
    };
    Ok(Loaded { image, format })
}

pub(super) fn decode(path: &Path, bytes: &[u8], limits: DecodeLimits) -> Result<Loaded> {
    let mut dec = open(path, Cursor::new(bytes), limits)?;
    decode_page(path, &mut dec, limits)
}

/// Appends `image` as one page to an open TIFF encoder.
pub(crate) fn write_page<W: std::io::Write + Seek>(
    path: &Path,
    enc: &mut TiffEncoder<W>,
    image: &Image,
    format: SampleFormat,
) -> Result<()> {
    let (w, h) = (image.width() as u32, image.height() as u32);
    let r = match (format, image.channels()) {
        (SampleFormat::U8, 1) => {
            enc.write_image::<colortype::Gray8>(w, h, &image.to_u8_interleaved())
        }
        (SampleFormat::U8, _) => {
            enc.write_image::<colortype::RGB8>(w, h, &image.to_u8_interleaved())
        }
        (SampleFormat::U16, 1) => {
            enc.write_image::<colortype::Gray16>(w, h, &image.to_u16_interleaved())
        }
        (SampleFormat::U16, _) => {
            enc.write_image::<colortype::RGB16>(w, h, &image.to_u16_interleaved())
        }
        (SampleFormat::F32, 1) => enc.write_image::<colortype::Gray32Float>(w, h, image.plane(0)),
        (SampleFormat::F32, _) => {
            let interleaved: Vec<f32> = (0..image.len())
                .flat_map(|i| image.planes().iter().map(move |p| p[i]))
                .collect();
            enc.write_image::<colortype::RGB32Float>(w, h, &interleaved)
        }
    };
    r.map_err(|e| map_error(path, e))
}

pub(super) fn encode(path: &Path, image: &Image, format: SampleFormat) -> Result<Vec<u8>> {
    let mut out = Cursor::new(Vec::new());
    {
        let mut enc = TiffEncoder::new(&mut out).map_err(|e| map_error(path, e))?;
        write_page(path, &mut enc, image, format)?;
    }
    Ok(out.into_inner())
}

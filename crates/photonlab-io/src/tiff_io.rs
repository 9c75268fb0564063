//! TIFF through the `tiff` crate (the `image` crate cannot read grey float TIFF).

use super::{DecodeLimits, Loaded};
use photonlab_core::error::{CoreError, Result};
use photonlab_core::image::{Image, SampleFormat};
use std::io::{Cursor, Read, Seek};
use std::path::Path;
use tiff::decoder::{Decoder, DecodingResult};
use tiff::encoder::{colortype, TiffEncoder};
use tiff::{ColorType, TiffError};

/// Where a decoder's bytes come from, which decides what its I/O errors mean.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Backing {
    /// Bytes already in memory: an I/O error can only mean a cut or corrupt file.
    Memory,
    /// A file read as decoding goes (frame streams): an unexpected end of file is still the
    /// file's fault, any other I/O error is the operating system's.
    File,
}

/// The most pages [`count_tiff_pages`] walks (a forged chain could be long).
const MAX_PAGES: usize = 1 << 20;

pub(crate) fn map_error(path: &Path, e: TiffError, backing: Backing) -> CoreError {
    match e {
        TiffError::LimitsExceeded => CoreError::Limits(format!(
            "{}: the TIFF exceeds the decoder's size limits",
            path.display()
        )),
        TiffError::UnsupportedError(u) => {
            CoreError::Unsupported(format!("{}: {u}", path.display()))
        }
        TiffError::IoError(io) if io.kind() == std::io::ErrorKind::UnexpectedEof => {
            CoreError::decoding(path, "the file ends early (truncated)")
        }
        TiffError::IoError(io)
            if backing == Backing::File && io.kind() != std::io::ErrorKind::InvalidData =>
        {
            CoreError::io(path, io)
        }
        TiffError::IoError(io) => CoreError::decoding(path, io.to_string()),
        other => CoreError::decoding(path, other.to_string()),
    }
}

/// Opens a TIFF decoder under `limits`.
pub(crate) fn open<R: Read + Seek>(
    path: &Path,
    r: R,
    limits: DecodeLimits,
    backing: Backing,
) -> Result<Decoder<R>> {
    let mut l = tiff::decoder::Limits::default();
    l.decoding_buffer_size = limits.max_bytes.min(usize::MAX as u64) as usize;
    Decoder::new(r)
        .map(|d| d.with_limits(l))
        .map_err(|e| map_error(path, e, backing))
}

/// The number of pages of an open decoder, walking the chain of directories from the
/// current one without decoding any image (a loop in the chain is a decoding error).
fn page_count<R: Read + Seek>(
    path: &Path,
    dec: &mut Decoder<R>,
    backing: Backing,
) -> Result<usize> {
    let Some(first) = dec.ifd_pointer() else {
        return Ok(1);
    };
    let mut seen = std::collections::HashSet::from([first.0]);
    let mut next = dec
        .read_directory(first)
        .map_err(|e| map_error(path, e, backing))?
        .next();
    let mut pages = 1;
    while let Some(p) = next {
        if !seen.insert(p.0) {
            return Err(CoreError::decoding(
                path,
                format!("the chain of pages loops back to page offset {}", p.0),
            ));
        }
        pages += 1;
        if pages > MAX_PAGES {
            return Err(CoreError::Limits(format!(
                "{}: more than {MAX_PAGES} pages",
                path.display()
            )));
        }
        next = dec
            .read_directory(p)
            .map_err(|e| map_error(path, e, backing))?
            .next();
    }
    Ok(pages)
}

/// The number of pages (images) of a TIFF file, read from its chain of directories without
/// decoding any image.
///
/// ```
/// use photonlab_io::{count_tiff_pages, write_atomic, encode_image};
/// use photonlab_core::{Image, SampleFormat};
/// let dir = tempfile::tempdir().unwrap();
/// let p = dir.path().join("one.tiff");
/// let img = Image::grey(2, 2, vec![0.0; 4])?;
/// write_atomic(&p, &encode_image(&p, &img, SampleFormat::U8)?)?;
/// assert_eq!(count_tiff_pages(&p)?, 1);
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn count_tiff_pages(path: &Path) -> Result<usize> {
    crate::check_input_file(path)?;
    let f = std::fs::File::open(path).map_err(|e| crate::open_error(path, e))?;
    let mut dec = open(
        path,
        std::io::BufReader::new(f),
        DecodeLimits::default(),
        Backing::File,
    )?;
    page_count(path, &mut dec, Backing::File)
}

/// Decodes the current page of an open decoder.
pub(crate) fn decode_page<R: Read + Seek>(
    path: &Path,
    dec: &mut Decoder<R>,
    limits: DecodeLimits,
    backing: Backing,
) -> Result<Loaded> {
    let map_error = |e| map_error(path, e, backing);
    let (w, h) = dec.dimensions().map_err(map_error)?;
    if w > limits.max_dimension || h > limits.max_dimension {
        return Err(CoreError::Limits(format!(
            "{}: {w}x{h} exceeds the {} pixel limit per side",
            path.display(),
            limits.max_dimension
        )));
    }
    let (w, h) = (w as usize, h as usize);
    let channels = match dec.colortype().map_err(map_error)? {
        ColorType::Gray(_) => 1,
        ColorType::RGB(_) => 3,
        other => {
            return Err(CoreError::Unsupported(format!(
                "{}: TIFF colour type {other:?}; grey or RGB only",
                path.display()
            )))
        }
    };
    super::check_decoded_size(path, w, h, channels, limits)?;
    let data = dec.read_image().map_err(map_error)?;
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

/// Decodes page `page` (counted from 0) of an in-memory TIFF; with `None`, the only page,
/// refusing a multi-page file with [`CoreError::MultiPage`].
pub(super) fn decode(
    path: &Path,
    bytes: &[u8],
    limits: DecodeLimits,
    page: Option<usize>,
) -> Result<Loaded> {
    let mut dec = open(path, Cursor::new(bytes), limits, Backing::Memory)?;
    let count = || -> Result<usize> {
        let mut fresh = open(path, Cursor::new(bytes), limits, Backing::Memory)?;
        page_count(path, &mut fresh, Backing::Memory)
    };
    match page {
        None if dec.more_images() => {
            return Err(CoreError::MultiPage {
                path: path.to_path_buf(),
                pages: count()?,
            })
        }
        None | Some(0) => {}
        Some(p) => {
            if let Err(e) = dec.seek_to_image(p) {
                return Err(match e {
                    TiffError::FormatError(tiff::TiffFormatError::ImageFileDirectoryNotFound) => {
                        let pages = count()?;
                        CoreError::param(
                            "page",
                            format!(
                                "{} has {pages} page{}, counted from 0; there is no page {p}",
                                path.display(),
                                if pages == 1 { "" } else { "s" }
                            ),
                        )
                    }
                    other => map_error(path, other, Backing::Memory),
                });
            }
        }
    }
    decode_page(path, &mut dec, limits, Backing::Memory)
}

/// Appends `image` as one page to an open TIFF encoder (classic or BigTIFF).
pub(crate) fn write_page<W: std::io::Write + Seek, K: tiff::encoder::TiffKind>(
    path: &Path,
    enc: &mut TiffEncoder<W, K>,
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
    r.map_err(|e| encode_error(path, e))
}

/// Maps an encoding failure: the encoder writes into memory or a file already created, so
/// an I/O error is the operating system's; anything else is a request the format refuses.
pub(crate) fn encode_error(path: &Path, e: TiffError) -> CoreError {
    match e {
        TiffError::IoError(io) => CoreError::io(path, io),
        other => CoreError::Unsupported(format!("{}: cannot encode: {other}", path.display())),
    }
}

pub(super) fn encode(path: &Path, image: &Image, format: SampleFormat) -> Result<Vec<u8>> {
    let mut out = Cursor::new(Vec::new());
    {
        let mut enc = TiffEncoder::new(&mut out).map_err(|e| encode_error(path, e))?;
        write_page(path, &mut enc, image, format)?;
    }
    Ok(out.into_inner())
}

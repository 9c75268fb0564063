//! The raw thermal record (16-bit samples in either byte order, PNG, or the JPEG-LS of `.csq`
//! frames) and the embedded photo.

use super::*;

/// How the raw thermal record stores its samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RawEncoding {
    /// Uncompressed 16-bit little-endian samples (subtype 2).
    U16Le,
    /// Uncompressed 16-bit big-endian samples (subtype 1).
    U16Be,
    /// A 16-bit PNG whose samples are byte-swapped (FLIR cameras write the counts
    /// little-endian where PNG wants big-endian; subtype 3).
    PngSwapped,
    /// A 16-bit PNG holding the counts in PNG's own (big-endian) order.
    Png,
    /// A lossless JPEG-LS stream (ITU-T T.87), as in `.csq` sequences (subtype 4).
    JpegLs,
}

/// Raw thermal counts decoded from a type-1 record.
#[derive(Clone, Debug)]
pub struct RawThermal {
    /// One plane of counts (u16 values as `f32`).
    pub counts: Image,
    /// How they were stored.
    pub encoding: RawEncoding,
}

pub(crate) fn check_limits(
    path: &Path,
    w: usize,
    h: usize,
    limits: DecodeLimits,
    what: &str,
) -> Result<()> {
    if w == 0 || h == 0 {
        return Err(CoreError::decoding(
            path,
            format!("{what} announces a {w}x{h} image"),
        ));
    }
    if w > limits.max_dimension as usize
        || h > limits.max_dimension as usize
        || (w as u64) * (h as u64) * 4 > limits.max_bytes
    {
        return Err(CoreError::Limits(format!(
            "{}: a {w}x{h} {what} exceeds the decoding limits",
            path.display()
        )));
    }
    check_size(w, h)
}

pub(crate) fn median_u16(v: &[u16]) -> u16 {
    let mut hist = vec![0u32; 65536];
    for &x in v {
        hist[usize::from(x)] += 1;
    }
    let half = (v.len() as u64).div_ceil(2);
    let mut acc = 0u64;
    for (i, &n) in hist.iter().enumerate() {
        acc += u64::from(n);
        if acc >= half {
            return i as u16;
        }
    }
    0
}

/// Decodes a raw thermal record (the data of an FFF type-1 entry).
///
/// Uncompressed samples follow the record's byte-order marker. A PNG is decoded and its
/// samples byte-swapped, as FLIR cameras write them (ExifTool's FLIR RawData note: "most FLIR
/// cameras using the PNG format seem to write the 16-bit raw image data in the wrong byte
/// order"), unless `median_hint` (the camera-info raw median) says the PNG holds the counts in
/// its own order: of the two readings, the one whose median is nearer the hint wins.
///
/// ```
/// use photonlab_io::flir_meta::{decode_raw_record, encode_raw_record, RawEncoding};
/// use photonlab_io::DecodeLimits;
/// use photonlab_core::Image;
/// let counts = Image::from_u16(3, 2, 1, &[1, 2, 3, 40000, 5, 6])?;
/// for enc in [RawEncoding::U16Le, RawEncoding::U16Be, RawEncoding::PngSwapped, RawEncoding::JpegLs] {
///     let rec = encode_raw_record(&counts, enc)?;
///     let back = decode_raw_record(std::path::Path::new("x"), &rec, None, DecodeLimits::default())?;
///     assert_eq!((back.counts.clone(), back.encoding), (counts.clone(), enc));
/// }
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn decode_raw_record(
    path: &Path,
    data: &[u8],
    median_hint: Option<u16>,
    limits: DecodeLimits,
) -> Result<RawThermal> {
    if data.len() < IMAGE_RECORD_HEADER_LEN {
        return Err(CoreError::decoding(
            path,
            format!(
                "FLIR raw thermal record of {} bytes, shorter than its 32-byte header",
                data.len()
            ),
        ));
    }
    let body = &data[IMAGE_RECORD_HEADER_LEN..];
    if jpegls::starts_like_jpeg(body) {
        // The raw header's size, in the record's order (little-endian when it has no marker).
        let order = record_order(data).unwrap_or(Order::Little);
        let w = usize::from(u16_at(data, 2, order).unwrap_or(0));
        let h = usize::from(u16_at(data, 4, order).unwrap_or(0));
        let samples = jpegls::decode(path, body, w, h, limits)?;
        return Ok(RawThermal {
            counts: Image::from_u16(w, h, 1, &samples)?,
            encoding: RawEncoding::JpegLs,
        });
    }
    if body.starts_with(PNG_MAGIC) {
        let (w, h, swapped, plain) = decode_png16(path, body, limits)?;
        let use_plain = match median_hint {
            Some(m) => {
                let d = |v: &[u16]| (i32::from(median_u16(v)) - i32::from(m)).abs();
                d(&plain) < d(&swapped)
            }
            None => false,
        };
        let (samples, encoding) = if use_plain {
            (plain, RawEncoding::Png)
        } else {
            (swapped, RawEncoding::PngSwapped)
        };
        return Ok(RawThermal {
            counts: Image::from_u16(w, h, 1, &samples)?,
            encoding,
        });
    }
    let order = record_order(data).ok_or_else(|| {
        CoreError::decoding(
            path,
            "FLIR raw thermal record: neither a PNG nor a byte-order marker 2",
        )
    })?;
    let w = usize::from(u16_at(data, 2, order).unwrap_or(0));
    let h = usize::from(u16_at(data, 4, order).unwrap_or(0));
    check_limits(path, w, h, limits, "raw thermal image")?;
    let needed = w * h * 2;
    if body.len() < needed {
        return Err(CoreError::decoding(
            path,
            format!(
                "FLIR raw thermal record announces {w}x{h} (needs {} bytes) but is {} bytes long",
                needed + IMAGE_RECORD_HEADER_LEN,
                data.len()
            ),
        ));
    }
    let samples: Vec<u16> = body[..needed]
        .chunks_exact(2)
        .map(|c| match order {
            Order::Little => u16::from_le_bytes([c[0], c[1]]),
            Order::Big => u16::from_be_bytes([c[0], c[1]]),
        })
        .collect();
    Ok(RawThermal {
        counts: Image::from_u16(w, h, 1, &samples)?,
        encoding: if order == Order::Big {
            RawEncoding::U16Be
        } else {
            RawEncoding::U16Le
        },
    })
}

/// Decodes a 16-bit grey PNG under `limits`: (width, height, byte-swapped, as stored).
pub(crate) fn decode_png16(
    path: &Path,
    png: &[u8],
    limits: DecodeLimits,
) -> Result<(usize, usize, Vec<u16>, Vec<u16>)> {
    let mut reader =
        image::ImageReader::with_format(std::io::Cursor::new(png), image::ImageFormat::Png);
    let mut l = image::Limits::default();
    l.max_image_width = Some(limits.max_dimension);
    l.max_image_height = Some(limits.max_dimension);
    l.max_alloc = Some(limits.max_bytes);
    reader.limits(l);
    let decoded = reader.decode().map_err(|e| match e {
        image::ImageError::Limits(l) => CoreError::Limits(format!("{}: {l}", path.display())),
        other => CoreError::decoding(path, format!("FLIR raw thermal PNG: {other}")),
    })?;
    let (w, h) = (decoded.width() as usize, decoded.height() as usize);
    let plain = match decoded {
        image::DynamicImage::ImageLuma16(b) => b.into_raw(),
        other => {
            return Err(CoreError::Unsupported(format!(
                "{}: FLIR raw thermal PNG of colour type {:?}; only 16-bit grey is read",
                path.display(),
                other.color()
            )))
        }
    };
    check_limits(path, w, h, limits, "raw thermal image")?;
    let swapped = plain.iter().map(|v| v.swap_bytes()).collect();
    Ok((w, h, swapped, plain))
}

pub(crate) fn image_record_header(w: usize, h: usize, o: Order) -> Result<Vec<u8>> {
    let dim = |v: usize, name: &'static str| {
        u16::try_from(v).map_err(|_| CoreError::param(name, format!("{v} does not fit a u16")))
    };
    let (w16, h16) = (dim(w, "width")?, dim(h, "height")?);
    let mut r = vec![0u8; IMAGE_RECORD_HEADER_LEN];
    put_u16(&mut r, 0, 2, o);
    put_u16(&mut r, 2, w16, o);
    put_u16(&mut r, 4, h16, o);
    // As in the bundled T420 record: width − 1 and height − 1 at u16 [6] and [8].
    put_u16(&mut r, 12, w16.saturating_sub(1), o);
    put_u16(&mut r, 16, h16.saturating_sub(1), o);
    Ok(r)
}

/// Encodes counts (one plane, values rounded and clamped to u16) as a raw thermal record.
/// `PngSwapped` writes the FLIR convention (samples byte-swapped inside the PNG), `Png` the
/// PNG-native order, `JpegLs` one lossless 16-bit JPEG-LS stream (the `.csq` record).
///
/// ```
/// use photonlab_io::flir_meta::{encode_raw_record, RawEncoding};
/// let counts = photonlab_core::Image::from_u16(2, 2, 1, &[1, 2, 3, 4])?;
/// let rec = encode_raw_record(&counts, RawEncoding::U16Le)?;
/// assert_eq!(rec.len(), 32 + 2 * 4);
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn encode_raw_record(counts: &Image, encoding: RawEncoding) -> Result<Vec<u8>> {
    if counts.channels() != 1 {
        return Err(CoreError::param(
            "counts",
            format!(
                "a thermal image has one plane, this one has {}",
                counts.channels()
            ),
        ));
    }
    let (w, h) = (counts.width(), counts.height());
    let samples = counts.to_u16_interleaved();
    let order = if encoding == RawEncoding::U16Be {
        Order::Big
    } else {
        Order::Little
    };
    let mut r = image_record_header(w, h, order)?;
    match encoding {
        RawEncoding::U16Le => samples.iter().for_each(|v| r.extend(v.to_le_bytes())),
        RawEncoding::U16Be => samples.iter().for_each(|v| r.extend(v.to_be_bytes())),
        RawEncoding::PngSwapped | RawEncoding::Png => {
            let stored: Vec<u16> = if encoding == RawEncoding::PngSwapped {
                samples.iter().map(|v| v.swap_bytes()).collect()
            } else {
                samples
            };
            let buf: image::ImageBuffer<image::Luma<u16>, Vec<u16>> =
                image::ImageBuffer::from_raw(w as u32, h as u32, stored)
                    .ok_or_else(|| CoreError::param("counts", "size mismatch"))?;
            let mut png = Vec::new();
            buf.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
                .map_err(|e| CoreError::Unsupported(format!("PNG encoding failed: {e}")))?;
            r.extend(png);
        }
        RawEncoding::JpegLs => r.extend(jpegls::encode(&samples, w, h)?),
    }
    Ok(r)
}

/// Encodes an embedded-image record (FFF type 14) around an already encoded image (`JPEG`
/// or PNG bytes) of `width`x`height`.
///
/// ```
/// let rec = photonlab_io::flir_meta::encode_embedded_image_record(4, 3, &[0xFF, 0xD8])?;
/// assert_eq!(rec.len(), 34);
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn encode_embedded_image_record(
    width: usize,
    height: usize,
    encoded: &[u8],
) -> Result<Vec<u8>> {
    let mut r = image_record_header(width, height, Order::Little)?;
    r.extend_from_slice(encoded);
    Ok(r)
}

/// Decodes an embedded-image record (FFF type 14): `Some(image)` for a JPEG or PNG photo,
/// `None` for other data (ExifTool's "DAT").
///
/// ```
/// use photonlab_io::flir_meta::{decode_embedded_image_record, encode_embedded_image_record};
/// use photonlab_io::DecodeLimits;
/// let rec = encode_embedded_image_record(4, 3, b"not an image")?;
/// assert!(decode_embedded_image_record(std::path::Path::new("x"), &rec, DecodeLimits::default())?.is_none());
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn decode_embedded_image_record(
    path: &Path,
    data: &[u8],
    limits: DecodeLimits,
) -> Result<Option<Image>> {
    let body = data.get(IMAGE_RECORD_HEADER_LEN..).unwrap_or(&[]);
    let format = if body.starts_with(&[0xFF, 0xD8]) {
        image::ImageFormat::Jpeg
    } else if body.starts_with(PNG_MAGIC) {
        image::ImageFormat::Png
    } else {
        return Ok(None);
    };
    crate::photo::decode_with_image_crate(path, body, format, limits).map(|l| Some(l.image))
}

/// The FFF subtype that announces `encoding` (ExifTool/flirpy: 1 big-endian, 2 little-endian,
/// 3 PNG).
///
/// ```
/// use photonlab_io::flir_meta::{raw_subtype, RawEncoding};
/// assert_eq!(raw_subtype(RawEncoding::U16Le), 2);
/// ```
pub fn raw_subtype(encoding: RawEncoding) -> u16 {
    match encoding {
        RawEncoding::U16Be => 1,
        RawEncoding::U16Le => 2,
        RawEncoding::PngSwapped | RawEncoding::Png => 3,
        RawEncoding::JpegLs => 4,
    }
}

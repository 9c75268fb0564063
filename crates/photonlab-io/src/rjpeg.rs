//! FLIR radiometric JPEG ("R-JPEG"): an ordinary JPEG whose APP1 segments carry a whole FFF
//! file cut into chunks; reader and writer.
//!
//! Each FLIR segment (FORMATS.md, `docs/formats.md`): marker `FF E1`, u16 big-endian length
//! (counting itself), `FLIR\0`, one byte `01`, the chunk index (0-based), the index of the last
//! chunk, then the chunk. The chunks in index order are the FFF; other APP1 segments (Exif,
//! XMP) are not FLIR's. An APP1 segment holds at most 65535 − 2 − 8 = [`MAX_FLIR_CHUNK`] bytes
//! of chunk, and the one-byte index limits an FFF to 256 chunks.
//!
//! The reader validates the chunk set before concatenating: every chunk must announce the
//! same last index, each index in 0..=last must occur exactly once, and no segment may run
//! past the end of the file.

use photonlab_core::error::{CoreError, Result};
use photonlab_core::image::Image;
use std::path::Path;

/// The most chunk bytes one APP1 segment can carry: 65535 minus the length field (2) and the
/// FLIR header (8).
pub const MAX_FLIR_CHUNK: usize = 65535 - 2 - 8;
const FLIR_TAG: &[u8] = b"FLIR\0";
const MARKER_APP1: u8 = 0xE1;

/// One FLIR APP1 segment found in a JPEG.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FlirSegment<'a> {
    /// Byte offset of the segment's marker in the JPEG.
    pub offset: usize,
    /// The chunk index it announces (0-based).
    pub index: u8,
    /// The index of the last chunk it announces.
    pub last: u8,
    /// The chunk bytes.
    pub chunk: &'a [u8],
}

/// What a scan of a JPEG's segments up to its first scan found.
struct Scan<'a> {
    /// The well-formed FLIR segments, in file order.
    segments: Vec<FlirSegment<'a>>,
    /// The structural error that stopped the scan early, if any.
    error: Option<CoreError>,
    /// True when an APP1 segment announced FLIR data, even one too short or cut to hold it:
    /// such a file is radiometric or refused, never read as its preview photo.
    flir: bool,
}

/// The FLIR segments of a JPEG up to its first scan, and the structural error that stopped the
/// scan early, if any.
fn scan<'a>(path: &Path, bytes: &'a [u8]) -> Scan<'a> {
    let mut found = Scan {
        segments: Vec::new(),
        error: None,
        flir: false,
    };
    let stop = |mut found: Scan<'a>, why: String| {
        found.error = Some(CoreError::decoding(path, why));
        found
    };
    if !bytes.starts_with(&[0xFF, 0xD8]) {
        return stop(found, "not a JPEG: missing the FF D8 start marker".into());
    }
    let mut pos = 2;
    loop {
        if pos >= bytes.len() {
            return stop(
                found,
                format!("truncated JPEG: the file ends at byte {pos} before any image data"),
            );
        }
        if bytes[pos] != 0xFF {
            return stop(found, format!("JPEG: no marker at byte {pos}"));
        }
        // Markers may be preceded by fill bytes 0xFF.
        let mut m = pos + 1;
        while bytes.get(m) == Some(&0xFF) {
            m += 1;
        }
        let Some(&marker) = bytes.get(m) else {
            return stop(found, format!("truncated JPEG at byte {m}"));
        };
        match marker {
            // Start of scan or end of image: FLIR segments all come before.
            0xDA | 0xD9 => return found,
            0x01 | 0xD0..=0xD7 => {
                pos = m + 1;
                continue;
            }
            0xD8 => return stop(found, format!("JPEG: a second start marker at byte {m}")),
            _ => {}
        }
        // A FLIR tag right after the length field marks the file as radiometric even when
        // the segment is cut short.
        if marker == MARKER_APP1 && bytes.get(m + 3..).is_some_and(|p| p.starts_with(FLIR_TAG)) {
            found.flir = true;
        }
        let Some(len) = bytes
            .get(m + 1..m + 3)
            .map(|s| usize::from(u16::from_be_bytes([s[0], s[1]])))
        else {
            return stop(
                found,
                format!("truncated JPEG: segment at byte {pos} has no length"),
            );
        };
        let end = m + 1 + len;
        if len < 2 || end > bytes.len() {
            return stop(
                found,
                format!(
                    "truncated JPEG: the segment at byte {pos} of length {len} runs past the end of the {}-byte file",
                    bytes.len()
                ),
            );
        }
        let payload = &bytes[m + 3..end];
        if marker == MARKER_APP1 && payload.starts_with(FLIR_TAG) {
            found.flir = true;
            if payload.len() < 8 {
                return stop(
                    found,
                    format!("FLIR segment at byte {pos} is shorter than its 8-byte header"),
                );
            }
            found.segments.push(FlirSegment {
                offset: pos,
                index: payload[6],
                last: payload[7],
                chunk: &payload[8..],
            });
        }
        pos = end;
    }
}

/// The FLIR APP1 segments of a JPEG, in file order, after checking the JPEG's segment
/// structure up to its first scan.
///
/// ```
/// let jpg = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/rjpeg/t420_raw.jpg"))?;
/// let segs = photonlab_io::rjpeg::flir_segments(std::path::Path::new("t420_raw.jpg"), &jpg)?;
/// assert_eq!(segs.len(), 3);
/// assert!(segs.iter().all(|s| s.last == 2));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn flir_segments<'a>(path: &Path, bytes: &'a [u8]) -> Result<Vec<FlirSegment<'a>>> {
    let found = scan(path, bytes);
    match found.error {
        Some(e) => Err(e),
        None => Ok(found.segments),
    }
}

fn reassemble(path: &Path, segs: &[FlirSegment<'_>]) -> Result<Vec<u8>> {
    let bad = |why: String| CoreError::decoding(path, why);
    let Some(first) = segs.first() else {
        return Err(bad(
            "no FLIR APP1 segment: not a radiometric JPEG (no thermal data)".into(),
        ));
    };
    let last = first.last;
    let mut slot: Vec<Option<&FlirSegment<'_>>> = vec![None; usize::from(last) + 1];
    for s in segs {
        if s.last != last {
            return Err(bad(format!(
                "FLIR segments disagree on their count: the segment at byte {} says {} segments, the first says {}",
                s.offset,
                u16::from(s.last) + 1,
                u16::from(last) + 1
            )));
        }
        if s.index > last {
            return Err(bad(format!(
                "FLIR segment index {} at byte {} is beyond the last index {last}",
                s.index, s.offset
            )));
        }
        let cell = &mut slot[usize::from(s.index)];
        if let Some(prev) = cell {
            return Err(bad(format!(
                "FLIR segment {} appears twice (bytes {} and {})",
                s.index, prev.offset, s.offset
            )));
        }
        *cell = Some(s);
    }
    let mut fff = Vec::with_capacity(segs.iter().map(|s| s.chunk.len()).sum());
    for (i, s) in slot.iter().enumerate() {
        match s {
            Some(s) => fff.extend_from_slice(s.chunk),
            None => {
                return Err(bad(format!(
                    "FLIR segment {i} of {} is missing",
                    u16::from(last) + 1
                )))
            }
        }
    }
    Ok(fff)
}

/// True when `bytes` is a JPEG carrying at least one FLIR APP1 segment, well-formed or not
/// (a damaged one makes the file a radiometric JPEG that fails to decode, not a photo).
///
/// ```
/// let jpg = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/rjpeg/t420_png.jpg"))?;
/// assert!(photonlab_io::rjpeg::is_radiometric_jpeg(&jpg));
/// assert!(!photonlab_io::rjpeg::is_radiometric_jpeg(b"\xFF\xD8\xFF\xD9"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn is_radiometric_jpeg(bytes: &[u8]) -> bool {
    scan(Path::new(""), bytes).flir
}

/// The FFF file carried by a radiometric JPEG, reassembled from its FLIR segments.
///
/// ```
/// let jpg = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/rjpeg/t420_raw.jpg"))?;
/// let fff = photonlab_io::rjpeg::extract_fff(std::path::Path::new("t420_raw.jpg"), &jpg)?;
/// assert!(fff.starts_with(b"FFF\0"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn extract_fff(path: &Path, bytes: &[u8]) -> Result<Vec<u8>> {
    reassemble(path, &flir_segments(path, bytes)?)
}

/// Options of [`write_rjpeg`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RjpegOptions {
    /// JPEG quality of the displayed image, 1..=100.
    pub jpeg_quality: u8,
    /// Chunk bytes per FLIR segment, 1..=[`MAX_FLIR_CHUNK`].
    pub max_chunk: usize,
}

impl Default for RjpegOptions {
    fn default() -> Self {
        RjpegOptions {
            jpeg_quality: 90,
            max_chunk: MAX_FLIR_CHUNK,
        }
    }
}

/// Encodes an 8-bit grey or RGB image (values rounded and clamped to 0..=255) as a baseline
/// JPEG.
///
/// ```
/// let im = photonlab_core::Image::constant(8, 8, 128.0)?;
/// let jpg = photonlab_io::rjpeg::encode_jpeg(&im, 90)?;
/// assert!(jpg.starts_with(&[0xFF, 0xD8]));
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn encode_jpeg(image: &Image, quality: u8) -> Result<Vec<u8>> {
    if !(1..=100).contains(&quality) {
        return Err(CoreError::param(
            "jpeg_quality",
            format!("{quality} is outside 1..=100"),
        ));
    }
    let color = match image.channels() {
        1 => image::ExtendedColorType::L8,
        3 => image::ExtendedColorType::Rgb8,
        n => {
            return Err(CoreError::param(
                "image",
                format!("a JPEG holds 1 or 3 planes, not {n}"),
            ))
        }
    };
    let (w, h) = (u16::try_from(image.width()), u16::try_from(image.height()));
    let (Ok(w), Ok(h)) = (w, h) else {
        return Err(CoreError::param(
            "image",
            "a JPEG is at most 65535 pixels wide and high",
        ));
    };
    let mut out = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut out, quality)
        .encode(
            &image.to_u8_interleaved(),
            u32::from(w),
            u32::from(h),
            color,
        )
        .map_err(|e| CoreError::Unsupported(format!("JPEG encoding failed: {e}")))?;
    Ok(out)
}

/// Inserts `fff` into `jpeg` as FLIR APP1 segments of at most `max_chunk` chunk bytes each,
/// after the JPEG's leading APPn segments (where cameras put them).
///
/// ```
/// use photonlab_io::rjpeg::{encode_jpeg, extract_fff, flir_segments, insert_flir_segments};
/// let jpg = encode_jpeg(&photonlab_core::Image::constant(8, 8, 9.0)?, 80)?;
/// let fff = vec![7u8; 1000];
/// let r = insert_flir_segments(&jpg, &fff, 300)?;
/// let p = std::path::Path::new("x.jpg");
/// assert_eq!(flir_segments(p, &r)?.len(), 4);
/// assert_eq!(extract_fff(p, &r)?, fff);
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn insert_flir_segments(jpeg: &[u8], fff: &[u8], max_chunk: usize) -> Result<Vec<u8>> {
    if !(1..=MAX_FLIR_CHUNK).contains(&max_chunk) {
        return Err(CoreError::param(
            "max_chunk",
            format!("{max_chunk} is outside 1..={MAX_FLIR_CHUNK}"),
        ));
    }
    let p = Path::new("jpeg");
    // The carrier must be a well-formed JPEG without FLIR data of its own.
    if !flir_segments(p, jpeg)?.is_empty() {
        return Err(CoreError::param("jpeg", "already carries FLIR segments"));
    }
    let chunks: Vec<&[u8]> = fff.chunks(max_chunk).collect();
    if chunks.is_empty() || chunks.len() > 256 {
        return Err(CoreError::Limits(format!(
            "an FFF of {} bytes needs {} FLIR segments of {max_chunk} bytes; 1..=256 fit",
            fff.len(),
            chunks.len()
        )));
    }
    // Skip SOI and the leading APPn segments.
    let mut at = 2;
    while at + 4 <= jpeg.len() && jpeg[at] == 0xFF && (0xE0..=0xEF).contains(&jpeg[at + 1]) {
        at += 2 + usize::from(u16::from_be_bytes([jpeg[at + 2], jpeg[at + 3]]));
    }
    let last = (chunks.len() - 1) as u8;
    let mut out = Vec::with_capacity(jpeg.len() + fff.len() + chunks.len() * 12);
    out.extend_from_slice(&jpeg[..at]);
    for (i, c) in chunks.iter().enumerate() {
        let len = (2 + 8 + c.len()) as u16;
        out.extend_from_slice(&[0xFF, MARKER_APP1]);
        out.extend_from_slice(&len.to_be_bytes());
        out.extend_from_slice(FLIR_TAG);
        out.extend_from_slice(&[1, i as u8, last]);
        out.extend_from_slice(c);
    }
    out.extend_from_slice(&jpeg[at..]);
    Ok(out)
}

/// Writes a radiometric JPEG: `display` (the image viewers show, 8-bit grey or RGB) encoded as
/// a JPEG, carrying `fff` (a whole FFF file, e.g. from
/// [`build_fff`](super::flir_meta::build_fff)) in FLIR APP1 segments.
///
/// ```
/// use photonlab_io::rjpeg::{write_rjpeg, RjpegOptions};
/// use photonlab_io::{flir::decode_flir, DecodeLimits};
/// let fff = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"))?;
/// let display = photonlab_core::Image::constant(32, 24, 100.0)?;
/// let jpg = write_rjpeg(&display, &fff, &RjpegOptions::default())?;
/// let f = decode_flir(std::path::Path::new("t.jpg"), &jpg, DecodeLimits::default())?;
/// assert_eq!(f.counts.min_max(), (17899.0, 19192.0));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn write_rjpeg(display: &Image, fff: &[u8], opts: &RjpegOptions) -> Result<Vec<u8>> {
    let jpeg = encode_jpeg(display, opts.jpeg_quality)?;
    insert_flir_segments(&jpeg, fff, opts.max_chunk)
}

/// What a `.jpg` holds: the FFF container of a radiometric JPEG, or a plain photo.
pub(crate) enum JpegContent {
    /// The FLIR APP1 segments, reassembled into one FFF.
    Fff(Vec<u8>),
    /// No FLIR segment: a photo for the `image` crate.
    Photo,
}

/// Sorts a `.jpg` into a radiometric JPEG (its FFF) or a plain photo. A file carrying any
/// FLIR APP1 segment is radiometric: a broken segment structure or a FLIR segment too short
/// for its header is refused rather than decoded as the 8-bit preview. The FFF itself is
/// decoded one layer up (`flir_file`), so this container layer depends on no FFF reader.
pub(crate) fn classify(path: &Path, bytes: &[u8]) -> Result<JpegContent> {
    let found = scan(path, bytes);
    match found.error {
        Some(e) if found.flir => Err(e),
        None if found.flir => Ok(JpegContent::Fff(reassemble(path, &found.segments)?)),
        _ => Ok(JpegContent::Photo),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{decode_image, DecodeLimits};

    /// A small grey JPEG carrying `fff` in FLIR segments of 40 bytes.
    fn radiometric(fff: &[u8]) -> Vec<u8> {
        let jpg = encode_jpeg(&Image::constant(16, 16, 90.0).unwrap(), 80).unwrap();
        insert_flir_segments(&jpg, fff, 40).unwrap()
    }

    /// The byte offset of the first FLIR APP1 marker.
    fn first_flir(bytes: &[u8]) -> usize {
        (0..bytes.len() - 9)
            .find(|&i| bytes[i..i + 2] == [0xFF, MARKER_APP1] && &bytes[i + 4..i + 9] == FLIR_TAG)
            .unwrap()
    }

    #[test]
    fn a_flir_segment_shorter_than_its_header_is_refused_not_read_as_the_photo() {
        let good = radiometric(&[7u8; 100]);
        let at = first_flir(&good);
        let len = usize::from(u16::from_be_bytes([good[at + 2], good[at + 3]]));
        // The first FLIR segment cut to its tag and one byte: no room for index and count.
        let mut bad = good[..at].to_vec();
        bad.extend_from_slice(&[0xFF, MARKER_APP1, 0, 8]);
        bad.extend_from_slice(b"FLIR\0\x01");
        bad.extend_from_slice(&good[at + 2 + len..]);
        assert!(is_radiometric_jpeg(&bad));
        let e = decode_image(Path::new("bad.jpg"), &bad, DecodeLimits::default()).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("bad.jpg") && msg.contains("shorter than its 8-byte header"),
            "{msg}"
        );
        assert!(e.is_input_error());
    }

    #[test]
    fn a_flir_segment_cut_by_the_end_of_the_file_is_refused() {
        let good = radiometric(&[7u8; 100]);
        let cut = &good[..first_flir(&good) + 20];
        assert!(is_radiometric_jpeg(cut));
        let e = decode_image(Path::new("cut.jpg"), cut, DecodeLimits::default()).unwrap_err();
        assert!(e.to_string().contains("runs past the end"), "{e}");
    }

    #[test]
    fn a_jpeg_without_flir_segments_is_still_a_photo() {
        let jpg = encode_jpeg(&Image::constant(16, 16, 90.0).unwrap(), 80).unwrap();
        assert!(!is_radiometric_jpeg(&jpg));
        let l = decode_image(Path::new("p.jpg"), &jpg, DecodeLimits::default()).unwrap();
        assert_eq!((l.image.width(), l.image.height()), (16, 16));
    }
}

//! FLIR FFF radiometric frames (`.fff`): the raw thermal block, as 16-bit counts; and, through
//! [`read_flir`] / [`FlirSequence`], whole FLIR files (`.fff`, radiometric `.jpg`, `.seq`,
//! `.csq`) with their calibration and metadata ([`super::flir_meta`]).
//!
//! Layout (read off the bundled T420 file, see `assets/LICENSES.md`):
//! - file header, 64 bytes: magic `FFF\0`, a 16-byte creator string, then u32 format version
//!   (100), u32 offset of the record directory, u32 number of directory entries. Writers differ
//!   in byte order (ResearchIR writes little-endian, cameras big-endian): the version field
//!   reads 100 in the right order, and that decides.
//! - directory: 32-byte records: u16 type, u16 subtype, u32 version, u32 index, u32 data
//!   offset, u32 data length, 12 bytes of padding. Type 1 is the raw thermal image
//!   (subtype 2 = uncompressed 16-bit).
//! - raw record: a 32-byte header of u16 fields, little-endian whatever the file's order
//!   (`[1]` width, `[2]` height, `[6]` width − 1), then width·height u16 LE counts row by row.
//!
//! Every offset and length is checked against the file size, and width·height·2 against the
//! record length, before anything is allocated.

pub use super::flir_file::{
    decode_flir, read_flir, read_flir_with, FlirContainer, FlirFile, FlirKind, FlirMetadata,
    FLIR_FRAME_EXTENSIONS, FLIR_SEQUENCE_EXTENSIONS,
};
pub use super::flir_seq::{FlirSequence, FrameEntry, FrameInfo, SequenceEnd, SequenceFrames};
use super::{DecodeLimits, Loaded};
use photonlab_core::error::{CoreError, Result};
use photonlab_core::image::{check_size, Image, SampleFormat};
use std::path::Path;

const HEADER_LEN: usize = 64;
const ENTRY_LEN: usize = 32;
const RAW_HEADER_LEN: usize = 32;
/// Directory entry type of the raw thermal image.
const TYPE_RAW: u16 = 1;
/// Raw subtype of uncompressed 16-bit samples.
const SUBTYPE_U16: u16 = 2;

#[derive(Clone, Copy)]
enum Order {
    Little,
    Big,
}

fn u16_at(b: &[u8], at: usize, o: Order) -> Option<u16> {
    let s = b.get(at..at.checked_add(2)?)?;
    Some(match o {
        Order::Little => u16::from_le_bytes([s[0], s[1]]),
        Order::Big => u16::from_be_bytes([s[0], s[1]]),
    })
}

fn u32_at(b: &[u8], at: usize, o: Order) -> Option<u32> {
    let s = b.get(at..at.checked_add(4)?)?;
    let a = [s[0], s[1], s[2], s[3]];
    Some(match o {
        Order::Little => u32::from_le_bytes(a),
        Order::Big => u32::from_be_bytes(a),
    })
}

/// What the FFF header and directory say about the raw thermal record.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FffInfo {
    /// The creator string of the file header (e.g. `ResearchIR`, `FLIR`).
    pub creator: String,
    /// True when the file's own fields are big-endian.
    pub big_endian: bool,
    /// Offset of the raw thermal record from the start of the file, in bytes.
    pub raw_offset: usize,
    /// Length of the raw thermal record (32-byte header + samples), in bytes.
    pub raw_length: usize,
    /// Width of the thermal image, in pixels.
    pub width: usize,
    /// Height of the thermal image, in pixels.
    pub height: usize,
}

/// The byte order of a 64-byte FFF header and the span of its directory:
/// `(order, directory offset, entries, directory end)`; the end is not checked against any
/// file size. Errors are reasons, for the caller to attach to a file.
fn directory_span(header: &[u8]) -> std::result::Result<(Order, usize, usize, usize), String> {
    let order = match (
        u32_at(header, 20, Order::Little),
        u32_at(header, 20, Order::Big),
    ) {
        (Some(100), _) => Order::Little,
        (_, Some(100)) => Order::Big,
        (Some(v), _) => {
            return Err(format!(
                "format version {v} (expected 100 in either byte order)"
            ))
        }
        _ => return Err("header truncated".into()),
    };
    let dir_offset = u32_at(header, 24, order).unwrap_or(0) as usize;
    let entries = u32_at(header, 28, order).unwrap_or(0) as usize;
    if dir_offset < HEADER_LEN {
        return Err(format!(
            "directory offset {dir_offset} lies inside the 64-byte header"
        ));
    }
    let dir_end = entries
        .checked_mul(ENTRY_LEN)
        .and_then(|n| n.checked_add(dir_offset))
        .ok_or_else(|| {
            format!("directory of {entries} entries at offset {dir_offset} overflows")
        })?;
    Ok((order, dir_offset, entries, dir_end))
}

/// How much of a stream an FFF frame occupies, read from its own header and directory
/// (frames of a FLIR `.seq` follow each other with nothing in between).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum FffExtent {
    /// The header or the directory is not complete yet: at least this many bytes are needed
    /// to say how long the frame is.
    NeedAtLeast(usize),
    /// The frame's length in bytes: the end of its directory or of its furthest record.
    Frame(usize),
}

/// The extent of the FFF frame at the start of `bytes` (a prefix of the stream). Errors are
/// reasons (a bad magic, version or directory), for the caller to attach to a frame.
pub(crate) fn fff_extent(bytes: &[u8]) -> std::result::Result<FffExtent, String> {
    let magic = b"FFF\0";
    let n = bytes.len().min(magic.len());
    if bytes[..n] != magic[..n] {
        return Err("missing the FFF\\0 magic".into());
    }
    if bytes.len() < HEADER_LEN {
        return Ok(FffExtent::NeedAtLeast(HEADER_LEN));
    }
    let (order, dir_offset, _, dir_end) = directory_span(bytes)?;
    if bytes.len() < dir_end {
        return Ok(FffExtent::NeedAtLeast(dir_end));
    }
    let mut end = dir_end;
    for at in (dir_offset..dir_end).step_by(ENTRY_LEN) {
        let ty = u16_at(bytes, at, order).unwrap_or(0);
        if ty == 0 {
            // Unused entry.
            continue;
        }
        let offset = u32_at(bytes, at + 12, order).unwrap_or(0) as usize;
        let length = u32_at(bytes, at + 16, order).unwrap_or(0) as usize;
        // u32 + u32 always fits in a 64-bit usize; checked for narrower targets.
        let record_end = offset.checked_add(length).ok_or_else(|| {
            format!("record of type {ty} at offset {offset}, length {length} overflows")
        })?;
        end = end.max(record_end);
    }
    Ok(FffExtent::Frame(end))
}

/// Parses the header and directory and locates the raw thermal record, checking every field.
///
/// ```
/// use photonlab_io::flir::inspect_fff;
/// let path = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"));
/// let info = inspect_fff(path, &std::fs::read(path).unwrap())?;
/// assert_eq!((info.width, info.height), (320, 240));
/// assert_eq!(info.raw_length, 32 + 320 * 240 * 2); // the 32-byte record header, then u16 samples
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn inspect_fff(path: &Path, bytes: &[u8]) -> Result<FffInfo> {
    let bad =
        |why: String| CoreError::decoding(path, format!("not a readable FLIR FFF frame: {why}"));
    if bytes.len() < HEADER_LEN {
        return Err(bad(format!(
            "{} bytes, shorter than the 64-byte header",
            bytes.len()
        )));
    }
    if &bytes[0..4] != b"FFF\0" {
        return Err(bad("missing the FFF\\0 magic".into()));
    }
    let creator: String = bytes[4..20]
        .iter()
        .take_while(|&&c| c != 0)
        .map(|&c| {
            if c.is_ascii_graphic() || c == b' ' {
                c as char
            } else {
                '?'
            }
        })
        .collect();
    let (order, dir_offset, entries, dir_end) = directory_span(bytes).map_err(bad)?;
    if dir_end > bytes.len() {
        return Err(bad(format!(
            "directory of {entries} entries at offset {dir_offset} does not fit in the {}-byte file",
            bytes.len()
        )));
    }
    let mut raw = None;
    for at in (dir_offset..dir_end).step_by(ENTRY_LEN) {
        let ty = u16_at(bytes, at, order).unwrap_or(0);
        if ty != TYPE_RAW {
            continue;
        }
        let subtype = u16_at(bytes, at + 2, order).unwrap_or(0);
        if subtype != SUBTYPE_U16 {
            return Err(CoreError::Unsupported(format!(
                "{}: FLIR raw thermal record of subtype {subtype} (compressed); only uncompressed 16-bit (2) is read",
                path.display()
            )));
        }
        let offset = u32_at(bytes, at + 12, order).unwrap_or(0) as usize;
        let length = u32_at(bytes, at + 16, order).unwrap_or(0) as usize;
        raw = Some((offset, length));
        break;
    }
    let (raw_offset, raw_length) =
        raw.ok_or_else(|| bad("no raw thermal image record (type 1) in the directory".into()))?;
    let fits = raw_offset
        .checked_add(raw_length)
        .is_some_and(|end| end <= bytes.len() && raw_length >= RAW_HEADER_LEN);
    if !fits {
        return Err(bad(format!(
            "raw record at offset {raw_offset}, length {raw_length} does not fit in the {}-byte file",
            bytes.len()
        )));
    }
    // The raw record's own header is little-endian in every known writer.
    let width = u16_at(bytes, raw_offset + 2, Order::Little).unwrap_or(0) as usize;
    let height = u16_at(bytes, raw_offset + 4, Order::Little).unwrap_or(0) as usize;
    if width == 0 || height == 0 {
        return Err(bad(format!(
            "raw record announces a {width}x{height} image"
        )));
    }
    // Exactly: a record longer than its samples would mean a wrong width or height, and
    // the image would be read with rows shifted.
    let needed = width * height * 2 + RAW_HEADER_LEN;
    if needed != raw_length {
        return Err(bad(format!(
            "raw record announces {width}x{height} (32 + {} bytes = {needed}) but is {raw_length} bytes long",
            width * height * 2
        )));
    }
    Ok(FffInfo {
        creator,
        big_endian: matches!(order, Order::Big),
        raw_offset,
        raw_length,
        width,
        height,
    })
}

/// Decodes the raw thermal block of an FFF frame as a grey 16-bit image (counts, unscaled).
///
/// ```
/// use photonlab_io::{decode_fff, DecodeLimits};
/// use photonlab_core::SampleFormat;
/// let path = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"));
/// let l = decode_fff(path, &std::fs::read(path).unwrap(), DecodeLimits::default())?;
/// assert_eq!(l.format, SampleFormat::U16);
/// let (lo, hi) = l.image.min_max();
/// assert!(lo >= 0.0 && hi <= 65535.0 && lo < hi); // raw counts, never rescaled
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn decode_fff(path: &Path, bytes: &[u8], limits: DecodeLimits) -> Result<Loaded> {
    let info = inspect_fff(path, bytes)?;
    if info.width > limits.max_dimension as usize
        || info.height > limits.max_dimension as usize
        || (info.width * info.height) as u64 * 4 > limits.max_bytes
    {
        return Err(CoreError::Limits(format!(
            "{}: a {}x{} thermal image exceeds the decoding limits",
            path.display(),
            info.width,
            info.height
        )));
    }
    check_size(info.width, info.height)?;
    let start = info.raw_offset + RAW_HEADER_LEN;
    let end = start + info.width * info.height * 2;
    let samples = bytes
        .get(start..end)
        .ok_or_else(|| CoreError::decoding(path, "raw samples run past the end of the file"))?;
    let data = samples
        .chunks_exact(2)
        .map(|c| f32::from(u16::from_le_bytes([c[0], c[1]])))
        .collect();
    Ok(Loaded {
        image: Image::grey(info.width, info.height, data)?,
        format: SampleFormat::U16,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A minimal valid FFF file: header, one-entry directory, raw record.
    pub(crate) fn synthetic(w: u16, h: u16, big: bool) -> Vec<u8> {
        let put32 = |v: u32| {
            if big {
                v.to_be_bytes()
            } else {
                v.to_le_bytes()
            }
        };
        let put16 = |v: u16| {
            if big {
                v.to_be_bytes()
            } else {
                v.to_le_bytes()
            }
        };
        let mut b = vec![0u8; 64];
        b[0..4].copy_from_slice(b"FFF\0");
        b[4..8].copy_from_slice(b"TEST");
        b[20..24].copy_from_slice(&put32(100));
        b[24..28].copy_from_slice(&put32(64));
        b[28..32].copy_from_slice(&put32(1));
        let raw_off = 64 + 32;
        let len = 32 + 2 * usize::from(w) * usize::from(h);
        let mut e = vec![0u8; 32];
        e[0..2].copy_from_slice(&put16(1));
        e[2..4].copy_from_slice(&put16(2));
        e[4..8].copy_from_slice(&put32(100));
        e[12..16].copy_from_slice(&put32(raw_off as u32));
        e[16..20].copy_from_slice(&put32(len as u32));
        b.extend(e);
        let mut r = vec![0u8; 32];
        r[0..2].copy_from_slice(&2u16.to_le_bytes());
        r[2..4].copy_from_slice(&w.to_le_bytes());
        r[4..6].copy_from_slice(&h.to_le_bytes());
        r[12..14].copy_from_slice(&(w - 1).to_le_bytes());
        b.extend(r);
        for i in 0..u32::from(w) * u32::from(h) {
            b.extend(((1000 + i) as u16).to_le_bytes());
        }
        b
    }

    #[test]
    fn reads_both_byte_orders() {
        for big in [false, true] {
            let b = synthetic(5, 3, big);
            let l = decode_fff(Path::new("x.fff"), &b, DecodeLimits::default()).unwrap();
            assert_eq!((l.image.width(), l.image.height()), (5, 3));
            assert_eq!(l.format, SampleFormat::U16);
            assert_eq!(l.image.get(0, 1, 2), 1011.0);
            assert_eq!(inspect_fff(Path::new("x.fff"), &b).unwrap().big_endian, big);
        }
    }

    #[test]
    fn reads_the_bundled_t420_frame() {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/infrared/flir_t420.fff");
        let bytes = std::fs::read(&p).unwrap();
        let info = inspect_fff(&p, &bytes).unwrap();
        assert_eq!((info.raw_offset, info.raw_length), (2748, 153632));
        assert_eq!(info.creator, "ResearchIR");
        let l = decode_fff(&p, &bytes, DecodeLimits::default()).unwrap();
        assert_eq!((l.image.width(), l.image.height()), (320, 240));
        assert_eq!(l.image.min_max(), (17899.0, 19192.0));
    }

    #[test]
    fn refuses_forged_and_truncated_files() {
        let good = synthetic(4, 4, false);
        let p = Path::new("x.fff");
        let l = DecodeLimits::default();
        assert!(decode_fff(p, &good[..good.len() - 1], l).is_err());
        let mut forged = good.clone();
        forged[96 + 2..96 + 4].copy_from_slice(&60000u16.to_le_bytes()); // width
        assert!(decode_fff(p, &forged, l).is_err());
        let mut forged = good.clone();
        forged[28..32].copy_from_slice(&u32::MAX.to_le_bytes()); // entries
        assert!(decode_fff(p, &forged, l).is_err());
        let mut forged = good.clone();
        forged[64 + 12..64 + 16].copy_from_slice(&u32::MAX.to_le_bytes()); // raw offset
        assert!(decode_fff(p, &forged, l).is_err());
        let mut forged = good;
        forged[20..24].copy_from_slice(&7u32.to_le_bytes());
        assert!(decode_fff(p, &forged, l).is_err());
        assert!(decode_fff(p, b"FFF\0", l).is_err());
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]
        // Fuzz targets: arbitrary bytes and single-byte mutations of a valid file never panic.
        #[test]
        fn fff_reader_never_panics(bytes in proptest::collection::vec(any::<u8>(), 0..700)) {
            let _ = decode_fff(Path::new("f.fff"), &bytes, DecodeLimits::default());
        }

        #[test]
        fn fff_reader_never_panics_on_mutations(pos in 0usize..200, val in any::<u8>(), big in any::<bool>()) {
            let mut b = synthetic(6, 5, big);
            let i = pos % b.len();
            b[i] = val;
            let _ = decode_fff(Path::new("f.fff"), &b, DecodeLimits::default());
        }
    }
}

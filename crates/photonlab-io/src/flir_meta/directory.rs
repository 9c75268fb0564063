//! The FFF header and record directory, and the writer of FFF files from records.

use super::*;

/// One entry of the FFF record directory.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct FffRecord {
    /// Record type (1 raw thermal, 14 embedded image, 32 camera info, ...).
    pub record_type: u16,
    /// Record subtype (for raw data: 1 big-endian, 2 little-endian, 3 PNG).
    pub subtype: u16,
    /// Record version.
    pub version: u32,
    /// Record index.
    pub index: u32,
    /// Offset of the record data from the start of the FFF, in bytes.
    pub offset: usize,
    /// Length of the record data, in bytes.
    pub length: usize,
}

/// The header and record directory of an FFF file, every record checked to lie in the file.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct FffDirectory {
    /// The creator string of the header (e.g. `ResearchIR`, `FLIR`).
    pub creator: String,
    /// The format version (100 or 101 seen).
    pub version: u32,
    /// True when the header and directory are big-endian.
    pub big_endian: bool,
    /// The used directory entries (type 0 entries are unused and left out).
    pub records: Vec<FffRecord>,
    /// Bytes from the start of the file to the end of the last byte the header, directory or
    /// any record uses: the length of this frame inside a `.seq`.
    pub extent: usize,
}

impl FffDirectory {
    /// The first record of `record_type`, if any.
    ///
    /// ```
    /// use photonlab_io::flir_meta::{parse_fff_directory, RECORD_RAW};
    /// let bytes = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"))?;
    /// let dir = parse_fff_directory(std::path::Path::new("t420.fff"), &bytes)?;
    /// assert_eq!(dir.find(RECORD_RAW).map(|r| r.offset), Some(2748));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn find(&self, record_type: u16) -> Option<&FffRecord> {
        self.records.iter().find(|r| r.record_type == record_type)
    }

    /// The data of `record` inside `bytes` (the file the directory was parsed from).
    ///
    /// ```
    /// use photonlab_io::flir_meta::{parse_fff_directory, RECORD_CAMERA_INFO};
    /// let bytes = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"))?;
    /// let dir = parse_fff_directory(std::path::Path::new("t420.fff"), &bytes)?;
    /// let rec = dir.find(RECORD_CAMERA_INFO).unwrap();
    /// assert_eq!(dir.data(&bytes, rec).len(), 2428);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn data<'a>(&self, bytes: &'a [u8], record: &FffRecord) -> &'a [u8] {
        // Checked in `parse_fff_directory`; an empty slice for a foreign `bytes`.
        bytes
            .get(record.offset..record.offset + record.length)
            .unwrap_or(&[])
    }
}

/// Checks that `bytes` start with an FFF header, whatever follows.
pub(crate) fn has_fff_magic(bytes: &[u8]) -> bool {
    bytes.starts_with(b"FFF\0")
}

/// Reads the 64-byte header: (creator, version, order, directory offset, entries).
pub(crate) fn parse_header(
    path: &Path,
    bytes: &[u8],
) -> Result<(String, u32, Order, usize, usize)> {
    let bad =
        |why: String| CoreError::decoding(path, format!("not a readable FLIR FFF file: {why}"));
    if bytes.len() < FFF_HEADER_LEN {
        return Err(bad(format!(
            "{} bytes, shorter than the 64-byte header",
            bytes.len()
        )));
    }
    if !has_fff_magic(bytes) {
        return Err(bad("missing the FFF\\0 magic".into()));
    }
    let creator = string_at(bytes, 4, 16).unwrap_or_default();
    let le = u32_at(bytes, 20, Order::Little).unwrap_or(0);
    let be = u32_at(bytes, 20, Order::Big).unwrap_or(0);
    let (version, order) = if (100..200).contains(&le) {
        (le, Order::Little)
    } else if (100..200).contains(&be) {
        (be, Order::Big)
    } else {
        return Err(bad(format!(
            "format version {le} (expected 100..199 in either byte order)"
        )));
    };
    let dir_offset = u32_at(bytes, 24, order).unwrap_or(0) as usize;
    let entries = u32_at(bytes, 28, order).unwrap_or(0) as usize;
    Ok((creator, version, order, dir_offset, entries))
}

/// The directory end announced by a header, for readers that fetch a frame piece by piece.
fn announced_directory_end(path: &Path, header: &[u8]) -> Result<usize> {
    let (_, _, _, dir_offset, entries) = parse_header(path, header)?;
    entries
        .checked_mul(FFF_ENTRY_LEN)
        .and_then(|n| n.checked_add(dir_offset))
        .filter(|_| dir_offset >= FFF_HEADER_LEN)
        .ok_or_else(|| {
            CoreError::decoding(
                path,
                format!("FFF directory of {entries} entries at offset {dir_offset} is impossible"),
            )
        })
}

/// Offset, length and subtype of the first record of `record_type` announced by a header and
/// its directory (`bytes` holds at least the directory), not checked against any file size:
/// for readers that fetch one record of a frame without the rest.
pub(crate) fn announced_record(
    path: &Path,
    bytes: &[u8],
    record_type: u16,
) -> Result<Option<(usize, usize, u16)>> {
    let (_, _, order, dir_offset, entries) = parse_header(path, bytes)?;
    for i in 0..entries {
        let at = dir_offset + i * FFF_ENTRY_LEN;
        if u16_at(bytes, at, order) == Some(record_type) {
            let off = u32_at(bytes, at + 12, order).unwrap_or(0) as usize;
            let len = u32_at(bytes, at + 16, order).unwrap_or(0) as usize;
            let subtype = u16_at(bytes, at + 2, order).unwrap_or(0);
            return Ok(Some((off, len, subtype)));
        }
    }
    Ok(None)
}

/// Parses the header and record directory of an FFF file, checking every record against the
/// file size.
///
/// ```
/// use photonlab_io::flir_meta::parse_fff_directory;
/// let bytes = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"))?;
/// let dir = parse_fff_directory(std::path::Path::new("t420.fff"), &bytes)?;
/// assert_eq!(dir.creator, "ResearchIR");
/// assert_eq!(dir.records.iter().map(|r| r.record_type).collect::<Vec<_>>(), vec![32, 1]);
/// assert_eq!(dir.extent, bytes.len());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn parse_fff_directory(path: &Path, bytes: &[u8]) -> Result<FffDirectory> {
    let (creator, version, order, dir_offset, entries) = parse_header(path, bytes)?;
    let bad =
        |why: String| CoreError::decoding(path, format!("not a readable FLIR FFF file: {why}"));
    let dir_end = announced_directory_end(path, bytes)?;
    if dir_end > bytes.len() {
        return Err(bad(format!(
            "directory of {entries} entries at offset {dir_offset} does not fit in the {}-byte file",
            bytes.len()
        )));
    }
    let mut records = Vec::new();
    let mut extent = dir_end;
    for i in 0..entries {
        let at = dir_offset + i * FFF_ENTRY_LEN;
        let get16 = |k| u16_at(bytes, at + k, order).unwrap_or(0);
        let get32 = |k| u32_at(bytes, at + k, order).unwrap_or(0);
        let record_type = get16(0);
        if record_type == 0 {
            continue;
        }
        let (offset, length) = (get32(12) as usize, get32(16) as usize);
        let end = offset
            .checked_add(length)
            .filter(|&e| e <= bytes.len())
            .ok_or_else(|| {
                bad(format!(
                    "record {i} (type {record_type}) at offset {offset}, length {length} does not fit in the {}-byte file",
                    bytes.len()
                ))
            })?;
        extent = extent.max(end);
        records.push(FffRecord {
            record_type,
            subtype: get16(2),
            version: get32(4),
            index: get32(8),
            offset,
            length,
        });
    }
    Ok(FffDirectory {
        creator,
        version,
        big_endian: order == Order::Big,
        records,
        extent,
    })
}

/// One record to write with [`build_fff`].
#[derive(Clone, Debug)]
pub struct FffRecordData {
    /// Record type.
    pub record_type: u16,
    /// Record subtype.
    pub subtype: u16,
    /// Record version.
    pub version: u32,
    /// Record data.
    pub data: Vec<u8>,
}

/// One FLIR frame as an FFF (little-endian, creator `photonlab`): the camera-info record of
/// `info` (calibration, timestamp) then the raw thermal record of `counts` in `encoding` —
/// a `.fff` file, or with [`RawEncoding::JpegLs`] one frame of a `.csq`.
///
/// ```
/// use photonlab_io::flir_meta::{encode_fff_frame, CameraInfo, RawEncoding};
/// use photonlab_io::flir::decode_flir;
/// let p = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"));
/// let t420 = photonlab_io::flir::read_flir(p)?;
/// let info = CameraInfo::from_calibration(t420.calibration()?.clone(), 320, 240);
/// let frame = encode_fff_frame(&info, &t420.counts, RawEncoding::JpegLs)?;
/// let back = decode_flir("f.fff".as_ref(), &frame, Default::default())?;
/// assert_eq!((back.counts, back.metadata.raw_encoding), (t420.counts, RawEncoding::JpegLs));
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn encode_fff_frame(
    info: &CameraInfo,
    counts: &Image,
    encoding: RawEncoding,
) -> Result<Vec<u8>> {
    build_fff(
        "photonlab",
        false,
        &[
            FffRecordData {
                record_type: RECORD_CAMERA_INFO,
                subtype: 1,
                version: 100,
                data: encode_camera_info(info, false)?,
            },
            FffRecordData {
                record_type: RECORD_RAW,
                subtype: raw_subtype(encoding),
                version: 100,
                data: encode_raw_record(counts, encoding)?,
            },
        ],
    )
}

/// Writes an FFF file: the 64-byte header, a directory of `records.len()` entries at offset
/// 64, then each record's data in order. Offsets and lengths are checked to fit u32.
///
/// ```
/// use photonlab_io::flir_meta::{build_fff, parse_fff_directory, FffRecordData};
/// let f = build_fff("photonlab", true, &[FffRecordData { record_type: 43, subtype: 1, version: 100, data: vec![0; 8] }])?;
/// let dir = parse_fff_directory(std::path::Path::new("x.fff"), &f)?;
/// assert!(dir.big_endian && dir.records[0].record_type == 43);
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn build_fff(creator: &str, big_endian: bool, records: &[FffRecordData]) -> Result<Vec<u8>> {
    let o = Order::big(big_endian);
    let too_big = || CoreError::Limits("an FFF file is limited to 4 GiB".into());
    let n = u32::try_from(records.len()).map_err(|_| too_big())?;
    let mut out = vec![0u8; FFF_HEADER_LEN + records.len() * FFF_ENTRY_LEN];
    out[0..4].copy_from_slice(b"FFF\0");
    let c = creator.as_bytes();
    let cn = c.len().min(15);
    out[4..4 + cn].copy_from_slice(&c[..cn]);
    put_u32(&mut out, 20, 100, o);
    put_u32(&mut out, 24, FFF_HEADER_LEN as u32, o);
    put_u32(&mut out, 28, n, o);
    // Next free index, as in the files seen.
    put_u32(&mut out, 32, n + 1, o);
    for (i, r) in records.iter().enumerate() {
        let offset = u32::try_from(out.len()).map_err(|_| too_big())?;
        let length = u32::try_from(r.data.len()).map_err(|_| too_big())?;
        let at = FFF_HEADER_LEN + i * FFF_ENTRY_LEN;
        put_u16(&mut out, at, r.record_type, o);
        put_u16(&mut out, at + 2, r.subtype, o);
        put_u32(&mut out, at + 4, r.version, o);
        put_u32(&mut out, at + 8, i as u32 + 1, o);
        put_u32(&mut out, at + 12, offset, o);
        put_u32(&mut out, at + 16, length, o);
        out.extend_from_slice(&r.data);
    }
    u32::try_from(out.len()).map_err(|_| too_big())?;
    Ok(out)
}

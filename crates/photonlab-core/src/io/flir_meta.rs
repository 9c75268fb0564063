//! FLIR FFF containers: the record directory, the camera-info record (calibration, camera,
//! lens, date), the raw thermal record (raw 16-bit in either byte order, or PNG), the
//! embedded visible photo; and a writer of FFF files from records.
//!
//! Layout, with sources (see also `docs/formats.md`):
//! - header, 64 bytes: `FFF\0`, a 16-byte creator string, then u32 format version, u32 offset
//!   of the record directory, u32 number of entries (ExifTool FLIR "Header" tags; flirpy
//!   `FffHeader`). The version (100 or 101 seen) decides the byte order of the header and
//!   directory: it reads below 200 only in the right order.
//! - directory entries, 32 bytes: u16 record type, u16 subtype, u32 version, u32 index,
//!   u32 offset of the record from the start of the FFF, u32 length, then parent, object
//!   number and checksum (u32 each). Types (ExifTool "FLIR FFF Tags"): 1 raw thermal image,
//!   14 embedded image, 32 camera info, 34 palette, 43 GPS.
//! - every record's own u16 fields start with a byte-order marker that reads 2 in the
//!   record's order (the hidden ExifTool `CameraInfoByteOrder` field; flirpy checks it too),
//!   so a record's order may differ from the directory's.
//! - raw and embedded-image records: u16 `[1]` width, `[2]` height (ExifTool "Index2" 1 and 2),
//!   then the data from byte 32 (Index2 16): raw 16-bit samples in the record's order, or a
//!   PNG (`\x89PNG`), or for the embedded image usually a JPEG.
//! - camera-info record: byte offsets from the ExifTool "FLIR CameraInfo Tags" table (its
//!   Index1 column), value types read off the bundled T420 record and checked against
//!   ExifTool 12.57's output for that file; see [`CameraInfo`].

use super::DecodeLimits;
use crate::error::{CoreError, Result};
use crate::image::{check_size, Image};
use crate::radiometry::{Calibration, ZERO_CELSIUS};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Length of the FFF file header.
pub const FFF_HEADER_LEN: usize = 64;
/// Length of one directory entry.
pub const FFF_ENTRY_LEN: usize = 32;
/// Length of the header that starts raw and embedded-image records.
pub const IMAGE_RECORD_HEADER_LEN: usize = 32;
/// Record type of the raw thermal image.
pub const RECORD_RAW: u16 = 1;
/// Record type of the embedded (visible) image.
pub const RECORD_EMBEDDED_IMAGE: u16 = 14;
/// Record type of the camera information (calibration and object parameters).
pub const RECORD_CAMERA_INFO: u16 = 32;
/// The smallest camera-info record that holds every calibration field (Planck R2 ends at 784).
pub const CAMERA_INFO_CALIBRATION_LEN: usize = 784;
/// The length of the camera-info record this crate writes (every field it reads fits).
pub const CAMERA_INFO_LEN: usize = 1128;
const PNG_MAGIC: &[u8] = b"\x89PNG\r\n\x1a\n";

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Order {
    Little,
    Big,
}

impl Order {
    fn big(big: bool) -> Order {
        if big {
            Order::Big
        } else {
            Order::Little
        }
    }
}

pub(crate) fn u16_at(b: &[u8], at: usize, o: Order) -> Option<u16> {
    let s = b.get(at..at.checked_add(2)?)?;
    let a = [s[0], s[1]];
    Some(match o {
        Order::Little => u16::from_le_bytes(a),
        Order::Big => u16::from_be_bytes(a),
    })
}

pub(crate) fn u32_at(b: &[u8], at: usize, o: Order) -> Option<u32> {
    let s = b.get(at..at.checked_add(4)?)?;
    let a = [s[0], s[1], s[2], s[3]];
    Some(match o {
        Order::Little => u32::from_le_bytes(a),
        Order::Big => u32::from_be_bytes(a),
    })
}

fn f32_at(b: &[u8], at: usize, o: Order) -> Option<f64> {
    u32_at(b, at, o).map(|v| f64::from(f32::from_bits(v)))
}

fn put_u16(out: &mut [u8], at: usize, v: u16, o: Order) {
    let b = match o {
        Order::Little => v.to_le_bytes(),
        Order::Big => v.to_be_bytes(),
    };
    out[at..at + 2].copy_from_slice(&b);
}

fn put_u32(out: &mut [u8], at: usize, v: u32, o: Order) {
    let b = match o {
        Order::Little => v.to_le_bytes(),
        Order::Big => v.to_be_bytes(),
    };
    out[at..at + 4].copy_from_slice(&b);
}

fn put_f32(out: &mut [u8], at: usize, v: f64, o: Order) {
    put_u32(out, at, (v as f32).to_bits(), o);
}

/// A NUL-terminated string field, with non-printable bytes shown as `?`.
fn string_at(b: &[u8], at: usize, len: usize) -> Option<String> {
    let s = b.get(at..at.checked_add(len)?)?;
    let text: String = s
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
    let text = text.trim().to_string();
    Some(text)
}

fn non_empty(s: Option<String>) -> Option<String> {
    s.filter(|s| !s.is_empty())
}

/// The byte order of a record from its leading marker (2 in the record's own order).
fn record_order(data: &[u8]) -> Option<Order> {
    match data.get(0..2)? {
        [2, 0] => Some(Order::Little),
        [0, 2] => Some(Order::Big),
        _ => None,
    }
}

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
    /// use photonlab_core::io::flir_meta::{parse_fff_directory, RECORD_RAW};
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
    /// use photonlab_core::io::flir_meta::{parse_fff_directory, RECORD_CAMERA_INFO};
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
fn parse_header(path: &Path, bytes: &[u8]) -> Result<(String, u32, Order, usize, usize)> {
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
pub(crate) fn announced_directory_end(path: &Path, header: &[u8]) -> Result<usize> {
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

/// The frame extent announced by a header and its directory (`bytes` holds at least the
/// directory), without checking that the records fit: for readers that fetch a frame piece by
/// piece and must know how much to read.
pub(crate) fn announced_extent(path: &Path, bytes: &[u8]) -> Result<usize> {
    let (_, _, order, dir_offset, entries) = parse_header(path, bytes)?;
    let dir_end = announced_directory_end(path, bytes)?;
    let mut extent = dir_end;
    for i in 0..entries {
        let at = dir_offset + i * FFF_ENTRY_LEN;
        let (ty, off, len) = (
            u16_at(bytes, at, order),
            u32_at(bytes, at + 12, order),
            u32_at(bytes, at + 16, order),
        );
        let (Some(ty), Some(off), Some(len)) = (ty, off, len) else {
            return Err(CoreError::decoding(
                path,
                "FFF directory runs past the data read",
            ));
        };
        if ty == 0 {
            continue;
        }
        let end = (off as usize).checked_add(len as usize).ok_or_else(|| {
            CoreError::decoding(
                path,
                format!("FFF record at offset {off} of length {len} overflows"),
            )
        })?;
        extent = extent.max(end);
    }
    Ok(extent)
}

/// Parses the header and record directory of an FFF file, checking every record against the
/// file size.
///
/// ```
/// use photonlab_core::io::flir_meta::parse_fff_directory;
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

/// A date and time as FLIR cameras record it: seconds since 1970-01-01 UTC, milliseconds,
/// and the camera's time-zone offset.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FlirDateTime {
    /// Seconds since 1970-01-01 00:00:00 UTC.
    pub unix_seconds: i64,
    /// Milliseconds within the second.
    pub milliseconds: u16,
    /// Offset of the camera's local time from UTC, in minutes (east positive).
    pub utc_offset_minutes: i32,
    /// The local date and time in ISO 8601, e.g. `2024-08-23T14:29:24.092+00:00`.
    pub iso8601: String,
}

impl FlirDateTime {
    /// Builds the date from the three stored fields: `unix_seconds` (UTC), `milliseconds`,
    /// and the stored zone field, which counts minutes *west* of UTC (local time is
    /// `unix − zone·60`, as ExifTool renders it).
    ///
    /// ```
    /// use photonlab_core::io::flir_meta::FlirDateTime;
    /// let d = FlirDateTime::from_fields(1724423364, 92, 0);
    /// assert_eq!(d.iso8601, "2024-08-23T14:29:24.092+00:00");
    /// let d = FlirDateTime::from_fields(0, 0, -90);
    /// assert_eq!(d.iso8601, "1970-01-01T01:30:00.000+01:30");
    /// ```
    pub fn from_fields(unix_seconds: u32, milliseconds: u32, zone_minutes_west: i16) -> Self {
        let offset = -i32::from(zone_minutes_west);
        let local = i64::from(unix_seconds) + i64::from(offset) * 60;
        let days = local.div_euclid(86_400);
        let secs = local.rem_euclid(86_400);
        let (y, m, d) = civil_from_days(days);
        let ms = (milliseconds % 1000) as u16;
        let sign = if offset < 0 { '-' } else { '+' };
        let iso8601 = format!(
            "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}.{ms:03}{sign}{:02}:{:02}",
            secs / 3600,
            secs % 3600 / 60,
            secs % 60,
            offset.abs() / 60,
            offset.abs() % 60
        );
        FlirDateTime {
            unix_seconds: i64::from(unix_seconds),
            milliseconds: ms,
            utc_offset_minutes: offset,
            iso8601,
        }
    }
}

/// Proleptic Gregorian (year, month, day) of a day count from 1970-01-01, by the standard
/// era decomposition (400-year cycles of 146097 days).
fn civil_from_days(days: i64) -> (i64, u32, u32) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    let y = yoe + era * 400 + i64::from(m <= 2);
    (y, m, d)
}

/// The camera-info record (FFF type 32): calibration, object parameters, camera, lens and
/// date. Byte offsets from the start of the record (ExifTool FLIR CameraInfo tags):
///
/// | offset | field | stored as |
/// |---|---|---|
/// | 0 | byte-order marker (2) | u16 |
/// | 2, 4 | image width, height | u16 |
/// | 32 | emissivity | f32 |
/// | 36 | object distance (m) | f32 |
/// | 40, 44, 48 | reflected apparent, atmospheric, IR-window temperature | f32, kelvin |
/// | 52 | IR-window transmission | f32 |
/// | 60 | relative humidity | f32, fraction (a value above 2 is a percentage) |
/// | 88, 92, 96 | Planck R1, B, F | f32 |
/// | 112..128 | atmospheric α1, α2, β1, β2, X | f32 |
/// | 144, 148 | camera temperature range max, min | f32, kelvin |
/// | 212 | camera model | 32 chars |
/// | 244, 260, 276 | camera part number, serial number, software | 16 chars each |
/// | 368 | lens model | 32 chars |
/// | 400, 416 | lens part number, serial number | 16 chars each |
/// | 436 | field of view (degrees) | f32 |
/// | 492, 508, 540 | filter model (16), part number (32), serial number (32) | chars |
/// | 776 | Planck O | i32 |
/// | 780 | Planck R2 | f32 |
/// | 784, 786 | raw value range min, max | u16 |
/// | 824, 828 | raw value median, range | u16 |
/// | 900 | date: u32 seconds since 1970 UTC, u32 milliseconds (low 16 bits), i16 zone (minutes west) | |
/// | 912 | focus step count | u16 |
/// | 1116 | focus distance (m) | f32 |
/// | 1124 | frame rate (Hz) | u16 |
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CameraInfo {
    /// The calibration and object parameters, `None` when the record is too short to hold
    /// them (fewer than 784 bytes).
    pub calibration: Option<Calibration>,
    /// Image width the record announces, in pixels.
    pub width: usize,
    /// Image height the record announces, in pixels.
    pub height: usize,
    /// Camera model, e.g. `FLIR T420`.
    pub camera_model: Option<String>,
    /// Camera part number.
    pub camera_part_number: Option<String>,
    /// Camera serial number.
    pub camera_serial_number: Option<String>,
    /// Camera software version.
    pub camera_software: Option<String>,
    /// Lens model, e.g. `FOL10`.
    pub lens_model: Option<String>,
    /// Lens part number.
    pub lens_part_number: Option<String>,
    /// Lens serial number.
    pub lens_serial_number: Option<String>,
    /// Filter model.
    pub filter_model: Option<String>,
    /// Filter part number.
    pub filter_part_number: Option<String>,
    /// Filter serial number.
    pub filter_serial_number: Option<String>,
    /// Horizontal field of view, in degrees.
    pub field_of_view: Option<f64>,
    /// Upper end of the camera's temperature range, in °C.
    pub camera_temperature_range_max: Option<f64>,
    /// Lower end of the camera's temperature range, in °C.
    pub camera_temperature_range_min: Option<f64>,
    /// Smallest raw value of the camera's range, in counts.
    pub raw_value_range_min: Option<u16>,
    /// Largest raw value of the camera's range, in counts.
    pub raw_value_range_max: Option<u16>,
    /// Median raw value of the image, in counts.
    pub raw_value_median: Option<u16>,
    /// Spread of the raw values of the image, in counts.
    pub raw_value_range: Option<u16>,
    /// Date and time of the capture.
    pub date_time_original: Option<FlirDateTime>,
    /// Focus step count.
    pub focus_step_count: Option<u16>,
    /// Focus distance, in metres.
    pub focus_distance: Option<f64>,
    /// Frame rate, in Hz.
    pub frame_rate: Option<u16>,
}

/// Parses a camera-info record (the data of an FFF type-32 entry).
///
/// ```
/// use photonlab_core::io::flir_meta::{parse_camera_info, parse_fff_directory, RECORD_CAMERA_INFO};
/// let bytes = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"))?;
/// let p = std::path::Path::new("t420.fff");
/// let dir = parse_fff_directory(p, &bytes)?;
/// let info = parse_camera_info(p, dir.data(&bytes, dir.find(RECORD_CAMERA_INFO).unwrap()))?;
/// assert_eq!(info.lens_model.as_deref(), Some("FOL10"));
/// assert_eq!(info.calibration.unwrap().planck_o, -5588.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn parse_camera_info(path: &Path, data: &[u8]) -> Result<CameraInfo> {
    let o = record_order(data).ok_or_else(|| {
        CoreError::decoding(
            path,
            "FLIR camera-info record does not start with the byte-order marker 2",
        )
    })?;
    let f = |at| f32_at(data, at, o);
    let kelvin_to_c = |at| f(at).map(|k| k - ZERO_CELSIUS);
    let u16f = |at| u16_at(data, at, o);
    let calibration = if data.len() >= CAMERA_INFO_CALIBRATION_LEN {
        let get = |at: usize| f(at).unwrap_or(f64::NAN);
        let rh = get(60);
        Some(Calibration {
            planck_r1: get(88),
            planck_r2: get(780),
            planck_b: get(92),
            planck_f: get(96),
            planck_o: f64::from(u32_at(data, 776, o).unwrap_or(0) as i32),
            emissivity: get(32),
            object_distance: get(36),
            reflected_temperature: get(40) - ZERO_CELSIUS,
            atmospheric_temperature: get(44) - ZERO_CELSIUS,
            // Some FFF writers store a percentage: ExifTool reads a value above 2 as one.
            relative_humidity: if rh > 2.0 { rh / 100.0 } else { rh },
            ir_window_temperature: get(48) - ZERO_CELSIUS,
            ir_window_transmission: get(52),
            atmospheric_trans_alpha1: get(112),
            atmospheric_trans_alpha2: get(116),
            atmospheric_trans_beta1: get(120),
            atmospheric_trans_beta2: get(124),
            atmospheric_trans_x: get(128),
        })
    } else {
        None
    };
    let date_time_original = match (
        u32_at(data, 900, o),
        u32_at(data, 904, o),
        u16_at(data, 908, o),
    ) {
        (Some(s), Some(ms), Some(tz)) if s != 0 => {
            Some(FlirDateTime::from_fields(s, ms & 0xffff, tz as i16))
        }
        _ => None,
    };
    Ok(CameraInfo {
        calibration,
        width: usize::from(u16f(2).unwrap_or(0)),
        height: usize::from(u16f(4).unwrap_or(0)),
        camera_model: non_empty(string_at(data, 212, 32)),
        camera_part_number: non_empty(string_at(data, 244, 16)),
        camera_serial_number: non_empty(string_at(data, 260, 16)),
        camera_software: non_empty(string_at(data, 276, 16)),
        lens_model: non_empty(string_at(data, 368, 32)),
        lens_part_number: non_empty(string_at(data, 400, 16)),
        lens_serial_number: non_empty(string_at(data, 416, 16)),
        filter_model: non_empty(string_at(data, 492, 16)),
        filter_part_number: non_empty(string_at(data, 508, 32)),
        filter_serial_number: non_empty(string_at(data, 540, 32)),
        field_of_view: f(436),
        camera_temperature_range_max: kelvin_to_c(144),
        camera_temperature_range_min: kelvin_to_c(148),
        raw_value_range_min: u16f(784),
        raw_value_range_max: u16f(786),
        raw_value_median: u16f(824),
        raw_value_range: u16f(828),
        date_time_original,
        focus_step_count: u16f(912),
        focus_distance: f(1116),
        frame_rate: u16f(1124),
    })
}

/// Encodes `info` as a camera-info record of [`CAMERA_INFO_LEN`] bytes in the given byte
/// order (the inverse of [`parse_camera_info`] for every field it reads; the date is written
/// in UTC with its zone).
///
/// ```
/// use photonlab_core::io::flir_meta::{encode_camera_info, parse_camera_info, CameraInfo};
/// use photonlab_core::radiometry::Calibration;
/// let info = CameraInfo::from_calibration(Calibration::example_t420(), 320, 240);
/// let rec = encode_camera_info(&info, true)?;
/// let back = parse_camera_info(std::path::Path::new("x"), &rec)?;
/// assert_eq!(back.calibration, info.calibration);
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn encode_camera_info(info: &CameraInfo, big_endian: bool) -> Result<Vec<u8>> {
    let o = Order::big(big_endian);
    let mut r = vec![0u8; CAMERA_INFO_LEN];
    let dim = |v: usize, name: &'static str| {
        u16::try_from(v).map_err(|_| CoreError::param(name, format!("{v} does not fit a u16")))
    };
    put_u16(&mut r, 0, 2, o);
    put_u16(&mut r, 2, dim(info.width, "width")?, o);
    put_u16(&mut r, 4, dim(info.height, "height")?, o);
    if let Some(c) = &info.calibration {
        put_f32(&mut r, 32, c.emissivity, o);
        put_f32(&mut r, 36, c.object_distance, o);
        put_f32(&mut r, 40, c.reflected_temperature + ZERO_CELSIUS, o);
        put_f32(&mut r, 44, c.atmospheric_temperature + ZERO_CELSIUS, o);
        put_f32(&mut r, 48, c.ir_window_temperature + ZERO_CELSIUS, o);
        put_f32(&mut r, 52, c.ir_window_transmission, o);
        put_f32(&mut r, 60, c.relative_humidity, o);
        put_f32(&mut r, 88, c.planck_r1, o);
        put_f32(&mut r, 92, c.planck_b, o);
        put_f32(&mut r, 96, c.planck_f, o);
        put_f32(&mut r, 112, c.atmospheric_trans_alpha1, o);
        put_f32(&mut r, 116, c.atmospheric_trans_alpha2, o);
        put_f32(&mut r, 120, c.atmospheric_trans_beta1, o);
        put_f32(&mut r, 124, c.atmospheric_trans_beta2, o);
        put_f32(&mut r, 128, c.atmospheric_trans_x, o);
        put_u32(&mut r, 776, c.planck_o.round() as i32 as u32, o);
        put_f32(&mut r, 780, c.planck_r2, o);
    }
    let strings: [(&Option<String>, usize, usize); 10] = [
        (&info.camera_model, 212, 32),
        (&info.camera_part_number, 244, 16),
        (&info.camera_serial_number, 260, 16),
        (&info.camera_software, 276, 16),
        (&info.lens_model, 368, 32),
        (&info.lens_part_number, 400, 16),
        (&info.lens_serial_number, 416, 16),
        (&info.filter_model, 492, 16),
        (&info.filter_part_number, 508, 32),
        (&info.filter_serial_number, 540, 32),
    ];
    for (s, at, len) in strings {
        if let Some(s) = s {
            let b = s.as_bytes();
            // Keep a terminating NUL.
            let n = b.len().min(len - 1);
            r[at..at + n].copy_from_slice(&b[..n]);
        }
    }
    let floats = [
        (info.field_of_view, 436, 0.0),
        (info.camera_temperature_range_max, 144, ZERO_CELSIUS),
        (info.camera_temperature_range_min, 148, ZERO_CELSIUS),
        (info.focus_distance, 1116, 0.0),
    ];
    for (v, at, add) in floats {
        if let Some(v) = v {
            put_f32(&mut r, at, v + add, o);
        }
    }
    let shorts = [
        (info.raw_value_range_min, 784),
        (info.raw_value_range_max, 786),
        (info.raw_value_median, 824),
        (info.raw_value_range, 828),
        (info.focus_step_count, 912),
        (info.frame_rate, 1124),
    ];
    for (v, at) in shorts {
        if let Some(v) = v {
            put_u16(&mut r, at, v, o);
        }
    }
    if let Some(d) = &info.date_time_original {
        let secs = u32::try_from(d.unix_seconds)
            .map_err(|_| CoreError::param("date_time_original", "before 1970 or after 2106"))?;
        put_u32(&mut r, 900, secs, o);
        put_u32(&mut r, 904, u32::from(d.milliseconds), o);
        put_u16(&mut r, 908, (-d.utc_offset_minutes) as i16 as u16, o);
    }
    Ok(r)
}

impl CameraInfo {
    /// A camera-info record holding only `calibration` and the frame size (for writers of
    /// synthetic files).
    ///
    /// ```
    /// use photonlab_core::io::flir_meta::CameraInfo;
    /// use photonlab_core::radiometry::Calibration;
    /// let info = CameraInfo::from_calibration(Calibration::example_t420(), 64, 48);
    /// assert_eq!((info.width, info.height), (64, 48));
    /// ```
    pub fn from_calibration(calibration: Calibration, width: usize, height: usize) -> Self {
        CameraInfo {
            calibration: Some(calibration),
            width,
            height,
            camera_model: None,
            camera_part_number: None,
            camera_serial_number: None,
            camera_software: None,
            lens_model: None,
            lens_part_number: None,
            lens_serial_number: None,
            filter_model: None,
            filter_part_number: None,
            filter_serial_number: None,
            field_of_view: None,
            camera_temperature_range_max: None,
            camera_temperature_range_min: None,
            raw_value_range_min: None,
            raw_value_range_max: None,
            raw_value_median: None,
            raw_value_range: None,
            date_time_original: None,
            focus_step_count: None,
            focus_distance: None,
            frame_rate: None,
        }
    }
}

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
}

/// Raw thermal counts decoded from a type-1 record.
#[derive(Clone, Debug)]
pub struct RawThermal {
    /// One plane of counts (u16 values as `f32`).
    pub counts: Image,
    /// How they were stored.
    pub encoding: RawEncoding,
}

fn check_limits(path: &Path, w: usize, h: usize, limits: DecodeLimits, what: &str) -> Result<()> {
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

fn median_u16(v: &[u16]) -> u16 {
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
/// use photonlab_core::io::flir_meta::{decode_raw_record, encode_raw_record, RawEncoding};
/// use photonlab_core::io::DecodeLimits;
/// use photonlab_core::Image;
/// let counts = Image::from_u16(3, 2, 1, &[1, 2, 3, 40000, 5, 6])?;
/// for enc in [RawEncoding::U16Le, RawEncoding::U16Be, RawEncoding::PngSwapped] {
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
fn decode_png16(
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

fn image_record_header(w: usize, h: usize, o: Order) -> Result<Vec<u8>> {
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
/// PNG-native order.
///
/// ```
/// use photonlab_core::io::flir_meta::{encode_raw_record, RawEncoding};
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
    }
    Ok(r)
}

/// Encodes an embedded-image record (FFF type 14) around an already encoded image (`JPEG`
/// or PNG bytes) of `width`x`height`.
///
/// ```
/// let rec = photonlab_core::io::flir_meta::encode_embedded_image_record(4, 3, &[0xFF, 0xD8])?;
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
/// use photonlab_core::io::flir_meta::{decode_embedded_image_record, encode_embedded_image_record};
/// use photonlab_core::io::DecodeLimits;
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
    super::rjpeg::decode_with_image_crate(path, body, format, limits).map(|l| Some(l.image))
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

/// Writes an FFF file: the 64-byte header, a directory of `records.len()` entries at offset
/// 64, then each record's data in order. Offsets and lengths are checked to fit u32.
///
/// ```
/// use photonlab_core::io::flir_meta::{build_fff, parse_fff_directory, FffRecordData};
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

/// The FFF subtype that announces `encoding` (ExifTool/flirpy: 1 big-endian, 2 little-endian,
/// 3 PNG).
///
/// ```
/// use photonlab_core::io::flir_meta::{raw_subtype, RawEncoding};
/// assert_eq!(raw_subtype(RawEncoding::U16Le), 2);
/// ```
pub fn raw_subtype(encoding: RawEncoding) -> u16 {
    match encoding {
        RawEncoding::U16Be => 1,
        RawEncoding::U16Le => 2,
        RawEncoding::PngSwapped | RawEncoding::Png => 3,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t420() -> Vec<u8> {
        std::fs::read(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/infrared/flir_t420.fff"),
        )
        .unwrap()
    }

    #[test]
    fn t420_camera_info_matches_exiftool() {
        // Expected values: ExifTool 12.57 (`exiftool -n`) on the same file, and the
        // example calibration of the radiometry module.
        let b = t420();
        let p = Path::new("t420.fff");
        let dir = parse_fff_directory(p, &b).unwrap();
        assert_eq!((dir.version, dir.big_endian), (100, false));
        let rec = dir.find(RECORD_CAMERA_INFO).unwrap();
        assert_eq!((rec.offset, rec.length), (320, 2428));
        let info = parse_camera_info(p, dir.data(&b, rec)).unwrap();
        let c = info.calibration.clone().unwrap();
        assert_eq!(c, Calibration::example_t420());
        assert_eq!(c.planck_r1, 16125.7880859375);
        assert_eq!(c.planck_b, 1420.09997558594_f64 as f32 as f64);
        assert_eq!(c.planck_r2, 0.010903412476182_f64 as f32 as f64);
        assert!((c.reflected_temperature - 21.9999938964844).abs() < 1e-9);
        assert!((c.atmospheric_temperature - 18.9999938964844).abs() < 1e-9);
        assert!((c.ir_window_temperature - 19.9999938964844).abs() < 1e-9);
        assert_eq!(c.relative_humidity, 0.5);
        assert_eq!(c.atmospheric_trans_x, 1.89999997615814_f64 as f32 as f64);
        assert_eq!((info.width, info.height), (320, 240));
        assert_eq!(info.camera_model.as_deref(), Some("FLIR T420 (with SC"));
        assert_eq!(info.camera_part_number.as_deref(), Some("62103-1205"));
        assert_eq!(info.camera_serial_number.as_deref(), Some("62109905"));
        assert_eq!(info.camera_software.as_deref(), Some("27.0.0"));
        assert_eq!(info.lens_model.as_deref(), Some("FOL10"));
        assert_eq!(info.lens_part_number.as_deref(), Some("1196725"));
        assert_eq!(info.lens_serial_number.as_deref(), Some("35308821"));
        assert_eq!(info.filter_model, None);
        assert!((info.field_of_view.unwrap() - 44.9868049621582).abs() < 1e-9);
        assert!((info.camera_temperature_range_max.unwrap() - 119.999993896484).abs() < 1e-9);
        assert!((info.camera_temperature_range_min.unwrap() + 20.0000061035156).abs() < 1e-9);
        assert_eq!(
            (info.raw_value_range_min, info.raw_value_range_max),
            (Some(7481), Some(59029))
        );
        assert_eq!(
            (info.raw_value_median, info.raw_value_range),
            (Some(18044), Some(784))
        );
        assert_eq!(
            info.date_time_original.unwrap().iso8601,
            "2024-08-23T14:29:24.092+00:00"
        );
        assert_eq!(info.focus_step_count, Some(38351));
        assert!((info.focus_distance.unwrap() - 0.368000000715256).abs() < 1e-9);
        assert_eq!(info.frame_rate, Some(30));
    }

    #[test]
    fn camera_info_round_trips_in_both_orders() {
        let b = t420();
        let p = Path::new("t420.fff");
        let dir = parse_fff_directory(p, &b).unwrap();
        let mut info =
            parse_camera_info(p, dir.data(&b, dir.find(RECORD_CAMERA_INFO).unwrap())).unwrap();
        info.date_time_original = Some(FlirDateTime::from_fields(1_700_000_000, 5, -120));
        for big in [false, true] {
            let rec = encode_camera_info(&info, big).unwrap();
            let back = parse_camera_info(p, &rec).unwrap();
            assert_eq!(back, info, "big-endian: {big}");
        }
    }

    #[test]
    fn short_camera_info_has_no_calibration_and_percent_humidity_is_a_fraction() {
        let mut info = CameraInfo::from_calibration(Calibration::example_t420(), 8, 8);
        info.calibration.as_mut().unwrap().relative_humidity = 45.0;
        let rec = encode_camera_info(&info, false).unwrap();
        let back = parse_camera_info(Path::new("x"), &rec).unwrap();
        assert_eq!(back.calibration.unwrap().relative_humidity, 0.45);
        let short =
            parse_camera_info(Path::new("x"), &rec[..CAMERA_INFO_CALIBRATION_LEN - 1]).unwrap();
        assert!(short.calibration.is_none());
        assert!(parse_camera_info(Path::new("x"), &[7, 7, 7]).is_err());
    }

    #[test]
    fn dates_follow_the_calendar() {
        assert_eq!(civil_from_days(0), (1970, 1, 1));
        assert_eq!(civil_from_days(11_016), (2000, 2, 29));
        assert_eq!(civil_from_days(-1), (1969, 12, 31));
        assert_eq!(civil_from_days(19_958), (2024, 8, 23));
        let d = FlirDateTime::from_fields(86_399, 999, 300);
        assert_eq!(d.iso8601, "1970-01-01T18:59:59.999-05:00");
    }

    #[test]
    fn directory_refuses_records_outside_the_file() {
        let f = build_fff(
            "t",
            false,
            &[FffRecordData {
                record_type: 1,
                subtype: 2,
                version: 100,
                data: vec![0; 40],
            }],
        )
        .unwrap();
        let p = Path::new("x.fff");
        assert!(parse_fff_directory(p, &f).is_ok());
        assert!(parse_fff_directory(p, &f[..f.len() - 1]).is_err());
        let mut forged = f.clone();
        forged[64 + 16..64 + 20].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(parse_fff_directory(p, &forged).is_err());
        let mut forged = f.clone();
        forged[28..32].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(parse_fff_directory(p, &forged).is_err());
        let mut forged = f;
        forged[20..24].copy_from_slice(&7u32.to_le_bytes());
        assert!(parse_fff_directory(p, &forged).is_err());
    }

    #[test]
    fn png_byte_order_follows_the_median_hint() {
        let counts = Image::from_u16(4, 4, 1, &[18000; 16]).unwrap();
        let p = Path::new("x");
        let l = DecodeLimits::default();
        for enc in [RawEncoding::PngSwapped, RawEncoding::Png] {
            let rec = encode_raw_record(&counts, enc).unwrap();
            let back = decode_raw_record(p, &rec, Some(18044), l).unwrap();
            assert_eq!((back.counts.clone(), back.encoding), (counts.clone(), enc));
        }
        // Without a hint, the FLIR convention (swapped) is assumed.
        let rec = encode_raw_record(&counts, RawEncoding::Png).unwrap();
        let back = decode_raw_record(p, &rec, None, l).unwrap();
        assert_eq!(back.encoding, RawEncoding::PngSwapped);
        assert_eq!(back.counts.get(0, 0, 0), f32::from(18000u16.swap_bytes()));
    }

    #[test]
    fn raw_record_refuses_forged_sizes() {
        let counts = Image::from_u16(4, 3, 1, &[7; 12]).unwrap();
        let mut rec = encode_raw_record(&counts, RawEncoding::U16Le).unwrap();
        let p = Path::new("x");
        let l = DecodeLimits::default();
        assert!(decode_raw_record(p, &rec[..rec.len() - 1], None, l).is_err());
        rec[2..4].copy_from_slice(&60000u16.to_le_bytes());
        assert!(decode_raw_record(p, &rec, None, l).is_err());
        let tight = DecodeLimits {
            max_dimension: 2,
            max_bytes: 1 << 20,
        };
        let rec = encode_raw_record(&counts, RawEncoding::U16Le).unwrap();
        assert!(matches!(
            decode_raw_record(p, &rec, None, tight),
            Err(CoreError::Limits(_))
        ));
    }
}

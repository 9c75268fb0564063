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
//!   PNG (`\x89PNG`), or in `.csq` frames (subtype 4) one JPEG-LS stream (`FF D8 FF F7`), or
//!   for the embedded image usually a JPEG.
//! - camera-info record: byte offsets from the ExifTool "FLIR CameraInfo Tags" table (its
//!   Index1 column), value types read off the bundled T420 record and checked against
//!   ExifTool 12.57's output for that file; see [`CameraInfo`].
//!
//! Layout: `bytes.rs` (byte-order helpers), `directory.rs` (header, record directory, the FFF
//! writer), `camera_info.rs` (the camera-info record and its calibration), `records.rs` (the
//! raw thermal and embedded-image records), `jpegls.rs` (the JPEG-LS stream, checked before
//! decoding); tests in `tests.rs`.

use super::DecodeLimits;
use crate::radiometry::{Calibration, ZERO_CELSIUS};
use photonlab_core::error::{CoreError, Result};
use photonlab_core::image::{check_size, Image};
use serde::{Deserialize, Serialize};
use std::path::Path;

mod bytes;
mod camera_info;
mod directory;
mod jpegls;
mod records;

#[allow(unused_imports)]
use bytes::*;
#[allow(unused_imports)]
use camera_info::*;
pub use camera_info::{encode_camera_info, parse_camera_info, CameraInfo, FlirDateTime};
#[allow(unused_imports)]
use directory::*;
pub(crate) use directory::{announced_record, has_fff_magic};
pub use directory::{
    build_fff, encode_fff_frame, parse_fff_directory, FffDirectory, FffRecord, FffRecordData,
};
pub(crate) use jpegls::check_raw_head;
#[allow(unused_imports)]
use records::*;
pub use records::{
    decode_embedded_image_record, decode_raw_record, encode_embedded_image_record,
    encode_raw_record, raw_subtype, RawEncoding, RawThermal,
};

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

#[cfg(test)]
mod tests;

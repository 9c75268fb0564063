//! MegaWave "IM" images (`.img`): 8-bit grey, as in MegaWave's public data.
//!
//! Layout: 2 bytes `IM`, u16 LE comment length, u16 LE width, u16 LE height; the comment
//! starts at byte 64 and the pixels (u8, row by row) at byte 64 + comment length, to the end
//! of the file.
//!
//! The format has no checksum, so the header is checked against the file size: the file must
//! hold exactly `64 + comment + width·height` bytes. A comment length off by one would
//! otherwise shift every row by a pixel and read the image misaligned, silently.

use super::{DecodeLimits, Loaded};
use photonlab_core::error::{CoreError, Result};
use photonlab_core::image::{check_size, Image, SampleFormat};
use std::path::Path;

const HEADER_LEN: usize = 64;

/// The header of a MegaWave IM file: its size and the free-text comment MegaWave modules
/// append their history to (e.g. `[extract_img Vers. 1.2] ...`).
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct MegaWaveHeader {
    /// Image width in pixels.
    pub width: usize,
    /// Image height in pixels.
    pub height: usize,
    /// The comment, decoded as Latin-1 (MegaWave wrote 8-bit text), trailing NULs and spaces
    /// removed.
    pub comment: String,
}

/// The header of a MegaWave IM file held in memory, checked like [`decode_megawave`] checks
/// it (magic, non-zero size, file length); `path` only names errors.
///
/// ```
/// use photonlab_io::megawave::megawave_header;
/// use std::path::Path;
/// let mut file = b"IM\x05\x00\x02\x00\x01\x00".to_vec();
/// file.resize(64, 0);
/// file.extend_from_slice(b"hello");
/// file.extend_from_slice(&[7, 9]);
/// let h = megawave_header(Path::new("x.img"), &file).unwrap();
/// assert_eq!((h.width, h.height, h.comment.as_str()), (2, 1, "hello"));
/// ```
pub fn megawave_header(path: &Path, bytes: &[u8]) -> Result<MegaWaveHeader> {
    let l = decode_megawave(path, bytes, DecodeLimits::default())?;
    let comment_len = usize::from(u16::from_le_bytes([bytes[2], bytes[3]]));
    let raw = &bytes[HEADER_LEN..HEADER_LEN + comment_len];
    // Latin-1 maps each byte to the code point of the same value.
    let comment: String = raw.iter().map(|&b| char::from(b)).collect();
    Ok(MegaWaveHeader {
        width: l.image.width(),
        height: l.image.height(),
        comment: comment.trim_end_matches(['\0', ' ']).to_string(),
    })
}

/// Decodes a MegaWave IM file held in memory; `path` only names errors.
///
/// ```
/// use photonlab_io::{decode_megawave, DecodeLimits};
/// let path = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/megawave_infrared.img"));
/// let l = decode_megawave(path, &std::fs::read(path).unwrap(), DecodeLimits::default())?;
/// assert_eq!(l.image.channels(), 1);
/// assert!(decode_megawave(path, b"not a MegaWave file", DecodeLimits::default()).is_err());
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn decode_megawave(path: &Path, bytes: &[u8], limits: DecodeLimits) -> Result<Loaded> {
    let bad =
        |why: String| CoreError::decoding(path, format!("not a readable MegaWave IM image: {why}"));
    if bytes.len() < 8 || &bytes[0..2] != b"IM" {
        return Err(bad("missing the IM magic".into()));
    }
    let field = |at: usize| usize::from(u16::from_le_bytes([bytes[at], bytes[at + 1]]));
    let (comment, width, height) = (field(2), field(4), field(6));
    if width == 0 || height == 0 {
        return Err(bad(format!("header announces a {width}x{height} image")));
    }
    if width > limits.max_dimension as usize
        || height > limits.max_dimension as usize
        || (width * height) as u64 * 4 > limits.max_bytes
    {
        return Err(CoreError::Limits(format!(
            "{}: a {width}x{height} image exceeds the decoding limits",
            path.display()
        )));
    }
    check_size(width, height)?;
    let start = HEADER_LEN + comment;
    let end = start + width * height;
    if bytes.len() != end {
        let what = if bytes.len() < end {
            "truncated, or a wrong size or comment length in the header"
        } else {
            "a wrong size or comment length in the header, or data appended"
        };
        return Err(bad(format!(
            "the header announces {width}x{height} pixels after a {comment}-byte comment, \
             {end} bytes in all, but the file has {} ({what})",
            bytes.len()
        )));
    }
    Ok(Loaded {
        image: Image::from_u8(width, height, 1, &bytes[start..end])?,
        format: SampleFormat::U8,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn reads_the_bundled_image_like_its_png() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/infrared");
        let p = dir.join("megawave_infrared.img");
        let l = decode_megawave(&p, &std::fs::read(&p).unwrap(), DecodeLimits::default()).unwrap();
        assert_eq!((l.image.width(), l.image.height()), (358, 288));
        let png = crate::read_image(&dir.join("megawave_infrared.png")).unwrap();
        assert_eq!(png.image.to_grey(), l.image);
    }

    #[test]
    fn the_bundled_header_carries_its_history() {
        let p = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../assets/infrared/megawave_infrared.img");
        let h = megawave_header(&p, &std::fs::read(&p).unwrap()).unwrap();
        assert_eq!((h.width, h.height), (358, 288));
        assert_eq!(
            h.comment,
            "[extract_img Vers. 1.2] Extrait de l'image \"Saved by Xv\""
        );
        let mut cut = std::fs::read(&p).unwrap();
        cut.pop();
        assert!(megawave_header(&p, &cut).is_err());
    }

    #[test]
    fn refuses_truncated_files() {
        let mut b = vec![0u8; 64];
        b[0..2].copy_from_slice(b"IM");
        b[4..6].copy_from_slice(&3u16.to_le_bytes());
        b[6..8].copy_from_slice(&2u16.to_le_bytes());
        b.extend([1, 2, 3, 4, 5]);
        assert!(decode_megawave(Path::new("x.img"), &b, DecodeLimits::default()).is_err());
        b.push(6);
        let l = decode_megawave(Path::new("x.img"), &b, DecodeLimits::default()).unwrap();
        assert_eq!(l.image.plane(0), &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        // One byte too many is refused as well: it would shift the rows.
        b.push(7);
        let e = decode_megawave(Path::new("x.img"), &b, DecodeLimits::default()).unwrap_err();
        assert!(
            e.to_string()
                .contains("70 bytes in all, but the file has 71"),
            "{e}"
        );
    }

    #[test]
    fn a_comment_length_off_by_one_is_refused_not_read_misaligned() {
        let p = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../assets/infrared/megawave_infrared.img");
        let good = std::fs::read(&p).unwrap();
        let comment = u16::from_le_bytes([good[2], good[3]]);
        for forged in [comment - 1, comment + 1] {
            let mut b = good.clone();
            b[2..4].copy_from_slice(&forged.to_le_bytes());
            let e = decode_megawave(&p, &b, DecodeLimits::default()).unwrap_err();
            assert!(matches!(e, CoreError::Decoding { .. }), "{e}");
            let msg = e.to_string();
            assert!(
                msg.contains("megawave_infrared.img") && msg.contains("103225"),
                "{msg}"
            );
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]
        // Fuzz target: arbitrary bytes never panic nor allocate beyond the file.
        #[test]
        fn megawave_reader_never_panics(mut bytes in proptest::collection::vec(any::<u8>(), 0..400), magic in any::<bool>()) {
            if magic && bytes.len() >= 2 { bytes[0] = b'I'; bytes[1] = b'M'; }
            let _ = decode_megawave(Path::new("f.img"), &bytes, DecodeLimits::default());
        }
    }
}

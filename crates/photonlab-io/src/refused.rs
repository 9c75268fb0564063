//! Radiometric formats photonlab recognises but does not read — DJI R-JPEGs, Teledyne FLIR
//! `.ats` recordings, MP4 video (FLIR's radiometric MP4 among them) — named in the refusal,
//! never guessed at (signatures: docs/formats.md).

use photonlab_core::error::CoreError;
use std::path::Path;

/// The refusal for a file of a radiometric format photonlab does not read, from its extension
/// and its first bytes (`head`, any length); `None` for every other file.
///
/// ```
/// use photonlab_io::refused_format;
/// let e = refused_format("run.ats".as_ref(), b"").unwrap();
/// assert!(e.to_string().contains(".ats"));
/// let mp4 = b"\0\0\0\x18ftypmp42\0\0\0\0";
/// assert!(refused_format("clip.bin".as_ref(), mp4).unwrap().to_string().contains("MP4"));
/// assert!(refused_format("a.png".as_ref(), b"\x89PNG").is_none());
/// ```
pub fn refused_format(path: &Path, head: &[u8]) -> Option<CoreError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    let say = |what: &str, remedy: &str| {
        Some(CoreError::Unsupported(format!(
            "{}: {what} is not supported; {remedy}",
            path.display()
        )))
    };
    if ext == "ats" {
        return say(
            "a Teledyne FLIR .ats recording",
            "export it from FLIR Research Studio or ResearchIR as .seq or .csq",
        );
    }
    // ISO base media files (MP4, MOV) open with a box whose type is `ftyp`.
    if matches!(ext.as_str(), "mp4" | "mov" | "m4v") || head.get(4..8) == Some(b"ftyp") {
        return say(
            "an MP4 video (FLIR radiometric MP4 included)",
            "export the recording as .seq or .csq, or its frames as a multi-page TIFF",
        );
    }
    if is_dji_rjpeg(head) {
        return say(
            "a DJI radiometric JPEG (thermal data in APP3/APP4 segments, not FLIR's APP1)",
            "convert it with DJI's Thermal SDK to a raw or TIFF file of temperatures",
        );
    }
    None
}

/// A JPEG whose APP3 or APP4 segments carry data, with "DJI" in an APP1, APP3 or APP4
/// segment: the layout of DJI's radiometric JPEGs. A DJI visible photo has no APP3/APP4.
pub(crate) fn is_dji_rjpeg(bytes: &[u8]) -> bool {
    if !bytes.starts_with(&[0xFF, 0xD8]) {
        return false;
    }
    let (mut pos, mut app34, mut dji) = (2usize, false, false);
    while let (Some(&0xFF), Some(&marker)) = (bytes.get(pos), bytes.get(pos + 1)) {
        if marker == 0xDA || marker == 0xD9 {
            break;
        }
        let Some(len) = bytes
            .get(pos + 2..pos + 4)
            .map(|s| usize::from(u16::from_be_bytes([s[0], s[1]])))
        else {
            break;
        };
        let end = (pos + 2 + len).min(bytes.len());
        let payload = bytes.get(pos + 4..end).unwrap_or_default();
        if matches!(marker, 0xE3 | 0xE4) {
            app34 = true;
        }
        if matches!(marker, 0xE1 | 0xE3 | 0xE4) && payload.windows(3).any(|w| w == b"DJI") {
            dji = true;
        }
        if len < 2 {
            break;
        }
        pos += 2 + len;
    }
    app34 && dji
}

#[cfg(test)]
mod tests {
    use super::*;

    fn segment(marker: u8, payload: &[u8]) -> Vec<u8> {
        let mut s = vec![0xFF, marker];
        s.extend(((payload.len() + 2) as u16).to_be_bytes());
        s.extend_from_slice(payload);
        s
    }

    fn jpeg(segments: &[Vec<u8>]) -> Vec<u8> {
        let mut b = vec![0xFF, 0xD8];
        segments.iter().for_each(|s| b.extend(s));
        b.extend([0xFF, 0xDA, 0, 2, 0xFF, 0xD9]);
        b
    }

    #[test]
    fn a_dji_radiometric_jpeg_is_named_and_a_dji_photo_is_not() {
        let exif = segment(0xE1, b"Exif\0\0MM\0*....DJI\0FC6520");
        let rjpeg = jpeg(&[
            exif.clone(),
            segment(0xE3, &[7; 40]),
            segment(0xE4, b"DJI params"),
        ]);
        let e = refused_format("DJI_0001_R.JPG".as_ref(), &rjpeg)
            .unwrap()
            .to_string();
        assert!(
            e.contains("DJI radiometric JPEG") && e.contains("not supported"),
            "{e}"
        );
        assert!(refused_format("DJI_0001.JPG".as_ref(), &jpeg(&[exif])).is_none());
        // APP3 data without any DJI mark is not called DJI.
        assert!(!is_dji_rjpeg(&jpeg(&[segment(0xE3, &[7; 40])])));
    }

    #[test]
    fn video_containers_are_named_by_content_or_extension() {
        let mp4 = b"\0\0\0\x20ftypisom\0\0\x02\0".to_vec();
        for name in ["rec.mp4", "rec.MOV", "rec.dat"] {
            let e = refused_format(name.as_ref(), &mp4).unwrap().to_string();
            assert!(e.contains("MP4"), "{name}: {e}");
        }
        assert!(refused_format("rec.mp4".as_ref(), b"").is_some());
    }

    #[test]
    fn truncated_or_odd_jpegs_do_not_panic() {
        for b in [
            &b"\xFF\xD8"[..],
            b"\xFF\xD8\xFF",
            b"\xFF\xD8\xFF\xE3\x00",
            b"\xFF\xD8\xFF\xE3\x00\x00",
        ] {
            assert!(!is_dji_rjpeg(b));
        }
    }
}

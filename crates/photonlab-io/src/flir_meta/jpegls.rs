//! The JPEG-LS stream of a `.csq` raw thermal record (ITU-T T.87 / ISO 14495-1), its marker
//! segments checked against the record's own header before the `pure_jpegls` decoder runs.
//!
//! The decoder trusts the frame and preset fields it is given, so every one is checked here
//! first: SOF55 size equal to the raw header's, precision 2..16, one component; LSE presets
//! in the ranges of T.87 C.2.4.1.1; a lossless single-component scan (SOS).

use super::*;

const SOI: u8 = 0xD8;
const EOI: u8 = 0xD9;
const SOS: u8 = 0xDA;
const DRI: u8 = 0xDD;
const SOF55: u8 = 0xF7;
const LSE: u8 = 0xF8;

/// What the marker segments of a JPEG-LS stream announce.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct JlsHeader {
    pub width: usize,
    pub height: usize,
    pub precision: u8,
}

/// True when `body` opens like a JPEG stream (SOI), which a JPEG-LS record does.
pub(crate) fn starts_like_jpeg(body: &[u8]) -> bool {
    body.len() >= 2 && body[0] == 0xFF && body[1] == SOI
}

/// Default thresholds of T.87 C.2.4.1.1.1 for a lossless scan (NEAR = 0), each clamped to
/// the range the next must respect.
fn default_threshold(maxval: i32, basic: i32, floor: i32, lower: i32) -> i32 {
    let t = if maxval >= 128 {
        let factor = (maxval.min(4095) + 128) / 256;
        factor * (basic - floor) + floor
    } else {
        let factor = 256 / (maxval + 1);
        (basic / factor).max(floor)
    };
    if (lower..=maxval).contains(&t) {
        t
    } else {
        lower
    }
}

/// Checks LSE id 1 presets (MAXVAL, T1, T2, T3, RESET; 0 means "default") against the frame's
/// precision: out-of-range presets make the decoder's context arithmetic overflow.
fn check_presets(p: [u16; 5], precision: u8) -> std::result::Result<(), String> {
    let top = (1i32 << precision) - 1;
    let [maxval, t1, t2, t3, reset] = p.map(i32::from);
    if maxval != 0 && !(1..=top).contains(&maxval) {
        return Err(format!(
            "LSE preset MAXVAL {maxval} outside 1..{top} for {precision}-bit samples"
        ));
    }
    let maxval = if maxval == 0 { top } else { maxval };
    let mut lower = 1;
    for (name, given, basic, floor) in [("T1", t1, 3, 2), ("T2", t2, 7, 3), ("T3", t3, 21, 4)] {
        let t = if given == 0 {
            default_threshold(maxval, basic, floor, lower)
        } else {
            given
        };
        if !(lower..=maxval).contains(&t) {
            return Err(format!(
                "LSE preset {name} = {t} outside {lower}..{maxval} (T.87 requires \
                 1 <= T1 <= T2 <= T3 <= MAXVAL)"
            ));
        }
        lower = t;
    }
    if reset != 0 && !(3..=maxval.max(255)).contains(&reset) {
        return Err(format!(
            "LSE preset RESET {reset} outside 3..{}",
            maxval.max(255)
        ));
    }
    Ok(())
}

/// Walks the marker segments up to the scan and checks them; the error says which field
/// is wrong. `expect` is the raw header's (width, height).
pub(crate) fn parse_header(
    body: &[u8],
    expect: (usize, usize),
) -> std::result::Result<JlsHeader, String> {
    parse_header_prefix(body, expect, true).map(|h| {
        h.unwrap_or(JlsHeader {
            width: expect.0,
            height: expect.1,
            precision: 16,
        })
    })
}

/// [`parse_header`] of the first bytes of a stream (`complete` false): `None` when they end
/// before the scan header, so nothing can be said yet.
pub(crate) fn parse_header_prefix(
    body: &[u8],
    expect: (usize, usize),
    complete: bool,
) -> std::result::Result<Option<JlsHeader>, String> {
    if !starts_like_jpeg(body) {
        return Err("the JPEG-LS stream does not start with SOI (FF D8)".into());
    }
    let mut at = 2;
    let mut frame: Option<JlsHeader> = None;
    let mut presets: Option<[u16; 5]> = None;
    loop {
        // Markers may be preceded by fill bytes 0xFF (T.81 B.1.1.2).
        while body.get(at) == Some(&0xFF) && body.get(at + 1) == Some(&0xFF) {
            at += 1;
        }
        if !complete && at + 4 > body.len() {
            return Ok(None);
        }
        let (Some(&0xFF), Some(&marker)) = (body.get(at), body.get(at + 1)) else {
            return Err(format!(
                "the JPEG-LS stream ends or breaks at byte {at} before its scan (SOS)"
            ));
        };
        let len_at = at + 2;
        let seg_len = match body.get(len_at..len_at + 2) {
            Some(b) => usize::from(u16::from_be_bytes([b[0], b[1]])),
            None => return Err(format!("JPEG-LS marker FF {marker:02X} cut short")),
        };
        if !complete && seg_len >= 2 && len_at + seg_len > body.len() {
            return Ok(None);
        }
        if seg_len < 2 || len_at + seg_len > body.len() {
            return Err(format!(
                "JPEG-LS segment FF {marker:02X} announces {seg_len} bytes, the stream holds {}",
                body.len().saturating_sub(len_at)
            ));
        }
        let seg = &body[len_at + 2..len_at + seg_len];
        let be16 = |i: usize| u16::from_be_bytes([seg[i], seg[i + 1]]);
        match marker {
            SOF55 => {
                if frame.is_some() {
                    return Err("two JPEG-LS frame headers (SOF55)".into());
                }
                if seg.len() < 9 {
                    return Err(format!(
                        "JPEG-LS frame header (SOF55) of {} bytes",
                        seg.len()
                    ));
                }
                let precision = seg[0];
                let (height, width, components) =
                    (usize::from(be16(1)), usize::from(be16(3)), seg[5]);
                if !(2..=16).contains(&precision) {
                    return Err(format!(
                        "JPEG-LS sample precision {precision} outside 2..16"
                    ));
                }
                if components != 1 {
                    return Err(format!(
                        "JPEG-LS frame of {components} components; a thermal frame has one"
                    ));
                }
                if (width, height) != expect {
                    return Err(format!(
                        "JPEG-LS frame header says {width}x{height}, the raw record header {}x{}",
                        expect.0, expect.1
                    ));
                }
                frame = Some(JlsHeader {
                    width,
                    height,
                    precision,
                });
            }
            LSE => {
                let id = seg.first().copied().unwrap_or(0);
                match id {
                    1 if seg.len() >= 11 => {
                        presets = Some([be16(1), be16(3), be16(5), be16(7), be16(9)]);
                    }
                    1 => {
                        return Err(format!(
                            "JPEG-LS preset segment (LSE) of {} bytes",
                            seg.len()
                        ))
                    }
                    2 | 3 => {
                        return Err("JPEG-LS mapping tables (LSE id 2/3) are not read".into());
                    }
                    4 => {
                        return Err("JPEG-LS oversize dimensions (LSE id 4) are not read".into());
                    }
                    other => return Err(format!("unknown JPEG-LS LSE id {other}")),
                }
            }
            DRI => return Err("JPEG-LS restart intervals (DRI) are not read".into()),
            SOS => {
                let Some(f) = frame else {
                    return Err("JPEG-LS scan (SOS) before the frame header (SOF55)".into());
                };
                if seg.len() < 6 || seg[0] != 1 {
                    return Err("JPEG-LS scan header must name exactly one component".into());
                }
                let (mapping, near, ilv, transform) = (seg[2], seg[3], seg[4], seg[5]);
                if mapping != 0 {
                    return Err("JPEG-LS scan uses a mapping table, which is not read".into());
                }
                if near != 0 {
                    return Err(format!(
                        "near-lossless JPEG-LS scan (NEAR = {near}); raw counts are read only \
                         from lossless streams"
                    ));
                }
                if ilv != 0 || transform != 0 {
                    return Err(format!(
                        "JPEG-LS scan with interleave {ilv} / point transform {transform}; \
                         only 0/0 is read"
                    ));
                }
                if let Some(p) = presets {
                    check_presets(p, f.precision)?;
                }
                return Ok(Some(f));
            }
            EOI => return Err("the JPEG-LS stream ends (EOI) before its scan".into()),
            0xC0..=0xCF if marker != 0xC4 && marker != 0xC8 && marker != 0xCC => {
                return Err(format!(
                    "a JPEG frame (FF {marker:02X}) where a JPEG-LS frame (FF F7) was expected"
                ));
            }
            // APPn, COM and other segments carry nothing the decoder needs.
            _ => {}
        }
        at = len_at + seg_len;
    }
}

/// Checks what the first bytes `head` of a raw thermal record (of `len` bytes, directory
/// subtype `subtype`) announce, without decoding: the checks [`decode`] and the raw-record
/// reader make before they allocate, for readers that list frames without decoding them.
pub(crate) fn check_raw_head(
    path: &Path,
    head: &[u8],
    len: usize,
    subtype: u16,
    limits: DecodeLimits,
) -> Result<()> {
    let bad = |why: String| CoreError::decoding(path, format!("FLIR raw thermal record: {why}"));
    if head.len() < IMAGE_RECORD_HEADER_LEN {
        return Err(bad(format!("{len} bytes, shorter than its 32-byte header")));
    }
    let body = &head[IMAGE_RECORD_HEADER_LEN..];
    let jpeg = starts_like_jpeg(body);
    if subtype == 4 && !jpeg {
        return Err(bad(
            "subtype 4 (JPEG-LS) but no JPEG-LS stream (no FF D8 after its 32-byte header)".into(),
        ));
    }
    if body.starts_with(PNG_MAGIC) {
        return Ok(());
    }
    let order = record_order(head);
    if !jpeg && order.is_none() {
        return Err(bad("neither a PNG nor a byte-order marker 2".into()));
    }
    let order = order.unwrap_or(Order::Little);
    let w = usize::from(u16_at(head, 2, order).unwrap_or(0));
    let h = usize::from(u16_at(head, 4, order).unwrap_or(0));
    check_limits(path, w, h, limits, "raw thermal image")?;
    if jpeg {
        parse_header_prefix(body, (w, h), head.len() >= len).map_err(bad)?;
    } else if len < IMAGE_RECORD_HEADER_LEN + w * h * 2 {
        return Err(bad(format!(
            "announces {w}x{h} (needs {} bytes) but is {len} bytes long",
            IMAGE_RECORD_HEADER_LEN + w * h * 2
        )));
    }
    Ok(())
}

/// Decodes the JPEG-LS stream `body` of a raw record whose header says `w`x`h`.
pub(crate) fn decode(
    path: &Path,
    body: &[u8],
    w: usize,
    h: usize,
    limits: DecodeLimits,
) -> Result<Vec<u16>> {
    check_limits(path, w, h, limits, "raw thermal image")?;
    let bad = |why: String| CoreError::decoding(path, format!("FLIR raw thermal record: {why}"));
    parse_header(body, (w, h)).map_err(bad)?;
    let (samples, dw, dh) = ::jpegls::decode(body, w as u32, h as u32)
        .map_err(|e| bad(format!("JPEG-LS stream: {e}")))?;
    if (dw as usize, dh as usize) != (w, h) || samples.len() != w * h {
        return Err(bad(format!(
            "JPEG-LS stream decoded to {dw}x{dh} ({} samples), expected {w}x{h}",
            samples.len()
        )));
    }
    Ok(samples)
}

/// Encodes 16-bit counts as one lossless JPEG-LS stream (16-bit precision, as FLIR writes).
pub(crate) fn encode(samples: &[u16], w: usize, h: usize) -> Result<Vec<u8>> {
    let mut options = ::jpegls::EncodeOptions::default();
    options.precision = Some(16);
    let mut out = Vec::new();
    ::jpegls::encode_with_options(samples, w as u32, h as u32, &options, &mut out)
        .map_err(|e| CoreError::param("counts", format!("JPEG-LS encoding failed: {e}")))?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stream(w: usize, h: usize) -> Vec<u8> {
        let s: Vec<u16> = (0..w * h).map(|i| (i * 977 % 65536) as u16).collect();
        encode(&s, w, h).unwrap()
    }

    /// Inserts an LSE id-1 segment after the frame header.
    fn with_presets(mut s: Vec<u8>, p: [u16; 5]) -> Vec<u8> {
        let sof_end = 2 + 2 + usize::from(u16::from_be_bytes([s[4], s[5]]));
        let mut lse = vec![0xFF, LSE, 0, 13, 1];
        p.iter().for_each(|v| lse.extend(v.to_be_bytes()));
        s.splice(sof_end..sof_end, lse);
        s
    }

    #[test]
    fn a_stream_round_trips_and_its_header_is_read() {
        let s = stream(7, 5);
        assert_eq!(
            parse_header(&s, (7, 5)),
            Ok(JlsHeader {
                width: 7,
                height: 5,
                precision: 16
            })
        );
        let back = decode(Path::new("x"), &s, 7, 5, DecodeLimits::default()).unwrap();
        assert_eq!(back[..3], [0, 977, 1954]);
    }

    #[test]
    fn a_frame_size_that_disagrees_with_the_raw_header_is_refused_before_decoding() {
        let e = parse_header(&stream(7, 5), (5, 7)).unwrap_err();
        assert!(e.contains("7x5") && e.contains("5x7"), "{e}");
    }

    #[test]
    fn presets_in_range_are_accepted_and_out_of_range_ones_refused() {
        let s = stream(4, 4);
        assert!(parse_header(&with_presets(s.clone(), [0; 5]), (4, 4)).is_ok());
        assert!(parse_header(&with_presets(s.clone(), [65535, 18, 67, 276, 64]), (4, 4)).is_ok());
        for (p, word) in [
            ([0, 30, 20, 0, 0], "T2"),
            ([0, 0, 0, 0, 2], "RESET"),
            ([0, 0, 0, 10, 0], "T3"),
            ([100, 0, 0, 200, 0], "T3"),
        ] {
            let e = parse_header(&with_presets(s.clone(), p), (4, 4)).unwrap_err();
            assert!(e.contains(word), "{p:?}: {e}");
        }
        let mut eight = s.clone();
        eight[6] = 8; // the frame's precision
        let e = parse_header(&with_presets(eight, [300, 0, 0, 0, 0]), (4, 4)).unwrap_err();
        assert!(e.contains("MAXVAL 300"), "{e}");
    }

    #[test]
    fn defaults_follow_the_standard_for_sixteen_bit_samples() {
        // T.87 C.2.4.1.1.1 with MAXVAL = 65535: FACTOR = 16, thresholds 18, 67, 276.
        assert_eq!(default_threshold(65535, 3, 2, 1), 18);
        assert_eq!(default_threshold(65535, 7, 3, 18), 67);
        assert_eq!(default_threshold(65535, 21, 4, 67), 276);
        // 8-bit: the familiar 3, 7, 21.
        assert_eq!(default_threshold(255, 3, 2, 1), 3);
        assert_eq!(default_threshold(255, 21, 4, 7), 21);
    }

    #[test]
    fn mapping_tables_restart_intervals_and_jpeg_frames_are_named() {
        let s = stream(4, 4);
        let mut mapping = s.clone();
        mapping.splice(2..2, [0xFF, LSE, 0, 5, 2, 0, 0]);
        assert!(parse_header(&mapping, (4, 4))
            .unwrap_err()
            .contains("mapping"));
        let mut dri = s.clone();
        dri.splice(2..2, [0xFF, DRI, 0, 4, 0, 8]);
        assert!(parse_header(&dri, (4, 4)).unwrap_err().contains("DRI"));
        let mut jpeg = s.clone();
        jpeg[3] = 0xC0;
        assert!(parse_header(&jpeg, (4, 4))
            .unwrap_err()
            .contains("JPEG frame"));
    }

    #[test]
    fn a_truncated_scan_is_an_error_not_a_panic() {
        let s = stream(16, 16);
        for cut in [s.len() / 2, s.len() - 3, 20, 3] {
            assert!(decode(Path::new("x"), &s[..cut], 16, 16, DecodeLimits::default()).is_err());
        }
    }
}

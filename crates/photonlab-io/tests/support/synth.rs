//! Builders of small synthetic files in the formats photonlab reads, byte by byte from the
//! layouts documented in `photonlab_io` (not through photonlab's own writers, so a
//! reader bug cannot hide behind a matching writer bug).
//!
//! Shared by the hardening tests (`tests/hardening.rs`) and the fixture writers
//! `tools/src/bin/make_bad_corpus.rs` and `make_fuzz_seeds.rs`, which include it with `#[path]`.
#![allow(dead_code)]

/// A FLIR FFF frame: a 64-byte header (fields little- or big-endian), a directory of one
/// entry (type 1 raw thermal image, subtype 2 uncompressed), the raw record's 32-byte header
/// (little-endian: `[1]` width, `[2]` height, `[6]` width − 1) and the samples, u16 LE.
///
/// `samples.len()` need not be `w·h`: a forged file can announce another size.
pub fn fff(w: u16, h: u16, samples: &[u16], big: bool) -> Vec<u8> {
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
    b[4..14].copy_from_slice(b"photonlab\0");
    b[20..24].copy_from_slice(&put32(100));
    b[24..28].copy_from_slice(&put32(64));
    b[28..32].copy_from_slice(&put32(1));
    let raw_off = 64 + 32;
    let len = 32 + 2 * samples.len();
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
    r[12..14].copy_from_slice(&w.wrapping_sub(1).to_le_bytes());
    b.extend(r);
    for s in samples {
        b.extend(s.to_le_bytes());
    }
    b
}

/// The samples of frame `k` of a test sequence: a ramp offset by `1000 k`.
pub fn ramp_samples(w: u16, h: u16, k: u16) -> Vec<u16> {
    (0..u32::from(w) * u32::from(h))
        .map(|i| {
            (i as u16)
                .wrapping_mul(7)
                .wrapping_add(1000u16.wrapping_mul(k))
        })
        .collect()
}

/// Byte offset of the version field in an FFF header.
pub const FFF_VERSION_AT: usize = 20;
/// Byte offset of the raw record's data-offset field in the first directory entry.
pub const FFF_RAW_OFFSET_AT: usize = 64 + 12;
/// Byte offset of the raw record's length field in the first directory entry.
pub const FFF_RAW_LENGTH_AT: usize = 64 + 16;
/// Byte offset of the width in the raw record's header.
pub const FFF_WIDTH_AT: usize = 96 + 2;

/// A MegaWave IM file: `IM`, u16 LE comment length, width, height; the comment at byte 64,
/// the pixels after it.
pub fn megawave(w: u16, h: u16, comment: &[u8], pixels: &[u8]) -> Vec<u8> {
    let mut b = vec![0u8; 64];
    b[0..2].copy_from_slice(b"IM");
    b[2..4].copy_from_slice(&(comment.len() as u16).to_le_bytes());
    b[4..6].copy_from_slice(&w.to_le_bytes());
    b[6..8].copy_from_slice(&h.to_le_bytes());
    b.extend_from_slice(comment);
    b.extend_from_slice(pixels);
    b
}

/// Binary PGM (`P5`) with maxval 255 or 65535 (16-bit samples big-endian).
pub fn pgm(w: usize, h: usize, maxval: u32, samples: &[u16]) -> Vec<u8> {
    let mut b = format!("P5\n{w} {h}\n{maxval}\n").into_bytes();
    for &s in samples {
        if maxval > 255 {
            b.extend(s.to_be_bytes());
        } else {
            b.push(s as u8);
        }
    }
    b
}

fn crc32(bytes: &[u8]) -> u32 {
    // The CRC of PNG chunks (ISO 3309, reflected polynomial 0xEDB88320), bit by bit.
    let mut c = 0xFFFF_FFFFu32;
    for &b in bytes {
        c ^= u32::from(b);
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

fn png_chunk(out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]) {
    out.extend((data.len() as u32).to_be_bytes());
    let mut body = kind.to_vec();
    body.extend_from_slice(data);
    out.extend_from_slice(&body);
    out.extend(crc32(&body).to_be_bytes());
}

/// Adler-32, the checksum of zlib streams.
fn adler32(bytes: &[u8]) -> u32 {
    let (mut a, mut b) = (1u32, 0u32);
    for &x in bytes {
        a = (a + u32::from(x)) % 65521;
        b = (b + a) % 65521;
    }
    (b << 16) | a
}

/// A zlib stream of stored (uncompressed) deflate blocks.
fn zlib_stored(data: &[u8]) -> Vec<u8> {
    let mut z = vec![0x78, 0x01];
    let mut chunks = data.chunks(65535).peekable();
    if data.is_empty() {
        z.extend([1, 0, 0, 0xFF, 0xFF]);
    }
    while let Some(c) = chunks.next() {
        z.push(u8::from(chunks.peek().is_none()));
        let n = c.len() as u16;
        z.extend(n.to_le_bytes());
        z.extend((!n).to_le_bytes());
        z.extend_from_slice(c);
    }
    z.extend(adler32(data).to_be_bytes());
    z
}

/// A grey PNG of bit depth 8 or 16, written chunk by chunk (stored deflate blocks, filter 0).
/// `announce` overrides the IHDR width and height (a decompression bomb announces more
/// than the data holds).
pub fn png_grey(
    w: u32,
    h: u32,
    depth: u8,
    samples: &[u16],
    announce: Option<(u32, u32)>,
) -> Vec<u8> {
    let mut raw = Vec::new();
    for y in 0..h as usize {
        raw.push(0); // filter type None
        for x in 0..w as usize {
            let s = samples[y * w as usize + x];
            if depth == 16 {
                raw.extend(s.to_be_bytes());
            } else {
                raw.push(s as u8);
            }
        }
    }
    let (aw, ah) = announce.unwrap_or((w, h));
    let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut ihdr = Vec::new();
    ihdr.extend(aw.to_be_bytes());
    ihdr.extend(ah.to_be_bytes());
    ihdr.extend([depth, 0, 0, 0, 0]); // grey, deflate, filter 0, no interlace
    png_chunk(&mut out, b"IHDR", &ihdr);
    png_chunk(&mut out, b"IDAT", &zlib_stored(&raw));
    png_chunk(&mut out, b"IEND", &[]);
    out
}

/// One page of a little-endian baseline TIFF, uncompressed, one strip.
pub struct TiffPage {
    /// Announced width.
    pub width: u32,
    /// Announced height.
    pub height: u32,
    /// Bits per sample: 8, 16 or 32.
    pub bits: u16,
    /// SampleFormat tag: 1 unsigned integer, 3 IEEE float.
    pub sample_format: u16,
    /// The strip's bytes (little-endian samples).
    pub data: Vec<u8>,
}

/// A little-endian TIFF of one or more grey pages, written tag by tag.
pub fn tiff(pages: &[TiffPage]) -> Vec<u8> {
    let mut out = b"II*\0".to_vec();
    out.extend(8u32.to_le_bytes()); // first IFD, patched below if the data comes first
    let mut next_ptr_at = 4usize;
    for p in pages {
        // Strip data first, then the IFD pointing at it.
        let data_at = out.len() as u32;
        out.extend_from_slice(&p.data);
        if out.len() % 2 == 1 {
            out.push(0);
        }
        let ifd_at = out.len() as u32;
        out[next_ptr_at..next_ptr_at + 4].copy_from_slice(&ifd_at.to_le_bytes());
        // (tag, type, count, value): type 3 SHORT, 4 LONG.
        let entries: [(u16, u16, u32, u32); 9] = [
            (256, 4, 1, p.width),
            (257, 4, 1, p.height),
            (258, 3, 1, u32::from(p.bits)),
            (259, 3, 1, 1),
            (262, 3, 1, 1),
            (273, 4, 1, data_at),
            (277, 3, 1, 1),
            (278, 4, 1, p.height),
            (279, 4, 1, p.data.len() as u32),
        ];
        let mut all: Vec<(u16, u16, u32, u32)> = entries.to_vec();
        all.push((339, 3, 1, u32::from(p.sample_format)));
        all.sort_by_key(|e| e.0);
        out.extend((all.len() as u16).to_le_bytes());
        for (tag, ty, count, value) in all {
            out.extend(tag.to_le_bytes());
            out.extend(ty.to_le_bytes());
            out.extend(count.to_le_bytes());
            if ty == 3 {
                out.extend((value as u16).to_le_bytes());
                out.extend([0, 0]);
            } else {
                out.extend(value.to_le_bytes());
            }
        }
        next_ptr_at = out.len();
        out.extend(0u32.to_le_bytes());
    }
    out
}

/// A grey 16-bit TIFF page of `w×h` samples.
pub fn tiff_u16_page(w: u32, h: u32, samples: &[u16]) -> TiffPage {
    TiffPage {
        width: w,
        height: h,
        bits: 16,
        sample_format: 1,
        data: samples.iter().flat_map(|s| s.to_le_bytes()).collect(),
    }
}

/// A grey 32-bit float TIFF page of `w×h` samples.
pub fn tiff_f32_page(w: u32, h: u32, samples: &[f32]) -> TiffPage {
    TiffPage {
        width: w,
        height: h,
        bits: 32,
        sample_format: 3,
        data: samples.iter().flat_map(|s| s.to_le_bytes()).collect(),
    }
}

/// A little-endian FFF (format version 100) of the given records `(type, subtype, data)`,
/// in that order after a directory of one 32-byte entry each.
pub fn fff_records(records: &[(u16, u16, &[u8])]) -> Vec<u8> {
    let mut b = vec![0u8; 64];
    b[0..4].copy_from_slice(b"FFF\0");
    b[4..14].copy_from_slice(b"photonlab\0");
    b[20..24].copy_from_slice(&100u32.to_le_bytes());
    b[24..28].copy_from_slice(&64u32.to_le_bytes());
    b[28..32].copy_from_slice(&(records.len() as u32).to_le_bytes());
    let mut offset = 64 + 32 * records.len();
    for (i, (ty, sub, data)) in records.iter().enumerate() {
        let mut e = vec![0u8; 32];
        e[0..2].copy_from_slice(&ty.to_le_bytes());
        e[2..4].copy_from_slice(&sub.to_le_bytes());
        e[4..8].copy_from_slice(&100u32.to_le_bytes());
        e[8..12].copy_from_slice(&(i as u32 + 1).to_le_bytes());
        e[12..16].copy_from_slice(&(offset as u32).to_le_bytes());
        e[16..20].copy_from_slice(&(data.len() as u32).to_le_bytes());
        b.extend(e);
        offset += data.len();
    }
    for (_, _, data) in records {
        b.extend_from_slice(data);
    }
    b
}

/// A raw thermal record: the 32-byte header (little-endian marker 2, `[1]` width,
/// `[2]` height) followed by `body` (samples, or a JPEG-LS stream for subtype 4).
pub fn raw_record(w: u16, h: u16, body: &[u8]) -> Vec<u8> {
    let mut r = vec![0u8; 32];
    r[0..2].copy_from_slice(&2u16.to_le_bytes());
    r[2..4].copy_from_slice(&w.to_le_bytes());
    r[4..6].copy_from_slice(&h.to_le_bytes());
    r[12..14].copy_from_slice(&w.wrapping_sub(1).to_le_bytes());
    r[16..18].copy_from_slice(&h.wrapping_sub(1).to_le_bytes());
    r.extend_from_slice(body);
    r
}

/// The samples [`JLS_RAMP_8X6`] holds: `20000 + 7 i`, row by row.
pub fn jls_ramp_samples() -> Vec<u16> {
    (0..48u16).map(|i| 20000 + 7 * i).collect()
}

/// A lossless JPEG-LS stream (ITU-T T.87) of the 8x6 image [`jls_ramp_samples`] at precision
/// 16, as `pure_jpegls` 2.0.0 encodes it; kept as bytes so the corpus does not change with
/// the encoder (`tests/csq.rs` checks that it decodes to those samples). Layout: SOI at 0,
/// SOF55 at 2 (precision at 6, height at 7, width at 9, u16 big-endian), SOS at 15, the scan
/// from 25, EOI at 83.
pub const JLS_RAMP_8X6: [u8; 85] = [
    0xFF, 0xD8, 0xFF, 0xF7, 0x00, 0x0B, 0x10, 0x00, 0x06, 0x00, 0x08, 0x01, 0x01, 0x11, 0x00, 0xFF,
    0xDA, 0x00, 0x08, 0x01, 0x01, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x87, 0xF0,
    0x36, 0x05, 0xC1, 0x30, 0x3C, 0x16, 0x0B, 0x03, 0x8E, 0x10, 0x3A, 0x06, 0x41, 0x50, 0x44, 0x1A,
    0x09, 0x03, 0xA3, 0x84, 0x12, 0x09, 0x05, 0x05, 0x05, 0x05, 0x03, 0x23, 0x74, 0x14, 0x14, 0x14,
    0x14, 0x08, 0x10, 0x54, 0xD9, 0x02, 0x04, 0x08, 0x10, 0x20, 0x41, 0x13, 0x54, 0x08, 0x10, 0x20,
    0x40, 0x81, 0x06, 0xFF, 0xD9,
];
/// Byte offset of the SOF55 segment in [`JLS_RAMP_8X6`] (its precision is at + 4).
pub const JLS_SOF_AT: usize = 2;
/// Byte offset of the SOS segment in [`JLS_RAMP_8X6`]: segments inserted before it
/// (LSE) come after the SOF.
pub const JLS_SOS_AT: usize = 15;

/// An LSE segment (`FF F8`) of preset coding parameters (ID 1): MAXVAL, T1, T2, T3, RESET.
pub fn jls_lse_presets(maxval: u16, t1: u16, t2: u16, t3: u16, reset: u16) -> Vec<u8> {
    let mut s = vec![0xFF, 0xF8, 0x00, 0x0D, 0x01];
    for v in [maxval, t1, t2, t3, reset] {
        s.extend(v.to_be_bytes());
    }
    s
}

/// [`JLS_RAMP_8X6`] with `segment` inserted between its SOF and SOS.
pub fn jls_with_segment(segment: &[u8]) -> Vec<u8> {
    let mut s = JLS_RAMP_8X6[..JLS_SOS_AT].to_vec();
    s.extend_from_slice(segment);
    s.extend_from_slice(&JLS_RAMP_8X6[JLS_SOS_AT..]);
    s
}

//! The bodies of photonlab's fuzz targets, one function per parser; `fuzz_targets/*.rs` are
//! one-line libFuzzer wrappers around them.
//!
//! Each target feeds arbitrary bytes to a parser under the default [`DecodeLimits`] and, when
//! the parser accepts them, checks what it returned (sizes within the limits, values of the
//! announced format, round trips): a wrong answer is a crash too, not only a panic.
#![allow(clippy::unwrap_used)]

use photonlab_core::SampleFormat;
use photonlab_flutter::{parse_coeffs, Code, VelocityDensity, MAX_CODE_LENGTH};
use photonlab_io::flir::{decode_flir, FlirSequence};
use photonlab_io::raw::{encode_raw, RawSample, RawSpec};
use photonlab_io::stream::{FrameSource, StreamError};
use photonlab_io::FrameRange;
use photonlab_io::{
    decode_fff, decode_image, decode_image_with_options, decode_megawave, decode_raw, encode_image,
    flir::inspect_fff, DecodeLimits, Loaded, ReadOptions,
};
use std::path::Path;

fn limits() -> DecodeLimits {
    DecodeLimits::default()
}

/// What every decoded image must satisfy.
fn check_loaded(l: &Loaded) {
    let lim = limits();
    let im = &l.image;
    assert!(im.width() >= 1 && im.height() >= 1);
    assert!(im.width() <= lim.max_dimension as usize && im.height() <= lim.max_dimension as usize);
    assert!(matches!(im.channels(), 1 | 3));
    if let Some(max) = l.format.max_value() {
        for p in im.planes() {
            assert!(p
                .iter()
                .all(|&v| (0.0..=max).contains(&v) && v.fract() == 0.0));
        }
    }
}

/// Code text ([`parse_coeffs`]): an accepted list is a valid code.
pub fn code_text(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    if let Ok(c) = parse_coeffs(&text) {
        assert!(!c.is_empty() && c.len() <= MAX_CODE_LENGTH);
        assert!(c.iter().all(|a| a.is_finite()) && c.iter().any(|&a| a != 0.0));
        assert!(Code::new(c, 1.0).is_ok());
    }
}

/// Velocity histograms ([`VelocityDensity::parse_histogram`]): an accepted histogram is a
/// probability (positive finite masses summing to 1, some of it moving).
pub fn density_text(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    if let Ok(d) = VelocityDensity::parse_histogram(&text) {
        let atoms = d.atoms();
        assert!(!atoms.is_empty());
        assert!(atoms
            .iter()
            .all(|a| a.0.is_finite() && a.1.is_finite() && a.1 > 0.0));
        let total: f64 = atoms.iter().map(|a| a.1).sum();
        assert!((total - 1.0).abs() < 1e-9, "{total}");
        assert!(atoms.iter().any(|a| a.0 != 0.0));
    }
}

/// Raw frames: the spec text ([`RawSpec`]'s parser) on the first line, then [`decode_raw`]
/// of the rest with a geometry taken from the first byte, at the exact size and one row
/// more; an accepted frame re-encodes to the same bytes.
pub fn raw(data: &[u8]) {
    let (head, _) = data.split_at(data.iter().position(|&b| b == b'\n').unwrap_or(data.len()));
    if let Ok(spec) = String::from_utf8_lossy(head).parse::<RawSpec>() {
        assert!(spec.width >= 1 && spec.height >= 1);
        assert_eq!(spec.to_string().parse::<RawSpec>().unwrap(), spec);
    }
    let Some((&first, rest)) = data.split_first() else {
        return;
    };
    let sample = [
        RawSample::U8,
        RawSample::U16Le,
        RawSample::U16Be,
        RawSample::F32Le,
    ][usize::from(first % 4)];
    let width = usize::from(first / 4 % 16) + 1;
    let row = width * sample.bytes();
    let height = rest.len() / row;
    for h in [height, height + 1] {
        let spec = RawSpec {
            width,
            height: h,
            sample,
        };
        let r = decode_raw(Path::new("f.raw"), rest, spec, limits());
        let exact = h >= 1 && rest.len() == row * h;
        match r {
            Ok(l) => {
                assert!(exact);
                check_loaded(&l);
                assert_eq!(l.format, sample.format());
                assert_eq!(encode_raw(&l.image, sample).unwrap(), rest);
            }
            Err(e) => assert!(e.is_input_error()),
        }
    }
}

/// FLIR FFF frames ([`decode_fff`], [`inspect_fff`]).
pub fn fff(data: &[u8]) {
    let info = inspect_fff(Path::new("f.fff"), data);
    match decode_fff(Path::new("f.fff"), data, limits()) {
        Ok(l) => {
            check_loaded(&l);
            let info = info.unwrap();
            assert_eq!(
                (l.image.width(), l.image.height()),
                (info.width, info.height)
            );
            assert_eq!(info.raw_length, 32 + 2 * info.width * info.height);
            assert!(info.raw_offset + info.raw_length <= data.len());
        }
        Err(e) => assert!(e.is_input_error()),
    }
}

/// FLIR `.seq` streams ([`FrameSource::seq_reader`]): every frame within the limits, a
/// bounded number of frames, the stream ends.
pub fn seq(data: &[u8]) {
    let src = FrameSource::seq_reader(
        Path::new("f.seq"),
        Box::new(std::io::Cursor::new(data.to_vec())),
        limits(),
    );
    let mut frames = 0;
    for item in src {
        match item {
            Ok(l) => {
                check_loaded(&l);
                frames += 1;
                // A frame takes at least a header and one directory entry (records may overlap them).
                assert!(frames * 96 <= data.len());
            }
            Err(photonlab_io::stream::StreamError::Truncated {
                extra, frame_bytes, ..
            }) => assert!(extra < frame_bytes),
            Err(photonlab_io::stream::StreamError::Core(e)) => assert!(e.is_input_error()),
        }
    }
}

/// FLIR `.csq` (and any FFF sequence): the first frame through [`decode_flir`], then the
/// whole file through [`FlirSequence`] (indexed without decoding, then every frame decoded,
/// one by one and through `read`). An accepted frame has the size its raw header announces
/// and stays within the limits; a refused one is an input error.
pub fn csq(data: &[u8]) {
    match decode_flir(Path::new("f.csq"), data, limits()) {
        Ok(f) => {
            assert!(f.counts.width() >= 1 && f.counts.height() >= 1);
            assert_eq!(
                (f.counts.width(), f.counts.height()),
                (f.metadata.width, f.metadata.height)
            );
            assert!(f.counts.len() * 4 <= limits().max_bytes as usize);
        }
        Err(e) => assert!(e.is_input_error(), "{e:?}"),
    }
    let seq = match FlirSequence::from_bytes(Path::new("f.csq"), data.to_vec(), limits()) {
        Ok(s) => s,
        Err(e) => return assert!(e.is_input_error(), "{e:?}"),
    };
    // Every indexed frame holds at least its 64-byte header (a frame with no directory entry
    // is indexed, and refused when decoded: it has no raw record).
    assert!(seq.len() * 64 <= data.len());
    let one: Vec<_> = (0..seq.len()).map(|i| seq.frame(i)).collect();
    for f in one.iter().flatten() {
        assert_eq!(
            (f.counts.width(), f.counts.height()),
            (f.metadata.width, f.metadata.height)
        );
    }
    for e in one.iter().filter_map(|r| r.as_ref().err()) {
        assert!(e.is_input_error(), "{e:?}");
    }
    // In order, decoded in parallel: the same answers as one by one, then the file's end.
    let mut n = 0;
    for item in seq.frames(FrameRange::ALL).unwrap() {
        match (item, one.get(n)) {
            (Ok(a), Some(Ok(b))) => assert_eq!(a.counts, b.counts),
            (Err(StreamError::Core(e)), Some(Err(_))) => assert!(e.is_input_error()),
            (
                Err(StreamError::Truncated {
                    extra,
                    frame_bytes,
                    complete,
                }),
                None,
            ) => {
                assert!(extra < frame_bytes && complete == seq.len())
            }
            (Err(StreamError::Core(e)), None) => assert!(e.is_input_error()),
            (a, b) => panic!(
                "frame {n}: frames() {:?} vs frame() {:?}",
                a.is_ok(),
                b.map(|r| r.is_ok())
            ),
        }
        n += 1;
    }
}

/// MegaWave IM ([`decode_megawave`]): an accepted file has exactly the size its header says.
pub fn megawave(data: &[u8]) {
    match decode_megawave(Path::new("f.img"), data, limits()) {
        Ok(l) => {
            check_loaded(&l);
            let comment = usize::from(u16::from_le_bytes([data[2], data[3]]));
            assert_eq!(data.len(), 64 + comment + l.image.len());
        }
        Err(e) => assert!(e.is_input_error()),
    }
}

/// Decodes as `name`; an accepted image within the limits re-encodes and decodes to itself.
fn image(name: &str, data: &[u8], options: ReadOptions) {
    let path = Path::new(name);
    match decode_image_with_options(path, data, options) {
        Ok(l) => {
            check_loaded(&l);
            if l.image.len() <= 1 << 16 {
                let out = if l.format == SampleFormat::F32 {
                    Path::new("f.tiff")
                } else {
                    path
                };
                let bytes = encode_image(out, &l.image, l.format).unwrap();
                let back = decode_image(out, &bytes, limits()).unwrap();
                assert_eq!(back.format, l.format);
                // NaN != NaN: compare bit patterns.
                for (a, b) in back.image.planes().iter().zip(l.image.planes()) {
                    assert!(a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()));
                }
            }
        }
        Err(e) => assert!(e.is_input_error()),
    }
}

/// PNG through [`decode_image`].
pub fn png(data: &[u8]) {
    image("f.png", data, ReadOptions::default());
}

/// Binary PNM (PGM/PPM/PAM) through [`decode_image`].
pub fn pnm(data: &[u8]) {
    image("f.pnm", data, ReadOptions::default());
}

/// TIFF through [`decode_image`], as a single image and as page 1 of a multi-page file.
pub fn tiff(data: &[u8]) {
    image("f.tiff", data, ReadOptions::default());
    image("f.tiff", data, ReadOptions::page(1));
}

//! The parser side of the bad-input rules: every input the user got wrong is an input error, never read
//! misaligned, never accepted silently. Each test here failed before its fix.
#![allow(clippy::unwrap_used)]

#[path = "support/synth.rs"]
mod synth;

use photonlab_core::{CoreError, Image, SampleFormat};
use photonlab_io::stream::{FrameSource, StreamError};
use photonlab_io::{
    check_input_file, count_tiff_pages, decode_image, decode_image_with_options, encode_image,
    read_image, read_image_page, read_input_file, write_image, DecodeLimits, Loaded, ReadOptions,
};
use std::path::Path;

fn ramp(w: usize, h: usize, ch: usize, scale: f32) -> Image {
    let planes = (0..ch)
        .map(|c| {
            (0..w * h)
                .map(|i| ((i * (c + 1)) % 256) as f32 * scale)
                .collect()
        })
        .collect();
    Image::new(w, h, planes).unwrap()
}

fn frames(src: FrameSource) -> Vec<Result<Loaded, StreamError>> {
    src.collect()
}

// ---- error classification -------------------------------------------------------------

#[test]
fn a_missing_input_is_an_input_error_that_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("missing.png");
    let e = read_image(&p).unwrap_err();
    assert!(matches!(e, CoreError::InputPath { .. }), "{e:?}");
    assert!(e.is_input_error());
    assert!(e.to_string().contains("missing.png: does not exist"), "{e}");
    // A path through a file ("a file is not a directory") names nothing either.
    std::fs::write(dir.path().join("f"), b"x").unwrap();
    let e = read_image(&dir.path().join("f/x.png")).unwrap_err();
    assert!(
        matches!(e, CoreError::InputPath { .. }) && e.is_input_error(),
        "{e:?}"
    );
}

#[test]
fn a_missing_or_directory_flir_input_is_an_input_error_too() {
    use photonlab_io::flir::{read_flir, FlirSequence};
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("d.seq");
    std::fs::create_dir(&d).unwrap();
    for p in [
        dir.path().join("missing.fff"),
        dir.path().join("missing.jpg"),
    ] {
        let e = read_flir(&p).unwrap_err();
        assert!(
            matches!(e, CoreError::InputPath { .. }) && e.is_input_error(),
            "{e:?}"
        );
    }
    for p in [dir.path().join("missing.seq"), d] {
        let e = FlirSequence::open(&p).expect_err("refused");
        assert!(
            matches!(e, CoreError::InputPath { .. }) && e.is_input_error(),
            "{e:?}"
        );
    }
}

#[test]
fn a_directory_or_a_device_as_input_file_is_an_input_error() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("dir.png");
    std::fs::create_dir(&d).unwrap();
    let e = read_image(&d).unwrap_err();
    assert!(
        matches!(e, CoreError::InputPath { .. }) && e.is_input_error(),
        "{e:?}"
    );
    assert!(e.to_string().contains("is a directory"), "{e}");
    // A device never ends: it is refused before anything is read (a link named .png to
    // /dev/zero used to be read until memory ran out).
    #[cfg(unix)]
    {
        let link = dir.path().join("zero.png");
        std::os::unix::fs::symlink("/dev/zero", &link).unwrap();
        let e = read_image(&link).unwrap_err();
        assert!(matches!(e, CoreError::InputPath { .. }), "{e:?}");
        assert!(e.to_string().contains("is a device"), "{e}");
        let e = read_input_file(Path::new("/dev/zero"), 1 << 20).unwrap_err();
        assert!(matches!(e, CoreError::InputPath { .. }), "{e:?}");
    }
}

#[test]
fn input_files_are_read_with_a_byte_cap() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("t.txt");
    std::fs::write(&p, vec![b'1'; 1000]).unwrap();
    assert_eq!(read_input_file(&p, 1000).unwrap().len(), 1000);
    let e = read_input_file(&p, 999).unwrap_err();
    assert!(
        matches!(e, CoreError::Limits(_)) && e.is_input_error(),
        "{e:?}"
    );
    assert!(e.to_string().contains("999-byte limit"), "{e}");
    assert!(check_input_file(&p).unwrap().is_file());
}

#[test]
fn truncated_files_of_every_format_are_decoding_errors() {
    let im = ramp(40, 30, 1, 200.0);
    for (name, fmt) in [
        ("t.png", SampleFormat::U16),
        ("t.pgm", SampleFormat::U16),
        ("t.ppm", SampleFormat::U8),
        ("t.tiff", SampleFormat::U16),
    ] {
        let im = if name.ends_with("ppm") {
            ramp(40, 30, 3, 1.0)
        } else {
            im.clone()
        };
        let bytes = encode_image(Path::new(name), &im, fmt).unwrap();
        // A PNG cut inside its final IEND chunk may still hold every row: cut in the data.
        let tail = if name.ends_with("png") { 30 } else { 1 };
        for cut in [bytes.len() / 2, bytes.len() - tail] {
            let e =
                decode_image(Path::new(name), &bytes[..cut], DecodeLimits::default()).unwrap_err();
            assert!(
                matches!(e, CoreError::Decoding { .. }) && e.is_input_error(),
                "{name} cut at {cut}: {e:?}"
            );
        }
    }
}

#[test]
fn only_operating_system_failures_are_not_input_errors() {
    let io = CoreError::io("x.png", std::io::Error::other("EIO"));
    assert!(!io.is_input_error());
    for e in [
        CoreError::decoding("x", "bad"),
        CoreError::param("page", "bad"),
        CoreError::Limits("big".into()),
        CoreError::Unsupported("odd".into()),
        CoreError::input_path("x", "does not exist"),
        CoreError::MultiPage {
            path: "x.tiff".into(),
            pages: 2,
        },
    ] {
        assert!(e.is_input_error(), "{e:?}");
    }
}

// ---- PNM is written as P5 / P6 ----------------------------------------------------------

/// Parses a binary PNM header by hand: (magic, width, height, maxval, data offset).
fn pnm_header(b: &[u8]) -> (String, usize, usize, u32, usize) {
    let mut fields = Vec::new();
    let mut i = 0;
    while fields.len() < 4 {
        while b[i].is_ascii_whitespace() {
            i += 1;
        }
        let start = i;
        while !b[i].is_ascii_whitespace() {
            i += 1;
        }
        fields.push(String::from_utf8(b[start..i].to_vec()).unwrap());
    }
    // Exactly one whitespace byte separates maxval from the samples.
    (
        fields[0].clone(),
        fields[1].parse().unwrap(),
        fields[2].parse().unwrap(),
        fields[3].parse().unwrap(),
        i + 1,
    )
}

#[test]
fn pgm_and_ppm_are_written_as_binary_p5_and_p6() {
    let dir = tempfile::tempdir().unwrap();
    for (name, ch, fmt, magic, maxval) in [
        ("g8.pgm", 1, SampleFormat::U8, "P5", 255),
        ("g16.pgm", 1, SampleFormat::U16, "P5", 65535),
        ("c8.ppm", 3, SampleFormat::U8, "P6", 255),
        ("c16.ppm", 3, SampleFormat::U16, "P6", 65535),
        ("g16.pnm", 1, SampleFormat::U16, "P5", 65535),
        ("c8.pnm", 3, SampleFormat::U8, "P6", 255),
    ] {
        let scale = if fmt == SampleFormat::U16 { 257.0 } else { 1.0 };
        let im = ramp(5, 3, ch, scale);
        let p = dir.path().join(name);
        write_image(&p, &im, fmt).unwrap();
        let bytes = std::fs::read(&p).unwrap();
        let (m, w, h, mv, at) = pnm_header(&bytes);
        assert_eq!((m.as_str(), w, h, mv), (magic, 5, 3, maxval), "{name}");
        let per = if fmt == SampleFormat::U16 { 2 } else { 1 };
        assert_eq!(bytes.len() - at, 5 * 3 * ch * per, "{name}");
        // Samples interleaved; 16-bit most significant byte first (the Netpbm rule).
        let expect: Vec<u16> = (0..15)
            .flat_map(|i| (0..ch).map(move |c| ((i * (c + 1)) % 256) as u16))
            .map(|v| if per == 2 { v * 257 } else { v })
            .collect();
        let got: Vec<u16> = if per == 2 {
            bytes[at..]
                .chunks_exact(2)
                .map(|c| u16::from_be_bytes([c[0], c[1]]))
                .collect()
        } else {
            bytes[at..].iter().map(|&b| u16::from(b)).collect()
        };
        assert_eq!(got, expect, "{name}");
        let back = read_image(&p).unwrap();
        assert_eq!((back.format, &back.image), (fmt, &im), "{name}");
    }
    // A hand-made big-endian P5 reads back with the right values (a reader that swapped
    // bytes would read 0x0102 as 513).
    let p = dir.path().join("be.pgm");
    std::fs::write(&p, synth::pgm(2, 1, 65535, &[0x0102, 0xFF00])).unwrap();
    assert_eq!(read_image(&p).unwrap().image.plane(0), &[258.0, 65280.0]);
}

#[test]
fn pgm_refuses_colour_and_ppm_refuses_grey() {
    let e = encode_image(Path::new("x.pgm"), &ramp(2, 2, 3, 1.0), SampleFormat::U8).unwrap_err();
    assert!(e.to_string().contains(".ppm"), "{e}");
    let e = encode_image(Path::new("x.ppm"), &ramp(2, 2, 1, 1.0), SampleFormat::U8).unwrap_err();
    assert!(e.to_string().contains(".pgm"), "{e}");
    assert!(encode_image(Path::new("x.pgm"), &ramp(2, 2, 1, 1.0), SampleFormat::F32).is_err());
}

// ---- multi-page TIFF ----------------------------------------------------------------------

#[test]
fn a_multipage_tiff_is_refused_unless_a_page_is_chosen() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("two.tiff");
    let a: Vec<u16> = (0..12).collect();
    let b: Vec<u16> = (100..112).collect();
    std::fs::write(
        &p,
        synth::tiff(&[
            synth::tiff_u16_page(4, 3, &a),
            synth::tiff_u16_page(4, 3, &b),
        ]),
    )
    .unwrap();
    let e = read_image(&p).unwrap_err();
    assert!(
        matches!(e, CoreError::MultiPage { pages: 2, .. }) && e.is_input_error(),
        "{e:?}"
    );
    let msg = e.to_string();
    assert!(msg.contains("two.tiff") && msg.contains("2 pages"), "{msg}");
    assert_eq!(count_tiff_pages(&p).unwrap(), 2);
    let p0 = read_image_page(&p, 0).unwrap();
    let p1 = read_image_page(&p, 1).unwrap();
    assert_eq!(p0.image, Image::from_u16(4, 3, 1, &a).unwrap());
    assert_eq!(p1.image, Image::from_u16(4, 3, 1, &b).unwrap());
    let e = read_image_page(&p, 2).unwrap_err();
    assert!(
        matches!(e, CoreError::Parameter { name: "page", .. }) && e.to_string().contains("2 pages"),
        "{e}"
    );
    // Single-page files: unchanged, and page 0 is the image.
    let single = dir.path().join("one.tiff");
    std::fs::write(&single, synth::tiff(&[synth::tiff_u16_page(4, 3, &a)])).unwrap();
    assert_eq!(read_image(&single).unwrap().image, p0.image);
    assert_eq!(read_image_page(&single, 0).unwrap().image, p0.image);
    assert_eq!(count_tiff_pages(&single).unwrap(), 1);
    let png = dir.path().join("one.png");
    write_image(&png, &p0.image, SampleFormat::U16).unwrap();
    assert_eq!(read_image_page(&png, 0).unwrap().image, p0.image);
    assert!(read_image_page(&png, 1).is_err());
    let opts = ReadOptions {
        limits: DecodeLimits::default(),
        page: Some(1),
    };
    let bytes = std::fs::read(&p).unwrap();
    assert_eq!(
        decode_image_with_options(&p, &bytes, opts).unwrap().image,
        p1.image
    );
}

// ---- frame streams ------------------------------------------------------------------------

#[test]
fn a_directory_mixing_bit_depths_sizes_or_channels_is_refused_at_the_first_difference() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, Image, SampleFormat); 3] = [
        ("depth", ramp(6, 4, 1, 200.0), SampleFormat::U16),
        ("size", ramp(6, 5, 1, 1.0), SampleFormat::U8),
        ("channels", ramp(6, 4, 3, 1.0), SampleFormat::U8),
    ];
    for (what, odd, fmt) in cases {
        let d = dir.path().join(what);
        std::fs::create_dir(&d).unwrap();
        for k in 0..2 {
            write_image(
                &d.join(format!("f{k}.png")),
                &ramp(6, 4, 1, 1.0),
                SampleFormat::U8,
            )
            .unwrap();
        }
        write_image(&d.join("f2.png"), &odd, fmt).unwrap();
        let got = frames(FrameSource::open(&d, None, DecodeLimits::default()).unwrap());
        assert_eq!(got.len(), 3, "{what}");
        assert!(got[0].is_ok() && got[1].is_ok(), "{what}");
        let e = match &got[2] {
            Err(StreamError::Core(e)) => e,
            other => panic!("{what}: expected a refusal, got {other:?}"),
        };
        assert!(e.is_input_error(), "{what}: {e:?}");
        let msg = e.to_string();
        assert!(
            msg.contains("f2.png") && msg.contains("f0.png"),
            "{what}: {msg}"
        );
        assert!(msg.contains("6x4 8-bit grey"), "{what}: {msg}");
    }
    let msg = {
        let d = dir.path().join("depth");
        let got = frames(FrameSource::open(&d, None, DecodeLimits::default()).unwrap());
        match &got[2] {
            Err(e) => e.to_string(),
            Ok(_) => unreachable!(),
        }
    };
    assert!(msg.contains("16-bit") && msg.contains("8-bit"), "{msg}");
}

#[test]
fn opening_a_missing_stream_says_it_does_not_exist() {
    let dir = tempfile::tempdir().unwrap();
    let e =
        FrameSource::open(&dir.path().join("nope/"), None, DecodeLimits::default()).unwrap_err();
    assert!(matches!(e, CoreError::InputPath { .. }), "{e:?}");
    assert!(e.to_string().contains("does not exist"), "{e}");
    let e =
        FrameSource::open(&dir.path().join("nope.seq"), None, DecodeLimits::default()).unwrap_err();
    assert!(e.to_string().contains("does not exist"), "{e}");
    // An empty directory holds no frame: refused at once.
    let e = FrameSource::open(dir.path(), None, DecodeLimits::default()).unwrap_err();
    assert!(
        matches!(e, CoreError::InputPath { .. }) && e.to_string().contains("no frame"),
        "{e}"
    );
}

fn seq_of(frames: &[Vec<u8>]) -> Vec<u8> {
    frames.concat()
}

fn open_seq(dir: &Path, bytes: &[u8]) -> FrameSource {
    let p = dir.join("s.seq");
    std::fs::write(&p, bytes).unwrap();
    FrameSource::open(&p, None, DecodeLimits::default()).unwrap()
}

#[test]
fn seq_frames_are_delimited_by_their_headers_not_by_a_magic_search() {
    let dir = tempfile::tempdir().unwrap();
    // Samples 0x4646, 0x0046 are the bytes "FFF\0": a magic search would cut the frame there.
    let mut s = synth::ramp_samples(4, 3, 0);
    s[5] = 0x4646;
    s[6] = 0x0046;
    let f: Vec<Vec<u8>> = vec![
        synth::fff(4, 3, &s, false),
        synth::fff(4, 3, &synth::ramp_samples(4, 3, 1), true),
        synth::fff(4, 3, &synth::ramp_samples(4, 3, 2), false),
    ];
    let got: Vec<Loaded> = open_seq(dir.path(), &seq_of(&f))
        .collect::<Result<_, _>>()
        .unwrap();
    assert_eq!(got.len(), 3);
    assert_eq!(got[0].image, Image::from_u16(4, 3, 1, &s).unwrap());
    assert_eq!(
        got[2].image,
        Image::from_u16(4, 3, 1, &synth::ramp_samples(4, 3, 2)).unwrap()
    );
}

#[test]
fn a_truncated_seq_reports_the_bytes_present_and_needed() {
    let dir = tempfile::tempdir().unwrap();
    let f: Vec<Vec<u8>> = (0..3)
        .map(|k| synth::fff(8, 6, &synth::ramp_samples(8, 6, k), false))
        .collect();
    let frame_len = f[0].len(); // 64 + 32 + 32 + 96
    let whole = seq_of(&f);
    // Cut inside the samples, inside the directory, inside the header.
    for (cut, present, needed) in [
        (100, frame_len - 100, frame_len),
        (frame_len - 80, 80, 96),
        (frame_len - 30, 30, 64),
    ] {
        let got = frames(open_seq(dir.path(), &whole[..whole.len() - cut]));
        assert_eq!(got.len(), 3, "cut {cut}");
        assert!(got[0].is_ok() && got[1].is_ok());
        match &got[2] {
            Err(StreamError::Truncated {
                complete: 2,
                extra,
                frame_bytes,
            }) => assert_eq!((*extra, *frame_bytes), (present, needed), "cut {cut}"),
            other => panic!("cut {cut}: expected a truncation, got {other:?}"),
        }
    }
}

#[test]
fn a_corrupt_seq_frame_is_a_decoding_error_naming_its_index_and_offset() {
    let dir = tempfile::tempdir().unwrap();
    let f: Vec<Vec<u8>> = (0..3)
        .map(|k| synth::fff(8, 6, &synth::ramp_samples(8, 6, k), false))
        .collect();
    let len = f[0].len();
    // A bad version in the middle frame; a record length that does not match the width and
    // height in the last frame (all its bytes are present: not a truncation).
    for (frame, at, value) in [
        (1usize, synth::FFF_VERSION_AT, 7u32),
        (2, synth::FFF_RAW_LENGTH_AT, 100),
        (2, synth::FFF_RAW_OFFSET_AT, 1 << 30),
    ] {
        let mut bad = f.clone();
        bad[frame][at..at + 4].copy_from_slice(&value.to_le_bytes());
        // Keep the frames' lengths: only the field changes.
        let got = frames(open_seq(dir.path(), &seq_of(&bad)));
        assert_eq!(got.len(), frame + 1);
        let e = match &got[frame] {
            Err(StreamError::Core(e)) => e,
            other => panic!("frame {frame}, field {at}: expected corruption, got {other:?}"),
        };
        assert!(e.is_input_error());
        let msg = e.to_string();
        let offset = format!("byte offset {}", frame * len);
        assert!(
            msg.contains(&format!("frame {frame} ")) && msg.contains(&offset),
            "{msg}"
        );
    }
    // Garbage between frames is corruption at its offset, not skipped silently.
    let mut bad = f.clone();
    bad[1][0] = b'X';
    let got = frames(open_seq(dir.path(), &seq_of(&bad)));
    let msg = format!("{:?}", got[1]);
    assert!(
        msg.contains("magic") && msg.contains(&format!("byte offset {len}")),
        "{msg}"
    );
}

// ---- FFF ----------------------------------------------------------------------------------

#[test]
fn an_fff_record_longer_than_its_samples_is_refused() {
    // 6x4 samples in a record whose header says 5x4: the image would be read with its rows
    // shifted.
    let mut b = synth::fff(6, 4, &synth::ramp_samples(6, 4, 0), false);
    b[synth::FFF_WIDTH_AT..synth::FFF_WIDTH_AT + 2].copy_from_slice(&5u16.to_le_bytes());
    let e = decode_image(Path::new("x.fff"), &b, DecodeLimits::default()).unwrap_err();
    assert!(matches!(e, CoreError::Decoding { .. }), "{e:?}");
    assert!(e.to_string().contains("5x4"), "{e}");
}

#[test]
fn a_missing_or_directory_raw_input_is_an_input_error() {
    let dir = tempfile::tempdir().unwrap();
    let spec: photonlab_io::RawSpec = "4x4:u8".parse().unwrap();
    for p in [dir.path().join("missing.raw"), dir.path().to_path_buf()] {
        let e = photonlab_io::read_raw(&p, spec).unwrap_err();
        assert!(matches!(e, CoreError::InputPath { .. }), "{e:?}");
        let e = FrameSource::open(&p, Some(spec), DecodeLimits::default()).unwrap_err();
        assert!(matches!(e, CoreError::InputPath { .. }), "{e:?}");
    }
}

#[test]
fn an_empty_image_file_says_it_is_empty() {
    for name in ["e.png", "e.tiff", "e.pgm", "e.fff", "e.img"] {
        let e = decode_image(Path::new(name), &[], DecodeLimits::default()).unwrap_err();
        assert!(
            matches!(e, CoreError::Decoding { .. }) && e.to_string().contains(name),
            "{e:?}"
        );
    }
}

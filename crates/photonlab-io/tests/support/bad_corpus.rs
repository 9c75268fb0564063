//! The corpus of bad inputs (`tests/corpus/bad/` at the repository root): every file, what
//! is wrong with it, and the exit code a command reading it must give.
//!
//! Written by `cargo run -p photonlab-tools --bin make_bad_corpus -- tests/corpus/bad`;
//! `tests/bad_corpus.rs` checks that the committed corpus is exactly what this writes.
//! Everything is built byte by byte ([`super::synth`]), nothing through a compressor whose
//! output could change with a dependency, so the bytes are the same on every machine: the
//! JPEG-LS stream of the `.csq` entries is a constant ([`super::synth::JLS_RAMP_8X6`]), and
//! only their camera-info record comes from photonlab's own writer.
#![allow(dead_code)]

use super::synth;
use std::path::Path;

/// One entry of the corpus.
pub struct Entry {
    /// Path relative to the corpus root (a directory ends with `/`).
    pub path: &'static str,
    /// What is wrong with it.
    pub wrong: &'static str,
    /// How commands read it.
    pub read_as: &'static str,
    /// The exit code a command reading it must give.
    pub exit: &'static str,
}

/// The raw spec the raw entries are meant to be read with.
pub const RAW_SPEC: &str = "8x6:u16le";

/// Deterministic bytes that are no format's magic (xorshift32 from a fixed seed).
fn garbage(n: usize, seed: u32) -> Vec<u8> {
    let mut x = seed;
    (0..n)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            (x >> 24) as u8
        })
        .collect()
}

fn ramp16(n: usize) -> Vec<u16> {
    (0..n).map(|i| (i * 997 % 65536) as u16).collect()
}

/// Writes the corpus under `root` and returns its entries (for the manifest).
pub fn write(root: &Path) -> std::io::Result<Vec<Entry>> {
    let mut entries = Vec::new();
    let mut put = |path: &'static str,
                   bytes: &[u8],
                   wrong: &'static str,
                   read_as: &'static str,
                   exit: &'static str|
     -> std::io::Result<()> {
        let p = root.join(path);
        if let Some(parent) = p.parent() {
            std::fs::create_dir_all(parent)?;
        }
        std::fs::write(&p, bytes)?;
        entries.push(Entry {
            path,
            wrong,
            read_as,
            exit,
        });
        Ok(())
    };
    const IMAGE: &str = "image input (`--input`, `--reference`, `--estimate`)";
    const FRAMES: &str = "frame stream (`nuc video --input`)";

    // Empty files, one per extension.
    for (path, read_as) in [
        ("empty.png", IMAGE),
        ("empty.tiff", IMAGE),
        ("empty.tif", IMAGE),
        ("empty.pgm", IMAGE),
        ("empty.ppm", IMAGE),
        ("empty.fff", IMAGE),
        ("empty.img", IMAGE),
        ("empty.seq", FRAMES),
    ] {
        put(path, &[], "empty file (0 bytes)", read_as, "2")?;
    }

    // Truncated files.
    let (w, h) = (32u32, 24u32);
    let png = synth::png_grey(w, h, 16, &ramp16((w * h) as usize), None);
    put(
        "truncated.png",
        &png[..png.len() / 2],
        "valid 32x24 16-bit PNG cut in half (inside its image data)",
        IMAGE,
        "2",
    )?;
    let tif = synth::tiff(&[synth::tiff_u16_page(w, h, &ramp16((w * h) as usize))]);
    put(
        "truncated.tiff",
        &tif[..tif.len() - 40],
        "valid 32x24 16-bit TIFF without its last 40 bytes (the directory is cut)",
        IMAGE,
        "2",
    )?;
    let pgm = synth::pgm(w as usize, h as usize, 65535, &ramp16((w * h) as usize));
    put(
        "truncated.pgm",
        &pgm[..pgm.len() - 100],
        "valid 32x24 16-bit P5 PGM without its last 100 bytes of samples",
        IMAGE,
        "2",
    )?;

    // Garbage with image extensions.
    for (i, (path, read_as)) in [
        ("garbage.png", IMAGE),
        ("garbage.tiff", IMAGE),
        ("garbage.pgm", IMAGE),
        ("garbage.fff", IMAGE),
        ("garbage.img", IMAGE),
        ("garbage.seq", FRAMES),
    ]
    .into_iter()
    .enumerate()
    {
        put(
            path,
            &garbage(512, 0x9E37_79B9 ^ i as u32),
            "512 pseudo-random bytes (no valid magic)",
            read_as,
            "2",
        )?;
    }

    // Decompression bombs: tiny files announcing huge images.
    let px = ramp16(4);
    put(
        "bomb_side.png",
        &synth::png_grey(2, 2, 16, &px, Some((100_000, 100_000))),
        "PNG header announcing 100000x100000 (past the 65536-pixel side limit) over 2x2 of data",
        IMAGE,
        "2",
    )?;
    put(
        "bomb_bytes.png",
        &synth::png_grey(2, 2, 16, &px, Some((60_000, 60_000))),
        "PNG header announcing 60000x60000 16-bit (within the side limit, 14 GB as f32: past the 1 GiB decode limit)",
        IMAGE,
        "2",
    )?;
    let mut page = synth::tiff_u16_page(2, 2, &px);
    page.width = 100_000;
    page.height = 100_000;
    put(
        "bomb_side.tiff",
        &synth::tiff(&[page]),
        "TIFF directory announcing 100000x100000 over 2x2 of data",
        IMAGE,
        "2",
    )?;
    let mut page = synth::tiff_u16_page(2, 2, &px);
    page.width = 60_000;
    page.height = 60_000;
    put(
        "bomb_bytes.tiff",
        &synth::tiff(&[page]),
        "TIFF directory announcing 60000x60000 16-bit over 2x2 of data (past the 1 GiB decode limit)",
        IMAGE,
        "2",
    )?;

    // FLIR FFF.
    let (fw, fh) = (8u16, 6u16);
    let good_fff = synth::fff(fw, fh, &synth::ramp_samples(fw, fh, 0), false);
    let mut b = good_fff.clone();
    b[synth::FFF_RAW_OFFSET_AT..synth::FFF_RAW_OFFSET_AT + 4]
        .copy_from_slice(&100_000u32.to_le_bytes());
    put(
        "fff_offset_past_eof.fff",
        &b,
        "FFF whose raw record offset (100000) lies past the end of the 224-byte file",
        IMAGE,
        "2",
    )?;
    let mut b = good_fff.clone();
    b[synth::FFF_VERSION_AT..synth::FFF_VERSION_AT + 4].copy_from_slice(&7u32.to_le_bytes());
    put(
        "fff_wrong_version.fff",
        &b,
        "FFF with format version 7 (100 expected in either byte order)",
        IMAGE,
        "2",
    )?;
    let mut b = good_fff.clone();
    b[synth::FFF_WIDTH_AT..synth::FFF_WIDTH_AT + 2].copy_from_slice(&7u16.to_le_bytes());
    put(
        "fff_size_mismatch.fff",
        &b,
        "FFF raw record of 8x6 samples whose header says 7x6 (width·height·2 + 32 != record length)",
        IMAGE,
        "2",
    )?;

    // FLIR SEQ.
    let frames: Vec<Vec<u8>> = (0..3)
        .map(|k| synth::fff(fw, fh, &synth::ramp_samples(fw, fh, k), false))
        .collect();
    let seq = frames.concat();
    put(
        "truncated.seq",
        &seq[..seq.len() - 100],
        "3 FFF frames of 224 bytes; the last one cut to 124 bytes (2 complete frames)",
        FRAMES,
        "2",
    )?;
    let mut corrupt = frames.clone();
    corrupt[1][synth::FFF_VERSION_AT..synth::FFF_VERSION_AT + 4]
        .copy_from_slice(&7u32.to_le_bytes());
    put(
        "corrupt_middle.seq",
        &corrupt.concat(),
        "3 FFF frames; frame 1 (at byte offset 224) has format version 7: corrupt, not truncated",
        FRAMES,
        "2",
    )?;

    // FLIR CSQ: three frames of an 8x6 JPEG-LS stream (subtype 4), each with a camera-info
    // record; the defect is in frame 1 (frame 2 for the truncated file), so a message that
    // names the frame names a frame other than the first. The CLI corpus test reads the
    // frame index off the description ("frame N").
    const CSQ: &str = "FLIR sequence (`ir info --input`, `ir temperature --input`)";
    /// A `.csq` whose fault lies in the entropy-coded data: only decoding finds it, and
    /// `ir info`, which lists frames without decoding them, does not.
    const CSQ_SCAN: &str = "FLIR sequence (`ir temperature --input`; `ir info` decodes no scan)";
    let camera = csq_camera()?;
    let csq_frame =
        |raw: &[u8], subtype: u16| synth::fff_records(&[(1, subtype, raw), (32, 1, &camera)]);
    let good = csq_frame(&synth::raw_record(8, 6, &synth::JLS_RAMP_8X6), 4);
    let csq = |bad: Vec<u8>| [good.clone(), bad, good.clone()].concat();
    let mut sof = synth::JLS_RAMP_8X6;
    sof[synth::JLS_SOF_AT + 5..synth::JLS_SOF_AT + 7].copy_from_slice(&7u16.to_be_bytes());
    put(
        "csq_sof_size_mismatch.csq",
        &csq(csq_frame(&synth::raw_record(8, 6, &sof), 4)),
        "3 JPEG-LS frames; frame 1's SOF says 8x7 where its raw header says 8x6",
        CSQ,
        "2",
    )?;
    let mut sof = synth::JLS_RAMP_8X6;
    sof[synth::JLS_SOF_AT + 5..synth::JLS_SOF_AT + 9].copy_from_slice(&[0xFF; 4]);
    put(
        "csq_sof_huge.csq",
        &csq(csq_frame(&synth::raw_record(8, 6, &sof), 4)),
        "3 JPEG-LS frames; frame 1's SOF says 65535x65535 (an 8 GiB image) where its raw header says 8x6",
        CSQ,
        "2",
    )?;
    put(
        "csq_truncated_scan.csq",
        &csq(csq_frame(&synth::raw_record(8, 6, &synth::JLS_RAMP_8X6[..50]), 4)),
        "3 JPEG-LS frames; frame 1's stream stops 25 bytes into its scan (no EOI; the FFF record is consistent)",
        CSQ_SCAN,
        "2",
    )?;
    let lse: [(&'static str, Vec<u8>, &'static str); 3] = [
        (
            "csq_lse_t1_above_t2.csq",
            synth::jls_lse_presets(65535, 500, 100, 1000, 64),
            "3 JPEG-LS frames; frame 1 has an LSE preset segment with T1 = 500 > T2 = 100",
        ),
        (
            "csq_lse_reset_below_3.csq",
            synth::jls_lse_presets(65535, 0, 0, 0, 1),
            "3 JPEG-LS frames; frame 1 has an LSE preset segment with RESET = 1 (at least 3)",
        ),
        (
            "csq_lse_maxval_above_precision.csq",
            synth::jls_lse_presets(65535, 0, 0, 0, 64),
            "3 JPEG-LS frames; frame 1's SOF says 12-bit samples and its LSE preset MAXVAL = 65535 (above 2^12 - 1)",
        ),
    ];
    for (path, segment, wrong) in lse {
        let mut s = synth::jls_with_segment(&segment);
        if path.contains("maxval") {
            s[synth::JLS_SOF_AT + 4] = 12;
        }
        put(
            path,
            &csq(csq_frame(&synth::raw_record(8, 6, &s), 4)),
            wrong,
            CSQ,
            "2",
        )?;
    }
    // LSE ID 2: a mapping table (TID 1, one byte per entry, four entries).
    let table = [
        0xFF, 0xF8, 0x00, 0x09, 0x02, 0x01, 0x01, 0x00, 0x01, 0x02, 0x03,
    ];
    put(
        "csq_lse_mapping_table.csq",
        &csq(csq_frame(
            &synth::raw_record(8, 6, &synth::jls_with_segment(&table)),
            4,
        )),
        "3 JPEG-LS frames; frame 1 has an LSE mapping table (ID 2), which is not supported",
        CSQ,
        "2",
    )?;
    let raw_samples: Vec<u8> = synth::jls_ramp_samples()
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    put(
        "csq_raw_in_subtype_4.csq",
        &csq(csq_frame(&synth::raw_record(8, 6, &raw_samples), 4)),
        "3 frames; frame 1's raw record says subtype 4 (JPEG-LS) but holds 8x6 uncompressed samples",
        CSQ,
        "2",
    )?;
    let whole = [good.clone(), good.clone(), good.clone()].concat();
    put(
        "csq_truncated_last_frame.csq",
        &whole[..whole.len() - 600],
        "3 JPEG-LS frames; frame 2, the last, cut 600 bytes short inside its camera-info record (2 complete frames)",
        CSQ,
        "2",
    )?;

    // MegaWave.
    let pixels: Vec<u8> = (0..16 * 12).map(|i| (i * 7 % 256) as u8).collect();
    let mut mw = synth::megawave(16, 12, b"photonlab corpus", &pixels);
    mw[2..4].copy_from_slice(&15u16.to_le_bytes());
    put(
        "megawave_comment_off_by_one.img",
        &mw,
        "MegaWave IM 16x12 whose comment-length field says 15 for a 16-byte comment (the rows would be read shifted by one pixel)",
        IMAGE,
        "2",
    )?;

    // Multi-page TIFF.
    let a = ramp16(12);
    let bp: Vec<u16> = a.iter().map(|v| v ^ 0x5555).collect();
    put(
        "two_pages.tiff",
        &synth::tiff(&[synth::tiff_u16_page(4, 3, &a), synth::tiff_u16_page(4, 3, &bp)]),
        "valid 2-page 4x3 16-bit TIFF: refused as a single image (a page must be chosen); a valid frame stream",
        "image input: 2; frame stream: 0",
        "2 (image input), 0 (`nuc video`)",
    )?;

    // A directory of frames mixing 8- and 16-bit.
    put(
        "mixed_depth/frame_000.png",
        &synth::png_grey(
            4,
            3,
            8,
            &ramp16(12).iter().map(|v| v % 256).collect::<Vec<_>>(),
            None,
        ),
        "frame 0 of mixed_depth/: 4x3 8-bit grey",
        FRAMES,
        "2 (as part of mixed_depth/)",
    )?;
    put(
        "mixed_depth/frame_001.png",
        &synth::png_grey(4, 3, 16, &ramp16(12), None),
        "frame 1 of mixed_depth/: 4x3 16-bit grey; the directory is refused at this frame",
        FRAMES,
        "2 (as part of mixed_depth/)",
    )?;

    // Raw.
    put(
        "not_multiple.raw",
        &garbage(250, 7),
        "250 bytes: not a multiple of the 96-byte 8x6:u16le frame (2 frames and 58 bytes)",
        "raw input with `--raw 8x6:u16le` (single image: wrong size; stream: truncated)",
        "2",
    )?;

    // A directory named like an image.
    put(
        "dir.png/README",
        b"dir.png is a directory: a command given it as an image must refuse it.\n",
        "`dir.png` is a directory, not a file (this README only makes git keep it)",
        "image input `dir.png`",
        "2",
    )?;

    // Code files.
    const CODE: &str = "code file (`--code FILE`)";
    let codes: [(&'static str, String, &'static str); 8] = [
        ("code_nan.txt", "1 0 NaN 1\n".into(), "a NaN coefficient"),
        (
            "code_inf.txt",
            "1 0 inf 1\n".into(),
            "an infinite coefficient",
        ),
        (
            "code_1e400.txt",
            "1 0 1e400 1\n".into(),
            "1e400: out of the range of a double",
        ),
        (
            "code_empty.txt",
            String::new(),
            "empty file: no coefficient",
        ),
        (
            "code_only_comments.txt",
            "# a code file\n# with comments only\n".into(),
            "comments only: no coefficient",
        ),
        (
            "code_zeros.txt",
            "0 0 0 0 0\n".into(),
            "all coefficients zero",
        ),
        (
            "code_5000.txt",
            (0..5000)
                .map(|k| if k % 3 == 0 { "1\n" } else { "0\n" })
                .collect(),
            "5000 coefficients: more than the 4096 a code may have",
        ),
        (
            "code_non_numeric.txt",
            "1 0 one 1\n".into(),
            "a word where a number is expected",
        ),
    ];
    for (path, text, wrong) in codes {
        put(path, text.as_bytes(), wrong, CODE, "2")?;
    }

    // Density files.
    const DENSITY: &str = "density file (`design --density file:FILE`)";
    let densities: [(&'static str, &'static str, &'static str, &'static str); 4] = [
        (
            "density_negative.csv",
            "v,weight\n1,1\n2,-0.5\n",
            "a negative weight",
            "2",
        ),
        (
            "density_zero.csv",
            "v,weight\n1,0\n2,0\n",
            "every weight zero: no mass",
            "2",
        ),
        (
            "density_1e308.csv",
            "v,weight\n1,1e308\n2,1e308\n",
            "weights of 1e308 (their sum overflows): valid, weights are relative; the same density as weights 1, 1",
            "0",
        ),
        (
            "density_nan_velocity.csv",
            "v,weight\n1,1\nNaN,1\n",
            "a NaN velocity",
            "2",
        ),
    ];
    for (path, text, wrong, exit) in densities {
        put(path, text.as_bytes(), wrong, DENSITY, exit)?;
    }

    // Valid files that commands must refuse or handle.
    put(
        "valid_16bit.png",
        &synth::png_grey(32, 24, 16, &ramp16(32 * 24), None),
        "valid 32x24 16-bit grey PNG with values up to 65535: outputs must keep 16 bits (not 8-bit saturated)",
        IMAGE,
        "0",
    )?;
    let nan: Vec<f32> = (0..32 * 24)
        .map(|i| {
            if i % 17 == 5 {
                f32::NAN
            } else {
                i as f32 * 0.25
            }
        })
        .collect();
    put(
        "nan.tiff",
        &synth::tiff(&[synth::tiff_f32_page(32, 24, &nan)]),
        "valid 32x24 float TIFF, one pixel in 17 NaN: readable, but `metrics` (and any command that needs finite data) must refuse it",
        IMAGE,
        "2 (`metrics`, and commands that need finite pixels)",
    )?;
    Ok(entries)
}

/// The camera-info record of the `.csq` entries: the bundled T420's calibration, for 8x6
/// frames, written by photonlab's own encoder (the defects are all in the raw record).
fn csq_camera() -> std::io::Result<Vec<u8>> {
    use photonlab_io::flir_meta::{encode_camera_info, CameraInfo};
    use photonlab_io::radiometry::Calibration;
    let info = CameraInfo::from_calibration(Calibration::example_t420(), 8, 6);
    encode_camera_info(&info, false).map_err(|e| std::io::Error::other(e.to_string()))
}

/// The manifest listing `entries`.
pub fn manifest(entries: &[Entry]) -> String {
    let mut s = String::from(
        "# Corpus of bad inputs\n\n\
         Small files that photonlab must refuse cleanly (one stderr line, no panic, no output \
         written), for the integration test that runs every subcommand over them. \
         Exit code 2 means the user's input is at fault.\n\n\
         Generated, never edited by hand: `cargo run -p photonlab-tools --bin \
         make_bad_corpus -- tests/corpus/bad` rewrites this directory, and \
         `crates/photonlab-io/tests/bad_corpus.rs` fails if the committed files differ from \
         what the generator writes.\n\n",
    );
    s.push_str(&format!(
        "The raw entries are meant for `--raw {RAW_SPEC}`. Not committed (too large as text): \
         a density file of 200 001 rows, which a test makes at run time with \
         `\"1 1\\n\".repeat(200_001)` (800 kB; refused: more than 100 000 rows).\n\n"
    ));
    s.push_str("| file | what is wrong | read as | exit |\n|---|---|---|---|\n");
    for e in entries {
        s.push_str(&format!(
            "| `{}` | {} | {} | {} |\n",
            e.path,
            e.wrong.replace('|', "\\|"),
            e.read_as,
            e.exit
        ));
    }
    s
}

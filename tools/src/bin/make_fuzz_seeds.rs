//! Writes the seed corpora of the fuzz targets (`fuzz/`, see `fuzz/README.md`) into the
//! directory given as argument, one sub-directory per target:
//!
//! ```text
//! cargo run -p photonlab-tools --bin make_fuzz_seeds -- fuzz/seeds
//! ```
//!
//! Seeds are small valid files: crops of the bundled assets written by photonlab's own
//! encoders (real compressed PNG/TIFF content), the bundled FLIR and MegaWave files, and
//! hand-built files ([`synth`]). The fuzz scripts add the bad-input corpus
//! (`tests/corpus/bad/`) to them.

#[path = "../../../crates/photonlab-io/tests/support/synth.rs"]
mod synth;

use photonlab_core::{Image, SampleFormat};
use photonlab_io::{encode_image, read_image};
use std::path::{Path, PathBuf};

fn put(root: &Path, target: &str, name: &str, bytes: &[u8]) -> std::io::Result<()> {
    let d = root.join(target);
    std::fs::create_dir_all(&d)?;
    std::fs::write(d.join(name), bytes)
}

fn encode(name: &str, im: &Image, f: SampleFormat) -> Vec<u8> {
    match encode_image(Path::new(name), im, f) {
        Ok(b) => b,
        Err(e) => {
            eprintln!("cannot encode seed {name}: {e}");
            std::process::exit(1);
        }
    }
}

fn main() -> std::io::Result<()> {
    let Some(root) = std::env::args_os().nth(1).map(PathBuf::from) else {
        eprintln!("usage: make_fuzz_seeds DIRECTORY");
        std::process::exit(2);
    };
    let assets = photonlab_tools::assets();
    let load = |rel: &str| -> Image {
        match read_image(&assets.join(rel)) {
            Ok(l) => l.image,
            Err(e) => {
                eprintln!("{e}");
                std::process::exit(1);
            }
        }
    };
    let crop = |im: &Image, w: usize, h: usize| -> Image {
        im.crop(0, 0, w.min(im.width()), h.min(im.height()))
            .unwrap_or_else(|e| {
                eprintln!("{e}");
                std::process::exit(1);
            })
    };
    let colour = crop(&load("images/astronaut.png"), 24, 16);
    let grey = crop(&load("images/camera.png"), 24, 16).to_grey();
    let grey16 = grey.map_planes(|p| p.iter().map(|v| v * 257.0).collect());
    let grey16 = grey16.unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(1);
    });
    let float = grey.map_planes(|p| p.iter().map(|v| v / 255.0 - 0.5).collect());
    let float = float.unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(1);
    });

    // PNG.
    put(
        &root,
        "png",
        "grey8.png",
        &encode("a.png", &grey, SampleFormat::U8),
    )?;
    put(
        &root,
        "png",
        "grey16.png",
        &encode("a.png", &grey16, SampleFormat::U16),
    )?;
    put(
        &root,
        "png",
        "rgb8.png",
        &encode("a.png", &colour, SampleFormat::U8),
    )?;
    let px: Vec<u16> = (0..12).map(|i| i * 5000).collect();
    put(
        &root,
        "png",
        "stored16.png",
        &synth::png_grey(4, 3, 16, &px, None),
    )?;
    // TIFF.
    put(
        &root,
        "tiff",
        "grey8.tiff",
        &encode("a.tiff", &grey, SampleFormat::U8),
    )?;
    put(
        &root,
        "tiff",
        "grey16.tiff",
        &encode("a.tiff", &grey16, SampleFormat::U16),
    )?;
    put(
        &root,
        "tiff",
        "float.tiff",
        &encode("a.tiff", &float, SampleFormat::F32),
    )?;
    put(
        &root,
        "tiff",
        "rgb16.tiff",
        &encode("a.tiff", &colour, SampleFormat::U16),
    )?;
    put(
        &root,
        "tiff",
        "two_pages.tiff",
        &synth::tiff(&[
            synth::tiff_u16_page(4, 3, &px),
            synth::tiff_u16_page(4, 3, &px),
        ]),
    )?;
    // PNM.
    put(
        &root,
        "pnm",
        "grey8.pgm",
        &encode("a.pgm", &grey, SampleFormat::U8),
    )?;
    put(
        &root,
        "pnm",
        "grey16.pgm",
        &encode("a.pgm", &grey16, SampleFormat::U16),
    )?;
    put(
        &root,
        "pnm",
        "rgb8.ppm",
        &encode("a.ppm", &colour, SampleFormat::U8),
    )?;
    put(
        &root,
        "pnm",
        "ascii.pgm",
        b"P2\n3 2\n255\n0 10 20\n30 40 255\n",
    )?;
    put(
        &root,
        "pnm",
        "pam.pam",
        b"P7\nWIDTH 2\nHEIGHT 1\nDEPTH 1\nMAXVAL 255\nTUPLTYPE GRAYSCALE\nENDHDR\n\x01\x02",
    )?;
    // FFF and SEQ.
    let t420 = std::fs::read(assets.join("infrared/flir_t420.fff"))?;
    put(&root, "fff", "flir_t420.fff", &t420)?;
    let small_le = synth::fff(6, 4, &synth::ramp_samples(6, 4, 0), false);
    let small_be = synth::fff(6, 4, &synth::ramp_samples(6, 4, 1), true);
    put(&root, "fff", "small_le.fff", &small_le)?;
    put(&root, "fff", "small_be.fff", &small_be)?;
    put(&root, "seq", "one.seq", &small_le)?;
    put(
        &root,
        "seq",
        "three.seq",
        &[small_le.clone(), small_be, small_le].concat(),
    )?;
    // CSQ: the small committed fixture (the 320x240 one would slow every execution down),
    // and three hand-built 8x6 JPEG-LS frames (the fuzz scripts add the bad corpus' `.csq`
    // files).
    put(
        &root,
        "csq",
        "synthetic_16bit.csq",
        &std::fs::read(assets.join("infrared/synthetic_16bit.csq"))?,
    )?;
    let jls = synth::fff_records(&[(1, 4, &synth::raw_record(8, 6, &synth::JLS_RAMP_8X6))]);
    put(
        &root,
        "csq",
        "small.csq",
        &[jls.clone(), jls.clone(), jls].concat(),
    )?;
    // MegaWave.
    put(
        &root,
        "megawave",
        "megawave_infrared.img",
        &std::fs::read(assets.join("infrared/megawave_infrared.img"))?,
    )?;
    let pixels: Vec<u8> = (0..48).map(|i| (i * 5) as u8).collect();
    put(
        &root,
        "megawave",
        "small.img",
        &synth::megawave(8, 6, b"seed", &pixels),
    )?;
    // Raw: the spec on the first line for the spec parser, the samples after it.
    let mut raw = b"8x6:u16le\n".to_vec();
    raw.extend((0..48u16).flat_map(|v| (v * 1000).to_le_bytes()));
    put(&root, "raw", "u16le.raw", &raw)?;
    put(
        &root,
        "raw",
        "f32.raw",
        &[b"3x2:f32le\n".as_slice(), &[0u8; 24]].concat(),
    )?;
    // Text inputs.
    for (name, text) in [
        ("agrawal.txt", "1,0,1,0,0,0,0,1,1,1,0,0,0,0,0,1,0,1\n"),
        (
            "floats.txt",
            "# random code\n0.5491 -0.4903; 0.9568\t−0.2\n3e-1\n",
        ),
        ("inline.txt", "1 0 1 1"),
    ] {
        put(&root, "code_text", name, text.as_bytes())?;
    }
    for (name, text) in [
        ("header.csv", "v,weight\n# still\n0, 2\n-1.5 1\n1.5;1\n"),
        ("plain.csv", "1 1\n2 0.5\n−3 0.25\n"),
    ] {
        put(&root, "density_text", name, text.as_bytes())?;
    }
    println!("wrote seeds to {}", root.display());
    Ok(())
}

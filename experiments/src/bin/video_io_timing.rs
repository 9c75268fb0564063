//! Times the pieces of the video pipeline on a sequence, per frame: read, MIRE at s = 1,
//! quantile knots, the temporal specification, write (to the temporary directory).
//!
//! `cargo run --release -p photonlab-experiments --bin video_io_timing -- [SEQ.tiff]` (default:
//! `seq.tiff` in the temporary directory, e.g. written by `photonlab-tools --bin
//! video_sequence`)
use photonlab_core::SampleFormat;
use photonlab_io::stream::{FrameSink, FrameSource};
use photonlab_io::DecodeLimits;
use photonlab_nuc::video::{quantile_knots, specify_by_knots};
use photonlab_nuc::{mire, MireConfig, Scale};
use std::path::PathBuf;
use std::time::Instant;

const USAGE: &str = "usage: video_io_timing [SEQ.tiff]";

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = photonlab_experiments::args(USAGE)
        .into_iter()
        .next()
        .map_or_else(|| std::env::temp_dir().join("seq.tiff"), PathBuf::from);
    let t = Instant::now();
    let frames: Vec<_> =
        FrameSource::open(&path, None, DecodeLimits::default())?.collect::<Result<Vec<_>, _>>()?;
    let n = frames.len() as f64;
    println!("read   {:.2} ms/frame", t.elapsed().as_secs_f64() * 1e3 / n);
    let t = Instant::now();
    let cfg = MireConfig {
        scale: Scale::Fixed(1.0),
        ..Default::default()
    };
    let out: Vec<_> = frames
        .iter()
        .map(|f| mire(&f.image, &cfg).map(|r| r.image))
        .collect::<Result<_, _>>()?;
    println!(
        "mire s=1 {:.2} ms/frame",
        t.elapsed().as_secs_f64() * 1e3 / n
    );
    let t = Instant::now();
    for f in &out {
        std::hint::black_box(quantile_knots(f.plane(0)));
    }
    println!("knots  {:.2} ms/frame", t.elapsed().as_secs_f64() * 1e3 / n);
    // The temporal step: each frame specified onto the knots of its successor.
    let knots: Vec<Vec<f32>> = out.iter().map(|f| quantile_knots(f.plane(0))).collect();
    let mut planes: Vec<Vec<f32>> = out.iter().map(|f| f.plane(0).to_vec()).collect();
    let t = Instant::now();
    for (i, p) in planes.iter_mut().enumerate() {
        specify_by_knots(p, &knots[i], &knots[(i + 1) % knots.len()]);
    }
    println!(
        "specify {:.2} ms/frame",
        t.elapsed().as_secs_f64() * 1e3 / n
    );
    std::hint::black_box(&planes);
    let t = Instant::now();
    let mut sink = FrameSink::create(
        &std::env::temp_dir().join("seq_timing_out.tiff"),
        SampleFormat::U16,
        "tiff",
    )?;
    for f in &out {
        sink.push(f)?;
    }
    sink.finish()?;
    println!("write  {:.2} ms/frame", t.elapsed().as_secs_f64() * 1e3 / n);
    Ok(())
}

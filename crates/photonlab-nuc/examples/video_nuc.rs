//! Video NUC on a stream, through the public API only: a simulated infrared sequence (the
//! bundled camera image panning under drifting column gains and offsets, a flickering global
//! gain and noise) pushed frame by frame into a `VideoCorrector` (MIRE on each frame, thesis
//! Part II §4.3, then the temporal midway over ±W frames against the flicker), the last W
//! frames flushed by `finish`; RMSE^CI against the clean frames before and after.
//!
//! `cargo run --release -p photonlab-nuc --example video_nuc [FRAMES] [WINDOW]` (default 40, 8).

use photonlab_core::metrics::rmse_ci;
use photonlab_io::read_image;
use photonlab_nuc::video::{simulate_sequence, VideoConfig, VideoCorrector};
use std::error::Error;
use std::path::Path;

fn main() -> Result<(), Box<dyn Error>> {
    let mut args = std::env::args().skip(1);
    let frames: usize = args.next().map_or(Ok(40), |s| s.parse())?;
    let window: usize = args.next().map_or(Ok(8), |s| s.parse())?;
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/images/camera.png");
    let scene = read_image(&path)?.image.to_grey();
    let (corrupted, clean) = simulate_sequence(&scene, None, frames, 256, 256, None, 7)?;

    let mut corrector = VideoCorrector::new(VideoConfig {
        window,
        ..VideoConfig::default()
    })?;
    let mut corrected = Vec::with_capacity(frames);
    for frame in &corrupted {
        // A frame leaves once the W frames after it have arrived (none with `causal: true`).
        corrected.extend(corrector.push(frame)?);
    }
    corrected.extend(corrector.finish()?);

    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let before: Vec<f64> = (0..frames)
        .map(|k| rmse_ci(&clean[k], &corrupted[k], 0))
        .collect::<Result<_, _>>()?;
    let after: Vec<f64> = corrected
        .iter()
        .map(|f| rmse_ci(&clean[f.index], &f.image, 0))
        .collect::<Result<_, _>>()?;
    println!("{frames} frames 256x256, window W = {window}");
    println!(
        "RMSE^CI to the clean frames: input {:.3}, corrected {:.3} (scale s* of frame 0: {})",
        mean(&before),
        mean(&after),
        corrected[0].s
    );
    Ok(())
}

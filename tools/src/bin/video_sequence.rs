//! Writes a synthetic infrared sequence (16-bit multi-page TIFF) for the video NUC benchmark:
//! `cargo run --release -p photonlab-tools --bin video_sequence -- OUT.tiff FRAMES WIDTH HEIGHT`
//! (defaults: sequence.tiff, 100 frames, 640x512).

use photonlab_core::{Image, SampleFormat};
use photonlab_io::read_image;
use photonlab_io::stream::FrameSink;
use photonlab_nuc::video::simulate_sequence;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let out = PathBuf::from(args.get(1).map_or("sequence.tiff", String::as_str));
    let frames: usize = args.get(2).map_or(Ok(100), |s| s.parse())?;
    let width: usize = args.get(3).map_or(Ok(640), |s| s.parse())?;
    let height: usize = args.get(4).map_or(Ok(512), |s| s.parse())?;
    let camera = read_image(&photonlab_tools::assets().join("images/camera.png"))?.image;
    // A scene wide enough for the pan: the camera image and its mirror image side by side,
    // repeated, scaled into 14-bit-like counts.
    let (cw, ch) = (camera.width(), camera.height());
    let sw = width + frames / 2 + 1;
    let sh = height.max(ch);
    let scene: Vec<f32> = (0..sw * sh)
        .map(|i| {
            let (x, y) = (i % sw, (i / sw) % ch);
            let period = 2 * cw;
            let xm = x % period;
            let xs = if xm < cw { xm } else { period - 1 - xm };
            camera.plane(0)[y * cw + xs]
        })
        .collect();
    let scene = Image::grey(sw, sh, scene)?;
    let (corrupted, _) = simulate_sequence(&scene, None, frames, width, height, None, 7)?;
    let mut sink = FrameSink::create(&out, SampleFormat::U16, "tiff")?;
    for f in &corrupted {
        // Counts around 8000 ± 4000, as a 14-bit microbolometer delivers.
        let counts = f.map_planes(|p| p.iter().map(|v| 4000.0 + 32.0 * v).collect())?;
        sink.push(&counts)?;
    }
    sink.finish()?;
    Ok(())
}

//! MIRE (thesis Part II §4.3) on a bundled infrared frame with the public API only: reads the
//! frame, runs the automatic scale scan, prints the chosen scale s* (least TV-line) with the
//! TV-line before and after, and the scan itself.
//!
//! ```text
//! cargo run --release -p photonlab-nuc --example mire_frame [FRAME] [columns|rows]
//! ```
//!
//! Without arguments it corrects the FLIR T420 frame (`assets/infrared/flir_t420.fff`, column
//! stripes) and then the MegaWave frame (`assets/infrared/megawave_infrared.img`, row stripes).

use photonlab_io::read_image;
use photonlab_nuc::{mire, tv_line, Axis, MireConfig};
use std::path::{Path, PathBuf};

fn correct(path: &Path, axis: Axis) -> Result<(), Box<dyn std::error::Error>> {
    let frame = read_image(path)?.image;
    let r = mire(
        &frame,
        &MireConfig {
            axis,
            ..MireConfig::default()
        },
    )?;
    let (before, after) = (r.tv_before, r.tv_after);
    // TV-line (§4.3, the criterion of the scan) measured again with the public function: the
    // scan's own figures must be the TV-line of the input and of the output.
    let (tv_in, tv_out) = (tv_line(&frame, axis), tv_line(&r.image, axis));
    if (tv_in - before).abs() > 1e-6 * before || (tv_out - after).abs() > 1e-6 * before {
        return Err(format!("TV-line mismatch: {tv_in} / {tv_out} vs {before} / {after}").into());
    }
    println!(
        "{}: {}x{}, stripes along {axis}: s* = {}, TV-line {:.1} -> {:.1} ({:.1}% lower)",
        path.display(),
        r.width,
        r.height,
        r.s_star,
        before,
        after,
        100.0 * (1.0 - after / before)
    );
    let scan: Vec<String> = r
        .tv_by_s
        .iter()
        .map(|&(s, tv)| format!("{s}:{tv:.0}"))
        .collect();
    println!("  scan (s:TV-line) {}", scan.join(" "));
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let assets = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/infrared");
    let mut args = std::env::args().skip(1);
    match args.next() {
        Some(path) => {
            let axis: Axis = args.next().as_deref().unwrap_or("columns").parse()?;
            correct(Path::new(&path), axis)
        }
        None => {
            correct(&assets.join("flir_t420.fff"), Axis::Columns)?;
            correct(&assets.join("megawave_infrared.img"), Axis::Rows)
        }
    }
}

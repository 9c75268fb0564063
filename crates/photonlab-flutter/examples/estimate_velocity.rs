//! Velocity estimation from one coded image, through the public API only: a simulated
//! acquisition of a bundled image moving at v through the Agrawal code, then
//! `estimate_motion` reads the blur axis, the speed and its sign off that image alone (thesis
//! ch. VIII §4: the code's oscillations vanish from the log-spectrum only at the true v).
//!
//! `cargo run --release -p photonlab-flutter --example estimate_velocity [velocity] [rows|columns]`
//! (default: v = -1.3 along the columns, on assets/images/camera.png).

use photonlab_flutter::estimate::{estimate_motion, EstimateOptions};
use photonlab_flutter::simulate::{simulate, SimulationConfig};
use photonlab_flutter::{BuiltinCode, Direction};
use photonlab_io::read_image;
use std::error::Error;
use std::path::Path;

fn main() -> Result<(), Box<dyn Error>> {
    let mut args = std::env::args().skip(1);
    let velocity: f64 = args.next().map_or(Ok(-1.3), |s| s.parse())?;
    let direction: Direction = args.next().as_deref().unwrap_or("columns").parse()?;
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/images/camera.png");
    let scene = read_image(&path)?.image;

    let code = BuiltinCode::Agrawal.code(1.0)?;
    let cfg = SimulationConfig::new(code.clone(), velocity)
        .with_direction(direction)
        .with_seed(1);
    let acquired = simulate(&scene, &cfg)?.acquired;

    // Neither the axis nor the sign is given: both are read off the image.
    let m = estimate_motion(&acquired, &code, EstimateOptions::default(), None)?;
    println!("true motion: v = {velocity} along the {}", direction.name());
    println!(
        "estimated:   v = {:.4} along the {} (|v| spread {:.4} over {} lines, contrast {:.3}, sign {})",
        m.velocity,
        m.direction.name(),
        m.speed.spread,
        m.speed.lines_used,
        m.contrast,
        if m.sign_determined { "determined" } else { "undetermined" }
    );
    Ok(())
}

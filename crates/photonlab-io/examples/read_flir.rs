//! Reads the bundled FLIR T420 radiometric frame with the public API only and prints what a
//! thermal camera stores: the frame, its radiometric calibration (Planck constants and object
//! parameters, the FLIR model of `radiometry`) and a few temperatures.
//!
//! ```text
//! cargo run --release -p photonlab-io --example read_flir [FILE.fff|FILE.jpg]
//! ```

use photonlab_io::flir::read_flir;
use photonlab_io::radiometry::{TemperatureOptions, TemperatureUnit};
use std::path::PathBuf;

fn main() -> Result<(), photonlab_core::CoreError> {
    let path = std::env::args_os().nth(1).map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/infrared/flir_t420.fff"),
        PathBuf::from,
    );
    let file = read_flir(&path)?;
    let (w, h) = (file.counts.width(), file.counts.height());
    let (lo, hi) = file.counts.min_max();
    println!("{}: {w}x{h} raw counts in {lo} .. {hi}", path.display());
    if let Some(camera) = &file.metadata.camera {
        println!(
            "camera {}, lens {}",
            camera.camera_model.as_deref().unwrap_or("-"),
            camera.lens_model.as_deref().unwrap_or("-")
        );
    }

    let cal = file.calibration()?;
    println!(
        "Planck R1 {} R2 {} B {} F {} O {}",
        cal.planck_r1, cal.planck_r2, cal.planck_b, cal.planck_f, cal.planck_o
    );
    println!(
        "emissivity {}, distance {} m, reflected {} C, atmosphere {} C, humidity {}",
        cal.emissivity,
        cal.object_distance,
        cal.reflected_temperature,
        cal.atmospheric_temperature,
        cal.relative_humidity
    );

    // The file's own object parameters, in degrees Celsius.
    let t = file.temperatures(&TemperatureOptions::default())?;
    let (cx, cy) = (w / 2, h / 2);
    let (tmin, tmax) = t.finite_range().unwrap_or((f32::NAN, f32::NAN));
    println!(
        "temperature at the centre ({cx}, {cy}): {:.3} C (counts {}); frame {:.3} .. {:.3} C, {} undefined pixels",
        t.image.get(0, cx, cy),
        file.counts.get(0, cx, cy),
        tmin,
        tmax,
        t.undefined_pixels
    );

    // The same centre pixel with an override: a less emissive object reads hotter.
    let opts = TemperatureOptions {
        emissivity: Some(0.8),
        unit: TemperatureUnit::Kelvin,
        ..TemperatureOptions::default()
    };
    let k = file.temperatures(&opts)?;
    println!(
        "with emissivity 0.8: {:.3} K at the centre (overridden: {})",
        k.image.get(0, cx, cy),
        k.parameters.overridden.join(", ")
    );
    Ok(())
}

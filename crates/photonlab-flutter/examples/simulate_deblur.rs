//! A flutter-shutter acquisition of a bundled image and its restoration, through the public
//! API only: exact Poisson photons through the Agrawal code at v = 1 (thesis ch. VIII §1),
//! then `deblur` of the acquisition as a camera would deliver it (divided by `∫α`), and the
//! RMSE of the restoration against the landscape beside the theory's photon-noise RMSE
//! (Thm III.1.3).
//!
//! `cargo run --release -p photonlab-flutter --example simulate_deblur [image] [code]`
//! (default: assets/images/camera.png and agrawal).

use photonlab_core::metrics;
use photonlab_flutter::simulate::{evaluate, simulate, SimulationConfig};
use photonlab_flutter::{acquired_view, deblur, resolve_code, DeblurConfig};
use photonlab_io::read_image;
use std::error::Error;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn Error>> {
    let mut args = std::env::args().skip(1);
    let image = args.next().map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/images/camera.png"),
        PathBuf::from,
    );
    let code = resolve_code(args.next().as_deref().unwrap_or("agrawal"), 1.0)?;
    let landscape = read_image(&image)?.image;
    let velocity = 1.0;

    // 1. The acquisition (and the simulator's own restoration, to compare with).
    let cfg = SimulationConfig::new(code.code.clone(), velocity).with_seed(1);
    let sim = simulate(&landscape, &cfg)?;
    let m = evaluate(&sim, &cfg)?;

    // 2. Deblur the acquisition as delivered: in landscape units (divided by ∫α).
    let view = acquired_view(&sim.acquired, &code.code)?;
    let restored = deblur(&view, &DeblurConfig::new(code.code.clone(), velocity))?;
    // The restoration is the valid window: the landscape without the margin on each side.
    let margin = restored.margin;
    let truth = landscape.crop(
        margin,
        0,
        landscape.width() - 2 * margin,
        landscape.height(),
    )?;
    let rmse = metrics::rmse(&truth, &restored.image, 0)?;

    println!(
        "{} ({}x{}), code {} at v = {velocity}, SNR {}",
        image.display(),
        landscape.width(),
        landscape.height(),
        code.name,
        cfg.snr
    );
    println!("deblur: {margin} px cropped on each side, RMSE {rmse:.3} grey levels");
    println!(
        "simulator on its measured interior: RMSE {:.3}, photon noise {:.3}, theory {:.3} (Thm III.1.3)",
        m.rmse, m.noise_rmse, m.predicted_rmse
    );
    Ok(())
}

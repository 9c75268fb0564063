//! A flutter-shutter code designed for a velocity density, through the public API only: the
//! best snapshot on average for ρ (thesis VII §3), the optimal numerical code of 52 slots at
//! exposure factor c (`L Δt = c Δt*`, Cor VII.1.2 and ch. VII), and its average gain and risk
//! over that snapshot (VIII.2–VIII.3), beside the Agrawal code on the same slots.
//!
//! `cargo run --release -p photonlab-flutter --example design_code [gaussian|uniform] [c]`
//! (default: the truncated Gaussian σ = 1/4 of Table VIII.A.2, c = 5).

use photonlab_flutter::{
    design, evaluate, BuiltinCode, Constraint, DesignConfig, ShutterKind, VelocityDensity,
};
use std::error::Error;

fn main() -> Result<(), Box<dyn Error>> {
    let mut args = std::env::args().skip(1);
    let density = match args.next().as_deref().unwrap_or("gaussian") {
        "gaussian" => VelocityDensity::gaussian(0.25)?,
        "uniform" => VelocityDensity::uniform(1.0)?,
        other => return Err(format!("unknown density {other}: gaussian or uniform").into()),
    };
    let c: f64 = args.next().map_or(Ok(5.0), |s| s.parse())?;

    let config = DesignConfig {
        length: 52,
        exposure_factor: c,
        constraint: Constraint::Numerical,
        seed: 0,
    };
    let d = design(&density, &config)?;
    let snap = &d.snapshot;
    println!(
        "best snapshot on average: blur v_max dt* = {:.4} px, dt* = {:.4}",
        snap.best_blur_on_average, snap.best_exposure
    );
    println!(
        "designed code: {} slots of dt = {:.4} (c = {c})",
        d.length, d.dt
    );
    let taps: Vec<String> = d.code.coeffs().iter().map(|a| format!("{a:.3}")).collect();
    println!("  taps {}", taps.join(" "));
    let show = |name: &str, p: &photonlab_flutter::Performance| {
        println!(
            "{name:<9} average gain {:.4}, risk {:.4}, expected-noise gain {:.4}",
            p.average_gain, p.risk, p.expected_noise_gain
        )
    };
    show("designed", &d.performance);
    // The Agrawal code on the same 52 slots: a code designed for no particular density.
    let agrawal = BuiltinCode::Agrawal.code(d.dt)?;
    show(
        "agrawal",
        &evaluate(&agrawal, ShutterKind::Numerical, &density, snap)?,
    );
    Ok(())
}

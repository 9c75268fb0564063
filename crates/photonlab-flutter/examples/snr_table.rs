//! The SNR table of the built-in codes at one velocity, through the public API only: for each
//! code of the thesis (ch. VIII §1.9), whether `α̂(vξ)` vanishes on the band, `min |α̂|`, and
//! the gain `√(N*_snapshot / N(α, v))` against the best snapshot (Thm III.1.3 for the
//! numerical shutter, Thm IV.1.2 for the analog one; Thm V.1.2 for the snapshot).
//!
//! `cargo run --release -p photonlab-flutter --example snr_table [velocity]` (default 1).

use photonlab_flutter::{snr_report, BuiltinCode, ShutterKind};
use std::error::Error;

fn main() -> Result<(), Box<dyn Error>> {
    let velocity: f64 = match std::env::args().nth(1) {
        Some(v) => v.parse()?,
        None => 1.0,
    };
    // Δt = 1/|v|: the thesis' tables use |v|Δt = 1 (one pixel of blur per slot).
    let dt = 1.0 / velocity.abs();
    println!("v = {velocity}, dt = {dt} (|v| dt = 1)");
    println!(
        "{:<14} {:>10} {:>12} {:>14} {:>12}",
        "code", "invertible", "min |α̂|", "gain (num.)", "gain (analog)"
    );
    for b in BuiltinCode::ALL {
        let code = b.code(dt)?;
        let numerical = snr_report(&code, velocity, ShutterKind::Numerical)?;
        // The analog shutter needs gains in [0, 1]; the others have no analog figure.
        let analog = snr_report(&code, velocity, ShutterKind::Analog)
            .ok()
            .and_then(|r| r.gain_vs_best_snapshot);
        let show = |g: Option<f64>| g.map_or_else(|| "-".to_string(), |g| format!("{g:.4}"));
        println!(
            "{:<14} {:>10} {:>12.3e} {:>14} {:>12}",
            b.name(),
            numerical.invertible,
            numerical.min_abs_ft,
            show(numerical.gain_vs_best_snapshot),
            show(analog)
        );
    }
    Ok(())
}

//! `photonlab mip-camera`: a motion-invariant camera as an analog flutter shutter (Thm V.2.1).

use crate::common::{closed, open_closed, DURATION, MAX_SPEED, VELOCITY};
use crate::error::CliResult;
use crate::print::{opt, print_json};
use photonlab_flutter::{mip_camera_report, MipCamera};

/// `photonlab mip-camera`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  photonlab mip-camera --accel 1 --exposure 1 --velocity 1
  photonlab mip-camera --accel 10 --exposure 1 --velocity 1 --json
  photonlab mip-camera --accel 2 --exposure 3 --reference-velocity 1")]
pub struct MipCameraArgs {
    /// Camera acceleration a, pixels per time unit squared, 0 < |a| <= 1e6.
    #[arg(long, value_parser = VELOCITY)]
    pub accel: f64,
    /// Exposure time T, in (0, 1e6] time units.
    #[arg(long, value_parser = DURATION)]
    pub exposure: f64,
    /// Landscape velocity v at mid-exposure, pixels per time unit, |v| <= 1e6.
    #[arg(long, default_value_t = 0.0, value_parser = closed(-MAX_SPEED, MAX_SPEED))]
    pub velocity: f64,
    /// Speed the best snapshot is tuned for, in (0, 1e6] [default: |v|, or 1 when v = 0].
    #[arg(long, value_parser = open_closed(0.0, MAX_SPEED))]
    pub reference_velocity: Option<f64>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs `photonlab mip-camera`.
pub fn run(a: MipCameraArgs) -> CliResult {
    let cam = MipCamera::new(a.accel, a.exposure, a.velocity)?;
    let reference = a.reference_velocity.unwrap_or(if a.velocity != 0.0 {
        a.velocity.abs()
    } else {
        1.0
    });
    let r = mip_camera_report(&cam, reference)?;
    if a.json {
        return print_json(&r);
    }
    println!(
        "motion-invariant camera: a = {}, T = {}, v = {} (kernel of p(t) = a t^2/2 + v t)",
        cam.accel, cam.exposure, cam.velocity
    );
    println!(
        "  min |K_hat(xi)| on [-pi, pi] = {:.6e}: {}",
        r.min_abs_ft,
        if r.invertible {
            "invertible"
        } else {
            "NOT invertible"
        }
    );
    println!(
        "  noise integral (analog, ||K||_1 = T) = {}",
        opt(r.noise_integral, 6)
    );
    println!(
        "  gain vs best snapshot at |v| = {}: {}",
        r.reference_velocity,
        opt(r.gain_vs_best_snapshot, 4)
    );
    Ok(())
}

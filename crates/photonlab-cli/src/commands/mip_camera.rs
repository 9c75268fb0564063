//! `photonlab mip-camera`: a motion-invariant camera as an analog flutter shutter (Thm V.2.1).

use crate::args::MipCameraArgs;
use crate::error::CliResult;
use crate::output::{opt, print_json};
use photonlab_flutter::{mip_camera_report, MipCamera};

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

//! The snapshot blur sweep of Fig. V.A.2: simulated snapshots of increasing exposure,
//! restored and measured against the closed-form noise `E(b)` of [`crate::theory::snapshot`].

use crate::camera::deconvolve::{Boundary, Filter};
use crate::camera::simulate::{evaluate, simulate, Direction, SimulationConfig};
use crate::code::spectrum::check_velocity;
use crate::code::Code;
use crate::error::{FlutterError, Result};
use crate::theory::snapshot::{snapshot_noise_at_unit_speed, MAX_SWEEP_POINTS};
use crate::theory::snr::ShutterKind;

/// One blur of a [`snapshot_blur_sweep`].
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct BlurSweepPoint {
    /// The blur `b = |v|Δt` in pixels.
    pub blur: f64,
    /// `E(b)` ([`snapshot_noise_at_unit_speed`]).
    pub noise_at_unit_speed: f64,
    /// The theory's RMSE of the restored snapshot (Thm III.1.3, `N = |v| E(b)`).
    pub predicted_rmse: f64,
    /// The measured RMSE of the restoration against the landscape.
    pub rmse: f64,
    /// The measured photon noise (restored noisy − restored noiseless).
    pub noise_rmse: f64,
    /// The measured deterministic error (restored noiseless − landscape).
    pub bias_rmse: f64,
}

/// The snapshot blur sweep of Fig. V.A.2 on an image: at each blur `b`, a snapshot of
/// exposure `Δt = b/|v|` (the one-slot code) is simulated at `velocity` and SNR `snr`
/// (photon noise seeded by `seed`, the same seed at every blur) and deconvolved (inverse
/// filter, mirror boundary: the snapshot's kernel is even, so the mirror extension adds no
/// bias); the measured RMSE is reported beside `E(b)` and the theory's RMSE. A longer
/// exposure gathers more photons but blurs more: the measured RMSE follows `√E(b)` and is
/// least near b* ≈ 1.09 px (Thm V.1.2).
///
/// ```
/// use photonlab_core::Image;
/// use photonlab_flutter::snapshot_blur_sweep;
/// let scene = Image::grey(64, 4, (0..64 * 4).map(|i| 100.0 + (i % 9) as f32).collect())?;
/// let sweep = snapshot_blur_sweep(&scene, &[0.5, 1.0], 1.0, 100.0, 3)?;
/// assert_eq!(sweep.len(), 2);
/// // The theory's RMSE follows √E(b): a 1 px blur costs less noise than 0.5 px here.
/// assert!(sweep[1].predicted_rmse < sweep[0].predicted_rmse);
/// assert!(sweep.iter().all(|p| p.noise_rmse > 0.0));
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn snapshot_blur_sweep(
    u: &photonlab_core::Image,
    blurs: &[f64],
    velocity: f64,
    snr: f64,
    seed: u64,
) -> Result<Vec<BlurSweepPoint>> {
    check_velocity(velocity)?;
    if blurs.is_empty() || blurs.len() > MAX_SWEEP_POINTS {
        return Err(FlutterError::param(
            "points",
            format!("{} blurs: a sweep has 1 to {MAX_SWEEP_POINTS}", blurs.len()),
        ));
    }
    blurs
        .iter()
        .map(|&b| {
            let e = snapshot_noise_at_unit_speed(b)?;
            let cfg = SimulationConfig {
                code: Code::new(vec![1.0], b / velocity.abs())?,
                velocity,
                kind: ShutterKind::Numerical,
                snr,
                seed,
                direction: Direction::Rows,
                boundary: Boundary::Mirror,
                filter: Filter::Inverse,
                margin: None,
                interior: None,
            };
            let m = evaluate(&simulate(u, &cfg)?, &cfg)?;
            Ok(BlurSweepPoint {
                blur: b,
                noise_at_unit_speed: e,
                predicted_rmse: m.predicted_rmse,
                rmse: m.rmse,
                noise_rmse: m.noise_rmse,
                bias_rmse: m.bias_rmse,
            })
        })
        .collect()
}

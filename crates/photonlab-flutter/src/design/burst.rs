//! The strategies the thesis compares the flutter shutter with, beside the codes: the still
//! scene (Thm II.5.1), the registered burst of short exposures (multi-image fusion,
//! Thm II.7.1) and, for a still background with a moving fraction `ρ = (1-ε)δ_0 + εδ_{v_0}`,
//! the flutter shutter against the burst (ch. VII §1). Noise integrals are per unit `‖u‖₁`
//! as everywhere in the crate (`SNR ∝ 1/√N`, II.9).

use crate::code::Code;
use crate::design::optimal::{design, Constraint, Design, DesignConfig};
use crate::error::{FlutterError, Result};
use crate::theory::density::VelocityDensity;
use crate::theory::evaluation::{
    best_snapshot_on_average, efficiency_at, Performance, SnapshotOnAverage,
};
use crate::theory::snapshot::{best_snapshot, snapshot_noise};
use crate::theory::snr::{check_analog, noise_factor, ShutterKind};
use photonlab_core::number::Num;
use std::f64::consts::PI;

// ---------------------------------------------------------------------------------------
// Still scene (Thm II.5.1)
// ---------------------------------------------------------------------------------------

/// A code photographing a still scene, `v = 0` (Thm II.5.1, ch. III §1.1).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct StillSceneReport {
    /// Numerical or analog.
    pub kind: ShutterKind,
    /// The exposure span `L Δt`.
    pub exposure: f64,
    /// `α̂(0) = Δt Σ α_k`: the light kept, in time units.
    pub alpha_hat_zero: f64,
    /// `N(α, 0) = 2π ‖α‖² / |α̂(0)|²`; `None` when `Σ α_k = 0` (the code cancels a still
    /// scene: nothing can be recovered).
    pub noise_integral: Option<f64>,
    /// The pixel SNR divided by `√u(x)`: `√(Δt (Σα)²/Σα²)` (numerical) or `√(Δt Σα)`
    /// (analog); `None` when `Σ α_k = 0`.
    pub snr_per_sqrt_intensity: Option<f64>,
    /// The same for the accumulation of the same exposure, `√(L Δt)` (Thm II.5.1).
    pub accumulation_snr_per_sqrt_intensity: f64,
    /// `snr / accumulation snr ≤ 1` (Jensen, ch. III §1.1: a code can only lose light on a
    /// still scene); `None` when `Σ α_k = 0`.
    pub gain_vs_accumulation: Option<f64>,
    /// The best snapshot's exposure: always `None`, it is unbounded at `v = 0` (the
    /// snapshot noise `2π/Δt` decreases with `Δt` without limit, Thm II.5.1).
    pub best_snapshot_exposure: Option<f64>,
    /// The gain over the best snapshot: always `None` (undefined at `v = 0`).
    pub gain_vs_best_snapshot: Option<f64>,
}

/// The still-scene figures of a code. Analog use of a code outside `[0, 1]` is refused, as
/// for moving scenes.
///
/// A code at `v = 0` (ch. III §1.1, the `v → 0` limit of Thm III.1.3 / IV.1.2) has
/// `N(α, 0) = 2π ‖α‖² / |α̂(0)|²`, `α̂(0) = Δt Σα_k`; its pixel SNR is
/// `√(u Δt (Σα_k)² / Σα_k²)` (numerical) or `√(u Δt Σα_k)` (analog), against `√(u L Δt)` for
/// the accumulation of the same exposure `LΔt` (Thm II.5.1); the ratio of spectral-averaged
/// SNRs (II.9) is the same number. The snapshot noise `2π/Δt` decreases without bound as `Δt`
/// grows: the best snapshot's exposure is unbounded and every gain over it undefined.
///
/// ```
/// use photonlab_flutter::{still_scene_report, BuiltinCode, ShutterKind};
/// // A still scene: the accumulation of the same exposure is best (Thm II.5.1); the Agrawal
/// // code keeps 26 of 52 slots, so its SNR is √(26/52) of it.
/// let r = still_scene_report(&BuiltinCode::Agrawal.code(1.0)?, ShutterKind::Numerical)?;
/// assert!((r.accumulation_snr_per_sqrt_intensity - 52f64.sqrt()).abs() < 1e-12);
/// assert!((r.gain_vs_accumulation.unwrap() - 0.5f64.sqrt()).abs() < 1e-12);
/// assert_eq!(r.gain_vs_best_snapshot, None);
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn still_scene_report(code: &Code, kind: ShutterKind) -> Result<StillSceneReport> {
    if kind == ShutterKind::Analog {
        check_analog(code)?;
    }
    let dt = code.dt();
    let sum: f64 = code.coeffs().iter().sum();
    let a0 = dt * sum;
    let exposure = dt * code.len() as f64;
    let acc = exposure.sqrt();
    let norm = noise_factor(code, kind);
    // A sum cancelled to rounding level is a zero of α̂(0).
    let scale = dt * code.coeffs().iter().map(|a| a.abs()).sum::<f64>();
    let defined = a0.abs() > 1e-12 * scale;
    let (noise, snr) = if defined {
        let snr = match kind {
            ShutterKind::Numerical => (a0 * a0 / norm).sqrt(),
            ShutterKind::Analog => a0.sqrt(),
        };
        (Some(2.0 * PI * norm / (a0 * a0)), Some(snr))
    } else {
        (None, None)
    };
    Ok(StillSceneReport {
        kind,
        exposure,
        alpha_hat_zero: a0,
        noise_integral: noise,
        snr_per_sqrt_intensity: snr,
        accumulation_snr_per_sqrt_intensity: acc,
        gain_vs_accumulation: snr.map(|s| s / acc),
        best_snapshot_exposure: None,
        gain_vs_best_snapshot: None,
    })
}

// ---------------------------------------------------------------------------------------
// Burst (Thm II.7.1)
// ---------------------------------------------------------------------------------------

/// The largest burst accepted (a guard, not a theoretical limit).
pub const MAX_FRAMES: usize = 1 << 20;

/// A burst of `frames` registered exposures of `frame_exposure` each (Thm II.7.1).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Burst {
    frames: usize,
    frame_exposure: f64,
}

impl Burst {
    /// Checks `1 ≤ frames ≤ MAX_FRAMES` and a finite positive frame exposure.
    ///
    /// ```
    /// use photonlab_flutter::Burst;
    /// let b = Burst::new(4, 0.25)?;
    /// assert_eq!((b.frames(), b.frame_exposure()), (4, 0.25));
    /// assert!(Burst::new(0, 0.25).is_err());
    /// assert!(Burst::new(4, -1.0).is_err());
    /// # Ok::<(), photonlab_flutter::FlutterError>(())
    /// ```
    pub fn new(frames: usize, frame_exposure: f64) -> Result<Self> {
        if frames == 0 || frames > MAX_FRAMES {
            return Err(FlutterError::param(
                "frames",
                format!("a burst has 1..={MAX_FRAMES} frames, got {frames}"),
            ));
        }
        if !(frame_exposure.is_finite() && frame_exposure > 0.0) {
            return Err(FlutterError::param(
                "frame_exposure",
                format!(
                    "must be a finite positive time, got {frame_exposure}",
                    frame_exposure = Num(frame_exposure)
                ),
            ));
        }
        Ok(Burst {
            frames,
            frame_exposure,
        })
    }

    /// The burst whose frames are each the best snapshot at `velocity` (Thm V.1.2): the one
    /// of Thm II.7.1, `√L` over the best snapshot.
    ///
    /// ```
    /// use photonlab_flutter::{best_snapshot, Burst};
    /// let b = Burst::best_for(4, 2.0)?;
    /// assert_eq!(b.frames(), 4);
    /// assert_eq!(b.frame_exposure(), best_snapshot(2.0)?.best_exposure);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn best_for(frames: usize, velocity: f64) -> Result<Self> {
        Burst::new(frames, best_snapshot(velocity)?.best_exposure)
    }

    /// `L`.
    ///
    /// ```
    /// use photonlab_flutter::Burst;
    /// assert_eq!(Burst::new(3, 0.5)?.frames(), 3);
    /// assert!(Burst::new(0, 0.5).is_err()); // at least one frame
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// `Δt_f`.
    ///
    /// ```
    /// use photonlab_flutter::Burst;
    /// assert_eq!(Burst::new(3, 0.25)?.frame_exposure(), 0.25);
    /// assert!(Burst::new(3, -1.0).is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn frame_exposure(&self) -> f64 {
        self.frame_exposure
    }
}

/// The SNR figures of a registered burst at one velocity.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct BurstReport {
    /// The burst.
    #[serde(flatten)]
    pub burst: Burst,
    /// The velocity.
    pub velocity: f64,
    /// `|v| Δt_f`, the blur of each frame (pixels).
    pub frame_blur: f64,
    /// `N_snap(v, Δt_f)` of one frame; `None` when `|v|Δt_f ≥ 2` (a frame is not
    /// invertible).
    pub frame_noise_integral: Option<f64>,
    /// `N_burst = N_snap(v, Δt_f) / L` (Thm II.7.1).
    pub noise_integral: Option<f64>,
    /// `√L`: the SNR gain over one frame (Thm II.7.1).
    pub gain_vs_frame: f64,
    /// `√(N*(v) / N_burst)`; `None` at `v = 0` (the best snapshot is unbounded) or when a
    /// frame is not invertible.
    pub gain_vs_best_snapshot: Option<f64>,
}

/// The burst at `velocity`. `velocity = 0` is allowed (a still scene: the burst is the
/// accumulation of `L Δt_f`, and the gain over the best snapshot is `None`).
///
/// A snapshot of exposure `Δt` has `N_snap(v, Δt) = (1/Δt) ∫_{-π}^{π} dξ / sinc²(ξvΔt/2π)`
/// (Thm V.1.1, V.6), finite for `|v|Δt < 2`, `2π/Δt` at `v = 0`; the best one
/// `N*(v) = |v| E(b*)` (Thm V.1.2). The `L` frames of a burst are independent Poisson images
/// that the perfect registration `τ(x) = x + vkΔt_f` makes identical in law, so the mean of
/// the `L` deconvolved frames has `N_burst(v) = N_snap(v, Δt_f) / L` (Thm II.7.1): the SNR
/// grows by `√L` over one frame, and over the best snapshot by `√L` exactly when
/// `Δt_f = Δt*(v)`.
///
/// ```
/// use photonlab_flutter::{burst_report, Burst};
/// // Registering and averaging 4 frames divides the noise by 4: twice the SNR (Thm II.7.1).
/// let r = burst_report(&Burst::best_for(4, 1.0)?, 1.0)?;
/// assert!((r.gain_vs_frame - 2.0).abs() < 1e-9);
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn burst_report(burst: &Burst, velocity: f64) -> Result<BurstReport> {
    if !velocity.is_finite() {
        return Err(FlutterError::param(
            "velocity",
            format!("must be finite, got {velocity}", velocity = Num(velocity)),
        ));
    }
    let blur = velocity.abs() * burst.frame_exposure;
    let frame = if blur < 2.0 {
        Some(snapshot_noise(velocity, burst.frame_exposure)?)
    } else {
        None
    };
    let l = burst.frames as f64;
    let noise = frame.map(|n| n / l);
    let gain = match noise {
        Some(n) if velocity != 0.0 => Some((best_snapshot(velocity)?.noise_integral / n).sqrt()),
        _ => None,
    };
    Ok(BurstReport {
        burst: *burst,
        velocity,
        frame_blur: blur,
        frame_noise_integral: frame,
        noise_integral: noise,
        gain_vs_frame: l.sqrt(),
        gain_vs_best_snapshot: gain,
    })
}

// ---------------------------------------------------------------------------------------
// Still background and a moving fraction: flutter shutter against burst (ch. VII §1)
// ---------------------------------------------------------------------------------------

/// The flutter shutter and the registered burst on `ρ = (1-ε)δ_0 + εδ_{v_0}`, both with `L`
/// slots (frames) of the designed `Δt = c Δt*_ρ / L`, against the best snapshot on average
/// `Δt*_ρ` (VII §3): `R(v) = √(N_snap(v, Δt*_ρ) / N(v))` (VIII.1), average gain
/// `Σ m_i R(v_i)` (VIII.2). A burst registered on the background, seen by an object moving at
/// `v_0`, adds its frames without the object's shift: the accumulation `1_{[0, LΔt)}` at
/// `v_0`, `N = N_snap(v_0, LΔt)`, not invertible (`R = 0`) once `L|v_0|Δt ≥ 2`; its
/// background has `R(0) = √(LΔt / Δt*_ρ)`.
#[derive(Clone, Debug, PartialEq)]
pub struct StillMixtureComparison {
    /// The density.
    pub density: VelocityDensity,
    /// `ε`.
    pub epsilon: f64,
    /// `|v_0|`.
    pub speed: f64,
    /// The best snapshot on average (VII §3).
    pub snapshot: SnapshotOnAverage,
    /// The numerical flutter-shutter design for the density (closed form or optimised,
    /// [`design`]).
    pub flutter: Design,
    /// `R(0)` of the flutter shutter.
    pub flutter_still: f64,
    /// `R(v_0)` of the flutter shutter.
    pub flutter_moving: f64,
    /// `R(0) = √(LΔt/Δt*_ρ) = √c` of the burst (the background is registered).
    pub burst_still: f64,
    /// `R(v_0)` of the burst when the moving part is registered too (perfect per-object
    /// registration, Thm II.7.1): `√(L N_snap(v_0, Δt*_ρ) / N_snap(v_0, Δt))`; 0 when a
    /// frame is not invertible.
    pub burst_moving_registered: f64,
    /// `R(v_0)` of the burst registered on the background only: the moving part is the
    /// accumulation of `LΔt` at `v_0`, 0 when `L|v_0|Δt ≥ 2`.
    pub burst_moving_blurred: f64,
    /// `(1-ε) R_flutter(0) + ε R_flutter(v_0)` (VIII.2).
    pub flutter_average_gain: f64,
    /// `(1-ε) √c + ε burst_moving_registered`.
    pub burst_average_gain_registered: f64,
    /// `(1-ε) √c + ε burst_moving_blurred`.
    pub burst_average_gain_blurred: f64,
    /// The burst's expected noise (VII.1) with both parts registered:
    /// `(1-ε) 2π/(LΔt) + ε N_snap(v_0, Δt)/L` (∞ when a frame is not invertible).
    pub burst_expected_noise_registered: f64,
    /// The burst's expected noise registered on the background only:
    /// `(1-ε) 2π/(LΔt) + ε N_snap(v_0, LΔt)`, ∞ once `L|v_0|Δt ≥ 2`: by the average gain
    /// (VIII.2) that burst can look better than the flutter shutter although it loses the
    /// moving objects entirely; the expected noise, the criterion of the design (VII.1),
    /// does not hide it.
    pub burst_expected_noise_blurred: f64,
}

/// Compares the flutter shutter designed for `still_mixture(epsilon, speed)` (`length`
/// slots, exposure factor `c`) with the burst of as many frames of the same `Δt`
/// ([`StillMixtureComparison`]).
///
/// ```
/// use photonlab_flutter::compare_still_mixture;
/// // Half the scene still, half moving at 1 px per time unit; 52-slot codes, c = 2.
/// let c = compare_still_mixture(0.5, 1.0, 52, 2.0, 0)?;
/// assert!((c.burst_still - 2f64.sqrt()).abs() < 1e-12); // R(0) = √c for the burst
/// let mixed = 0.5 * c.flutter_still + 0.5 * c.flutter_moving; // VIII.2 on two atoms
/// assert!((c.flutter_average_gain - mixed).abs() < 1e-12);
/// assert!(compare_still_mixture(1.5, 1.0, 52, 2.0, 0).is_err()); // ε is a probability
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn compare_still_mixture(
    epsilon: f64,
    speed: f64,
    length: usize,
    exposure_factor: f64,
    seed: u64,
) -> Result<StillMixtureComparison> {
    let density = VelocityDensity::still_mixture(epsilon, speed)?;
    let snapshot = best_snapshot_on_average(&density)?;
    let flutter = design(
        &density,
        &DesignConfig {
            length,
            exposure_factor,
            constraint: Constraint::Numerical,
            seed,
        },
    )?;
    let kind = ShutterKind::Numerical;
    let s = speed.abs();
    let (f0, _) = efficiency_at(&flutter.code, kind, snapshot.best_exposure, 0.0)?;
    let (fv, _) = efficiency_at(&flutter.code, kind, snapshot.best_exposure, s)?;
    let dt = flutter.dt;
    let l = length as f64;
    let burst_still = (l * dt / snapshot.best_exposure).sqrt();
    let snap_v = snapshot_noise(s, snapshot.best_exposure)?;
    let registered = if s * dt < 2.0 {
        (l * snap_v / snapshot_noise(s, dt)?).sqrt()
    } else {
        0.0
    };
    let blurred = if l * s * dt < 2.0 {
        (snap_v / snapshot_noise(s, l * dt)?).sqrt()
    } else {
        0.0
    };
    let still_mass = 1.0 - epsilon;
    let still_noise = 2.0 * PI / (l * dt);
    let reg_noise = if s * dt < 2.0 {
        still_mass * still_noise + epsilon * snapshot_noise(s, dt)? / l
    } else {
        f64::INFINITY
    };
    let blur_noise = if l * s * dt < 2.0 {
        still_mass * still_noise + epsilon * snapshot_noise(s, l * dt)?
    } else {
        f64::INFINITY
    };
    Ok(StillMixtureComparison {
        burst_expected_noise_registered: reg_noise,
        burst_expected_noise_blurred: blur_noise,
        epsilon,
        speed: s,
        snapshot,
        flutter_still: f0,
        flutter_moving: fv,
        burst_still,
        burst_moving_registered: registered,
        burst_moving_blurred: blurred,
        flutter_average_gain: flutter.performance.average_gain,
        burst_average_gain_registered: still_mass * burst_still + epsilon * registered,
        burst_average_gain_blurred: still_mass * burst_still + epsilon * blurred,
        flutter,
        density,
    })
}

/// The performance of the flutter design of a comparison (a shorthand).
impl StillMixtureComparison {
    /// The flutter design's performance on the density.
    ///
    /// ```
    /// use photonlab_flutter::compare_still_mixture;
    /// let c = compare_still_mixture(0.5, 1.0, 8, 2.0, 0)?;
    /// assert!(std::ptr::eq(c.flutter_performance(), &c.flutter.performance));
    /// assert_eq!(c.flutter_performance().average_gain, c.flutter_average_gain);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn flutter_performance(&self) -> &Performance {
        &self.flutter.performance
    }
}

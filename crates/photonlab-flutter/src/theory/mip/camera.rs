//! The motion-invariant camera itself (Levin et al., thesis Thm V.2.1): its parameters, its
//! path and the transform of its kernel, and the report type of its analyses.

use crate::error::{FlutterError, Result};
use num_complex::Complex64;
use photonlab_core::number::Num;
use photonlab_core::quad::{integrate_with, QuadOptions};

/// The largest number of sub-intervals used for one transform value (bounds the cost of
/// extreme `|a|T²`).
pub const MAX_PIECES: usize = 200_000;

/// The largest `|v|·T` (pixels swept by the uniform part of the motion in one exposure) a
/// report is computed for: 1e12, the product of the CLI's own bounds on `--velocity` and
/// `--exposure`. The cost of the transform's band search and quadrature grows with the
/// sweep; up to this bound a report ends in a clear error or a result.
pub const MAX_UNIFORM_SWEEP: f64 = 1e12;

/// Refuses a camera whose `|v|·T` exceeds [`MAX_UNIFORM_SWEEP`], naming `velocity`
/// (both reports, numerical and closed-form, call it first).
pub(crate) fn check_uniform_sweep(camera: &MipCamera) -> Result<()> {
    let sweep = camera.velocity.abs() * camera.exposure;
    if sweep > MAX_UNIFORM_SWEEP {
        return Err(FlutterError::param(
            "velocity",
            format!(
                "|velocity| x `exposure` = {sweep:e} pixels swept in one exposure, more than \
                 the {MAX_UNIFORM_SWEEP:e} a report is computed for: use a smaller |velocity| \
                 or `exposure`"
            ),
        ));
    }
    Ok(())
}

/// A motion-invariant camera: relative position `p(t) = a t²/2 + v t`, `t ∈ [-T/2, T/2]`
/// (V.7), `a` in pixels per unit time², `v` in pixels per unit time.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct MipCamera {
    /// The acceleration `a`.
    pub accel: f64,
    /// The exposure time `T`.
    pub exposure: f64,
    /// The landscape's velocity `v` relative to the camera at mid-exposure.
    pub velocity: f64,
}

impl MipCamera {
    /// Checks the parameters: `a`, `v` finite, `T` finite and positive.
    ///
    /// ```
    /// use photonlab_flutter::MipCamera;
    /// let cam = MipCamera::new(2.0, 1.0, -0.5)?;
    /// assert_eq!((cam.accel, cam.exposure, cam.velocity), (2.0, 1.0, -0.5));
    /// assert!(MipCamera::new(2.0, 0.0, 0.0).is_err()); // T > 0
    /// assert!(MipCamera::new(f64::NAN, 1.0, 0.0).is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(accel: f64, exposure: f64, velocity: f64) -> Result<Self> {
        if !accel.is_finite() {
            return Err(FlutterError::param(
                "accel",
                format!("must be finite, got {accel}", accel = Num(accel)),
            ));
        }
        if !(exposure.is_finite() && exposure > 0.0) {
            return Err(FlutterError::param(
                "exposure",
                format!(
                    "must be a finite positive time, got {exposure}",
                    exposure = Num(exposure)
                ),
            ));
        }
        if !velocity.is_finite() {
            return Err(FlutterError::param(
                "velocity",
                format!("must be finite, got {velocity}", velocity = Num(velocity)),
            ));
        }
        Ok(MipCamera {
            accel,
            exposure,
            velocity,
        })
    }

    /// The relative position `p(t) = a t²/2 + v t` (pixels).
    ///
    /// ```
    /// use photonlab_flutter::MipCamera;
    /// let cam = MipCamera::new(2.0, 1.0, 3.0)?;
    /// assert_eq!(cam.position(0.0), 0.0);
    /// assert_eq!(cam.position(0.5), 0.25 + 1.5); // a t²/2 + v t
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn position(&self, t: f64) -> f64 {
        0.5 * self.accel * t * t + self.velocity * t
    }

    /// `∫_{-T/2}^{T/2} |p'(t)| dt`, the length of the path swept (pixels).
    ///
    /// ```
    /// use photonlab_flutter::MipCamera;
    /// // No acceleration: |v| T.
    /// assert_eq!(MipCamera::new(0.0, 2.0, -1.5)?.path_length(), 3.0);
    /// // p(t) = t² on [-1, 1] turns back at t = 0: 1 pixel each way.
    /// assert_eq!(MipCamera::new(2.0, 2.0, 0.0)?.path_length(), 2.0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn path_length(&self) -> f64 {
        let (a, v, h) = (self.accel, self.velocity, self.exposure / 2.0);
        // ∫ |a t + v| dt: split at the turning point t0 = -v/a when it is inside.
        let prim = |t: f64| 0.5 * a * t * t + v * t;
        if a != 0.0 {
            let t0 = -v / a;
            if t0 > -h && t0 < h {
                return (prim(t0) - prim(-h)).abs() + (prim(h) - prim(t0)).abs();
            }
        }
        (prim(h) - prim(-h)).abs()
    }

    /// `‖K‖₁ = T`: the analog noise factor (Thm IV.1.2), every photon being kept.
    ///
    /// ```
    /// use photonlab_flutter::MipCamera;
    /// let cam = MipCamera::new(1.0, 0.75, 0.2)?;
    /// assert_eq!(cam.l1_norm(), cam.exposure);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn l1_norm(&self) -> f64 {
        self.exposure
    }

    /// The transform of the camera's kernel (Thm V.2.1):
    /// `K̂(ξ) = ∫_{-T/2}^{T/2} e^{-iξ p(t)} dt`.
    ///
    /// Oscillatory: `[-T/2, T/2]` is cut into pieces over which the phase `ξ p(t)` turns by
    /// at most one radian, each integrated by the adaptive rule.
    ///
    /// ```
    /// use photonlab_flutter::spectrum::sinc;
    /// use photonlab_flutter::MipCamera;
    /// // No acceleration: K̂(ξ) = T sinc(ξvT/2π), the transform of a snapshot of exposure T.
    /// let cam = MipCamera::new(0.0, 1.3, 0.9)?;
    /// let k = cam.kernel_ft(2.0)?;
    /// assert!((k.norm() - 1.3 * sinc(2.0 * 0.9 * 1.3 / (2.0 * std::f64::consts::PI)).abs()).abs() < 1e-10);
    /// assert!((cam.kernel_ft(0.0)?.re - cam.l1_norm()).abs() < 1e-12); // K̂(0) = T
    /// # Ok::<(), photonlab_flutter::FlutterError>(())
    /// ```
    pub fn kernel_ft(&self, xi: f64) -> Result<Complex64> {
        let h = self.exposure / 2.0;
        let turns = (xi.abs() * self.path_length()).ceil();
        let pieces = (turns as usize).clamp(1, MAX_PIECES);
        let width = self.exposure / pieces as f64;
        // |piece| ≤ width: an absolute tolerance relative to it bounds the total error by
        // 1e-13·T (a relative one fails on pieces whose integral cancels).
        let o = QuadOptions {
            rel_tol: 1e-12,
            abs_tol: 1e-13 * width,
            max_intervals: 200,
        };
        let mut re = 0.0;
        let mut im = 0.0;
        for j in 0..pieces {
            let a = -h + j as f64 * width;
            let b = if j + 1 == pieces { h } else { a + width };
            re += integrate_with(|t| (xi * self.position(t)).cos(), a, b, o)?.value;
            im -= integrate_with(|t| (xi * self.position(t)).sin(), a, b, o)?.value;
        }
        Ok(Complex64::new(re, im))
    }
}

/// The SNR of a motion-invariant camera compared to the best snapshot.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct MipReport {
    /// The camera.
    #[serde(flatten)]
    pub camera: MipCamera,
    /// The speed the best snapshot is tuned for.
    pub reference_velocity: f64,
    /// Whether `|K̂(ξ)| > 0` on `[-π, π]` (relative threshold as for codes).
    pub invertible: bool,
    /// `min_{ξ∈[-π,π]} |K̂(ξ)|`.
    pub min_abs_ft: f64,
    /// `‖K‖₁ = T`.
    pub l1_norm: f64,
    /// `T ∫_{-π}^{π} dξ / |K̂(ξ)|²` (analog noise, Thm IV.1.2); `None` if not invertible.
    pub noise_integral: Option<f64>,
    /// `√(N*_snapshot(v_ref) / noise_integral)`; `None` if not invertible.
    pub gain_vs_best_snapshot: Option<f64>,
}

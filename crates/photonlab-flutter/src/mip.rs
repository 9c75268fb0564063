//! The motion-invariant photography camera (Levin et al.), analysed as an analog flutter
//! shutter (Thm V.2.1): a camera accelerating at `a` during the exposure `T`.

use crate::error::{FlutterError, Result};
use crate::snapshot::best_snapshot_noise;
use crate::snr::band_integral_of_inverse;
use crate::spectrum::{band_minima, check_velocity, INVERTIBILITY_REL_TOL};
use num_complex::Complex64;
use photonlab_core::quad::{integrate_with, QuadOptions};

/// The largest number of sub-intervals used for one transform value (bounds the cost of
/// extreme `|a|T²`).
pub const MAX_PIECES: usize = 200_000;

/// The largest grid used to search the transform's minimum on `[0, π]`.
pub const MAX_GRID: usize = 20_000;

/// The longest path `∫|p'(t)| dt` (pixels) for which [`mip_camera_report`] integrates the
/// transform [`MipCamera::kernel_ft`] directly (its cost grows like the square of the path);
/// longer sweeps use the closed form of [`crate::mip_analytic`], which has no limit.
pub const MAX_PATH_LENGTH: f64 = 256.0;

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
    pub fn new(accel: f64, exposure: f64, velocity: f64) -> Result<Self> {
        if !accel.is_finite() {
            return Err(FlutterError::param(
                "accel",
                format!("must be finite, got {accel}"),
            ));
        }
        if !(exposure.is_finite() && exposure > 0.0) {
            return Err(FlutterError::param(
                "exposure",
                format!("must be a finite positive time, got {exposure}"),
            ));
        }
        if !velocity.is_finite() {
            return Err(FlutterError::param(
                "velocity",
                format!("must be finite, got {velocity}"),
            ));
        }
        Ok(MipCamera {
            accel,
            exposure,
            velocity,
        })
    }

    /// The relative position `p(t) = a t²/2 + v t` (pixels).
    pub fn position(&self, t: f64) -> f64 {
        0.5 * self.accel * t * t + self.velocity * t
    }

    /// `∫_{-T/2}^{T/2} |p'(t)| dt`, the length of the path swept (pixels).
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
    pub fn l1_norm(&self) -> f64 {
        self.exposure
    }

    /// The transform of the camera's kernel (Thm V.2.1):
    /// `K̂(ξ) = ∫_{-T/2}^{T/2} e^{-iξ p(t)} dt`.
    ///
    /// Oscillatory: `[-T/2, T/2]` is cut into pieces over which the phase `ξ p(t)` turns by
    /// at most one radian, each integrated by the adaptive rule.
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

/// Analyses a motion-invariant camera (Thm V.2.1) as an analog flutter shutter with
/// `‖α‖₁ = T`: gain `√(N*_snapshot(v_ref) / (T ∫_{-π}^{π} dξ / |K̂(ξ)|²))`, where the
/// reference snapshot is the best one for speed `reference_velocity` (usually `|v|`).
pub fn mip_camera_report(camera: &MipCamera, reference_velocity: f64) -> Result<MipReport> {
    check_velocity(reference_velocity)?;
    if camera.path_length() > MAX_PATH_LENGTH {
        // Longer sweeps: the closed-form (Fresnel) transform, no image and no limit.
        return Ok(crate::mip_analytic::mip_camera_report_analytic(camera, reference_velocity)?.0);
    }
    // |K̂(-ξ)| = |K̂(ξ)| (real kernel). Grid: ~32 points per oscillation of K̂, whose
    // "frequency" in ξ is the kernel's support, at most the path length.
    let support = camera.path_length().max(camera.exposure * 1e-3);
    let n = ((64.0 + 16.0 * support).min(MAX_GRID as f64)) as usize;
    let modulus_sq = |xi: f64| camera.kernel_ft(xi).map_or(f64::NAN, |z| z.norm_sqr());
    let m = band_minima(modulus_sq, n)?;
    let threshold = INVERTIBILITY_REL_TOL * camera.l1_norm();
    let invertible = m.min_abs > threshold;
    let (noise, gain) = if invertible {
        let integral = band_integral_of_inverse(modulus_sq, &m.local_minima)?;
        let noise = camera.l1_norm() * integral;
        (
            Some(noise),
            Some((best_snapshot_noise(reference_velocity)? / noise).sqrt()),
        )
    } else {
        (None, None)
    };
    Ok(MipReport {
        camera: *camera,
        reference_velocity,
        invertible,
        min_abs_ft: m.min_abs,
        l1_norm: camera.l1_norm(),
        noise_integral: noise,
        gain_vs_best_snapshot: gain,
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::snapshot::best_snapshot;
    use crate::spectrum::sinc;
    use std::f64::consts::PI;

    #[test]
    fn no_acceleration_is_a_snapshot() {
        // a = 0: K̂(ξ) = T sinc(ξvT/2π), the snapshot of exposure T.
        let cam = MipCamera::new(0.0, 1.3, 0.9).unwrap();
        for &xi in &[0.0, 0.4, 2.0, PI] {
            let k = cam.kernel_ft(xi).unwrap();
            assert!((k.re - 1.3 * sinc(xi * 0.9 * 1.3 / (2.0 * PI))).abs() < 1e-13);
            assert!(k.im.abs() < 1e-13);
        }
        // And at the best exposure its gain is 1.
        let b = best_snapshot(0.9).unwrap();
        let cam = MipCamera::new(0.0, b.best_exposure, 0.9).unwrap();
        let r = mip_camera_report(&cam, 0.9).unwrap();
        assert!((r.gain_vs_best_snapshot.unwrap() - 1.0).abs() < 1e-8);
    }

    #[test]
    fn transform_matches_power_series() {
        // v = 0: K̂(ξ) = Σ_n (-iξa/2)^n / n! · 2 (T/2)^{2n+1} / (2n+1), an independent
        // closed form (the series converges fast for moderate ξaT²).
        let (a, t) = (3.0, 2.0);
        let cam = MipCamera::new(a, t, 0.0).unwrap();
        for &xi in &[0.3, 1.7, 3.1] {
            let mut sum = Complex64::new(0.0, 0.0);
            let mut term = Complex64::new(1.0, 0.0); // (-iξa/2)^n / n!
            let z = Complex64::new(0.0, -xi * a / 2.0);
            for n in 0..80_i32 {
                let e = 2 * n + 1;
                sum += term * (2.0 * (t / 2.0).powi(e) / e as f64);
                term = term * z / (n + 1) as f64;
            }
            let k = cam.kernel_ft(xi).unwrap();
            assert!((k - sum).norm() < 1e-11, "xi {xi}: {k} vs {sum}");
        }
    }

    #[test]
    fn gain_is_below_the_ideal_bound_and_even_in_a() {
        let cam = MipCamera::new(1.0, 1.0, 1.0).unwrap();
        let r = mip_camera_report(&cam, 1.0).unwrap();
        let g = r.gain_vs_best_snapshot.unwrap();
        assert!(r.invertible && g > 0.0 && g < 1.0, "{g}");
        // |K̂| does not depend on the sign of (a, v) together: p → -p conjugates K̂.
        let flipped = MipCamera::new(-1.0, 1.0, -1.0).unwrap();
        let g2 = mip_camera_report(&flipped, 1.0)
            .unwrap()
            .gain_vs_best_snapshot
            .unwrap();
        assert!((g - g2).abs() < 1e-9);
        // A long exposure loses (Lemma V.2.3): the gain decreases with T.
        let long = MipCamera::new(1.0, 10.0, 1.0).unwrap();
        let gl = mip_camera_report(&long, 1.0)
            .unwrap()
            .gain_vs_best_snapshot
            .unwrap();
        assert!(gl < g, "{gl} vs {g}");
    }

    #[test]
    fn refusals() {
        // A long sweep is no longer refused (closed-form transform, crate::mip_analytic).
        let far = MipCamera::new(1000.0, 10.0, 1.0).unwrap();
        assert!(mip_camera_report(&far, 1.0).unwrap().invertible);
        assert!(MipCamera::new(1.0, 0.0, 0.0).is_err());
        assert!(MipCamera::new(f64::NAN, 1.0, 0.0).is_err());
        assert!(MipCamera::new(1.0, 1.0, f64::INFINITY).is_err());
        let cam = MipCamera::new(1.0, 1.0, 0.0).unwrap();
        assert!(mip_camera_report(&cam, 0.0).is_err());
    }
}

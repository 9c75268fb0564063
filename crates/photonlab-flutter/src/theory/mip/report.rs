//! The report of a motion-invariant camera (Levin et al.) analysed as an analog flutter
//! shutter (Thm V.2.1): its gain over the best snapshot from the closed form, and the direct
//! quadrature of the definition kept as its check.

use super::analytic::mip_camera_report_analytic;
use super::camera::{check_uniform_sweep, MipCamera, MipReport};
use crate::code::spectrum::{band_minima, check_velocity, INVERTIBILITY_REL_TOL};
use crate::error::{FlutterError, Result};
use crate::theory::snapshot::best_snapshot_noise;
use crate::theory::snr::band_integral_of_inverse;
use photonlab_core::CoreError;

/// The largest grid used to search the transform's minimum on `[0, π]`.
pub const MAX_GRID: usize = 20_000;

/// The longest path `∫|p'(t)| dt` (pixels) for which [`mip_camera_report_direct`] integrates
/// the transform [`MipCamera::kernel_ft`] directly (its cost grows like the square of the
/// path).
pub const MAX_PATH_LENGTH: f64 = 256.0;

/// Analyses a motion-invariant camera (Thm V.2.1) as an analog flutter shutter with
/// `‖α‖₁ = T`: gain `√(N*_snapshot(v_ref) / (T ∫_{-π}^{π} dξ / |K̂(ξ)|²))`, where the
/// reference snapshot is the best one for speed `reference_velocity` (usually `|v|`).
///
/// The transform is the closed form of [`super::analytic`] (Fresnel integrals), which
/// integrates `1/|K̂|²` exactly up to [`EXACT_CYCLES`](super::analytic::EXACT_CYCLES)
/// oscillations, every sweep the direct quadrature can take included: on those the two agree
/// (`tests/mip_table.rs`), and the closed form is much faster than
/// [`mip_camera_report_direct`].
///
/// ```
/// use photonlab_flutter::snapshot::{best_snapshot_noise, snapshot_noise_integral};
/// use photonlab_flutter::{mip_camera_report, MipCamera};
/// // No acceleration: the camera is a snapshot of exposure T (Thm V.2.1 with a = 0).
/// let r = mip_camera_report(&MipCamera::new(0.0, 1.0, 1.0)?, 1.0)?;
/// let expected = (best_snapshot_noise(1.0)? / snapshot_noise_integral(1.0, 1.0)?).sqrt();
/// assert!((r.gain_vs_best_snapshot.unwrap() / expected - 1.0).abs() < 1e-6);
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn mip_camera_report(camera: &MipCamera, reference_velocity: f64) -> Result<MipReport> {
    Ok(mip_camera_report_analytic(camera, reference_velocity)?.0)
}

/// [`mip_camera_report`] by the definition: the transform integrated in time
/// ([`MipCamera::kernel_ft`]), its minima searched on a grid, `1/|K̂|²` integrated
/// adaptively. The independent check of the closed form, for sweeps of at most
/// [`MAX_PATH_LENGTH`] pixels.
///
/// Near a deep near-zero of `|K̂|` (a camera close to uniform motion) the direct transform,
/// accurate to ~1e-13 T, leaves `1/|K̂|²` too noisy for the tolerance: such a camera is
/// refused naming `accel`, where the closed form gives a value.
///
/// ```
/// use photonlab_flutter::{mip_camera_report, mip_camera_report_direct, MipCamera};
/// let cam = MipCamera::new(2.0, 1.0, 0.5)?;
/// let direct = mip_camera_report_direct(&cam, 0.5)?;
/// let closed = mip_camera_report(&cam, 0.5)?;
/// let (a, b) = (direct.noise_integral.unwrap(), closed.noise_integral.unwrap());
/// assert!((a / b - 1.0).abs() < 1e-9, "{a} vs {b}");
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn mip_camera_report_direct(camera: &MipCamera, reference_velocity: f64) -> Result<MipReport> {
    check_velocity(reference_velocity)?;
    check_uniform_sweep(camera)?;
    if camera.path_length() > MAX_PATH_LENGTH {
        return Err(FlutterError::param(
            "velocity",
            format!(
                "the sweep covers {:.4e} pixels (`accel` = {}, `velocity` = {}, `exposure` = \
                 {}); the direct quadrature takes at most {MAX_PATH_LENGTH}: use the closed \
                 form (mip_camera_report)",
                camera.path_length(),
                camera.accel,
                camera.velocity,
                camera.exposure
            ),
        ));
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
        let integral = match band_integral_of_inverse(modulus_sq, &m.local_minima) {
            Ok(n) => n,
            Err(FlutterError::Core(CoreError::Limits(_))) => {
                return Err(FlutterError::param(
                    "accel",
                    format!(
                        "{}: the least |K̂| on the band, {:.3e} T (`velocity` = {}, \
                         `exposure` = {}), is too close to zero for the direct quadrature of \
                         1/|K̂|²: use the closed form (mip_camera_report)",
                        camera.accel,
                        m.min_abs / camera.exposure,
                        camera.velocity,
                        camera.exposure
                    ),
                ))
            }
            Err(e) => return Err(e),
        };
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

#[allow(clippy::unwrap_used)]
#[cfg(test)]
mod tests {
    use super::*;
    use crate::code::spectrum::sinc;
    use crate::theory::snapshot::best_snapshot;
    use num_complex::Complex64;
    use std::f64::consts::PI;

    #[test]
    fn an_absurd_uniform_sweep_is_refused_at_once_naming_velocity() {
        // 1e12 pixels swept is the bound, checked before any transform is computed, so that
        // an absurd velocity fails at once instead of running on.
        for (a, t, v) in [(10.0, 1.0, 1.8e19), (0.0, 2.0, 6e11), (1e3, 1e6, -2e6)] {
            let cam = MipCamera::new(a, t, v).unwrap();
            for e in [
                mip_camera_report(&cam, 1.0).unwrap_err(),
                mip_camera_report_direct(&cam, 1.0).unwrap_err(),
            ] {
                assert!(
                    matches!(
                        e,
                        FlutterError::Parameter {
                            name: "velocity",
                            ..
                        }
                    ),
                    "{e}"
                );
                assert!(e.to_string().contains("pixels swept"), "{e}");
            }
        }
        // Below the bound the report is computed as before (|v|T = 5e5 here).
        let cam = MipCamera::new(1e6, 1.0, 5e5).unwrap();
        assert!(mip_camera_report(&cam, 1.0).is_ok());
    }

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
        for r in [
            mip_camera_report(&cam, 0.9).unwrap(),
            mip_camera_report_direct(&cam, 0.9).unwrap(),
        ] {
            assert!((r.gain_vs_best_snapshot.unwrap() - 1.0).abs() < 1e-8);
        }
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
        // A long sweep is computed by the closed-form transform (super::analytic).
        let far = MipCamera::new(1000.0, 10.0, 1.0).unwrap();
        assert!(mip_camera_report(&far, 1.0).unwrap().invertible);
        assert!(MipCamera::new(1.0, 0.0, 0.0).is_err());
        assert!(MipCamera::new(f64::NAN, 1.0, 0.0).is_err());
        assert!(MipCamera::new(1.0, 1.0, f64::INFINITY).is_err());
        let cam = MipCamera::new(1.0, 1.0, 0.0).unwrap();
        assert!(mip_camera_report(&cam, 0.0).is_err());
        assert!(mip_camera_report_direct(&cam, 0.0).is_err());
        // The direct quadrature takes short sweeps only, and says what to use instead.
        let e = mip_camera_report_direct(&far, 1.0).unwrap_err();
        assert!(
            matches!(
                e,
                FlutterError::Parameter {
                    name: "velocity",
                    ..
                }
            ) && e.to_string().contains("closed form"),
            "{e}"
        );
    }
}

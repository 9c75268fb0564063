//! The best snapshot (Thm V.1.2): the exposure of a plain camera that maximises the SNR of
//! the deconvolved image, the reference every flutter shutter is compared to, and the
//! snapshot's noise integral in closed form (Clausen function, VII §3).

use crate::code::spectrum::{check_velocity, sinc};
use crate::error::{FlutterError, Result};
use photonlab_core::number::Num;
use photonlab_core::quad::{integrate_with, minimize, QuadOptions};
use std::f64::consts::PI;
use std::sync::OnceLock;

const SNAPSHOT_QUAD: QuadOptions = QuadOptions {
    rel_tol: 1e-13,
    abs_tol: 1e-300,
    max_intervals: 4000,
};

/// The noise integral of a one-slot snapshot at unit speed with blur `b = |v|Δt` pixels
/// (proof of Thm V.1.2):
/// `E(b) = (1/b) ∫_{-π}^{π} dξ / sinc²(ξb/2π)`, for `0 < b < 2`.
///
/// It is `N(1_[0,Δt), v) / |v|` with `N` the noise integral of Thm III.1.3
/// (`‖α‖₂² = Δt`, `α̂ = Δt sinc`); the closed form `E(1) = 4π ln 2` holds.
///
/// ```
/// use photonlab_flutter::snapshot::snapshot_noise_at_unit_speed;
/// use std::f64::consts::PI;
/// assert!((snapshot_noise_at_unit_speed(1.0)? - 4.0 * PI * 2f64.ln()).abs() < 1e-9);
/// assert!(snapshot_noise_at_unit_speed(2.0).is_err()); // a sinc zero on the band
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn snapshot_noise_at_unit_speed(blur: f64) -> Result<f64> {
    if !(blur > 0.0 && blur < 2.0) {
        return Err(FlutterError::param(
            "blur",
            format!(
                "the snapshot blur |v|dt must lie in (0, 2) pixels, got {blur}",
                blur = Num(blur)
            ),
        ));
    }
    // The integrand is even: 2 ∫_0^π.
    let q = integrate_with(
        |xi| sinc(xi * blur / (2.0 * PI)).powi(-2),
        0.0,
        PI,
        SNAPSHOT_QUAD,
    )?;
    Ok(2.0 * q.value / blur)
}

/// The noise integral `N = (1/Δt) ∫_{-π}^{π} dξ / sinc²(ξvΔt/2π) = |v| E(|v|Δt)` of a
/// snapshot of exposure `dt` at velocity `velocity` (Thm V.1.1, V.6).
///
/// ```
/// use photonlab_flutter::snapshot::{snapshot_noise_at_unit_speed, snapshot_noise_integral};
/// use std::f64::consts::PI;
/// // One pixel of blur: E(1) = ∫ dξ / sinc²(ξ/2π) = 4π ln 2 (proof of Thm V.1.2).
/// let e1 = snapshot_noise_at_unit_speed(1.0)?;
/// assert!((e1 - 4.0 * PI * 2f64.ln()).abs() < 1e-9);
/// // N = |v| E(|v|Δt): the same blur at twice the speed costs twice the noise.
/// assert!((snapshot_noise_integral(-2.0, 0.5)? - 2.0 * e1).abs() < 1e-9);
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn snapshot_noise_integral(velocity: f64, dt: f64) -> Result<f64> {
    check_velocity(velocity)?;
    Ok(velocity.abs() * snapshot_noise_at_unit_speed(velocity.abs() * dt)?)
}

/// The best snapshot at one velocity (Thm V.1.2, Cor VI.1.7).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct BestSnapshot {
    /// The velocity (pixels per unit time).
    pub velocity: f64,
    /// The optimal blur `|v|Δt*` in pixels (≈ 1.09, independent of `v`).
    pub best_blur: f64,
    /// The optimal exposure `Δt* = best_blur / |v|`.
    pub best_exposure: f64,
    /// Its noise integral `N*_snapshot(v) = |v| E(|v|Δt*)`.
    pub noise_integral: f64,
    /// `C` in `SNR = C ∫|û| / √(|v| ‖u‖₁)` (Thm V.1.2 with the average SNR II.9):
    /// `C = 1 / √(2π E(|v|Δt*))` ≈ 0.1359.
    pub snr_constant: f64,
    /// The gain of the ideal flutter shutter `α*(t) = sinc(tv)` over this snapshot
    /// (Cor VI.1.7): `√(E(|v|Δt*) / 2π) = 1 / (2π C)` ≈ 1.17.
    pub ideal_flutter_gain: f64,
}

static UNIT_SPEED_OPTIMUM: OnceLock<(f64, f64)> = OnceLock::new();

/// `(b*, E(b*))`: Brent's minimisation of `E` (Thm V.1.2), computed once per process.
fn unit_speed_optimum() -> Result<(f64, f64)> {
    if let Some(&o) = UNIT_SPEED_OPTIMUM.get() {
        return Ok(o);
    }
    // E is smooth and convex around its minimum, infinite at 0 and 2; failures of the
    // quadrature near the ends count as +∞ for the minimiser.
    let m = minimize(
        |b| snapshot_noise_at_unit_speed(b).unwrap_or(f64::INFINITY),
        0.2,
        1.95,
        1e-10,
    )?;
    let e = snapshot_noise_at_unit_speed(m.x)?;
    let o = (m.x, e);
    Ok(*UNIT_SPEED_OPTIMUM.get_or_init(|| o))
}

/// The best snapshot for `velocity` (Thm V.1.2): `Δt*` minimising
/// `(1/Δt) ∫_{-π}^{π} dξ / sinc²(ξvΔt/2π)` over `0 < Δt < 2/|v|`.
///
/// ```
/// use photonlab_flutter::best_snapshot;
/// // Thm V.1.2: the best snapshot's blur |v|Δt* is the same at every speed (1.0903 px).
/// let b1 = best_snapshot(1.0).unwrap();
/// let b3 = best_snapshot(3.0).unwrap();
/// assert!((b1.best_blur - 1.0903).abs() < 1e-3);
/// assert!((b3.best_blur - b1.best_blur).abs() < 1e-9);
/// assert!((b3.best_exposure - b1.best_exposure / 3.0).abs() < 1e-9);
/// ```
pub fn best_snapshot(velocity: f64) -> Result<BestSnapshot> {
    check_velocity(velocity)?;
    let (b, e) = unit_speed_optimum()?;
    let speed = velocity.abs();
    Ok(BestSnapshot {
        velocity,
        best_blur: b,
        best_exposure: b / speed,
        noise_integral: speed * e,
        snr_constant: 1.0 / (2.0 * PI * e).sqrt(),
        ideal_flutter_gain: (e / (2.0 * PI)).sqrt(),
    })
}

/// `N*_snapshot(v)`, the noise integral of the best snapshot (Thm V.1.2).
///
/// ```
/// use photonlab_flutter::best_snapshot;
/// use photonlab_flutter::snapshot::{best_snapshot_noise, snapshot_noise_integral};
/// // Thm V.1.2: no exposure does better than Δt* = b*/|v|.
/// let best = best_snapshot_noise(2.0)?;
/// assert_eq!(best, best_snapshot(2.0)?.noise_integral);
/// assert!(best <= snapshot_noise_integral(2.0, 0.5)?);
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn best_snapshot_noise(velocity: f64) -> Result<f64> {
    Ok(best_snapshot(velocity)?.noise_integral)
}

/// The largest number of blurs of a sweep ([`blur_range`], [`snapshot_noise_curve`], the
/// simulated sweep of Fig. V.A.2).
pub const MAX_SWEEP_POINTS: usize = 10_000;

/// `n` equispaced blurs from `b_min` to `b_max` (both included), `0 < b_min < b_max < 2`.
///
/// ```
/// use photonlab_flutter::snapshot::blur_range;
/// assert_eq!(blur_range(0.5, 1.5, 3)?, vec![0.5, 1.0, 1.5]);
/// assert!(blur_range(0.5, 2.0, 3).is_err()); // b = 2 is not invertible
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn blur_range(b_min: f64, b_max: f64, n: usize) -> Result<Vec<f64>> {
    if !(b_min > 0.0 && b_max > b_min && b_max < 2.0) {
        return Err(FlutterError::param(
            "sweep",
            format!("{b_min}:{b_max}: the blurs must satisfy 0 < min < max < 2 pixels"),
        ));
    }
    if !(2..=MAX_SWEEP_POINTS).contains(&n) {
        return Err(FlutterError::param(
            "points",
            format!("{n}: a sweep has 2 to {MAX_SWEEP_POINTS} points"),
        ));
    }
    Ok((0..n)
        .map(|i| b_min + (b_max - b_min) * i as f64 / (n - 1) as f64)
        .collect())
}

/// `(b, E(b))` for every blur `b` (the curve of Fig. V.A.2, minimum at b* ≈ 1.09).
///
/// ```
/// use photonlab_flutter::snapshot::{snapshot_noise_at_unit_speed, snapshot_noise_curve};
/// let curve = snapshot_noise_curve(&[0.5, 1.0])?;
/// assert_eq!(curve[1], (1.0, snapshot_noise_at_unit_speed(1.0)?));
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn snapshot_noise_curve(blurs: &[f64]) -> Result<Vec<(f64, f64)>> {
    if blurs.len() > MAX_SWEEP_POINTS {
        return Err(FlutterError::param(
            "points",
            format!("{} blurs, at most {MAX_SWEEP_POINTS}", blurs.len()),
        ));
    }
    blurs
        .iter()
        .map(|&b| Ok((b, snapshot_noise_at_unit_speed(b)?)))
        .collect()
}

// ---------------------------------------------------------------------------------------
// The snapshot noise in closed form
// ---------------------------------------------------------------------------------------

/// `ζ(2k)` for `k = 1..=40` (exact for `k ≤ 4`, direct sums after).
fn zeta_even() -> &'static [f64; 40] {
    static Z: std::sync::OnceLock<[f64; 40]> = std::sync::OnceLock::new();
    Z.get_or_init(|| {
        let mut z = [0.0; 40];
        for (i, zi) in z.iter_mut().enumerate() {
            let k = i as i32 + 1;
            *zi = match k {
                1 => PI.powi(2) / 6.0,
                2 => PI.powi(4) / 90.0,
                3 => PI.powi(6) / 945.0,
                4 => PI.powi(8) / 9450.0,
                // Σ_{n ≤ 60} n^{-2k}: the tail is below 60^{1-2k} < 1e-16 for k ≥ 5.
                _ => (1..=60).map(|n| (n as f64).powi(-2 * k)).sum(),
            };
        }
        z
    })
}

/// The Clausen function `Cl₂(θ) = -∫_0^θ ln|2 sin(t/2)| dt`.
///
/// On `(0, π]`: `Cl₂(θ) = θ - θ ln θ + θ Σ_{k≥1} ζ(2k)/(k(2k+1)) (θ/2π)^{2k}`; odd and
/// `2π`-periodic elsewhere.
///
/// ```
/// use photonlab_flutter::design::clausen2;
/// use std::f64::consts::PI;
/// // Cl₂(π/2) is Catalan's constant; Cl₂ is odd and vanishes at π.
/// assert!((clausen2(PI / 2.0) - 0.915_965_594_177_219).abs() < 1e-13);
/// assert!(clausen2(PI).abs() < 1e-13);
/// assert!((clausen2(-1.0) + clausen2(1.0)).abs() < 1e-15);
/// assert!((clausen2(1.0 + 2.0 * PI) - clausen2(1.0)).abs() < 1e-12);
/// ```
pub fn clausen2(theta: f64) -> f64 {
    if !theta.is_finite() {
        return f64::NAN;
    }
    let two_pi = 2.0 * PI;
    let mut t = theta.rem_euclid(two_pi);
    let mut sign = 1.0;
    if t > PI {
        t = two_pi - t;
        sign = -1.0;
    }
    if t == 0.0 {
        return 0.0;
    }
    let r = (t / two_pi).powi(2);
    let mut p = 1.0;
    let mut sum = 0.0;
    for (i, z) in zeta_even().iter().enumerate() {
        let k = (i + 1) as f64;
        p *= r;
        let add = z * p / (k * (2.0 * k + 1.0));
        sum += add;
        if add < 1e-18 * sum {
            break;
        }
    }
    sign * (t - t * t.ln() + t * sum)
}

/// `G(b) = ∫_{-π}^{π} dξ / sinc²(ξb/2π)` for a slot blur `0 ≤ b < 2` (proof of Thm V.1.2),
/// in closed form: with `θ = πb/2`, `G = (4/b) ∫_0^θ y²/sin²y dy` and
/// `∫_0^θ y²/sin²y dy = -θ² cot θ + 2θ ln(2 sin θ) + Cl₂(2θ)`. `G(0) = 2π`; `G → ∞` as
/// `b → 2` like `8π / (b(2-b))`.
///
/// ```
/// use photonlab_flutter::design::inverse_sinc2_band_integral;
/// use std::f64::consts::PI;
/// assert!((inverse_sinc2_band_integral(0.0)? - 2.0 * PI).abs() < 1e-12);
/// assert!((inverse_sinc2_band_integral(1.0)? - 4.0 * PI * 2f64.ln()).abs() < 1e-10);
/// assert!(inverse_sinc2_band_integral(2.0).is_err());
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn inverse_sinc2_band_integral(blur: f64) -> Result<f64> {
    let b = blur.abs();
    if b.is_nan() || b >= 2.0 {
        return Err(FlutterError::param(
            "dt",
            format!(
                "the snapshot blur |v|dt = {b} must be below 2 pixels",
                b = Num(b)
            ),
        ));
    }
    let theta = 0.5 * PI * b;
    let f = if theta < 1e-3 {
        // ∫_0^θ (1 + y²/3 + y⁴/15 + 2y⁶/189) dy
        let t2 = theta * theta;
        theta * (1.0 + t2 / 9.0 + t2 * t2 / 75.0 + 2.0 * t2.powi(3) / 1323.0)
    } else {
        -theta * theta / theta.tan()
            + 2.0 * theta * (2.0 * theta.sin()).ln()
            + clausen2(2.0 * theta)
    };
    if b == 0.0 {
        return Ok(2.0 * PI);
    }
    Ok(4.0 * f / b)
}

/// The noise integral of a snapshot of exposure `dt` at velocity `v` (Thm V.1.1, VII §3):
/// `N = (1/Δt) ∫_{-π}^{π} dξ / sinc²(ξvΔt/2π) = ∫ ξ²v²Δt / (4 sin²(ξvΔt/2)) dξ`,
/// `2π/Δt` at `v = 0`.
///
/// ```
/// use photonlab_flutter::design::snapshot_noise;
/// use photonlab_flutter::snapshot::snapshot_noise_integral;
/// use std::f64::consts::PI;
/// // The closed form (Clausen function) agrees with the quadrature of Thm V.1.2.
/// let (v, dt) = (1.5, 0.6);
/// assert!((snapshot_noise(v, dt)? / snapshot_noise_integral(v, dt)? - 1.0).abs() < 1e-8);
/// assert!((snapshot_noise(0.0, 0.5)? - 4.0 * PI).abs() < 1e-12); // 2π/Δt at v = 0
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn snapshot_noise(velocity: f64, dt: f64) -> Result<f64> {
    if !(dt.is_finite() && dt > 0.0 && velocity.is_finite()) {
        return Err(FlutterError::param(
            "dt",
            format!(
                "the exposure must be finite and positive, got {dt} (velocity {velocity})",
                dt = Num(dt),
                velocity = Num(velocity)
            ),
        ));
    }
    Ok(inverse_sinc2_band_integral(velocity * dt)? / dt)
}

#[allow(clippy::unwrap_used)]
#[cfg(test)]
mod tests {
    use super::*;
    use photonlab_core::quad::integrate;

    #[test]
    fn unit_blur_closed_form() {
        // (1/2π) ∫_{-π}^{π} dξ / sinc²(ξ/2π) = (2/π) ∫_0^{π/2} x²/sin²x dx = 2 ln 2.
        let e = snapshot_noise_at_unit_speed(1.0).unwrap();
        assert!((e / (2.0 * PI) - 2.0 * 2f64.ln()).abs() < 1e-12, "{e}");
    }

    #[test]
    fn best_blur_and_constants() {
        let b = best_snapshot(1.0).unwrap();
        assert!((b.best_blur - 1.0903).abs() < 1e-3, "{}", b.best_blur);
        assert!((b.best_blur - 1.0909).abs() < 2e-3);
        assert!((b.snr_constant - 0.1359).abs() < 5e-5, "{}", b.snr_constant);
        assert!((b.ideal_flutter_gain - 1.171).abs() < 1e-3);
        assert!((1.0 / (2.0 * PI * b.snr_constant) - b.ideal_flutter_gain).abs() < 1e-12);
        // Brent really found a minimum: neighbours are worse.
        for db in [-0.01, 0.01] {
            assert!(snapshot_noise_at_unit_speed(b.best_blur + db).unwrap() > b.noise_integral);
        }
        // Scaling with the velocity (proof of Thm V.1.2): Δt* = b*/|v|, N* = |v| E*.
        let b3 = best_snapshot(-3.0).unwrap();
        assert!((b3.best_exposure * 3.0 - b.best_blur).abs() < 1e-15);
        assert!((b3.noise_integral - 3.0 * b.noise_integral).abs() < 1e-12);
        assert!(
            (snapshot_noise_integral(-3.0, b3.best_exposure).unwrap() - b3.noise_integral).abs()
                < 1e-9
        );
    }

    #[test]
    fn domain() {
        assert!(snapshot_noise_at_unit_speed(2.0).is_err());
        assert!(snapshot_noise_at_unit_speed(0.0).is_err());
        assert!(best_snapshot(0.0).is_err());
        assert!(snapshot_noise_integral(1.0, 2.5).is_err());
    }

    #[test]
    fn clausen_and_closed_form_snapshot_noise() {
        for &t in &[1e-4, 0.3, 1.0, 2.0, 3.0, 4.5, 6.0] {
            let q = -integrate(|x: f64| (2.0 * (x / 2.0).sin()).abs().ln(), 0.0, t).unwrap();
            assert!(
                (clausen2(t) - q).abs() < 1e-12,
                "{t}: {} vs {q}",
                clausen2(t)
            );
        }
        for &b in &[1e-5, 0.002, 0.3, 1.0, 1.0903, 1.5, 1.9, 1.99, 1.999] {
            let g = inverse_sinc2_band_integral(b).unwrap();
            let e = b * snapshot_noise_at_unit_speed(b).unwrap();
            assert!(((g - e) / e).abs() < 1e-10, "b = {b}: {g} vs {e}");
        }
        assert!((inverse_sinc2_band_integral(0.0).unwrap() - 2.0 * PI).abs() < 1e-15);
        assert!(inverse_sinc2_band_integral(2.0).is_err());
        assert!((snapshot_noise(0.0, 2.0).unwrap() - PI).abs() < 1e-15);
    }
}

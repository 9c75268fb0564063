//! The Fourier transform of a code (III.18), its modulus on the band and invertibility.

use crate::code::Code;
use crate::error::{FlutterError, Result};
use num_complex::Complex64;
use photonlab_core::number::Num;
use photonlab_core::quad::minimize;
use std::f64::consts::PI;

/// Below `INVERTIBILITY_REL_TOL · sup|α̂|` the transform is treated as zero: the kernel is
/// declared not invertible.
///
/// `sup_ξ |α̂(ξ)| ≤ ‖α‖₁` (for a code, `‖α‖₁ = Δt Σ|α_k|`), so the threshold is relative to
/// the transform's own scale. At `1e-9` the deconvolution would amplify the noise by `1e9`
/// at that frequency, and the computed minimum of a kernel with an exact zero (accumulation
/// code) stays orders of magnitude below it, so the two cases are far apart.
pub const INVERTIBILITY_REL_TOL: f64 = 1e-9;

/// `sinc(x) = sin(πx) / (πx)`, with `sinc(0) = 1`.
///
/// ```
/// use photonlab_flutter::spectrum::sinc;
/// use std::f64::consts::PI;
/// assert_eq!(sinc(0.0), 1.0);
/// assert!(sinc(1.0).abs() < 1e-15);
/// assert!((sinc(0.5) - 2.0 / PI).abs() < 1e-15);
/// ```
pub fn sinc(x: f64) -> f64 {
    let y = PI * x;
    if y.abs() < 1e-4 {
        // Taylor series: error below y⁶/5040 < 1e-27.
        1.0 - y * y / 6.0 + y.powi(4) / 120.0
    } else {
        y.sin() / y
    }
}

/// `Σ_k α_k e^{-ikx}` by Horner's rule.
fn trig_poly(coeffs: &[f64], x: f64) -> Complex64 {
    let z = Complex64::from_polar(1.0, -x);
    coeffs
        .iter()
        .rev()
        .fold(Complex64::new(0.0, 0.0), |s, &a| s * z + a)
}

/// The Fourier transform of the code function (III.18):
/// `α̂(ξ) = Δt sinc(ξΔt/2π) e^{-iξΔt/2} Σ_k α_k e^{-ikξΔt}`.
///
/// Not the DFT of the coefficients: the factor `Δt sinc(ξΔt/2π)` is the blur inside each slot.
///
/// ```
/// use photonlab_flutter::{alpha_hat, Code};
/// let code = Code::new(vec![1.0, 0.0, 1.0, 1.0], 0.5)?;
/// // α̂(0) = ∫α (III.18), and |α̂| never exceeds ‖α‖₁.
/// assert!((alpha_hat(&code, 0.0).re - code.integral()).abs() < 1e-15);
/// assert!(alpha_hat(&code, 0.0).im.abs() < 1e-15);
/// assert!(alpha_hat(&code, 2.0).norm() <= code.l1_norm() + 1e-15);
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn alpha_hat(code: &Code, xi: f64) -> Complex64 {
    let x = xi * code.dt();
    // (III.18)
    trig_poly(code.coeffs(), x) * Complex64::from_polar(code.dt() * sinc(x / (2.0 * PI)), -x / 2.0)
}

/// `|α̂(ξ)|` (III.18), without the phase factors.
///
/// ```
/// use photonlab_flutter::{abs_alpha_hat, alpha_hat, BuiltinCode};
/// let c = BuiltinCode::Agrawal.code(0.5)?;
/// assert!((abs_alpha_hat(&c, 0.0) - c.integral().abs()).abs() < 1e-12); // |α̂(0)| = |∫α|
/// assert!((abs_alpha_hat(&c, 2.3) - alpha_hat(&c, 2.3).norm()).abs() < 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn abs_alpha_hat(code: &Code, xi: f64) -> f64 {
    let (slot, poly) = moduli(code, xi);
    code.dt() * slot * poly
}

/// The two moduli of III.18 at `ξ`: the slot's `|sinc(ξΔt/2π)|` and the code's
/// `|Σ_k α_k e^{-ikξΔt}|`, so that `|α̂| = Δt · slot · poly`.
fn moduli(code: &Code, xi: f64) -> (f64, f64) {
    let x = xi * code.dt();
    (
        sinc(x / (2.0 * PI)).abs(),
        trig_poly(code.coeffs(), x).norm(),
    )
}

/// `|α̂(ξ)| / Δt`, the modulus per unit slot length: what the band searches and integrals
/// use, since `|α̂|²` itself underflows to 0 for `Δt` below ~1e-154 (a code of `Δt` = 1e-300
/// read "vanishes at ξ = 0", where `|α̂(0)| = |∫α|`).
pub(crate) fn abs_alpha_hat_per_dt(code: &Code, xi: f64) -> f64 {
    let (slot, poly) = moduli(code, xi);
    slot * poly
}

/// Checks a velocity: finite and non-zero.
///
/// ```
/// use photonlab_flutter::spectrum::check_velocity;
/// assert!(check_velocity(-0.5).is_ok());
/// assert!(check_velocity(0.0).is_err());
/// assert!(check_velocity(f64::INFINITY).is_err());
/// ```
pub fn check_velocity(velocity: f64) -> Result<()> {
    if velocity.is_finite() && velocity != 0.0 {
        Ok(())
    } else {
        Err(FlutterError::param(
            "velocity",
            format!(
                "the velocity must be a finite non-zero number of pixels per unit time, got {velocity} \
                 (a still scene needs no deblurring: use a long exposure)", velocity = Num(velocity)),
        ))
    }
}

/// Checks that the slot blur `|v|Δt` is below 2: at `|v|Δt ≥ 2` the factor `sinc(vξΔt/2π)`
/// of (III.18) vanishes inside `[-π, π]` and no code can be inverted (ch. III §1 remark).
///
/// ```
/// use photonlab_flutter::spectrum::check_slot_blur;
/// assert!(check_slot_blur(1.0, 1.99).is_ok());
/// assert!(check_slot_blur(-4.0, 0.5).is_err()); // |v|Δt = 2
/// assert!(check_slot_blur(0.0, 1.0).is_err()); // not a velocity
/// ```
pub fn check_slot_blur(velocity: f64, dt: f64) -> Result<()> {
    check_velocity(velocity)?;
    let blur = velocity.abs() * dt;
    if blur < 2.0 {
        Ok(())
    } else {
        Err(FlutterError::param(
            "dt",
            format!(
                "the slot blur |`velocity`| x `dt` = {blur} pixels is >= 2: sinc(v xi dt / 2pi) \
                 vanishes inside [-pi, pi], so no code is invertible; use a smaller |`velocity`| \
                 or `dt`, |v|dt < 2 (|v|dt <= 1 for Thm III.2.1)",
                blur = Num(blur)
            ),
        ))
    }
}

/// `(ξ, |α̂(vξ)|)` on `n` equispaced points of `[-π, π]` (n ≥ 2).
///
/// ```
/// use photonlab_flutter::spectrum::abs_spectrum;
/// use photonlab_flutter::BuiltinCode;
/// let code = BuiltinCode::Agrawal.code(1.0)?;
/// let s = abs_spectrum(&code, 1.0, 65)?;
/// assert_eq!(s.len(), 65);
/// assert!(s.iter().all(|&(_, m)| m >= 0.0 && m <= code.l1_norm() + 1e-12));
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn abs_spectrum(code: &Code, velocity: f64, n: usize) -> Result<Vec<(f64, f64)>> {
    check_velocity(velocity)?;
    if n < 2 {
        return Err(FlutterError::param(
            "points",
            format!("at least 2 points are needed, got {n}"),
        ));
    }
    Ok((0..n)
        .map(|i| {
            let xi = -PI + 2.0 * PI * i as f64 / (n - 1) as f64;
            (xi, abs_alpha_hat(code, velocity * xi))
        })
        .collect())
}

/// The minima of a modulus on the half band `[0, π]`.
#[derive(Clone, Debug, PartialEq)]
pub struct BandMinima {
    /// The smallest modulus found on `[0, π]` (hence on `[-π, π]` for a Hermitian transform).
    pub min_abs: f64,
    /// Where it is reached (`ξ ∈ [0, π]`).
    pub argmin: f64,
    /// Every refined local minimum inside `(0, π)`, increasing: the places where the noise
    /// integrand `1/|α̂|²` peaks, used to split the quadrature.
    pub local_minima: Vec<f64>,
}

/// Finds the minima of `modulus_sq(ξ) = |f(ξ)|²` on `[0, π]`: a grid of `n` points, then
/// Brent's method around each grid minimum (the squared modulus is smooth at a zero, where
/// the modulus has a corner). Zeros of a transform are isolated points, so a grid finer than
/// the oscillation of the transform brackets each of them.
///
/// ```
/// use photonlab_flutter::spectrum::band_minima;
/// // |f(ξ)|² = (ξ − 1)² (ξ − 2)²: zeros at 1 and 2.
/// let m = band_minima(|x: f64| ((x - 1.0) * (x - 2.0)).powi(2), 64)?;
/// assert!(m.min_abs < 1e-6);
/// assert_eq!(m.local_minima.len(), 2);
/// assert!((m.local_minima[0] - 1.0).abs() < 1e-6 && (m.local_minima[1] - 2.0).abs() < 1e-6);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn band_minima(mut modulus_sq: impl FnMut(f64) -> f64, n: usize) -> Result<BandMinima> {
    let n = n.max(8);
    let step = PI / (n - 1) as f64;
    let xs: Vec<f64> = (0..n).map(|i| i as f64 * step).collect();
    let fs: Vec<f64> = xs.iter().map(|&x| modulus_sq(x)).collect();
    if let Some(i) = fs.iter().position(|f| !f.is_finite()) {
        return Err(FlutterError::param(
            "transform",
            format!("non-finite modulus at xi = {}", xs[i]),
        ));
    }
    let (mut best, mut best_x) = (fs[0], xs[0]);
    if fs[n - 1] < best {
        (best, best_x) = (fs[n - 1], xs[n - 1]);
    }
    let mut local = Vec::new();
    for i in 1..n - 1 {
        if fs[i] <= fs[i - 1] && fs[i] <= fs[i + 1] {
            // Brent in a local coordinate h = ξ - ξ_i, so that the tolerance is absolute in h
            // (minimize's relative part 1e-12·|h| stays tiny).
            let x0 = xs[i];
            let m = minimize(|h| modulus_sq(x0 + h), -step, step, 1e-15)?;
            let (x, f) = if m.fx < fs[i] {
                (x0 + m.x, m.fx)
            } else {
                (x0, fs[i])
            };
            if f < best {
                (best, best_x) = (f, x);
            }
            local.push(x.clamp(0.0, PI));
        }
    }
    local.retain(|&x| x > 0.0 && x < PI);
    local.dedup_by(|a, b| (*a - *b).abs() < 1e-14);
    Ok(BandMinima {
        min_abs: best.max(0.0).sqrt(),
        argmin: best_x,
        local_minima: local,
    })
}

/// The grid size used for a code at velocity `v`: about 32 points per oscillation of the
/// trigonometric polynomial `Σ α_k e^{-ikvΔtξ}` on `[0, π]`.
pub(crate) fn grid_size(code: &Code, velocity: f64) -> usize {
    let oscillations = code.len() as f64 * (velocity * code.dt()).abs() / 2.0;
    (64.0 + 32.0 * oscillations).min(4.0e6) as usize
}

/// Whether a code can be deconvolved at a velocity, and how well.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Invertibility {
    /// `min_{ξ∈[-π,π]} |α̂(vξ)|`.
    pub min_abs_ft: f64,
    /// A `ξ ∈ [0, π]` where the minimum is reached.
    pub argmin_xi: f64,
    /// `min_abs_ft > INVERTIBILITY_REL_TOL · ‖α‖₁`.
    pub invertible: bool,
    /// The threshold used, `INVERTIBILITY_REL_TOL · ‖α‖₁`.
    pub threshold: f64,
    /// The refined local minima of `|α̂(vξ)|` inside `(0, π)`.
    #[serde(skip)]
    pub local_minima: Vec<f64>,
}

/// Invertibility of a code at velocity `v`: `|α̂(vξ)| > 0` on `[-π, π]` (Thm III.1.3 needs
/// it for the deconvolution to exist). Refuses `|v|Δt ≥ 2` (never invertible).
///
/// Uses `|α̂(-ξ)| = |α̂(ξ)|` (real code) to search `[0, π]` only.
///
/// ```
/// use photonlab_flutter::{invertibility, BuiltinCode};
/// // The accumulation code (a long open shutter) has zeros on the band; Agrawal's does not.
/// let acc = BuiltinCode::Accumulation.code(1.0).unwrap();
/// let agrawal = BuiltinCode::Agrawal.code(1.0).unwrap();
/// assert!(!invertibility(&acc, 1.0).unwrap().invertible);
/// assert!(invertibility(&agrawal, 1.0).unwrap().invertible);
/// ```
pub fn invertibility(code: &Code, velocity: f64) -> Result<Invertibility> {
    check_slot_blur(velocity, code.dt())?;
    // Searched per unit slot length (`abs_alpha_hat_per_dt`), compared with the threshold
    // per unit slot length: the decision does not depend on Δt's magnitude, only on vΔt.
    let m = band_minima(
        |xi| abs_alpha_hat_per_dt(code, velocity * xi).powi(2),
        grid_size(code, velocity),
    )?;
    let threshold = INVERTIBILITY_REL_TOL * code.l1_norm();
    let coeffs_l1: f64 = code.coeffs().iter().map(|a| a.abs()).sum();
    Ok(Invertibility {
        min_abs_ft: m.min_abs * code.dt(),
        argmin_xi: m.argmin,
        invertible: m.min_abs > INVERTIBILITY_REL_TOL * coeffs_l1,
        threshold,
        local_minima: m.local_minima,
    })
}

#[allow(clippy::unwrap_used)]
#[cfg(test)]
mod tests {
    use super::*;
    use photonlab_core::quad::{integrate_with, QuadOptions};

    #[test]
    fn huge_values_print_in_exponent_form() {
        let e = check_slot_blur(1e308, 1.0).unwrap_err().to_string();
        assert!(e.contains("= 1e308 pixels"), "{e}");
        assert!(e.len() < 300, "{e}");
        let e = check_velocity(f64::INFINITY).unwrap_err().to_string();
        assert!(e.contains("got inf"), "{e}");
    }

    #[test]
    fn single_slot_is_a_sinc() {
        // α = 1_[0,Δt): α̂(ξ) = Δt sinc(ξΔt/2π) e^{-iξΔt/2} = (1 - e^{-iξΔt}) / (iξ).
        let c = Code::new(vec![1.0], 0.7).unwrap();
        for &xi in &[-5.0, -1.0, 0.3, 2.0, 9.0] {
            let expected = (Complex64::new(1.0, 0.0) - Complex64::from_polar(1.0, -xi * 0.7))
                / Complex64::new(0.0, xi);
            assert!((alpha_hat(&c, xi) - expected).norm() < 1e-14);
        }
        assert!((alpha_hat(&c, 0.0).re - 0.7).abs() < 1e-15);
    }

    #[test]
    fn transform_matches_direct_quadrature() {
        // α̂(ξ) = ∫ α(t) e^{-iξt} dt, computed slot by slot with the adaptive rule.
        let c = Code::new(vec![0.5, -1.0, 0.25, 2.0], 0.8).unwrap();
        for &xi in &[-3.0, 0.7, 2.5] {
            let mut re = 0.0;
            let mut im = 0.0;
            for (k, &a) in c.coeffs().iter().enumerate() {
                let (lo, hi) = (k as f64 * 0.8, (k + 1) as f64 * 0.8);
                let o = QuadOptions {
                    abs_tol: 1e-15,
                    ..QuadOptions::default()
                };
                re += a * integrate_with(|t| (xi * t).cos(), lo, hi, o).unwrap().value;
                im -= a * integrate_with(|t| (xi * t).sin(), lo, hi, o).unwrap().value;
            }
            assert!((alpha_hat(&c, xi) - Complex64::new(re, im)).norm() < 1e-12);
            assert!((abs_alpha_hat(&c, xi) - alpha_hat(&c, xi).norm()).abs() < 1e-13);
        }
    }
}

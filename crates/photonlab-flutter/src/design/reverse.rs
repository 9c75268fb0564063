//! Reverse engineering (thesis VII §2, Algorithm 1 with (VII.5)): the velocity density a
//! code is optimal for, and how far the code is from being optimal for any (Thm VII.2.1).

use crate::code::Code;
use crate::error::{FlutterError, Result};
use num_complex::Complex64;
use photonlab_core::number::Num;
use std::f64::consts::PI;

/// The largest grid of the reverse engineering (per half line).
pub const MAX_REVERSE_POINTS: usize = 1 << 21;

/// The density a code is optimal for.
#[derive(Clone, Debug, PartialEq)]
pub struct ReverseEngineered {
    /// The code's time step.
    pub dt: f64,
    /// The analysed range `[-v_max, v_max]`.
    pub v_max: f64,
    /// The velocities of the grid, increasing, symmetric about 0.
    pub velocities: Vec<f64>,
    /// `ρ` on the grid, normalised to unit mass.
    pub density: Vec<f64>,
    /// `[-a, a]` carrying 99% of the mass.
    pub support: [f64; 2],
    /// The mass of `|v| ≤ 0.05 v_max`.
    pub mass_near_zero: f64,
    /// The fraction of `ξ ∈ (0, π v_max)` where `|α̂(ξ)|` increases (0 for a code optimal for
    /// some density, Thm VII.2.1).
    pub increasing_fraction: f64,
    /// The fraction of `∫ ½ |v w̃'(πv)| dv` dropped by (VII.5) (where `|α̂|` increases).
    pub dropped_fraction: f64,
}

/// `(|α̂(ξ)|², d|α̂(ξ)|²/dξ)` from (III.18): `|α̂|² = Δt² sinc²(ξΔt/2π) |P(ξΔt)|²`,
/// `P(x) = Σ α_k e^{-ikx}`.
///
/// ```
/// use photonlab_flutter::reverse::abs_sq_and_derivative;
/// use photonlab_flutter::{abs_alpha_hat, BuiltinCode};
/// let c = BuiltinCode::Agrawal.code(0.5)?;
/// let (m, d) = abs_sq_and_derivative(&c, 1.3);
/// assert!((m - abs_alpha_hat(&c, 1.3).powi(2)).abs() < 1e-12 * m);
/// let h = 1e-6;
/// let fd = (abs_alpha_hat(&c, 1.3 + h).powi(2) - abs_alpha_hat(&c, 1.3 - h).powi(2)) / (2.0 * h);
/// assert!((d - fd).abs() < 1e-6 * fd.abs().max(1.0));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn abs_sq_and_derivative(code: &Code, xi: f64) -> (f64, f64) {
    let dt = code.dt();
    let x = xi * dt;
    let z = Complex64::from_polar(1.0, -x);
    // Horner for p(z) = Σ α_k z^k and p'(z); dP/dx = -i z p'(z).
    let mut p = Complex64::new(0.0, 0.0);
    let mut dp = Complex64::new(0.0, 0.0);
    for &a in code.coeffs().iter().rev() {
        dp = dp * z + p;
        p = p * z + a;
    }
    let dpx = Complex64::new(0.0, -1.0) * z * dp;
    let p2 = p.norm_sqr();
    let dp2 = 2.0 * (p.conj() * dpx).re; // d|P|²/dx
    let y = x / (2.0 * PI);
    let s = crate::code::spectrum::sinc(y);
    // sinc'(y) = (cos(πy) - sinc(y)) / y
    let ds = if y.abs() < 1e-6 {
        -PI * PI * y / 3.0
    } else {
        ((PI * y).cos() - s) / y
    };
    let m2 = dt * dt * s * s * p2;
    let dm2 = dt * dt * (2.0 * s * ds * (dt / (2.0 * PI)) * p2 + s * s * dt * dp2);
    (m2, dm2)
}

/// Algorithm 1 with (VII.5) on `|v| ≤ v_max` (default `2/Δt`).
///
/// `w̃(ξ) = |α̂(ξ)|⁴` and `ρ(v) = -½ v w̃'(πv) 1_{-v w̃'(πv) ≥ 0}`, normalised. A code is
/// optimal for some density iff `|α̂|` does not increase on `ξ > 0` (Thm VII.2.1); the
/// fraction of `ξ > 0` where it increases measures how far it is from that. The derivative
/// `w̃'` is exact (analytic derivative of (III.18)), evaluated on a grid of about 64 points per
/// oscillation of `α̂`. Beyond the default `v_max = 2/Δt`, `sinc(vξΔt/2π)` vanishes inside
/// the band and no code can be inverted (ch. III §1.3).
///
/// ```
/// use photonlab_flutter::{reverse_engineer, BuiltinCode};
/// let code = BuiltinCode::Agrawal.code(1.0).unwrap();
/// let r = reverse_engineer(&code, None).unwrap();
/// assert_eq!(r.velocities.len(), r.density.len());
/// assert!(r.density.iter().all(|&p| p >= 0.0));
/// ```
pub fn reverse_engineer(code: &Code, v_max: Option<f64>) -> Result<ReverseEngineered> {
    let dt = code.dt();
    let vmax = v_max.unwrap_or(2.0 / dt);
    if !(vmax.is_finite() && vmax > 0.0) {
        return Err(FlutterError::param(
            "vmax",
            format!(
                "the analysed range must be a finite positive velocity, got {vmax}",
                vmax = Num(vmax)
            ),
        ));
    }
    // P(ξΔt) has L oscillations per 2π/Δt in ξ, i.e. per 2/Δt in v: 64 points each.
    let per_unit = 64.0 * code.len() as f64 * dt / 2.0;
    let n = ((per_unit * vmax).ceil() as usize).clamp(1024, MAX_REVERSE_POINTS);
    let h = vmax / n as f64;
    let mut rho = Vec::with_capacity(n + 1);
    let mut increasing = 0usize;
    let (mut kept, mut dropped) = (0.0, 0.0);
    for i in 0..=n {
        let v = i as f64 * h;
        let (m2, dm2) = abs_sq_and_derivative(code, PI * v);
        // w̃' = d(|α̂|²)²/dξ = 2 |α̂|² d|α̂|²/dξ; ρ = -½ v w̃'(πv) where non-negative.
        let r = -v * m2 * dm2;
        if i > 0 && dm2 > 0.0 {
            increasing += 1;
        }
        if r >= 0.0 {
            kept += r;
            rho.push(r);
        } else {
            dropped -= r;
            rho.push(0.0);
        }
    }
    // Trapezoid cumulative mass on [0, v_max] (the density is even).
    let mut cum = vec![0.0; n + 1];
    for i in 1..=n {
        cum[i] = cum[i - 1] + 0.5 * h * (rho[i - 1] + rho[i]);
    }
    let half = cum[n];
    if !(half > 0.0 && half.is_finite()) {
        return Err(FlutterError::invalid_code(format!(
            "|alpha_hat| never decreases on the analysed range v in [0, {vmax}] (`vmax`, with \
             `dt` = {dt}): the code is optimal for no velocity density there (Thm VII.2.1)",
            vmax = Num(vmax),
            dt = Num(dt)
        )));
    }
    let at = |target: f64| -> f64 {
        // The velocity where the cumulative half mass reaches `target`.
        let j = cum.partition_point(|&c| c < target).clamp(1, n);
        let (c0, c1) = (cum[j - 1], cum[j]);
        let f = if c1 > c0 {
            (target - c0) / (c1 - c0)
        } else {
            0.0
        };
        (j as f64 - 1.0 + f) * h
    };
    let mass_upto = |v: f64| -> f64 {
        let x = (v / h).clamp(0.0, n as f64);
        let j = (x.floor() as usize).min(n - 1);
        let f = x - j as f64;
        cum[j] + f * (cum[j + 1] - cum[j])
    };
    let a = at(0.99 * half);
    let near = mass_upto(0.05 * vmax) / half;
    let norm = 1.0 / (2.0 * half);
    let mut velocities = Vec::with_capacity(2 * n + 1);
    let mut density = Vec::with_capacity(2 * n + 1);
    for i in (1..=n).rev() {
        velocities.push(-(i as f64) * h);
        density.push(rho[i] * norm);
    }
    for i in 0..=n {
        velocities.push(i as f64 * h);
        density.push(rho[i] * norm);
    }
    Ok(ReverseEngineered {
        dt,
        v_max: vmax,
        velocities,
        density,
        support: [-a, a],
        mass_near_zero: near,
        increasing_fraction: increasing as f64 / n as f64,
        dropped_fraction: if kept + dropped > 0.0 {
            dropped / (kept + dropped)
        } else {
            0.0
        },
    })
}

#[allow(clippy::unwrap_used)]
#[cfg(test)]
mod tests {
    use super::*;
    use crate::code::catalog::BuiltinCode;
    use crate::code::spectrum::abs_alpha_hat;
    use crate::design::optimal::{design, Constraint, DesignConfig};
    use crate::theory::density::VelocityDensity;

    #[test]
    fn derivative_is_exact() {
        let c = BuiltinCode::Random.code(0.7).unwrap();
        for &xi in &[0.0, 0.3, 1.7, 4.0] {
            let (m2, d) = abs_sq_and_derivative(&c, xi);
            assert!((m2 - abs_alpha_hat(&c, xi).powi(2)).abs() < 1e-10 * m2.max(1.0));
            let h = 1e-6;
            let fd =
                (abs_alpha_hat(&c, xi + h).powi(2) - abs_alpha_hat(&c, xi - h).powi(2)) / (2.0 * h);
            assert!(
                (fd - d).abs() < 1e-5 * d.abs().max(1.0),
                "{xi}: {fd} vs {d}"
            );
        }
    }

    #[test]
    fn snapshot_code_density_is_the_closed_form() {
        // One slot of Δt: w̃ = (Δt sinc(ξΔt/2π))⁴ decreases on (0, 2π/Δt), never increases.
        let c = Code::new(vec![1.0], 0.5).unwrap();
        let r = reverse_engineer(&c, None).unwrap();
        assert!(r.increasing_fraction < 1e-12 && r.dropped_fraction < 1e-12);
        // ρ ∝ -v d/dξ sinc⁴(ξΔt/2π) at ξ = πv; compare shapes at a few velocities.
        let exact = |v: f64| {
            let y = v * 0.5 / 2.0;
            let s = crate::code::spectrum::sinc(y);
            let ds = ((PI * y).cos() - s) / y;
            -v * 4.0 * s.powi(3) * ds
        };
        let i1 = r.velocities.iter().position(|&v| v >= 1.0).unwrap();
        let i2 = r.velocities.iter().position(|&v| v >= 2.5).unwrap();
        let ratio = r.density[i1] / r.density[i2];
        let expected = exact(r.velocities[i1]) / exact(r.velocities[i2]);
        assert!((ratio / expected - 1.0).abs() < 1e-9);
        let mass: f64 = r
            .density
            .windows(2)
            .zip(r.velocities.windows(2))
            .map(|(d, v)| 0.5 * (d[0] + d[1]) * (v[1] - v[0]))
            .sum();
        assert!((mass - 1.0).abs() < 1e-9);
    }

    #[test]
    fn designed_code_gives_back_its_density() {
        // Thm VII.2.1: the optimal code of ρ reverse-engineers to ρ (up to truncation).
        let d = VelocityDensity::uniform(1.0).unwrap();
        let des = design(
            &d,
            &DesignConfig {
                length: 208,
                exposure_factor: 60.0,
                constraint: Constraint::Numerical,
                seed: 0,
            },
        )
        .unwrap();
        let r = reverse_engineer(&des.code, None).unwrap();
        // The derivative of |α̂|⁴ amplifies the ripple of the truncated code, so compare
        // distribution functions (Kolmogorov distance) and the mass inside the support.
        let (mut cum, mut ks, mut inside) = (0.0, 0.0_f64, 0.0);
        for (w, v) in r.density.windows(2).zip(r.velocities.windows(2)) {
            let m = 0.5 * (w[0] + w[1]) * (v[1] - v[0]);
            cum += m;
            if v[1].abs() <= 1.0 || v[0].abs() < 1.0 {
                inside += m;
            }
            let exact = (0.5 * (v[1].clamp(-1.0, 1.0) + 1.0)).clamp(0.0, 1.0);
            ks = ks.max((cum - exact).abs());
        }
        assert!(inside > 0.99, "{inside}");
        assert!(ks < 0.02, "{ks}");
        assert!(
            (r.mass_near_zero - 0.05 * r.v_max).abs() < 0.02,
            "{}",
            r.mass_near_zero
        );
        assert!(r.support[1] > 0.9 && r.support[1] < 1.3, "{:?}", r.support);
    }

    #[test]
    fn agrawal_code_is_far_from_optimal() {
        let c = BuiltinCode::Agrawal.code(1.0).unwrap();
        let r = reverse_engineer(&c, None).unwrap();
        assert!(r.increasing_fraction > 0.2, "{}", r.increasing_fraction);
        // Its large DC peak: a still background (thesis Fig. A.21).
        assert!(r.mass_near_zero > 0.05, "{}", r.mass_near_zero);
        assert!(reverse_engineer(&c, Some(0.0)).is_err());
    }
}

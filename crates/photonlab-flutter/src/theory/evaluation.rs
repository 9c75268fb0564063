//! The figures a code is judged by against a velocity density (thesis ch. VII, VIII §1–§3):
//! the best snapshot on average (VII §3, Thm VII.3.1), the efficiency `R(v)` (VIII.1), its
//! average (VIII.2) and risk (VIII.3), and the expected noise (VII.1).

use crate::code::spectrum::{abs_alpha_hat, invertibility, INVERTIBILITY_REL_TOL};
use crate::code::Code;
use crate::error::{FlutterError, Result};
use crate::theory::density::VelocityDensity;
use crate::theory::snr::{check_analog, noise_factor, ShutterKind};
use photonlab_core::number::Num;
use photonlab_core::quad::{integrate_with, minimize, QuadOptions};
use photonlab_core::CoreError;
use rayon::prelude::*;
use std::collections::HashMap;
use std::f64::consts::PI;

// The snapshot noise in closed form at its historical paths `evaluation::snapshot_noise`, ….
pub use crate::theory::snapshot::{clausen2, inverse_sinc2_band_integral, snapshot_noise};

// ---------------------------------------------------------------------------------------
// Expectations over a density
// ---------------------------------------------------------------------------------------

/// The noise integral of the efficiency: 1e-9 relative is far below the figures' precision.
const BAND_QUAD: QuadOptions = QuadOptions {
    rel_tol: 1e-9,
    abs_tol: 1e-300,
    max_intervals: 600,
};

const EXPECT_QUAD: QuadOptions = QuadOptions {
    rel_tol: 1e-8,
    abs_tol: 1e-11,
    max_intervals: 400,
};

/// `∫ f(v) ρ(v) dv` for an even `f`: `Σ m_i f(v_i) + 2 ∫_0^s f ρ_c`.
fn expect_even(
    density: &VelocityDensity,
    opts: QuadOptions,
    mut f: impl FnMut(f64) -> Result<f64>,
) -> Result<f64> {
    let mut total = 0.0;
    for &(v, m) in density.atoms() {
        total += m * f(v)?;
    }
    let s = density.continuous_support();
    if s > 0.0 {
        let mut err = None;
        let q = integrate_with(
            |v| match f(v) {
                Ok(x) => x * density.pdf(v),
                Err(e) => {
                    err.get_or_insert(e);
                    f64::NAN
                }
            },
            0.0,
            s,
            opts,
        );
        if let Some(e) = err {
            return Err(e);
        }
        total += 2.0 * q?.value;
    }
    Ok(total)
}

// ---------------------------------------------------------------------------------------
// Best snapshot on average (VII §3)
// ---------------------------------------------------------------------------------------

/// The best snapshot on average for a density (VII §3, Thm VII.3.1).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct SnapshotOnAverage {
    /// `Δt*`, minimising the expected snapshot noise `E(Δt)`.
    pub best_exposure: f64,
    /// `v_max Δt*` in pixels, the best blur on average: it depends on the shape of the
    /// density only (scale invariant, Thm VII.3.1; Cor VII.3.2 for the thesis' densities).
    pub best_blur_on_average: f64,
    /// `E(Δt*)`.
    pub expected_noise: f64,
    /// The density's `v_max`.
    pub v_max: f64,
}

/// `E(Δt) = ∫ ρ(v) ∫_{-π}^{π} ξ²v²Δt / (4 sin²(ξvΔt/2)) dξ dv` (VII §3), for
/// `0 < Δt < 2/v_max`. The inner integral is in closed form
/// ([`inverse_sinc2_band_integral`]); the outer one is adaptive (its integrand peaks at
/// `v_max` as `Δt → 2/v_max`).
///
/// ```
/// use photonlab_flutter::design::{snapshot_noise, snapshot_noise_on_average};
/// use photonlab_flutter::VelocityDensity;
/// // For a point mass the average is the snapshot noise at that speed.
/// let e = snapshot_noise_on_average(&VelocityDensity::delta(1.5)?, 0.5)?;
/// assert!((e / snapshot_noise(1.5, 0.5)? - 1.0).abs() < 1e-9);
/// // The exposure must keep v_max Δt below 2.
/// assert!(snapshot_noise_on_average(&VelocityDensity::uniform(1.0)?, 2.0).is_err());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn snapshot_noise_on_average(density: &VelocityDensity, dt: f64) -> Result<f64> {
    let vmax = density.v_max();
    if !(dt.is_finite() && dt > 0.0 && vmax * dt < 2.0) {
        return Err(FlutterError::param(
            "dt",
            format!(
                "the snapshot exposure must lie in (0, 2/v_max) = (0, {}), got {dt}",
                2.0 / vmax,
                dt = Num(dt)
            ),
        ));
    }
    expect_even(
        density,
        QuadOptions {
            rel_tol: 1e-12,
            abs_tol: 1e-300,
            max_intervals: 2000,
        },
        |v| snapshot_noise(v, dt),
    )
}

/// The best snapshot on average (VII §3): a scan of `b = v_max Δt` over `(0, 2)` brackets
/// the minimum of `E`, Brent's method refines it to `1e-10` in `b`.
///
/// ```
/// use photonlab_flutter::{best_snapshot_on_average, VelocityDensity};
/// let d = VelocityDensity::uniform(1.0).unwrap();
/// let s = best_snapshot_on_average(&d).unwrap();
/// assert!((s.best_blur_on_average - 1.514).abs() < 1e-3); // docs/flutter/design.md
/// ```
///
/// ```
/// use photonlab_flutter::{best_snapshot, best_snapshot_on_average, VelocityDensity};
/// // For a point mass at S the best snapshot on average is the best snapshot at S (Thm V.1.2).
/// let s = best_snapshot_on_average(&VelocityDensity::delta(2.0)?)?;
/// assert!((s.best_exposure / best_snapshot(2.0)?.best_exposure - 1.0).abs() < 1e-6);
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn best_snapshot_on_average(density: &VelocityDensity) -> Result<SnapshotOnAverage> {
    let vmax = density.v_max();
    let e_of_b = |b: f64| snapshot_noise_on_average(density, b / vmax).unwrap_or(f64::INFINITY);
    let mut grid: Vec<f64> = (1..64).map(|i| i as f64 / 32.0).collect();
    grid.extend([1.98, 1.99, 1.995, 1.999, 1.9999]);
    let values: Vec<f64> = grid.iter().map(|&b| e_of_b(b)).collect();
    let (i, _) =
        values.iter().enumerate().fold(
            (0, f64::INFINITY),
            |(bi, bv), (i, &v)| if v < bv { (i, v) } else { (bi, bv) },
        );
    if !values[i].is_finite() {
        return Err(FlutterError::param(
            "density",
            "the expected snapshot noise is infinite for every exposure",
        ));
    }
    let lo = if i == 0 { 1e-6 } else { grid[i - 1] };
    let hi = if i + 1 == grid.len() {
        2.0 - 1e-9
    } else {
        grid[i + 1]
    };
    let m = minimize(e_of_b, lo, hi, 1e-10)?;
    let (b, e) = if m.fx <= values[i] {
        (m.x, m.fx)
    } else {
        (grid[i], values[i])
    };
    Ok(SnapshotOnAverage {
        best_exposure: b / vmax,
        best_blur_on_average: b,
        expected_noise: e,
        v_max: vmax,
    })
}

// ---------------------------------------------------------------------------------------
// Efficiency (VIII.1–VIII.3) and expected noise (VII.1)
// ---------------------------------------------------------------------------------------

/// Below `NEAR_SINGULAR_REL · ‖α‖₁`, `min |α̂(vξ)|` counts as a zero for the efficiency: the
/// noise is amplified by more than `1/NEAR_SINGULAR_REL²` at that frequency, `R` is small and
/// tends to 0 there, and resolving the integral's peak would cost many subdivisions per
/// velocity for a change of the average gain below its precision.
pub const NEAR_SINGULAR_REL: f64 = 1e-5;

/// `(R(v), N(α, v))` at one velocity: `R = √(N_snapshot(v, Δt*) / N(α, v))` (VIII.1),
/// `R = 0` and `N = ∞` where the code is not invertible (or nearly: [`NEAR_SINGULAR_REL`]).
/// At `v = 0`, `N = 2π ‖α‖² / |α̂(0)|²` (the limit of Thm III.1.3).
///
/// `R(v)` compares the code at `v` with the best snapshot *on average* (exposure `Δt*` for
/// every `v`), not with the best snapshot at `v`: for `ρ = δ_S` both coincide and `R(S)` is
/// the gain of ch. VI, bounded by 1.17 (Cor VI.1.7), approached as `c → ∞` with `c/L → 0`.
///
/// ```
/// use photonlab_flutter::design::{efficiency_at, snapshot_noise};
/// use photonlab_flutter::{best_snapshot, Code, ShutterKind};
/// use std::f64::consts::PI;
/// // The best snapshot itself has efficiency 1 at its own velocity.
/// let dt = best_snapshot(1.0)?.best_exposure;
/// let snap = Code::new(vec![1.0], dt)?;
/// let (r, n) = efficiency_at(&snap, ShutterKind::Numerical, dt, 1.0)?;
/// assert!((r - 1.0).abs() < 1e-9);
/// assert!((n / snapshot_noise(1.0, dt)? - 1.0).abs() < 1e-9);
/// // At v = 0, N = 2π ‖α‖₂² / |α̂(0)|² = 2π / Δt.
/// let (_, n0) = efficiency_at(&snap, ShutterKind::Numerical, dt, 0.0)?;
/// assert!((n0 - 2.0 * PI / dt).abs() < 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn efficiency_at(
    code: &Code,
    kind: ShutterKind,
    best_exposure: f64,
    v: f64,
) -> Result<(f64, f64)> {
    if kind == ShutterKind::Analog {
        check_analog(code)?;
    }
    let snap = snapshot_noise(v, best_exposure)?;
    let n = if v == 0.0 {
        let a0 = abs_alpha_hat(code, 0.0);
        if a0 > INVERTIBILITY_REL_TOL * code.l1_norm() {
            2.0 * PI * noise_factor(code, kind) / (a0 * a0)
        } else {
            f64::INFINITY
        }
    } else if v.abs() * code.dt() >= 2.0 {
        f64::INFINITY
    } else {
        let inv = invertibility(code, v)?;
        if !inv.invertible || inv.min_abs_ft < NEAR_SINGULAR_REL * code.l1_norm() {
            f64::INFINITY
        } else {
            // Thm III.1.3 / IV.1.2: N = ‖α‖² ∫ dξ / |α̂(vξ)|², split at the local minima.
            // Each peak of 1/|α̂|² at an end of a piece; symmetry |α̂(-ξ)| = |α̂(ξ)|.
            let mut pts = vec![0.0];
            pts.extend(
                inv.local_minima
                    .iter()
                    .copied()
                    .filter(|&b| b > 0.0 && b < PI),
            );
            pts.push(PI);
            let mut total = 0.0;
            for w in pts.windows(2) {
                if w[1] <= w[0] {
                    continue;
                }
                let q = integrate_with(
                    |xi| abs_alpha_hat(code, v * xi).powi(-2),
                    w[0],
                    w[1],
                    BAND_QUAD,
                );
                match q {
                    Ok(q) => total += q.value,
                    // Not resolved with the budget: a near-zero, invertible in name only.
                    Err(CoreError::Limits(_)) => {
                        total = f64::INFINITY;
                        break;
                    }
                    Err(e) => return Err(e.into()),
                }
            }
            noise_factor(code, kind) * 2.0 * total
        }
    };
    let r = if n.is_finite() {
        (snap / n).sqrt()
    } else {
        0.0
    };
    Ok((r, n))
}

/// A code's performance on a density.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Performance {
    /// `∫ R(v) ρ(v) dv` (VIII.2).
    pub average_gain: f64,
    /// `√(∫ (R(v) - average)² ρ(v) dv)` (VIII.3).
    pub risk: f64,
    /// `∫ ρ(v) N(α, v) dv` (VII.1, with the constraint's noise factor); `∞` when the code is
    /// not invertible at some velocity of the support.
    pub expected_noise: f64,
    /// `√(E(Δt*) / expected_noise)`: the gain in expected noise over the best snapshot on
    /// average.
    pub expected_noise_gain: f64,
}

/// The performance of `code` on `density` against the best snapshot on average.
///
/// ```
/// use photonlab_flutter::design::{best_snapshot_on_average, evaluate};
/// use photonlab_flutter::{gain_vs_best_snapshot, BuiltinCode, ShutterKind, VelocityDensity};
/// // For ρ = δ_S the efficiency R(S) is the gain over the best snapshot at S (VIII.1).
/// let rho = VelocityDensity::delta(1.0)?;
/// let snap = best_snapshot_on_average(&rho)?;
/// let code = BuiltinCode::Agrawal.code(1.0)?;
/// let p = evaluate(&code, ShutterKind::Numerical, &rho, &snap)?;
/// let g = gain_vs_best_snapshot(&code, 1.0, ShutterKind::Numerical)?;
/// assert!((p.average_gain / g - 1.0).abs() < 1e-6);
/// assert!(p.risk.abs() < 1e-9); // one velocity: no spread
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn evaluate(
    code: &Code,
    kind: ShutterKind,
    density: &VelocityDensity,
    snapshot: &SnapshotOnAverage,
) -> Result<Performance> {
    let mut cache: HashMap<u64, (f64, f64)> = HashMap::new();
    let mut get = |v: f64| -> Result<(f64, f64)> {
        let key = v.abs().to_bits();
        if let Some(&x) = cache.get(&key) {
            return Ok(x);
        }
        let x = efficiency_at(code, kind, snapshot.best_exposure, v.abs())?;
        cache.insert(key, x);
        Ok(x)
    };
    let mut singular = false;
    let mean = expect_even(density, EXPECT_QUAD, |v| {
        let (r, n) = get(v)?;
        singular |= !n.is_finite();
        Ok(r)
    })?;
    let var = expect_even(density, EXPECT_QUAD, |v| Ok((get(v)?.0 - mean).powi(2)))?;
    let noise = if singular {
        f64::INFINITY
    } else {
        expect_even(
            density,
            QuadOptions {
                rel_tol: 1e-9,
                abs_tol: 1e-300,
                max_intervals: 400,
            },
            |v| {
                let n = get(v)?.1;
                Ok(if n.is_finite() { n } else { f64::MAX })
            },
        )?
    };
    Ok(Performance {
        average_gain: mean,
        risk: var.max(0.0).sqrt(),
        expected_noise: noise,
        expected_noise_gain: (snapshot.expected_noise / noise).sqrt(),
    })
}

/// One row of an efficiency table.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct EfficiencyPoint {
    /// The velocity `v`.
    pub v: f64,
    /// `R(v)` (VIII.1).
    pub efficiency: f64,
    /// The continuous density `ρ(v)` (0 for point masses).
    pub density: f64,
    /// The point mass at `v` (0 on grid rows).
    pub mass: f64,
}

/// `R(v)` on `points` equispaced velocities of `[-v_max, v_max]` plus a row per point mass,
/// sorted by `v` (computed in parallel, identical at any thread count).
///
/// ```
/// use photonlab_flutter::design::{best_snapshot_on_average, efficiency_curve};
/// use photonlab_flutter::{BuiltinCode, ShutterKind, VelocityDensity};
/// let rho = VelocityDensity::uniform(1.0)?;
/// let snap = best_snapshot_on_average(&rho)?;
/// let code = BuiltinCode::Agrawal.code(snap.best_exposure / 4.0)?;
/// let curve = efficiency_curve(&code, ShutterKind::Numerical, &rho, &snap, 11)?;
/// assert!(curve.len() >= 11);
/// assert!(curve.iter().all(|p| p.efficiency >= 0.0 && p.v.abs() <= 1.0 + 1e-12));
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn efficiency_curve(
    code: &Code,
    kind: ShutterKind,
    density: &VelocityDensity,
    snapshot: &SnapshotOnAverage,
    points: usize,
) -> Result<Vec<EfficiencyPoint>> {
    let vmax = density.v_max();
    let n = points.max(2);
    let mut vs: Vec<(f64, f64)> = if density.is_atomic() {
        Vec::new()
    } else {
        (0..n)
            .map(|i| (-vmax + 2.0 * vmax * i as f64 / (n - 1) as f64, 0.0))
            .collect()
    };
    vs.extend(density.atoms().iter().copied());
    vs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let rows: Result<Vec<EfficiencyPoint>> = vs
        .par_iter()
        .map(|&(v, m)| {
            let (r, _) = efficiency_at(code, kind, snapshot.best_exposure, v.abs())?;
            Ok(EfficiencyPoint {
                v,
                efficiency: r,
                density: density.pdf(v),
                mass: m,
            })
        })
        .collect();
    rows
}

/// A reference code and its performance.
#[derive(Clone, Debug, PartialEq)]
pub struct Reference {
    /// What it is.
    pub name: String,
    /// The code.
    pub code: Code,
    /// Its performance on the density.
    pub performance: Performance,
}

#[allow(clippy::unwrap_used)]
#[cfg(test)]
mod tests {
    use super::*;
    use crate::theory::snapshot::best_snapshot;

    #[test]
    fn best_snapshot_on_average_matches_the_thesis() {
        // Cor VII.3.2; δ_v: Thm V.1.2
        // The thesis prints lower best blurs. For the uniform law an independent brute-force
        // double sum of E(Δt) has its minimum where this one is; for the Gaussian E is flat
        // near 2 because ρ(v_max) = e^{-8}ρ(0) makes the divergence at Δt = 2/v_max weak: the
        // printed values come from the thesis' coarse Simpson scan (docs/flutter/fidelity.md).
        let u = best_snapshot_on_average(&VelocityDensity::uniform(1.0).unwrap()).unwrap();
        assert!((u.best_blur_on_average - 1.5141).abs() < 1e-3, "{u:?}");
        assert!((u.expected_noise - 5.6908).abs() < 1e-3, "{u:?}");
        let g = best_snapshot_on_average(&VelocityDensity::gaussian(0.25).unwrap()).unwrap();
        assert!((g.best_blur_on_average - 1.9972).abs() < 1e-3, "{g:?}");
        let d = best_snapshot_on_average(&VelocityDensity::delta(3.0).unwrap()).unwrap();
        let b = best_snapshot(3.0).unwrap();
        assert!((d.best_blur_on_average - b.best_blur).abs() < 1e-6);
        assert!(((d.expected_noise - b.noise_integral) / b.noise_integral).abs() < 1e-10);
        // A real minimum: neighbours are worse.
        let gd = VelocityDensity::gaussian(0.25).unwrap();
        for dt in [0.99 * g.best_exposure, 0.5 * (g.best_exposure + 2.0)] {
            assert!(snapshot_noise_on_average(&gd, dt).unwrap() > g.expected_noise);
        }
    }

    #[test]
    fn best_blur_on_average_is_scale_invariant() {
        // Thm VII.3.1: ρ_s(v) = sρ(sv) has Δt*_s = sΔt*, so v_max Δt* is constant.
        for d in [
            VelocityDensity::gaussian(0.25).unwrap(),
            VelocityDensity::uniform(1.0).unwrap(),
            VelocityDensity::trimodal(0.9, 2.0).unwrap(),
        ] {
            let b0 = best_snapshot_on_average(&d).unwrap();
            for s in [0.1, 3.0, 40.0] {
                let ds = d.scaled(s).unwrap();
                let bs = best_snapshot_on_average(&ds).unwrap();
                assert!((bs.best_blur_on_average - b0.best_blur_on_average).abs() < 1e-7);
                assert!(((bs.best_exposure / b0.best_exposure - s) / s).abs() < 1e-7);
                // E_s(Δt) = E(Δt/s)/s.
                assert!(
                    ((bs.expected_noise * s - b0.expected_noise) / b0.expected_noise).abs() < 1e-9
                );
            }
        }
    }
}

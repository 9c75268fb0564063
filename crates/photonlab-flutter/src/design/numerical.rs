//! The optimal numerical code for a velocity density in closed form (Thm VII.1.1,
//! Cor VII.1.2): `|α̂*| = w^{1/4}` discretised by Thm III.2.1, its time step, and its
//! transform against the ideal one.

use crate::code::discretize::{discretize, sinc_beta_hat, SlotPhase};
use crate::code::spectrum::abs_alpha_hat;
use crate::code::Code;
use crate::error::{FlutterError, Result};
use crate::theory::density::VelocityDensity;
use crate::theory::evaluation::SnapshotOnAverage;
use num_complex::Complex64;
use photonlab_core::number::Num;
use std::f64::consts::PI;

/// The longest designed code (a guard for run time, not a theoretical limit).
pub const MAX_DESIGN_LEN: usize = crate::code::MAX_CODE_LENGTH;

/// The optimal transform modulus `|α̂*(ξ)| = w(ξ)^{1/4}` (Thm VII.1.1).
///
/// ```
/// use photonlab_flutter::design::ideal_modulus;
/// use photonlab_flutter::VelocityDensity;
/// // ρ = δ_2: w = 1/2 on |ξ| ≤ 2π and 0 beyond.
/// let rho = VelocityDensity::delta(2.0)?;
/// assert!((ideal_modulus(&rho, 1.0) - 0.5f64.powf(0.25)).abs() < 1e-15);
/// assert_eq!(ideal_modulus(&rho, 7.0), 0.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn ideal_modulus(density: &VelocityDensity, xi: f64) -> f64 {
    density.w(xi).powf(0.25)
}

/// The least exposure factor `c` a design takes: a code spanning a millionth of the best
/// snapshot's exposure. Far below it the expected-noise integrands overflow
/// (`--exposure-factor 1e-300` read "non-finite values: the integrand is not integrable").
pub const MIN_EXPOSURE_FACTOR: f64 = 1e-6;

/// Checks `L`, `c` and returns the code's time step `Δt = c Δt*/L` (Cor VII.1.2 needs
/// `v_max Δt ≤ 1`).
///
/// The best snapshot on average has exposure `Δt*` (VII §3); its "best blur on average"
/// `v_max Δt*` depends only on the shape of the density (Thm VII.3.1). A code of `L` slots
/// with exposure factor `c` has time step `Δt = c Δt* / L`: it spans `c` times the snapshot's
/// exposure, and `v_max Δt ≤ 1` reads `c · (v_max Δt*) / L ≤ 1`. The expected noise
/// `∫ ρ(v) N(α, v) dv` of codes is compared at the same exposure budget `L Δt`.
///
/// ```
/// use photonlab_flutter::design::{best_snapshot_on_average, design_time_step};
/// use photonlab_flutter::VelocityDensity;
/// // Δt = c Δt* / L: 52 slots spanning twice the best snapshot's exposure.
/// let rho = VelocityDensity::gaussian(0.25)?;
/// let snap = best_snapshot_on_average(&rho)?;
/// let dt = design_time_step(&snap, 52, 2.0)?;
/// assert!((dt - 2.0 * snap.best_exposure / 52.0).abs() < 1e-15);
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn design_time_step(
    snapshot: &SnapshotOnAverage,
    length: usize,
    exposure_factor: f64,
) -> Result<f64> {
    if length == 0 || length > MAX_DESIGN_LEN {
        return Err(FlutterError::param(
            "length",
            format!("the code length must be in 1..={MAX_DESIGN_LEN}, got {length}"),
        ));
    }
    if !(exposure_factor.is_finite() && exposure_factor >= MIN_EXPOSURE_FACTOR) {
        return Err(FlutterError::param(
            "exposure_factor",
            format!(
                "{exposure_factor}: use a factor of at least {MIN_EXPOSURE_FACTOR:e}",
                exposure_factor = Num(exposure_factor)
            ),
        ));
    }
    let dt = exposure_factor * snapshot.best_exposure / length as f64;
    let blur = snapshot.v_max * dt;
    if blur > 1.0 + 1e-12 {
        return Err(FlutterError::param(
            "exposure_factor",
            format!(
                "the slot blur v_max*dt = c*(v_max dt*)/L = {exposure_factor}*{:.6}/{length} = {blur:.6} \
                 pixels exceeds 1 (Cor VII.1.2 needs v_max*dt <= 1): use `length` >= {} or \
                 `exposure_factor` <= {:.4}",
                snapshot.best_blur_on_average,
                (exposure_factor * snapshot.best_blur_on_average).ceil(),
                length as f64 / snapshot.best_blur_on_average, exposure_factor = Num(exposure_factor)),
        ));
    }
    Ok(dt)
}

/// The optimal numerical code of length `len` and time step `dt` (Cor VII.1.2): Thm
/// III.2.1 with `β̂ = w^{1/4}` at velocity `v_max`, slots `k ∈ code_index_range(len)`, the
/// half-slot phase dropped, normalised so that the largest tap is `+1` (the numerical SNR
/// is scale invariant).
///
/// For a density made of point masses `w^{1/4}` is a staircase; it is discretised exactly
/// as a sum of boxes ("layer cake"), each by Thm III.2.1 at its own speed, so that no jump
/// falls inside a quadrature interval.
///
/// ```
/// use photonlab_flutter::design::{best_snapshot_on_average, design_time_step, numerical_code};
/// use photonlab_flutter::{invertibility, VelocityDensity};
/// // Cor VII.1.2 for a Gaussian density, 52 slots spanning twice the best snapshot's exposure.
/// let rho = VelocityDensity::gaussian(0.25)?;
/// let snap = best_snapshot_on_average(&rho)?;
/// let dt = design_time_step(&snap, 52, 2.0)?;
/// let code = numerical_code(&rho, 52, dt)?;
/// assert_eq!((code.len(), code.dt()), (52, dt));
/// assert!(invertibility(&code, rho.v_max())?.invertible);
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn numerical_code(density: &VelocityDensity, len: usize, dt: f64) -> Result<Code> {
    let vmax = density.v_max();
    let raw: Vec<f64> = if density.is_atomic() {
        let speeds = density.atom_speeds();
        let n = speeds.len();
        // W_j = Σ_{i ≥ j} m_i / a_i: the value of w on (π a_{j-1}, π a_j].
        let mut tail = vec![0.0; n + 1];
        for j in (0..n).rev() {
            tail[j] = tail[j + 1] + speeds[j].1 / speeds[j].0;
        }
        let mut acc = vec![0.0; len];
        for (j, &(a, _)) in speeds.iter().enumerate() {
            let h = tail[j].powf(0.25) - tail[j + 1].powf(0.25);
            if h == 0.0 {
                continue;
            }
            let c = discretize(sinc_beta_hat(a), a, dt, len, SlotPhase::Drop)?;
            for (s, x) in acc.iter_mut().zip(c.coeffs()) {
                *s += h * x;
            }
        }
        acc
    } else {
        discretize(
            |xi| Complex64::new(ideal_modulus(density, xi), 0.0),
            vmax,
            dt,
            len,
            SlotPhase::Drop,
        )?
        .coeffs()
        .to_vec()
    };
    let peak = raw
        .iter()
        .fold(0.0_f64, |m, &a| if a.abs() > m.abs() { a } else { m });
    if peak == 0.0 || !peak.is_finite() {
        return Err(FlutterError::invalid_code("the designed code is zero"));
    }
    Code::new(raw.iter().map(|a| a / peak).collect(), dt)
}

/// `λ` minimising `∫ (λ|α̂| - w^{1/4})²` on `[0, π v_max]` (the code's scale is free): the
/// factor that puts a code's transform on the ideal one (plots, convergence tests).
///
/// ```
/// use photonlab_flutter::design::fit_to_ideal;
/// use photonlab_flutter::{BuiltinCode, VelocityDensity};
/// let rho = VelocityDensity::uniform(1.0)?;
/// let code = BuiltinCode::Agrawal.code(0.05)?;
/// let l = fit_to_ideal(&code, &rho, 64);
/// assert!(l > 0.0);
/// // The fitted factor undoes any rescaling of the code.
/// assert!((fit_to_ideal(&code.scaled(4.0)?, &rho, 64) * 4.0 / l - 1.0).abs() < 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn fit_to_ideal(code: &Code, density: &VelocityDensity, points: usize) -> f64 {
    let n = points.max(16);
    let top = PI * density.v_max();
    let (mut num, mut den) = (0.0, 0.0);
    for i in 0..n {
        let xi = top * (i as f64 + 0.5) / n as f64;
        let a = abs_alpha_hat(code, xi);
        num += a * ideal_modulus(density, xi);
        den += a * a;
    }
    if den > 0.0 {
        num / den
    } else {
        0.0
    }
}

/// The points of the fit of the scale in [`transform_against_ideal`].
pub const TRANSFORM_FIT_POINTS: usize = 400;

/// A code's transform beside the ideal modulus `w^{1/4}` of Thm VII.1.1 (what the design
/// plots show): `|α̂|` rescaled by [`fit_to_ideal`] on `[0, 1.25 π v_max]`, and `w(ξ)^{1/4}`
/// on `(0, π v_max]` where it is finite.
#[derive(Clone, Debug, PartialEq)]
pub struct TransformAgainstIdeal {
    /// The fitted scale `λ` ([`fit_to_ideal`] with [`TRANSFORM_FIT_POINTS`] points).
    pub scale: f64,
    /// `(ξ, λ|α̂(ξ)|)` at `points + 1` equispaced `ξ` from 0 to `1.25 π v_max`.
    pub fitted: Vec<(f64, f64)>,
    /// `(ξ, w(ξ)^{1/4})` at `points` equispaced `ξ` from `π v_max / points` to `π v_max`,
    /// non-finite values left out.
    pub ideal: Vec<(f64, f64)>,
}

/// The transform of `code` against the ideal modulus of `density` up to the band edge
/// `π v_max` (Thm VII.1.1: the optimal code has `|α̂| ∝ w^{1/4}`), sampled at `points`
/// intervals (at least 1).
///
/// ```
/// use photonlab_flutter::design::{ideal_modulus, transform_against_ideal};
/// use photonlab_flutter::{design, Constraint, DesignConfig, VelocityDensity};
/// let rho = VelocityDensity::uniform(1.0)?;
/// let cfg = DesignConfig { length: 52, exposure_factor: 2.0, constraint: Constraint::Numerical, seed: 0 };
/// let d = design(&rho, &cfg)?;
/// let t = transform_against_ideal(&d.code, &rho, rho.v_max(), 50);
/// assert_eq!((t.fitted.len(), t.fitted[0].0), (51, 0.0));
/// assert!(t.ideal.iter().all(|&(xi, w)| xi <= std::f64::consts::PI + 1e-12 && w == ideal_modulus(&rho, xi)));
/// assert!(t.scale > 0.0);
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn transform_against_ideal(
    code: &Code,
    density: &VelocityDensity,
    v_max: f64,
    points: usize,
) -> TransformAgainstIdeal {
    let n = points.max(1);
    let top = PI * v_max;
    let scale = fit_to_ideal(code, density, TRANSFORM_FIT_POINTS);
    let fitted = (0..=n)
        .map(|i| {
            let xi = 1.25 * top * i as f64 / n as f64;
            (xi, scale * abs_alpha_hat(code, xi))
        })
        .collect();
    let ideal = (1..=n)
        .map(|i| {
            let xi = top * i as f64 / n as f64;
            (xi, ideal_modulus(density, xi))
        })
        .filter(|p| p.1.is_finite())
        .collect();
    TransformAgainstIdeal {
        scale,
        fitted,
        ideal,
    }
}

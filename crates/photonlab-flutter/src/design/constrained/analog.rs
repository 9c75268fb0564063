//! Analog codes `α_k ∈ [0, 1]` with the analog noise `‖α‖₁` (Thm IV.1.2): spectral projected
//! gradient on the expected noise (VII.1).

use super::binary::{binary_projection, binary_starts, BinaryState};
use super::candidates::{accurate, best_accurate, ConstrainedDesign};
use super::model::ExpectedNoiseModel;
use crate::code::Code;
use crate::error::{FlutterError, Result};
use crate::theory::density::VelocityDensity;
use crate::theory::evaluation::SnapshotOnAverage;
use crate::theory::snr::ShutterKind;
use photonlab_core::poisson::chunk_rng;
use rand::Rng;
use rayon::prelude::*;

/// The numerical optimum's projection onto analog codes: `clip(α/max α, 0, 1)`.
///
/// ```
/// use photonlab_flutter::constrained::analog_projection;
/// use photonlab_flutter::Code;
/// let p = analog_projection(&Code::new(vec![-1.0, 2.0, 4.0], 0.5)?)?;
/// assert_eq!(p.coeffs(), &[0.0, 0.5, 1.0]); // divided by the largest tap, then clipped
/// assert_eq!(p.dt(), 0.5);
/// assert!(p.is_analog());
/// assert!(analog_projection(&Code::new(vec![-1.0, -2.0], 1.0)?).is_err()); // no positive tap
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn analog_projection(numerical: &Code) -> Result<Code> {
    let max = numerical
        .coeffs()
        .iter()
        .fold(f64::NEG_INFINITY, |m, &a| m.max(a));
    if max.is_nan() || max <= 0.0 {
        return Err(FlutterError::invalid_code(
            "the numerical code has no positive tap: its analog projection is zero",
        ));
    }
    Code::new(
        numerical
            .coeffs()
            .iter()
            .map(|a| (a / max).clamp(0.0, 1.0))
            .collect(),
        numerical.dt(),
    )
}

/// Spectral projected gradient on `[0, 1]^L` for the analog `J`, from `x0`.
///
/// ```
/// use photonlab_flutter::constrained::optimise_analog;
/// use photonlab_flutter::{ExpectedNoiseModel, ShutterKind, VelocityDensity};
/// let m = ExpectedNoiseModel::new(&VelocityDensity::uniform(1.0)?, 6, 0.25)?;
/// let x0 = [1.0, 0.2, 0.8, 0.5, 0.3, 1.0];
/// let (x, j) = optimise_analog(&m, &x0, 50);
/// assert_eq!(x.len(), 6);
/// assert!(x.iter().all(|a| (0.0..=1.0).contains(a))); // stays feasible
/// assert_eq!(j, m.value(&x, ShutterKind::Analog));
/// assert!(j <= m.value(&x0, ShutterKind::Analog)); // never worse than the start
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn optimise_analog(model: &ExpectedNoiseModel, x0: &[f64], max_iter: usize) -> (Vec<f64>, f64) {
    let kind = ShutterKind::Analog;
    let n = model.len();
    let mut x: Vec<f64> = x0.iter().map(|a| a.clamp(0.0, 1.0)).collect();
    let mut g = vec![0.0; n];
    let mut f = model.value_and_gradient(&x, kind, &mut g);
    if !f.is_finite() {
        return (x, f);
    }
    let proj_step = |x: &[f64], g: &[f64], lambda: f64| -> Vec<f64> {
        x.iter()
            .zip(g)
            .map(|(xi, gi)| (xi - lambda * gi).clamp(0.0, 1.0) - xi)
            .collect()
    };
    let d0 = proj_step(&x, &g, 1.0);
    let d0n = d0.iter().fold(0.0_f64, |m, d| m.max(d.abs()));
    let mut lambda = if d0n > 0.0 {
        (1.0 / d0n).clamp(1e-20, 1e20)
    } else {
        1.0
    };
    let mut stall = 0;
    let mut gn = vec![0.0; n];
    for _ in 0..max_iter {
        let d = proj_step(&x, &g, lambda);
        let dn = d.iter().fold(0.0_f64, |m, d| m.max(d.abs()));
        if dn < 1e-12 {
            break;
        }
        let gd: f64 = g.iter().zip(&d).map(|(a, b)| a * b).sum();
        let mut t = 1.0;
        let mut accepted = None;
        while t > 1e-14 {
            let xn: Vec<f64> = x
                .iter()
                .zip(&d)
                .map(|(a, b)| (a + t * b).clamp(0.0, 1.0))
                .collect();
            let fnew = model.value_and_gradient(&xn, kind, &mut gn);
            if fnew.is_finite() && fnew <= f + 1e-4 * t * gd {
                accepted = Some((xn, fnew));
                break;
            }
            t *= 0.5;
        }
        let Some((xn, fnew)) = accepted else { break };
        let s: Vec<f64> = xn.iter().zip(&x).map(|(a, b)| a - b).collect();
        let sy: f64 = s
            .iter()
            .zip(gn.iter().zip(&g))
            .map(|(s, (a, b))| s * (a - b))
            .sum();
        let ss: f64 = s.iter().map(|s| s * s).sum();
        lambda = if sy > 0.0 {
            (ss / sy).clamp(1e-20, 1e20)
        } else {
            1e20
        };
        if f - fnew <= 1e-12 * f.abs() {
            stall += 1;
        } else {
            stall = 0;
        }
        x = xn;
        f = fnew;
        std::mem::swap(&mut g, &mut gn);
        if stall >= 5 {
            break;
        }
    }
    (x, f)
}

/// The optimal analog code at the numerical design's time step (same exposure budget `L Δt`),
/// never worse than the projection.
///
/// Spectral projected gradient ([`optimise_analog`]: Barzilai–Borwein steps, Armijo
/// backtracking along the projection onto `[0, 1]^L`) on the search model
/// [`ExpectedNoiseModel`], from the numerical optimum's projection `clip(α, 0, 1)`, seeded
/// random starts and the binary local minima (binary codes are analog codes with the same
/// noise, so the analog design is never worse than them). Deterministic: random starts draw
/// from ChaCha8 streams keyed by the seed and the start's index ([`chunk_rng`]).
///
/// ```
/// use photonlab_flutter::constrained::{analog_projection, design_analog};
/// use photonlab_flutter::{
///     best_snapshot_on_average, evaluate, numerical_code, ShutterKind, VelocityDensity,
/// };
/// let rho = VelocityDensity::uniform(1.0)?;
/// let snap = best_snapshot_on_average(&rho)?;
/// let numerical = numerical_code(&rho, 8, snap.best_exposure / 8.0)?;
/// let d = design_analog(&rho, &snap, &numerical, 0)?;
/// assert!(d.code.is_analog());
/// assert_eq!(d.projection.code, analog_projection(&numerical)?);
/// // Never worse than the projection (accurate expected noise).
/// let noise = evaluate(&d.code, ShutterKind::Analog, &rho, &snap)?.expected_noise;
/// assert!(noise <= d.projection.performance.expected_noise);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn design_analog(
    density: &VelocityDensity,
    snapshot: &SnapshotOnAverage,
    numerical: &Code,
    seed: u64,
) -> Result<ConstrainedDesign> {
    let kind = ShutterKind::Analog;
    let (len, dt) = (numerical.len(), numerical.dt());
    let model = ExpectedNoiseModel::new(density, len, dt)?;
    let projection = analog_projection(numerical)?;
    // Starts: the projection, seeded random gains, and the binary local minima (binary codes
    // are analog codes with the same noise, so the analog design is never worse than them).
    let mut starts = vec![projection.coeffs().to_vec()];
    for i in 0..3u64 {
        let mut rng = chunk_rng(seed, 100 + i);
        starts.push((0..len).map(|_| rng.random_range(0.0..1.0)).collect());
    }
    let proj_bits = binary_projection(&model, numerical)?;
    let bin: Vec<Vec<bool>> = binary_starts(&proj_bits, len, seed, 12)?
        .into_par_iter()
        .map(|bits| {
            let mut st = BinaryState::new(&model, bits);
            st.descend();
            st.bits
        })
        .collect();
    starts.extend(
        bin.iter()
            .map(|b| b.iter().map(|&x| if x { 1.0 } else { 0.0 }).collect()),
    );
    let mut runs: Vec<(Vec<f64>, f64)> = starts
        .par_iter()
        .map(|x0| optimise_analog(&model, x0, 400))
        .collect();
    // The two best by the search model, re-evaluated accurately with the projection.
    runs.sort_by(|a, b| a.1.total_cmp(&b.1));
    let proj_ref = accurate(
        "projection of the numerical optimum",
        projection,
        kind,
        density,
        snapshot,
    )?;
    let mut candidates = vec![proj_ref.clone()];
    for (x, f) in runs.into_iter().take(3) {
        if f.is_finite() && x.iter().any(|&a| a > 0.0) {
            candidates.push(accurate(
                "analog",
                Code::new(x, dt)?,
                kind,
                density,
                snapshot,
            )?);
        }
    }
    let best = best_accurate(candidates, &model, kind)?;
    Ok(ConstrainedDesign {
        code: best.code,
        projection: proj_ref,
        baselines: Vec::new(),
    })
}

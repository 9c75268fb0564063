//! The evaluation of a given code against a velocity density (thesis ch. VIII §3): a
//! built-in, file or designed code, numerical or analog, at its own time step or spanning a
//! multiple of the best snapshot on average, with its efficiency curve and the risk column
//! as the thesis' Tables VIII.A.2–A.4 print it.

use crate::code::Code;
use crate::error::{FlutterError, Result};
use crate::theory::density::VelocityDensity;
use crate::theory::evaluation::{
    best_snapshot_on_average, efficiency_curve, evaluate, snapshot_noise_on_average,
    EfficiencyPoint, Performance, SnapshotOnAverage,
};
use crate::theory::snr::ShutterKind;
use photonlab_core::number::Num;

impl Performance {
    /// `∫ (R(v) - m)² ρ(v) dv = risk²`: the quantity the thesis' tables print in their
    /// "Std-dev (VIII.3)" rows.
    ///
    /// (VIII.3) defines the risk as the standard deviation `√(∫ (R(v) - m)² ρ(v) dv)`, which
    /// is [`Performance::risk`]; the printed rows of Tables VIII.A.2–A.4 are reproduced by this
    /// variance instead, not by the standard deviation (`docs/flutter/fidelity.md` lists every
    /// definition tried).
    ///
    /// ```
    /// use photonlab_flutter::{
    ///     best_snapshot_on_average, evaluate, BuiltinCode, ShutterKind, VelocityDensity,
    /// };
    /// let rho = VelocityDensity::uniform(1.0)?;
    /// let snap = best_snapshot_on_average(&rho)?;
    /// let p = evaluate(&BuiltinCode::Agrawal.code(0.05)?, ShutterKind::Numerical, &rho, &snap)?;
    /// assert_eq!(p.variance(), p.risk * p.risk);
    /// assert!(p.variance() > 0.0); // R(v) is not constant over a uniform density
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn variance(&self) -> f64 {
        self.risk * self.risk
    }
}

/// The best snapshot "on average" forced to an exposure `Δt` (for instance the thesis'
/// printed best blurs 1.44 and 1.96, Cor VII.3.2): `E(Δt)` (VII §3) at that exposure.
///
/// ```
/// use photonlab_flutter::{best_snapshot_on_average, snapshot_on_average_at, VelocityDensity};
/// let rho = VelocityDensity::uniform(1.0)?;
/// let best = best_snapshot_on_average(&rho)?;
/// let at = snapshot_on_average_at(&rho, best.best_exposure)?;
/// assert!((at.expected_noise / best.expected_noise - 1.0).abs() < 1e-9);
/// // Any other exposure is worse on average (VII §3).
/// assert!(snapshot_on_average_at(&rho, 0.5 * best.best_exposure)?.expected_noise > best.expected_noise);
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn snapshot_on_average_at(
    density: &VelocityDensity,
    exposure: f64,
) -> Result<SnapshotOnAverage> {
    let v_max = density.v_max();
    let expected_noise = snapshot_noise_on_average(density, exposure)?;
    Ok(SnapshotOnAverage {
        best_exposure: exposure,
        best_blur_on_average: v_max * exposure,
        expected_noise,
        v_max,
    })
}

/// The time step a code is evaluated with.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum CodeTiming {
    /// The code's own `Δt`.
    AsGiven,
    /// `Δt = c Δt*_ρ / L`: the code spans `c` times the best snapshot on average, as the
    /// designs of ch. VIII §3 (`L Δt = c Δt*`).
    ExposureFactor(f64),
}

/// A code's evaluation against a density.
#[derive(Clone, Debug, PartialEq)]
pub struct CodeEvaluation {
    /// The code evaluated (with the time step used).
    pub code: Code,
    /// Numerical or analog.
    pub kind: ShutterKind,
    /// The reference: the best snapshot on average (VII §3).
    pub snapshot: SnapshotOnAverage,
    /// `L Δt / Δt*`, the code's exposure factor.
    pub exposure_factor: f64,
    /// Average gain (VIII.2), risk (VIII.3, a standard deviation), expected noise (VII.1).
    pub performance: Performance,
    /// `∫ (R - m)² ρ`, the thesis' printed risk column ([`Performance::variance`]).
    pub variance: f64,
    /// `R(v)` on `points` equispaced velocities of `[-v_max, v_max]` plus one row per point
    /// mass ([`efficiency_curve`]).
    pub curve: Vec<EfficiencyPoint>,
}

/// Evaluates `code` against `density` against the best snapshot on average (VII §3): average
/// gain (VIII.2), risk (VIII.3) and expected noise (VII.1). A code that is not invertible at some
/// velocity of the support (including `|v|Δt ≥ 2`) has `R = 0` there and an infinite
/// expected noise, not an error; analog use of a code outside `[0, 1]` is refused.
///
/// ```
/// use photonlab_flutter::{
///     best_snapshot_on_average, evaluate, evaluate_code_on_density, BuiltinCode, CodeTiming,
///     ShutterKind, VelocityDensity,
/// };
/// let rho = VelocityDensity::uniform(1.0)?;
/// let code = BuiltinCode::Agrawal.code(0.05)?;
/// let e = evaluate_code_on_density(&code, ShutterKind::Numerical, &rho, CodeTiming::AsGiven, 21)?;
/// // The same figures as the evaluation against the best snapshot on average (VIII.2).
/// let p = evaluate(&code, ShutterKind::Numerical, &rho, &best_snapshot_on_average(&rho)?)?;
/// assert_eq!(e.performance.average_gain, p.average_gain);
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn evaluate_code_on_density(
    code: &Code,
    kind: ShutterKind,
    density: &VelocityDensity,
    timing: CodeTiming,
    points: usize,
) -> Result<CodeEvaluation> {
    let snapshot = best_snapshot_on_average(density)?;
    evaluate_code_against(code, kind, density, &snapshot, timing, points)
}

/// [`evaluate_code_on_density`] against a given snapshot (e.g. [`snapshot_on_average_at`]).
///
/// ```
/// use photonlab_flutter::{
///     evaluate_code_against, snapshot_on_average_at, BuiltinCode, CodeTiming, ShutterKind,
///     VelocityDensity,
/// };
/// let rho = VelocityDensity::uniform(1.0)?;
/// let snap = snapshot_on_average_at(&rho, 1.0)?;
/// let code = BuiltinCode::Agrawal.code(1.0)?;
/// let timing = CodeTiming::ExposureFactor(2.0);
/// let e = evaluate_code_against(&code, ShutterKind::Numerical, &rho, &snap, timing, 11)?;
/// // The code is rescaled to span twice the given snapshot: L Δt = 2 Δt*.
/// assert!((e.code.dt() - 2.0 / 52.0).abs() < 1e-15);
/// assert!((e.exposure_factor - 2.0).abs() < 1e-12);
/// assert_eq!(e.snapshot, snap);
/// assert_eq!(e.variance, e.performance.variance());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn evaluate_code_against(
    code: &Code,
    kind: ShutterKind,
    density: &VelocityDensity,
    snapshot: &SnapshotOnAverage,
    timing: CodeTiming,
    points: usize,
) -> Result<CodeEvaluation> {
    let code = match timing {
        CodeTiming::AsGiven => code.clone(),
        CodeTiming::ExposureFactor(c) => {
            if !(c.is_finite() && c > 0.0) {
                return Err(FlutterError::param(
                    "exposure_factor",
                    format!("must be a finite positive number, got {c}", c = Num(c)),
                ));
            }
            code.with_dt(c * snapshot.best_exposure / code.len() as f64)?
        }
    };
    let performance = evaluate(&code, kind, density, snapshot)?;
    let curve = efficiency_curve(&code, kind, density, snapshot, points)?;
    Ok(CodeEvaluation {
        exposure_factor: code.len() as f64 * code.dt() / snapshot.best_exposure,
        variance: performance.variance(),
        code,
        kind,
        snapshot: *snapshot,
        performance,
        curve,
    })
}

//! Real-gain (numerical-shutter) codes that minimise the expected noise (VII.1) directly,
//! by L-BFGS over all real codes: at a finite length the closed form of Cor VII.1.2 is only
//! an approximation of the optimum, a poor one for a density with a still part
//! (Table VIII.A.4).

use crate::code::Code;
use crate::design::constrained::ExpectedNoiseModel;
use crate::error::{FlutterError, Result};
use crate::theory::density::VelocityDensity;
use crate::theory::evaluation::{evaluate, Performance, SnapshotOnAverage};
use crate::theory::snr::ShutterKind;
use photonlab_core::poisson::chunk_rng;
use rand::Rng;
use rayon::prelude::*;

/// Options of the L-BFGS minimiser.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LbfgsOptions {
    /// The number of correction pairs kept.
    pub memory: usize,
    /// The largest number of iterations.
    pub max_iter: usize,
    /// Stop when the relative decrease of the objective over 5 iterations is below this.
    pub rel_tol: f64,
    /// Stop when the gradient's largest component is below this.
    pub grad_tol: f64,
}

impl Default for LbfgsOptions {
    fn default() -> Self {
        LbfgsOptions {
            memory: 12,
            max_iter: 500,
            rel_tol: 1e-13,
            grad_tol: 1e-12,
        }
    }
}

/// The result of [`lbfgs_minimise`].
#[derive(Clone, Debug, PartialEq)]
pub struct LbfgsResult {
    /// The minimiser found.
    pub x: Vec<f64>,
    /// The objective there.
    pub value: f64,
    /// The number of iterations run.
    pub iterations: usize,
    /// True when a stopping test (not the iteration budget) ended the run.
    pub converged: bool,
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Minimises a smooth function by L-BFGS (two-loop recursion, Armijo backtracking from the
/// unit quasi-Newton step). `f(x, grad)` returns the value and writes the gradient; a
/// non-finite value is treated as `+∞` (the step is shortened). Deterministic.
///
/// ```
/// use photonlab_flutter::real_gain::{lbfgs_minimise, LbfgsOptions};
/// // f(x) = Σ (k+1)(x_k − k)², minimal at x = (0, 1, 2).
/// let f = |x: &[f64], g: &mut [f64]| {
///     let mut v = 0.0;
///     for k in 0..x.len() {
///         let d = x[k] - k as f64;
///         v += (k + 1) as f64 * d * d;
///         g[k] = 2.0 * (k + 1) as f64 * d;
///     }
///     v
/// };
/// let r = lbfgs_minimise(f, &[5.0, -3.0, 0.0], &LbfgsOptions::default());
/// assert!(r.converged);
/// assert!(r.x.iter().zip([0.0, 1.0, 2.0]).all(|(a, b)| (a - b).abs() < 1e-6));
/// assert!(r.value < 1e-12);
/// ```
pub fn lbfgs_minimise(
    mut f: impl FnMut(&[f64], &mut [f64]) -> f64,
    x0: &[f64],
    options: &LbfgsOptions,
) -> LbfgsResult {
    let n = x0.len();
    let mut x = x0.to_vec();
    let mut g = vec![0.0; n];
    let mut fx = f(&x, &mut g);
    if !fx.is_finite() || n == 0 {
        return LbfgsResult {
            x,
            value: fx,
            iterations: 0,
            converged: false,
        };
    }
    let mut s_hist: Vec<Vec<f64>> = Vec::new();
    let mut y_hist: Vec<Vec<f64>> = Vec::new();
    let mut history = vec![fx];
    let mut gn = vec![0.0; n];
    let mut converged = false;
    let mut iterations = 0;
    for it in 0..options.max_iter {
        iterations = it + 1;
        if g.iter().fold(0.0_f64, |m, v| m.max(v.abs())) < options.grad_tol {
            converged = true;
            break;
        }
        // Two-loop recursion: d = -H g.
        let mut q = g.clone();
        let k = s_hist.len();
        let mut alpha = vec![0.0; k];
        for i in (0..k).rev() {
            let rho = 1.0 / dot(&y_hist[i], &s_hist[i]);
            alpha[i] = rho * dot(&s_hist[i], &q);
            for (qj, yj) in q.iter_mut().zip(&y_hist[i]) {
                *qj -= alpha[i] * yj;
            }
        }
        let gamma = if k > 0 {
            dot(&s_hist[k - 1], &y_hist[k - 1]) / dot(&y_hist[k - 1], &y_hist[k - 1])
        } else {
            // First step: a move of 1e-2 relative to |x| along -g.
            let gn2 = dot(&g, &g).sqrt();
            let xn = dot(&x, &x).sqrt().max(1e-300);
            1e-2 * xn / gn2.max(1e-300)
        };
        for v in q.iter_mut() {
            *v *= gamma;
        }
        for i in 0..k {
            let rho = 1.0 / dot(&y_hist[i], &s_hist[i]);
            let beta = rho * dot(&y_hist[i], &q);
            for (qj, sj) in q.iter_mut().zip(&s_hist[i]) {
                *qj += (alpha[i] - beta) * sj;
            }
        }
        let mut d: Vec<f64> = q.iter().map(|v| -v).collect();
        let mut gd = dot(&g, &d);
        if gd.is_nan() || gd >= 0.0 {
            // Not a descent direction (numerical noise): restart with steepest descent.
            s_hist.clear();
            y_hist.clear();
            let gn2 = dot(&g, &g).sqrt();
            let xn = dot(&x, &x).sqrt().max(1e-300);
            d = g.iter().map(|v| -1e-2 * xn / gn2.max(1e-300) * v).collect();
            gd = dot(&g, &d);
            if gd.is_nan() || gd >= 0.0 {
                converged = true;
                break;
            }
        }
        let mut t = 1.0;
        let mut accepted = None;
        while t > 1e-20 {
            let xn: Vec<f64> = x.iter().zip(&d).map(|(a, b)| a + t * b).collect();
            let fnew = f(&xn, &mut gn);
            if fnew.is_finite() && fnew <= fx + 1e-4 * t * gd {
                accepted = Some((xn, fnew));
                break;
            }
            t *= 0.5;
        }
        let Some((xn, fnew)) = accepted else {
            converged = true;
            break;
        };
        let s: Vec<f64> = xn.iter().zip(&x).map(|(a, b)| a - b).collect();
        let y: Vec<f64> = gn.iter().zip(&g).map(|(a, b)| a - b).collect();
        let sy = dot(&s, &y);
        if sy > 1e-300 * dot(&y, &y).max(1e-300) && sy.is_finite() {
            if s_hist.len() == options.memory.max(1) {
                s_hist.remove(0);
                y_hist.remove(0);
            }
            s_hist.push(s);
            y_hist.push(y);
        }
        x = xn;
        fx = fnew;
        std::mem::swap(&mut g, &mut gn);
        history.push(fx);
        if history.len() > 5 {
            let old = history[history.len() - 6];
            if (old - fx).abs() <= options.rel_tol * fx.abs().max(1e-300) {
                converged = true;
                break;
            }
        }
    }
    LbfgsResult {
        x,
        value: fx,
        iterations,
        converged,
    }
}

/// Minimises `ln J` over real codes from `start` on the model's quadrature. Returns the code
/// (normalised to a largest tap `+1`), the model's `J` there, and the minimiser's report.
///
/// `J(α) = ∫ ρ(v) N(α, v) dv = ‖α‖₂² [ ∫ w(ζ) / |α̂(ζ)|² dζ + 2π ρ({0}) / |α̂(0)|² ]`
/// (Thm III.1.3 integrated against `ρ`, Fubini as in (VII.1)) is minimised over all real
/// codes `α ∈ ℝ^L` (no `[0, 1]` constraint) by L-BFGS on `ln J`, with the fast quadrature of
/// [`ExpectedNoiseModel`]. `J` is invariant under `α → λα` (Thm III.1.3 remark), so its
/// gradient is orthogonal to `α` and the scale drifts only at second order.
///
/// ```
/// use photonlab_flutter::real_gain::{optimise_real_code, LbfgsOptions};
/// use photonlab_flutter::{ExpectedNoiseModel, ShutterKind, VelocityDensity};
/// let m = ExpectedNoiseModel::new(&VelocityDensity::uniform(1.0)?, 6, 0.25)?;
/// let start = [1.0, 0.5, 0.8, 0.2, 0.6, 0.9];
/// let (code, r) = optimise_real_code(&m, &start, 0.25, &LbfgsOptions::default())?;
/// assert_eq!((code.len(), code.dt()), (6, 0.25));
/// assert_eq!(code.coeffs().iter().cloned().fold(f64::MIN, f64::max), 1.0); // largest tap +1
/// // Never worse than the start (J is scale invariant, so the normalisation costs nothing).
/// let j = m.value(code.coeffs(), ShutterKind::Numerical);
/// assert!(j <= m.value(&start, ShutterKind::Numerical));
/// assert!(r.iterations > 0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn optimise_real_code(
    model: &ExpectedNoiseModel,
    start: &[f64],
    dt: f64,
    options: &LbfgsOptions,
) -> Result<(Code, LbfgsResult)> {
    if start.len() != model.len() {
        return Err(FlutterError::param(
            "length",
            format!(
                "the start has {} coefficients, the model {}",
                start.len(),
                model.len()
            ),
        ));
    }
    // Scale the start to a unit largest tap: ln J is scale invariant, the step sizes are not.
    let peak = start.iter().fold(0.0_f64, |m, a| m.max(a.abs()));
    if !(peak > 0.0 && peak.is_finite()) {
        return Err(FlutterError::invalid_code("the start code is zero"));
    }
    let x0: Vec<f64> = start.iter().map(|a| a / peak).collect();
    let r = lbfgs_minimise(
        |x, grad| {
            let j = model.value_and_gradient(x, ShutterKind::Numerical, grad);
            if !(j.is_finite() && j > 0.0) {
                return f64::INFINITY;
            }
            for gi in grad.iter_mut() {
                *gi /= j;
            }
            j.ln()
        },
        &x0,
        options,
    );
    let peak =
        r.x.iter()
            .fold(0.0_f64, |m, &a| if a.abs() > m.abs() { a } else { m });
    if !(peak != 0.0 && peak.is_finite()) {
        return Err(FlutterError::invalid_code("the optimised code is zero"));
    }
    let code = Code::new(r.x.iter().map(|a| a / peak).collect(), dt)?;
    Ok((code, r))
}

/// How the numerical code of a design was obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum NumericalMethod {
    /// The closed form `|α̂| = w^{1/4}` discretised by Thm III.2.1 (Cor VII.1.2).
    ClosedForm,
    /// The direct minimisation of the expected noise over real codes ([`optimise_real_code`]).
    Optimised,
}

impl NumericalMethod {
    /// `"closed-form"` or `"optimised"`.
    ///
    /// ```
    /// use photonlab_flutter::real_gain::NumericalMethod;
    /// assert_eq!(NumericalMethod::ClosedForm.name(), "closed-form");
    /// assert_eq!(NumericalMethod::Optimised.name(), "optimised");
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            NumericalMethod::ClosedForm => "closed-form",
            NumericalMethod::Optimised => "optimised",
        }
    }
}

impl std::fmt::Display for NumericalMethod {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The relative decrease of the accurate expected noise the optimised code must achieve
/// over the closed form to replace it when the density has no mass at `v = 0`: below it the
/// thesis' code (Cor VII.1.2) is kept, so that designs stay comparable with the thesis'
/// tables when the optimiser buys nothing that matters.
pub const OPTIMISED_MIN_GAIN: f64 = 1e-3;

/// The numerical design by direct minimisation, compared with the closed form.
#[derive(Clone, Debug, PartialEq)]
pub struct RealDesign {
    /// The code kept.
    pub code: Code,
    /// Its accurate performance.
    pub performance: Performance,
    /// Which method produced it.
    pub method: NumericalMethod,
    /// The closed-form code's accurate performance, for comparison.
    pub closed_form: Performance,
    /// The best optimised code's accurate performance (even when not kept).
    pub optimised: Performance,
    /// L-BFGS iterations of the kept optimisation run (0 if the closed form is kept).
    pub iterations: usize,
}

/// The longest numerical design that is optimised (longer ones keep the
/// closed form): the search model stores `O(L²)` trigonometric values and each gradient
/// costs `O(L²)`.
pub const MAX_OPTIMISED_LEN: usize = 128;

/// The number of seeded random starts of [`design_real`].
pub const RANDOM_STARTS: u64 = 2;

/// Minimises the expected noise over real codes of the closed form's length and time step
/// ([`optimise_real_code`]) and keeps the optimised code when the density has a point mass
/// at `v = 0` or when it lowers the accurate expected noise by more than
/// [`OPTIMISED_MIN_GAIN`] relative; otherwise the closed form.
///
/// The closed form builds the code from `|α̂*| = w^{1/4}` (Thm VII.1.1), the optimum over
/// continuous gain functions; a still mass enters `w` as the Dirac mass `2π ρ({0}) δ_0(ξ)`,
/// whose fourth root contributes nothing to the code, while the expected noise pays
/// `2π ρ({0}) ‖α‖₂² / |α̂(0)|²` for it. Starts: the closed-form code, the constant code (the
/// accumulation, the optimum of the still part alone, Thm II.5.1) and seeded random codes.
/// Every candidate is re-evaluated with the adaptive quadrature of the evaluation, and the
/// best by that accurate expected noise is kept, so a code never looks good only because the
/// search grid missed a near-zero of `α̂`.
///
/// ```
/// use photonlab_flutter::{best_snapshot_on_average, design_real, numerical_code, VelocityDensity};
/// let rho = VelocityDensity::uniform(1.0)?;
/// let snap = best_snapshot_on_average(&rho)?;
/// let closed = numerical_code(&rho, 8, snap.best_exposure / 8.0)?;
/// let d = design_real(&rho, &snap, &closed, 0)?;
/// assert_eq!((d.code.len(), d.code.dt()), (closed.len(), closed.dt()));
/// // The kept code is never worse than the closed form.
/// assert!(d.performance.expected_noise <= d.closed_form.expected_noise);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn design_real(
    density: &VelocityDensity,
    snapshot: &SnapshotOnAverage,
    closed_form: &Code,
    seed: u64,
) -> Result<RealDesign> {
    let kind = ShutterKind::Numerical;
    let (len, dt) = (closed_form.len(), closed_form.dt());
    let model = ExpectedNoiseModel::new(density, len, dt)?;
    let mut starts = vec![closed_form.coeffs().to_vec(), vec![1.0; len]];
    for i in 0..RANDOM_STARTS {
        let mut rng = chunk_rng(seed, 200 + i);
        starts.push((0..len).map(|_| rng.random_range(-1.0..1.0)).collect());
    }
    let options = LbfgsOptions::default();
    let runs: Vec<Result<(Code, LbfgsResult)>> = starts
        .par_iter()
        .map(|s| optimise_real_code(&model, s, dt, &options))
        .collect();
    let mut runs: Vec<(Code, LbfgsResult)> = runs.into_iter().filter_map(|r| r.ok()).collect();
    runs.sort_by(|a, b| a.1.value.total_cmp(&b.1.value));
    let closed = evaluate(closed_form, kind, density, snapshot)?;
    let mut best: Option<(Code, Performance, usize)> = None;
    for (code, r) in runs.into_iter().take(2) {
        if !r.value.is_finite() {
            continue;
        }
        let p = evaluate(&code, kind, density, snapshot)?;
        if best
            .as_ref()
            .is_none_or(|b| p.expected_noise < b.1.expected_noise)
        {
            best = Some((code, p, r.iterations));
        }
    }
    let Some((opt_code, opt_perf, iterations)) = best else {
        return Ok(RealDesign {
            code: closed_form.clone(),
            performance: closed,
            method: NumericalMethod::ClosedForm,
            closed_form: closed,
            optimised: closed,
            iterations: 0,
        });
    };
    let still = density.mass_at_zero() > 0.0;
    let better = opt_perf.expected_noise < closed.expected_noise * (1.0 - OPTIMISED_MIN_GAIN);
    let use_opt = opt_perf.expected_noise < closed.expected_noise && (still || better);
    Ok(if use_opt {
        RealDesign {
            code: opt_code,
            performance: opt_perf,
            method: NumericalMethod::Optimised,
            closed_form: closed,
            optimised: opt_perf,
            iterations,
        }
    } else {
        RealDesign {
            code: closed_form.clone(),
            performance: closed,
            method: NumericalMethod::ClosedForm,
            closed_form: closed,
            optimised: opt_perf,
            iterations: 0,
        }
    })
}

//! Hardware-feasible optimal codes (beyond the thesis): analog codes `α_k ∈ [0, 1]` with the
//! analog noise `‖α‖₁` (Thm IV.1.2) and binary codes `α_k ∈ {0, 1}` (Agrawal-type shutters).
//!
//! Both minimise the expected noise (VII.1) directly, at the numerical design's time step
//! (same exposure budget `L Δt`):
//!
//! `J(α) = ∫ ρ(v) N(α, v) dv = ‖α‖² [ ∫ w(ζ) / |α̂(ζ)|² dζ + 2π ρ({0}) / |α̂(0)|² ]`
//!
//! (Fubini, as in (VII.1); `‖α‖² = ‖α‖₁` analog, `‖α‖₂²` numerical/binary). For the search
//! the `ζ` integral is a fixed composite Gauss–Legendre rule ([`ExpectedNoiseModel`], about
//! 20 nodes per oscillation of `α̂`, split where `w` jumps, graded at the log singularity of
//! `w` at 0), so that `J` and its gradient cost `O(L M)` and a bit flip `O(M)`. Every
//! candidate is then re-evaluated with the adaptive quadrature of [`crate::theory::evaluation::evaluate`],
//! and the reported code is the best by that accurate value, so a code can never look good
//! only because the search grid missed a near-zero of `α̂`.
//!
//! - Analog: spectral projected gradient (Barzilai–Borwein steps, Armijo backtracking along
//!   the projection onto `[0, 1]^L`) from the numerical optimum's projection `clip(α, 0, 1)`
//!   and from seeded random starts.
//! - Binary: best-improvement bit flips, then first-improvement swaps (one slot closed, one
//!   opened), from the best thresholding of the numerical optimum, the Agrawal code (when
//!   `L = 52`) and seeded random starts. Compared with the Agrawal code at the same exposure
//!   budget and with the best of 1000 random codes with as many open slots.
//!
//! Deterministic: random starts and baselines draw from ChaCha8 streams keyed by the seed and
//! the start's index ([`photonlab_core::poisson::chunk_rng`]), never by a thread.

use crate::code::catalog::{BuiltinCode, THESIS_CODE_LEN};
use crate::code::spectrum::sinc;
use crate::code::Code;
use crate::error::{FlutterError, Result};
use crate::theory::density::VelocityDensity;
use crate::theory::evaluation::{evaluate, Reference, SnapshotOnAverage};
use crate::theory::snr::ShutterKind;
use photonlab_core::poisson::chunk_rng;
use photonlab_core::quad::gauss_legendre;
use rand::Rng;
use rayon::prelude::*;
use std::f64::consts::PI;

/// The number of random codes of the binary baseline.
pub const RANDOM_BASELINE_TRIALS: usize = 1000;

const GL_ORDER: usize = 10;

/// The expected noise `J(α)` (module docs) of codes of a given length and time step, on a
/// fixed quadrature rule: fast values, gradients and bit flips for the optimisers.
#[derive(Clone, Debug)]
pub struct ExpectedNoiseModel {
    len: usize,
    dt: f64,
    /// `g_m`: `∫ w/|α̂|² ≈ Σ_m g_m / |P(x_m)|²`.
    weights: Vec<f64>,
    /// `cos(k x_m)`, slot-major: `[k * M + m]`.
    cos: Vec<f64>,
    /// `sin(k x_m)`, slot-major.
    sin: Vec<f64>,
    /// `2π ρ({0}) / Δt²`, the coefficient of `1 / (Σα)²`.
    atom0: f64,
}

impl ExpectedNoiseModel {
    /// The model for `density`, codes of `len` slots of `dt`.
    ///
    /// ```
    /// use photonlab_flutter::{ExpectedNoiseModel, VelocityDensity};
    /// let rho = VelocityDensity::uniform(1.0)?;
    /// let m = ExpectedNoiseModel::new(&rho, 8, 0.2)?;
    /// assert_eq!(m.len(), 8);
    /// assert!(ExpectedNoiseModel::new(&rho, 0, 0.2).is_err());
    /// assert!(ExpectedNoiseModel::new(&rho, 8, 0.0).is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(density: &VelocityDensity, len: usize, dt: f64) -> Result<Self> {
        if len == 0 || !(dt.is_finite() && dt > 0.0) {
            return Err(FlutterError::param(
                "length",
                format!("need a positive length and time step, got {len} and {dt}"),
            ));
        }
        // x = ζΔt on [0, π v_max Δt]; P(x) = Σ α_k e^{-ikx} oscillates with period ≥ 2π/L.
        let top = PI * density.v_max() * dt;
        let h = (PI / len as f64).min(top / 8.0);
        let mut breaks = vec![0.0, top];
        breaks.extend(
            density
                .w_breaks()
                .iter()
                .map(|b| b * dt)
                .filter(|&b| b < top),
        );
        if !density.is_atomic() {
            // Grade towards the log singularity of w at 0.
            breaks.extend((1..=24).map(|j| h * 0.5f64.powi(j)).filter(|&b| b < top));
            breaks.push(h.min(top));
        }
        breaks.sort_by(f64::total_cmp);
        breaks.dedup();
        let (gx, gw) = gauss_legendre(GL_ORDER);
        let mut xs = Vec::new();
        let mut ws = Vec::new();
        for p in breaks.windows(2) {
            let (a, b) = (p[0], p[1]);
            if b <= a {
                continue;
            }
            let n = ((b - a) / h).ceil().max(1.0) as usize;
            let step = (b - a) / n as f64;
            for i in 0..n {
                let lo = a + i as f64 * step;
                for (x, w) in gx.iter().zip(&gw) {
                    xs.push(lo + 0.5 * step * (x + 1.0));
                    ws.push(0.5 * step * w);
                }
            }
        }
        let m = xs.len();
        let mut weights = Vec::with_capacity(m);
        for (&x, &w) in xs.iter().zip(&ws) {
            // 2 ∫_0^X w(x/Δt) / (Δt² sinc²(x/2π) |P(x)|²) dx/Δt
            let s = sinc(x / (2.0 * PI));
            weights.push(2.0 * w * density.w(x / dt) / (dt.powi(3) * s * s));
        }
        let mut cos = vec![0.0; m * len];
        let mut sin = vec![0.0; m * len];
        for k in 0..len {
            for (i, &x) in xs.iter().enumerate() {
                let (s, c) = (k as f64 * x).sin_cos();
                cos[k * m + i] = c;
                sin[k * m + i] = s;
            }
        }
        Ok(ExpectedNoiseModel {
            len,
            dt,
            weights,
            cos,
            sin,
            atom0: density.w_atom_at_zero() / (dt * dt),
        })
    }

    /// The code length `L`.
    ///
    /// ```
    /// use photonlab_flutter::{ExpectedNoiseModel, VelocityDensity};
    /// let m = ExpectedNoiseModel::new(&VelocityDensity::uniform(1.0)?, 12, 0.1)?;
    /// assert_eq!(m.len(), 12);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always false (a model has at least one slot).
    ///
    /// ```
    /// use photonlab_flutter::{ExpectedNoiseModel, VelocityDensity};
    /// let m = ExpectedNoiseModel::new(&VelocityDensity::uniform(1.0)?, 4, 0.2)?;
    /// assert_eq!(m.is_empty(), m.len() == 0);
    /// assert!(!m.is_empty());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The number of quadrature nodes.
    ///
    /// ```
    /// use photonlab_flutter::{ExpectedNoiseModel, VelocityDensity};
    /// let rho = VelocityDensity::uniform(1.0)?;
    /// let short = ExpectedNoiseModel::new(&rho, 8, 0.2)?;
    /// let long = ExpectedNoiseModel::new(&rho, 64, 0.2)?;
    /// assert!(short.nodes() > 0);
    /// assert!(long.nodes() > short.nodes()); // a longer code oscillates faster: finer rule
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn nodes(&self) -> usize {
        self.weights.len()
    }

    fn trig(&self, coeffs: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let m = self.weights.len();
        let mut c = vec![0.0; m];
        let mut s = vec![0.0; m];
        for (k, &a) in coeffs.iter().enumerate().take(self.len) {
            if a == 0.0 {
                continue;
            }
            let (ck, sk) = (&self.cos[k * m..(k + 1) * m], &self.sin[k * m..(k + 1) * m]);
            for i in 0..m {
                c[i] += a * ck[i];
                s[i] += a * sk[i];
            }
        }
        (c, s)
    }

    fn noise_norm(&self, coeffs: &[f64], kind: ShutterKind) -> f64 {
        match kind {
            ShutterKind::Numerical => self.dt * coeffs.iter().map(|a| a * a).sum::<f64>(),
            ShutterKind::Analog => self.dt * coeffs.iter().map(|a| a.abs()).sum::<f64>(),
        }
    }

    fn band_term(&self, c: &[f64], s: &[f64], sum: f64) -> f64 {
        let mut b: f64 = self
            .weights
            .iter()
            .zip(c.iter().zip(s))
            .map(|(g, (c, s))| g / (c * c + s * s))
            .sum();
        if self.atom0 > 0.0 {
            b += self.atom0 / (sum * sum);
        }
        b
    }

    /// `J(α)` (∞ when `α̂` vanishes at a node).
    ///
    /// ```
    /// use photonlab_flutter::{ExpectedNoiseModel, ShutterKind, VelocityDensity};
    /// let m = ExpectedNoiseModel::new(&VelocityDensity::uniform(1.0)?, 4, 0.25)?;
    /// let a = [1.0, 0.5, 0.0, 1.0];
    /// let twice: Vec<f64> = a.iter().map(|x| 2.0 * x).collect();
    /// let j = m.value(&a, ShutterKind::Numerical);
    /// assert!(j.is_finite() && j > 0.0);
    /// // Numerical: ‖α‖₂²/|α̂|² does not depend on the scale; analog: ‖α‖₁/|α̂|² halves.
    /// assert!((m.value(&twice, ShutterKind::Numerical) / j - 1.0).abs() < 1e-12);
    /// let ja = m.value(&a, ShutterKind::Analog);
    /// assert!((m.value(&twice, ShutterKind::Analog) / ja - 0.5).abs() < 1e-12);
    /// assert_eq!(m.value(&[0.0; 4], ShutterKind::Numerical), f64::INFINITY);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn value(&self, coeffs: &[f64], kind: ShutterKind) -> f64 {
        let (c, s) = self.trig(coeffs);
        let sum: f64 = coeffs.iter().sum();
        let v = self.noise_norm(coeffs, kind) * self.band_term(&c, &s, sum);
        if v.is_nan() {
            f64::INFINITY
        } else {
            v
        }
    }

    /// `J(α)` and its gradient (analog: for `α ≥ 0`, where `‖α‖₁ = Δt Σ α_k`).
    ///
    /// ```
    /// use photonlab_flutter::{ExpectedNoiseModel, ShutterKind, VelocityDensity};
    /// let m = ExpectedNoiseModel::new(&VelocityDensity::uniform(1.0)?, 4, 0.25)?;
    /// let a = [1.0, 0.5, 0.2, 1.0];
    /// let mut g = [0.0; 4];
    /// let j = m.value_and_gradient(&a, ShutterKind::Numerical, &mut g);
    /// assert!((j / m.value(&a, ShutterKind::Numerical) - 1.0).abs() < 1e-12);
    /// // A central difference on the second tap.
    /// let h = 1e-6;
    /// let (mut up, mut down) = (a, a);
    /// up[1] += h;
    /// down[1] -= h;
    /// let n = ShutterKind::Numerical;
    /// let fd = (m.value(&up, n) - m.value(&down, n)) / (2.0 * h);
    /// assert!((g[1] - fd).abs() < 1e-5 * fd.abs().max(1.0));
    /// // J is scale invariant (numerical), so Σ α_k ∂J/∂α_k = 0 (Euler).
    /// let euler: f64 = a.iter().zip(&g).map(|(x, d)| x * d).sum();
    /// assert!(euler.abs() < 1e-9 * j);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn value_and_gradient(&self, coeffs: &[f64], kind: ShutterKind, grad: &mut [f64]) -> f64 {
        let m = self.weights.len();
        let (c, s) = self.trig(coeffs);
        let sum: f64 = coeffs.iter().sum();
        let a = self.noise_norm(coeffs, kind);
        let b = self.band_term(&c, &s, sum);
        // ∂B/∂α_k = -Σ_m 2 g_m (C_m cos(k x_m) + S_m sin(k x_m)) / |P_m|⁴ - 2 atom0 / (Σα)³
        let hc: Vec<f64> = (0..m)
            .map(|i| {
                let p2 = c[i] * c[i] + s[i] * s[i];
                -2.0 * self.weights[i] * c[i] / (p2 * p2)
            })
            .collect();
        let hs: Vec<f64> = (0..m)
            .map(|i| {
                let p2 = c[i] * c[i] + s[i] * s[i];
                -2.0 * self.weights[i] * s[i] / (p2 * p2)
            })
            .collect();
        let atom = if self.atom0 > 0.0 {
            -2.0 * self.atom0 / sum.powi(3)
        } else {
            0.0
        };
        for (k, g) in grad.iter_mut().enumerate().take(self.len) {
            let (ck, sk) = (&self.cos[k * m..(k + 1) * m], &self.sin[k * m..(k + 1) * m]);
            let db: f64 = (0..m).map(|i| hc[i] * ck[i] + hs[i] * sk[i]).sum::<f64>() + atom;
            let da = match kind {
                ShutterKind::Numerical => 2.0 * self.dt * coeffs[k],
                ShutterKind::Analog => self.dt * coeffs[k].signum(),
            };
            *g = da * b + a * db;
        }
        let v = a * b;
        if v.is_nan() {
            f64::INFINITY
        } else {
            v
        }
    }
}

// ---------------------------------------------------------------------------------------
// Analog codes
// ---------------------------------------------------------------------------------------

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

/// A constrained design: the code, the projection it started from, baselines.
#[derive(Clone, Debug, PartialEq)]
pub struct ConstrainedDesign {
    /// The best code found (by the accurate expected noise).
    pub code: Code,
    /// The numerical optimum's projection onto the constraint.
    pub projection: Reference,
    /// Binary: the Agrawal code and the best random code; analog: empty.
    pub baselines: Vec<Reference>,
}

fn accurate(
    name: &str,
    code: Code,
    kind: ShutterKind,
    density: &VelocityDensity,
    snapshot: &SnapshotOnAverage,
) -> Result<Reference> {
    let performance = evaluate(&code, kind, density, snapshot)?;
    Ok(Reference {
        name: name.to_string(),
        code,
        performance,
    })
}

/// The best candidate by the accurate expected noise; ties by the search model's `J`. A tie
/// is not rare: a density with tails (Gaussian) reaches velocities where short codes become
/// singular, and the accurate expected noise is then ∞ for every candidate, while `J`, whose
/// nodes carry the negligible tail weight, still ranks them (without the tie-break the first
/// candidate, the projection, was returned whatever the search found).
fn best_accurate(
    candidates: Vec<Reference>,
    model: &ExpectedNoiseModel,
    kind: ShutterKind,
) -> Result<Reference> {
    candidates
        .into_iter()
        .map(|r| {
            let j = model.value(r.code.coeffs(), kind);
            (r, j)
        })
        .reduce(|a, b| {
            let order =
                b.0.performance
                    .expected_noise
                    .total_cmp(&a.0.performance.expected_noise)
                    .then(b.1.total_cmp(&a.1));
            if order.is_lt() {
                b
            } else {
                a
            }
        })
        .map(|(r, _)| r)
        .ok_or_else(|| FlutterError::invalid_code("no candidate code"))
}

/// The optimal analog code (module docs), never worse than the projection.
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

// ---------------------------------------------------------------------------------------
// Binary codes
// ---------------------------------------------------------------------------------------

struct BinaryState<'a> {
    model: &'a ExpectedNoiseModel,
    bits: Vec<bool>,
    c: Vec<f64>,
    s: Vec<f64>,
    open: usize,
    value: f64,
}

impl<'a> BinaryState<'a> {
    fn new(model: &'a ExpectedNoiseModel, bits: Vec<bool>) -> Self {
        let coeffs: Vec<f64> = bits.iter().map(|&b| if b { 1.0 } else { 0.0 }).collect();
        let (c, s) = model.trig(&coeffs);
        let open = bits.iter().filter(|&&b| b).count();
        let mut st = BinaryState {
            model,
            bits,
            c,
            s,
            open,
            value: f64::INFINITY,
        };
        st.value = st.objective_with(&[], &[]);
        st
    }

    /// `J` after adding the slot columns `add` and removing `remove` (`‖α‖₂² = Δt · open`).
    fn objective_with(&self, add: &[usize], remove: &[usize]) -> f64 {
        let model = self.model;
        let m = model.weights.len();
        let open = self.open + add.len() - remove.len();
        if open == 0 {
            return f64::INFINITY;
        }
        let mut b = 0.0;
        for i in 0..m {
            let (mut c, mut s) = (self.c[i], self.s[i]);
            for &k in add {
                c += model.cos[k * m + i];
                s += model.sin[k * m + i];
            }
            for &k in remove {
                c -= model.cos[k * m + i];
                s -= model.sin[k * m + i];
            }
            b += model.weights[i] / (c * c + s * s);
        }
        if model.atom0 > 0.0 {
            b += model.atom0 / (open * open) as f64;
        }
        let v = model.dt * open as f64 * b;
        if v.is_nan() {
            f64::INFINITY
        } else {
            v
        }
    }

    fn apply(&mut self, add: &[usize], remove: &[usize], value: f64) {
        let m = self.model.weights.len();
        for &k in add {
            self.bits[k] = true;
            for i in 0..m {
                self.c[i] += self.model.cos[k * m + i];
                self.s[i] += self.model.sin[k * m + i];
            }
        }
        for &k in remove {
            self.bits[k] = false;
            for i in 0..m {
                self.c[i] -= self.model.cos[k * m + i];
                self.s[i] -= self.model.sin[k * m + i];
            }
        }
        self.open = self.open + add.len() - remove.len();
        self.value = value;
    }

    /// Best-improvement flips, then first-improvement swaps, until a local minimum.
    fn descend(&mut self) {
        let len = self.bits.len();
        for _ in 0..(40 * len) {
            let tol = 1e-12 * self.value.abs().min(1e300);
            let mut best: Option<(usize, f64)> = None;
            for k in 0..len {
                let v = if self.bits[k] {
                    self.objective_with(&[], &[k])
                } else {
                    self.objective_with(&[k], &[])
                };
                if v < self.value - tol && best.is_none_or(|b| v < b.1) {
                    best = Some((k, v));
                }
            }
            if let Some((k, v)) = best {
                if self.bits[k] {
                    self.apply(&[], &[k], v);
                } else {
                    self.apply(&[k], &[], v);
                }
                continue;
            }
            let mut swapped = false;
            'outer: for i in 0..len {
                if !self.bits[i] {
                    continue;
                }
                for j in 0..len {
                    if self.bits[j] {
                        continue;
                    }
                    let v = self.objective_with(&[j], &[i]);
                    if v < self.value - tol {
                        self.apply(&[j], &[i], v);
                        swapped = true;
                        break 'outer;
                    }
                }
            }
            if !swapped {
                break;
            }
        }
    }
}

fn bits_to_code(bits: &[bool], dt: f64) -> Result<Code> {
    Code::new(
        bits.iter().map(|&b| if b { 1.0 } else { 0.0 }).collect(),
        dt,
    )
}

/// The best thresholding `1_{α_k ≥ τ}` of the numerical optimum (by the search model): its
/// projection onto binary codes.
///
/// ```
/// use photonlab_flutter::constrained::binary_projection;
/// use photonlab_flutter::{Code, ExpectedNoiseModel, VelocityDensity};
/// let m = ExpectedNoiseModel::new(&VelocityDensity::uniform(1.0)?, 6, 0.25)?;
/// let numerical = Code::new(vec![1.0, -0.3, 0.6, 0.9, 0.1, 0.8], 0.25)?;
/// let open = binary_projection(&m, &numerical)?;
/// assert_eq!(open.len(), 6);
/// // A thresholding: every open tap is at least every closed one.
/// let taps = numerical.coeffs();
/// let lowest_open = (0..6).filter(|&k| open[k]).map(|k| taps[k]).fold(f64::INFINITY, f64::min);
/// let closed = (0..6).filter(|&k| !open[k]).map(|k| taps[k]);
/// let highest_closed = closed.fold(f64::NEG_INFINITY, f64::max);
/// assert!(lowest_open >= highest_closed);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn binary_projection(model: &ExpectedNoiseModel, numerical: &Code) -> Result<Vec<bool>> {
    let mut taus: Vec<f64> = numerical
        .coeffs()
        .iter()
        .copied()
        .filter(|&a| a > 0.0)
        .collect();
    taus.sort_by(f64::total_cmp);
    taus.dedup();
    let best = taus
        .iter()
        .map(|&t| {
            let bits: Vec<bool> = numerical.coeffs().iter().map(|&a| a >= t).collect();
            let v = BinaryState::new(model, bits.clone()).value;
            (bits, v)
        })
        .reduce(|a, b| if b.1 < a.1 { b } else { a });
    best.map(|b| b.0).ok_or_else(|| {
        FlutterError::invalid_code("the numerical code has no positive tap: no binary projection")
    })
}

/// The Agrawal code at the exposure budget `L Δt` (52 slots of `L Δt / 52`).
///
/// ```
/// use photonlab_flutter::constrained::agrawal_at_budget;
/// use photonlab_flutter::BuiltinCode;
/// let c = agrawal_at_budget(26, 0.5)?; // a budget of 13 time units
/// assert_eq!(c.len(), 52);
/// assert!((c.dt() - 0.25).abs() < 1e-15);
/// assert_eq!(c.coeffs(), BuiltinCode::Agrawal.coeffs()?.as_slice());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn agrawal_at_budget(len: usize, dt: f64) -> Result<Code> {
    BuiltinCode::Agrawal.code(len as f64 * dt / THESIS_CODE_LEN as f64)
}

/// The best (by the search model) of `trials` random binary codes with `open` open slots,
/// code `i` drawn from stream `(seed, 1_000_000 + i)`.
///
/// ```
/// use photonlab_flutter::constrained::best_random_binary;
/// use photonlab_flutter::{ExpectedNoiseModel, VelocityDensity};
/// let m = ExpectedNoiseModel::new(&VelocityDensity::uniform(1.0)?, 8, 0.2)?;
/// let b = best_random_binary(&m, 5, 20, 7);
/// assert_eq!(b.len(), 8);
/// assert_eq!(b.iter().filter(|&&o| o).count(), 5); // exactly `open` open slots
/// assert_eq!(best_random_binary(&m, 5, 20, 7), b); // deterministic for a seed
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn best_random_binary(
    model: &ExpectedNoiseModel,
    open: usize,
    trials: usize,
    seed: u64,
) -> Vec<bool> {
    let len = model.len();
    let open = open.clamp(1, len);
    let (bits, _) = (0..trials)
        .into_par_iter()
        .map(|i| {
            let mut rng = chunk_rng(seed, 1_000_000 + i as u64);
            let mut idx: Vec<usize> = (0..len).collect();
            for j in 0..open {
                let r = rng.random_range(j..len);
                idx.swap(j, r);
            }
            let mut bits = vec![false; len];
            for &k in &idx[..open] {
                bits[k] = true;
            }
            let v = BinaryState::new(model, bits.clone()).value;
            (bits, v)
        })
        .collect::<Vec<_>>()
        .into_iter()
        .fold((Vec::new(), f64::INFINITY), |a, b| {
            if b.1 < a.1 || a.0.is_empty() {
                b
            } else {
                a
            }
        });
    bits
}

/// The starts of the binary local search: the projection, the Agrawal code (when `L = 52`)
/// and `random` seeded random codes.
fn binary_starts(
    projection: &[bool],
    len: usize,
    seed: u64,
    random: u64,
) -> Result<Vec<Vec<bool>>> {
    let mut starts = vec![projection.to_vec()];
    if len == THESIS_CODE_LEN {
        starts.push(
            BuiltinCode::Agrawal
                .coeffs()?
                .iter()
                .map(|&a| a > 0.5)
                .collect(),
        );
    }
    for i in 0..random {
        let mut rng = chunk_rng(seed, i);
        let p: f64 = rng.random_range(0.2..0.8);
        let mut bits: Vec<bool> = (0..len).map(|_| rng.random_bool(p)).collect();
        if !bits.iter().any(|&b| b) {
            bits[len / 2] = true;
        }
        starts.push(bits);
    }
    Ok(starts)
}

/// The optimal binary code (module docs): at least as good (accurate expected noise) as the
/// projection, as the Agrawal code when `L = 52`, and as the best random code with as many
/// open slots (reported in `baselines`).
///
/// ```
/// use photonlab_flutter::constrained::design_binary;
/// use photonlab_flutter::{
///     best_snapshot_on_average, evaluate, numerical_code, ShutterKind, VelocityDensity,
/// };
/// let rho = VelocityDensity::uniform(1.0)?;
/// let snap = best_snapshot_on_average(&rho)?;
/// let numerical = numerical_code(&rho, 8, snap.best_exposure / 8.0)?;
/// let d = design_binary(&rho, &snap, &numerical, 0)?;
/// assert_eq!(d.code.len(), 8);
/// assert!(d.code.coeffs().iter().all(|&a| a == 0.0 || a == 1.0));
/// // At least as good as the projection and every baseline.
/// let noise = evaluate(&d.code, ShutterKind::Numerical, &rho, &snap)?.expected_noise;
/// assert!(noise <= d.projection.performance.expected_noise);
/// assert!(d.baselines.iter().all(|b| noise <= b.performance.expected_noise));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn design_binary(
    density: &VelocityDensity,
    snapshot: &SnapshotOnAverage,
    numerical: &Code,
    seed: u64,
) -> Result<ConstrainedDesign> {
    let kind = ShutterKind::Numerical;
    let (len, dt) = (numerical.len(), numerical.dt());
    let model = ExpectedNoiseModel::new(density, len, dt)?;
    let proj_bits = binary_projection(&model, numerical)?;
    let descend = |bits: Vec<bool>| {
        let mut st = BinaryState::new(&model, bits);
        st.descend();
        (st.bits, st.value)
    };
    let starts = binary_starts(&proj_bits, len, seed, 12)?;
    let mut runs: Vec<(Vec<bool>, f64)> = starts.into_par_iter().map(descend).collect();
    runs.sort_by(|a, b| a.1.total_cmp(&b.1));
    let proj_ref = accurate(
        "projection of the numerical optimum",
        bits_to_code(&proj_bits, dt)?,
        kind,
        density,
        snapshot,
    )?;
    let mut candidates = vec![proj_ref.clone()];
    for (bits, _) in runs.into_iter().take(3) {
        candidates.push(accurate(
            "binary",
            bits_to_code(&bits, dt)?,
            kind,
            density,
            snapshot,
        )?);
    }
    let mut best = best_accurate(candidates, &model, kind)?;
    let agrawal = accurate(
        "agrawal (52 slots, same exposure budget)",
        agrawal_at_budget(len, dt)?,
        kind,
        density,
        snapshot,
    )?;
    // The random baseline has as many open slots as the result; if it were better, polish it
    // and compare again with a baseline for the new number of open slots.
    let mut random = None;
    for _round in 0..3 {
        let open = best.code.coeffs().iter().filter(|&&a| a > 0.5).count();
        let rb = best_random_binary(&model, open, RANDOM_BASELINE_TRIALS, seed);
        let r = accurate(
            &format!("best of {RANDOM_BASELINE_TRIALS} random codes with {open} open slots"),
            bits_to_code(&rb, dt)?,
            kind,
            density,
            snapshot,
        )?;
        if r.performance.expected_noise < best.performance.expected_noise {
            let (bits, _) = descend(rb);
            best = best_accurate(
                vec![
                    best,
                    accurate("binary", bits_to_code(&bits, dt)?, kind, density, snapshot)?,
                    r.clone(),
                ],
                &model,
                kind,
            )?;
            random = Some(r);
            continue;
        }
        random = Some(r);
        break;
    }
    let mut baselines = vec![agrawal];
    baselines.extend(random);
    Ok(ConstrainedDesign {
        code: best.code,
        projection: proj_ref,
        baselines,
    })
}

#[allow(clippy::unwrap_used)]
#[cfg(test)]
mod tests;

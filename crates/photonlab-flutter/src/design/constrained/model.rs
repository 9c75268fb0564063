//! The expected noise `J(α)` (VII.1) of codes of one length and time step on a fixed
//! quadrature rule, the objective the constrained and real-gain optimisers search.

use crate::code::spectrum::sinc;
use crate::error::{FlutterError, Result};
use crate::theory::density::VelocityDensity;
use crate::theory::snr::ShutterKind;
use photonlab_core::number::Num;
use photonlab_core::quad::gauss_legendre;
use std::f64::consts::PI;

const GL_ORDER: usize = 10;

/// The expected noise of codes of a given length and time step, on a fixed quadrature rule:
/// fast values, gradients and bit flips for the optimisers.
///
/// `J(α) = ∫ ρ(v) N(α, v) dv = ‖α‖² [ ∫ w(ζ) / |α̂(ζ)|² dζ + 2π ρ({0}) / |α̂(0)|² ]`
/// (Fubini, as in (VII.1); `‖α‖² = ‖α‖₁` analog, `‖α‖₂²` numerical or binary). The `ζ`
/// integral is a fixed composite Gauss–Legendre rule (about 20 nodes per oscillation of `α̂`,
/// split where `w` jumps, graded at the log singularity of `w` at 0), so that `J` and its
/// gradient cost `O(L M)` and a bit flip `O(M)` for `M` nodes.
#[derive(Clone, Debug)]
pub struct ExpectedNoiseModel {
    len: usize,
    pub(super) dt: f64,
    /// `g_m`: `∫ w/|α̂|² ≈ Σ_m g_m / |P(x_m)|²`.
    pub(super) weights: Vec<f64>,
    /// `cos(k x_m)`, slot-major: `[k * M + m]`.
    pub(super) cos: Vec<f64>,
    /// `sin(k x_m)`, slot-major.
    pub(super) sin: Vec<f64>,
    /// `2π ρ({0}) / Δt²`, the coefficient of `1 / (Σα)²`.
    pub(super) atom0: f64,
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
                format!(
                    "need a positive length and time step, got {len} and {dt}",
                    dt = Num(dt)
                ),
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

    pub(super) fn trig(&self, coeffs: &[f64]) -> (Vec<f64>, Vec<f64>) {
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

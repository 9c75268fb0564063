//! Numerical quadrature and one-dimensional minimisation.
//!
//! [`integrate`] is a globally adaptive Gauss–Kronrod (7, 15) rule: the interval with the
//! largest error estimate is bisected until the total estimate falls below the tolerance.
//! The rule never evaluates the end points, so integrable end singularities (1/√x, log x)
//! are handled by subdivision towards them. [`minimize`] is Brent's method (golden section
//! with parabolic interpolation) on a bounded interval.

use crate::error::{CoreError, Result};
use std::collections::BinaryHeap;

// Gauss–Kronrod (7, 15) nodes and weights on [-1, 1] (the QUADPACK values).
const XGK: [f64; 8] = [
    0.991_455_371_120_812_639_206_854_697_526_329,
    0.949_107_912_342_758_524_526_189_684_047_851,
    0.864_864_423_359_769_072_789_712_788_640_926,
    0.741_531_185_599_394_439_863_864_773_280_788,
    0.586_087_235_467_691_130_294_144_845_693_013,
    0.405_845_151_377_397_166_906_606_412_076_961,
    0.207_784_955_007_898_467_600_689_403_773_245,
    0.0,
];
const WGK: [f64; 8] = [
    0.022_935_322_010_529_224_963_732_008_058_970,
    0.063_092_092_629_978_553_290_700_663_189_204,
    0.104_790_010_322_250_183_839_876_322_541_518,
    0.140_653_259_715_525_918_745_189_590_510_238,
    0.169_004_726_639_267_902_826_583_426_598_550,
    0.190_350_578_064_785_409_913_256_402_421_014,
    0.204_432_940_075_298_892_414_161_999_234_649,
    0.209_482_141_084_727_828_012_999_174_891_714,
];
const WG: [f64; 4] = [
    0.129_484_966_168_869_693_270_611_432_679_082,
    0.279_705_391_489_276_667_901_467_771_423_780,
    0.381_830_050_505_118_944_950_369_775_488_975,
    0.417_959_183_673_469_387_755_102_040_816_327,
];

/// The outcome of an adaptive integration.
#[derive(Clone, Copy, Debug)]
pub struct Quadrature {
    /// The integral's estimate.
    pub value: f64,
    /// An estimate of the absolute error.
    pub error: f64,
    /// The number of integrand evaluations.
    pub evaluations: usize,
}

/// Tolerances and budget of [`integrate`].
#[derive(Clone, Copy, Debug)]
pub struct QuadOptions {
    /// Relative tolerance on the value.
    pub rel_tol: f64,
    /// Absolute tolerance on the value.
    pub abs_tol: f64,
    /// The largest number of sub-intervals.
    pub max_intervals: usize,
}

impl Default for QuadOptions {
    fn default() -> Self {
        QuadOptions {
            rel_tol: 1e-11,
            abs_tol: 1e-300,
            max_intervals: 4000,
        }
    }
}

struct Piece {
    a: f64,
    b: f64,
    value: f64,
    error: f64,
}

impl PartialEq for Piece {
    fn eq(&self, other: &Self) -> bool {
        self.error == other.error
    }
}
impl Eq for Piece {}
impl PartialOrd for Piece {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Piece {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.error.total_cmp(&other.error)
    }
}

fn gk15(f: &mut impl FnMut(f64) -> f64, a: f64, b: f64) -> (f64, f64) {
    let c = 0.5 * (a + b);
    let h = 0.5 * (b - a);
    let fc = f(c);
    let mut kronrod = fc * WGK[7];
    let mut gauss = fc * WG[3];
    // Nodes are kept strictly inside (a, b): on tiny intervals next to an end singularity
    // c ± x may round onto the end point itself.
    // An interval one or two ulps wide has no point strictly inside but its centre: use it
    // (clamp would panic with lo > hi).
    let (lo, hi) = (a.next_up(), b.next_down());
    let inside = |x: f64| if lo <= hi { x.clamp(lo, hi) } else { c };
    for j in 0..7 {
        let x = h * XGK[j];
        let s = f(inside(c - x)) + f(inside(c + x));
        kronrod += WGK[j] * s;
        if j % 2 == 1 {
            gauss += WG[j / 2] * s;
        }
    }
    let value = kronrod * h;
    let error = ((kronrod - gauss) * h).abs();
    (value, error)
}

/// Integrates `f` over `[a, b]` to the tolerances of `opts`.
///
/// Fails when an integrand value is not finite (a non-integrable singularity inside the
/// interval) or when the interval budget is spent before the tolerance is met.
///
/// ```
/// use photonlab_core::quad::{integrate_with, QuadOptions};
/// let q = integrate_with(|x| x.sin(), 0.0, std::f64::consts::PI, QuadOptions::default())?;
/// assert!((q.value - 2.0).abs() < 1e-10 && q.error < 1e-8);
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn integrate_with(
    mut f: impl FnMut(f64) -> f64,
    a: f64,
    b: f64,
    opts: QuadOptions,
) -> Result<Quadrature> {
    if !(a.is_finite() && b.is_finite()) {
        return Err(CoreError::param(
            "interval",
            format!("[{a}, {b}] must be finite"),
        ));
    }
    if a == b {
        return Ok(Quadrature {
            value: 0.0,
            error: 0.0,
            evaluations: 0,
        });
    }
    let (lo, hi, sign) = if a < b { (a, b, 1.0) } else { (b, a, -1.0) };
    let mut heap = BinaryHeap::new();
    let (v, e) = gk15(&mut f, lo, hi);
    let mut total = v;
    let mut total_err = e;
    let mut evaluations = 15;
    heap.push(Piece {
        a: lo,
        b: hi,
        value: v,
        error: e,
    });
    while total_err > opts.abs_tol.max(opts.rel_tol * total.abs()) {
        if !total.is_finite() {
            return Err(CoreError::param(
                "integrand",
                "non-finite values: the integrand is not integrable on this interval",
            ));
        }
        if heap.len() >= opts.max_intervals {
            return Err(CoreError::Limits(format!(
                "quadrature did not reach relative tolerance {:e} with {} intervals (error estimate {:e})",
                opts.rel_tol, opts.max_intervals, total_err
            )));
        }
        let Some(worst) = heap.pop() else { break };
        let mid = 0.5 * (worst.a + worst.b);
        if mid <= worst.a || mid >= worst.b {
            // The interval cannot be split further in floating point: accept it.
            heap.push(Piece {
                error: 0.0,
                ..worst
            });
            total_err = heap.iter().map(|p| p.error).sum();
            continue;
        }
        let (v1, e1) = gk15(&mut f, worst.a, mid);
        let (v2, e2) = gk15(&mut f, mid, worst.b);
        evaluations += 30;
        total += v1 + v2 - worst.value;
        total_err += e1 + e2 - worst.error;
        heap.push(Piece {
            a: worst.a,
            b: mid,
            value: v1,
            error: e1,
        });
        heap.push(Piece {
            a: mid,
            b: worst.b,
            value: v2,
            error: e2,
        });
        // Re-sum now and then so that cancellation in the running totals cannot drift.
        if heap.len() % 64 == 0 {
            total = heap.iter().map(|p| p.value).sum();
            total_err = heap.iter().map(|p| p.error).sum();
        }
    }
    total = heap.iter().map(|p| p.value).sum();
    if !total.is_finite() {
        return Err(CoreError::param(
            "integrand",
            "non-finite values: the integrand is not integrable on this interval",
        ));
    }
    Ok(Quadrature {
        value: sign * total,
        error: total_err,
        evaluations,
    })
}

/// Integrates `f` over `[a, b]` with the default tolerances (relative 1e-11) and returns the value.
///
/// ```
/// use photonlab_core::quad::integrate;
/// // ∫_0^1 e^x dx = e − 1.
/// assert!((integrate(f64::exp, 0.0, 1.0)? - (std::f64::consts::E - 1.0)).abs() < 1e-12);
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn integrate(f: impl FnMut(f64) -> f64, a: f64, b: f64) -> Result<f64> {
    integrate_with(f, a, b, QuadOptions::default()).map(|q| q.value)
}

/// Integrates `f` over `[a, b]` when `f` may have integrable singularities at *both* ends.
///
/// In floating point, points next to a non-zero end `b` are spaced by ~1e-16·|b|, so plain
/// subdivision towards a 1/√(b−x) singularity stalls near 1e-8 relative accuracy. The cubic
/// substitution x = a + (b−a)(3t² − 2t³), dx = 6(b−a)t(1−t) dt, flattens algebraic end
/// singularities of order up to 1/2 into bounded integrands, so the adaptive rule needs no
/// sub-ulp intervals.
///
/// ```
/// use photonlab_core::quad::integrate_singular_ends;
/// // ∫_0^1 dx / √(x(1 − x)) = π, with both ends singular.
/// let v = integrate_singular_ends(|x| 1.0 / (x * (1.0 - x)).sqrt(), 0.0, 1.0)?;
/// assert!((v - std::f64::consts::PI).abs() < 1e-8, "{v}");
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn integrate_singular_ends(mut f: impl FnMut(f64) -> f64, a: f64, b: f64) -> Result<f64> {
    let width = b - a;
    integrate(
        move |t| {
            let x = a + width * t * t * (3.0 - 2.0 * t);
            let jac = 6.0 * width * t * (1.0 - t);
            if jac == 0.0 {
                0.0
            } else {
                f(x) * jac
            }
        },
        0.0,
        1.0,
    )
}

/// The result of [`minimize`].
#[derive(Clone, Copy, Debug)]
pub struct Minimum {
    /// The minimiser.
    pub x: f64,
    /// The function's value there.
    pub fx: f64,
    /// Function evaluations used.
    pub evaluations: usize,
}

/// Brent's bounded minimisation of `f` on `[a, b]`, to absolute tolerance `tol` on `x`.
///
/// Finds a local minimum (the global one for unimodal functions); evaluations stay strictly
/// inside `(a, b)`, so `f` may be singular at the ends.
///
/// ```
/// use photonlab_core::quad::minimize;
/// let m = minimize(|x| (x - 0.3).powi(2) + 1.0, 0.0, 1.0, 1e-10)?;
/// assert!((m.x - 0.3).abs() < 1e-6 && (m.fx - 1.0).abs() < 1e-12);
/// assert!(minimize(|x| x, 1.0, 0.0, 1e-10).is_err()); // an empty interval
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn minimize(mut f: impl FnMut(f64) -> f64, a: f64, b: f64, tol: f64) -> Result<Minimum> {
    if !(a.is_finite() && b.is_finite() && a < b) {
        return Err(CoreError::param(
            "interval",
            format!("[{a}, {b}] must be finite with a < b"),
        ));
    }
    const GOLDEN: f64 = 0.381_966_011_250_105_1; // (3 - √5) / 2
    let (mut a, mut b) = (a, b);
    let mut x = a + GOLDEN * (b - a);
    let (mut w, mut v) = (x, x);
    let mut fx = f(x);
    let (mut fw, mut fv) = (fx, fx);
    let (mut d, mut e) = (0.0_f64, 0.0_f64);
    let mut evaluations = 1;
    for _ in 0..500 {
        let m = 0.5 * (a + b);
        let tol1 = 1e-12 * x.abs() + tol / 3.0;
        let tol2 = 2.0 * tol1;
        if (x - m).abs() <= tol2 - 0.5 * (b - a) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol1 {
            // Try a parabola through (v, fv), (w, fw), (x, fx).
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            let e_old = e;
            if p.abs() < (0.5 * q * e_old).abs() && p > q * (a - x) && p < q * (b - x) {
                e = d;
                d = p / q;
                let u = x + d;
                if u - a < tol2 || b - u < tol2 {
                    d = if x < m { tol1 } else { -tol1 };
                }
                golden = false;
            }
        }
        if golden {
            e = if x < m { b - x } else { a - x };
            d = GOLDEN * e;
        }
        let u = if d.abs() >= tol1 {
            x + d
        } else if d > 0.0 {
            x + tol1
        } else {
            x - tol1
        };
        let fu = f(u);
        evaluations += 1;
        if fu <= fx {
            if u < x {
                b = x;
            } else {
                a = x;
            }
            (v, fv) = (w, fw);
            (w, fw) = (x, fx);
            (x, fx) = (u, fu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                (v, fv) = (w, fw);
                (w, fw) = (u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    Ok(Minimum { x, fx, evaluations })
}

/// Gauss–Legendre nodes and weights on `[-1, 1]`: the `n`-point rule, exact for polynomials
/// of degree up to `2n − 1` (nodes by Newton's iteration on the Legendre polynomial `P_n`,
/// weights `2 / ((1 − x²) P_n'(x)²)`). Used where a fixed rule is needed (fast, smooth
/// objectives and their gradients) rather than the adaptive [`integrate`].
///
/// ```
/// use photonlab_core::quad::gauss_legendre;
/// let (x, w) = gauss_legendre(5);
/// // ∫_{-1}^{1} x⁴ dx = 2/5, exactly for a 5-point rule.
/// let q: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(4)).sum();
/// assert!((q - 0.4).abs() < 1e-14);
/// ```
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n {
        let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            let pn = if n == 0 { 1.0 } else { p1 };
            let pn1 = if n == 1 { 1.0 } else { p0 };
            dp = n as f64 * (z * pn - pn1) / (z * z - 1.0);
            let dz = pn / dp;
            z -= dz;
            if dz.abs() < 1e-16 {
                break;
            }
        }
        x[i] = z;
        w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
    (x, w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_legendre_is_exact_for_polynomials() {
        let (x, w) = gauss_legendre(10);
        for p in 0..20 {
            let q: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(p)).sum();
            let exact = if p % 2 == 1 {
                0.0
            } else {
                2.0 / (p as f64 + 1.0)
            };
            assert!((q - exact).abs() < 1e-14, "degree {p}: {q}");
        }
    }

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    #[test]
    fn smooth_integrals() {
        let v = integrate(f64::sin, 0.0, std::f64::consts::PI).unwrap();
        assert!(rel(v, 2.0) < 1e-12);
        let v = integrate(|x| (-x * x).exp(), -10.0, 10.0).unwrap();
        assert!(rel(v, std::f64::consts::PI.sqrt()) < 1e-12);
        let v = integrate(|x| x * x, 2.0, 0.0).unwrap();
        assert!(rel(v, -8.0 / 3.0) < 1e-13);
    }

    #[test]
    fn end_singularities() {
        // ∫_0^1 x^{-1/2} dx = 2 ; ∫_0^1 ln x dx = -1 ; ∫_{-1}^{1} (1-x²)^{-1/2} dx = π.
        assert!(rel(integrate(|x| 1.0 / x.sqrt(), 0.0, 1.0).unwrap(), 2.0) < 1e-9);
        assert!(rel(integrate(f64::ln, 0.0, 1.0).unwrap(), -1.0) < 1e-9);
        // (1 - x)(1 + x) rather than 1 - x² keeps full precision next to ±1.
        let v =
            integrate_singular_ends(|x| 1.0 / ((1.0 - x) * (1.0 + x)).sqrt(), -1.0, 1.0).unwrap();
        assert!(rel(v, std::f64::consts::PI) < 1e-9, "{v}");
    }

    #[test]
    fn brent_finds_minima() {
        let m = minimize(|x| (x - 0.3).powi(2) + 1.0, -1.0, 2.0, 1e-10).unwrap();
        assert!((m.x - 0.3).abs() < 1e-8);
        // Singular at both ends.
        let m = minimize(|x| 1.0 / x + 1.0 / (1.0 - x), 0.0, 1.0, 1e-10).unwrap();
        assert!((m.x - 0.5).abs() < 1e-7);
        assert!(minimize(|x| x, 1.0, 0.0, 1e-9).is_err());
    }
}

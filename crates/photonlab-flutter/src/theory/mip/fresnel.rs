//! The Fresnel integral `Φ(x) = ∫_0^x e^{-iπu²/2} du` and its slowly varying envelope, the
//! pieces of the accelerating camera's transform in closed form (Thm V.2.1, V.7).

use num_complex::Complex64;
use std::f64::consts::PI;

/// Below this `|x|` the Fresnel integral is summed as a power series (its terms stay below
/// `1e4`, so that little precision cancels), above it through the continued fraction of `erfc`.
pub const SERIES_LIMIT: f64 = 2.5;

pub(crate) const C_HALF: Complex64 = Complex64::new(0.5, -0.5);

/// `Φ(x) = ∫_0^x e^{-iπu²/2} du` by its power series (for `|x| ≤ SERIES_LIMIT`).
pub(crate) fn fresnel_series(x: f64) -> Complex64 {
    // Σ_n (-iπ/2)^n x^{2n+1} / (n! (2n+1))
    let z = Complex64::new(0.0, -PI / 2.0 * x * x);
    let mut term = Complex64::new(x, 0.0); // (-iπ/2)^n x^{2n+1} / n!
    let mut sum = term;
    for n in 1..200 {
        term = term * z / n as f64;
        let add = term / (2 * n + 1) as f64;
        sum += add;
        if add.norm() < 1e-17 * sum.norm().max(1e-300) {
            break;
        }
    }
    sum
}

/// `1 / K(z)` with `K` the continued fraction of `erfc(z) = e^{-z²}/√π · 1/K(z)`,
/// `K(z) = z + (1/2)/(z + 1/(z + (3/2)/(z + …)))` (modified Lentz), for `Re z > 0`.
fn erfc_cf_reciprocal(z: Complex64) -> Complex64 {
    let tiny = 1e-300;
    let mut f = z;
    if f.norm() < tiny {
        f = Complex64::new(tiny, 0.0);
    }
    let mut c = f;
    let mut d = Complex64::new(0.0, 0.0);
    for n in 1..5000 {
        let an = n as f64 / 2.0;
        d = z + an * d;
        if d.norm() < tiny {
            d = Complex64::new(tiny, 0.0);
        }
        c = z + an / c;
        if c.norm() < tiny {
            c = Complex64::new(tiny, 0.0);
        }
        d = 1.0 / d;
        let delta = c * d;
        f *= delta;
        if (delta - 1.0).norm() < 1e-16 {
            break;
        }
    }
    1.0 / f
}

/// The envelope `h(x) = (c - Φ(x)) e^{iπx²/2}` for `x ≥ 0`, `c = (1 - i)/2`:
/// `h(x) = e^{-iπ/4} erfc(e^{iπ/4}√(π/2) x) e^{iπx²/2} / √2`, `h(0) = c`, `h(x) ≈ -i/(πx)` for
/// large `x` (power series of `Φ` below [`SERIES_LIMIT`], continued fraction of `erfc` above).
///
/// ```
/// use photonlab_flutter::mip_analytic::{fresnel, fresnel_envelope};
/// use num_complex::Complex64;
/// use std::f64::consts::PI;
/// let c = Complex64::new(0.5, -0.5); // Φ(∞)
/// assert!((fresnel_envelope(0.0) - c).norm() < 1e-15);
/// // h(x) = (c − Φ(x)) e^{iπx²/2} on both sides of the series/asymptotic switch.
/// for x in [0.7, 3.0, 12.0] {
///     let h = (c - fresnel(x)) * Complex64::from_polar(1.0, PI / 2.0 * x * x);
///     assert!((fresnel_envelope(x) - h).norm() < 1e-12);
/// }
/// assert!((fresnel_envelope(50.0) - Complex64::new(0.0, -1.0 / (PI * 50.0))).norm() < 1e-6);
/// ```
pub fn fresnel_envelope(x: f64) -> Complex64 {
    let x = x.abs();
    if x <= SERIES_LIMIT {
        (C_HALF - fresnel_series(x)) * Complex64::from_polar(1.0, PI / 2.0 * x * x)
    } else {
        // c - Φ(x) = ∫_x^∞ e^{-iπu²/2} du = e^{-iπ/4} erfc(z)/√2, z = e^{iπ/4}√(π/2) x,
        // and erfc(z) = e^{-z²} /(√π K(z)) with e^{-z²} = e^{-iπx²/2}.
        let z = Complex64::from_polar((PI / 2.0).sqrt() * x, PI / 4.0);
        Complex64::from_polar(1.0 / (2.0 * PI).sqrt(), -PI / 4.0) * erfc_cf_reciprocal(z)
    }
}

/// `Φ(x) = ∫_0^x e^{-iπu²/2} du` (odd), for any real `x`.
///
/// ```
/// use photonlab_flutter::mip_analytic::fresnel;
/// use num_complex::Complex64;
/// assert!((fresnel(-1.3) + fresnel(1.3)).norm() < 1e-15); // odd
/// let phi1 = Complex64::new(0.779_893_400_376_822_8, -0.438_259_147_390_354_8);
/// assert!((fresnel(1.0) - phi1).norm() < 1e-13);
/// assert!((fresnel(1e4) - Complex64::new(0.5, -0.5)).norm() < 1e-4); // → c
/// ```
pub fn fresnel(x: f64) -> Complex64 {
    let s = x.signum();
    let ax = x.abs();
    if ax <= SERIES_LIMIT {
        fresnel_series(ax) * s
    } else {
        (C_HALF - fresnel_envelope(ax) * Complex64::from_polar(1.0, -PI / 2.0 * ax * ax)) * s
    }
}

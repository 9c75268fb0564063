//! From a continuous flutter-shutter design to a code (Thm III.2.1).

use crate::code::spectrum::{check_velocity, sinc};
use crate::code::Code;
use crate::error::{FlutterError, Result};
use num_complex::Complex64;
use photonlab_core::number::Num;
use photonlab_core::quad::{integrate_with, QuadOptions};
use std::f64::consts::PI;
use std::ops::RangeInclusive;

/// Whether to keep the half-slot phase `e^{is/2}` of (III.22).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SlotPhase {
    /// Keep it: the code's slot `k` is `[kΔt, (k+1)Δt)` and `α̂(vξ) = β̂(vξ)` on the band
    /// (for the infinite code).
    Keep,
    /// Drop it: the code is shifted by half a slot (`α̂` changes by a unit-modulus factor,
    /// the SNR does not); an even `β̂` then gives a code symmetric about `k = 0`.
    Drop,
}

/// The slot indices of a centred code of length `len`: `-⌊L/2⌋ ..= L-1-⌊L/2⌋`.
///
/// ```
/// use photonlab_flutter::discretize::code_index_range;
/// assert_eq!(code_index_range(5), -2..=2);
/// assert_eq!(code_index_range(4), -2..=1);
/// assert_eq!(code_index_range(7).count(), 7);
/// ```
pub fn code_index_range(len: usize) -> RangeInclusive<i64> {
    let half = (len / 2) as i64;
    -half..=(len as i64 - 1 - half)
}

/// `β̂ = 1` on `[-π|v|, π|v|]`: the ideal flutter shutter `α*(t) = sinc(tv)` (Thm VI.1.4).
///
/// ```
/// use photonlab_flutter::discretize::sinc_beta_hat;
/// let b = sinc_beta_hat(-0.5); // the band [-π/2, π/2]
/// assert_eq!(b(1.5).re, 1.0);
/// assert_eq!(b(-1.5).re, 1.0);
/// assert_eq!(b(1.6).norm(), 0.0);
/// ```
pub fn sinc_beta_hat(velocity: f64) -> impl Fn(f64) -> Complex64 {
    let cut = PI * velocity.abs();
    move |xi| {
        if xi.abs() <= cut {
            Complex64::new(1.0, 0.0)
        } else {
            Complex64::new(0.0, 0.0)
        }
    }
}

/// `β̂(ξ) = |aξ|^{-1/2} e^{-iπ/4 sign ξ}`: the ideal motion-invariant kernel
/// `1_{t>0}/√(at)` (Lemma V.2.2, up to a constant), Hermitian, singular at 0.
///
/// ```
/// use photonlab_flutter::discretize::mip_ideal_beta_hat;
/// use std::f64::consts::PI;
/// let b = mip_ideal_beta_hat(2.0);
/// assert!((b(2.0).norm() - 0.5).abs() < 1e-15); // |aξ|^{-1/2}
/// assert!((b(2.0).arg() + PI / 4.0).abs() < 1e-15);
/// assert!((b(-2.0) - b(2.0).conj()).norm() < 1e-15); // Hermitian
/// ```
pub fn mip_ideal_beta_hat(accel: f64) -> impl Fn(f64) -> Complex64 {
    move |xi| {
        let m = (accel * xi).abs().powf(-0.5);
        Complex64::from_polar(m, -PI / 4.0 * xi.signum())
    }
}

/// The sinc code (Thm III.2.1 with `β̂ = 1` on the band, velocity 1): `len` taps centred
/// on `k = 0`, slot blur `blur = |v|Δt ≤ 1` (the code's `Δt` is `blur`, for `v = 1`; use
/// [`Code::with_dt`] to rescale), centre tap normalised to 1, half-slot phase dropped.
///
/// As `blur → 0` with `len·blur → ∞` its gain tends to the ideal 1.17 (Cor VI.1.7); at
/// `blur = 1` the infinite code has exactly the noise of a one-pixel snapshot (Parseval).
///
/// ```
/// use photonlab_flutter::discretize::sinc_code;
/// use photonlab_flutter::{gain_vs_best_snapshot, BuiltinCode, ShutterKind};
/// // At one pixel of blur per slot it is the built-in `sinc` code, whose noise is nearly that
/// // of a one-pixel snapshot (Parseval): gain 0.9950 over the best one (docs/flutter/theory.md).
/// let c = sinc_code(52, 1.0)?;
/// assert_eq!(c, BuiltinCode::Sinc.code(1.0)?);
/// let g = gain_vs_best_snapshot(&c, 1.0, ShutterKind::Numerical)?;
/// assert!((g - 0.9950).abs() < 1e-3, "{g}");
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn sinc_code(len: usize, blur: f64) -> Result<Code> {
    let c = discretize(sinc_beta_hat(1.0), 1.0, blur, len, SlotPhase::Drop)?;
    let centre = c.coeffs()[len / 2];
    Code::new(c.coeffs().iter().map(|a| a / centre).collect(), blur)
}

/// The largest `|Im α_k| / max|Re α|` accepted (a Hermitian `β̂` gives a real code).
pub const MAX_REL_IMAG: f64 = 1e-7;

/// Thm III.2.1 (III.22): the code of length `len`, slots `k ∈ code_index_range(len)`, whose
/// transform matches a band-limited design `β̂` at velocity `v` on `[-π, π]`:
///
/// `α_k = (1/2πΔt) ∫_{-π|v|Δt}^{π|v|Δt} β̂(s/Δt) e^{is/2} e^{iks} / sinc(s/2π) ds`.
///
/// The `1/Δt` comes from (III.19) (the printed III.20–III.22 drop it; the numerical SNR is
/// scale invariant anyway). Requires `|v|Δt ≤ 1` (temporal sampling of III.19). `beta_hat`
/// is evaluated only on the band `|ξ| ≤ π|v|`, never at `ξ = 0` exactly, so integrable
/// singularities there (`|ξ|^{-1/2}`) are allowed: each half band is integrated after the
/// substitution `s = ±c u²`, which removes them.
///
/// Returns the real part; fails if the imaginary part is not negligible (`β̂` not
/// Hermitian) or if the quadrature fails.
///
/// ```
/// use photonlab_flutter::discretize::{discretize, sinc_beta_hat};
/// use photonlab_flutter::{BuiltinCode, SlotPhase};
/// // The built-in sinc code is Thm III.2.1 applied to β̂ = 1 on the band at |v|Δt = 1.
/// let c = discretize(sinc_beta_hat(1.0), 1.0, 1.0, 52, SlotPhase::Drop)?;
/// let centre = c.coeffs()[26];
/// let normalised: Vec<f64> = c.coeffs().iter().map(|a| a / centre).collect();
/// assert_eq!(normalised, BuiltinCode::Sinc.coeffs()?);
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn discretize(
    beta_hat: impl Fn(f64) -> Complex64,
    velocity: f64,
    dt: f64,
    len: usize,
    phase: SlotPhase,
) -> Result<Code> {
    check_velocity(velocity)?;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(FlutterError::param(
            "dt",
            format!("must be finite and positive, got {dt}", dt = Num(dt)),
        ));
    }
    let blur = velocity.abs() * dt;
    if blur > 1.0 + 1e-12 {
        return Err(FlutterError::param(
            "dt",
            format!(
                "Thm III.2.1 needs |v|dt <= 1 pixel, got {blur}",
                blur = Num(blur)
            ),
        ));
    }
    if len == 0 || len > crate::code::MAX_CODE_LENGTH {
        return Err(FlutterError::param(
            "length",
            format!(
                "the code length must be in 1..={}",
                crate::code::MAX_CODE_LENGTH
            ),
        ));
    }
    let c = PI * blur;
    // g(s) = β̂(s/Δt) [e^{is/2}] / sinc(s/2π)
    let g = |s: f64| {
        let p = match phase {
            SlotPhase::Keep => Complex64::from_polar(1.0, s / 2.0),
            SlotPhase::Drop => Complex64::new(1.0, 0.0),
        };
        beta_hat(s / dt) * p / sinc(s / (2.0 * PI))
    };
    // Both half bands at once after s = ±c·u², ds = 2cu du (u ∈ [0, 1]).
    let band = |k: f64, part: fn(Complex64) -> f64, abs_tol: f64| -> Result<f64> {
        let f = |u: f64| {
            let s = c * u * u;
            let plus = g(s) * Complex64::from_polar(1.0, k * s);
            let minus = g(-s) * Complex64::from_polar(1.0, -k * s);
            (part(plus) + part(minus)) * 2.0 * c * u
        };
        let o = QuadOptions {
            rel_tol: 1e-11,
            abs_tol,
            max_intervals: 4000,
        };
        Ok(integrate_with(f, 0.0, 1.0, o)?.value)
    };
    let scale = band(0.0, |z| z.norm(), 1e-300)?;
    if !(scale.is_finite() && scale > 0.0) {
        return Err(FlutterError::param(
            "beta_hat",
            "the design is zero (or not integrable) on the band",
        ));
    }
    let abs_tol = 1e-13 * scale;
    let norm = 1.0 / (2.0 * PI * dt);
    let mut re = Vec::with_capacity(len);
    let mut max_im = 0.0_f64;
    for k in code_index_range(len) {
        let k = k as f64;
        re.push(norm * band(k, |z| z.re, abs_tol)?);
        max_im = max_im.max((norm * band(k, |z| z.im, abs_tol)?).abs());
    }
    let max_re = re.iter().fold(0.0_f64, |m, a| m.max(a.abs()));
    if max_im > MAX_REL_IMAG * max_re + 1e-12 * norm * scale {
        return Err(FlutterError::param(
            "beta_hat",
            format!(
                "the design is not Hermitian (beta_hat(-xi) != conj beta_hat(xi)): the code has an \
                 imaginary part {max_im:.3e} against a real part {max_re:.3e}"
            ),
        ));
    }
    Code::new(re, dt)
}

#[allow(clippy::unwrap_used)]
#[cfg(test)]
mod tests {
    use super::*;
    use crate::code::spectrum::{abs_alpha_hat, alpha_hat};

    #[test]
    fn sinc_code_values() {
        // Thesis ch. VIII §1.9: 1, -0.0917, 0.0296, -0.0141, 0.0082, -0.0053 from the centre.
        let c = discretize(sinc_beta_hat(1.0), 1.0, 1.0, 52, SlotPhase::Drop).unwrap();
        let a = c.coeffs();
        // Unnormalised centre tap: (1/2π) ∫_{-π}^{π} ds / sinc(s/2π) = 4G/π (G: Catalan).
        let catalan = 0.915_965_594_177_219_015_054_603_514_932_384_110_774;
        assert!((a[26] - 4.0 * catalan / PI).abs() < 1e-10, "{}", a[26]);
        let expected = [1.0, -0.0917, 0.0296, -0.0141, 0.0082, -0.0053];
        for (j, e) in expected.iter().enumerate() {
            let r = a[26 + j] / a[26];
            assert!((r - e).abs() < 5e-5, "tap {j}: {r}");
            // Symmetric about the centre.
            assert!((a[26 - j] - a[26 + j]).abs() < 1e-12);
        }
        // The whole published table (4 decimals).
        let published = [
            0.0002, -0.0002, 0.0002, -0.0003, 0.0003, -0.0003, 0.0003, -0.0004, 0.0004, -0.0005,
            0.0005, -0.0006, 0.0007, -0.0008, 0.0009, -0.0011, 0.0014, -0.0017, 0.0021, -0.0027,
            0.0037, -0.0053, 0.0082, -0.0141, 0.0296, -0.0917, 1.0000, -0.0917, 0.0296, -0.0141,
            0.0082, -0.0053, 0.0037, -0.0027, 0.0021, -0.0017, 0.0014, -0.0011, 0.0009, -0.0008,
            0.0007, -0.0006, 0.0005, -0.0005, 0.0004, -0.0004, 0.0003, -0.0003, 0.0003, -0.0003,
            0.0002, -0.0002,
        ];
        for (k, (x, p)) in a.iter().zip(published).enumerate() {
            assert!(
                (x / a[26] - p).abs() < 5.1e-5,
                "k = {k}: {} vs {p}",
                x / a[26]
            );
        }
    }

    #[test]
    fn known_code_is_recovered_exactly_at_unit_blur() {
        // At |v|Δt = 1 the design band is the full period: β̂ = α̂ of a code gives it back.
        let (v, dt) = (2.0, 0.5);
        let src = Code::new(vec![1.0, 2.0, -1.0, 0.5], dt).unwrap();
        let beta = |xi: f64| alpha_hat(&src, xi);
        let c = discretize(beta, v, dt, 9, SlotPhase::Keep).unwrap();
        for (k, a) in code_index_range(9).zip(c.coeffs()) {
            let expected = if (0..4).contains(&k) {
                src.coeffs()[k as usize]
            } else {
                0.0
            };
            assert!((a - expected).abs() < 1e-9, "k = {k}: {a}");
        }
    }

    #[test]
    fn long_sinc_code_is_flat_on_the_band() {
        // Thm III.2.1: α̂(vξ) → β̂(vξ) = 1 on [-π, π] as the code grows (the periodised
        // 1/sinc has a kink at ±π, so convergence is slowest near the band edge).
        let dev = |len: usize| {
            let c = discretize(sinc_beta_hat(1.0), 1.0, 1.0, len, SlotPhase::Keep).unwrap();
            (0..=50)
                .map(|i| (abs_alpha_hat(&c, 2.5 * i as f64 / 50.0) - 1.0).abs())
                .fold(0.0, f64::max)
        };
        let (d51, d401) = (dev(51), dev(401));
        assert!(d401 < 0.01, "{d401}");
        assert!(d401 < d51 / 4.0, "{d51} -> {d401}");
        // At half the slot blur the band is inside the period: flat to the edge.
        let c = discretize(sinc_beta_hat(1.0), 1.0, 0.5, 401, SlotPhase::Keep).unwrap();
        let m = abs_alpha_hat(&c, 3.0);
        assert!((m - 1.0).abs() < 0.02, "{m}");
    }

    #[test]
    fn mip_ideal_is_real_and_peaked() {
        let c = discretize(mip_ideal_beta_hat(1.0), 1.0, 1.0, 52, SlotPhase::Drop).unwrap();
        let a = c.coeffs();
        let (imax, _) =
            a.iter().enumerate().fold(
                (0, 0.0),
                |(i, m), (j, &x)| if x.abs() > m { (j, x.abs()) } else { (i, m) },
            );
        // The causal kernel 1/√t: the largest taps sit just after the centre, the tail
        // after it decays slowly and stays positive.
        assert!((26..=28).contains(&imax), "{imax}");
        assert!(a[30..].iter().all(|&x| x > 0.0));
    }

    #[test]
    fn refusals() {
        assert!(discretize(sinc_beta_hat(1.0), 1.0, 1.5, 10, SlotPhase::Drop).is_err());
        assert!(discretize(sinc_beta_hat(1.0), 0.0, 1.0, 10, SlotPhase::Drop).is_err());
        assert!(discretize(sinc_beta_hat(1.0), 1.0, 1.0, 0, SlotPhase::Drop).is_err());
        // Not Hermitian: β̂(ξ) = e^{iξ²} (even modulus, even phase).
        let bad = |xi: f64| Complex64::from_polar(1.0, xi * xi);
        assert!(matches!(
            discretize(bad, 1.0, 1.0, 8, SlotPhase::Drop),
            Err(FlutterError::Parameter {
                name: "beta_hat",
                ..
            })
        ));
        assert_eq!(code_index_range(52), -26..=25);
        assert_eq!(code_index_range(1), 0..=0);
        assert_eq!(code_index_range(5), -2..=2);
    }
}

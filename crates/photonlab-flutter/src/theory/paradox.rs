//! The deconvolution gain of the flutter shutter paradox (thesis ch. VI, Cor VI.1.8): the
//! ideal numerical flutter shutter `α*(t) = sinc(tv)` (Thm VI.1.4) truncated to an exposure
//! span `S`.

use crate::code::spectrum::sinc;
use crate::error::{FlutterError, Result};
use crate::theory::snapshot::best_snapshot;
use photonlab_core::number::Num;
use photonlab_core::quad::{integrate_with, QuadOptions};
use std::f64::consts::PI;

const Q: QuadOptions = QuadOptions {
    rel_tol: 1e-12,
    abs_tol: 1e-14,
    max_intervals: 2000,
};

/// The gain over the best snapshot of the ideal flutter shutter truncated to a span of blur
/// `blur = |v| S` pixels; Cor VI.1.8 at `blur = b*`.
///
/// `α(t) = sinc(tv) 1_{|t| ≤ S/2}` is a continuous gain function (Cor III.1.2). With
/// `u = vt` its transform is `α̂(vξ) = A(ξ)/|v|`, `A(ξ) = ∫_{-B/2}^{B/2} sinc(u) e^{-iξu} du`,
/// `B = |v| S`, and `‖α‖₂² = (1/|v|) ∫_{-B/2}^{B/2} sinc²`, so that (Thm III.1.3)
/// `N = |v| ∫_{-B/2}^{B/2} sinc² · ∫_{-π}^{π} dξ / A(ξ)²` and the gain over the best snapshot
/// `√(N*(v)/N) = √(E(b*) / (∫sinc² ∫dξ/A²))` depends on the blur `B` only. Cor VI.1.8 is
/// `B = b* ≈ 1.0903` (the snapshot's own exposure).
///
/// ```
/// use photonlab_flutter::paradox::truncated_sinc_gain;
/// // Truncating the ideal shutter to a longer span loses less (Cor VI.1.8).
/// let (short, long) = (truncated_sinc_gain(2.0)?, truncated_sinc_gain(50.0)?);
/// assert!(short > 0.0 && short < long);
/// assert!(truncated_sinc_gain(0.0).is_err());
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn truncated_sinc_gain(blur: f64) -> Result<f64> {
    if !(blur.is_finite() && blur > 0.0 && blur <= 4096.0) {
        return Err(FlutterError::param(
            "blur",
            format!(
                "the truncation span |v|S must lie in (0, 4096] pixels, got {blur}",
                blur = Num(blur)
            ),
        ));
    }
    let h = blur / 2.0;
    let l2 = integrate_with(|u| sinc(u).powi(2), -h, h, Q)?.value;
    // A(ξ) is real and even (even kernel).
    let a = |xi: f64| -> f64 {
        integrate_with(|u| sinc(u) * (xi * u).cos(), -h, h, Q).map_or(f64::NAN, |q| q.value)
    };
    let inv = integrate_with(|xi| a(xi).powi(-2), 0.0, PI, Q)?.value * 2.0;
    if !(inv.is_finite() && inv > 0.0) {
        return Err(FlutterError::NotInvertible {
            min_abs_ft: 0.0,
            reason: format!(
                "the truncated sinc of span {blur} px vanishes on the band",
                blur = Num(blur)
            ),
        });
    }
    let b = best_snapshot(1.0)?;
    Ok((b.noise_integral / (l2 * inv)).sqrt())
}

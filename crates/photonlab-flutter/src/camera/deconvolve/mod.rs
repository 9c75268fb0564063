//! Deconvolution of flutter-shutter observations along image rows: the inverse filter
//! `1_[-π,π](ξ) / α̂(vξ)` (III.15), an optional Wiener filter, and two boundary treatments,
//! the thesis' mirror extension (ch. VIII §1) and a least-squares fit of the valid window.

mod dense;
mod filters;
mod lsq;
mod mirror;

use crate::code::Code;
use crate::error::{FlutterError, Result};
use mirror::restore_mirror;

pub use dense::deconvolve_rows_lsq_reference;
pub(crate) use filters::check_kernel_gain;
pub use filters::{
    blur_transfer, centred_transfer, centring, check_invertible, min_margin, Boundary, Filter,
    MIN_KERNEL_GAIN,
};
pub use lsq::{deconvolve_rows_lsq_full, LsqPlan, MAX_LSQ_FILL};

/// Deconvolves every row of a `width`-wide plane of cropped observations (the valid window
/// only) and returns the restored rows, same size.
///
/// The FFT periodises, so the part of the acquisition that wrapped around is cropped first
/// (a margin of at least ⌈L|v|Δt⌉ pixels on each side of the blur direction, [`min_margin`]).
/// Then either [`Boundary::Mirror`] (the thesis' method): the cropped rows are extended by
/// half-sample mirror symmetry to twice their length, deconvolved, and cropped back; or
/// [`Boundary::Lsq`]: the rows are restored as the least-squares solution of
/// `min_x ‖M(h ∗ x) − o‖²` on a domain that also holds the pixels the window sees through the
/// kernel (the unseen border), the border being fixed by a first-difference prior. No
/// artificial symmetry is imposed, so the deterministic boundary error that mirror extension
/// spreads through the image disappears ([`LsqPlan`]; the dense solver it replaced is kept
/// as [`deconvolve_rows_lsq_reference`] to check it against).
///
/// ```
/// use photonlab_flutter::deconvolve::{deconvolve_rows, Boundary, Filter};
/// use photonlab_flutter::BuiltinCode;
/// // A flat landscape u = 100 is observed as 100 ∫α (∫α = 26 for Agrawal at Δt = 1): both
/// // boundaries restore it.
/// let code = BuiltinCode::Agrawal.code(1.0)?;
/// let obs = vec![2600.0f32; 3 * 64];
/// for boundary in [Boundary::Mirror, Boundary::Lsq] {
///     let out = deconvolve_rows(&obs, 64, &code, 1.0, Filter::Inverse, boundary)?;
///     assert_eq!(out.len(), obs.len());
///     assert!(out.iter().all(|v| (v - 100.0).abs() < 1e-2), "{boundary:?}");
/// }
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn deconvolve_rows(
    obs: &[f32],
    width: usize,
    code: &Code,
    velocity: f64,
    filter: Filter,
    boundary: Boundary,
) -> Result<Vec<f32>> {
    if width < 2 || !obs.len().is_multiple_of(width) {
        return Err(FlutterError::param(
            "observation",
            format!("{} samples do not form rows of {width} pixels", obs.len()),
        ));
    }
    if let Filter::Wiener(k) = filter {
        if !(k.is_finite() && k >= 0.0) {
            return Err(FlutterError::param(
                "wiener",
                format!("{k}: must be a finite K >= 0"),
            ));
        }
    }
    check_kernel_gain(code)?;
    if filter == Filter::Inverse {
        check_invertible(code, velocity)?;
    }
    match boundary {
        Boundary::Mirror => restore_mirror(obs, width, code, velocity, filter),
        Boundary::Lsq => LsqPlan::new(code, velocity, width, 0, filter)?.restore(obs),
    }
}

#[allow(clippy::unwrap_used)]
#[cfg(test)]
mod tests;

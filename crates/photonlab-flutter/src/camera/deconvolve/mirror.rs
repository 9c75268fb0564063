//! The thesis' boundary (ch. VIII §1): the cropped rows extended by half-sample mirror
//! symmetry to twice their length, deconvolved by the inverse or Wiener filter, cropped back.

use super::filters::{blur_transfer, restoration_gains, Filter};
use crate::code::Code;
use crate::error::{FlutterError, Result};
use photonlab_core::fft::Fft1d;
use rayon::prelude::*;

/// The rows of `obs` (`width` wide, checked by the caller) restored with the mirror boundary.
pub(super) fn restore_mirror(
    obs: &[f32],
    width: usize,
    code: &Code,
    velocity: f64,
    filter: Filter,
) -> Result<Vec<f32>> {
    let scale = code.l1_norm();
    let n = 2 * width;
    let fft = Fft1d::new(n)?;
    let gains = restoration_gains(&blur_transfer(code, velocity, n), filter, scale);
    let mut out = vec![0.0f32; obs.len()];
    out.par_chunks_mut(width)
        .zip(obs.par_chunks(width))
        .for_each_init(
            || fft.scratch(),
            |s, (dst, src)| {
                // Half-sample symmetric extension: o0..o_{w-1}, o_{w-1}..o0.
                for (i, &v) in src.iter().enumerate() {
                    s.real[i] = f64::from(v);
                    s.real[n - 1 - i] = f64::from(v);
                }
                fft.forward(s);
                for (z, g) in s.spectrum.iter_mut().zip(&gains) {
                    *z *= g;
                }
                fft.inverse(s);
                for (d, &r) in dst.iter_mut().zip(&s.real) {
                    *d = r as f32;
                }
            },
        );
    if !out.iter().all(|x| x.is_finite()) {
        // The observation was finite and the kernel's gain checked: samples near
        // f32's limit times the inverse filter's gain (up to 1e9/‖α‖₁) overflowed.
        let largest = gains.iter().map(|g| g.norm()).fold(0.0, f64::max);
        return Err(FlutterError::param(
            "input",
            format!(
                "the restored image overflows f32 (the inverse filter's largest gain \
                 is {largest:.3e} for `dt` = {:e}, `velocity` = {velocity}): scale the \
                 input down",
                code.dt()
            ),
        ));
    }
    Ok(out)
}

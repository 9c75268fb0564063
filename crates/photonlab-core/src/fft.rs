//! Real FFTs along the rows of a plane (realfft), planned once per length and shared across
//! rows processed in parallel (rayon). Transforms run in `f64`: the inverse filters of the
//! flutter shutter amplify rounding errors by 1/min|α̂|, and f32 would show.
//!
//! Convention: `forward` gives `X[k] = Σ_x x[x] e^{−2iπkx/N}` for k = 0..=N/2 (frequency
//! ξ_k = 2πk/N in radians per pixel); `inverse` includes the 1/N normalisation, so
//! `inverse(forward(x)) = x`.

use crate::error::{CoreError, Result};
use num_complex::Complex64;
use rayon::prelude::*;
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use std::collections::HashMap;
use std::sync::Arc;

/// The forward and inverse real FFT plans of one length, with scratch sizes.
#[derive(Clone)]
pub struct Fft1d {
    len: usize,
    r2c: Arc<dyn RealToComplex<f64>>,
    c2r: Arc<dyn ComplexToReal<f64>>,
}

impl std::fmt::Debug for Fft1d {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Fft1d").field("len", &self.len).finish()
    }
}

/// Per-thread buffers for [`Fft1d`], so hot loops do not allocate.
#[derive(Debug)]
pub struct FftScratch {
    /// Real signal buffer (length N).
    pub real: Vec<f64>,
    /// Spectrum buffer (length N/2 + 1).
    pub spectrum: Vec<Complex64>,
    work_fwd: Vec<Complex64>,
    work_inv: Vec<Complex64>,
}

impl Fft1d {
    /// Plans the transforms of length `len` (any length ≥ 1; mixed radix or Bluestein).
    ///
    /// ```
    /// use photonlab_core::fft::Fft1d;
    /// let f = Fft1d::new(8)?;
    /// assert_eq!((f.len(), f.bins()), (8, 5));
    /// assert!(Fft1d::new(0).is_err());
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn new(len: usize) -> Result<Self> {
        FftPlans::default().get(len)
    }

    /// The transform length N.
    ///
    /// ```
    /// use photonlab_core::fft::Fft1d;
    /// assert_eq!(Fft1d::new(12)?.len(), 12);
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always false (a plan has length ≥ 1).
    ///
    /// ```
    /// use photonlab_core::fft::Fft1d;
    /// assert!(!Fft1d::new(1)?.is_empty());
    /// assert!(Fft1d::new(0).is_err());
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The number of spectrum bins, N/2 + 1.
    ///
    /// ```
    /// use photonlab_core::fft::Fft1d;
    /// assert_eq!(Fft1d::new(8)?.bins(), 5); // DC ..= Nyquist
    /// assert_eq!(Fft1d::new(7)?.bins(), 4);
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn bins(&self) -> usize {
        self.len / 2 + 1
    }

    /// The frequency of bin `k` in radians per sample, in [0, π].
    ///
    /// ```
    /// use photonlab_core::fft::Fft1d;
    /// let f = Fft1d::new(8)?;
    /// assert_eq!(f.frequency(0), 0.0);
    /// assert!((f.frequency(4) - std::f64::consts::PI).abs() < 1e-15); // Nyquist
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn frequency(&self, k: usize) -> f64 {
        2.0 * std::f64::consts::PI * k as f64 / self.len as f64
    }

    /// Buffers sized for this plan.
    ///
    /// ```
    /// use photonlab_core::fft::Fft1d;
    /// let f = Fft1d::new(10)?;
    /// let s = f.scratch();
    /// assert_eq!((s.real.len(), s.spectrum.len()), (f.len(), f.bins()));
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn scratch(&self) -> FftScratch {
        FftScratch {
            real: vec![0.0; self.len],
            spectrum: vec![Complex64::new(0.0, 0.0); self.bins()],
            work_fwd: vec![Complex64::new(0.0, 0.0); self.r2c.get_scratch_len()],
            work_inv: vec![Complex64::new(0.0, 0.0); self.c2r.get_scratch_len()],
        }
    }

    /// `scratch.spectrum ← FFT(scratch.real)` (`scratch.real` is used as work space).
    ///
    /// ```
    /// use photonlab_core::fft::Fft1d;
    /// // The DFT of a unit impulse is flat: every bin is 1.
    /// let f = Fft1d::new(6)?;
    /// let mut s = f.scratch();
    /// s.real.fill(0.0);
    /// s.real[0] = 1.0;
    /// f.forward(&mut s);
    /// assert!(s.spectrum.iter().all(|c| (c.re - 1.0).abs() < 1e-12 && c.im.abs() < 1e-12));
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn forward(&self, s: &mut FftScratch) {
        // Lengths match by construction of the scratch, so realfft cannot fail here.
        let _ = self
            .r2c
            .process_with_scratch(&mut s.real, &mut s.spectrum, &mut s.work_fwd);
    }

    /// `scratch.real ← IFFT(scratch.spectrum) / N` (`scratch.spectrum` is used as work space).
    ///
    /// The imaginary parts of the DC and (even N) Nyquist bins are ignored, as they must be
    /// for a real signal.
    ///
    /// ```
    /// use photonlab_core::fft::Fft1d;
    /// // forward then inverse is the identity (the inverse divides by N).
    /// let f = Fft1d::new(7)?;
    /// let mut s = f.scratch();
    /// let x = [1.0, -2.0, 0.5, 3.0, 0.0, 4.0, -1.0];
    /// s.real.copy_from_slice(&x);
    /// f.forward(&mut s);
    /// f.inverse(&mut s);
    /// assert!(s.real.iter().zip(x).all(|(a, b)| (a - b).abs() < 1e-12));
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn inverse(&self, s: &mut FftScratch) {
        s.spectrum[0].im = 0.0;
        if self.len.is_multiple_of(2) {
            if let Some(last) = s.spectrum.last_mut() {
                last.im = 0.0;
            }
        }
        let _ = self
            .c2r
            .process_with_scratch(&mut s.spectrum, &mut s.real, &mut s.work_inv);
        let k = 1.0 / self.len as f64;
        s.real.iter_mut().for_each(|v| *v *= k);
    }
}

/// A cache of plans by length.
#[derive(Default)]
pub struct FftPlans {
    planner: RealFftPlanner<f64>,
    plans: HashMap<usize, Fft1d>,
}

impl std::fmt::Debug for FftPlans {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FftPlans")
            .field("lengths", &self.plans.keys().collect::<Vec<_>>())
            .finish()
    }
}

impl FftPlans {
    /// The plan of length `len`, created on first use.
    ///
    /// ```
    /// use photonlab_core::fft::FftPlans;
    /// let mut plans = FftPlans::default();
    /// let a = plans.get(12)?;
    /// assert_eq!(a.bins(), 7);
    /// assert!(plans.get(0).is_err());
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn get(&mut self, len: usize) -> Result<Fft1d> {
        if len == 0 {
            return Err(CoreError::param("fft length", "must be at least 1"));
        }
        if let Some(p) = self.plans.get(&len) {
            return Ok(p.clone());
        }
        let plan = Fft1d {
            len,
            r2c: self.planner.plan_fft_forward(len),
            c2r: self.planner.plan_fft_inverse(len),
        };
        self.plans.insert(len, plan.clone());
        Ok(plan)
    }
}

/// Filters every row of a `width`-wide row-major plane by the transfer function
/// `transfer[k]` (one complex gain per bin k = 0..=width/2), in parallel over rows.
///
/// ```
/// use num_complex::Complex64;
/// use photonlab_core::fft::filter_rows;
/// // The all-pass transfer function leaves each row unchanged; zeroing every bin but DC
/// // replaces each row by its mean.
/// let plane = [1.0f32, 2.0, 3.0, 6.0, 0.0, 0.0, 0.0, 4.0];
/// let ones = vec![Complex64::new(1.0, 0.0); 3];
/// let same = filter_rows(&plane, 4, &ones)?;
/// assert!(same.iter().zip(plane).all(|(a, b)| (a - b).abs() < 1e-5));
/// let dc = [Complex64::new(1.0, 0.0), Complex64::new(0.0, 0.0), Complex64::new(0.0, 0.0)];
/// let means = filter_rows(&plane, 4, &dc)?;
/// assert!(means[..4].iter().all(|v| (v - 3.0).abs() < 1e-5));
/// assert!(means[4..].iter().all(|v| (v - 1.0).abs() < 1e-5));
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn filter_rows(plane: &[f32], width: usize, transfer: &[Complex64]) -> Result<Vec<f32>> {
    let fft = Fft1d::new(width)?;
    if transfer.len() != fft.bins() || !plane.len().is_multiple_of(width) {
        return Err(CoreError::param(
            "transfer",
            format!(
                "{} gains for rows of {width} samples (needs {}), plane of {} samples",
                transfer.len(),
                fft.bins(),
                plane.len()
            ),
        ));
    }
    let mut out = vec![0.0f32; plane.len()];
    out.par_chunks_mut(width)
        .zip(plane.par_chunks(width))
        .for_each_init(
            || fft.scratch(),
            |s, (dst, src)| {
                for (r, &v) in s.real.iter_mut().zip(src) {
                    *r = f64::from(v);
                }
                fft.forward(s);
                for (z, h) in s.spectrum.iter_mut().zip(transfer) {
                    *z *= h;
                }
                fft.inverse(s);
                for (d, &r) in dst.iter_mut().zip(&s.real) {
                    *d = r as f32;
                }
            },
        );
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_shift_theorem() {
        for n in [1usize, 2, 7, 16, 51, 816] {
            let fft = Fft1d::new(n).unwrap();
            let mut s = fft.scratch();
            let x: Vec<f64> = (0..n).map(|i| ((i * 37) % 11) as f64 - 3.5).collect();
            s.real.copy_from_slice(&x);
            fft.forward(&mut s);
            fft.inverse(&mut s);
            for (a, b) in s.real.iter().zip(&x) {
                assert!((a - b).abs() < 1e-10, "n={n}");
            }
        }
        // A phase ramp e^{-iξ} delays a row by one sample (circularly).
        let w = 8;
        let row: Vec<f32> = (0..w).map(|i| i as f32).collect();
        let fft = Fft1d::new(w).unwrap();
        let h: Vec<Complex64> = (0..fft.bins())
            .map(|k| Complex64::from_polar(1.0, -fft.frequency(k)))
            .collect();
        let out = filter_rows(&row, w, &h).unwrap();
        let expect = [7.0, 0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        for (a, b) in out.iter().zip(expect) {
            assert!((a - b).abs() < 1e-5);
        }
        assert!(filter_rows(&row, w, &h[..2]).is_err());
    }
}

//! The fast least-squares boundary: rows restored on the valid window with an unseen border
//! fixed by a first-difference prior, one FFT pair and one small matrix product per row
//! (III.15, [`LsqPlan`]).

use super::dense::{LsqSolver, LSQ_GUARD};
use super::filters::{
    blur_transfer, check_invertible, check_kernel_gain, check_lsq_window, min_margin, Filter,
};
use crate::code::Code;
use crate::error::{FlutterError, Result};
use num_complex::Complex64;
use photonlab_core::fft::Fft1d;
use rayon::prelude::*;
use std::sync::Arc;

/// The largest fill matrix (`gap × width` entries) an [`LsqPlan`] builds.
pub const MAX_LSQ_FILL: usize = 1 << 26;

/// Rows restored together by one matrix product in [`LsqPlan::restore`]. Fixed, so that the
/// work split, hence every rounding, is the same whatever the thread count.
const LSQ_BLOCK: usize = 32;

/// The smallest odd `n ≥ m` whose prime factors are 3, 5 and 7 (a fast FFT length without a
/// Nyquist bin; see [`LsqPlan`]).
fn odd_smooth_len(m: usize) -> usize {
    let mut n = m.max(1) | 1;
    loop {
        let mut k = n;
        for p in [3, 5, 7] {
            while k.is_multiple_of(p) {
                k /= p;
            }
        }
        if k == 1 {
            return n;
        }
        n += 2;
    }
}

/// The least-squares restoration of rows of `width` observed pixels, planned once for a
/// code, a velocity and a row width and then applied to any number of rows (every row of
/// every plane, the noisy and the noiseless acquisitions alike).
///
/// # The problem
///
/// The row `u` lives on the observed pixels plus an unseen border of `g = 2(⌈L|v|Δt⌉ + 16)`
/// pixels that the kernel reaches, laid on a circle of `P = width + g` pixels (the border
/// closes the circle, so the one unknown border serves both ends, as the kernel's tails do
/// through the periodic band-limited model of the simulator). Every row `u` whose blur
/// `h ∗ u` (III.18, the centred transfer [`blur_transfer`] on the `P` grid) equals the
/// observation `o` on the window is `u = C⁻¹[o; z]`, with `C⁻¹` the inverse filter
/// `1/α̂(vξ)` (III.15) and `z ∈ ℝ^g` the blurred values on the border, which nothing
/// observes. Among them the restoration is the one of least `‖Du‖²`, `D` the first
/// difference along the row cut in the middle of the border (no difference links the two
/// ends): the limit `μ → 0` of `min ‖M(h ∗ u) − o‖² + μ‖Du‖²`, the problem of the dense
/// solver (`deconvolve_rows_lsq_reference`).
///
/// # Why it is cheap
///
/// `‖Du‖² = yᵀTy` with `y = [o; z]` and `T = C⁻ᵀDᵀDC⁻¹`: the cyclic part is the circulant
/// of symbol `|1/α̂(vξ)|²·(2 − 2cos ξ)` (one FFT) and the cut removes a rank-one term, so
/// `T` costs O(P log P + g·width) to build. The optimal border is linear in the data,
/// `z = −T_zz⁻¹T_zo·o =: F o`, with one `g × g` Cholesky factorisation per plan. Each row
/// then costs one `g × width` product (done for blocks of rows as one matrix product, in
/// `f32`: `z` is a blurred grey level, which `f32` keeps far more precisely than the photon
/// noise) and one FFT pair of length `P` in `f64`, as the mirror boundary's
/// inverse filter does.
///
/// The Wiener filter has no exact fit; with it the plan keeps the dense normal-equation
/// solver, `min ‖M(h ∗ x) − o‖² + μ‖Dx‖² + K‖α‖₁²‖x‖²`, factored once per plan.
#[derive(Debug)]
pub struct LsqPlan {
    width: usize,
    margin: usize,
    method: LsqMethod,
}

#[derive(Debug)]
enum LsqMethod {
    Periodic(Box<PeriodicLsq>),
    Dense(Box<LsqSolver>),
}

impl LsqPlan {
    /// Plans the restoration of rows of `width` observed pixels; [`LsqPlan::restore`] returns
    /// the pixels `margin..width − margin` of each row.
    ///
    /// ```
    /// use photonlab_flutter::deconvolve::{Filter, LsqPlan};
    /// use photonlab_flutter::Code;
    /// let code = Code::new(vec![1.0, 0.0, 1.0, 1.0], 1.0)?;
    /// let plan = LsqPlan::new(&code, 1.0, 32, 4, Filter::Inverse)?;
    /// assert_eq!((plan.width(), plan.output_width()), (32, 24));
    /// assert!(LsqPlan::new(&code, 1.0, 8, 4, Filter::Inverse).is_err()); // no window left
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(
        code: &Code,
        velocity: f64,
        width: usize,
        margin: usize,
        filter: Filter,
    ) -> Result<Self> {
        check_kernel_gain(code)?;
        let inner_ok = margin
            .checked_mul(2)
            .and_then(|m| m.checked_add(1))
            .is_some_and(|m| m <= width);
        if width < 2 || !inner_ok {
            return Err(FlutterError::param(
                "observation",
                format!(
                    "rows of {width} pixels cannot keep a window inside a {margin}-pixel margin"
                ),
            ));
        }
        let method = match filter {
            Filter::Inverse => {
                check_invertible(code, velocity)?;
                LsqMethod::Periodic(Box::new(PeriodicLsq::new(code, velocity, width)?))
            }
            Filter::Wiener(k) => {
                if !(k.is_finite() && k >= 0.0) {
                    return Err(FlutterError::param(
                        "wiener",
                        format!("{k}: must be a finite K >= 0"),
                    ));
                }
                LsqMethod::Dense(Box::new(LsqSolver::new(code, velocity, width, filter)?))
            }
        };
        Ok(LsqPlan {
            width,
            margin,
            method,
        })
    }

    /// The observed row length.
    ///
    /// ```
    /// use photonlab_flutter::deconvolve::{Filter, LsqPlan};
    /// use photonlab_flutter::Code;
    /// let code = Code::new(vec![1.0, 0.0, 1.0, 1.0], 1.0)?;
    /// let plan = LsqPlan::new(&code, 1.0, 20, 2, Filter::Inverse)?;
    /// assert_eq!(plan.width(), 20);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn width(&self) -> usize {
        self.width
    }

    /// The restored row length, `width − 2·margin`.
    ///
    /// ```
    /// use photonlab_flutter::deconvolve::{Filter, LsqPlan};
    /// use photonlab_flutter::Code;
    /// let code = Code::new(vec![1.0, 0.0, 1.0, 1.0], 1.0)?;
    /// let plan = LsqPlan::new(&code, 1.0, 20, 3, Filter::Inverse)?;
    /// assert_eq!(plan.output_width(), plan.width() - 2 * 3);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn output_width(&self) -> usize {
        self.width - 2 * self.margin
    }

    fn check_rows(&self, obs: &[f32]) -> Result<()> {
        if obs.len().is_multiple_of(self.width) {
            Ok(())
        } else {
            Err(FlutterError::param(
                "observation",
                format!(
                    "{} samples do not form rows of {} pixels",
                    obs.len(),
                    self.width
                ),
            ))
        }
    }

    /// Restores every row of `obs` (rows of [`LsqPlan::width`] pixels); returns rows of
    /// [`LsqPlan::output_width`] pixels. The border fill is computed in `f32`.
    ///
    /// ```
    /// use photonlab_flutter::deconvolve::{Filter, LsqPlan};
    /// use photonlab_flutter::Code;
    /// // A flat landscape of level 10 is observed as 10 ∫α: its restoration is flat at 10.
    /// let code = Code::new(vec![1.0, 0.0, 1.0, 1.0], 1.0)?;
    /// let plan = LsqPlan::new(&code, 1.0, 32, 4, Filter::Inverse)?;
    /// let obs = vec![(10.0 * code.integral()) as f32; 2 * 32]; // two rows
    /// let out = plan.restore(&obs)?;
    /// assert_eq!(out.len(), 2 * 24);
    /// assert!(out.iter().all(|x| (x - 10.0).abs() < 1e-3));
    /// assert!(plan.restore(&obs[..31]).is_err()); // not whole rows
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn restore(&self, obs: &[f32]) -> Result<Vec<f32>> {
        self.run(obs, false)
    }

    /// As [`LsqPlan::restore`] with every step in `f64` (one matrix-vector product per row):
    /// the reference that bounds the error of the `f32` fill.
    ///
    /// ```
    /// use photonlab_flutter::deconvolve::{Filter, LsqPlan};
    /// use photonlab_flutter::Code;
    /// let code = Code::new(vec![1.0, 0.0, 1.0, 1.0], 1.0)?;
    /// let plan = LsqPlan::new(&code, 1.0, 32, 4, Filter::Inverse)?;
    /// let obs: Vec<f32> = (0..32).map(|i| 20.0 + (i % 5) as f32).collect();
    /// let (a, b) = (plan.restore(&obs)?, plan.restore_f64(&obs)?);
    /// assert_eq!(a.len(), b.len());
    /// assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-3));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn restore_f64(&self, obs: &[f32]) -> Result<Vec<f32>> {
        self.run(obs, true)
    }

    fn run(&self, obs: &[f32], exact: bool) -> Result<Vec<f32>> {
        self.check_rows(obs)?;
        let (w, inner) = (self.width, self.output_width());
        let mut out = vec![0.0f32; obs.len() / w * inner];
        match &self.method {
            LsqMethod::Dense(solver) => {
                out.par_chunks_mut(inner)
                    .zip(obs.par_chunks(w))
                    .for_each(|(dst, src)| solver.solve(src, self.margin, dst));
            }
            LsqMethod::Periodic(p) => {
                out.par_chunks_mut(inner * LSQ_BLOCK)
                    .zip(obs.par_chunks(w * LSQ_BLOCK))
                    .for_each_init(
                        || p.scratch(),
                        |s, (dst, src)| p.restore_block(src, w, self.margin, dst, s, exact),
                    );
            }
        }
        Ok(out)
    }
}

struct PeriodicLsq {
    period: usize,
    fwd: Arc<dyn rustfft::Fft<f64>>,
    inv: Arc<dyn rustfft::Fft<f64>>,
    /// `1/(P α̂(vξ_k))`, k = 0..P (the whole Hermitian spectrum; 1/P normalises the inverse).
    gains: Vec<Complex64>,
    /// The border `z = F o`: `gap × width`, column-major, in `f32` and `f64`.
    fill: nalgebra::DMatrix<f32>,
    fill64: nalgebra::DMatrix<f64>,
}

impl std::fmt::Debug for PeriodicLsq {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PeriodicLsq")
            .field("period", &self.period)
            .field("gap", &self.fill.nrows())
            .finish()
    }
}

/// Per-thread buffers of [`PeriodicLsq::restore_block`].
struct RowScratch {
    buf: Vec<Complex64>,
    work: Vec<Complex64>,
}

impl PeriodicLsq {
    fn new(code: &Code, velocity: f64, width: usize) -> Result<Self> {
        use nalgebra::DMatrix;
        let too_big = || {
            FlutterError::param(
                "velocity",
                format!(
                    "the least-squares border of a {}-pixel blur on rows of {width} pixels \
                     exceeds {MAX_LSQ_FILL} unknowns x pixels; use a smaller velocity or a \
                     shorter code",
                    min_margin(code, velocity)
                ),
            )
        };
        let gap0 = min_margin(code, velocity)
            .checked_add(LSQ_GUARD)
            .and_then(|m| m.checked_mul(2))
            .ok_or_else(too_big)?;
        // An odd period has no Nyquist bin, where `blur_transfer` must replace α̂(vπ) by its
        // modulus (a real signal's Nyquist coefficient only takes a real gain): every bin of
        // the P grid then samples the band-limited transfer itself. (With an even P the
        // replaced bin leaves an alternating error over the whole row.)
        let period = odd_smooth_len(width.checked_add(gap0).ok_or_else(too_big)?);
        let gap = period - width;
        if gap.checked_mul(width).is_none_or(|n| n > MAX_LSQ_FILL) {
            return Err(too_big());
        }
        let fft = Fft1d::new(period)?;
        let h = blur_transfer(code, velocity, period);
        if let Some(z) = h.iter().find(|z| z.norm().is_nan() || z.norm() <= 0.0) {
            return Err(FlutterError::NotInvertible {
                min_abs_ft: z.norm(),
                reason: "the blur kernel vanishes on the least-squares grid".into(),
            });
        }
        let half: Vec<Complex64> = h.iter().map(|&z| 1.0 / z).collect();
        let mut s = fft.scratch();
        // c⁻¹: the inverse filter's impulse response, (C⁻¹y)_p = Σ_q c⁻¹[p − q] y_q.
        s.spectrum.copy_from_slice(&half);
        fft.inverse(&mut s);
        let c_inv = s.real.clone();
        // t: the circulant C⁻ᵀ D_cycᵀ D_cyc C⁻¹, symbol |1/α̂|²·|1 − e^{−iξ}|².
        for (k, (z, g)) in s.spectrum.iter_mut().zip(&half).enumerate() {
            let xi = fft.frequency(k);
            *z = Complex64::new(g.norm_sqr() * (2.0 - 2.0 * xi.cos()), 0.0);
        }
        fft.inverse(&mut s);
        let t = s.real.clone();
        // Cutting the circle between c − 1 and c, in the middle of the border, removes the
        // difference u_c − u_{c−1} = fᵀy, f_q = c⁻¹[c − q] − c⁻¹[c − 1 − q].
        let cut = width + gap / 2;
        let at = |v: &[f64], d: isize| v[d.rem_euclid(period as isize) as usize];
        let f: Vec<f64> = (0..period as isize)
            .map(|q| at(&c_inv, cut as isize - q) - at(&c_inv, cut as isize - 1 - q))
            .collect();
        let tmat = |p: usize, q: usize| at(&t, p as isize - q as isize) - f[p] * f[q];
        let tzz = DMatrix::from_fn(gap, gap, |a, b| tmat(width + a, width + b));
        let tzo = DMatrix::from_fn(gap, width, |a, i| tmat(width + a, i));
        let factor = tzz.cholesky().ok_or_else(|| FlutterError::NotInvertible {
            min_abs_ft: 0.0,
            reason: "the least-squares border system is singular; use the mirror boundary".into(),
        })?;
        // F = −T_zz⁻¹ T_zo through the explicit g × g inverse and one matrix product, faster
        // than g-by-g column solves for many right-hand sides; T_zz is conditioned well
        // enough that f64 loses nothing the f32 fill would keep.
        let fill64 = -(factor.inverse() * tzo);
        let fill = fill64.map(|v| v as f32);
        // The full Hermitian spectrum of the gains, for complex transforms of two rows at
        // once (the real and the imaginary part of one signal).
        let scale = 1.0 / period as f64;
        let gains = (0..period)
            .map(|k| {
                if k < half.len() {
                    half[k] * scale
                } else {
                    half[period - k].conj() * scale
                }
            })
            .collect();
        let mut planner = rustfft::FftPlanner::new();
        Ok(PeriodicLsq {
            period,
            fwd: planner.plan_fft_forward(period),
            inv: planner.plan_fft_inverse(period),
            gains,
            fill,
            fill64,
        })
    }

    fn scratch(&self) -> RowScratch {
        let n = self
            .fwd
            .get_inplace_scratch_len()
            .max(self.inv.get_inplace_scratch_len());
        RowScratch {
            buf: vec![Complex64::new(0.0, 0.0); self.period],
            work: vec![Complex64::new(0.0, 0.0); n],
        }
    }

    /// Restores a block of rows: the border of every row by one matrix product, then one
    /// complex FFT pair per two rows (the filter is real, so the real and imaginary parts of
    /// `C⁻¹(y_a + i y_b)` are `C⁻¹y_a` and `C⁻¹y_b`).
    fn restore_block(
        &self,
        src: &[f32],
        width: usize,
        margin: usize,
        dst: &mut [f32],
        s: &mut RowScratch,
        exact: bool,
    ) {
        let rows = src.len() / width;
        let gap = self.fill.nrows();
        // Column r of `z` is the border of row r.
        let z: nalgebra::DMatrix<f64> = if exact {
            let o = nalgebra::DMatrix::from_fn(width, rows, |i, r| f64::from(src[r * width + i]));
            &self.fill64 * o
        } else {
            let o = nalgebra::DMatrixView::from_slice(src, width, rows);
            (&self.fill * o).map(f64::from)
        };
        let inner = width - 2 * margin;
        for r in (0..rows).step_by(2) {
            let second = r + 1 < rows;
            let row_a = &src[r * width..(r + 1) * width];
            for (i, d) in s.buf[..width].iter_mut().enumerate() {
                let b = if second {
                    src[(r + 1) * width + i]
                } else {
                    0.0
                };
                *d = Complex64::new(f64::from(row_a[i]), f64::from(b));
            }
            for (a, d) in s.buf[width..width + gap].iter_mut().enumerate() {
                let b = if second { z[(a, r + 1)] } else { 0.0 };
                *d = Complex64::new(z[(a, r)], b);
            }
            self.fwd.process_with_scratch(&mut s.buf, &mut s.work);
            for (y, g) in s.buf.iter_mut().zip(&self.gains) {
                *y *= g;
            }
            self.inv.process_with_scratch(&mut s.buf, &mut s.work);
            let rest = &s.buf[margin..margin + inner];
            for (d, y) in dst[r * inner..(r + 1) * inner].iter_mut().zip(rest) {
                *d = y.re as f32;
            }
            if second {
                for (d, y) in dst[(r + 1) * inner..(r + 2) * inner].iter_mut().zip(rest) {
                    *d = y.im as f32;
                }
            }
        }
    }
}

/// Least-squares deconvolution that uses *every* observed pixel of the rows (`width` wide) and
/// returns the restoration of the window `margin..width − margin` ([`LsqPlan`]).
///
/// In a real camera (and in the simulator, whose scene continues beyond the frame) the pixels
/// next to the frame's edges are valid observations; only a periodic simulation corrupts them.
/// Using them moves the unseen border — whose guess is what the bias is made of — `margin`
/// pixels further from the window.
///
/// ```
/// use photonlab_flutter::deconvolve::{deconvolve_rows_lsq_full, Filter, LsqPlan};
/// use photonlab_flutter::Code;
/// let code = Code::new(vec![1.0, 0.0, 1.0, 1.0], 1.0)?;
/// let obs: Vec<f32> = (0..2 * 32).map(|i| 20.0 + (i % 5) as f32).collect();
/// let out = deconvolve_rows_lsq_full(&obs, 32, 4, &code, 1.0, Filter::Inverse)?;
/// // The same as the plan it builds.
/// assert_eq!(out, LsqPlan::new(&code, 1.0, 32, 4, Filter::Inverse)?.restore(&obs)?);
/// assert_eq!(out.len(), 2 * 24);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn deconvolve_rows_lsq_full(
    obs: &[f32],
    width: usize,
    margin: usize,
    code: &Code,
    velocity: f64,
    filter: Filter,
) -> Result<Vec<f32>> {
    check_lsq_window(obs, width, margin)?;
    LsqPlan::new(code, velocity, width, margin, filter)?.restore(obs)
}

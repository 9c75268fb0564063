//! The dense least-squares solver of a row window (III.15 on the valid window): the Wiener
//! filter's restoration in the least-squares plan, and the reference its periodic solver is
//! checked against.

use super::filters::{
    blur_transfer, check_invertible, check_kernel_gain, check_lsq_window, min_margin, Filter,
};
use crate::code::Code;
use crate::error::{FlutterError, Result};
use photonlab_core::fft::Fft1d;
use rayon::prelude::*;

/// Guard pixels added to the blur support ⌈L|v|Δt⌉ on each side of the observed rows: the
/// unseen border also holds the band-limited kernel's tails.
pub(super) const LSQ_GUARD: usize = 16;

/// Least-squares restoration of one row window.
///
/// Unknowns: the row on a domain made of the window, the pixels on both sides that enter it
/// through the (centred) kernel, and guard pixels for the band-limited kernel's tails. The
/// valid window only determines the domain up to the null space of `M·H` (about two blur
/// lengths of invisible combinations), so the solution minimises
/// `‖M(h ∗ x) − o‖² + μ‖Dx‖²` with `D` the first difference and a small `μ`: among the
/// solutions that explain the data, the one without spurious oscillations outside it. The
/// normal matrix is the same for every row, so it is built and Cholesky-factored once and
/// each row costs two triangular solves.
#[derive(Debug)]
pub(super) struct LsqSolver {
    /// Cholesky factor of `AᵀA + μDᵀD (+ τI for Wiener)`.
    factor: nalgebra::linalg::Cholesky<f64, nalgebra::Dyn>,
    /// The dense `width × n` operator `A = M H` (row-major rows of A).
    a: nalgebra::DMatrix<f64>,
    offset: usize,
}

impl LsqSolver {
    pub(super) fn new(code: &Code, velocity: f64, width: usize, filter: Filter) -> Result<Self> {
        use nalgebra::DMatrix;
        let support = min_margin(code, velocity);
        let guard = LSQ_GUARD;
        let offset = support + guard;
        let n = width + 2 * offset;
        // The kernel's impulse response on a long grid: the infinite-domain band-limited
        // kernel, whose 1/x tails a short periodic grid would alias.
        let long = (4 * n).max(8192);
        let fft = Fft1d::new(long)?;
        let mut s = fft.scratch();
        s.spectrum
            .copy_from_slice(&blur_transfer(code, velocity, long));
        fft.inverse(&mut s);
        let kernel = s.real.clone();
        // A[i][j] = h[offset + i − j]: observation i of the window from unknown j.
        let a = DMatrix::from_fn(width, n, |i, j| kernel[(offset + i + long - j) % long]);
        let scale = code.l1_norm();
        let mut normal = a.transpose() * &a;
        // First-difference prior: ‖Dx‖² = Σ (x_{j+1} − x_j)².
        let mu = 1e-6 * scale * scale;
        for j in 0..n - 1 {
            normal[(j, j)] += mu;
            normal[(j + 1, j + 1)] += mu;
            normal[(j, j + 1)] -= mu;
            normal[(j + 1, j)] -= mu;
        }
        if let Filter::Wiener(k) = filter {
            for j in 0..n {
                normal[(j, j)] += k * scale * scale;
            }
        }
        let factor = normal
            .cholesky()
            .ok_or_else(|| FlutterError::NotInvertible {
                min_abs_ft: 0.0,
                reason: "the least-squares normal matrix is singular; use `boundary` mirror".into(),
            })?;
        Ok(LsqSolver { factor, a, offset })
    }

    /// Solves one row; writes the unknowns `skip..skip + dst.len()` of the observed span.
    pub(super) fn solve(&self, obs: &[f32], skip: usize, dst: &mut [f32]) {
        let o = nalgebra::DVector::from_iterator(obs.len(), obs.iter().map(|&v| f64::from(v)));
        let x = self.factor.solve(&(self.a.tr_mul(&o)));
        for (i, d) in dst.iter_mut().enumerate() {
            *d = x[self.offset + skip + i] as f32;
        }
    }
}

/// The dense least-squares solver the periodic plan (`LsqPlan`) replaced, kept as a
/// reference: the same rows and window as `deconvolve_rows_lsq_full`, restored by
/// `min ‖M(h ∗ x) − o‖² + μ‖Dx‖²` (`μ = 10⁻⁶‖α‖₁²`) on a line of `width + 2(⌈L|v|Δt⌉ + 16)`
/// unknowns, the kernel truncated to the line, by a dense Cholesky factorisation of the
/// normal matrix in `f64` and two triangular solves per row.
///
/// ```
/// use photonlab_flutter::deconvolve::{
///     deconvolve_rows_lsq_full, deconvolve_rows_lsq_reference, Filter,
/// };
/// use photonlab_flutter::Code;
/// // A flat landscape of level 10, observed as 10 ∫α, restored flat by both solvers.
/// let code = Code::new(vec![1.0, 0.0, 1.0, 1.0], 1.0)?;
/// let obs = vec![(10.0 * code.integral()) as f32; 32];
/// let dense = deconvolve_rows_lsq_reference(&obs, 32, 4, &code, 1.0, Filter::Inverse)?;
/// let fast = deconvolve_rows_lsq_full(&obs, 32, 4, &code, 1.0, Filter::Inverse)?;
/// assert_eq!(dense.len(), 24);
/// assert!(dense.iter().zip(&fast).all(|(d, f)| (d - 10.0).abs() < 1e-2 && (d - f).abs() < 1e-2));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn deconvolve_rows_lsq_reference(
    obs: &[f32],
    width: usize,
    margin: usize,
    code: &Code,
    velocity: f64,
    filter: Filter,
) -> Result<Vec<f32>> {
    check_lsq_window(obs, width, margin)?;
    if filter == Filter::Inverse {
        check_invertible(code, velocity)?;
    }
    check_kernel_gain(code)?;
    let inner = width - 2 * margin;
    let solver = LsqSolver::new(code, velocity, width, filter)?;
    let mut out = vec![0.0f32; obs.len() / width * inner];
    out.par_chunks_mut(inner)
        .zip(obs.par_chunks(width))
        .for_each(|(dst, src)| solver.solve(src, margin, dst));
    Ok(out)
}

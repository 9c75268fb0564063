//! Deconvolution of flutter-shutter observations along image rows: the inverse filter
//! `1_[-π,π](ξ) / α̂(vξ)` (III.15), an optional Wiener filter, and two boundary treatments.
//!
//! The FFT periodises, so the part of the acquisition that wrapped around is cropped first
//! (a margin of at least ⌈L|v|Δt⌉ pixels on each side of the blur direction). Then either
//! - [`Boundary::Mirror`] (the thesis' method): the cropped rows are extended by half-sample
//!   mirror symmetry to twice their length, deconvolved, and cropped back; or
//! - [`Boundary::Lsq`]: the rows are restored as the least-squares solution of
//!   `min_x ‖M(h ∗ x) − o‖²` on a domain that also holds the pixels the window sees through
//!   the kernel, by conjugate gradients on FFT operators preconditioned by the periodic
//!   inverse filter. No artificial symmetry is imposed, so the deterministic boundary error
//!   that mirror extension spreads through the image disappears.

use crate::code::Code;
use crate::error::{FlutterError, Result};
use crate::spectrum::{alpha_hat, invertibility};
use num_complex::Complex64;
use photonlab_core::fft::Fft1d;
use rayon::prelude::*;

/// How the cropped observation is extended before deconvolution.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Boundary {
    /// Half-sample mirror extension (thesis VIII §1).
    Mirror,
    /// Least-squares deconvolution of the valid window (conjugate gradients).
    Lsq,
}

/// The restoration filter.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Filter {
    /// `1 / α̂(vξ)` on the whole band (III.15).
    Inverse,
    /// `conj(α̂) / (|α̂|² + K·‖α‖₁²)`: regularised for nearly singular codes. `K` is relative
    /// to the transform's scale `‖α‖₁² = |α̂(0)|²` of a non-negative code.
    Wiener(f64),
}

/// The phase that registers an observation at the middle of the exposure: `e^{iξ s}`, a
/// translation by `s ≈ v t_c` pixels, `t_c` the middle of the open slots.
///
/// The code function lives on `[0, LΔt)`, so the raw kernel `(1/v)α(·/v)` is causal and
/// shifts the image. Registering the observation at the middle of the slots that are open
/// (`t_c = (k_first + k_last + 1)Δt/2`, so trailing zeros do not count) centres the kernel;
/// for a symmetric code it is then even, which the mirror extension respects. The shift is
/// rounded so that `s − vΔt/2` is an integer: when the slot blur vΔt is an integer, every
/// slot's box then starts on a pixel boundary and the transfer function is continuous at ±π,
/// so the sampled kernel's tails decay like 1/d² instead of 1/d.
pub fn centring(code: &Code, velocity: f64, xi: f64) -> Complex64 {
    let c = code.coeffs();
    let first = c.iter().position(|&a| a != 0.0).unwrap_or(0);
    let last = c.iter().rposition(|&a| a != 0.0).unwrap_or(0);
    let t_c = (first + last + 1) as f64 * code.dt() / 2.0;
    let half_slot = velocity * code.dt() / 2.0;
    let shift = half_slot + (velocity * t_c - half_slot).round();
    Complex64::from_polar(1.0, xi * shift)
}

/// The blur's transfer function at frequency `ξ` (radians per pixel): `α̂(vξ)` (III.18)
/// times the mid-exposure [`centring`].
pub fn centred_transfer(code: &Code, velocity: f64, xi: f64) -> Complex64 {
    alpha_hat(code, velocity * xi) * centring(code, velocity, xi)
}

/// The transfer function of the blur on an `n`-point grid: `H[k]` = [`centred_transfer`] at
/// `ξ_k = 2πk/n`, k = 0..=n/2. At the Nyquist bin of an even grid a real signal can only carry
/// a real gain: the modulus `|α̂(vπ)|` is used, in the forward model and in the inverse alike.
pub fn blur_transfer(code: &Code, velocity: f64, n: usize) -> Vec<Complex64> {
    let bins = n / 2 + 1;
    (0..bins)
        .map(|k| {
            let xi = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            let h = centred_transfer(code, velocity, xi);
            if n.is_multiple_of(2) && k == bins - 1 {
                Complex64::new(h.norm(), 0.0)
            } else {
                h
            }
        })
        .collect()
}

/// The smallest margin that removes the wrap-around of a periodic blur: ⌈L|v|Δt⌉ pixels.
pub fn min_margin(code: &Code, velocity: f64) -> usize {
    (code.len() as f64 * (velocity * code.dt()).abs()).ceil() as usize
}

/// Refuses a code/velocity pair the theory cannot deconvolve (III.15 needs α̂(vξ) ≠ 0 on
/// the band; |v|Δt ≥ 2 puts a sinc zero inside it).
pub fn check_invertible(code: &Code, velocity: f64) -> Result<()> {
    let inv = invertibility(code, velocity)?;
    if inv.invertible {
        Ok(())
    } else {
        Err(FlutterError::NotInvertible {
            min_abs_ft: inv.min_abs_ft,
            reason: format!(
                "the blur kernel vanishes at xi = {:.4} (threshold {:.1e}); change the velocity, \
                 the time step, or the code (see `photonlab snr`)",
                inv.argmin_xi, inv.threshold
            ),
        })
    }
}

fn restoration_gains(h: &[Complex64], filter: Filter, scale: f64) -> Vec<Complex64> {
    h.iter()
        .map(|&z| match filter {
            Filter::Inverse => 1.0 / z,
            Filter::Wiener(k) => z.conj() / (z.norm_sqr() + k * scale * scale),
        })
        .collect()
}

/// Deconvolves every row of a `width`-wide plane of cropped observations (the valid window
/// only) and returns the restored rows, same size.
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
    if filter == Filter::Inverse {
        check_invertible(code, velocity)?;
    }
    let scale = code.l1_norm();
    match boundary {
        Boundary::Mirror => {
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
            Ok(out)
        }
        Boundary::Lsq => {
            let solver = LsqSolver::new(code, velocity, width, filter)?;
            let mut out = vec![0.0f32; obs.len()];
            out.par_chunks_mut(width)
                .zip(obs.par_chunks(width))
                .for_each(|(dst, src)| solver.solve(src, 0, dst));
            Ok(out)
        }
    }
}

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
struct LsqSolver {
    /// Cholesky factor of `AᵀA + μDᵀD (+ τI for Wiener)`.
    factor: nalgebra::linalg::Cholesky<f64, nalgebra::Dyn>,
    /// The dense `width × n` operator `A = M H` (row-major rows of A).
    a: nalgebra::DMatrix<f64>,
    offset: usize,
}

impl LsqSolver {
    fn new(code: &Code, velocity: f64, width: usize, filter: Filter) -> Result<Self> {
        use nalgebra::DMatrix;
        let support = min_margin(code, velocity);
        let guard = 16;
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
                reason: "the least-squares normal matrix is singular; use --boundary mirror".into(),
            })?;
        Ok(LsqSolver { factor, a, offset })
    }

    /// Solves one row; writes the unknowns `skip..skip + dst.len()` of the observed span.
    fn solve(&self, obs: &[f32], skip: usize, dst: &mut [f32]) {
        let o = nalgebra::DVector::from_iterator(obs.len(), obs.iter().map(|&v| f64::from(v)));
        let x = self.factor.solve(&(self.a.tr_mul(&o)));
        for (i, d) in dst.iter_mut().enumerate() {
            *d = x[self.offset + skip + i] as f32;
        }
    }
}

/// Least-squares deconvolution that uses *every* observed pixel of the rows (`width` wide) and
/// returns the restoration of the window `margin..width − margin`.
///
/// In a real camera (and in the simulator, whose scene continues beyond the frame) the pixels
/// next to the frame's edges are valid observations; only a periodic simulation corrupts them.
/// Using them moves the unseen border — whose guess is what the bias is made of — `margin`
/// pixels further from the window.
pub fn deconvolve_rows_lsq_full(
    obs: &[f32],
    width: usize,
    margin: usize,
    code: &Code,
    velocity: f64,
    filter: Filter,
) -> Result<Vec<f32>> {
    if width < 2 * margin + 2 || !obs.len().is_multiple_of(width) {
        return Err(FlutterError::param(
            "observation",
            format!(
                "{} samples in rows of {width} cannot keep a window inside a {margin}-pixel margin",
                obs.len()
            ),
        ));
    }
    if filter == Filter::Inverse {
        check_invertible(code, velocity)?;
    }
    let inner = width - 2 * margin;
    let solver = LsqSolver::new(code, velocity, width, filter)?;
    let mut out = vec![0.0f32; obs.len() / width * inner];
    out.par_chunks_mut(inner)
        .zip(obs.par_chunks(width))
        .for_each(|(dst, src)| solver.solve(src, margin, dst));
    Ok(out)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::code::BuiltinCode;

    use nalgebra::{DMatrix, DVector};
    use std::f64::consts::PI;

    /// The blur's transfer function at `ξ = 2πk/n`, written from its definition and not
    /// through [`blur_transfer`]: α̂(vξ) (III.18) times the translation to the middle of the
    /// open slots, rounded so that the slots start on pixel boundaries; the modulus at the
    /// Nyquist bin of an even grid.
    fn transfer_by_definition(code: &Code, v: f64, n: usize, k: usize) -> Complex64 {
        let xi = 2.0 * PI * k as f64 / n as f64;
        let c = code.coeffs();
        let first = c.iter().position(|&a| a != 0.0).unwrap() as f64;
        let last = c.iter().rposition(|&a| a != 0.0).unwrap() as f64;
        let half_slot = v * code.dt() / 2.0;
        let shift = half_slot + (v * (first + last + 1.0) * code.dt() / 2.0 - half_slot).round();
        let h = alpha_hat(code, v * xi) * Complex64::from_polar(1.0, xi * shift);
        if 2 * k == n {
            Complex64::new(h.norm(), 0.0)
        } else {
            h
        }
    }

    /// The n x n circulant matrix of the blur, its first column the inverse DFT of the
    /// transfer function summed directly (O(n²), no FFT).
    fn circulant(code: &Code, v: f64, n: usize) -> DMatrix<f64> {
        let full: Vec<Complex64> = (0..n)
            .map(|k| {
                if 2 * k <= n {
                    transfer_by_definition(code, v, n, k)
                } else {
                    transfer_by_definition(code, v, n, n - k).conj()
                }
            })
            .collect();
        let col: Vec<f64> = (0..n)
            .map(|j| {
                let s: Complex64 = (0..n)
                    .map(|k| {
                        full[k]
                            * Complex64::from_polar(1.0, 2.0 * PI * ((j * k) % n) as f64 / n as f64)
                    })
                    .sum();
                s.re / n as f64
            })
            .collect();
        DMatrix::from_fn(n, n, |i, m| col[(i + n - m) % n])
    }

    /// What the mirror-boundary deconvolution of one observed row must be: the solution of
    /// `C x = o_ext` (inverse filter) or of `(CᵀC + K‖α‖₁² I) x = Cᵀ o_ext` (Wiener) for the
    /// half-sample mirror extension `o_ext` of the row, by LU, restricted to the row.
    fn reference_row(c: &DMatrix<f64>, row: &[f32], filter: Filter, scale: f64) -> Vec<f64> {
        let (w, n) = (row.len(), c.nrows());
        let o = DVector::from_fn(n, |j, _| {
            f64::from(if j < w { row[j] } else { row[n - 1 - j] })
        });
        let x = match filter {
            Filter::Inverse => c.clone().lu().solve(&o).unwrap(),
            Filter::Wiener(k) => {
                let a = c.transpose() * c + DMatrix::identity(n, n) * (k * scale * scale);
                a.lu().solve(&(c.transpose() * o)).unwrap()
            }
        };
        x.as_slice()[..w].to_vec()
    }

    #[test]
    fn mirror_deconvolution_is_the_circulant_solve_of_the_mirrored_rows() {
        // An independent reference for the production path (FFT, gains, extension, crop):
        // a dense linear solve with a matrix built by a direct DFT of the definition.
        let w = 90;
        let rows: Vec<f32> = (0..3 * w)
            .map(|i| {
                (100.0 + 60.0 * ((i * 7919) % 97) as f64 / 97.0 + (i as f64 * 0.3).sin() * 20.0)
                    as f32
            })
            .collect();
        for (name, v) in [
            ("agrawal", 1.0),
            ("random", 0.7),
            ("mip", 1.3),
            ("snapshot", 1.5),
        ] {
            let code = BuiltinCode::from_name(name).unwrap().code(1.0).unwrap();
            let c = circulant(&code, v, 2 * w);
            for filter in [Filter::Inverse, Filter::Wiener(1e-3), Filter::Wiener(0.3)] {
                let got = deconvolve_rows(&rows, w, &code, v, filter, Boundary::Mirror).unwrap();
                for (y, row) in rows.chunks(w).enumerate() {
                    let want = reference_row(&c, row, filter, code.l1_norm());
                    let top = want.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
                    for (j, (&g, &x)) in got[y * w..(y + 1) * w].iter().zip(&want).enumerate() {
                        assert!(
                            (f64::from(g) - x).abs() < 2e-6 * top,
                            "{name} v={v} {filter:?} row {y} pixel {j}: {g} vs {x}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn wiener_filter_acts_on_each_frequency_by_its_closed_form() {
        // A cosine at bin m of the 2w grid, sampled at half-integers, is its own half-sample
        // mirror extension. The filter G = conj(H)/(|H|² + K‖α‖₁²) returns
        // |G_m| cos(θ + arg G_m): relative to the inverse filter's 1/H_m, each frequency is
        // attenuated by |H_m|²/(|H_m|² + K‖α‖₁²), with the same phase.
        let w = 128;
        let n = 2 * w;
        for (name, v) in [("agrawal", 1.0), ("random", 0.7)] {
            let code = BuiltinCode::from_name(name).unwrap().code(1.0).unwrap();
            let scale = code.l1_norm();
            for m in [1usize, 7, 31, 64, 100, 127] {
                let theta = |j: usize| 2.0 * PI * m as f64 * (j as f64 + 0.5) / n as f64;
                let row: Vec<f32> = (0..w).map(|j| theta(j).cos() as f32).collect();
                let h = transfer_by_definition(&code, v, n, m);
                let run =
                    |f: Filter| deconvolve_rows(&row, w, &code, v, f, Boundary::Mirror).unwrap();
                let check = |f: Filter, g: Complex64, tol: f64| {
                    let got = run(f);
                    for (j, &x) in got.iter().enumerate() {
                        let want = g.norm() * (theta(j) + g.arg()).cos();
                        assert!(
                            (f64::from(x) - want).abs() < tol,
                            "{name} m={m} {f:?} pixel {j}: {x} vs {want}"
                        );
                    }
                    got
                };
                let inv = 1.0 / h;
                let tol = 1e-5 * inv.norm().max(1.0);
                let inverse = check(Filter::Inverse, inv, tol);
                for k in [1e-4, 1e-2, 1.0] {
                    let lambda = k * scale * scale;
                    let g = h.conj() / (h.norm_sqr() + lambda);
                    // The attenuation of this frequency, relative to the inverse filter.
                    let att = h.norm_sqr() / (h.norm_sqr() + lambda);
                    assert!((g.norm() / inv.norm() - att).abs() < 1e-12);
                    assert!(att < 1.0);
                    check(Filter::Wiener(k), g, tol);
                }
                // K = 0 is the inverse filter.
                let zero = run(Filter::Wiener(0.0));
                for (a, b) in zero.iter().zip(&inverse) {
                    assert!(
                        (a - b).abs() < 1e-5 * inv.norm() as f32,
                        "{name} m={m}: {a} vs {b}"
                    );
                }
                // A large K shrinks the output toward zero, as |H|/(K‖α‖₁²).
                let big = run(Filter::Wiener(1e6));
                let peak = big.iter().fold(0.0f32, |p, x| p.max(x.abs()));
                let bound = h.norm() / (1e6 * scale * scale);
                assert!(
                    f64::from(peak) <= bound * 1.0001 + 1e-12,
                    "{name} m={m}: {peak} vs {bound}"
                );
            }
        }
    }

    #[test]
    fn accumulation_is_refused() {
        let code = BuiltinCode::Accumulation.code(1.0).unwrap();
        let obs = vec![0.0f32; 200];
        let e = deconvolve_rows(&obs, 100, &code, 1.0, Filter::Inverse, Boundary::Mirror);
        assert!(matches!(e, Err(FlutterError::NotInvertible { .. })));
        // Wiener regularisation accepts it: a frequency where the kernel vanishes (bin 4j of
        // a 208-point grid is ξ = 2πj/52, a zero of Σ e^{-ikξ}) comes out as zero, any other
        // as the closed form conj(H)/(|H|² + K‖α‖₁²).
        let (w, n) = (104, 208);
        let k = 1e-3;
        let lambda = k * code.l1_norm().powi(2);
        for m in [4usize, 8, 6, 13] {
            let theta = |j: usize| 2.0 * PI * m as f64 * (j as f64 + 0.5) / n as f64;
            let row: Vec<f32> = (0..w).map(|j| (50.0 * theta(j).cos()) as f32).collect();
            let got =
                deconvolve_rows(&row, w, &code, 1.0, Filter::Wiener(k), Boundary::Mirror).unwrap();
            let h = transfer_by_definition(&code, 1.0, n, m);
            let g = h.conj() / (h.norm_sqr() + lambda);
            if m % 4 == 0 {
                assert!(h.norm() < 1e-12 * code.l1_norm(), "m = {m}: {h}");
            }
            for (j, &x) in got.iter().enumerate() {
                let want = 50.0 * g.norm() * (theta(j) + g.arg()).cos();
                assert!(
                    (f64::from(x) - want).abs() < 1e-4,
                    "m = {m} pixel {j}: {x} vs {want}"
                );
            }
        }
    }
}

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
use photonlab_core::fft::{Fft1d, FftScratch};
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

/// The transfer function of the blur on an `n`-point grid: `H[k] = α̂(v ξ_k)`, `ξ_k = 2πk/n`,
/// k = 0..=n/2. At the Nyquist bin of an even grid a real signal can only carry a real gain:
/// the modulus `|α̂(vπ)|` is used, in the forward model and in the inverse alike.
pub fn blur_transfer(code: &Code, velocity: f64, n: usize) -> Vec<Complex64> {
    let bins = n / 2 + 1;
    (0..bins)
        .map(|k| {
            let xi = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            let h = alpha_hat(code, velocity * xi);
            if n % 2 == 0 && k == bins - 1 {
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
    if width < 2 || obs.len() % width != 0 {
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
                .for_each_init(
                    || solver.workspace(),
                    |ws, (dst, src)| solver.solve(src, dst, ws),
                );
            Ok(out)
        }
    }
}

/// Least-squares restoration of one row window by preconditioned conjugate gradients.
struct LsqSolver {
    fft: Fft1d,
    /// Blur transfer on the domain grid.
    h: Vec<Complex64>,
    /// Circulant preconditioner: 1 / (|H|² + ε).
    precond: Vec<f64>,
    /// Window of the observation inside the domain.
    offset: usize,
    width: usize,
    /// Tikhonov weight (Wiener's K), 0 for the plain inverse problem.
    tikhonov: f64,
    iterations: usize,
}

struct LsqWorkspace {
    s: FftScratch,
    x: Vec<f64>,
    r: Vec<f64>,
    z: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
    t: Vec<f64>,
}

impl LsqSolver {
    fn new(code: &Code, velocity: f64, width: usize, filter: Filter) -> Result<Self> {
        // Domain: the window, the ⌈L|v|Δt⌉ pixels before it that enter it through the causal
        // kernel, and guard pixels on both sides for the band-limited kernel's tails.
        let support = min_margin(code, velocity);
        let guard = 16;
        let offset = support + guard;
        let n = nice_length(width + offset + guard + support);
        let fft = Fft1d::new(n)?;
        let h = blur_transfer(code, velocity, n);
        let scale = code.l1_norm();
        let tikhonov = match filter {
            Filter::Inverse => 0.0,
            Filter::Wiener(k) => k * scale * scale,
        };
        let eps = 1e-6 * scale * scale + tikhonov;
        let precond = h.iter().map(|z| 1.0 / (z.norm_sqr() + eps)).collect();
        Ok(LsqSolver {
            fft,
            h,
            precond,
            offset: if velocity > 0.0 { offset } else { guard },
            width,
            tikhonov,
            iterations: 60,
        })
    }

    fn workspace(&self) -> LsqWorkspace {
        let n = self.fft.len();
        LsqWorkspace {
            s: self.fft.scratch(),
            x: vec![0.0; n],
            r: vec![0.0; n],
            z: vec![0.0; n],
            p: vec![0.0; n],
            q: vec![0.0; n],
            t: vec![0.0; n],
        }
    }

    /// `out ← IFFT(g · FFT(inp))`.
    fn apply(
        &self,
        s: &mut FftScratch,
        inp: &[f64],
        out: &mut [f64],
        g: impl Fn(usize, Complex64) -> Complex64,
    ) {
        s.real.copy_from_slice(inp);
        self.fft.forward(s);
        for (k, z) in s.spectrum.iter_mut().enumerate() {
            *z = g(k, *z);
        }
        self.fft.inverse(s);
        out.copy_from_slice(&s.real);
    }

    /// The normal operator `(AᵀA + τ) x` with `A = M·H` (M: restriction to the window);
    /// `t` is work space.
    fn normal(&self, s: &mut FftScratch, x: &[f64], t: &mut [f64], out: &mut [f64]) {
        self.apply(s, x, t, |k, z| z * self.h[k]);
        let (a, b) = (self.offset, self.offset + self.width);
        t[..a].iter_mut().for_each(|v| *v = 0.0);
        t[b..].iter_mut().for_each(|v| *v = 0.0);
        self.apply(s, t, out, |k, z| z * self.h[k].conj());
        if self.tikhonov > 0.0 {
            for (o, &xi) in out.iter_mut().zip(x) {
                *o += self.tikhonov * xi;
            }
        }
    }

    fn precondition(&self, s: &mut FftScratch, r: &[f64], z: &mut [f64]) {
        self.apply(s, r, z, |k, v| v * self.precond[k]);
    }

    fn solve(&self, obs: &[f32], dst: &mut [f32], ws: &mut LsqWorkspace) {
        let LsqWorkspace {
            s,
            x,
            r,
            z,
            p,
            q,
            t,
        } = ws;
        let (a, b) = (self.offset, self.offset + self.width);
        // Right-hand side Aᵀo, kept in r for now.
        t.iter_mut().for_each(|v| *v = 0.0);
        for (i, &v) in obs.iter().enumerate() {
            t[a + i] = f64::from(v);
        }
        self.apply(s, t, r, |k, v| v * self.h[k].conj());
        let norm_rhs = r.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-300);
        // x0: the periodic (circulant) solution; r ← Aᵀo − (AᵀA + τ) x0.
        self.precondition(s, r, x);
        self.normal(s, x, t, q);
        r.iter_mut().zip(q.iter()).for_each(|(ri, qi)| *ri -= qi);
        self.precondition(s, r, z);
        p.copy_from_slice(z);
        let mut rz: f64 = r.iter().zip(z.iter()).map(|(a, b)| a * b).sum();
        for _ in 0..self.iterations {
            let rnorm = r.iter().map(|v| v * v).sum::<f64>().sqrt();
            if rnorm <= 1e-10 * norm_rhs {
                break;
            }
            self.normal(s, p, t, q);
            let pq: f64 = p.iter().zip(q.iter()).map(|(a, b)| a * b).sum();
            if !(pq.is_finite() && pq > 0.0) {
                break;
            }
            let alpha = rz / pq;
            for i in 0..x.len() {
                x[i] += alpha * p[i];
                r[i] -= alpha * q[i];
            }
            self.precondition(s, r, z);
            let rz_new: f64 = r.iter().zip(z.iter()).map(|(a, b)| a * b).sum();
            let beta = rz_new / rz;
            rz = rz_new;
            for i in 0..p.len() {
                p[i] = z[i] + beta * p[i];
            }
        }
        for (d, &v) in dst.iter_mut().zip(&x[a..b]) {
            *d = v as f32;
        }
    }
}

/// The smallest length ≥ n whose prime factors are 2, 3 and 5 (fast FFT sizes).
pub fn nice_length(n: usize) -> usize {
    let mut m = n.max(1);
    loop {
        let mut k = m;
        for p in [2, 3, 5] {
            while k % p == 0 {
                k /= p;
            }
        }
        if k == 1 {
            return m;
        }
        m += 1;
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::code::BuiltinCode;

    #[test]
    fn nice_lengths() {
        assert_eq!(nice_length(7), 8);
        assert_eq!(nice_length(97), 100);
        assert_eq!(nice_length(1), 1);
    }

    #[test]
    fn accumulation_is_refused() {
        let code = BuiltinCode::Accumulation.code(1.0).unwrap();
        let obs = vec![0.0f32; 200];
        let e = deconvolve_rows(&obs, 100, &code, 1.0, Filter::Inverse, Boundary::Mirror);
        assert!(matches!(e, Err(FlutterError::NotInvertible { .. })));
        // Wiener regularisation accepts it.
        assert!(deconvolve_rows(
            &obs,
            100,
            &code,
            1.0,
            Filter::Wiener(1e-3),
            Boundary::Mirror
        )
        .is_ok());
    }
}

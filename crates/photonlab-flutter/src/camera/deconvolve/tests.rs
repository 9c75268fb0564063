//! Unit tests of the parent module (kept beside it so that the module stays one concern).

use super::*;
use crate::code::catalog::BuiltinCode;
use crate::code::spectrum::alpha_hat;
use num_complex::Complex64;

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
                    full[k] * Complex64::from_polar(1.0, 2.0 * PI * ((j * k) % n) as f64 / n as f64)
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
            (100.0 + 60.0 * ((i * 7919) % 97) as f64 / 97.0 + (i as f64 * 0.3).sin() * 20.0) as f32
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
            let run = |f: Filter| deconvolve_rows(&row, w, &code, v, f, Boundary::Mirror).unwrap();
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

//! Noise-level estimation that texture and stripes do not fool.
//!
//! The estimate is the standard deviation σ of additive white noise, from one image. Two
//! things inflate simple estimators (the median of the finest wavelet coefficients,
//! `median|HH| / 0.6745`): texture, whose fine-scale energy reads as noise, and the line
//! non-uniformity of infrared frames (or its residue after a correction), whose columns or
//! rows differ by offsets. This estimator handles both:
//!
//! 1. **Stripes.** Every `N x N` patch (N = 6 by default) goes through an orthonormal 2-D
//!    DCT-II, and only the coefficients of nonzero vertical *and* nonzero horizontal
//!    frequency are kept (`(N − 1)²` of them). A pattern constant down the columns of a
//!    patch (column offsets, or a column transfer function on a vertically flat patch) lives
//!    in the zero-vertical-frequency coefficients, a row pattern in the zero-horizontal ones:
//!    both are discarded, so the estimate does not depend on the axis. White noise stays
//!    white in the kept coefficients (the transform is orthonormal).
//! 2. **Texture.** Weak-texture patch selection and the smallest eigenvalues of the patch
//!    covariance (Liu, Tanaka & Okutomi, "Single-image noise level estimation for blind
//!    denoising", IEEE TIP 2013): a patch of pure noise has gradient energy
//!    `ξ = ‖∇_h y‖² + ‖∇_v y‖²` distributed as σ² times a known weighted χ², so patches with
//!    `ξ` above that law's 95% quantile at the current σ carry texture and are dropped; σ² is
//!    re-estimated on the kept patches, until it stops moving. The DCT-II diagonalises the
//!    patch's difference operator (its eigenvectors are the DCT basis, with eigenvalues
//!    `4 sin²(πk / 2N)`), so `ξ = Σ (λ_k + λ_l) c_kl²` exactly, computed on the kept
//!    coefficients only, so stripes do not make a flat patch look textured.
//! 3. **Which eigenvalues.** The covariance of the kept coefficients over the selected patches
//!    has eigenvalues σ² (noise) plus the texture that survived selection, concentrated in a
//!    few directions. σ² is the mean of the smallest eigenvalues, the tail being the largest
//!    set whose mean equals its median (Chen, Zhu & Heng, "An efficient statistical method
//!    for image noise level estimation", ICCV 2015): the Marchenko–Pastur spread of noise
//!    eigenvalues around σ² is nearly symmetric, signal eigenvalues are not. The mean of the
//!    noise eigenvalues is unbiased, where the smallest eigenvalue alone is biased low by the
//!    finite number of patches.
//!
//! Texture that is rough at the pixel scale everywhere (dense grass) still leaves energy in
//! every direction of every patch; there the estimate is an upper bound of σ. The measured
//! accuracy is in `experiments/src/bin/nuc_sigma.rs` and in docs/nuc/noise.md.

use crate::error::{NucError, Result};
use nalgebra::{DMatrix, SymmetricEigen};
use photonlab_core::Image;
use rayon::prelude::*;

/// The estimator's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NoiseConfig {
    /// Patch side N (3..=16).
    pub patch: usize,
    /// Step between patch positions, in both directions (1 = every position).
    pub step: usize,
    /// Upper bound on the number of patches examined: the step grows on large images.
    pub max_patches: usize,
    /// The quantile of the pure-noise gradient energy above which a patch counts as
    /// textured.
    pub confidence: f64,
    /// Iterations of the selection (each one re-selects at the new σ).
    pub max_iterations: usize,
}

/// The defaults, chosen by the sweep of `experiments/src/bin/nuc_sigma.rs --sweep` over
/// patch sides and quantiles (smaller patches than Liu et al.'s 7x7 and a lower quantile
/// than their 0.99 keep more texture-free patches on small frames; the textured scenes at
/// low σ remain the hard cases).
impl Default for NoiseConfig {
    fn default() -> Self {
        NoiseConfig {
            patch: 6,
            step: 2,
            max_patches: 20_000,
            confidence: 0.95,
            max_iterations: 10,
        }
    }
}

impl NoiseConfig {
    fn validate(&self) -> Result<()> {
        if !(3..=16).contains(&self.patch) {
            return Err(NucError::param(
                "patch",
                format!("{}: use a patch side in 3..=16", self.patch),
            ));
        }
        if self.step == 0 {
            return Err(NucError::param("step", "use a step >= 1"));
        }
        if self.max_patches == 0 {
            return Err(NucError::param("max-patches", "use at least 1 patch"));
        }
        if !(self.confidence.is_finite() && self.confidence > 0.5 && self.confidence < 1.0) {
            return Err(NucError::param(
                "confidence",
                format!("{}: use a quantile in (0.5, 1)", self.confidence),
            ));
        }
        Ok(())
    }
}

/// The estimate and how it was reached.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct NoiseEstimate {
    /// The noise standard deviation, in the image's units.
    pub sigma: f64,
    /// Patches examined (those with some detail: exactly flat patches carry no noise and are
    /// left out).
    pub patches: usize,
    /// Patches judged texture-free at the final σ (the ones σ was computed from).
    pub selected: usize,
    /// Selection iterations run.
    pub iterations: usize,
}

/// `Φ⁻¹(p)` for `p` in (0.5, 1): Acklam's rational approximation (relative error < 1.2e-9).
fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969683028665376e+01,
        2.209460984245205e+02,
        -2.759285104469687e+02,
        1.383577518672690e+02,
        -3.066479806614716e+01,
        2.506628277459239e+00,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e+01,
        1.615858368580409e+02,
        -1.556989798598866e+02,
        6.680131188771972e+01,
        -1.328068155288572e+01,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-03,
        -3.223964580411365e-01,
        -2.400758277161838e+00,
        -2.549732539343734e+00,
        4.374664141464968e+00,
        2.938163982698783e+00,
    ];
    const D: [f64; 4] = [
        7.784695709041462e-03,
        3.224671290700398e-01,
        2.445134137142996e+00,
        3.754408661907416e+00,
    ];
    let high = 1.0 - 0.02425;
    if p <= high {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    } else {
        let q = (-2.0 * (1.0 - p).ln()).sqrt();
        -(((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    }
}

/// The `p` quantile of `Σ w_i χ²₁` (independent), by moment matching with a Gamma law and the
/// Wilson–Hilferty cube-root approximation of its χ² quantile.
fn weighted_chi2_quantile(w: &[f64], p: f64) -> f64 {
    let mean: f64 = w.iter().sum();
    let var: f64 = 2.0 * w.iter().map(|x| x * x).sum::<f64>();
    // Gamma(shape α, scale θ) = (θ / 2) χ²_{2α}.
    let (alpha, theta) = (mean * mean / var, var / mean);
    let nu = 2.0 * alpha;
    let z = normal_quantile(p);
    let c = 2.0 / (9.0 * nu);
    theta / 2.0 * nu * (1.0 - c + z * c.sqrt()).powi(3)
}

/// The orthonormal DCT-II matrix of size `n`, row k = frequency k.
fn dct_matrix(n: usize) -> Vec<f64> {
    let mut d = vec![0.0; n * n];
    for k in 0..n {
        let ck = if k == 0 {
            (1.0 / n as f64).sqrt()
        } else {
            (2.0 / n as f64).sqrt()
        };
        for m in 0..n {
            d[k * n + m] =
                ck * (std::f64::consts::PI * (2 * m + 1) as f64 * k as f64 / (2 * n) as f64).cos();
        }
    }
    d
}

/// Chen et al.'s rule on eigenvalues sorted in decreasing order: the mean of the largest
/// tail `e[i..]` whose mean has as many eigenvalues above it as below it.
fn noise_eigen_mean(desc: &[f64]) -> f64 {
    for i in 0..desc.len() {
        let tail = &desc[i..];
        let tau = tail.iter().sum::<f64>() / tail.len() as f64;
        let above = tail.iter().filter(|&&e| e > tau).count();
        let below = tail.iter().filter(|&&e| e < tau).count();
        if above == below {
            return tau;
        }
    }
    desc.last().copied().unwrap_or(0.0)
}

/// The kept DCT coefficients of the patches of one plane and their gradient energies.
struct Patches {
    /// `dim` coefficients per patch.
    coef: Vec<f64>,
    xi: Vec<f64>,
    dim: usize,
}

fn collect_patches(plane: &[f32], w: usize, h: usize, n: usize, step: usize) -> Patches {
    let d = dct_matrix(n);
    let lam: Vec<f64> = (0..n)
        .map(|k| {
            let s = (std::f64::consts::PI * k as f64 / (2 * n) as f64).sin();
            4.0 * s * s
        })
        .collect();
    let dim = (n - 1) * (n - 1);
    let ys: Vec<usize> = (0..=h - n).step_by(step).collect();
    let xs: Vec<usize> = (0..=w - n).step_by(step).collect();
    // One task per patch row (fixed work units, so the result does not depend on threads).
    let rows: Vec<(Vec<f64>, Vec<f64>)> = ys
        .par_iter()
        .map(|&y| {
            // Vertical DCT of the n rows from y, every column: v[k][x] = Σ_m D[k][m] p[y+m][x],
            // for k >= 1 only (k = 0 is dropped).
            let mut v = vec![0.0f64; (n - 1) * w];
            for k in 1..n {
                let vk = &mut v[(k - 1) * w..k * w];
                for m in 0..n {
                    let dkm = d[k * n + m];
                    for (a, &p) in vk.iter_mut().zip(&plane[(y + m) * w..(y + m + 1) * w]) {
                        *a += dkm * f64::from(p);
                    }
                }
            }
            let mut coef = Vec::with_capacity(xs.len() * dim);
            let mut xi = Vec::with_capacity(xs.len());
            for &x in &xs {
                let start = coef.len();
                let mut e = 0.0;
                for k in 1..n {
                    let vk = &v[(k - 1) * w + x..(k - 1) * w + x + n];
                    for l in 1..n {
                        let dl = &d[l * n..(l + 1) * n];
                        let c: f64 = vk.iter().zip(dl).map(|(a, b)| a * b).sum();
                        e += (lam[k] + lam[l]) * c * c;
                        coef.push(c);
                    }
                }
                // A patch with no detail (saturated, clipped or synthetic, possibly with line
                // offsets: a sum of a row and a column pattern) holds no noise: left in, such
                // patches are the most texture-free of all and drag the selection down to
                // σ = 0. Its kept coefficients are zero up to rounding (~1e-16 of the values),
                // far below this relative floor, which any real detail exceeds.
                let energy: f64 = (0..n)
                    .flat_map(|m| &plane[(y + m) * w + x..(y + m) * w + x + n])
                    .map(|&p| f64::from(p) * f64::from(p))
                    .sum();
                if e > 1e-20 * energy * (n * n) as f64 {
                    xi.push(e);
                } else {
                    coef.truncate(start);
                }
            }
            (coef, xi)
        })
        .collect();
    let mut coef = Vec::with_capacity(ys.len() * xs.len() * dim);
    let mut xi = Vec::with_capacity(ys.len() * xs.len());
    for (c, e) in rows {
        coef.extend(c);
        xi.extend(e);
    }
    Patches { coef, xi, dim }
}

/// The running moments of a prefix of the patches sorted by gradient energy: the selected
/// set of a threshold is such a prefix, and successive thresholds move it a little, so each
/// iteration adds or removes only the patches between the old and the new prefix.
struct Moments {
    /// Patch indices in increasing ξ (ties by index).
    order: Vec<usize>,
    /// Patches in the prefix.
    n: usize,
    /// Σ c and Σ c cᵀ (lower triangle, row-major) over the prefix.
    s: Vec<f64>,
    ss: Vec<f64>,
}

impl Moments {
    fn new(p: &Patches) -> Self {
        let mut order: Vec<usize> = (0..p.xi.len()).collect();
        order.sort_by(|&a, &b| p.xi[a].total_cmp(&p.xi[b]).then(a.cmp(&b)));
        Moments {
            order,
            n: 0,
            s: vec![0.0; p.dim],
            ss: vec![0.0; p.dim * p.dim],
        }
    }

    /// Moves the prefix to the patches with `ξ < threshold`.
    fn select(&mut self, p: &Patches, threshold: f64) {
        let target = self.order.partition_point(|&i| p.xi[i] < threshold);
        let dim = p.dim;
        let (lo, hi, sign) = if target > self.n {
            (self.n, target, 1.0)
        } else {
            (target, self.n, -1.0)
        };
        // Fixed chunks summed in order: the same sums whatever the thread count.
        const CHUNK: usize = 512;
        let parts: Vec<(Vec<f64>, Vec<f64>)> = self.order[lo..hi]
            .par_chunks(CHUNK)
            .map(|idx| {
                let mut s = vec![0.0f64; dim];
                let mut ss = vec![0.0f64; dim * dim];
                for &i in idx {
                    let c = &p.coef[i * dim..(i + 1) * dim];
                    for a in 0..dim {
                        s[a] += c[a];
                        let ca = c[a];
                        for (r, &cb) in ss[a * dim..a * dim + a + 1].iter_mut().zip(&c[..=a]) {
                            *r += ca * cb;
                        }
                    }
                }
                (s, ss)
            })
            .collect();
        for (ps, pss) in parts {
            self.s.iter_mut().zip(&ps).for_each(|(a, b)| *a += sign * b);
            self.ss
                .iter_mut()
                .zip(&pss)
                .for_each(|(a, b)| *a += sign * b);
        }
        self.n = target;
    }

    /// σ² of the current prefix by [`noise_eigen_mean`]; `None` when it holds too few patches
    /// for a covariance of this dimension.
    fn sigma2(&self, dim: usize) -> Option<f64> {
        if self.n < 3 * dim {
            return None;
        }
        let nf = self.n as f64;
        let (s, ss) = (&self.s, &self.ss);
        let cov = DMatrix::from_fn(dim, dim, |a, b| {
            let (a, b) = if b > a { (b, a) } else { (a, b) };
            (ss[a * dim + b] - s[a] * s[b] / nf) / (nf - 1.0)
        });
        let mut ev: Vec<f64> = SymmetricEigen::new(cov)
            .eigenvalues
            .iter()
            .copied()
            .collect();
        ev.sort_by(|a, b| b.total_cmp(a));
        Some(noise_eigen_mean(&ev).max(0.0))
    }
}

/// Estimates the noise σ of one `width` x `height` plane. Planes smaller than a patch give 0.
///
/// ```
/// use photonlab_nuc::noise::estimate_noise_plane;
/// use photonlab_nuc::NoiseConfig;
/// use rand::SeedableRng;
/// use rand_distr::{Distribution, Normal};
/// // σ = 3 white noise on a ramp (texture the estimator must not read as noise).
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
/// let n = Normal::new(0.0f32, 3.0).unwrap();
/// let plane: Vec<f32> = (0..64 * 64).map(|i| (i % 64) as f32 * 2.0 + n.sample(&mut rng)).collect();
/// let e = estimate_noise_plane(&plane, 64, 64, &NoiseConfig::default())?;
/// assert!((e.sigma - 3.0).abs() < 0.45, "{}", e.sigma);
/// assert!(e.selected > 0 && e.selected <= e.patches);
/// # Ok::<(), photonlab_nuc::NucError>(())
/// ```
pub fn estimate_noise_plane(
    plane: &[f32],
    width: usize,
    height: usize,
    config: &NoiseConfig,
) -> Result<NoiseEstimate> {
    config.validate()?;
    if plane.len() != width * height {
        return Err(NucError::param(
            "plane",
            format!("{} samples for {width}x{height}", plane.len()),
        ));
    }
    if plane.iter().any(|v| !v.is_finite()) {
        return Err(NucError::param("plane", "a sample is not finite"));
    }
    Ok(estimate_plane(plane, width, height, config))
}

/// The estimator on a validated plane.
fn estimate_plane(plane: &[f32], w: usize, h: usize, cfg: &NoiseConfig) -> NoiseEstimate {
    let n = cfg.patch;
    let zero = NoiseEstimate {
        sigma: 0.0,
        patches: 0,
        selected: 0,
        iterations: 0,
    };
    if w < n || h < n {
        return zero;
    }
    // The step grows until at most max_patches positions remain.
    let positions = |s: usize| ((w - n) / s + 1) * ((h - n) / s + 1);
    let mut step = cfg.step;
    while positions(step) > cfg.max_patches {
        step += 1;
    }
    let p = collect_patches(plane, w, h, n, step);
    let patches = p.xi.len();
    let weights: Vec<f64> = {
        let lam: Vec<f64> = (0..n)
            .map(|k| {
                let s = (std::f64::consts::PI * k as f64 / (2 * n) as f64).sin();
                4.0 * s * s
            })
            .collect();
        (1..n)
            .flat_map(|k| (1..n).map(move |l| (k, l)))
            .map(|(k, l)| lam[k] + lam[l])
            .collect()
    };
    // ξ / σ² of a pure-noise patch is Σ (λ_k + λ_l) χ²₁ over the kept coefficients.
    let q = weighted_chi2_quantile(&weights, cfg.confidence);
    let mut m = Moments::new(&p);
    m.select(&p, f64::INFINITY);
    let Some(mut s2) = m.sigma2(p.dim) else {
        return NoiseEstimate { patches, ..zero };
    };
    let mut selected = m.n;
    let mut iterations = 0;
    while iterations < cfg.max_iterations && s2 > 0.0 {
        iterations += 1;
        let before = m.n;
        m.select(&p, s2 * q);
        let Some(next) = m.sigma2(p.dim) else {
            // Too few patches at the new threshold: keep the last estimate.
            break;
        };
        let done = m.n == before || (next - s2).abs() <= 1e-3 * s2;
        (s2, selected) = (next, m.n);
        if done {
            break;
        }
    }
    NoiseEstimate {
        sigma: s2.sqrt(),
        patches,
        selected,
        iterations,
    }
}

/// Estimates the noise σ of an image: grey planes directly, RGB through the orthonormal colour
/// transform of the denoiser (which keeps white noise's σ); the result is the mean over
/// planes (patch counts are summed).
///
/// ```
/// use photonlab_core::Image;
/// use photonlab_nuc::{estimate_noise, NoiseConfig};
/// use rand::SeedableRng;
/// use rand_distr::{Distribution, Normal};
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
/// let n = Normal::new(0.0f32, 2.0).unwrap();
/// // Column offsets (stripes) are projected out: they do not count as noise.
/// let data = (0..64 * 64).map(|i| 50.0 + 10.0 * ((i % 64) % 2) as f32 + n.sample(&mut rng)).collect();
/// let e = estimate_noise(&Image::grey(64, 64, data)?, &NoiseConfig::default())?;
/// assert!((e.sigma - 2.0).abs() < 0.3, "{}", e.sigma);
/// # Ok::<(), photonlab_nuc::NucError>(())
/// ```
pub fn estimate_noise(image: &Image, config: &NoiseConfig) -> Result<NoiseEstimate> {
    config.validate()?;
    image.check_finite()?;
    Ok(estimate_image(image, config))
}

/// [`estimate_noise`] on a finite image with a valid configuration.
pub(crate) fn estimate_image(image: &Image, config: &NoiseConfig) -> NoiseEstimate {
    let (w, h) = (image.width(), image.height());
    let est: Vec<NoiseEstimate> = crate::colour::decorrelated_planes(image)
        .iter()
        .map(|q| estimate_plane(q, w, h, config))
        .collect();
    let k = est.len().max(1) as f64;
    NoiseEstimate {
        sigma: est.iter().map(|e| e.sigma).sum::<f64>() / k,
        patches: est.iter().map(|e| e.patches).sum(),
        selected: est.iter().map(|e| e.selected).sum(),
        iterations: est.iter().map(|e| e.iterations).max().unwrap_or(0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_quantile_matches_known_values() {
        for (p, z) in [
            (0.75, 0.674_489_750_196_081_7),
            (0.9, 1.281_551_565_544_600_4),
            (0.99, 2.326_347_874_040_841),
            (0.999, 3.090_232_306_167_813_5),
        ] {
            assert!((normal_quantile(p) - z).abs() < 1e-8, "{p}");
        }
    }

    #[test]
    fn chi2_quantile_matches_tables() {
        // χ²_ν 0.99 quantiles (unit weights): ν = 10 → 23.209, ν = 36 → 58.619.
        assert!((weighted_chi2_quantile(&[1.0; 10], 0.99) - 23.209).abs() < 0.1);
        assert!((weighted_chi2_quantile(&[1.0; 36], 0.99) - 58.619).abs() < 0.1);
    }

    #[test]
    fn dct_diagonalises_the_patch_difference_energy() {
        // Σ of squared forward differences inside an n x n patch equals Σ (λ_k + λ_l) c_kl².
        let n = 5;
        let d = dct_matrix(n);
        let p: Vec<f64> = (0..n * n)
            .map(|i| ((i * 37 % 11) as f64).sin() * 9.0)
            .collect();
        let mut energy = 0.0;
        for y in 0..n {
            for x in 0..n {
                if x + 1 < n {
                    energy += (p[y * n + x + 1] - p[y * n + x]).powi(2);
                }
                if y + 1 < n {
                    energy += (p[(y + 1) * n + x] - p[y * n + x]).powi(2);
                }
            }
        }
        let mut via_dct = 0.0;
        for k in 0..n {
            for l in 0..n {
                let mut c = 0.0;
                for m in 0..n {
                    for q in 0..n {
                        c += d[k * n + m] * d[l * n + q] * p[m * n + q];
                    }
                }
                let lam = |k: usize| {
                    4.0 * (std::f64::consts::PI * k as f64 / (2 * n) as f64)
                        .sin()
                        .powi(2)
                };
                via_dct += (lam(k) + lam(l)) * c * c;
            }
        }
        assert!(
            (energy - via_dct).abs() < 1e-9 * energy,
            "{energy} {via_dct}"
        );
    }

    #[test]
    fn chen_rule_on_a_flat_spectrum_is_its_mean() {
        let ev = [4.2, 4.1, 4.0, 3.9, 3.8];
        assert!((noise_eigen_mean(&ev) - 4.0).abs() < 1e-12);
        // Two signal eigenvalues on top of a flat noise floor are left out.
        let ev = [90.0, 30.0, 4.2, 4.1, 4.0, 3.9, 3.8];
        assert!((noise_eigen_mean(&ev) - 4.0).abs() < 1e-12);
    }

    #[test]
    fn clipped_flat_regions_do_not_pull_it_to_zero() {
        use rand::SeedableRng;
        use rand_distr::{Distribution, Normal};
        // 120x80: the left half saturated (constant), the right half white noise σ = 2.
        let (w, h) = (120, 80);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let noise = Normal::new(0.0f32, 2.0).unwrap_or_else(|e| panic!("{e}"));
        let plane: Vec<f32> = (0..w * h)
            .map(|i| {
                if i % w < w / 2 {
                    255.0
                } else {
                    100.0 + noise.sample(&mut rng)
                }
            })
            .collect();
        let e = estimate_noise_plane(&plane, w, h, &NoiseConfig::default())
            .unwrap_or_else(|e| panic!("{e}"));
        assert!((e.sigma - 2.0).abs() < 0.2, "{e:?}");
        // The same with column offsets on the saturated half (stripes on a clipped area):
        // row-plus-column patterns have no kept coefficient either.
        let striped: Vec<f32> = plane
            .iter()
            .enumerate()
            .map(|(i, &v)| {
                if i % w < w / 2 {
                    v - (i % w % 7) as f32
                } else {
                    v
                }
            })
            .collect();
        let e = estimate_noise_plane(&striped, w, h, &NoiseConfig::default())
            .unwrap_or_else(|e| panic!("{e}"));
        assert!((e.sigma - 2.0).abs() < 0.2, "{e:?}");
    }

    #[test]
    fn small_planes_and_bad_parameters() {
        let e = estimate_noise_plane(&[1.0; 12], 4, 3, &NoiseConfig::default()).unwrap();
        assert_eq!(e.sigma, 0.0);
        assert!(estimate_noise_plane(&[1.0; 12], 4, 4, &NoiseConfig::default()).is_err());
        for bad in [
            NoiseConfig {
                patch: 2,
                ..NoiseConfig::default()
            },
            NoiseConfig {
                step: 0,
                ..NoiseConfig::default()
            },
            NoiseConfig {
                confidence: 1.0,
                ..NoiseConfig::default()
            },
        ] {
            assert!(estimate_noise_plane(&[1.0; 100], 10, 10, &bad).is_err());
        }
        let mut nan = vec![1.0f32; 100];
        nan[3] = f32::NAN;
        assert!(estimate_noise_plane(&nan, 10, 10, &NoiseConfig::default()).is_err());
        // A constant plane has no noise.
        let c = estimate_noise_plane(&[7.0; 400], 20, 20, &NoiseConfig::default()).unwrap();
        assert_eq!(c.sigma, 0.0);
    }
}

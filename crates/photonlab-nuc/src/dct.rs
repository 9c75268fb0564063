//! Sliding-patch DCT denoising (Yu & Sapiro 2011) and its anisotropic variant for stripe
//! residues (thesis Part II §5.2), and the noise-σ entry points of the denoiser.
//!
//! Every `N x N` patch (N = 8 or 16, all positions, so every pixel is covered) goes through an
//! orthonormal 2-D DCT-II; coefficients with `|c| ≤ T` are set to zero (hard threshold,
//! `T = 3σ` by default); the inverse DCTs are averaged where patches overlap. The anisotropic
//! variant uses `T_j = γ T` on the coefficients that vary only across the stripes (for column
//! non-uniformity: zero vertical frequency, nonzero horizontal frequency, where column offsets
//! live) and `T` elsewhere. Colour images go through the orthonormal 3-point colour transform
//! first (as OpenCV's `xphoto::dctDenoising` does), each transformed plane with the same σ.
//!
//! Speed: the vertical 1-D DCTs of the columns of a patch row are shared by every patch of that
//! row, and so are the vertical inverse DCTs of the aggregated patches; only the horizontal
//! transforms are done per patch, and the inverse skips thresholded coefficients.

use crate::axis::Axis;
use crate::colour::{decorrelated_planes, COLOUR};
use crate::error::{NucError, Result};
use crate::mire::mirror;
use crate::noise::NoiseConfig;
use photonlab_core::Image;
use rayon::prelude::*;

/// Yu & Sapiro's threshold factor: `T = 3σ`.
pub const DEFAULT_THRESHOLD_FACTOR: f32 = 3.0;

/// Parameters of the sliding DCT denoiser.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DctConfig {
    /// Noise standard deviation, in the image's units.
    pub sigma: f32,
    /// Patch side: 8 or 16.
    pub patch: usize,
    /// `T = factor σ` (3 by default).
    pub threshold_factor: f32,
    /// `Some((axis, γ))`: stripe coefficients of non-uniformity along `axis` get `γ T`.
    pub anisotropy: Option<(Axis, f32)>,
}

impl DctConfig {
    /// The isotropic denoiser for noise of standard deviation `sigma`, 8x8 patches.
    ///
    /// ```
    /// use photonlab_nuc::DctConfig;
    /// let c = DctConfig::new(2.0);
    /// assert_eq!((c.sigma, c.patch), (2.0, 8));
    /// assert!(c.anisotropy.is_none());
    /// ```
    pub fn new(sigma: f32) -> Self {
        DctConfig {
            sigma,
            patch: 8,
            threshold_factor: DEFAULT_THRESHOLD_FACTOR,
            anisotropy: None,
        }
    }

    fn validate(&self) -> Result<()> {
        if !(self.sigma.is_finite() && self.sigma >= 0.0) {
            return Err(NucError::param(
                "sigma",
                format!("{}: use a finite value >= 0", self.sigma),
            ));
        }
        if !matches!(self.patch, 8 | 16) {
            return Err(NucError::param(
                "patch",
                format!("{}: use 8 or 16", self.patch),
            ));
        }
        if !(self.threshold_factor.is_finite() && self.threshold_factor >= 0.0) {
            return Err(NucError::param(
                "threshold",
                format!("{}: use a finite value >= 0", self.threshold_factor),
            ));
        }
        if let Some((_, g)) = self.anisotropy {
            if !(g.is_finite() && g > 0.0) {
                return Err(NucError::param(
                    "anisotropic",
                    format!("{g}: use a positive γ (1 = isotropic)"),
                ));
            }
        }
        Ok(())
    }
}

/// The orthonormal DCT-II matrix `D[k][m] = c_k cos(π (2m + 1) k / 2N)`.
fn dct_matrix<const N: usize>() -> [[f32; N]; N] {
    let mut d = [[0.0f32; N]; N];
    for (k, row) in d.iter_mut().enumerate() {
        let ck = if k == 0 {
            (1.0 / N as f64).sqrt()
        } else {
            (2.0 / N as f64).sqrt()
        };
        for (m, v) in row.iter_mut().enumerate() {
            *v = (ck
                * (std::f64::consts::PI * (2 * m + 1) as f64 * k as f64 / (2 * N) as f64).cos())
                as f32;
        }
    }
    d
}

/// Thresholds per coefficient `[k vertical][l horizontal]`.
fn thresholds<const N: usize>(cfg: &DctConfig) -> [[f32; N]; N] {
    let t = cfg.threshold_factor * cfg.sigma;
    let mut thr = [[t; N]; N];
    match cfg.anisotropy {
        // Column offsets are constant down a patch: zero vertical, nonzero horizontal frequency.
        Some((Axis::Columns, g)) => (1..N).for_each(|l| thr[0][l] = g * t),
        Some((Axis::Rows, g)) => (1..N).for_each(|k| thr[k][0] = g * t),
        None => {}
    }
    thr
}

/// Output rows per parallel task (fixed, so results do not depend on the thread count).
const BAND: usize = 64;

/// Denoises one plane with `N x N` patches; `w, h >= N`.
fn denoise_n<const N: usize>(plane: &[f32], w: usize, h: usize, thr: &[[f32; N]; N]) -> Vec<f32> {
    let d = dct_matrix::<N>();
    let mut dt = [[0.0f32; N]; N];
    for k in 0..N {
        for m in 0..N {
            dt[m][k] = d[k][m];
        }
    }
    let ny = h - N + 1;
    let nx = w - N + 1;
    // Number of patches covering row y / column x.
    let cover = |i: usize, n: usize| (i.min(n - 1) + 1 - i.saturating_sub(N - 1)) as f32;
    let cx: Vec<f32> = (0..w).map(|x| cover(x, nx)).collect();
    let mut out = vec![0.0f32; w * h];
    out.par_chunks_mut(BAND * w)
        .enumerate()
        .for_each(|(b, band)| {
            let r0 = b * BAND;
            let r1 = r0 + band.len() / w;
            let mut v = vec![0.0f32; N * w];
            let mut r = vec![0.0f32; N * w];
            for y in r0.saturating_sub(N - 1)..r1.min(ny) {
                // Vertical DCT of the N rows starting at y, for every column (shared by all patches).
                v.fill(0.0);
                for (k, vk) in v.chunks_mut(w).enumerate() {
                    for n in 0..N {
                        let dkn = d[k][n];
                        for (a, &p) in vk.iter_mut().zip(&plane[(y + n) * w..(y + n + 1) * w]) {
                            *a += dkn * p;
                        }
                    }
                }
                r.fill(0.0);
                for x in 0..nx {
                    // Horizontal DCT of the patch: c[k][l] = Σ_m v[k][x+m] D[l][m].
                    let mut c = [[0.0f32; N]; N];
                    for k in 0..N {
                        let vk = &v[k * w + x..k * w + x + N];
                        let ck = &mut c[k];
                        for m in 0..N {
                            let a = vk[m];
                            for l in 0..N {
                                ck[l] += a * dt[m][l];
                            }
                        }
                    }
                    // Hard threshold (keep |c| > T, as Yu & Sapiro), then horizontal inverse into r.
                    for k in 0..N {
                        let mut q = [0.0f32; N];
                        let mut any = false;
                        for l in 0..N {
                            let a = c[k][l];
                            if a.abs() > thr[k][l] {
                                any = true;
                                for m in 0..N {
                                    q[m] += a * d[l][m];
                                }
                            }
                        }
                        if any {
                            for (acc, &qm) in r[k * w + x..k * w + x + N].iter_mut().zip(&q) {
                                *acc += qm;
                            }
                        }
                    }
                }
                // Vertical inverse of the aggregated row of patches, into the rows of this band.
                for n in 0..N {
                    let row = y + n;
                    if row < r0 || row >= r1 {
                        continue;
                    }
                    let o = &mut band[(row - r0) * w..(row - r0 + 1) * w];
                    for k in 0..N {
                        let dkn = d[k][n];
                        for (a, &rk) in o.iter_mut().zip(&r[k * w..(k + 1) * w]) {
                            *a += dkn * rk;
                        }
                    }
                }
            }
            for (i, o) in band.chunks_mut(w).enumerate() {
                let cy = cover(r0 + i, ny);
                for (a, &c) in o.iter_mut().zip(&cx) {
                    *a /= cy * c;
                }
            }
        });
    out
}

/// Denoises one plane of a `width` x `height` image.
///
/// ```
/// use photonlab_nuc::{dct::dct_denoise_plane, DctConfig};
/// // A constant plane has only the DC coefficient (never thresholded): it is left unchanged.
/// let plane = vec![5.0f32; 16 * 16];
/// let out = dct_denoise_plane(&plane, 16, 16, &DctConfig::new(1.0))?;
/// assert!(out.iter().all(|&v| (v - 5.0).abs() < 1e-4));
/// // A plane of the wrong size is refused.
/// assert!(dct_denoise_plane(&plane, 15, 16, &DctConfig::new(1.0)).is_err());
/// # Ok::<(), photonlab_nuc::NucError>(())
/// ```
pub fn dct_denoise_plane(
    plane: &[f32],
    width: usize,
    height: usize,
    config: &DctConfig,
) -> Result<Vec<f32>> {
    config.validate()?;
    if plane.len() != width * height || plane.is_empty() {
        return Err(NucError::param(
            "plane",
            format!("{} samples for {width}x{height}", plane.len()),
        ));
    }
    let n = config.patch;
    if width >= n && height >= n {
        return Ok(run(plane, width, height, config));
    }
    // Smaller than a patch: mirror-extend to n x n (or more), denoise, crop.
    let (pw, ph) = (width.max(n), height.max(n));
    let mut padded = vec![0.0f32; pw * ph];
    for y in 0..ph {
        for x in 0..pw {
            padded[y * pw + x] =
                plane[mirror(y as isize, height) * width + mirror(x as isize, width)];
        }
    }
    let den = run(&padded, pw, ph, config);
    Ok((0..height)
        .flat_map(|y| den[y * pw..y * pw + width].iter().copied())
        .collect())
}

fn run(plane: &[f32], w: usize, h: usize, cfg: &DctConfig) -> Vec<f32> {
    match cfg.patch {
        16 => denoise_n::<16>(plane, w, h, &thresholds::<16>(cfg)),
        _ => denoise_n::<8>(plane, w, h, &thresholds::<8>(cfg)),
    }
}

/// Denoises an image: grey planes directly, RGB through the orthonormal colour transform.
///
/// ```
/// use photonlab_core::Image;
/// use photonlab_nuc::{dct_denoise, DctConfig};
/// // A constant image is a fixed point of the denoiser.
/// let img = Image::grey(24, 24, vec![50.0; 24 * 24]).unwrap();
/// let out = dct_denoise(&img, &DctConfig::new(5.0)).unwrap();
/// assert!(out.plane(0).iter().all(|&v| (v - 50.0).abs() < 1e-3));
/// ```
pub fn dct_denoise(image: &Image, config: &DctConfig) -> Result<Image> {
    // The sliding-window loops start from a rayon worker (core::parallel).
    photonlab_core::parallel::on_worker(|| dct_denoise_on_worker(image, config))
}

fn dct_denoise_on_worker(image: &Image, config: &DctConfig) -> Result<Image> {
    config.validate()?;
    image.check_finite()?;
    let (w, h) = (image.width(), image.height());
    if image.channels() == 3 {
        let p = image.planes();
        let fwd: Vec<Vec<f32>> = COLOUR
            .iter()
            .map(|m| {
                (0..w * h)
                    .map(|i| m[0] * p[0][i] + m[1] * p[1][i] + m[2] * p[2][i])
                    .collect()
            })
            .collect();
        let den = fwd
            .iter()
            .map(|q| dct_denoise_plane(q, w, h, config))
            .collect::<Result<Vec<_>>>()?;
        // The inverse of an orthonormal matrix is its transpose.
        let planes = (0..3)
            .map(|c| {
                (0..w * h)
                    .map(|i| {
                        COLOUR[0][c] * den[0][i]
                            + COLOUR[1][c] * den[1][i]
                            + COLOUR[2][c] * den[2][i]
                    })
                    .collect()
            })
            .collect();
        return Ok(Image::new(w, h, planes)?);
    }
    let planes = image
        .planes()
        .iter()
        .map(|q| dct_denoise_plane(q, w, h, config))
        .collect::<Result<Vec<_>>>()?;
    Ok(Image::new(w, h, planes)?)
}

/// The noise σ of one plane, by the texture- and stripe-robust estimator of
/// [`crate::noise`] with its default parameters (0 for planes smaller than a 6x6 patch).
/// The plane must be finite (see [`crate::noise::estimate_noise_plane`] for a checked call).
///
/// ```
/// use photonlab_nuc::dct::estimate_sigma_plane;
/// use rand::SeedableRng;
/// use rand_distr::{Distribution, Normal};
/// // White Gaussian noise of σ = 2 on a flat 64x64 plane.
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
/// let n = Normal::new(0.0f32, 2.0).unwrap();
/// let plane: Vec<f32> = (0..64 * 64).map(|_| 100.0 + n.sample(&mut rng)).collect();
/// let s = estimate_sigma_plane(&plane, 64, 64);
/// assert!((s - 2.0).abs() < 0.3, "{s}");
/// ```
pub fn estimate_sigma_plane(plane: &[f32], width: usize, height: usize) -> f64 {
    crate::noise::estimate_noise_plane(plane, width, height, &NoiseConfig::default())
        .map_or(f64::NAN, |e| e.sigma)
}

/// What a user asks of the denoiser (`photonlab denoise dct`'s flags): σ, or `None` to
/// estimate it from the image ([`estimate_sigma`]); the patch side (8 or 16); the factor γ of
/// the anisotropic variant, on the stripes along `axis` (`None`: isotropic).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DctRequest {
    /// Noise σ in the image's units; `None`: estimated from the image.
    pub sigma: Option<f64>,
    /// Patch side: 8 or 16.
    pub patch: usize,
    /// γ of the anisotropic variant (`T_j = γ T` on the stripe coefficients), or `None`.
    pub anisotropic: Option<f64>,
    /// The stripes' axis (used with `anisotropic`).
    pub axis: Axis,
}

impl Default for DctRequest {
    fn default() -> Self {
        DctRequest {
            sigma: None,
            patch: 8,
            anisotropic: None,
            axis: Axis::Columns,
        }
    }
}

/// What a denoising run used: the fields of `photonlab denoise dct --json` (serialised with
/// these names).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct DctReport {
    /// The σ used.
    pub sigma: f64,
    /// Whether σ was estimated from the image.
    pub sigma_estimated: bool,
    /// The hard threshold `T = 3σ`.
    pub threshold: f64,
    /// Patch side.
    pub patch: usize,
    /// γ of the anisotropic variant, if any.
    pub anisotropic: Option<f64>,
    /// The stripes' axis, with `anisotropic`.
    pub axis: Option<Axis>,
    /// Image width.
    pub width: usize,
    /// Image height.
    pub height: usize,
    /// Planes denoised.
    pub channels: usize,
}

/// The denoiser as a user runs it (the one function behind `photonlab denoise dct`, single
/// files and folders, and `photonlab.denoise_dct` / `photonlab.batch.denoise_dct`): σ estimated
/// from the image unless given, then [`dct_denoise`] with `T = 3σ` (Yu & Sapiro; thesis Part II
/// §5.2), and the report of what was used.
///
/// ```
/// use photonlab_core::Image;
/// use photonlab_nuc::dct::{denoise_reported, DctRequest};
/// let img = Image::grey(32, 32, (0..32 * 32).map(|i| ((i * 7919) % 13) as f32).collect())?;
/// let (out, r) = denoise_reported(&img, &DctRequest { sigma: Some(2.0), ..DctRequest::default() })?;
/// assert_eq!((r.sigma, r.sigma_estimated, r.threshold, r.patch), (2.0, false, 6.0, 8));
/// assert_eq!((out.width(), r.width, r.channels), (32, 32, 1));
/// let (_, e) = denoise_reported(&img, &DctRequest::default())?;
/// assert!(e.sigma_estimated);
/// # Ok::<(), photonlab_nuc::NucError>(())
/// ```
pub fn denoise_reported(image: &Image, request: &DctRequest) -> Result<(Image, DctReport)> {
    let (sigma, sigma_estimated) = match request.sigma {
        Some(s) => (s, false),
        None => (estimate_sigma(image), true),
    };
    let axis = request.axis;
    let config = DctConfig {
        patch: request.patch,
        anisotropy: request.anisotropic.map(|g| (axis, g as f32)),
        ..DctConfig::new(sigma as f32)
    };
    let out = dct_denoise(image, &config)?;
    let report = DctReport {
        sigma,
        sigma_estimated,
        threshold: f64::from(DEFAULT_THRESHOLD_FACTOR) * sigma,
        patch: request.patch,
        anisotropic: request.anisotropic,
        axis: request.anisotropic.map(|_| axis),
        width: image.width(),
        height: image.height(),
        channels: image.channels(),
    };
    Ok((out, report))
}

/// The noise σ of an image, by the texture- and stripe-robust estimator of [`crate::noise`]
/// (default parameters): the mean over its planes (for RGB, the orthonormal colour-transformed
/// planes). It replaces [`estimate_sigma_mad`], which reads texture as noise.
///
/// ```
/// use photonlab_core::Image;
/// use photonlab_nuc::estimate_sigma;
/// // A noiseless smooth image has (almost) no high-frequency energy.
/// let img = Image::grey(32, 32, (0..32 * 32).map(|i| (i % 32) as f32).collect()).unwrap();
/// assert!(estimate_sigma(&img) < 0.5);
/// ```
pub fn estimate_sigma(image: &Image) -> f64 {
    if image.check_finite().is_err() {
        return f64::NAN;
    }
    crate::noise::estimate_image(image, &NoiseConfig::default()).sigma
}

/// Donoho's MAD estimate of one plane: `σ = median |HH| / 0.6745`, with `HH = (a − b − c + d)/2`
/// the finest diagonal Haar wavelet coefficient of each disjoint 2x2 block. The diagonal band
/// is orthonormal, so white noise of variance σ² gives HH of variance σ²; it cancels constant
/// column and row offsets, but not the texture of the scene, which it reads as noise (many
/// times the true σ on grass). Returns 0 for planes smaller than 2x2. Kept for
/// comparison; [`estimate_sigma_plane`] is the estimator to use.
///
/// ```
/// use photonlab_nuc::dct::estimate_sigma_mad_plane;
/// // One 2x2 block [1 0; 0 1]: HH = (1 − 0 − 0 + 1)/2 = 1, σ = 1/0.6745.
/// let s = estimate_sigma_mad_plane(&[1.0, 0.0, 0.0, 1.0], 2, 2);
/// assert!((s - 1.482_602).abs() < 1e-5);
/// // Column offsets cancel: HH of [a+c1, b+c2; a'+c1, b'+c2] does not see c1, c2.
/// assert_eq!(estimate_sigma_mad_plane(&[10.0, 0.0, 10.0, 0.0], 2, 2), 0.0);
/// ```
pub fn estimate_sigma_mad_plane(plane: &[f32], width: usize, height: usize) -> f64 {
    let mut hh: Vec<f32> = Vec::with_capacity((width / 2) * (height / 2));
    for y in (0..height.saturating_sub(1)).step_by(2) {
        for x in (0..width.saturating_sub(1)).step_by(2) {
            let a = plane[y * width + x];
            let b = plane[y * width + x + 1];
            let c = plane[(y + 1) * width + x];
            let d = plane[(y + 1) * width + x + 1];
            hh.push(((a - b - c + d) * 0.5).abs());
        }
    }
    if hh.is_empty() {
        return 0.0;
    }
    let mid = hh.len() / 2;
    let (_, &mut m, _) = hh.select_nth_unstable_by(mid, f32::total_cmp);
    // 0.6745 = Φ⁻¹(3/4), the median of |N(0,1)|.
    f64::from(m) / 0.674_489_750_196_081_7
}

/// [`estimate_sigma_mad_plane`] averaged over the planes of an image (RGB: colour-transformed).
///
/// ```
/// use photonlab_core::Image;
/// use photonlab_nuc::estimate_sigma_mad;
/// let img = Image::grey(2, 2, vec![1.0, 0.0, 0.0, 1.0])?;
/// assert!((estimate_sigma_mad(&img) - 1.482_602).abs() < 1e-5);
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn estimate_sigma_mad(image: &Image) -> f64 {
    let (w, h) = (image.width(), image.height());
    let est: Vec<f64> = decorrelated_planes(image)
        .iter()
        .map(|q| estimate_sigma_mad_plane(q, w, h))
        .collect();
    est.iter().sum::<f64>() / est.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dct_matrix_is_orthonormal() {
        let d = dct_matrix::<8>();
        for a in 0..8 {
            for b in 0..8 {
                let dot: f32 = (0..8).map(|m| d[a][m] * d[b][m]).sum();
                assert!((dot - if a == b { 1.0 } else { 0.0 }).abs() < 1e-6);
            }
        }
    }

    /// Patch by patch, as in the definition (and OpenCV), but covering every position.
    fn reference(plane: &[f32], w: usize, h: usize, thr: &[[f32; 8]; 8]) -> Vec<f32> {
        let d = dct_matrix::<8>();
        let mut acc = vec![0.0f64; w * h];
        let mut cnt = vec![0.0f64; w * h];
        for y in 0..=h - 8 {
            for x in 0..=w - 8 {
                let mut c = [[0.0f64; 8]; 8];
                for k in 0..8 {
                    for l in 0..8 {
                        for n in 0..8 {
                            for m in 0..8 {
                                c[k][l] +=
                                    f64::from(d[k][n] * d[l][m] * plane[(y + n) * w + x + m]);
                            }
                        }
                    }
                }
                for k in 0..8 {
                    for l in 0..8 {
                        if c[k][l].abs() <= f64::from(thr[k][l]) {
                            c[k][l] = 0.0;
                        }
                    }
                }
                for n in 0..8 {
                    for m in 0..8 {
                        let mut v = 0.0;
                        for k in 0..8 {
                            for l in 0..8 {
                                v += f64::from(d[k][n] * d[l][m]) * c[k][l];
                            }
                        }
                        acc[(y + n) * w + x + m] += v;
                        cnt[(y + n) * w + x + m] += 1.0;
                    }
                }
            }
        }
        acc.iter().zip(&cnt).map(|(a, c)| (a / c) as f32).collect()
    }

    #[test]
    fn matches_the_patchwise_definition_everywhere() {
        let (w, h) = (21, 75); // several bands, sizes not multiples of 8
        let plane: Vec<f32> = (0..w * h)
            .map(|i| ((i * 7919) % 101) as f32 + (i % w) as f32)
            .collect();
        for aniso in [None, Some((Axis::Columns, 2.0)), Some((Axis::Rows, 3.0))] {
            let cfg = DctConfig {
                anisotropy: aniso,
                ..DctConfig::new(9.0)
            };
            let got = dct_denoise_plane(&plane, w, h, &cfg).unwrap();
            let want = reference(&plane, w, h, &thresholds::<8>(&cfg));
            for (i, (a, b)) in got.iter().zip(&want).enumerate() {
                assert!((a - b).abs() < 2e-3, "{aniso:?} pixel {i}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn zero_threshold_is_the_identity_and_small_images_work() {
        let plane: Vec<f32> = (0..30 * 20).map(|i| (i % 13) as f32).collect();
        let out = dct_denoise_plane(&plane, 30, 20, &DctConfig::new(0.0)).unwrap();
        assert!(out.iter().zip(&plane).all(|(a, b)| (a - b).abs() < 1e-3));
        let tiny = dct_denoise_plane(
            &plane[..15],
            5,
            3,
            &DctConfig {
                patch: 16,
                ..DctConfig::new(0.0)
            },
        )
        .unwrap();
        assert!(tiny
            .iter()
            .zip(&plane[..15])
            .all(|(a, b)| (a - b).abs() < 1e-3));
        assert!(dct_denoise_plane(
            &plane,
            30,
            20,
            &DctConfig {
                patch: 9,
                ..DctConfig::new(1.0)
            }
        )
        .is_err());
    }
}

//! The flutter-shutter camera simulator (thesis ch. II–IV and VIII §1): exact Poisson photon
//! counts of a landscape moving at velocity v, deconvolution, and the error split into the
//! photon noise and the deterministic (boundary) bias.
//!
//! Model, along image rows (columns are handled by transposition):
//! - analog shutter (IV.1): expected observation `e = (1/v)(α(·/v) ∗ u)`, i.e.
//!   `ê(ξ) = û(ξ) α̂(vξ)` (III.18), then one Poisson draw per pixel;
//! - numerical shutter (III.1): slot observations `e_k = (1/v)(u ∗ 1_[kΔt,(k+1)Δt)(·/v))`, each
//!   Poisson, combined as `o = Σ α_k P_k`. `e_k` is `e_0` translated by `k v Δt`, so in the
//!   Fourier domain `ê_k = û · α̂_slot(vξ) · e^{-ikvξΔt}` (a phase ramp per slot). Slots that share
//!   a coefficient value are drawn together: a sum of independent Poisson variables is Poisson
//!   with the summed intensity, so `Σ_{k∈G} α_G P_k = α_G · Poisson(Σ_{k∈G} λ²e_k)` has exactly
//!   the law of the slot-by-slot draw, at the cost of one draw per pixel and per distinct value
//!   (one for a binary code, L for a generic real code).
//! - photon level: `--snr K` gives λ² = K²/100 photons per grey level and unit time (a pixel of
//!   grey level 100 seen during one unit of time has SNR K); the estimate is rescaled by 1/λ²
//!   (VIII §1.4).

use crate::code::Code;
use crate::deconvolve::{
    blur_transfer, centred_transfer, centring, check_invertible, deconvolve_rows, min_margin,
    Boundary, Filter, LsqPlan,
};
use crate::error::{FlutterError, Result};
use crate::snr::{check_analog, noise_integral, ShutterKind};
use crate::spectrum::{alpha_hat, check_slot_blur, check_velocity};
use num_complex::Complex64;
use photonlab_core::fft::Fft1d;
use photonlab_core::metrics;
use photonlab_core::poisson::{chunk_rng, poisson};
use photonlab_core::Image;
use rayon::prelude::*;

/// The direction of the motion blur.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    /// Motion along image rows (horizontal).
    Rows,
    /// Motion along image columns (vertical).
    Columns,
}

/// Everything that defines one simulated acquisition and restoration.
#[derive(Clone, Debug)]
pub struct SimulationConfig {
    /// The code (coefficients and Δt).
    pub code: Code,
    /// Velocity in pixels per unit time (sign = direction of motion).
    pub velocity: f64,
    /// Analog or numerical flutter shutter.
    pub kind: ShutterKind,
    /// SNR of a grey level 100 seen during one unit of time (λ = K/10).
    pub snr: f64,
    /// Seed of the photon noise.
    pub seed: u64,
    /// Blur direction.
    pub direction: Direction,
    /// Boundary treatment of the deconvolution.
    pub boundary: Boundary,
    /// Restoration filter.
    pub filter: Filter,
    /// Pixels cropped on each side along the blur (at least ⌈L|v|Δt⌉; `None` = that minimum).
    pub margin: Option<usize>,
    /// Further pixels excluded on each side along the blur when measuring errors, where the
    /// boundary treatment's own artefacts live (thesis VIII §1.7 step 4; `None` = the margin).
    pub interior: Option<usize>,
}

/// The images of one simulation. The restored images and the ground truth are the valid
/// window: `margin` pixels removed on both sides along the blur direction.
#[derive(Clone, Debug)]
pub struct Simulation {
    /// The noisy observation, full size, in landscape units (photon counts / λ²).
    pub acquired: Image,
    /// The noiseless expected observation, full size, same units.
    pub expected: Image,
    /// The restoration of `acquired`, on the window.
    pub restored: Image,
    /// The restoration of `expected` (what the boundary treatment alone costs), on the window.
    pub restored_noiseless: Image,
    /// The landscape on the window.
    pub truth: Image,
    /// Pixels cropped on each side along the blur direction.
    pub margin: usize,
    /// Further pixels excluded on each side along the blur direction by [`evaluate`].
    pub interior: usize,
}

/// Error figures of a simulation, with the theory's prediction.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct SimulationMetrics {
    /// RMSE between the restoration and the truth, on the window, averaged over channels.
    pub rmse: f64,
    /// PSNR (peak 255).
    pub psnr: f64,
    /// Contrast-invariant RMSE (VIII §1.5).
    pub rmse_ci: f64,
    /// Contrast-invariant PSNR.
    pub psnr_ci: f64,
    /// The theory's RMSE of the photon noise after deconvolution (Thm III.1.3 / IV.1.2).
    pub predicted_rmse: f64,
    /// RMSE between the noisy and the noiseless restorations: the measured photon noise.
    pub noise_rmse: f64,
    /// RMSE between the noiseless restoration and the truth: the deterministic error.
    pub bias_rmse: f64,
}

impl SimulationConfig {
    /// The default SNR of a grey level 100 seen for one time unit (the CLI's `--snr`).
    pub const DEFAULT_SNR: f64 = 100.0;

    /// A simulation of `code` at `velocity` pixels per time unit with every other setting at
    /// its default: numerical shutter, SNR [`Self::DEFAULT_SNR`], seed 0, blur along the rows,
    /// [`Boundary::DEFAULT`], the inverse filter, the minimal margin and an interior border
    /// equal to it (thesis VIII §1.7). Change a field or use the `with_*` setters.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// use photonlab_flutter::simulate::{simulate, SimulationConfig};
    /// use photonlab_flutter::BuiltinCode;
    ///
    /// let code = BuiltinCode::Agrawal.code(1.0).unwrap();
    /// let cfg = SimulationConfig::new(code, 1.0).with_snr(50.0).with_seed(7);
    /// let scene = Image::grey(256, 8, (0..256 * 8).map(|i| (i % 96) as f32).collect()).unwrap();
    /// let sim = simulate(&scene, &cfg).unwrap();
    /// assert_eq!(sim.acquired.width(), 256);
    /// assert_eq!(sim.restored.width(), 256 - 2 * sim.margin); // the valid window
    /// ```
    pub fn new(code: Code, velocity: f64) -> Self {
        SimulationConfig {
            code,
            velocity,
            kind: ShutterKind::Numerical,
            snr: Self::DEFAULT_SNR,
            seed: 0,
            direction: Direction::Rows,
            boundary: Boundary::DEFAULT,
            filter: Filter::Inverse,
            margin: None,
            interior: None,
        }
    }

    /// The same configuration with the shutter `kind`.
    pub fn with_kind(mut self, kind: ShutterKind) -> Self {
        self.kind = kind;
        self
    }

    /// The same configuration with the SNR `snr`.
    pub fn with_snr(mut self, snr: f64) -> Self {
        self.snr = snr;
        self
    }

    /// The same configuration with the noise seed `seed`.
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// The same configuration with the blur `direction`.
    pub fn with_direction(mut self, direction: Direction) -> Self {
        self.direction = direction;
        self
    }

    /// The same configuration with the deconvolution `boundary`.
    pub fn with_boundary(mut self, boundary: Boundary) -> Self {
        self.boundary = boundary;
        self
    }

    /// The same configuration with the restoration `filter`.
    pub fn with_filter(mut self, filter: Filter) -> Self {
        self.filter = filter;
        self
    }

    /// Checks the configuration against an image size; returns the margin and the interior
    /// border to use.
    pub fn validate(&self, width: usize, height: usize) -> Result<(usize, usize)> {
        check_velocity(self.velocity)?;
        check_slot_blur(self.velocity, self.code.dt())?;
        if !(self.snr.is_finite() && self.snr > 0.0) {
            return Err(FlutterError::param(
                "snr",
                format!("{}: must be a positive number", self.snr),
            ));
        }
        if self.kind == ShutterKind::Analog {
            check_analog(&self.code)?;
        }
        // Cheap size checks before the invertibility scan, whose cost grows with L.
        // |v|Δt < 2 and L ≤ MAX_CODE_LENGTH bound the blur support, so this cannot overflow.
        let min = min_margin(&self.code, self.velocity);
        let margin = self.margin.unwrap_or(min);
        if margin < min {
            return Err(FlutterError::param(
                "margin",
                format!("{margin} pixels is less than the blur support ⌈L|v|Δt⌉ = {min}"),
            ));
        }
        let along = match self.direction {
            Direction::Rows => width,
            Direction::Columns => height,
        };
        let interior = self.interior.unwrap_or(margin);
        let needed = margin
            .checked_add(interior)
            .and_then(|m| m.checked_mul(2))
            .and_then(|m| m.checked_add(8));
        if needed.is_none_or(|n| along < n) {
            // Name what the user chose: an explicit margin or interior, else the image.
            let name = if self.interior.is_some() {
                "interior"
            } else if self.margin.is_some() {
                "margin"
            } else {
                "input"
            };
            return Err(FlutterError::param(
                name,
                format!(
                    "the image is {along} pixels along the blur, but the blur support needs a \
                     margin of {margin} pixels on each side, {interior} more for the measured \
                     interior, plus at least 8 to restore; use a larger image, a lower velocity, \
                     a shorter code or a smaller interior margin"
                ),
            ));
        }
        if self.filter == Filter::Inverse {
            check_invertible(&self.code, self.velocity)?;
        }
        Ok((margin, interior))
    }

    /// Refuses a photon scale whose counts leave the range the simulator represents exactly:
    /// the brightest pixel of `u` (`max_value`), with the shutter open for the whole code
    /// (L Δt), must collect at most [`MAX_EXPECTED_PHOTONS`] photons on average.
    pub fn check_photon_scale(&self, max_value: f64) -> Result<()> {
        let open = self.code.len() as f64 * self.code.dt();
        let count = photons_per_unit(self.snr) * max_value.max(0.0) * open;
        if count.is_finite() && count <= MAX_EXPECTED_PHOTONS {
            return Ok(());
        }
        let k_max = (100.0 * MAX_EXPECTED_PHOTONS / (max_value.max(1e-300) * open)).sqrt();
        Err(FlutterError::param(
            "snr",
            format!(
                "{}: the brightest pixel ({max_value}) would collect {count:.3e} photons, above \
                 the {MAX_EXPECTED_PHOTONS:e} the simulator represents exactly (f32 images keep \
                 the photon noise resolved up to there); use snr <= {:.0}",
                self.snr,
                k_max.floor()
            ),
        ))
    }
}

/// The largest mean photon count of one pixel over the whole exposure that the simulator
/// accepts: the acquired image is stored as `f32`, whose rounding (2⁻²⁴ relative) stays below
/// 6% of the Poisson standard deviation up to there; rand_distr's exact sampler reaches 1.8e19.
pub const MAX_EXPECTED_PHOTONS: f64 = 1e12;

/// The photon scale λ² = K²/100 of `--snr K`.
pub fn photons_per_unit(snr: f64) -> f64 {
    snr * snr / 100.0
}

/// The theory's RMSE of the restored image for a landscape of mean `mean_u`: by Parseval and
/// Poisson summation the pixel-averaged variance is
/// `mean(u) (100/K²) (1/2π) ∫_{-π}^{π} ‖α‖²/|α̂(vξ)|² dξ` (‖α‖₂² numerical, ‖α‖₁ analog).
pub fn predicted_rmse(
    code: &Code,
    velocity: f64,
    kind: ShutterKind,
    snr: f64,
    mean_u: f64,
) -> Result<f64> {
    let n = noise_integral(code, velocity, kind)?;
    Ok((mean_u.max(0.0) / photons_per_unit(snr) * n / (2.0 * std::f64::consts::PI)).sqrt())
}

/// Slots grouped by coefficient value, with the phase-ramp transfer of each group:
/// `T_G(ξ) = α̂_slot(vξ) Σ_{k∈G} e^{-ikvξΔt}` on an n-point grid. Zero coefficients are dropped.
fn slot_groups(code: &Code, velocity: f64, n: usize) -> Vec<(f64, Vec<Complex64>)> {
    let mut values: Vec<f64> = code
        .coeffs()
        .iter()
        .copied()
        .filter(|a| *a != 0.0)
        .collect();
    values.sort_by(f64::total_cmp);
    values.dedup();
    let slot = match Code::new(vec![1.0], code.dt()) {
        Ok(c) => c,
        Err(_) => return Vec::new(),
    };
    let bins = n / 2 + 1;
    // At the Nyquist bin of an even grid blur_transfer uses the real gain |α̂(vπ)|. Projecting
    // every group's gain on the phase of α̂(vπ) keeps Σ_G α_G T_G = |α̂(vπ)| there, so the
    // Poisson intensities and the expected observation stay the same linear model.
    let nyquist_phase = {
        let h = centred_transfer(code, velocity, std::f64::consts::PI);
        if h.norm() > 0.0 {
            (h / h.norm()).conj()
        } else {
            Complex64::new(1.0, 0.0)
        }
    };
    values
        .into_iter()
        .map(|value| {
            let t = (0..bins)
                .map(|b| {
                    let xi = velocity * 2.0 * std::f64::consts::PI * b as f64 / n as f64;
                    let ramp: Complex64 = code
                        .coeffs()
                        .iter()
                        .enumerate()
                        .filter(|(_, &a)| a == value)
                        .map(|(k, _)| Complex64::from_polar(1.0, -(k as f64) * xi * code.dt()))
                        .sum();
                    let h = alpha_hat(&slot, xi) * ramp * centring(code, velocity, xi / velocity);
                    if n.is_multiple_of(2) && b == bins - 1 {
                        Complex64::new((h * nyquist_phase).re, 0.0)
                    } else {
                        h
                    }
                })
                .collect();
            (value, t)
        })
        .collect()
}

/// Half-sample symmetric extension of a row to twice its length: u0..u_{w-1}, u_{w-1}..u0.
fn mirror_into(src: &[f32], dst: &mut [f64]) {
    let n = dst.len();
    for (i, &v) in src.iter().enumerate() {
        dst[i] = f64::from(v);
        dst[n - 1 - i] = f64::from(v);
    }
}

/// Simulates the acquisition of one plane (rows along the blur): returns (acquired, expected).
///
/// The landscape beyond the frame is taken as the mirror image of the frame (the rows are
/// extended symmetrically to twice their length before the FFT): the scene then continues
/// without the jump that plain periodisation puts at the frame's edges, whose echo the
/// band-limited kernel's slowly decaying tails would carry deep into the image.
fn acquire_plane(
    plane: &[f32],
    width: usize,
    cfg: &SimulationConfig,
    stream_base: u64,
) -> Result<(Vec<f32>, Vec<f32>)> {
    let n = 2 * width;
    let fft = Fft1d::new(n)?;
    let lambda2 = photons_per_unit(cfg.snr);
    let h = blur_transfer(&cfg.code, cfg.velocity, n);
    let groups = match cfg.kind {
        ShutterKind::Numerical => slot_groups(&cfg.code, cfg.velocity, n),
        ShutterKind::Analog => Vec::new(),
    };
    let mut acquired = vec![0.0f32; plane.len()];
    let mut expected = vec![0.0f32; plane.len()];
    acquired
        .par_chunks_mut(width)
        .zip(expected.par_chunks_mut(width))
        .zip(plane.par_chunks(width))
        .enumerate()
        .for_each_init(
            || (fft.scratch(), Vec::new(), vec![0.0f64; width]),
            |(s, u_hat, acc), (y, ((acq, exp), src))| {
                // One photon stream per row: the result does not depend on the thread count.
                let mut rng = chunk_rng(cfg.seed, stream_base + y as u64);
                mirror_into(src, &mut s.real);
                fft.forward(s);
                u_hat.clone_from(&s.spectrum);
                // Noiseless expected observation ê = û α̂(vξ).
                for ((z, u), hk) in s.spectrum.iter_mut().zip(u_hat.iter()).zip(&h) {
                    *z = u * hk;
                }
                fft.inverse(s);
                for (e, &r) in exp.iter_mut().zip(&s.real) {
                    *e = r as f32;
                }
                match cfg.kind {
                    ShutterKind::Analog => {
                        for (a, &r) in acq.iter_mut().zip(&s.real) {
                            *a = (poisson(lambda2 * r, &mut rng) / lambda2) as f32;
                        }
                    }
                    ShutterKind::Numerical => {
                        acc.iter_mut().for_each(|v| *v = 0.0);
                        for (value, t) in &groups {
                            for ((z, u), tk) in s.spectrum.iter_mut().zip(u_hat.iter()).zip(t) {
                                *z = u * tk;
                            }
                            fft.inverse(s);
                            for (a, &r) in acc.iter_mut().zip(&s.real) {
                                *a += value * poisson(lambda2 * r, &mut rng);
                            }
                        }
                        for (a, &v) in acq.iter_mut().zip(acc.iter()) {
                            *a = (v / lambda2) as f32;
                        }
                    }
                }
            },
        );
    Ok((acquired, expected))
}

fn crop_columns(plane: &[f32], width: usize, margin: usize) -> Vec<f32> {
    plane
        .chunks(width)
        .flat_map(|row| row[margin..width - margin].iter().copied())
        .collect()
}

/// An acquisition without restoration ([`acquire`]).
#[derive(Clone, Debug)]
pub struct Acquisition {
    /// The noisy observation, full size, in landscape units (photon counts / λ²).
    pub acquired: Image,
    /// The noiseless expected observation, full size, same units.
    pub expected: Image,
}

/// Simulates the acquisition of `u` alone, with any code: the photon counts of
/// [`simulate`] (same model, same seeds, so `acquire(u, cfg).acquired ==
/// simulate(u, cfg)?.acquired` whenever `simulate` accepts `cfg`), without the deconvolution
/// and hence without its requirements: the code need not be invertible (the accumulation
/// code, a long exposure, is the companion image of the two-image scheme of ch. VIII §4,
/// whose spectrum's zeros reveal the velocity), nor the image wide enough for the margins.
/// `boundary`, `filter`, `margin` and `interior` are ignored; the velocity must be non-zero,
/// the slot blur `|v|Δt` below 2 pixels and an analog shutter's gains in [0, 1].
pub fn acquire(u: &Image, cfg: &SimulationConfig) -> Result<Acquisition> {
    u.check_finite()?;
    check_velocity(cfg.velocity)?;
    check_slot_blur(cfg.velocity, cfg.code.dt())?;
    if !(cfg.snr.is_finite() && cfg.snr > 0.0) {
        return Err(FlutterError::param(
            "snr",
            format!("{}: must be a positive number", cfg.snr),
        ));
    }
    if cfg.kind == ShutterKind::Analog {
        check_analog(&cfg.code)?;
    }
    let rows_image = match cfg.direction {
        Direction::Rows => u.clone(),
        Direction::Columns => u.transpose(),
    };
    let (w, h) = (rows_image.width(), rows_image.height());
    if w < 2 {
        return Err(FlutterError::param(
            "input",
            format!("the image is {w} pixel(s) along the blur: at least 2 are needed"),
        ));
    }
    let mut acquired = Vec::new();
    let mut expected = Vec::new();
    for (c, plane) in rows_image.planes().iter().enumerate() {
        let (acq, exp) = acquire_plane(plane, w, cfg, (c * h) as u64)?;
        acquired.push(acq);
        expected.push(exp);
    }
    let orient = |img: Image| match cfg.direction {
        Direction::Rows => img,
        Direction::Columns => img.transpose(),
    };
    Ok(Acquisition {
        acquired: orient(Image::new(w, h, acquired)?),
        expected: orient(Image::new(w, h, expected)?),
    })
}

/// Runs the simulation of `cfg` on the landscape `u` (grey or colour; channels independent).
pub fn simulate(u: &Image, cfg: &SimulationConfig) -> Result<Simulation> {
    u.check_finite()?;
    let (margin, interior) = cfg.validate(u.width(), u.height())?;
    cfg.check_photon_scale(f64::from(u.min_max().1))?;
    // Work along rows; a column blur is a row blur of the transposed image.
    let rows_image = match cfg.direction {
        Direction::Rows => u.clone(),
        Direction::Columns => u.transpose(),
    };
    let (w, h) = (rows_image.width(), rows_image.height());
    let inner = w - 2 * margin;
    let mut acquired = Vec::new();
    let mut expected = Vec::new();
    let mut restored = Vec::new();
    let mut restored_noiseless = Vec::new();
    let mut truth = Vec::new();
    // Least squares explains every observed pixel; one plan serves every plane and both the
    // noisy and the noiseless acquisitions.
    let lsq = match cfg.boundary {
        Boundary::Lsq => Some(LsqPlan::new(
            &cfg.code,
            cfg.velocity,
            w,
            margin,
            cfg.filter,
        )?),
        Boundary::Mirror => None,
    };
    for (c, plane) in rows_image.planes().iter().enumerate() {
        let (acq, exp) = acquire_plane(plane, w, cfg, (c * h) as u64)?;
        let obs = crop_columns(&acq, w, margin);
        let obs0 = crop_columns(&exp, w, margin);
        let restore = |full: &[f32], cropped: &[f32]| match &lsq {
            Some(plan) => plan.restore(full),
            // Mirror needs the periodic-safe window.
            None => deconvolve_rows(
                cropped,
                inner,
                &cfg.code,
                cfg.velocity,
                cfg.filter,
                cfg.boundary,
            ),
        };
        restored.push(restore(&acq, &obs)?);
        restored_noiseless.push(restore(&exp, &obs0)?);
        truth.push(crop_columns(plane, w, margin));
        acquired.push(acq);
        expected.push(exp);
    }
    let orient = |img: Image| match cfg.direction {
        Direction::Rows => img,
        Direction::Columns => img.transpose(),
    };
    Ok(Simulation {
        acquired: orient(Image::new(w, h, acquired)?),
        expected: orient(Image::new(w, h, expected)?),
        restored: orient(Image::new(inner, h, restored)?),
        restored_noiseless: orient(Image::new(inner, h, restored_noiseless)?),
        truth: orient(Image::new(inner, h, truth)?),
        margin,
        interior,
    })
}

/// Measures a simulation against the truth and the theory.
pub fn evaluate(sim: &Simulation, cfg: &SimulationConfig) -> Result<SimulationMetrics> {
    let inner = |img: &Image| -> Result<Image> {
        let b = sim.interior;
        Ok(match cfg.direction {
            Direction::Rows => img.crop(b, 0, img.width() - 2 * b, img.height())?,
            Direction::Columns => img.crop(0, b, img.width(), img.height() - 2 * b)?,
        })
    };
    let (truth, restored, noiseless) = (
        inner(&sim.truth)?,
        inner(&sim.restored)?,
        inner(&sim.restored_noiseless)?,
    );
    let m = metrics::compare(&truth, &restored, 0, 255.0)?;
    let noise_rmse = metrics::rmse(&noiseless, &restored, 0)?;
    let bias_rmse = metrics::rmse(&truth, &noiseless, 0)?;
    // Per channel from that channel's mean, then averaged like the measured RMSE. The mean is
    // the landscape's mean on the measured interior.
    let mut predicted = 0.0;
    for c in 0..sim.truth.channels() {
        predicted += predicted_rmse(&cfg.code, cfg.velocity, cfg.kind, cfg.snr, truth.mean(c))?;
    }
    Ok(SimulationMetrics {
        rmse: m.rmse,
        psnr: m.psnr,
        rmse_ci: m.rmse_ci,
        psnr_ci: m.psnr_ci,
        predicted_rmse: predicted / truth.channels() as f64,
        noise_rmse,
        bias_rmse,
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::code::BuiltinCode;
    use photonlab_core::io::{read_image, write_image};
    use photonlab_core::SampleFormat;
    use std::path::PathBuf;

    fn root() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
    }

    fn asset(name: &str) -> Image {
        read_image(&root().join("assets/images").join(name))
            .unwrap()
            .image
    }

    fn config(code: Code, velocity: f64, kind: ShutterKind, seed: u64) -> SimulationConfig {
        SimulationConfig {
            code,
            velocity,
            kind,
            snr: 100.0,
            seed,
            direction: Direction::Rows,
            boundary: Boundary::Mirror,
            filter: Filter::Inverse,
            margin: None,
            interior: None,
        }
    }

    fn builtin(name: &str) -> Code {
        BuiltinCode::from_name(name).unwrap().code(1.0).unwrap()
    }

    #[test]
    fn periodic_deconvolution_of_the_expected_image_returns_the_input() {
        let u = asset("camera.png").crop(100, 100, 200, 64).unwrap();
        for (name, v) in [
            ("agrawal", 1.0),
            ("random", 0.7),
            ("mip", 1.3),
            ("sinc", 1.0),
        ] {
            let cfg = config(builtin(name), v, ShutterKind::Numerical, 0);
            let (_, expected) = acquire_plane(u.plane(0), 200, &cfg, 0).unwrap();
            // The acquisition is the periodic blur of the mirror-extended rows, cropped back...
            let mut ext = vec![0.0f32; 400 * 64];
            for (row, src) in ext.chunks_mut(400).zip(u.plane(0).chunks(200)) {
                let mut tmp = vec![0.0f64; 400];
                mirror_into(src, &mut tmp);
                row.iter_mut().zip(&tmp).for_each(|(d, &t)| *d = t as f32);
            }
            let h = blur_transfer(&cfg.code, v, 400);
            let blurred = photonlab_core::fft::filter_rows(&ext, 400, &h).unwrap();
            for (row, e) in blurred.chunks(400).zip(expected.chunks(200)) {
                for (a, b) in row[..200].iter().zip(e) {
                    assert!((a - b).abs() < 1e-3, "{name}: {a} vs {b}");
                }
            }
        }
        // The production deconvolution undoes it. With an even kernel (the snapshot's box,
        // centred) the blur of a mirror-symmetric row is mirror-symmetric, so the mirror
        // boundary of `deconvolve_rows` is exact on the uncropped acquisition: it must give
        // the scene back. (For the other codes `deconvolve_rows` is checked against a dense
        // circulant solve in `deconvolve::tests`.)
        for v in [0.7, 1.0, 1.3] {
            let cfg = config(builtin("snapshot"), v, ShutterKind::Numerical, 0);
            let (_, expected) = acquire_plane(u.plane(0), 200, &cfg, 0).unwrap();
            let back = deconvolve_rows(
                &expected,
                200,
                &cfg.code,
                v,
                Filter::Inverse,
                Boundary::Mirror,
            )
            .unwrap();
            let err = back
                .iter()
                .zip(u.plane(0))
                .map(|(a, b)| (a - b).abs())
                .fold(0.0f32, f32::max);
            assert!(err < 1e-4 * 255.0, "snapshot v={v}: max error {err}");
            // Not trivially: the acquisition is blurred (a box of v pixels).
            let blur = expected
                .iter()
                .zip(u.plane(0))
                .map(|(a, b)| (a - b).abs())
                .fold(0.0f32, f32::max);
            assert!(
                blur > 1.0,
                "snapshot v={v}: blur changes the image by only {blur}"
            );
        }
    }

    #[test]
    fn expected_image_matches_golden() {
        // Deterministic part of the simulator: the noiseless expected observation.
        let u = asset("camera.png").crop(200, 150, 96, 48).unwrap();
        let cfg = config(builtin("agrawal"), 1.0, ShutterKind::Numerical, 0);
        let (_, expected) = acquire_plane(u.plane(0), 96, &cfg, 0).unwrap();
        let got = Image::grey(96, 48, expected).unwrap();
        let path = root().join("crates/photonlab-flutter/tests/golden/expected_agrawal_v1.tiff");
        // `REGENERATE_FLUTTER_GOLDEN=1 cargo test -p photonlab-flutter --release golden`
        // rewrites the file after an intended change, and fails so that a regenerating run can
        // never pass (in CI or anywhere): rerun without the variable, review, commit.
        if std::env::var_os("REGENERATE_FLUTTER_GOLDEN").is_some() {
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            write_image(&path, &got, SampleFormat::F32).unwrap();
            panic!(
                "regenerated {}; rerun without REGENERATE_FLUTTER_GOLDEN",
                path.display()
            );
        }
        let loaded = read_image(&path).unwrap();
        assert_eq!(loaded.format, SampleFormat::F32);
        let golden = loaded.image;
        assert_eq!(
            (golden.width(), golden.height(), golden.channels()),
            (got.width(), got.height(), got.channels()),
            "the golden image has another size"
        );
        let err = metrics::rmse(&golden, &got, 0).unwrap();
        assert!(
            err < 1e-4,
            "expected observation drifted from the golden image: rmse {err}"
        );
        // The expected observation integrates u over 26 open slots: its mean is 26 × mean(u)
        // (DC gain α̂(0) = ΔtΣα_k), up to what the mirrored scene brings in at the edges.
        assert!((got.mean(0) - 26.0 * u.mean(0)).abs() < 2e-2 * 26.0 * u.mean(0));
    }

    /// Every (code, shutter, velocity) of the theory test: each invertible built-in code at
    /// v ∈ {0.5, 1, 1.5}, numerical, and analog where its gains lie in [0, 1]. Pinned, so that
    /// a case that silently drops out (a code that stops being invertible, an analog check
    /// that starts refusing) fails the test instead of shrinking it.
    /// Every (code, shutter, velocity) of the theory test: each invertible built-in code at
    /// v ∈ {0.5, 1, 1.5}, numerical, and analog where its gains lie in [0, 1] (the
    /// accumulation code is invertible at none of them). Pinned, so that a case that silently
    /// drops out (a code that stops being invertible, an analog check that starts refusing)
    /// fails the test instead of shrinking it.
    const THEORY_CASES: [(&str, ShutterKind, f64); 24] = [
        ("snapshot", ShutterKind::Numerical, 0.5),
        ("snapshot", ShutterKind::Numerical, 1.0),
        ("snapshot", ShutterKind::Numerical, 1.5),
        ("snapshot", ShutterKind::Analog, 0.5),
        ("snapshot", ShutterKind::Analog, 1.0),
        ("snapshot", ShutterKind::Analog, 1.5),
        ("agrawal", ShutterKind::Numerical, 0.5),
        ("agrawal", ShutterKind::Numerical, 1.0),
        ("agrawal", ShutterKind::Numerical, 1.5),
        ("agrawal", ShutterKind::Analog, 0.5),
        ("agrawal", ShutterKind::Analog, 1.0),
        ("agrawal", ShutterKind::Analog, 1.5),
        ("random", ShutterKind::Numerical, 0.5),
        ("random", ShutterKind::Numerical, 1.0),
        ("random", ShutterKind::Numerical, 1.5),
        ("mip", ShutterKind::Numerical, 0.5),
        ("mip", ShutterKind::Numerical, 1.0),
        ("mip", ShutterKind::Numerical, 1.5),
        ("sinc", ShutterKind::Numerical, 0.5),
        ("sinc", ShutterKind::Numerical, 1.0),
        ("sinc", ShutterKind::Numerical, 1.5),
        ("mip-ideal", ShutterKind::Numerical, 0.5),
        ("mip-ideal", ShutterKind::Numerical, 1.0),
        ("mip-ideal", ShutterKind::Numerical, 1.5),
    ];

    /// The invertible, realisable (code, shutter, velocity) cases, in the order of
    /// [`BuiltinCode::ALL`].
    fn theory_cases() -> Vec<(&'static str, ShutterKind, f64)> {
        let mut cases = Vec::new();
        for code in BuiltinCode::ALL {
            let c = code.code(1.0).unwrap();
            for kind in [ShutterKind::Numerical, ShutterKind::Analog] {
                if kind == ShutterKind::Analog && check_analog(&c).is_err() {
                    continue;
                }
                for v in [0.5, 1.0, 1.5] {
                    if check_invertible(&c, v).is_ok() {
                        cases.push((code.name(), kind, v));
                    }
                }
            }
        }
        cases
    }

    /// The bands of the theory test: 128 full-width rows (the whole extent along the blur) of
    /// camera and moon.
    fn theory_images() -> [(&'static str, Image); 2] {
        let band = |name: &str| asset(name).crop(0, 0, 512, 128).unwrap();
        [("camera", band("camera.png")), ("moon", band("moon.png"))]
    }

    /// measured / predicted photon noise of one case, averaged over `seeds`.
    fn noise_ratio(
        u: &Image,
        name: &str,
        kind: ShutterKind,
        v: f64,
        boundary: Boundary,
        seeds: &[u64],
    ) -> f64 {
        seeds
            .iter()
            .map(|&seed| {
                let mut cfg = config(builtin(name), v, kind, seed);
                cfg.boundary = boundary;
                let sim = simulate(u, &cfg).unwrap();
                let m = evaluate(&sim, &cfg).unwrap();
                m.noise_rmse / m.predicted_rmse
            })
            .sum::<f64>()
            / seeds.len() as f64
    }

    #[test]
    fn photon_noise_after_deconvolution_matches_the_theory() {
        // Thm III.1.3 / IV.1.2: noise_rmse within 3% of predicted_rmse in every single case,
        // each (code, shutter, velocity) of the pinned list on each image, mirror boundary,
        // the mean of seeds 1 and 2. Measured (per-seed spread ≤ 1.2%): worst 1.6%, agrawal
        // numerical v = 1.5 on camera. On the whole 512x512 camera image the codes with long
        // inverse kernels see more of the frame than the interior whose mean the prediction
        // uses: mip at v = 1.5 measures 5.5% below the prediction there.
        assert_eq!(theory_cases(), THEORY_CASES, "the list of cases changed");
        let mut worst = (0.0_f64, String::new());
        for (iname, u) in &theory_images() {
            for &(name, kind, v) in &THEORY_CASES {
                let ratio = noise_ratio(u, name, kind, v, Boundary::Mirror, &[1, 2]);
                let case = format!("{name} {kind:?} v={v} {iname}");
                if (ratio - 1.0).abs() > worst.0 {
                    worst = ((ratio - 1.0).abs(), case.clone());
                }
                assert!(
                    (ratio - 1.0).abs() < 0.03,
                    "{case}: measured/predicted = {ratio:.4}"
                );
            }
        }
        eprintln!(
            "worst |measured/predicted - 1| = {:.4} ({})",
            worst.0, worst.1
        );
    }

    #[test]
    fn least_squares_photon_noise_matches_the_theory() {
        // The least-squares boundary restores the window with the inverse filter's noise too
        // (one seed, camera band). The 51-value mip code, nearly singular (min |α̂| = 0.018 at
        // v = 1), was excluded here; the 52-tap `mip` (min |α̂| = 0.34) is not, and its lsq
        // noise is 0.5% below the theory on camera at v = 1 (`simulate --json`).
        let [(_, camera), _] = theory_images();
        let mut worst = (0.0_f64, String::new());
        for &(name, kind, v) in &THEORY_CASES {
            let ratio = noise_ratio(&camera, name, kind, v, Boundary::Lsq, &[1]);
            let case = format!("{name} {kind:?} v={v}");
            if (ratio - 1.0).abs() > worst.0 {
                worst = ((ratio - 1.0).abs(), case.clone());
            }
            assert!(
                (ratio - 1.0).abs() < 0.03,
                "{case}: measured/predicted = {ratio:.4}"
            );
        }
        eprintln!(
            "lsq: worst |measured/predicted - 1| = {:.4} ({})",
            worst.0, worst.1
        );
    }

    #[test]
    fn least_squares_boundary_has_a_much_smaller_bias_than_mirror() {
        let u = asset("camera.png").crop(0, 200, 512, 64).unwrap();
        for (name, v) in [
            ("agrawal", 1.0),
            ("agrawal", 0.5),
            ("random", 1.0),
            ("mip", 1.0),
        ] {
            let mut bias = [0.0; 2];
            for (i, b) in [Boundary::Mirror, Boundary::Lsq].into_iter().enumerate() {
                let mut cfg = config(builtin(name), v, ShutterKind::Numerical, 5);
                cfg.boundary = b;
                cfg.interior = Some(16);
                let sim = simulate(&u, &cfg).unwrap();
                bias[i] = evaluate(&sim, &cfg).unwrap().bias_rmse;
            }
            // Least squares on every observed pixel vs mirror on the cropped window, same
            // interior margin (16 px). Measured: Agrawal v=1 7.76 → 1.37, v=0.5 2.79 → 0.45,
            // mip 1.87 → 0.23; the random code only 2.73 → 1.46, hence its own bound. (For the
            // symmetric sinc code the mirror extension is already exact: both ≈ 0.)
            let factor = if name == "random" { 1.5 } else { 3.0 };
            assert!(
                bias[1] * factor < bias[0],
                "{name} v={v}: mirror bias {:.3}, lsq bias {:.3}",
                bias[0],
                bias[1]
            );
        }
    }

    /// Runs `f` on a rayon pool of exactly `threads` workers.
    fn on_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(f)
    }

    #[test]
    fn identical_at_any_thread_count_and_column_direction_is_the_transpose() {
        // Explicit pools of 1, 2 and 3 workers (not the machine's default, which is 1 on a
        // one-core runner): numerical and analog shutters, mirror and least-squares boundaries.
        let u = asset("camera.png").crop(64, 64, 240, 200).unwrap();
        let mut cases = Vec::new();
        for (name, kind, boundary) in [
            ("random", ShutterKind::Numerical, Boundary::Mirror),
            ("agrawal", ShutterKind::Analog, Boundary::Mirror),
            ("agrawal", ShutterKind::Numerical, Boundary::Lsq),
            ("mip", ShutterKind::Numerical, Boundary::Lsq),
        ] {
            let mut cfg = config(builtin(name), 0.8, kind, 9);
            cfg.boundary = boundary;
            cases.push(cfg);
        }
        for cfg in &cases {
            let runs: Vec<Simulation> = [1, 2, 3]
                .into_iter()
                .map(|t| on_threads(t, || simulate(&u, cfg).unwrap()))
                .collect();
            for r in &runs[1..] {
                assert_eq!(
                    r.acquired, runs[0].acquired,
                    "{:?} {:?}",
                    cfg.kind, cfg.boundary
                );
                assert_eq!(
                    r.restored, runs[0].restored,
                    "{:?} {:?}",
                    cfg.kind, cfg.boundary
                );
                assert_eq!(r.restored_noiseless, runs[0].restored_noiseless);
            }
            let m: Vec<SimulationMetrics> =
                runs.iter().map(|r| evaluate(r, cfg).unwrap()).collect();
            assert!(m.iter().all(|x| x.rmse.to_bits() == m[0].rmse.to_bits()));
        }
        let cfg = &cases[0];
        let a = on_threads(1, || simulate(&u, cfg).unwrap());
        let mut cols = cfg.clone();
        cols.direction = Direction::Columns;
        let t = on_threads(2, || simulate(&u.transpose(), &cols).unwrap());
        assert_eq!(t.acquired.transpose(), a.acquired);
        assert_eq!(t.restored.transpose(), a.restored);
    }

    /// `∫_{-π}^{π} ‖α‖₁ / |α̂(vξ)|² dξ` (Thm IV.1.2) by a plain midpoint sum of the
    /// definition (III.18), independent of the library's adaptive quadrature.
    fn analog_noise_by_midpoint(code: &Code, v: f64) -> f64 {
        let n = 200_000;
        let h = 2.0 * std::f64::consts::PI / n as f64;
        let l1: f64 = code.coeffs().iter().map(|a| a.abs()).sum::<f64>() * code.dt();
        (0..n)
            .map(|i| {
                let xi = -std::f64::consts::PI + (i as f64 + 0.5) * h;
                let x = v * xi * code.dt();
                let sum: Complex64 = code
                    .coeffs()
                    .iter()
                    .enumerate()
                    .map(|(k, &a)| a * Complex64::from_polar(1.0, -(k as f64) * x))
                    .sum();
                let s = if x == 0.0 {
                    1.0
                } else {
                    (x / 2.0).sin() / (x / 2.0)
                };
                let m = code.dt() * s.abs() * sum.norm();
                l1 / (m * m) * h
            })
            .sum()
    }

    #[test]
    fn colour_channels_are_independent_and_predicted_per_channel() {
        // Three different grey images as the channels (means ≈ 118, 55, 25). Blur and noise
        // act along rows and every row has its own photon stream (channel c, row y: stream
        // c·h + y), so each channel must be, bit for bit, the grey simulation of the three
        // images stacked vertically, rows c·h..(c+1)·h: any mixing of channels, or a stream
        // shared between them, breaks the equality.
        let (w, h) = (512usize, 40usize);
        let planes: Vec<Vec<f32>> = [
            ("camera.png", 1.0f32),
            ("moon.png", 0.5),
            ("brick.png", 0.2),
        ]
        .iter()
        .map(|&(name, k)| {
            let g = asset(name).to_grey().crop(0, 100, w, h).unwrap();
            g.plane(0).iter().map(|v| v * k).collect()
        })
        .collect();
        let colour = Image::new(w, h, planes.clone()).unwrap();
        let stacked = Image::grey(w, 3 * h, planes.concat()).unwrap();
        for kind in [ShutterKind::Analog, ShutterKind::Numerical] {
            let cfg = config(builtin("agrawal"), 1.0, kind, 2);
            let sc = simulate(&colour, &cfg).unwrap();
            let sg = simulate(&stacked, &cfg).unwrap();
            let iw = sc.restored.width();
            for c in 0..3 {
                let rows = c * h * iw..(c + 1) * h * iw;
                assert_eq!(
                    sc.restored.plane(c),
                    &sg.restored.plane(0)[rows.clone()],
                    "{kind:?} channel {c}"
                );
                assert_eq!(
                    sc.restored_noiseless.plane(c),
                    &sg.restored_noiseless.plane(0)[rows],
                    "{kind:?} channel {c}"
                );
                let full = c * h * w..(c + 1) * h * w;
                assert_eq!(
                    sc.acquired.plane(c),
                    &sg.acquired.plane(0)[full],
                    "{kind:?} channel {c}"
                );
            }
        }
        // The prediction is per channel, from that channel's mean: Thm IV.1.2 with the noise
        // integral summed directly, sqrt(mean_c (100/K²) N / 2π), averaged over the channels.
        let cfg = config(builtin("agrawal"), 1.0, ShutterKind::Analog, 2);
        let sim = simulate(&colour, &cfg).unwrap();
        let m = evaluate(&sim, &cfg).unwrap();
        let n = analog_noise_by_midpoint(&cfg.code, 1.0);
        let b = sim.interior;
        let truth = sim.truth.crop(b, 0, sim.truth.width() - 2 * b, h).unwrap();
        let per: Vec<f64> = (0..3)
            .map(|c| {
                (truth.mean(c) * 100.0 / (100.0 * 100.0) * n / (2.0 * std::f64::consts::PI)).sqrt()
            })
            .collect();
        assert!(per[0] > 1.5 * per[1] && per[1] > 1.3 * per[2], "{per:?}");
        let mean_pred = per.iter().sum::<f64>() / 3.0;
        assert!(
            (m.predicted_rmse - mean_pred).abs() < 1e-6 * mean_pred,
            "{} vs {mean_pred}",
            m.predicted_rmse
        );
        // And each channel's measured photon noise follows its own prediction.
        for c in 0..3 {
            let crop = |img: &Image| {
                let p = Image::grey(img.width(), h, img.plane(c).to_vec()).unwrap();
                p.crop(b, 0, p.width() - 2 * b, h).unwrap()
            };
            let noise =
                metrics::rmse(&crop(&sim.restored_noiseless), &crop(&sim.restored), 0).unwrap();
            eprintln!("channel {c}: noise {noise:.4}, predicted {:.4}", per[c]);
            assert!(
                (noise / per[c] - 1.0).abs() < 0.03,
                "channel {c}: {noise} vs {}",
                per[c]
            );
        }
    }

    #[test]
    fn bad_requests_are_refused_with_reasons() {
        let u = asset("camera.png").crop(0, 0, 128, 16).unwrap();
        let mut cfg = config(builtin("agrawal"), 0.0, ShutterKind::Numerical, 0);
        assert!(simulate(&u, &cfg).is_err());
        cfg.velocity = 1.0;
        // 128 pixels cannot hold two 52-pixel margins, two interiors and a window.
        assert!(matches!(
            simulate(&u, &cfg),
            Err(FlutterError::Parameter { name: "input", .. })
        ));
        let cfg = config(builtin("accumulation"), 1.0, ShutterKind::Numerical, 0);
        assert!(matches!(
            simulate(&asset("camera.png"), &cfg),
            Err(FlutterError::NotInvertible { .. })
        ));
        let cfg = config(builtin("random"), 1.0, ShutterKind::Analog, 0);
        assert!(simulate(&asset("camera.png"), &cfg).is_err());
        let cfg = config(builtin("snapshot"), 2.5, ShutterKind::Numerical, 0);
        assert!(simulate(&asset("camera.png"), &cfg).is_err());
    }
}

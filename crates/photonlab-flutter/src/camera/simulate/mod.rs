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

use crate::camera::deconvolve::{
    blur_transfer, centred_transfer, centring, check_invertible, deconvolve_rows, min_margin,
    Boundary, Filter, LsqPlan,
};
use crate::code::spectrum::{alpha_hat, check_slot_blur, check_velocity};
use crate::code::Code;
use crate::error::{FlutterError, Result};
use crate::theory::snr::{check_analog, noise_integral, ShutterKind};
use num_complex::Complex64;
use photonlab_core::fft::Fft1d;
use photonlab_core::metrics;
use photonlab_core::poisson::{chunk_rng, poisson};
use photonlab_core::Image;
use rayon::prelude::*;

// The shared direction type, kept at its historical path `simulate::Direction`.
pub use crate::camera::direction::Direction;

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

impl Simulation {
    /// `restored − truth` on the restored window: the total error of the restoration, photon
    /// noise plus boundary bias ([`SimulationMetrics::noise_rmse`], [`SimulationMetrics::bias_rmse`]).
    ///
    /// ```
    /// use photonlab_core::Image;
    /// use photonlab_flutter::simulate::{simulate, SimulationConfig};
    /// use photonlab_flutter::BuiltinCode;
    /// let scene = Image::constant(224, 4, 100.0)?;
    /// let cfg = SimulationConfig::new(BuiltinCode::Agrawal.code(1.0)?, 1.0).with_seed(1);
    /// let sim = simulate(&scene, &cfg)?;
    /// let r = sim.residual()?;
    /// assert_eq!((r.width(), r.height()), (sim.restored.width(), 4));
    /// assert_eq!(r.plane(0)[5], sim.restored.plane(0)[5] - 100.0);
    /// # Ok::<(), photonlab_flutter::FlutterError>(())
    /// ```
    pub fn residual(&self) -> Result<Image> {
        Ok(Image::new(
            self.restored.width(),
            self.restored.height(),
            self.restored
                .planes()
                .iter()
                .zip(self.truth.planes())
                .map(|(r, t)| r.iter().zip(t).map(|(a, b)| a - b).collect())
                .collect(),
        )?)
    }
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
    ///
    /// ```
    /// use photonlab_flutter::simulate::SimulationConfig;
    /// use photonlab_flutter::BuiltinCode;
    /// use photonlab_flutter::ShutterKind;
    /// let base = SimulationConfig::new(BuiltinCode::Agrawal.code(1.0)?, 1.0);
    /// assert_ne!(base.kind, ShutterKind::Analog);
    /// let cfg = base.clone().with_kind(ShutterKind::Analog);
    /// assert_eq!(cfg.kind, ShutterKind::Analog);
    /// assert_eq!((cfg.velocity, &cfg.code), (base.velocity, &base.code)); // the rest is kept
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn with_kind(mut self, kind: ShutterKind) -> Self {
        self.kind = kind;
        self
    }

    /// The same configuration with the SNR `snr`.
    ///
    /// ```
    /// use photonlab_flutter::simulate::SimulationConfig;
    /// use photonlab_flutter::BuiltinCode;
    /// let base = SimulationConfig::new(BuiltinCode::Agrawal.code(1.0)?, 1.0);
    /// assert_ne!(base.snr, 25.0);
    /// let cfg = base.clone().with_snr(25.0);
    /// assert_eq!(cfg.snr, 25.0);
    /// assert_eq!((cfg.velocity, &cfg.code), (base.velocity, &base.code)); // the rest is kept
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn with_snr(mut self, snr: f64) -> Self {
        self.snr = snr;
        self
    }

    /// The same configuration with the noise seed `seed`.
    ///
    /// ```
    /// use photonlab_flutter::simulate::SimulationConfig;
    /// use photonlab_flutter::BuiltinCode;
    /// let base = SimulationConfig::new(BuiltinCode::Agrawal.code(1.0)?, 1.0);
    /// assert_ne!(base.seed, 42);
    /// let cfg = base.clone().with_seed(42);
    /// assert_eq!(cfg.seed, 42);
    /// assert_eq!((cfg.velocity, &cfg.code), (base.velocity, &base.code)); // the rest is kept
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// The same configuration with the blur `direction`.
    ///
    /// ```
    /// use photonlab_flutter::simulate::SimulationConfig;
    /// use photonlab_flutter::BuiltinCode;
    /// use photonlab_flutter::Direction;
    /// let base = SimulationConfig::new(BuiltinCode::Agrawal.code(1.0)?, 1.0);
    /// assert_ne!(base.direction, Direction::Columns);
    /// let cfg = base.clone().with_direction(Direction::Columns);
    /// assert_eq!(cfg.direction, Direction::Columns);
    /// assert_eq!((cfg.velocity, &cfg.code), (base.velocity, &base.code)); // the rest is kept
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn with_direction(mut self, direction: Direction) -> Self {
        self.direction = direction;
        self
    }

    /// The same configuration with the deconvolution `boundary`.
    ///
    /// ```
    /// use photonlab_flutter::simulate::SimulationConfig;
    /// use photonlab_flutter::BuiltinCode;
    /// use photonlab_flutter::deconvolve::Boundary;
    /// let base = SimulationConfig::new(BuiltinCode::Agrawal.code(1.0)?, 1.0);
    /// assert_ne!(base.boundary, Boundary::Mirror);
    /// let cfg = base.clone().with_boundary(Boundary::Mirror);
    /// assert_eq!(cfg.boundary, Boundary::Mirror);
    /// assert_eq!((cfg.velocity, &cfg.code), (base.velocity, &base.code)); // the rest is kept
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn with_boundary(mut self, boundary: Boundary) -> Self {
        self.boundary = boundary;
        self
    }

    /// The same configuration with the restoration `filter`.
    ///
    /// ```
    /// use photonlab_flutter::simulate::SimulationConfig;
    /// use photonlab_flutter::BuiltinCode;
    /// use photonlab_flutter::deconvolve::Filter;
    /// let base = SimulationConfig::new(BuiltinCode::Agrawal.code(1.0)?, 1.0);
    /// assert_ne!(base.filter, Filter::Wiener(0.01));
    /// let cfg = base.clone().with_filter(Filter::Wiener(0.01));
    /// assert_eq!(cfg.filter, Filter::Wiener(0.01));
    /// assert_eq!((cfg.velocity, &cfg.code), (base.velocity, &base.code)); // the rest is kept
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn with_filter(mut self, filter: Filter) -> Self {
        self.filter = filter;
        self
    }

    /// Checks the configuration against an image size; returns the margin and the interior
    /// border to use.
    ///
    /// ```
    /// use photonlab_flutter::simulate::SimulationConfig;
    /// use photonlab_flutter::BuiltinCode;
    /// // Agrawal at v = 1: a 52-pixel margin, as much again inside, and 8 pixels to restore.
    /// let cfg = SimulationConfig::new(BuiltinCode::Agrawal.code(1.0)?, 1.0);
    /// assert_eq!(cfg.validate(216, 4)?, (52, 52));
    /// assert!(cfg.validate(215, 4).is_err());
    /// let mut wide = cfg.clone();
    /// wide.margin = Some(60);
    /// assert_eq!(wide.validate(256, 4)?, (60, 60));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn validate(&self, width: usize, height: usize) -> Result<(usize, usize)> {
        check_velocity(self.velocity)?;
        check_slot_blur(self.velocity, self.code.dt())?;
        if !(self.snr.is_finite() && self.snr >= MIN_SNR) {
            return Err(FlutterError::param(
                "snr",
                format!("{}: use an SNR of at least {MIN_SNR:e}", self.snr),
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
    ///
    /// ```
    /// use photonlab_flutter::simulate::{photons_per_unit, SimulationConfig, MAX_EXPECTED_PHOTONS};
    /// use photonlab_flutter::BuiltinCode;
    /// // Open for 52 time units.
    /// let cfg = SimulationConfig::new(BuiltinCode::Agrawal.code(1.0)?, 1.0);
    /// assert!(cfg.check_photon_scale(255.0).is_ok());
    /// let limit = MAX_EXPECTED_PHOTONS / (photons_per_unit(cfg.snr) * 52.0);
    /// assert!(cfg.check_photon_scale(0.99 * limit).is_ok());
    /// assert!(cfg.check_photon_scale(1.01 * limit).is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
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

/// The least `snr` the simulator accepts. The acquisition is the photon count divided by the
/// photon scale λ² = K²/100 (so that it reads like the landscape), stored in f32: at K = 1e-6
/// one photon is 1e14 grey levels, which the inverse filter's gains (up to ~1e9 on an
/// invertible band) keep inside f32. `snr` = 1e-300 made λ² underflow to 0 and the
/// acquisition 0/0, which was then reported as a NaN in the scene.
pub const MIN_SNR: f64 = 1e-6;

/// The largest mean photon count of one pixel over the whole exposure that the simulator
/// accepts: the acquired image is stored as `f32`, whose rounding (2⁻²⁴ relative) stays below
/// 6% of the Poisson standard deviation up to there; rand_distr's exact sampler reaches 1.8e19.
pub const MAX_EXPECTED_PHOTONS: f64 = 1e12;

/// The photon scale λ² = K²/100 of `--snr K`.
///
/// ```
/// use photonlab_flutter::simulate::photons_per_unit;
/// assert_eq!(photons_per_unit(100.0), 100.0);
/// assert_eq!(photons_per_unit(50.0), 25.0);
/// ```
pub fn photons_per_unit(snr: f64) -> f64 {
    snr * snr / 100.0
}

/// The theory's RMSE of the restored image for a landscape of mean `mean_u`: by Parseval and
/// Poisson summation the pixel-averaged variance is
/// `mean(u) (100/K²) (1/2π) ∫_{-π}^{π} ‖α‖²/|α̂(vξ)|² dξ` (‖α‖₂² numerical, ‖α‖₁ analog).
///
/// ```
/// use photonlab_flutter::simulate::predicted_rmse;
/// use photonlab_flutter::{Code, ShutterKind};
/// // The snapshot of one pixel of blur: N/2π = 2 ln 2; SNR 100 at grey 100 gives λ² = 100
/// // photons per grey level, so a landscape of mean 100 has RMSE √(2 ln 2) (Thm III.1.3).
/// let snap = Code::new(vec![1.0], 1.0)?;
/// let r = predicted_rmse(&snap, 1.0, ShutterKind::Numerical, 100.0, 100.0)?;
/// assert!((r - (2.0 * 2f64.ln()).sqrt()).abs() < 1e-8);
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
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
///
/// ```
/// use photonlab_core::Image;
/// use photonlab_flutter::simulate::{acquire, simulate, SimulationConfig};
/// use photonlab_flutter::BuiltinCode;
/// // The accumulation code cannot be deconvolved, but it can be acquired.
/// let scene = Image::grey(64, 2, (0..128).map(|i| 50.0 + (i % 4) as f32).collect())?;
/// let acc = SimulationConfig::new(BuiltinCode::Accumulation.code(1.0)?, 1.0);
/// assert!(simulate(&scene, &acc).is_err());
/// let a = acquire(&scene, &acc)?;
/// assert_eq!((a.acquired.width(), a.expected.height()), (64, 2));
/// // Same model and seeds as `simulate`.
/// let cfg = SimulationConfig::new(BuiltinCode::Agrawal.code(1.0)?, 1.0).with_seed(2);
/// let wide = Image::grey(224, 2, (0..448).map(|i| 50.0 + (i % 4) as f32).collect())?;
/// assert_eq!(acquire(&wide, &cfg)?.acquired, simulate(&wide, &cfg)?.acquired);
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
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
///
/// ```
/// use photonlab_core::Image;
/// use photonlab_flutter::simulate::{simulate, SimulationConfig};
/// use photonlab_flutter::{BuiltinCode, Direction};
/// let scene = Image::grey(8, 224, (0..8 * 224).map(|i| (i % 13) as f32 * 10.0).collect())?;
/// let code = BuiltinCode::Agrawal.code(1.0)?;
/// let cfg = SimulationConfig::new(code, 1.0).with_direction(Direction::Columns);
/// let sim = simulate(&scene, &cfg)?;
/// // Vertical blur: the valid window loses the margin at the top and the bottom.
/// assert_eq!(sim.restored.height(), 224 - 2 * sim.margin);
/// assert_eq!(sim.truth.plane(0), &scene.plane(0)[8 * sim.margin..8 * (224 - sim.margin)]);
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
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
///
/// ```
/// use photonlab_core::Image;
/// use photonlab_flutter::simulate::{evaluate, simulate, SimulationConfig};
/// use photonlab_flutter::BuiltinCode;
/// let scene = Image::constant(256, 16, 100.0)?;
/// let cfg = SimulationConfig::new(BuiltinCode::Agrawal.code(1.0)?, 1.0);
/// let m = evaluate(&simulate(&scene, &cfg)?, &cfg)?;
/// // A flat landscape has no boundary bias to speak of: the error is the photon noise, which
/// // the theory predicts (Thm III.1.3) to within the sampling error of 16 rows.
/// assert!(m.bias_rmse < 0.1 * m.noise_rmse);
/// assert!((m.noise_rmse / m.predicted_rmse - 1.0).abs() < 0.25);
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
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

mod runs;
pub use runs::{simulate_runs, RunStatistics, MAX_RUNS};

#[allow(clippy::unwrap_used)]
#[cfg(test)]
mod tests;

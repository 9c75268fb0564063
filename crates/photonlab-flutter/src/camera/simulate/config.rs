//! What defines one simulation (code, velocity, shutter, photon level, boundary, filter,
//! margins), its images and its error figures, and the theory's prediction of its noise
//! (Thm III.1.3, IV.1.2; thesis VIII §1.4–§1.7).

use crate::camera::deconvolve::{check_invertible, min_margin, Boundary, Filter};
use crate::camera::direction::Direction;
use crate::code::spectrum::{check_slot_blur, check_velocity};
use crate::code::Code;
use crate::error::{FlutterError, Result};
use crate::theory::snr::{check_analog, noise_integral, ShutterKind};
use photonlab_core::Image;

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
    /// Further pixels excluded on each side along the blur direction by `evaluate`.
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
/// invertible band) keep inside f32; far below it λ² underflows to 0 and the acquisition
/// would be 0/0.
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

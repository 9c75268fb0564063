//! Raw thermal counts to object temperatures (and back) with the FLIR radiometric model.
//!
//! A FLIR camera stores, per pixel, a count `S` proportional to the radiance reaching the
//! detector. The camera-info record of the file ([`crate::io::flir_meta`]) carries the
//! calibration of that count against a black body (Planck constants R1, R2, B, F, O) and the
//! object parameters of the measurement (emissivity, distance, reflected, atmospheric and
//! IR-window temperatures, humidity, window transmission, atmospheric transmission constants).
//!
//! The model below is the published FLIR radiometric chain, as documented with ExifTool's
//! FLIR tags (the Planck tags "are variables used in the temperature calculation", ExifTool
//! FLIR CameraInfo tag table and the forum thread it cites, topic 4898) and implemented by
//! Thermimage (`raw2temp`) and flirpy (`raw2temp`), after Minkina & Dudzik, *Infrared
//! Thermography: Errors and Uncertainties* (Wiley 2009). It is written here from the equations
//! (see `docs/formats.md`), temperatures in kelvin wherever they enter an exponential:
//!
//! 1. water vapour of the air, `h = RH · exp(1.5587 + 0.06939 t − 0.00027816 t² + 0.00000068455 t³)`
//!    with `t` the atmospheric temperature in °C and `RH` the relative humidity as a fraction;
//! 2. transmission of the atmosphere over half the path (the window is taken at mid-distance),
//!    `τ = X exp(−√(d/2) (α1 + β1 √h)) + (1 − X) exp(−√(d/2) (α2 + β2 √h))`;
//! 3. the count of a black body at `T`, `W(T) = R1 / (R2 (exp(B / T) − F)) − O`;
//! 4. the object's own count, removing what the object reflects, what the two halves of the
//!    atmosphere and the window emit (the window's reflection is taken as 0):
//!    `S_obj = S / (E τ τ_w τ) − (1−E)/E W(T_refl) − (1−τ)/(E τ) W(T_atm)
//!    − (1−τ_w)/(E τ τ_w) W(T_w) − (1−τ)/(E τ τ_w τ) W(T_atm)`;
//! 5. the temperature, the inverse of 3: `T = B / ln(R1 / (R2 (S_obj + O)) + F)`.
//!
//! The chain is affine in `S` up to step 5, so [`RadiometricModel`] folds steps 1–4 into
//! `S_obj = gain · S − offset` once per parameter set, and the inverse
//! ([`temperature_to_counts`]) is exact: `S = (W(T) + offset) / gain`.

use crate::error::{CoreError, Result};
use crate::image::Image;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// 0 °C in kelvin.
pub const ZERO_CELSIUS: f64 = 273.15;

/// The radiometric calibration and object parameters of a FLIR file (camera-info record,
/// FFF type 32). Values as stored by the camera, converted to the units given per field.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    /// Planck R1 (counts · R2 units; ExifTool `PlanckR1`).
    pub planck_r1: f64,
    /// Planck R2 (ExifTool `PlanckR2`).
    pub planck_r2: f64,
    /// Planck B, in kelvin (ExifTool `PlanckB`).
    pub planck_b: f64,
    /// Planck F, dimensionless (ExifTool `PlanckF`).
    pub planck_f: f64,
    /// Planck O, an offset in counts (ExifTool `PlanckO`).
    pub planck_o: f64,
    /// Emissivity of the object, in (0, 1].
    pub emissivity: f64,
    /// Distance from the camera to the object, in metres.
    pub object_distance: f64,
    /// Reflected apparent temperature, in °C.
    pub reflected_temperature: f64,
    /// Atmospheric temperature, in °C.
    pub atmospheric_temperature: f64,
    /// Relative humidity of the air, as a fraction in [0, 1] (0.5 = 50 %).
    pub relative_humidity: f64,
    /// Temperature of the external IR window, in °C.
    pub ir_window_temperature: f64,
    /// Transmission of the external IR window, in (0, 1] (1 = no window).
    pub ir_window_transmission: f64,
    /// Atmospheric transmission constant α1, in m^(−1/2).
    pub atmospheric_trans_alpha1: f64,
    /// Atmospheric transmission constant α2, in m^(−1/2).
    pub atmospheric_trans_alpha2: f64,
    /// Atmospheric transmission constant β1, in m^(−1/2) mmHg^(−1/2).
    pub atmospheric_trans_beta1: f64,
    /// Atmospheric transmission constant β2, in m^(−1/2) mmHg^(−1/2).
    pub atmospheric_trans_beta2: f64,
    /// Atmospheric transmission mixing constant X, dimensionless.
    pub atmospheric_trans_x: f64,
}

impl Calibration {
    /// The calibration of the bundled FLIR T420 frame (`assets/infrared/flir_t420.fff`), as read
    /// from its camera-info record: handy for examples and tests.
    ///
    /// ```
    /// let cal = photonlab_core::radiometry::Calibration::example_t420();
    /// assert_eq!(cal.planck_o, -5588.0);
    /// assert!((cal.reflected_temperature - 22.0).abs() < 1e-4);
    /// ```
    pub fn example_t420() -> Calibration {
        // The f32 values of the record, widened exactly (see the test that reads the file).
        Calibration {
            planck_r1: f64::from(16125.788_f32),
            planck_r2: f64::from(0.010_903_412_476_181_984_f32),
            planck_b: f64::from(1420.1_f32),
            planck_f: 1.0,
            planck_o: -5588.0,
            emissivity: f64::from(0.95_f32),
            object_distance: 0.0,
            reflected_temperature: f64::from(295.15_f32) - ZERO_CELSIUS,
            atmospheric_temperature: f64::from(292.15_f32) - ZERO_CELSIUS,
            relative_humidity: 0.5,
            ir_window_temperature: f64::from(293.15_f32) - ZERO_CELSIUS,
            ir_window_transmission: 1.0,
            atmospheric_trans_alpha1: f64::from(0.006_569_f32),
            atmospheric_trans_alpha2: f64::from(0.012_62_f32),
            atmospheric_trans_beta1: f64::from(-0.002_276_f32),
            atmospheric_trans_beta2: f64::from(-0.006_67_f32),
            atmospheric_trans_x: f64::from(1.9_f32),
        }
    }

    /// This calibration with the overrides of `opts` applied (object parameters only; the
    /// Planck and atmospheric constants belong to the camera and are never overridden).
    ///
    /// ```
    /// use photonlab_core::radiometry::{Calibration, TemperatureOptions};
    /// let opts = TemperatureOptions { emissivity: Some(0.8), ..Default::default() };
    /// let cal = Calibration::example_t420().with_overrides(&opts);
    /// assert_eq!(cal.emissivity, 0.8);
    /// ```
    pub fn with_overrides(&self, opts: &TemperatureOptions) -> Calibration {
        let mut c = self.clone();
        let set = |slot: &mut f64, v: Option<f64>| {
            if let Some(v) = v {
                *slot = v;
            }
        };
        set(&mut c.emissivity, opts.emissivity);
        set(&mut c.object_distance, opts.object_distance);
        set(&mut c.reflected_temperature, opts.reflected_temperature);
        set(&mut c.atmospheric_temperature, opts.atmospheric_temperature);
        set(&mut c.relative_humidity, opts.relative_humidity);
        set(&mut c.ir_window_temperature, opts.ir_window_temperature);
        set(&mut c.ir_window_transmission, opts.ir_window_transmission);
        c
    }

    /// Checks that every value is in the model's domain; errors name the field.
    ///
    /// ```
    /// use photonlab_core::radiometry::Calibration;
    /// let mut cal = Calibration::example_t420();
    /// assert!(cal.validate().is_ok());
    /// cal.emissivity = 0.0;
    /// assert!(cal.validate().unwrap_err().to_string().contains("emissivity"));
    /// ```
    pub fn validate(&self) -> Result<()> {
        let finite = [
            ("planck_r1", self.planck_r1),
            ("planck_r2", self.planck_r2),
            ("planck_b", self.planck_b),
            ("planck_f", self.planck_f),
            ("planck_o", self.planck_o),
            ("emissivity", self.emissivity),
            ("object_distance", self.object_distance),
            ("reflected_temperature", self.reflected_temperature),
            ("atmospheric_temperature", self.atmospheric_temperature),
            ("relative_humidity", self.relative_humidity),
            ("ir_window_temperature", self.ir_window_temperature),
            ("ir_window_transmission", self.ir_window_transmission),
            ("atmospheric_trans_alpha1", self.atmospheric_trans_alpha1),
            ("atmospheric_trans_alpha2", self.atmospheric_trans_alpha2),
            ("atmospheric_trans_beta1", self.atmospheric_trans_beta1),
            ("atmospheric_trans_beta2", self.atmospheric_trans_beta2),
            ("atmospheric_trans_x", self.atmospheric_trans_x),
        ];
        for (name, v) in finite {
            if !v.is_finite() {
                return Err(CoreError::param(
                    name,
                    format!("{v} is not a finite number"),
                ));
            }
        }
        for (name, v) in [
            ("planck_r1", self.planck_r1),
            ("planck_r2", self.planck_r2),
            ("planck_b", self.planck_b),
        ] {
            if v <= 0.0 {
                return Err(CoreError::param(
                    name,
                    format!("{v}: the Planck constant must be positive"),
                ));
            }
        }
        if !(self.emissivity > 0.0 && self.emissivity <= 1.0) {
            return Err(CoreError::param(
                "emissivity",
                format!("{} is outside (0, 1]", self.emissivity),
            ));
        }
        if self.object_distance < 0.0 {
            return Err(CoreError::param(
                "object_distance",
                format!("{} m is negative", self.object_distance),
            ));
        }
        if !(0.0..=1.0).contains(&self.relative_humidity) {
            return Err(CoreError::param(
                "relative_humidity",
                format!(
                    "{} is outside [0, 1]: it is a fraction (50 % is 0.5)",
                    self.relative_humidity
                ),
            ));
        }
        if !(self.ir_window_transmission > 0.0 && self.ir_window_transmission <= 1.0) {
            return Err(CoreError::param(
                "ir_window_transmission",
                format!("{} is outside (0, 1]", self.ir_window_transmission),
            ));
        }
        for (name, t) in [
            ("reflected_temperature", self.reflected_temperature),
            ("atmospheric_temperature", self.atmospheric_temperature),
            ("ir_window_temperature", self.ir_window_temperature),
        ] {
            if t <= -ZERO_CELSIUS {
                return Err(CoreError::param(
                    name,
                    format!("{t} °C is at or below absolute zero"),
                ));
            }
        }
        Ok(())
    }

    /// The count of a black body at `kelvin` (step 3 of the model):
    /// `W(T) = R1 / (R2 (exp(B / T) − F)) − O`.
    ///
    /// ```
    /// let cal = photonlab_core::radiometry::Calibration::example_t420();
    /// let w = cal.blackbody_counts(300.0);
    /// assert!((cal.blackbody_temperature(w) - 300.0).abs() < 1e-9);
    /// ```
    pub fn blackbody_counts(&self, kelvin: f64) -> f64 {
        self.planck_r1 / (self.planck_r2 * ((self.planck_b / kelvin).exp() - self.planck_f))
            - self.planck_o
    }

    /// The temperature in kelvin of a black body giving `counts` (step 5 of the model):
    /// `T = B / ln(R1 / (R2 (S + O)) + F)`; NaN where the logarithm is undefined.
    ///
    /// ```
    /// let cal = photonlab_core::radiometry::Calibration::example_t420();
    /// assert!(cal.blackbody_temperature(18000.0) > 273.15);
    /// ```
    pub fn blackbody_temperature(&self, counts: f64) -> f64 {
        let arg = self.planck_r1 / (self.planck_r2 * (counts + self.planck_o)) + self.planck_f;
        if counts + self.planck_o > 0.0 && arg > 1.0 {
            self.planck_b / arg.ln()
        } else {
            f64::NAN
        }
    }
}

/// The unit of temperatures.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum TemperatureUnit {
    /// Degrees Celsius (the default).
    #[default]
    #[serde(rename = "C")]
    Celsius,
    /// Kelvin.
    #[serde(rename = "K")]
    Kelvin,
    /// Degrees Fahrenheit.
    #[serde(rename = "F")]
    Fahrenheit,
}

impl TemperatureUnit {
    /// Converts a temperature in kelvin to this unit.
    ///
    /// ```
    /// use photonlab_core::radiometry::TemperatureUnit;
    /// assert!((TemperatureUnit::Fahrenheit.from_kelvin(373.15) - 212.0).abs() < 1e-9);
    /// ```
    pub fn from_kelvin(self, kelvin: f64) -> f64 {
        match self {
            TemperatureUnit::Kelvin => kelvin,
            TemperatureUnit::Celsius => kelvin - ZERO_CELSIUS,
            TemperatureUnit::Fahrenheit => (kelvin - ZERO_CELSIUS) * 9.0 / 5.0 + 32.0,
        }
    }

    /// Converts a temperature in this unit to kelvin.
    ///
    /// ```
    /// use photonlab_core::radiometry::TemperatureUnit;
    /// assert_eq!(TemperatureUnit::Celsius.to_kelvin(0.0), 273.15);
    /// ```
    pub fn to_kelvin(self, value: f64) -> f64 {
        match self {
            TemperatureUnit::Kelvin => value,
            TemperatureUnit::Celsius => value + ZERO_CELSIUS,
            TemperatureUnit::Fahrenheit => (value - 32.0) * 5.0 / 9.0 + ZERO_CELSIUS,
        }
    }

    /// The unit's symbol: `C`, `K` or `F`.
    ///
    /// ```
    /// assert_eq!(photonlab_core::radiometry::TemperatureUnit::Kelvin.symbol(), "K");
    /// ```
    pub fn symbol(self) -> &'static str {
        match self {
            TemperatureUnit::Celsius => "C",
            TemperatureUnit::Kelvin => "K",
            TemperatureUnit::Fahrenheit => "F",
        }
    }
}

impl std::fmt::Display for TemperatureUnit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.symbol())
    }
}

impl std::str::FromStr for TemperatureUnit {
    type Err = CoreError;

    /// Parses `C`/`K`/`F` (any case) or `celsius`/`kelvin`/`fahrenheit`.
    fn from_str(s: &str) -> Result<Self> {
        match s.to_ascii_lowercase().as_str() {
            "c" | "celsius" => Ok(TemperatureUnit::Celsius),
            "k" | "kelvin" => Ok(TemperatureUnit::Kelvin),
            "f" | "fahrenheit" => Ok(TemperatureUnit::Fahrenheit),
            _ => Err(CoreError::param(
                "unit",
                format!("{s:?}: use C (celsius), K (kelvin) or F (fahrenheit)"),
            )),
        }
    }
}

/// Overrides of the object parameters stored in the file, and the output unit.
///
/// `None` keeps the file's value. Temperatures are in °C, distances in metres, the relative
/// humidity a fraction in [0, 1].
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TemperatureOptions {
    /// Emissivity of the object, in (0, 1].
    pub emissivity: Option<f64>,
    /// Distance to the object, in metres.
    pub object_distance: Option<f64>,
    /// Reflected apparent temperature, in °C.
    pub reflected_temperature: Option<f64>,
    /// Atmospheric temperature, in °C.
    pub atmospheric_temperature: Option<f64>,
    /// Relative humidity, as a fraction in [0, 1].
    pub relative_humidity: Option<f64>,
    /// IR window temperature, in °C.
    pub ir_window_temperature: Option<f64>,
    /// IR window transmission, in (0, 1].
    pub ir_window_transmission: Option<f64>,
    /// Unit of the temperatures produced ([`counts_to_temperature`]) or consumed
    /// ([`temperature_to_counts`]).
    pub unit: TemperatureUnit,
}

impl TemperatureOptions {
    /// The names of the parameters this set of options overrides, in a fixed order.
    ///
    /// ```
    /// use photonlab_core::radiometry::TemperatureOptions;
    /// let o = TemperatureOptions { object_distance: Some(3.0), ..Default::default() };
    /// assert_eq!(o.overridden(), vec!["object_distance"]);
    /// ```
    pub fn overridden(&self) -> Vec<&'static str> {
        [
            ("emissivity", self.emissivity),
            ("object_distance", self.object_distance),
            ("reflected_temperature", self.reflected_temperature),
            ("atmospheric_temperature", self.atmospheric_temperature),
            ("relative_humidity", self.relative_humidity),
            ("ir_window_temperature", self.ir_window_temperature),
            ("ir_window_transmission", self.ir_window_transmission),
        ]
        .into_iter()
        .filter_map(|(n, v)| v.map(|_| n))
        .collect()
    }
}

/// The object parameters a conversion actually used (the file's values with the overrides
/// applied) and the quantities derived from them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct UsedParameters {
    /// Emissivity.
    pub emissivity: f64,
    /// Object distance, in metres.
    pub object_distance: f64,
    /// Reflected apparent temperature, in °C.
    pub reflected_temperature: f64,
    /// Atmospheric temperature, in °C.
    pub atmospheric_temperature: f64,
    /// Relative humidity, as a fraction.
    pub relative_humidity: f64,
    /// IR window temperature, in °C.
    pub ir_window_temperature: f64,
    /// IR window transmission.
    pub ir_window_transmission: f64,
    /// Water vapour of the air (step 1), in mmHg.
    pub water_vapour: f64,
    /// Transmission of the atmosphere over half the path (step 2).
    pub atmospheric_transmission: f64,
    /// The names of the parameters that were overridden rather than read from the file.
    pub overridden: Vec<String>,
}

/// The model of one parameter set, folded into `S_obj = gain · S − offset` (steps 1–4).
#[derive(Clone, Debug)]
pub struct RadiometricModel {
    cal: Calibration,
    gain: f64,
    offset: f64,
    used: UsedParameters,
}

impl RadiometricModel {
    /// Builds the model of `cal` with the overrides of `opts`, validating every value.
    ///
    /// ```
    /// use photonlab_core::radiometry::{Calibration, RadiometricModel, TemperatureOptions};
    /// let m = RadiometricModel::new(&Calibration::example_t420(), &TemperatureOptions::default())?;
    /// // The T420 frame was shot at distance 0: the atmosphere transmits everything.
    /// assert_eq!(m.parameters().atmospheric_transmission, 1.0);
    /// let t = m.temperature_kelvin(18044.0);
    /// assert!((m.counts(t) - 18044.0).abs() < 1e-6);
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn new(cal: &Calibration, opts: &TemperatureOptions) -> Result<Self> {
        let c = cal.with_overrides(opts);
        c.validate()?;
        let t_atm_c = c.atmospheric_temperature;
        // Step 1: water vapour (mmHg) from the relative humidity, a cubic in °C.
        let h = c.relative_humidity
            * (1.5587 + 0.06939 * t_atm_c - 0.00027816 * t_atm_c.powi(2)
                + 0.00000068455 * t_atm_c.powi(3))
            .exp();
        // Step 2: transmission of half the path (the window sits at mid-distance).
        let half = (c.object_distance / 2.0).sqrt();
        let sh = h.sqrt();
        let x = c.atmospheric_trans_x;
        let tau = x * (-half * (c.atmospheric_trans_alpha1 + c.atmospheric_trans_beta1 * sh)).exp()
            + (1.0 - x)
                * (-half * (c.atmospheric_trans_alpha2 + c.atmospheric_trans_beta2 * sh)).exp();
        if !(tau.is_finite() && tau > 0.0) {
            return Err(CoreError::param(
                "object_distance",
                format!(
                    "the atmospheric transmission at {} m and humidity {} is {tau}, not positive",
                    c.object_distance, c.relative_humidity
                ),
            ));
        }
        let e = c.emissivity;
        let tw = c.ir_window_transmission;
        let w_refl = c.blackbody_counts(c.reflected_temperature + ZERO_CELSIUS);
        let w_atm = c.blackbody_counts(t_atm_c + ZERO_CELSIUS);
        let w_win = c.blackbody_counts(c.ir_window_temperature + ZERO_CELSIUS);
        // Step 4: S_obj = S/(E τ τw τ) − (1−E)/E W(T_refl) − (1−τ)/(E τ) W(T_atm)
        //               − (1−τw)/(E τ τw) W(T_w) − (1−τ)/(E τ τw τ) W(T_atm).
        let gain = 1.0 / (e * tau * tw * tau);
        let offset = (1.0 - e) / e * w_refl
            + (1.0 - tau) / (e * tau) * w_atm
            + (1.0 - tw) / (e * tau * tw) * w_win
            + (1.0 - tau) / (e * tau * tw * tau) * w_atm;
        if !(gain.is_finite() && offset.is_finite()) {
            return Err(CoreError::param(
                "calibration",
                "the object parameters give a non-finite model (check the temperatures against the Planck constants)",
            ));
        }
        let used = UsedParameters {
            emissivity: e,
            object_distance: c.object_distance,
            reflected_temperature: c.reflected_temperature,
            atmospheric_temperature: c.atmospheric_temperature,
            relative_humidity: c.relative_humidity,
            ir_window_temperature: c.ir_window_temperature,
            ir_window_transmission: tw,
            water_vapour: h,
            atmospheric_transmission: tau,
            overridden: opts.overridden().into_iter().map(String::from).collect(),
        };
        Ok(RadiometricModel {
            cal: c,
            gain,
            offset,
            used,
        })
    }

    /// The parameters used, with the derived water vapour and atmospheric transmission.
    ///
    /// ```
    /// use photonlab_core::radiometry::{Calibration, RadiometricModel, TemperatureOptions};
    /// let o = TemperatureOptions { object_distance: Some(10.0), ..Default::default() };
    /// let m = RadiometricModel::new(&Calibration::example_t420(), &o)?;
    /// assert!(m.parameters().atmospheric_transmission < 1.0);
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn parameters(&self) -> &UsedParameters {
        &self.used
    }

    /// The object temperature in kelvin of a pixel of `counts` (NaN where the model is
    /// undefined: a count at or below what the surroundings alone would give).
    ///
    /// ```
    /// use photonlab_core::radiometry::{Calibration, RadiometricModel, TemperatureOptions};
    /// let m = RadiometricModel::new(&Calibration::example_t420(), &TemperatureOptions::default())?;
    /// assert!((m.temperature_kelvin(17899.0) - 273.15 - 22.942).abs() < 1e-3);
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn temperature_kelvin(&self, counts: f64) -> f64 {
        self.cal
            .blackbody_temperature(self.gain * counts - self.offset)
    }

    /// The count a pixel at `kelvin` gives (the exact inverse of
    /// [`RadiometricModel::temperature_kelvin`]).
    ///
    /// ```
    /// use photonlab_core::radiometry::{Calibration, RadiometricModel, TemperatureOptions};
    /// let m = RadiometricModel::new(&Calibration::example_t420(), &TemperatureOptions::default())?;
    /// assert!((m.temperature_kelvin(m.counts(310.0)) - 310.0).abs() < 1e-9);
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn counts(&self, kelvin: f64) -> f64 {
        (self.cal.blackbody_counts(kelvin) + self.offset) / self.gain
    }
}

/// Temperatures computed from counts, with what was used to compute them.
#[derive(Clone, Debug)]
pub struct Temperatures {
    /// One `f32` plane of temperatures in `unit`, NaN where the model is undefined.
    pub image: Image,
    /// The unit of `image`.
    pub unit: TemperatureUnit,
    /// The object parameters actually used.
    pub parameters: UsedParameters,
    /// The number of pixels whose temperature is undefined (NaN).
    pub undefined_pixels: usize,
}

fn single_plane<'a>(image: &'a Image, name: &'static str) -> Result<&'a [f32]> {
    if image.channels() != 1 {
        return Err(CoreError::param(
            name,
            format!(
                "a thermal image has one plane, this one has {}",
                image.channels()
            ),
        ));
    }
    Ok(image.plane(0))
}

/// Converts raw counts (one plane, e.g. [`crate::io::flir::FlirFile::counts`]) to object
/// temperatures in `opts.unit` with the calibration `cal` and the overrides of `opts`.
///
/// ```
/// use photonlab_core::radiometry::{counts_to_temperature, Calibration, TemperatureOptions, TemperatureUnit};
/// use photonlab_core::Image;
/// let counts = Image::grey(2, 1, vec![17899.0, 19192.0])?;
/// let opts = TemperatureOptions { unit: TemperatureUnit::Celsius, ..Default::default() };
/// let t = counts_to_temperature(&counts, &Calibration::example_t420(), &opts)?;
/// assert!((t.image.get(0, 0, 0) - 22.942).abs() < 1e-3);
/// assert!((t.image.get(0, 1, 0) - 29.497).abs() < 1e-3);
/// assert_eq!(t.parameters.emissivity as f32, 0.95);
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn counts_to_temperature(
    counts: &Image,
    cal: &Calibration,
    opts: &TemperatureOptions,
) -> Result<Temperatures> {
    let data = single_plane(counts, "counts")?;
    let model = RadiometricModel::new(cal, opts)?;
    let unit = opts.unit;
    // Pure per-pixel work: the output does not depend on the thread count.
    let out: Vec<f32> = data
        .par_iter()
        .map(|&s| unit.from_kelvin(model.temperature_kelvin(f64::from(s))) as f32)
        .collect();
    let undefined_pixels = out.iter().filter(|v| v.is_nan()).count();
    Ok(Temperatures {
        image: Image::grey(counts.width(), counts.height(), out)?,
        unit,
        parameters: model.used,
        undefined_pixels,
    })
}

/// Converts temperatures in `opts.unit` (one plane) to the raw counts the camera would
/// record with the calibration `cal` and the overrides of `opts`: the inverse of
/// [`counts_to_temperature`]. Counts are returned unrounded; NaN stays NaN.
///
/// ```
/// use photonlab_core::radiometry::{counts_to_temperature, temperature_to_counts, Calibration, TemperatureOptions};
/// use photonlab_core::Image;
/// let cal = Calibration::example_t420();
/// let opts = TemperatureOptions::default();
/// let counts = Image::grey(3, 1, vec![17899.0, 18500.0, 19192.0])?;
/// let t = counts_to_temperature(&counts, &cal, &opts)?;
/// let back = temperature_to_counts(&t.image, &cal, &opts)?;
/// for x in 0..3 {
///     assert!((back.get(0, x, 0) - counts.get(0, x, 0)).abs() < 0.5);
/// }
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn temperature_to_counts(
    temperatures: &Image,
    cal: &Calibration,
    opts: &TemperatureOptions,
) -> Result<Image> {
    let data = single_plane(temperatures, "temperatures")?;
    let model = RadiometricModel::new(cal, opts)?;
    let unit = opts.unit;
    let out: Vec<f32> = data
        .par_iter()
        .map(|&t| model.counts(unit.to_kelvin(f64::from(t))) as f32)
        .collect();
    Image::grey(temperatures.width(), temperatures.height(), out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The model written term by term as FORMATS.md states it, without the folding into
    /// gain/offset: an independent transcription to check the folded form against.
    fn literal(c: &Calibration, s: f64) -> f64 {
        let t = c.atmospheric_temperature;
        let h = c.relative_humidity
            * (1.5587 + 0.06939 * t - 0.00027816 * t * t + 0.00000068455 * t * t * t).exp();
        let d = (c.object_distance / 2.0).sqrt();
        let x = c.atmospheric_trans_x;
        let tau = x
            * (-d * (c.atmospheric_trans_alpha1 + c.atmospheric_trans_beta1 * h.sqrt())).exp()
            + (1.0 - x)
                * (-d * (c.atmospheric_trans_alpha2 + c.atmospheric_trans_beta2 * h.sqrt())).exp();
        let w = |tk: f64| {
            c.planck_r1 / (c.planck_r2 * ((c.planck_b / tk).exp() - c.planck_f)) - c.planck_o
        };
        let e = c.emissivity;
        let tw = c.ir_window_transmission;
        let s_obj = s / (e * tau * tw * tau)
            - (1.0 - e) / e * w(c.reflected_temperature + 273.15)
            - (1.0 - tau) / (e * tau) * w(t + 273.15)
            - (1.0 - tw) / (e * tau * tw) * w(c.ir_window_temperature + 273.15)
            - (1.0 - tau) / (e * tau * tw * tau) * w(t + 273.15);
        c.planck_b / (c.planck_r1 / (c.planck_r2 * (s_obj + c.planck_o)) + c.planck_f).ln()
    }

    #[test]
    fn folded_model_equals_the_literal_equations() {
        let base = Calibration::example_t420();
        let sets = [
            TemperatureOptions::default(),
            TemperatureOptions {
                emissivity: Some(0.7),
                object_distance: Some(25.0),
                relative_humidity: Some(0.9),
                atmospheric_temperature: Some(35.0),
                reflected_temperature: Some(-5.0),
                ir_window_temperature: Some(40.0),
                ir_window_transmission: Some(0.6),
                ..Default::default()
            },
        ];
        for o in &sets {
            let m = RadiometricModel::new(&base, o).unwrap();
            let c = base.with_overrides(o);
            for s in [15000.0, 17899.0, 18500.5, 19192.0, 30000.0] {
                let a = m.temperature_kelvin(s);
                let b = literal(&c, s);
                assert!((a - b).abs() < 1e-9, "{s}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn without_atmosphere_window_or_reflection_the_model_is_the_planck_inverse() {
        // E = 1, d = 0, τw = 1: S_obj = S, so T = B / ln(R1/(R2(S+O)) + F) exactly.
        let o = TemperatureOptions {
            emissivity: Some(1.0),
            object_distance: Some(0.0),
            ir_window_transmission: Some(1.0),
            ..Default::default()
        };
        let cal = Calibration::example_t420();
        let m = RadiometricModel::new(&cal, &o).unwrap();
        assert_eq!(m.parameters().atmospheric_transmission, 1.0);
        for s in [10000.0, 18000.0, 40000.0] {
            let expect = cal.planck_b
                / (cal.planck_r1 / (cal.planck_r2 * (s + cal.planck_o)) + cal.planck_f).ln();
            assert!((m.temperature_kelvin(s) - expect).abs() < 1e-12);
        }
    }

    #[test]
    fn a_black_body_at_the_surrounding_temperature_reads_that_temperature() {
        // If object, reflections, air and window are all at 30 °C, the camera sees W(30 °C)
        // whatever E, τ and τw: the model must return 30 °C (a closed-form check of step 4).
        let cal = Calibration::example_t420();
        let o = TemperatureOptions {
            emissivity: Some(0.6),
            object_distance: Some(40.0),
            relative_humidity: Some(0.7),
            reflected_temperature: Some(30.0),
            atmospheric_temperature: Some(30.0),
            ir_window_temperature: Some(30.0),
            ir_window_transmission: Some(0.7),
            unit: TemperatureUnit::Celsius,
        };
        let m = RadiometricModel::new(&cal, &o).unwrap();
        let s = cal.blackbody_counts(30.0 + ZERO_CELSIUS);
        assert!((m.temperature_kelvin(s) - ZERO_CELSIUS - 30.0).abs() < 1e-9);
    }

    #[test]
    fn units_convert_both_ways() {
        for u in [
            TemperatureUnit::Celsius,
            TemperatureUnit::Kelvin,
            TemperatureUnit::Fahrenheit,
        ] {
            for k in [0.0, 255.37, 273.15, 300.0] {
                assert!((u.to_kelvin(u.from_kelvin(k)) - k).abs() < 1e-9);
            }
            assert_eq!(u.symbol().parse::<TemperatureUnit>().unwrap(), u);
        }
        assert!((TemperatureUnit::Fahrenheit.from_kelvin(255.372_222_222) - 0.0).abs() < 1e-6);
        assert!("celsius".parse::<TemperatureUnit>().is_ok());
        let e = "R".parse::<TemperatureUnit>().unwrap_err();
        assert!(matches!(e, CoreError::Parameter { name: "unit", .. }));
    }

    #[test]
    fn bad_parameters_are_refused_by_name() {
        let cal = Calibration::example_t420();
        let cases: [(TemperatureOptions, &str); 6] = [
            (
                TemperatureOptions {
                    emissivity: Some(1.5),
                    ..Default::default()
                },
                "emissivity",
            ),
            (
                TemperatureOptions {
                    object_distance: Some(-1.0),
                    ..Default::default()
                },
                "object_distance",
            ),
            (
                TemperatureOptions {
                    relative_humidity: Some(50.0),
                    ..Default::default()
                },
                "relative_humidity",
            ),
            (
                TemperatureOptions {
                    reflected_temperature: Some(-300.0),
                    ..Default::default()
                },
                "reflected_temperature",
            ),
            (
                TemperatureOptions {
                    ir_window_transmission: Some(0.0),
                    ..Default::default()
                },
                "ir_window_transmission",
            ),
            (
                TemperatureOptions {
                    atmospheric_temperature: Some(f64::NAN),
                    ..Default::default()
                },
                "atmospheric_temperature",
            ),
        ];
        for (o, name) in cases {
            match RadiometricModel::new(&cal, &o) {
                Err(CoreError::Parameter { name: n, .. }) => assert_eq!(n, name),
                other => panic!("{name}: expected a parameter error, got {other:?}"),
            }
        }
        let rgb = Image::new(1, 1, vec![vec![1.0], vec![1.0], vec![1.0]]).unwrap();
        assert!(counts_to_temperature(&rgb, &cal, &TemperatureOptions::default()).is_err());
    }

    #[test]
    fn undefined_pixels_are_nan_and_counted() {
        let cal = Calibration::example_t420();
        // S + O ≤ 0 has no temperature.
        let counts = Image::grey(3, 1, vec![0.0, 18000.0, 100.0]).unwrap();
        let t = counts_to_temperature(&counts, &cal, &TemperatureOptions::default()).unwrap();
        assert_eq!(t.undefined_pixels, 2);
        assert!(t.image.get(0, 0, 0).is_nan() && t.image.get(0, 1, 0).is_finite());
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(400))]
        // The inverse is exact for any valid parameter set: counts(T(S)) = S.
        #[test]
        fn the_inverse_is_exact_for_any_parameters(
            e in 0.3f64..=1.0,
            d in 0.0f64..200.0,
            rh in 0.0f64..=1.0,
            t_atm in -30.0f64..45.0,
            t_refl in -40.0f64..80.0,
            t_win in -20.0f64..60.0,
            tau_w in 0.4f64..=1.0,
            s in 12000.0f64..40000.0,
        ) {
            let o = TemperatureOptions {
                emissivity: Some(e),
                object_distance: Some(d),
                relative_humidity: Some(rh),
                atmospheric_temperature: Some(t_atm),
                reflected_temperature: Some(t_refl),
                ir_window_temperature: Some(t_win),
                ir_window_transmission: Some(tau_w),
                unit: TemperatureUnit::Kelvin,
            };
            let m = RadiometricModel::new(&Calibration::example_t420(), &o).unwrap();
            let t = m.temperature_kelvin(s);
            // Counts below what the surroundings alone give have no temperature; proptest
            // fails if too many cases are rejected, so the test cannot pass vacuously.
            proptest::prop_assume!(t.is_finite());
            proptest::prop_assert!((m.counts(t) - s).abs() < 1e-6 * s, "{} -> {} -> {}", s, t, m.counts(t));
        }
    }

    #[test]
    fn overrides_are_reported_with_the_values_used() {
        let o = TemperatureOptions {
            object_distance: Some(12.0),
            relative_humidity: Some(0.3),
            ..Default::default()
        };
        let counts = Image::grey(1, 1, vec![18000.0]).unwrap();
        let t = counts_to_temperature(&counts, &Calibration::example_t420(), &o).unwrap();
        assert_eq!(
            t.parameters.overridden,
            vec!["object_distance", "relative_humidity"]
        );
        assert_eq!(t.parameters.object_distance, 12.0);
        assert_eq!(t.parameters.relative_humidity, 0.3);
        assert_eq!(t.parameters.emissivity as f32, 0.95);
        assert!(t.parameters.atmospheric_transmission < 1.0);
    }
}

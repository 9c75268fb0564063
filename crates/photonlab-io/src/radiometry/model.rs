//! The FLIR radiometric chain folded per parameter set, and the conversions counts ⇄ temperatures.

use super::{Calibration, TemperatureOptions, TemperatureUnit, ZERO_CELSIUS};
use photonlab_core::error::{CoreError, Result};
use photonlab_core::image::Image;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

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
    /// use photonlab_io::radiometry::{Calibration, RadiometricModel, TemperatureOptions};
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
    /// use photonlab_io::radiometry::{Calibration, RadiometricModel, TemperatureOptions};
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
    /// use photonlab_io::radiometry::{Calibration, RadiometricModel, TemperatureOptions};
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
    /// use photonlab_io::radiometry::{Calibration, RadiometricModel, TemperatureOptions};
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

impl Temperatures {
    /// The lowest and highest defined (finite) temperature of [`Temperatures::image`], in
    /// its unit; `None` when no pixel is defined.
    ///
    /// ```
    /// use photonlab_io::radiometry::{Temperatures, TemperatureUnit, UsedParameters};
    /// use photonlab_core::Image;
    /// # let parameters = UsedParameters { emissivity: 1.0, object_distance: 1.0,
    /// #     reflected_temperature: 20.0, atmospheric_temperature: 20.0, relative_humidity: 0.5,
    /// #     ir_window_temperature: 20.0, ir_window_transmission: 1.0, water_vapour: 0.0,
    /// #     atmospheric_transmission: 1.0, overridden: vec![] };
    /// let t = Temperatures {
    ///     image: Image::grey(3, 1, vec![21.5, f32::NAN, -4.0])?,
    ///     unit: TemperatureUnit::Celsius,
    ///     parameters,
    ///     undefined_pixels: 1,
    /// };
    /// assert_eq!(t.finite_range(), Some((-4.0, 21.5)));
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn finite_range(&self) -> Option<(f32, f32)> {
        let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
        for &v in self.image.planes().iter().flatten() {
            if v.is_finite() {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        (lo <= hi).then_some((lo, hi))
    }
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

/// Converts raw counts (one plane, e.g. the `counts` of `io::flir::FlirFile`) to object
/// temperatures in `opts.unit` with the calibration `cal` and the overrides of `opts`.
///
/// ```
/// use photonlab_io::radiometry::{counts_to_temperature, Calibration, TemperatureOptions, TemperatureUnit};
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
/// use photonlab_io::radiometry::{counts_to_temperature, temperature_to_counts, Calibration, TemperatureOptions};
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

//! The FLIR radiometric chain folded per parameter set, and the conversions counts ⇄ temperatures.

use super::calibration::bad;
use super::{Calibration, TemperatureOptions, TemperatureUnit, ZERO_CELSIUS};
use photonlab_core::error::{CoreError, Result};
use photonlab_core::image::Image;
use photonlab_core::number::Num;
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
        opts.validate()?;
        let c = cal.with_overrides(opts);
        c.validate()?;
        let t_atm_c = c.atmospheric_temperature;
        // Step 1: water vapour (mmHg) from the relative humidity, a cubic in °C.
        let h = c.relative_humidity
            * (1.5587 + 0.06939 * t_atm_c - 0.00027816 * t_atm_c.powi(2)
                + 0.00000068455 * t_atm_c.powi(3))
            .exp();
        if !h.is_finite() {
            return Err(at_fault(
                opts,
                "atmospheric_temperature",
                format!("{} °C", deg(t_atm_c)),
                format!(
                    "the water vapour of the air there (humidity {}) overflows a double",
                    Num(c.relative_humidity)
                ),
            ));
        }
        // Step 2: transmission of half the path (the window sits at mid-distance); no path,
        // no atmosphere, whatever the water vapour.
        let half = (c.object_distance / 2.0).sqrt();
        let sh = h.sqrt();
        let x = c.atmospheric_trans_x;
        let tau = if c.object_distance == 0.0 {
            1.0
        } else {
            x * (-half * (c.atmospheric_trans_alpha1 + c.atmospheric_trans_beta1 * sh)).exp()
                + (1.0 - x)
                    * (-half * (c.atmospheric_trans_alpha2 + c.atmospheric_trans_beta2 * sh)).exp()
        };
        if !(tau.is_finite() && tau > 0.0) {
            // The user's distance, humidity or air temperature if one was given, else the file's.
            let culprit = [
                "object_distance",
                "relative_humidity",
                "atmospheric_temperature",
            ]
            .into_iter()
            .find(|p| opts.value_text(p).is_some())
            .unwrap_or("object_distance");
            let value = match culprit {
                "relative_humidity" => Num(c.relative_humidity).to_string(),
                "atmospheric_temperature" => format!("{} °C", deg(t_atm_c)),
                _ => format!("{} m", Num(c.object_distance)),
            };
            return Err(at_fault_advised(
                opts,
                culprit,
                value,
                format!(
                    "the atmospheric transmission over {} m at humidity {} and {} °C is {}, not \
                     positive, with the file's atmosphere constants (alpha1 {}, alpha2 {}, beta1 \
                     {}, beta2 {}, X {})",
                    Num(c.object_distance),
                    Num(c.relative_humidity),
                    deg(t_atm_c),
                    Num(tau),
                    Num(c.atmospheric_trans_alpha1),
                    Num(c.atmospheric_trans_alpha2),
                    Num(c.atmospheric_trans_beta1),
                    Num(c.atmospheric_trans_beta2),
                    Num(x)
                ),
                "; use a shorter `object_distance` or a lower `relative_humidity`",
            ));
        }
        let e = c.emissivity;
        let tw = c.ir_window_transmission;
        let mut w = [0.0; 3];
        for (slot, (name, t)) in w.iter_mut().zip([
            ("reflected_temperature", c.reflected_temperature),
            ("atmospheric_temperature", t_atm_c),
            ("ir_window_temperature", c.ir_window_temperature),
        ]) {
            *slot = c.blackbody_counts(t + ZERO_CELSIUS);
            if !slot.is_finite() {
                return Err(at_fault(
                    opts,
                    name,
                    format!("{} °C", deg(t)),
                    format!(
                        "a black body there gives {} counts with the file's Planck constants",
                        Num(*slot)
                    ),
                ));
            }
        }
        let [w_refl, w_atm, w_win] = w;
        // Step 4: S_obj = S/(E τ τw τ) − (1−E)/E W(T_refl) − (1−τ)/(E τ) W(T_atm)
        //               − (1−τw)/(E τ τw) W(T_w) − (1−τ)/(E τ τw τ) W(T_atm).
        let gain = 1.0 / (e * tau * tw * tau);
        let offset = (1.0 - e) / e * w_refl
            + (1.0 - tau) / (e * tau) * w_atm
            + (1.0 - tw) / (e * tau * tw) * w_win
            + (1.0 - tau) / (e * tau * tw * tau) * w_atm;
        if !(gain.is_finite() && offset.is_finite()) {
            return Err(bad(
                "Planck constants",
                format!(
                    "R1 {}, R2 {}, B {}, F {}, O {}: with them the object parameters give a \
                     non-finite model",
                    Num(c.planck_r1),
                    Num(c.planck_r2),
                    Num(c.planck_b),
                    Num(c.planck_f),
                    Num(c.planck_o)
                ),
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

/// The parameter `name` at fault: the user's override when given (a refused parameter), else
/// the file's field (the calibration's fault, with the override as the remedy).
fn at_fault(
    opts: &TemperatureOptions,
    name: &'static str,
    value: String,
    why: String,
) -> CoreError {
    at_fault_advised(opts, name, value, why, "")
}

/// [`at_fault`] with `advice` for the user's override (a file's value has its remedy).
fn at_fault_advised(
    opts: &TemperatureOptions,
    name: &'static str,
    value: String,
    why: String,
    advice: &str,
) -> CoreError {
    if opts.value_text(name).is_some() {
        CoreError::param(name, format!("{value}: {why}{advice}"))
    } else {
        bad(name, format!("{value}: {why}"))
    }
}

/// Why no pixel of `counts` has a temperature, naming the parameter that made it so: an
/// override whose removal gives defined pixels (the user's), else the file's object parameter
/// whose neutral value (emissivity 1, distance 0, no window) would, else the file's Planck
/// constants. Only called on failure: each candidate costs one pass over the counts.
fn every_pixel_undefined(
    counts: &[f32],
    cal: &Calibration,
    opts: &TemperatureOptions,
) -> CoreError {
    if counts.iter().all(|s| !s.is_finite()) {
        return CoreError::param(
            "counts",
            "every count is NaN or infinite: no pixel has a temperature",
        );
    }
    let defined_with = |o: &TemperatureOptions| {
        RadiometricModel::new(cal, o).is_ok_and(|m| {
            counts
                .par_iter()
                .any(|&s| m.temperature_kelvin(f64::from(s)).is_finite())
        })
    };
    let why = "every pixel of the frame is undefined with it: its counts are at or below what \
               the reflected, atmospheric and window radiation alone give";
    let given = opts.overridden();
    let file_only = TemperatureOptions {
        unit: opts.unit,
        ..TemperatureOptions::default()
    };
    if !given.is_empty() && defined_with(&file_only) {
        let text = |p: &str| opts.value_text(p).unwrap_or_default();
        return match given.iter().find(|p| defined_with(&opts.with(p, None))) {
            Some(&p) => CoreError::param(p, format!("{}: {why}", text(p))),
            None => CoreError::param(
                given[0],
                format!(
                    "{}: {why}, together with {}",
                    text(given[0]),
                    given[1..]
                        .iter()
                        .map(|p| format!("`{p}` {}", text(p)))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ),
        };
    }
    // The file's own values: the first whose neutral value gives defined pixels.
    let c = cal.with_overrides(opts);
    for (field, neutral, value) in [
        (
            "reflected_temperature",
            ("emissivity", 1.0),
            format!(
                "{} °C at emissivity {}",
                deg(c.reflected_temperature),
                Num(c.emissivity)
            ),
        ),
        (
            "object_distance",
            ("object_distance", 0.0),
            format!("{} m", Num(c.object_distance)),
        ),
        (
            "ir_window_transmission",
            ("ir_window_transmission", 1.0),
            format!(
                "{} at {} °C",
                Num(c.ir_window_transmission),
                deg(c.ir_window_temperature)
            ),
        ),
    ] {
        if !given.contains(&neutral.0) && defined_with(&opts.with(neutral.0, Some(neutral.1))) {
            return if given.contains(&field) {
                CoreError::param(field, format!("{value}: {why}"))
            } else {
                bad(field, format!("{value}: {why}"))
            };
        }
    }
    bad(
        "Planck constants",
        format!(
            "R1 {}, R2 {}, B {}, F {}, O {}: {why}",
            Num(c.planck_r1),
            Num(c.planck_r2),
            Num(c.planck_b),
            Num(c.planck_f),
            Num(c.planck_o)
        ),
    )
}

/// A temperature in °C for a message: to the millikelvin, which is finer than any camera
/// resolves, so that 292.15 K stored in single precision reads 19, not 18.999993896484398.
fn deg(t: f64) -> Num {
    let rounded = (t * 1000.0).round() / 1000.0;
    Num(if rounded.is_finite() { rounded } else { t })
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
/// Pixels the model leaves undefined are NaN and counted; a frame with no defined pixel at
/// all is refused, naming the override (a [`CoreError::Parameter`]) or the calibration field
/// ([`CoreError::BadCalibration`]) that made it so.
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
    if undefined_pixels == out.len() && !out.is_empty() {
        return Err(every_pixel_undefined(data, cal, opts));
    }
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

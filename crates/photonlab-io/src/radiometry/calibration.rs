//! The radiometric calibration of a FLIR file (Planck constants and object parameters).

use photonlab_core::error::{CoreError, Result};
use serde::{Deserialize, Serialize};

use super::unit::{TemperatureOptions, ZERO_CELSIUS};
use photonlab_core::number::Num;

/// The least emissivity, and the least IR window transmission, accepted: FLIR cameras take
/// 0.01 to 1.00. The object's signal is the measured one divided by them, so far below it
/// the temperatures mean nothing: an emissivity of 1e-6 read the T420 frame as 172 671 to
/// 1 414 207 K, and 1e-300 left all of its 76 800 pixels undefined (NaN).
pub const MIN_EMISSIVITY: f64 = 0.01;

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
    /// let cal = photonlab_io::radiometry::Calibration::example_t420();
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
    /// use photonlab_io::radiometry::{Calibration, TemperatureOptions};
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

    /// Checks that every value is in the model's domain. A value outside it is the
    /// calibration's fault ([`CoreError::BadCalibration`], naming the field and, for an object
    /// parameter, the override that replaces it). Emissivity and window transmission lie in
    /// [[`MIN_EMISSIVITY`], 1].
    ///
    /// ```
    /// use photonlab_io::radiometry::Calibration;
    /// let mut cal = Calibration::example_t420();
    /// assert!(cal.validate().is_ok());
    /// cal.emissivity = 0.0;
    /// let e = cal.validate().unwrap_err().to_string();
    /// assert!(e.contains("emissivity is 0") && e.contains("override it with `emissivity`"), "{e}");
    /// cal.emissivity = 0.95;
    /// cal.planck_r1 = 0.0;
    /// assert!(cal.validate().unwrap_err().to_string().contains("cannot be overridden"));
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
                return Err(bad(name, format!("{v}, not a finite number")));
            }
        }
        for (name, v) in [
            ("planck_r1", self.planck_r1),
            ("planck_r2", self.planck_r2),
            ("planck_b", self.planck_b),
        ] {
            if v <= 0.0 {
                return Err(bad(
                    name,
                    format!("{}: the Planck constant must be positive", Num(v)),
                ));
            }
        }
        if !(MIN_EMISSIVITY..=1.0).contains(&self.emissivity) {
            return Err(bad(
                "emissivity",
                format!(
                    "{}, outside [{MIN_EMISSIVITY}, 1], the range FLIR cameras take",
                    Num(self.emissivity)
                ),
            ));
        }
        if self.object_distance < 0.0 {
            return Err(bad(
                "object_distance",
                format!("{} m, negative", Num(self.object_distance)),
            ));
        }
        if !(0.0..=1.0).contains(&self.relative_humidity) {
            return Err(bad(
                "relative_humidity",
                format!(
                    "{}, outside [0, 1]: it is a fraction (50 % is 0.5)",
                    Num(self.relative_humidity)
                ),
            ));
        }
        if !(MIN_EMISSIVITY..=1.0).contains(&self.ir_window_transmission) {
            return Err(bad(
                "ir_window_transmission",
                format!(
                    "{}, outside [{MIN_EMISSIVITY}, 1] (1: no window)",
                    Num(self.ir_window_transmission)
                ),
            ));
        }
        for (name, t) in [
            ("reflected_temperature", self.reflected_temperature),
            ("atmospheric_temperature", self.atmospheric_temperature),
            ("ir_window_temperature", self.ir_window_temperature),
        ] {
            if t <= -ZERO_CELSIUS {
                return Err(bad(
                    name,
                    format!("{} °C, at or below absolute zero", Num(t)),
                ));
            }
        }
        Ok(())
    }

    /// The count of a black body at `kelvin` (step 3 of the model):
    /// `W(T) = R1 / (R2 (exp(B / T) − F)) − O`.
    ///
    /// ```
    /// let cal = photonlab_io::radiometry::Calibration::example_t420();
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
    /// let cal = photonlab_io::radiometry::Calibration::example_t420();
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

/// The object parameters of a calibration that an override replaces (the option of the same
/// name); the Planck and atmosphere constants are the camera's.
pub(crate) const OVERRIDABLE: [&str; 7] = [
    "emissivity",
    "object_distance",
    "reflected_temperature",
    "atmospheric_temperature",
    "relative_humidity",
    "ir_window_temperature",
    "ir_window_transmission",
];

/// The calibration's `field` refused for `reason`: the file's fault, with the override that
/// replaces the field as the remedy when one does.
pub(crate) fn bad(field: &'static str, reason: String) -> CoreError {
    CoreError::BadCalibration {
        path: None,
        frame: None,
        field,
        reason,
        remedy: OVERRIDABLE.contains(&field).then_some(field),
    }
}

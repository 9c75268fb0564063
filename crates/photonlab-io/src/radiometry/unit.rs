//! Temperature units and the per-conversion overrides of the object parameters.

use super::MIN_EMISSIVITY;
use photonlab_core::error::{CoreError, Result};
use photonlab_core::number::Num;
use serde::{Deserialize, Serialize};

/// 0 °C in kelvin.
pub const ZERO_CELSIUS: f64 = 273.15;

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
    /// use photonlab_io::radiometry::TemperatureUnit;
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
    /// use photonlab_io::radiometry::TemperatureUnit;
    /// assert_eq!(TemperatureUnit::Celsius.to_kelvin(0.0), 273.15);
    /// ```
    pub fn to_kelvin(self, value: f64) -> f64 {
        match self {
            TemperatureUnit::Kelvin => value,
            TemperatureUnit::Celsius => value + ZERO_CELSIUS,
            TemperatureUnit::Fahrenheit => (value - 32.0) * 5.0 / 9.0 + ZERO_CELSIUS,
        }
    }

    /// Every unit, in the order front ends list them.
    pub const ALL: [TemperatureUnit; 3] = [
        TemperatureUnit::Celsius,
        TemperatureUnit::Kelvin,
        TemperatureUnit::Fahrenheit,
    ];

    /// The unit's symbol: `C`, `K` or `F`.
    ///
    /// ```
    /// assert_eq!(photonlab_io::radiometry::TemperatureUnit::Kelvin.symbol(), "K");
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

/// The range of the emissivity override: [`MIN_EMISSIVITY`] to 1, as on FLIR cameras.
pub const EMISSIVITY_RANGE: (f64, f64) = (MIN_EMISSIVITY, 1.0);
/// The range of the object distance override, in metres.
pub const DISTANCE_RANGE: (f64, f64) = (0.0, 1e5);
/// The range of the reflected and IR-window temperature overrides, in °C.
pub const TEMPERATURE_RANGE: (f64, f64) = (-200.0, 2000.0);
/// The range of the atmospheric temperature override, in °C: the water-vapour term (a cubic
/// in an exponent) overflows a double near 1130 °C.
pub const ATMOSPHERE_RANGE: (f64, f64) = (-200.0, 1000.0);
/// The range of the relative humidity override, a fraction.
pub const HUMIDITY_RANGE: (f64, f64) = (0.0, 1.0);
/// The range of the IR window transmission override (1: no window).
pub const WINDOW_TRANSMISSION_RANGE: (f64, f64) = (MIN_EMISSIVITY, 1.0);

/// One override as [`TemperatureOptions::fields`] lists it: name, value, range, unit.
type Field = (&'static str, Option<f64>, (f64, f64), &'static str);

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
    /// Unit of the temperatures produced ([`counts_to_temperature`](super::counts_to_temperature)) or consumed
    /// ([`temperature_to_counts`](super::temperature_to_counts)).
    pub unit: TemperatureUnit,
}

impl TemperatureOptions {
    /// The names of the parameters this set of options overrides, in a fixed order.
    ///
    /// ```
    /// use photonlab_io::radiometry::TemperatureOptions;
    /// let o = TemperatureOptions { object_distance: Some(3.0), ..Default::default() };
    /// assert_eq!(o.overridden(), vec!["object_distance"]);
    /// ```
    pub fn overridden(&self) -> Vec<&'static str> {
        self.fields()
            .into_iter()
            .filter_map(|(n, v, _, _)| v.map(|_| n))
            .collect()
    }

    /// Every override: its name, value, range and unit (for messages), in a fixed order.
    fn fields(&self) -> [Field; 7] {
        [
            ("emissivity", self.emissivity, EMISSIVITY_RANGE, ""),
            (
                "object_distance",
                self.object_distance,
                DISTANCE_RANGE,
                " m",
            ),
            (
                "reflected_temperature",
                self.reflected_temperature,
                TEMPERATURE_RANGE,
                " °C",
            ),
            (
                "atmospheric_temperature",
                self.atmospheric_temperature,
                ATMOSPHERE_RANGE,
                " °C",
            ),
            (
                "relative_humidity",
                self.relative_humidity,
                HUMIDITY_RANGE,
                "",
            ),
            (
                "ir_window_temperature",
                self.ir_window_temperature,
                TEMPERATURE_RANGE,
                " °C",
            ),
            (
                "ir_window_transmission",
                self.ir_window_transmission,
                WINDOW_TRANSMISSION_RANGE,
                "",
            ),
        ]
    }

    /// Checks every override against its range (`EMISSIVITY_RANGE`, `DISTANCE_RANGE`, …);
    /// an error names the parameter.
    ///
    /// ```
    /// use photonlab_io::radiometry::TemperatureOptions;
    /// let o = TemperatureOptions { atmospheric_temperature: Some(1500.0), ..Default::default() };
    /// let e = o.validate().unwrap_err().to_string();
    /// assert_eq!(e, "invalid atmospheric_temperature: 1500 °C is outside [-200, 1000] °C");
    /// ```
    pub fn validate(&self) -> Result<()> {
        for (name, v, (lo, hi), unit) in self.fields() {
            if let Some(v) = v {
                if !(v.is_finite() && (lo..=hi).contains(&v)) {
                    return Err(CoreError::param(
                        name,
                        format!("{}{unit} is outside [{lo}, {hi}]{unit}", Num(v)),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The value and unit of the override `name`, as a message writes it (`2000 °C`), when
    /// it is given.
    pub(crate) fn value_text(&self, name: &str) -> Option<String> {
        self.fields()
            .into_iter()
            .find(|f| f.0 == name)
            .and_then(|(_, v, _, unit)| v.map(|v| format!("{}{unit}", Num(v))))
    }

    /// These options with the override `name` set to `value` (`None`: the file's value).
    pub(crate) fn with(&self, name: &str, value: Option<f64>) -> TemperatureOptions {
        let mut o = self.clone();
        let slot = match name {
            "emissivity" => &mut o.emissivity,
            "object_distance" => &mut o.object_distance,
            "reflected_temperature" => &mut o.reflected_temperature,
            "atmospheric_temperature" => &mut o.atmospheric_temperature,
            "relative_humidity" => &mut o.relative_humidity,
            "ir_window_temperature" => &mut o.ir_window_temperature,
            "ir_window_transmission" => &mut o.ir_window_transmission,
            _ => return o,
        };
        *slot = value;
        o
    }
}

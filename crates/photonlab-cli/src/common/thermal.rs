//! The thermal flags and inputs shared by `ir`, `nuc mire|admire` and `nuc video`: the unit
//! and object-parameter overrides, `--temperature`, the FLIR frame read for its calibration
//! and the report of a temperature image.

use crate::common::{choice, closed};
use crate::error::{CliError, CliResult};
use clap::Args;
use photonlab_core::Image;
use photonlab_io::flir::{read_flir, FlirFile};
use photonlab_io::radiometry::{
    Calibration, RadiometricModel, TemperatureOptions, TemperatureUnit, ATMOSPHERE_RANGE,
    DISTANCE_RANGE, EMISSIVITY_RANGE, HUMIDITY_RANGE, TEMPERATURE_RANGE, WINDOW_TRANSMISSION_RANGE,
};
use std::path::Path;

/// The unit flag.
/// The output unit and the overrides of the object parameters stored in the file.
#[derive(Debug, Clone, Args)]
pub struct RadiometryArgs {
    /// Unit of the temperatures written.
    #[arg(long, default_value_t = TemperatureUnit::Celsius, ignore_case = true,
          value_parser = choice::<TemperatureUnit>(TemperatureUnit::ALL.map(|u| u.symbol())))]
    pub unit: TemperatureUnit,
    /// Emissivity of the object, in [0.01, 1] as on FLIR cameras [default: the file's].
    #[arg(long, value_parser = range(EMISSIVITY_RANGE))]
    pub emissivity: Option<f64>,
    /// Distance to the object in metres, in [0, 1e5]; refused where the file's atmosphere
    /// constants give no positive transmission over it [default: the file's].
    #[arg(long, value_name = "M", value_parser = range(DISTANCE_RANGE))]
    pub distance: Option<f64>,
    /// Reflected apparent temperature in °C, in [-200, 2000] [default: the file's].
    #[arg(long, value_name = "CELSIUS", value_parser = range(TEMPERATURE_RANGE))]
    pub reflected: Option<f64>,
    /// Atmospheric temperature in °C, in [-200, 1000] [default: the file's].
    #[arg(long, value_name = "CELSIUS", value_parser = range(ATMOSPHERE_RANGE))]
    pub atmosphere: Option<f64>,
    /// Relative humidity as a fraction, in [0, 1] (0.5 = 50 %) [default: the file's].
    #[arg(long, value_name = "FRACTION", value_parser = range(HUMIDITY_RANGE))]
    pub humidity: Option<f64>,
    /// External IR window temperature in °C, in [-200, 2000] [default: the file's].
    #[arg(long, value_name = "CELSIUS", value_parser = range(TEMPERATURE_RANGE))]
    pub window_temperature: Option<f64>,
    /// External IR window transmission, in [0.01, 1] (1 = no window) [default: the file's].
    #[arg(long, value_parser = range(WINDOW_TRANSMISSION_RANGE))]
    pub window_transmission: Option<f64>,
}

/// The library's range of an override as the flag's value parser (the `--help` text states
/// the same numbers; a test reads them back from `--help`).
const fn range((lo, hi): (f64, f64)) -> crate::common::Num {
    closed(lo, hi)
}

impl RadiometryArgs {
    /// The library's options.
    pub fn options(&self) -> TemperatureOptions {
        TemperatureOptions {
            emissivity: self.emissivity,
            object_distance: self.distance,
            reflected_temperature: self.reflected,
            atmospheric_temperature: self.atmosphere,
            relative_humidity: self.humidity,
            ir_window_temperature: self.window_temperature,
            ir_window_transmission: self.window_transmission,
            unit: self.unit,
        }
    }

    /// The first override flag given, if any (for commands where they need another flag).
    pub fn first_override(&self) -> Option<&'static str> {
        [
            ("--emissivity", self.emissivity.is_some()),
            ("--distance", self.distance.is_some()),
            ("--reflected", self.reflected.is_some()),
            ("--atmosphere", self.atmosphere.is_some()),
            ("--humidity", self.humidity.is_some()),
            ("--window-temperature", self.window_temperature.is_some()),
            ("--window-transmission", self.window_transmission.is_some()),
        ]
        .into_iter()
        .find_map(|(f, set)| set.then_some(f))
    }
}

/// `--temperature` and the radiometric overrides of `nuc mire|admire`.
#[derive(Debug, Args)]
pub struct ThermalArgs {
    /// Correct the raw counts of a FLIR file (.fff or radiometric .jpg), then write object
    /// temperatures (float32 .tif/.tiff or .raw) with the file's calibration: the correction
    /// works on counts, never on temperatures.
    #[arg(long)]
    pub temperature: bool,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub radiometry: RadiometryArgs,
}

impl ThermalArgs {
    /// The options when `--temperature` is given; refuses overrides without it.
    pub fn options(&self) -> CliResult<Option<TemperatureOptions>> {
        if self.temperature {
            return Ok(Some(self.radiometry.options()));
        }
        if let Some(flag) = self.radiometry.first_override() {
            return Err(CliError::usage(format!(
                "{flag} applies to temperatures: add --temperature"
            )));
        }
        if self.radiometry.unit != TemperatureUnit::Celsius {
            return Err(CliError::usage(
                "--unit applies to temperatures: add --temperature",
            ));
        }
        Ok(None)
    }
}

/// A FLIR frame read for its calibration, with the error a user understands when the file
/// cannot hold one.
pub fn read_radiometric(input: &Path) -> CliResult<FlirFile> {
    if !photonlab_app::per_file::is_radiometric_frame(input) {
        let ext = input
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        return Err(CliError::usage(format!(
            "--input {}: temperatures need a FLIR file with its calibration (.fff, radiometric \
             .jpg, or .seq with `photonlab ir temperature`); a .{ext} file has none",
            input.display()
        )));
    }
    read_flir(input).map_err(|e| CliError::from(e).context("--input"))
}

/// The calibration of one frame, with the overrides to apply.
#[derive(Clone, Debug)]
pub struct ThermalInput {
    /// The frame's calibration.
    pub calibration: Calibration,
    /// Overrides and unit.
    pub options: TemperatureOptions,
    /// The file the calibration is from (named by errors).
    pub path: std::path::PathBuf,
}

impl ThermalInput {
    /// The frame's calibration, checked with the overrides before any correction runs, or an
    /// exit-2 error naming the file (a bad calibration value) or the flag (a bad override).
    pub fn of(file: &FlirFile, options: &TemperatureOptions) -> CliResult<Self> {
        let calibration = file
            .calibration()
            .map_err(|e| CliError::from(e).context("--input"))?
            .clone();
        RadiometricModel::new(&calibration, options).map_err(|e| input_fault(e, &file.path))?;
        Ok(ThermalInput {
            calibration,
            options: options.clone(),
            path: file.path.clone(),
        })
    }
}

/// A radiometric error: the file's calibration at fault is named as `--input` with the file
/// (and frame), an override by its flag.
pub fn input_fault(e: photonlab_core::CoreError, path: &Path) -> CliError {
    match e {
        e @ photonlab_core::CoreError::BadCalibration { .. } => {
            CliError::from(e.in_file(path, None)).context("--input")
        }
        other => other.into(),
    }
}

/// [`input_fault`] for the NUC libraries' errors, which carry the core's.
pub fn nuc_input_fault(e: photonlab_nuc::NucError, path: &Path) -> CliError {
    match e {
        photonlab_nuc::NucError::Core(c) => input_fault(c, path),
        other => other.into(),
    }
}

/// What a temperature image holds: unit, parameters used, range (finite pixels), NaNs (the
/// library's report, also the Python package's).
pub use photonlab_app::thermal::TemperatureReport;

/// Temperatures of `image` (corrected counts) for the `nuc --temperature` path: correct the
/// counts with `correct`, then convert ([`photonlab_app::thermal::correct_then_temperature`]).
pub fn corrected_temperatures<F>(
    image: &Image,
    thermal: &ThermalInput,
    correct: F,
) -> CliResult<(Image, TemperatureReport)>
where
    F: FnOnce(&Image) -> photonlab_nuc::Result<Image>,
{
    let r = photonlab_app::thermal::correct_then_temperature(
        image,
        &thermal.calibration,
        &thermal.options,
        correct,
    )
    .map_err(|e| nuc_input_fault(e, &thermal.path))?;
    let report = TemperatureReport::of(&r.temperatures);
    Ok((r.temperatures.image, report))
}

/// What a text summary adds about undefined (NaN) pixels: nothing when there are none.
///
/// The library refuses a frame with no defined pixel, so a count here is part of a frame.
pub fn undefined_note(undefined_pixels: usize) -> String {
    if undefined_pixels == 0 {
        String::new()
    } else {
        format!("; {undefined_pixels} undefined pixels (NaN: counts at or below what the surroundings alone give)")
    }
}

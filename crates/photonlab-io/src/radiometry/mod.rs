//! Raw thermal counts to object temperatures (and back) with the FLIR radiometric model.
//!
//! A FLIR camera stores, per pixel, a count `S` proportional to the radiance reaching the
//! detector. The camera-info record of the file (`io::flir_meta`, which reads it into a [`Calibration`]) carries the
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
//!
//! Layout: [`Calibration`] (the camera's constants, the bottom layer the FLIR readers fill in)
//! in `calibration.rs`, [`TemperatureUnit`] and [`TemperatureOptions`] in `unit.rs`, the folded
//! model and the conversions in `model.rs`. This module depends on no reader: the readers in
//! `io` depend on it.

mod calibration;
mod model;
mod unit;

pub use calibration::{Calibration, MIN_EMISSIVITY};
pub use model::{
    counts_to_temperature, temperature_to_counts, RadiometricModel, Temperatures, UsedParameters,
};
pub use unit::{
    TemperatureOptions, TemperatureUnit, ATMOSPHERE_RANGE, DISTANCE_RANGE, EMISSIVITY_RANGE,
    HUMIDITY_RANGE, TEMPERATURE_RANGE, WINDOW_TRANSMISSION_RANGE, ZERO_CELSIUS,
};

#[cfg(test)]
mod tests;

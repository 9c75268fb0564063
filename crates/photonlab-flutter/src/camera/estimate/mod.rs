//! Velocity estimation from a coded image (thesis VIII §4): the speed from the oscillations
//! the code leaves in every line's spectrum, the blur axis and the sign, and one velocity per
//! band of lines (the data a velocity density is learned from).

mod motion;
mod per_line;
mod scores;
mod velocity;

pub use motion::{estimate_motion, MotionEstimate, MIN_SIGN_CONTRAST};
pub use per_line::{
    density_from_line_estimates, estimate_velocity_per_line, histogram_text, velocity_histogram,
    LineVelocity,
};
pub use scores::{
    score_contrast, spectral_oscillation, EstimateOptions, CONTRAST_EXCLUSION, MIN_CONTRAST,
    MIN_OSCILLATION,
};
pub use velocity::{estimate_velocity, estimate_velocity_checked, VelocityEstimate};

#[allow(clippy::unwrap_used)]
#[cfg(test)]
mod tests;

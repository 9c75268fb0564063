//! Velocity densities `ρ(v)` and the weight `w(ξ)` of the optimal code (thesis ch. VII §1): a
//! continuous part (truncated Gaussian or uniform) plus point masses, even in effect (only
//! `|v|` matters to the noise of a real code, proof of Thm VII.2.1), and the names they are
//! given by.

mod histogram;
mod laws;
mod spec;
mod velocity;

pub use histogram::{MAX_HISTOGRAM_FILE_BYTES, MAX_HISTOGRAM_ROWS};
pub use laws::exp_integral_e1;
pub use spec::{DensityParameters, DensitySpec};
pub use velocity::{DensityKind, VelocityDensity};

#[allow(clippy::unwrap_used)]
#[cfg(test)]
mod tests;

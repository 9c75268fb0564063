//! The flutter-shutter camera simulator (thesis ch. II–IV and VIII §1): exact Poisson photon
//! counts of a landscape moving at velocity v, deconvolution, and the error split into the
//! photon noise and the deterministic (boundary) bias.

mod acquisition;
mod config;
mod restoration;
mod runs;

// The shared direction type, kept at its historical path `simulate::Direction`.
pub use crate::camera::direction::Direction;
pub use acquisition::{acquire, Acquisition};
pub use config::{
    photons_per_unit, predicted_rmse, Simulation, SimulationConfig, SimulationMetrics,
    MAX_EXPECTED_PHOTONS, MIN_SNR,
};
pub use restoration::{evaluate, simulate};
pub use runs::{simulate_runs, RunStatistics, MAX_RUNS};

#[allow(clippy::unwrap_used)]
#[cfg(test)]
mod tests;

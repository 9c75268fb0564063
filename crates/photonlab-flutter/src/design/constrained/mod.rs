//! Hardware-feasible optimal codes (beyond the thesis): analog codes `α_k ∈ [0, 1]` with the
//! analog noise `‖α‖₁` (Thm IV.1.2) and binary codes `α_k ∈ {0, 1}` (Agrawal-type shutters),
//! each minimising the expected noise (VII.1) at the numerical design's time step.

mod analog;
mod binary;
mod candidates;
mod model;

pub use analog::{analog_projection, design_analog, optimise_analog};
pub use binary::{
    agrawal_at_budget, best_random_binary, binary_projection, design_binary, RANDOM_BASELINE_TRIALS,
};
pub use candidates::ConstrainedDesign;
pub use model::ExpectedNoiseModel;

#[allow(clippy::unwrap_used)]
#[cfg(test)]
mod tests;

//! Layer 3, code design: the optimal code for a velocity density (ch. VII, Cor VII.1.2),
//! hardware-feasible and real-gain optimisers of the expected noise (VII.1), any code against
//! a density (VIII §3), the reverse engineering of a code (Algorithm 1) and the burst
//! strategies the flutter shutter is compared with (Thm II.5.1, II.7.1).

pub mod burst;
pub mod code_eval;
pub mod constrained;
pub mod numerical;
pub mod optimal;
pub mod real_gain;
pub mod reverse;

// The optimal code and the evaluation at their historical paths `design::design`,
// `design::evaluate`, ….
pub use crate::theory::evaluation::{
    best_snapshot_on_average, clausen2, efficiency_at, efficiency_curve, evaluate,
    inverse_sinc2_band_integral, snapshot_noise, snapshot_noise_on_average, EfficiencyPoint,
    Performance, Reference, SnapshotOnAverage, NEAR_SINGULAR_REL,
};
pub use numerical::{
    design_time_step, fit_to_ideal, ideal_modulus, numerical_code, transform_against_ideal,
    TransformAgainstIdeal, MAX_DESIGN_LEN, MIN_EXPOSURE_FACTOR, TRANSFORM_FIT_POINTS,
};
pub use optimal::{design, Constraint, Design, DesignConfig};

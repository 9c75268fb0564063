//! # photonlab-flutter
//!
//! Y. Tendero's "Mathematical theory of the flutter shutter" (Part I) in four layers, each
//! using only those before it: [`code`] (codes, their transform III.18, Thm III.2.1),
//! [`theory`] (the noise of a code or a camera, Thm III.1.3–V.2.1; densities, ch. VII–VIII),
//! then [`design`](mod@design) and [`camera`] (simulation, deblurring, velocity estimation).
//! Every module is also at its historical path (`photonlab_flutter::snr`, …). Units: pixels,
//! pixels per unit time, a landscape band-limited to `[-π, π]`; failures are [`FlutterError`]s.
//!
//! ## A worked example
//!
//! The SNR of the Agrawal code at v = 1 against the best snapshot (Thm III.1.3), then one
//! simulated acquisition and its restoration, whose noise matches that theory:
//!
//! ```
//! use photonlab_core::Image;
//! use photonlab_flutter::simulate::{evaluate, simulate, SimulationConfig};
//! use photonlab_flutter::{gain_vs_best_snapshot, BuiltinCode, ShutterKind};
//!
//! let code = BuiltinCode::Agrawal.code(1.0)?;
//! let gain = gain_vs_best_snapshot(&code, 1.0, ShutterKind::Numerical)?;
//! assert!((gain - 0.5638).abs() < 1e-3); // the `snr --all` table of docs/flutter/theory.md
//!
//! // 256 px along the blur: a 52 px margin each side, as much again for the measured interior.
//! let scene = Image::grey(256, 16, (0..256 * 16).map(|i| 100.0 + (i % 7) as f32).collect())?;
//! let cfg = SimulationConfig::new(code, 1.0).with_seed(3);
//! let sim = simulate(&scene, &cfg)?;
//! let m = evaluate(&sim, &cfg)?;
//! assert!(m.noise_rmse > 0.0 && m.predicted_rmse > 0.0);
//! # Ok::<(), photonlab_flutter::FlutterError>(())
//! ```
#![deny(missing_docs)]

pub mod camera;
pub mod code;
pub mod design;
pub mod error;
pub mod theory;

// Every module at its historical path (`photonlab_flutter::snr`, …), whatever its layer.
pub use camera::{deblur, deconvolve, direction, estimate, simulate, snapshot_sweep};
pub use code::{catalog, discretize, spectrum};
pub use design::{burst, code_eval, constrained, real_gain, reverse};
pub use theory::mip::camera as mip_camera;
pub use theory::{density, evaluation, mip, paradox, snapshot, snr};

/// The closed-form analysis of the accelerating camera at its historical path: the items of
/// [`theory::mip::fresnel`], [`theory::mip::analytic`] and [`theory::mip::table`].
pub mod mip_analytic {
    pub use crate::theory::mip::analytic::{
        kernel_ft_abs_analytic, mip_band_integral, mip_band_integral_with,
        mip_camera_report_analytic, MipBandIntegral, MipIntegration, MipIntegrationOptions,
        AVERAGE_AFTER_CYCLES, EXACT_CYCLES, MAX_PANELS,
    };
    pub use crate::theory::mip::fresnel::{fresnel, fresnel_envelope, SERIES_LIMIT};
    pub use crate::theory::mip::table::{
        mip_camera_table, MipTableCell, MipTableFixed, MipTableParametrisation,
        THESIS_MIP_EXPOSURES, THESIS_MIP_RATIOS, THESIS_TABLE_V_A_1,
    };
}

pub use burst::{
    burst_report, compare_still_mixture, still_scene_report, Burst, BurstReport,
    StillMixtureComparison, StillSceneReport,
};
pub use catalog::{read_code_file, resolve_code, BuiltinCode, NamedCode};
pub use code::{parse_coeffs, Code, MAX_CODE_LENGTH, MAX_COEFFICIENT};
pub use code_eval::{
    evaluate_code_against, evaluate_code_on_density, snapshot_on_average_at, CodeEvaluation,
    CodeTiming,
};
pub use constrained::{ConstrainedDesign, ExpectedNoiseModel};
pub use deblur::{acquired_view, deblur, DeblurConfig, Deblurred};
pub use density::{DensityKind, DensityParameters, DensitySpec, VelocityDensity};
pub use design::{
    best_snapshot_on_average, design, evaluate, numerical_code, Constraint, Design, DesignConfig,
    Performance, SnapshotOnAverage,
};
pub use direction::Direction;
pub use discretize::{discretize, sinc_code, SlotPhase};
pub use error::{FlutterError, Result};
pub use mip::{mip_camera_report, mip_camera_report_direct, MipCamera, MipReport};
pub use mip_analytic::{
    mip_camera_report_analytic, mip_camera_table, MipIntegration, MipTableCell, MipTableFixed,
    MipTableParametrisation,
};
pub use real_gain::{design_real, NumericalMethod, RealDesign};
pub use reverse::{reverse_engineer, ReverseEngineered};
pub use simulate::{simulate_runs, RunStatistics};
pub use snapshot::{best_snapshot, BestSnapshot};
pub use snapshot_sweep::{snapshot_blur_sweep, BlurSweepPoint};
pub use snr::{gain_vs_best_snapshot, noise_integral, snr_report, ShutterKind, SnrReport};
pub use spectrum::{abs_alpha_hat, alpha_hat, invertibility, Invertibility};

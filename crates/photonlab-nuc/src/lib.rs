//! # photonlab-nuc
//!
//! Single-frame non-uniformity correction (NUC) of infrared images, after Y. Tendero's thesis,
//! Part II. Uncooled infrared sensors read each column (or row) through its own unknown,
//! nonlinear, drifting transfer function, `o(i,j) = φ_j(u(i,j) + η(i,j))` (Part II, I.1), which
//! shows as stripes. This crate corrects them from one frame:
//!
//! - [`mire`](mod@mire): the midway infrared equalisation (§4.3): every column's histogram is specified
//!   onto the Gaussian-weighted midway of its neighbours' histograms, with the scale chosen
//!   automatically by minimising the line total variation. No parameter, no model of φ_j, no
//!   ghosts; `s = 0` is the identity, so a clean image is left unchanged.
//! - [`admire`](mod@admire): the locally adaptive variant (§5.1) followed by the anisotropic
//!   sliding-DCT denoiser (§5.2) of [`dct`]. The default adaptive rule is column-strip ADMIRE
//!   (strips as long as the lines, anchored at MIRE's s*); the thesis' 8x8 rule is
//!   [`AdmireRule::Thesis`].
//! - [`baseline`]: the TV-line correction (§6.1, MegaWave `resthline`) and constant-statistics
//!   column equalisation, for comparison.
//! - [`noise`]: a noise-σ estimator robust to texture and to stripes (weak-texture patches,
//!   smallest eigenvalues of their covariance, line patterns projected out).
//! - [`metrics`]: a no-reference stripe index for real frames (the spectral stripe ratio).
//! - [`simulate`]: a simulator of random monotone per-column nonlinearities plus noise, writing
//!   the ground truth with the corrupted frame.
//! - [`simd`]: the CPU level of the MIRE kernels (portable or AVX2, same bits), detected once
//!   and overridable by [`simd::set_level`] or the `PHOTONLAB_SIMD` environment variable, the
//!   only environment variable the library reads.
//!
//! Everything works on [`photonlab_core::Image`] planes in their own range (raw 14/16-bit counts
//! or floats are never rescaled). Parallel loops (rayon) are confined to a few named helpers
//! and their results do not depend on the number of threads. The crate never prints and never
//! exits: every failure is a [`NucError`].
//!
//! # A worked example
//!
//! Corrupt a clean frame with random per-column offsets ([`simulate`]), correct it with
//! MIRE at the scale its TV-line scan picks (§4.3), and measure the stripes without a ground
//! truth:
//!
//! ```
//! use photonlab_core::{Image, SampleFormat};
//! use photonlab_nuc::{mire, simulate_nu_family, stripe_index, tv_line, Axis, MireConfig};
//! use photonlab_nuc::{NuFamily, SimulationConfig};
//!
//! // A smooth 96x64 scene in 8-bit range.
//! let (w, h) = (96, 64);
//! let clean = Image::grey(w, h, (0..w * h)
//!     .map(|i| {
//!         let (x, y) = ((i % w) as f32, (i / w) as f32);
//!         128.0 + 60.0 * (x * 0.07).sin() * (y * 0.05).cos()
//!     })
//!     .collect())?;
//! let cfg = SimulationConfig { strength: 1.0, seed: 3, ..SimulationConfig::default() };
//! let nu = simulate_nu_family(&clean, SampleFormat::U8, &cfg, NuFamily::Offset)?;
//!
//! let r = mire(&nu.corrupted, &MireConfig::default())?;
//! assert!(r.s_star > 0.0);                       // the scan chose to equalise
//! assert!(r.tv_after < r.tv_before);             // fewer column jumps (TV-line)
//! assert_eq!(r.tv_after, tv_line(&r.image, Axis::Columns));
//! // Less striped by the no-reference index (about 0 dB without stripes).
//! let (before, after) = (stripe_index(&nu.corrupted, Axis::Columns)?, stripe_index(&r.image, Axis::Columns)?);
//! assert!(after < before, "{before} dB -> {after} dB");
//! # Ok::<(), photonlab_nuc::NucError>(())
//! ```
//!
//! `examples/mire_frame.rs` runs MIRE on the bundled infrared frames.
#![deny(missing_docs)]

pub mod admire;
mod axis;
pub mod baseline;
mod colour;
pub mod dct;
mod error;
mod input;
pub mod metrics;
pub mod mire;
pub mod noise;
pub mod simd;
pub mod simulate;
pub mod video;

pub use admire::{admire, AdmireConfig, AdmireResult, AdmireRule, Anchor};
pub use axis::Axis;
pub use baseline::{
    baseline_reported, column_statistics, tv_line_correction, BaselineMethod, BaselineReport,
};
pub use dct::{dct_denoise, estimate_sigma, estimate_sigma_mad, DctConfig};
pub use error::{NucError, Result};
pub use metrics::stripe_index;
pub use mire::{mire, mire_at, tv_line, MireConfig, MireResult, Scale};
pub use noise::{estimate_noise, NoiseConfig, NoiseEstimate};
pub use simulate::{simulate_nu, simulate_nu_family, NuFamily, NuSimulation, SimulationConfig};

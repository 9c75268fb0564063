//! # photonlab-core
//!
//! The small core both halves of photonlab build on: images as `f32` planes ([`image`]),
//! row/column FFTs ([`fft`]), exact Poisson photon sampling reproducible at any thread count
//! ([`poisson`]), quantile functions and midway histograms ([`midway`]), image-quality metrics
//! ([`metrics`]), numerical quadrature with a bounded minimiser ([`quad`]), contrast stretches
//! for the pictures people look at ([`display`]), bounded reads of an input file ([`input`]),
//! where a computation of many parallel loops starts ([`parallel`]) and numbers in messages
//! as people read them ([`number`]). File formats live in
//! `photonlab-io`.
//!
//! The crate never prints and never exits: every failure is a [`CoreError`].
//!
//! # A worked example
//!
//! The photon model of the simulators (thesis Part I, the photon-capture model): Poisson
//! counts of mean λ have standard deviation √λ, so their RMSE against λ is √λ; and an 8-bit
//! view of them that a few extreme pixels cannot flatten.
//!
//! ```
//! use photonlab_core::display::{robust_range, stretch};
//! use photonlab_core::{metrics::rmse, poisson::sample_plane, Image};
//!
//! // Shot noise: 64x64 Poisson(100) draws, reproducible from the seed.
//! let lambda = 100.0f32;
//! let mut counts = vec![lambda; 64 * 64];
//! sample_plane(&mut counts, 64, 1.0, 7, 0);
//! let noisy = Image::grey(64, 64, counts)?;
//! let e = rmse(&Image::constant(64, 64, lambda)?, &noisy, 0)?;
//! assert!((e - 10.0).abs() < 0.5, "RMSE {e}, √λ = 10");
//!
//! let (a, b) = robust_range(&noisy, 0.005);
//! assert!(a < lambda && lambda < b);
//! assert_eq!(stretch(&noisy, a, b).to_u8_interleaved().len(), 64 * 64);
//! # Ok::<(), photonlab_core::CoreError>(())
//! ```
#![deny(missing_docs)]

pub mod display;
pub mod error;
pub mod fft;
pub mod image;
pub mod input;
pub mod metrics;
pub mod midway;
pub mod number;
pub mod parallel;
pub mod poisson;
pub mod quad;

pub use error::{CoreError, Result};
pub use image::{Image, SampleFormat};

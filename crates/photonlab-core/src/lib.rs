//! # photonlab-core
//!
//! What both halves of photonlab share and nothing else: images as `f32` planes with
//! bit-depth-preserving IO ([`image`], [`io`]), row/column FFTs ([`fft`]), exact Poisson
//! photon sampling reproducible at any thread count ([`poisson`]), quantile functions and
//! midway histograms ([`midway`]), image-quality metrics ([`metrics`]) and numerical
//! quadrature with a bounded minimiser ([`quad`]), and the FLIR radiometric model turning
//! thermal counts into temperatures ([`radiometry`]); contrast stretches for the pictures
//! people look at ([`display`]); a parallel runner over folders of files ([`batch`]); where a computation of many parallel
//! loops starts ([`parallel`]).
//!
//! The crate never prints and never exits: every failure is a [`CoreError`].
//!
//! # A worked example
//!
//! Read the bundled FLIR frame, convert its raw counts to temperatures with the file's own
//! calibration ([`radiometry`], the FLIR radiometric chain), and make a picture for people;
//! then check the photon model of the simulators: Poisson counts of mean λ have standard
//! deviation √λ (the shot noise of the photon-capture model, thesis Part I), so their RMSE
//! against λ is √λ.
//!
//! ```
//! use photonlab_core::display::{robust_range, stretch};
//! use photonlab_core::io::flir::read_flir;
//! use photonlab_core::radiometry::TemperatureOptions;
//! use photonlab_core::{metrics::rmse, poisson::sample_plane, Image};
//! use std::path::Path;
//!
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff");
//! let frame = read_flir(Path::new(path))?;
//! let t = frame.temperatures(&TemperatureOptions::default())?; // °C, the file's emissivity
//! let (lo, hi) = t.finite_range().unwrap();
//! assert!((lo - 22.942).abs() < 1e-3 && (hi - 29.497).abs() < 1e-3);
//!
//! // An 8-bit view that a few hot or dead pixels cannot flatten.
//! let (a, b) = robust_range(&frame.counts, 0.005);
//! let view = stretch(&frame.counts, a, b);
//! assert_eq!(view.to_u8_interleaved().len(), 320 * 240);
//!
//! // Shot noise: 64x64 Poisson(100) draws, reproducible from the seed.
//! let lambda = 100.0f32;
//! let mut counts = vec![lambda; 64 * 64];
//! sample_plane(&mut counts, 64, 1.0, 7, 0);
//! let e = rmse(&Image::constant(64, 64, lambda)?, &Image::grey(64, 64, counts)?, 0)?;
//! assert!((e - 10.0).abs() < 0.5, "RMSE {e}, √λ = 10");
//! # Ok::<(), photonlab_core::CoreError>(())
//! ```
//!
//! `examples/read_flir.rs` prints the calibration and temperatures of a FLIR file.
#![deny(missing_docs)]

pub mod batch;
pub mod display;
pub mod error;
pub mod fft;
pub mod image;
pub mod io;
pub mod metrics;
pub mod midway;
pub mod parallel;
pub mod poisson;
pub mod quad;
pub mod radiometry;

pub use error::{CoreError, Result};
pub use image::{Image, SampleFormat};

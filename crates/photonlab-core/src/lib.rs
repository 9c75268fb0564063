//! # photonlab-core
//!
//! What both halves of photonlab share and nothing else: images as `f32` planes with
//! bit-depth-preserving IO ([`image`], [`io`]), row/column FFTs ([`fft`]), exact Poisson
//! photon sampling reproducible at any thread count ([`poisson`]), quantile functions and
//! midway histograms ([`midway`]), image-quality metrics ([`metrics`]) and numerical
//! quadrature with a bounded minimiser ([`quad`]), and the FLIR radiometric model turning
//! thermal counts into temperatures ([`radiometry`]); contrast stretches for the pictures
//! people look at ([`display`]); a parallel runner over folders of files ([`batch`]).
//!
//! The crate never prints and never exits: every failure is a [`CoreError`].
#![deny(missing_docs)]

pub mod batch;
pub mod display;
pub mod error;
pub mod fft;
pub mod image;
pub mod io;
pub mod metrics;
pub mod midway;
pub mod poisson;
pub mod quad;
pub mod radiometry;

pub use error::{CoreError, Result};
pub use image::{Image, SampleFormat};

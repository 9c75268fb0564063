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
//!   (issue 17: strips as long as the lines, anchored at MIRE's s*), which never loses more
//!   than 2% to MIRE on the benchmark; the thesis' 8x8 rule is [`AdmireConfig::thesis`].
//! - [`baseline`]: the TV-line correction (§6.1, MegaWave `resthline`) and constant-statistics
//!   column equalisation, for comparison.
//! - [`noise`]: a noise-σ estimator robust to texture and to stripes (weak-texture patches,
//!   smallest eigenvalues of their covariance, line patterns projected out).
//! - [`metrics`]: a no-reference stripe index for real frames (the spectral stripe ratio).
//! - [`simulate`]: a simulator of random monotone per-column nonlinearities plus noise, writing
//!   the ground truth with the corrupted frame.
//! - [`thermal`]: NUC in the radiometric chain (correct the raw counts, then convert them to
//!   temperatures; never destripe temperatures).
//! - [`simd`]: the CPU level of the MIRE kernels (portable or AVX2, same bits), detected once
//!   and overridable by [`simd::set_level`] or the `PHOTONLAB_SIMD` environment variable, the
//!   only environment variable the library reads.
//!
//! Everything works on [`photonlab_core::Image`] planes in their own range (raw 14/16-bit counts
//! or floats are never rescaled). Parallel loops (rayon) are confined to a few named helpers
//! and their results do not depend on the number of threads. The crate never prints and never
//! exits: every failure is a [`NucError`].
#![deny(missing_docs)]

pub mod admire;
pub mod baseline;
pub mod dct;
mod error;
pub mod metrics;
pub mod mire;
pub mod noise;
pub mod simd;
pub mod simulate;
pub mod thermal;
pub mod video;
pub mod video_stream;

pub use admire::{admire, AdmireConfig, AdmireResult, Anchor};
pub use baseline::{column_statistics, tv_line_correction};
pub use dct::{dct_denoise, estimate_sigma, estimate_sigma_mad, DctConfig};
pub use error::{NucError, Result};
pub use metrics::stripe_index;
pub use mire::{mire, mire_at, tv_line, MireConfig, MireResult, Scale};
pub use noise::{estimate_noise, NoiseConfig, NoiseEstimate};
pub use simulate::{simulate_nu, simulate_nu_family, NuFamily, NuSimulation, SimulationConfig};

/// The direction of the readout: which lines carry their own transfer function.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// Each column has its own transfer function (vertical stripes; most uncooled cameras).
    #[default]
    Columns,
    /// Each row has its own transfer function (horizontal stripes; line-readout sensors).
    Rows,
}

impl Axis {
    /// `"columns"` or `"rows"`.
    pub fn name(self) -> &'static str {
        match self {
            Axis::Columns => "columns",
            Axis::Rows => "rows",
        }
    }

    /// The geometry of the lines of a `width` x `height` row-major plane along this axis.
    pub(crate) fn lines(self, width: usize, height: usize) -> Lines {
        match self {
            // Line j = column j: pixels j, j + w, ...; neighbouring lines are adjacent in memory.
            Axis::Columns => Lines {
                count: width,
                len: height,
                line_stride: 1,
                pos_stride: width,
            },
            // Line i = row i.
            Axis::Rows => Lines {
                count: height,
                len: width,
                line_stride: width,
                pos_stride: 1,
            },
        }
    }
}

impl std::fmt::Display for Axis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Axis {
    type Err = NucError;

    fn from_str(s: &str) -> Result<Self> {
        match s.to_ascii_lowercase().as_str() {
            "columns" | "column" | "cols" => Ok(Axis::Columns),
            "rows" | "row" | "lines" => Ok(Axis::Rows),
            _ => Err(NucError::param(
                "axis",
                format!("{s:?}: use columns or rows"),
            )),
        }
    }
}

/// How the lines of a plane are laid out: pixel `(line l, position p)` is at
/// `l * line_stride + p * pos_stride`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Lines {
    /// Number of lines (columns for [`Axis::Columns`]).
    pub count: usize,
    /// Pixels per line.
    pub len: usize,
    pub line_stride: usize,
    pub pos_stride: usize,
}

/// Checks that `image` is finite and has at least two lines along `axis`.
pub(crate) fn check_input(image: &photonlab_core::Image, axis: Axis) -> Result<()> {
    image.check_finite()?;
    let lines = axis.lines(image.width(), image.height());
    if lines.count < 2 {
        return Err(NucError::TooFewLines {
            axis,
            width: image.width(),
            height: image.height(),
        });
    }
    Ok(())
}

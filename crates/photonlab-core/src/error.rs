//! The error type of `photonlab-core`, split by whose fault the failure is
//! (the input data, a parameter, a resource limit, an unsupported feature, the file system).

use std::path::PathBuf;

/// Every failure `photonlab-core` can report.
///
/// The variants are grouped as in the `image` crate: a bad file (`Decoding`), a bad
/// argument (`Parameter`), a refusal to allocate (`Limits`), a valid but unsupported
/// feature (`Unsupported`) and the operating system (`Io`).
#[derive(Debug, thiserror::Error)]
pub enum CoreError {
    /// The file exists but its content is not a valid image of the announced format.
    #[error("cannot decode {path}: {reason}")]
    Decoding {
        /// The file that failed to decode.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// A caller-supplied value is out of its domain.
    #[error("invalid {name}: {reason}")]
    Parameter {
        /// The parameter's name, as the user knows it.
        name: &'static str,
        /// Why it is refused and what would be accepted.
        reason: String,
    },
    /// Decoding or allocating would exceed a safety limit (decompression bombs, forged headers).
    #[error("limit exceeded: {0}")]
    Limits(String),
    /// A valid file or request that photonlab does not handle.
    #[error("unsupported: {0}")]
    Unsupported(String),
    /// A thermal file that carries no radiometric calibration (no FLIR camera-info record, or
    /// one too short to hold the Planck constants), so its counts cannot become temperatures.
    #[error("{path}: no radiometric calibration: {reason}")]
    NoCalibration {
        /// The file that lacks it.
        path: PathBuf,
        /// What is missing.
        reason: String,
    },
    /// The operating system refused a read or write.
    #[error("{path}: {source}")]
    Io {
        /// The path involved.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
}

impl CoreError {
    /// Builds a [`CoreError::Parameter`].
    pub fn param(name: &'static str, reason: impl Into<String>) -> Self {
        CoreError::Parameter {
            name,
            reason: reason.into(),
        }
    }

    /// Builds a [`CoreError::Decoding`].
    pub fn decoding(path: impl Into<PathBuf>, reason: impl Into<String>) -> Self {
        CoreError::Decoding {
            path: path.into(),
            reason: reason.into(),
        }
    }

    /// Builds a [`CoreError::Io`].
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        CoreError::Io {
            path: path.into(),
            source,
        }
    }

    /// True when the failure is the user's (bad file, bad argument, limits, unsupported):
    /// command-line front ends map these to exit code 2.
    pub fn is_input_error(&self) -> bool {
        !matches!(self, CoreError::Io { .. })
    }
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, CoreError>;

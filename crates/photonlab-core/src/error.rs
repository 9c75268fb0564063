//! The error type of `photonlab-core`, split by whose fault the failure is
//! (the input data, a parameter, a resource limit, an unsupported feature, the file system).

use std::path::PathBuf;

/// Every failure `photonlab-core` can report.
///
/// The variants are grouped as in the `image` crate: a bad file (`Decoding`), a bad
/// argument (`Parameter`), a refusal to allocate (`Limits`), a valid but unsupported
/// feature (`Unsupported`), an input path that names no readable file (`InputPath`), a
/// multi-page TIFF read as one image (`MultiPage`) and the operating system (`Io`).
///
/// Whose fault it is decides the exit code of a command-line front end, and
/// [`CoreError::is_input_error`] is the one place that says so: match on it rather than on
/// the variants (the enum is `#[non_exhaustive]`; new variants will come).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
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
    /// An input path that does not name a readable regular file: it does not exist, it is a
    /// directory where a file is expected, or it is a device, pipe or socket (which may never
    /// end). The user's mistake, unlike [`CoreError::Io`].
    #[error("{path}: {reason}")]
    InputPath {
        /// The path as given.
        path: PathBuf,
        /// What it is instead of a file (e.g. "does not exist").
        reason: String,
    },
    /// An output path photonlab refuses to write: it is, or would replace, an input, a device,
    /// a directory or a user's folder, or it lies where the user cannot write. The user's
    /// mistake; nothing was written.
    #[error("{name} {path}: {reason}")]
    OutputPath {
        /// The parameter that named it (`out`, `display`, …).
        name: &'static str,
        /// The path as given.
        path: PathBuf,
        /// Why it is refused and what to do (other parameters in backticks).
        reason: String,
    },
    /// A multi-page TIFF read as a single image: which page is meant must be said.
    #[error(
        "{path} is a multi-page TIFF ({pages} pages): choose one page, or read the file as a \
         frame stream"
    )]
    MultiPage {
        /// The file.
        path: PathBuf,
        /// Its number of pages (at least 2).
        pages: usize,
    },
    /// The operating system refused a read or write of a file that exists (permission
    /// denied, disk full, a device error).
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
    ///
    /// ```
    /// use photonlab_core::CoreError;
    /// let e = CoreError::param("velocity", "0: use a non-zero speed");
    /// assert_eq!(e.to_string(), "invalid velocity: 0: use a non-zero speed");
    /// assert!(e.is_input_error());
    /// ```
    pub fn param(name: &'static str, reason: impl Into<String>) -> Self {
        CoreError::Parameter {
            name,
            reason: reason.into(),
        }
    }

    /// Builds a [`CoreError::Decoding`].
    ///
    /// ```
    /// use photonlab_core::CoreError;
    /// let e = CoreError::decoding("a.png", "the file ends early (truncated)");
    /// assert!(e.to_string().contains("a.png") && e.is_input_error());
    /// ```
    pub fn decoding(path: impl Into<PathBuf>, reason: impl Into<String>) -> Self {
        CoreError::Decoding {
            path: path.into(),
            reason: reason.into(),
        }
    }

    /// Builds a [`CoreError::Io`].
    ///
    /// ```
    /// use photonlab_core::CoreError;
    /// let e = CoreError::io("out.tiff", std::io::Error::other("disk full"));
    /// assert!(!e.is_input_error()); // the system's failure, not the user's
    /// ```
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        CoreError::Io {
            path: path.into(),
            source,
        }
    }

    /// Builds a [`CoreError::InputPath`].
    ///
    /// ```
    /// use photonlab_core::CoreError;
    /// let e = CoreError::input_path("frames/", "is a directory");
    /// assert!(e.to_string().contains("frames/") && e.is_input_error());
    /// ```
    pub fn input_path(path: impl Into<PathBuf>, reason: impl Into<String>) -> Self {
        CoreError::InputPath {
            path: path.into(),
            reason: reason.into(),
        }
    }

    /// An output path refused: `name` is the parameter that gave it.
    ///
    /// ```
    /// use photonlab_core::CoreError;
    /// let e = CoreError::output_path("out", "/dev/null", "is a device; give a file name");
    /// assert_eq!(e.to_string(), "out /dev/null: is a device; give a file name");
    /// assert!(e.is_input_error());
    /// ```
    pub fn output_path(
        name: &'static str,
        path: impl Into<PathBuf>,
        reason: impl Into<String>,
    ) -> Self {
        CoreError::OutputPath {
            name,
            path: path.into(),
            reason: reason.into(),
        }
    }

    /// True when the failure is the user's (a bad or missing input file, a bad argument, a
    /// limit, an unsupported feature): command-line front ends map these to exit code 2.
    ///
    /// Only [`CoreError::Io`], the operating system failing on a file that exists, is not:
    /// decoding failures of every format are input errors, including those the decoders
    /// report as I/O (an unexpected end of file while decoding bytes already in memory).
    ///
    /// ```
    /// use photonlab_core::input::read_input_file;
    /// // A missing input is the user's mistake (exit 2 in the CLI), not an I/O failure.
    /// let e = read_input_file(std::path::Path::new("/no/such/frame.png"), 1 << 20).unwrap_err();
    /// assert!(e.is_input_error());
    /// ```
    pub fn is_input_error(&self) -> bool {
        !matches!(self, CoreError::Io { .. })
    }
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, CoreError>;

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
    /// A value of a file's radiometric calibration that the model cannot use (a damaged or
    /// forged camera-info record, or one outside the model's domain): the file's fault, not
    /// the caller's. `path` and `frame` say where, once the reader that knows them has placed
    /// the error ([`CoreError::in_file`]); `remedy` is the parameter that overrides the
    /// field, if any.
    #[error("{}", bad_calibration(path.as_deref(), *frame, field, reason, *remedy))]
    BadCalibration {
        /// The file, when known.
        path: Option<PathBuf>,
        /// The frame of a sequence, when the file holds many.
        frame: Option<usize>,
        /// The calibration field at fault (e.g. `planck_r1`, `emissivity`).
        field: &'static str,
        /// Its value and why the model cannot use it.
        reason: String,
        /// The parameter that overrides the field (e.g. `emissivity`), if one does.
        remedy: Option<&'static str>,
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

/// The message of [`CoreError::BadCalibration`]: where, which field, why, and what to do. The
/// remedy names the parameter in backticks, which each front end renders as its own flag or
/// keyword.
fn bad_calibration(
    path: Option<&std::path::Path>,
    frame: Option<usize>,
    field: &str,
    reason: &str,
    remedy: Option<&str>,
) -> String {
    let place = match (path, frame) {
        (Some(p), Some(f)) => format!("{} frame {f}: ", p.display()),
        (Some(p), None) => format!("{}: ", p.display()),
        (None, Some(f)) => format!("frame {f}: "),
        (None, None) => String::new(),
    };
    let what = match remedy {
        Some(r) => format!("override it with `{r}`"),
        None => "it is the camera's and cannot be overridden: the calibration is damaged".into(),
    };
    format!("{place}the calibration's {field} is {reason}; {what}")
}

impl CoreError {
    /// Places a [`CoreError::BadCalibration`] in its file and frame (where not yet placed);
    /// every other error is returned unchanged.
    ///
    /// ```
    /// use photonlab_core::CoreError;
    /// let e = CoreError::BadCalibration {
    ///     path: None, frame: None, field: "emissivity",
    ///     reason: "0, outside [0.01, 1]".into(), remedy: Some("emissivity"),
    /// };
    /// let e = e.in_file("f.seq", Some(3));
    /// assert_eq!(
    ///     e.to_string(),
    ///     "f.seq frame 3: the calibration's emissivity is 0, outside [0.01, 1]; override it with `emissivity`"
    /// );
    /// assert!(e.is_input_error());
    /// ```
    pub fn in_file(self, at: impl Into<PathBuf>, at_frame: Option<usize>) -> Self {
        self.placed(Some(at.into()), at_frame)
    }

    /// Places a [`CoreError::BadCalibration`] in frame `at_frame` of a sequence whose file is
    /// named later ([`CoreError::in_file`]); every other error is returned unchanged.
    ///
    /// ```
    /// use photonlab_core::CoreError;
    /// let e = CoreError::BadCalibration {
    ///     path: None, frame: None, field: "planck_r1",
    ///     reason: "0".into(), remedy: None,
    /// };
    /// let e = e.in_frame(4).in_file("f.seq", Some(9));
    /// assert!(e.to_string().starts_with("f.seq frame 4: the calibration's planck_r1 is 0"), "{e}");
    /// ```
    pub fn in_frame(self, at_frame: usize) -> Self {
        self.placed(None, Some(at_frame))
    }

    fn placed(self, at: Option<PathBuf>, at_frame: Option<usize>) -> Self {
        match self {
            CoreError::BadCalibration {
                path,
                frame,
                field,
                reason,
                remedy,
            } => CoreError::BadCalibration {
                path: path.or(at),
                frame: frame.or(at_frame),
                field,
                reason,
                remedy,
            },
            other => other,
        }
    }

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

//! The error type of `photonlab-flutter`.

use photonlab_core::CoreError;

/// Every failure `photonlab-flutter` can report.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FlutterError {
    /// The code's coefficients are unusable (empty, not numbers, not finite, all zero).
    #[error("invalid code: {reason}")]
    InvalidCode {
        /// What is wrong and what would be accepted.
        reason: String,
    },
    /// The blur kernel's Fourier transform vanishes (numerically) on the band `[-π, π]`:
    /// the observed image cannot be deconvolved and the SNR is zero.
    #[error("not invertible: min |alpha_hat(v xi)| = {min_abs_ft:.3e} on [-pi, pi]; {reason}")]
    NotInvertible {
        /// The smallest modulus of the transform found on the band.
        min_abs_ft: f64,
        /// Why, and what to change.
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
    /// An estimator's score curve has no clear minimum (velocity estimation): the least score
    /// sits at an end of the searched range, or not far enough below the rest of the curve.
    /// The data do not determine the quantity; no number is returned.
    #[error(
        "no clear minimum along the {axis} (score contrast {contrast:.4} < {threshold}): {reason}"
    )]
    NoClearMinimum {
        /// The axis (or axes) that were scored.
        axis: &'static str,
        /// The contrast of the least score (see `estimate::score_contrast`).
        contrast: f64,
        /// The contrast required.
        threshold: f64,
        /// What the curve showed and what to change.
        reason: String,
    },
    /// A failure of the shared numerics or IO.
    #[error(transparent)]
    Core(#[from] CoreError),
}

impl FlutterError {
    /// Builds a [`FlutterError::Parameter`].
    ///
    /// ```
    /// use photonlab_flutter::FlutterError;
    /// let e = FlutterError::param("snr", "must be positive");
    /// assert_eq!(e.to_string(), "invalid snr: must be positive");
    /// assert!(matches!(e, FlutterError::Parameter { name: "snr", .. }));
    /// ```
    pub fn param(name: &'static str, reason: impl Into<String>) -> Self {
        FlutterError::Parameter {
            name,
            reason: reason.into(),
        }
    }

    /// Builds a [`FlutterError::InvalidCode`].
    ///
    /// ```
    /// use photonlab_flutter::FlutterError;
    /// let e = FlutterError::invalid_code("all coefficients are zero");
    /// assert_eq!(e.to_string(), "invalid code: all coefficients are zero");
    /// assert!(matches!(e, FlutterError::InvalidCode { .. }));
    /// ```
    pub fn invalid_code(reason: impl Into<String>) -> Self {
        FlutterError::InvalidCode {
            reason: reason.into(),
        }
    }

    /// True when the failure is the caller's (bad code, bad parameter, a request the theory
    /// says is undefined): command-line front ends map these to exit code 2.
    ///
    /// ```
    /// use photonlab_core::CoreError;
    /// use photonlab_flutter::FlutterError;
    /// assert!(FlutterError::param("dt", "must be positive").is_input_error());
    /// // A system failure is not the caller's.
    /// let disk = std::io::Error::other("disk failure");
    /// let io = FlutterError::from(CoreError::io("codes.txt", disk));
    /// assert!(!io.is_input_error());
    /// ```
    pub fn is_input_error(&self) -> bool {
        match self {
            FlutterError::Core(e) => e.is_input_error(),
            _ => true,
        }
    }
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, FlutterError>;

//! The error type of `photonlab-nuc`.

use crate::axis::Axis;
use photonlab_core::CoreError;

/// Every failure `photonlab-nuc` can report.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum NucError {
    /// A failure of the core library (IO, decoding, a non-finite sample, limits).
    #[error(transparent)]
    Core(#[from] CoreError),
    /// The image has fewer than two lines along the correction axis: nothing to equalise.
    #[error(
        "the image is {width}x{height}: correcting along {axis} needs at least 2 {axis} \
         (use `axis` {other} if the stripes run the other way)",
        other = axis.other()
    )]
    TooFewLines {
        /// The correction axis.
        axis: Axis,
        /// Image width in pixels.
        width: usize,
        /// Image height in pixels.
        height: usize,
    },
    /// A parameter is out of its domain.
    #[error("invalid {name}: {reason}")]
    Parameter {
        /// The parameter's name, as the user knows it.
        name: &'static str,
        /// Why it is refused and what would be accepted.
        reason: String,
    },
    /// A failure while reading or writing the file a parameter names (`input`, `out`), and
    /// where in it (`frame 3` of a sequence): the fault stays the source's (an unreadable
    /// disk is not the user's mistake), the message says which file.
    #[error("{name}{}: {source}", at.as_deref().map(|a| format!(" {a}")).unwrap_or_default())]
    Within {
        /// The parameter that names the file.
        name: &'static str,
        /// Where in the file, if it holds many parts.
        at: Option<String>,
        /// What went wrong there.
        source: Box<NucError>,
    },
}

impl NucError {
    /// Builds a [`NucError::Parameter`].
    ///
    /// ```
    /// use photonlab_nuc::NucError;
    /// let e = NucError::param("window", "0: use 1 or more");
    /// assert_eq!(e.to_string(), "invalid window: 0: use 1 or more");
    /// assert!(e.is_input_error());
    /// ```
    pub fn param(name: &'static str, reason: impl Into<String>) -> Self {
        NucError::Parameter {
            name,
            reason: reason.into(),
        }
    }

    /// True when the failure is the user's (bad input or parameter): front ends exit with 2.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// use photonlab_nuc::{mire, MireConfig, NucError};
    /// // One column cannot be equalised against its neighbours: the caller's mistake.
    /// let e = mire(&Image::grey(1, 4, vec![0.0; 4])?, &MireConfig::default()).unwrap_err();
    /// assert!(matches!(e, NucError::TooFewLines { .. }) && e.is_input_error());
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn is_input_error(&self) -> bool {
        match self {
            NucError::Core(e) => e.is_input_error(),
            NucError::TooFewLines { .. } | NucError::Parameter { .. } => true,
            NucError::Within { source, .. } => source.is_input_error(),
        }
    }

    /// Places the error in the file `name` names (at `at`, e.g. `frame 3`). A refused
    /// parameter (ours or the core's) already names itself and is returned unchanged.
    ///
    /// ```
    /// use photonlab_core::CoreError;
    /// use photonlab_nuc::NucError;
    /// let io = std::io::Error::new(std::io::ErrorKind::Other, "disk full");
    /// let e = NucError::from(CoreError::io("t.tiff", io)).within("out", None);
    /// assert_eq!(e.to_string(), format!("out: {}", e.root()));
    /// assert!(!e.is_input_error()); // still the disk's fault, not the user's
    /// let p = NucError::param("out", "x.png: use .tiff").within("out", Some("frame 2".into()));
    /// assert_eq!(p.to_string(), "invalid out: x.png: use .tiff");
    /// ```
    pub fn within(self, name: &'static str, at: Option<String>) -> Self {
        match self {
            NucError::Parameter { .. } | NucError::Core(CoreError::Parameter { .. }) => self,
            other => NucError::Within {
                name,
                at,
                source: Box::new(other),
            },
        }
    }

    /// The innermost error (through every [`NucError::Within`]).
    ///
    /// ```
    /// use photonlab_nuc::NucError;
    /// let inner = NucError::TooFewLines { axis: photonlab_nuc::Axis::Columns, width: 1, height: 4 };
    /// let e = inner.within("input", Some("frame 2".into())).within("input", None);
    /// assert!(matches!(e.root(), NucError::TooFewLines { width: 1, .. }));
    /// assert!(e.to_string().starts_with("input: input frame 2: the image is 1x4"));
    /// ```
    pub fn root(&self) -> &NucError {
        match self {
            NucError::Within { source, .. } => source.root(),
            other => other,
        }
    }
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, NucError>;

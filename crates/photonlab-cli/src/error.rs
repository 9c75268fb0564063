//! The CLI's error: one line for the user and an exit code. Library errors name their
//! parameters (`velocity`, `exposure_factor`); this is the one place that turns those names
//! into the flags the user typed (`--velocity`, `--exposure-factor`).

use photonlab_core::CoreError;

/// A failure of a subcommand.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// A bad flag combination or an input the libraries refused: exit code 2.
    #[error("{0}")]
    Usage(String),
    /// Anything else (the file system, an unexpected numerical failure): exit code 1.
    #[error("{0}")]
    Failed(String),
}

impl CliError {
    /// The process exit code for this error.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Usage(_) => 2,
            CliError::Failed(_) => 1,
        }
    }

    /// A usage error with a message.
    pub fn usage(msg: impl Into<String>) -> Self {
        CliError::Usage(msg.into())
    }

    /// The same error, prefixed with the flag whose value caused it.
    pub fn context(self, flag: &str) -> Self {
        match self {
            CliError::Usage(m) => CliError::Usage(format!("{flag}: {m}")),
            CliError::Failed(m) => CliError::Failed(format!("{flag}: {m}")),
        }
    }

    fn classify(input: bool, msg: String) -> Self {
        if input {
            CliError::Usage(msg)
        } else {
            CliError::Failed(msg)
        }
    }
}

/// The flag of a library parameter: `exposure_factor` → `--exposure-factor`.
pub fn flag_of(parameter: &str) -> String {
    format!("--{}", parameter.replace('_', "-"))
}

/// "invalid --flag: reason", for the libraries' parameter errors.
fn parameter_message(name: &str, reason: &str) -> String {
    format!("invalid {}: {reason}", flag_of(name))
}

impl From<CoreError> for CliError {
    fn from(e: CoreError) -> Self {
        let msg = match &e {
            CoreError::Parameter { name, reason } => parameter_message(name, reason),
            other => other.to_string(),
        };
        CliError::classify(e.is_input_error(), msg)
    }
}

impl From<photonlab_flutter::FlutterError> for CliError {
    fn from(e: photonlab_flutter::FlutterError) -> Self {
        use photonlab_flutter::FlutterError as F;
        match e {
            F::Core(c) => c.into(),
            F::Parameter { name, reason } => CliError::Usage(parameter_message(name, &reason)),
            other => CliError::classify(other.is_input_error(), other.to_string()),
        }
    }
}

impl From<photonlab_nuc::NucError> for CliError {
    fn from(e: photonlab_nuc::NucError) -> Self {
        use photonlab_nuc::NucError as N;
        match e {
            N::Core(c) => c.into(),
            N::Parameter { name, reason } => CliError::Usage(parameter_message(name, &reason)),
            other => CliError::classify(other.is_input_error(), other.to_string()),
        }
    }
}

impl From<std::io::Error> for CliError {
    fn from(e: std::io::Error) -> Self {
        CliError::Failed(e.to_string())
    }
}

impl From<serde_json::Error> for CliError {
    fn from(e: serde_json::Error) -> Self {
        CliError::Failed(format!("cannot serialise JSON: {e}"))
    }
}

/// Shorthand for subcommand results.
pub type CliResult<T = ()> = Result<T, CliError>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn library_parameters_become_flags() {
        let e: CliError =
            photonlab_flutter::FlutterError::param("exposure_factor", "0: use c > 0").into();
        assert_eq!(e.to_string(), "invalid --exposure-factor: 0: use c > 0");
        assert_eq!(e.exit_code(), 2);
        let e: CliError = photonlab_nuc::NucError::param("s_max", "2000: too large").into();
        assert_eq!(e.to_string(), "invalid --s-max: 2000: too large");
    }
}

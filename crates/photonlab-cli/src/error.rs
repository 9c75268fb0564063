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

/// Library parameters whose flag is not their name with dashes: the temperature overrides
/// (`photonlab_io::radiometry::TemperatureOptions`), which the flags spell short.
const RENAMED: [(&str, &str); 6] = [
    ("object_distance", "--distance"),
    ("reflected_temperature", "--reflected"),
    ("atmospheric_temperature", "--atmosphere"),
    ("relative_humidity", "--humidity"),
    ("ir_window_temperature", "--window-temperature"),
    ("ir_window_transmission", "--window-transmission"),
];

/// The flag of a library parameter: `exposure_factor` → `--exposure-factor`,
/// `object_distance` → `--distance`.
pub fn flag_of(parameter: &str) -> String {
    match RENAMED.iter().find(|(p, _)| *p == parameter) {
        Some((_, flag)) => (*flag).to_string(),
        None => format!("--{}", parameter.replace('_', "-")),
    }
}

/// The libraries' messages name other parameters in backticks (`` use `boundary` mirror ``);
/// each backticked snake_case name becomes its flag (`use --boundary mirror`). Anything else in
/// backticks (`` `velocity weight` ``, `` `photonlab snr` ``) is left as written.
pub fn flags_in(message: &str) -> String {
    let mut out = String::with_capacity(message.len());
    let mut rest = message;
    while let Some(open) = rest.find('`') {
        out.push_str(&rest[..open]);
        let after = &rest[open + 1..];
        match after.find('`') {
            Some(close) if is_parameter_name(&after[..close]) => {
                out.push_str(&flag_of(&after[..close]));
                rest = &after[close + 1..];
            }
            _ => {
                out.push('`');
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

fn is_parameter_name(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_lowercase())
        && chars.all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
}

/// "invalid --flag: reason", for the libraries' parameter errors.
fn parameter_message(name: &str, reason: &str) -> String {
    format!("invalid {}: {}", flag_of(name), flags_in(reason))
}

impl From<CoreError> for CliError {
    fn from(e: CoreError) -> Self {
        let msg = match &e {
            CoreError::Parameter { name, reason } => parameter_message(name, reason),
            CoreError::OutputPath { name, path, reason } => {
                format!("{} {}: {}", flag_of(name), path.display(), flags_in(reason))
            }
            other => flags_in(&other.to_string()),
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
            other => CliError::classify(other.is_input_error(), flags_in(&other.to_string())),
        }
    }
}

impl From<photonlab_nuc::NucError> for CliError {
    fn from(e: photonlab_nuc::NucError) -> Self {
        use photonlab_nuc::NucError as N;
        match e {
            N::Core(c) => c.into(),
            N::Parameter { name, reason } => CliError::Usage(parameter_message(name, &reason)),
            N::Within { name, at, source } => {
                let place = match at {
                    Some(a) => format!("{} {a}", flag_of(name)),
                    None => flag_of(name),
                };
                CliError::from(*source).context(&place)
            }
            other => CliError::classify(other.is_input_error(), flags_in(&other.to_string())),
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

    #[test]
    fn temperature_overrides_become_the_flags_as_spelled() {
        let e: CliError = CoreError::param("object_distance", "50000 m: too far").into();
        assert_eq!(e.to_string(), "invalid --distance: 50000 m: too far");
        assert_eq!(
            flags_in("use a shorter `object_distance` or a lower `relative_humidity`"),
            "use a shorter --distance or a lower --humidity"
        );
        for (p, flag) in RENAMED {
            assert_eq!(flag_of(p), flag);
        }
    }

    #[test]
    fn parameters_named_in_messages_become_flags() {
        assert_eq!(
            flags_in("use `length` >= 3 or `exposure_factor` <= 2 (see `photonlab snr`)"),
            "use --length >= 3 or --exposure-factor <= 2 (see `photonlab snr`)"
        );
        assert_eq!(
            flags_in("a `velocity weight` row, `"),
            "a `velocity weight` row, `"
        );
        let e: CliError = photonlab_nuc::NucError::TooFewLines {
            axis: photonlab_nuc::Axis::Columns,
            width: 1,
            height: 5,
        }
        .into();
        assert!(e.to_string().contains("use --axis rows"), "{e}");
    }
}

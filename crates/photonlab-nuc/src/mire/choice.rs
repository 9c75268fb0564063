//! MIRE's scale as a user gives it for one frame: `auto` (the scan of §4.3, "Automatically
//! fitting the perfect parameter") or a fixed scale in lines.

use super::{Scale, MAX_SCALE};
use crate::error::{NucError, Result};

/// The `--s` of a single-frame correction: the automatic scan or a fixed scale;
/// [`ScaleChoice::scale`] adds the scan's range.
///
/// As a string (`FromStr`, `Display`, serde): `auto` (any case) or a scale in [0, 1024]
/// lines; serde also takes the number itself.
///
/// ```
/// use photonlab_nuc::mire::ScaleChoice;
/// use photonlab_nuc::Scale;
/// assert_eq!("AUTO".parse::<ScaleChoice>()?, ScaleChoice::Auto);
/// assert_eq!("2.5".parse::<ScaleChoice>()?.scale(8.0, 0.5), Scale::Fixed(2.5));
/// assert_eq!(ScaleChoice::Auto.scale(4.0, 0.25), Scale::Auto { s_max: 4.0, s_step: 0.25 });
/// let e = "-1".parse::<ScaleChoice>().unwrap_err().to_string();
/// assert!(e.contains("\"-1\"") && e.contains("auto"), "{e}");
/// # Ok::<(), photonlab_nuc::NucError>(())
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum ScaleChoice {
    /// The automatic scan (the default).
    #[default]
    Auto,
    /// A fixed scale in lines.
    Fixed(f64),
}

impl ScaleChoice {
    /// The scale: the scan of `0, s_step, …, s_max` for [`ScaleChoice::Auto`], the fixed
    /// scale otherwise.
    pub fn scale(self, s_max: f64, s_step: f64) -> Scale {
        match self {
            ScaleChoice::Auto => Scale::Auto { s_max, s_step },
            ScaleChoice::Fixed(s) => Scale::Fixed(s),
        }
    }

    /// [`ScaleChoice::Fixed`] of a scale in [0, [`MAX_SCALE`]] lines; `text` is what the user
    /// wrote, for the error.
    fn fixed(s: f64, text: &str) -> Result<Self> {
        if s.is_finite() && (0.0..=MAX_SCALE).contains(&s) {
            Ok(ScaleChoice::Fixed(s))
        } else {
            Err(NucError::param(
                "s",
                format!("{text:?}: use auto or a scale in [0, {MAX_SCALE}] lines, e.g. 2.5"),
            ))
        }
    }
}

impl From<Scale> for ScaleChoice {
    /// The choice a scale was made from (the scan's range is dropped).
    fn from(scale: Scale) -> Self {
        match scale {
            Scale::Auto { .. } => ScaleChoice::Auto,
            Scale::Fixed(s) => ScaleChoice::Fixed(s),
        }
    }
}

impl std::str::FromStr for ScaleChoice {
    type Err = NucError;

    /// Parses what `photonlab nuc mire|admire --s` takes (surrounding blanks ignored).
    fn from_str(text: &str) -> Result<Self> {
        let v = text.trim();
        if v.eq_ignore_ascii_case("auto") {
            return Ok(ScaleChoice::Auto);
        }
        ScaleChoice::fixed(v.parse().unwrap_or(f64::NAN), text)
    }
}

/// `auto`, or the scale (`2.5`), which [`ScaleChoice::from_str`](std::str::FromStr) reads
/// back.
impl std::fmt::Display for ScaleChoice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ScaleChoice::Auto => f.write_str("auto"),
            ScaleChoice::Fixed(s) => write!(f, "{s}"),
        }
    }
}

impl serde::Serialize for ScaleChoice {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// `"auto"`, a string of a scale, or the number itself.
impl<'de> serde::Deserialize<'de> for ScaleChoice {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        #[derive(serde::Deserialize)]
        #[serde(untagged)]
        enum Form {
            Text(String),
            Scale(f64),
        }
        match <Form as serde::Deserialize>::deserialize(d)? {
            Form::Text(t) => t.parse(),
            Form::Scale(s) => ScaleChoice::fixed(s, &s.to_string()),
        }
        .map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_command_line_forms_parse_and_read_back() {
        for (text, want) in [
            ("auto", ScaleChoice::Auto),
            (" Auto ", ScaleChoice::Auto),
            ("AUTO", ScaleChoice::Auto),
            ("0", ScaleChoice::Fixed(0.0)),
            ("2.5", ScaleChoice::Fixed(2.5)),
            (" 1024 ", ScaleChoice::Fixed(1024.0)),
            ("1e2", ScaleChoice::Fixed(100.0)),
        ] {
            let c = text.parse::<ScaleChoice>().unwrap();
            assert_eq!(c, want, "{text:?}");
            assert_eq!(c.to_string().parse::<ScaleChoice>().unwrap(), c);
        }
        for bad in [
            "", "fixed", "tracked", "-0.5", "1024.01", "inf", "NaN", "2,5",
        ] {
            let e = bad.parse::<ScaleChoice>().unwrap_err();
            assert!(e.is_input_error());
            let m = e.to_string();
            assert!(
                m.starts_with("invalid s: ") && m.contains(&format!("{bad:?}")),
                "{m}"
            );
            assert!(m.contains("auto") && m.contains("[0, 1024]"), "{m}");
        }
        assert_eq!(ScaleChoice::default().scale(8.0, 0.5), Scale::default());
        assert_eq!(
            ScaleChoice::from(Scale::Fixed(3.0)),
            ScaleChoice::Fixed(3.0)
        );
    }

    #[test]
    fn serde_takes_strings_and_numbers() {
        assert_eq!(
            serde_json::from_str::<ScaleChoice>("\"auto\"").unwrap(),
            ScaleChoice::Auto
        );
        assert_eq!(
            serde_json::from_str::<ScaleChoice>("1.5").unwrap(),
            ScaleChoice::Fixed(1.5)
        );
        assert!(serde_json::from_str::<ScaleChoice>("2000").is_err());
        assert_eq!(
            serde_json::to_string(&ScaleChoice::Fixed(2.0)).unwrap(),
            "\"2\""
        );
    }
}

//! The names a velocity density is given by (`gaussian`, …, `still-mixture`, `file:PATH`),
//! parsed here once for every front end, and the density each builds from its parameters
//! (thesis ch. VII §1).

use super::velocity::VelocityDensity;
use crate::code::truncate;
use crate::error::{FlutterError, Result};
use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// A velocity density as named on the command line, before its parameters: one of the
/// families of [`VelocityDensity`], or a histogram file.
///
/// Parsing trims the text; a family's name is matched in any case, `file:` in lower case only,
/// and the path after it is kept as written (case included). [`fmt::Display`] gives the
/// canonical form back, which parses to the same value.
///
/// ```
/// use photonlab_flutter::density::DensitySpec;
/// assert_eq!(" Still-Mixture ".parse::<DensitySpec>()?, DensitySpec::StillMixture);
/// let file: DensitySpec = "file:/data/Lines.csv".parse()?;
/// assert_eq!(file.path(), Some(std::path::Path::new("/data/Lines.csv")));
/// assert_eq!(file.to_string(), "file:/data/Lines.csv");
/// let e = "cauchy".parse::<DensitySpec>().unwrap_err().to_string();
/// assert!(e.contains("\"cauchy\"") && e.contains(DensitySpec::FORMS), "{e}");
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum DensitySpec {
    /// `gaussian`: [`VelocityDensity::gaussian`], parameter `sigma`.
    Gaussian,
    /// `uniform`: [`VelocityDensity::uniform`], parameter `vmax`.
    Uniform,
    /// `trimodal`: [`VelocityDensity::trimodal`], parameters `p0` and `speed`.
    Trimodal,
    /// `delta`: [`VelocityDensity::delta`], parameter `speed`.
    Delta,
    /// `still-mixture`: [`VelocityDensity::still_mixture`], parameters `epsilon` and `speed`.
    StillMixture,
    /// `file:PATH`: a histogram file ([`VelocityDensity::read_histogram`]), no parameter.
    File(PathBuf),
}

/// The parameters of the density families, each named as its constructor names it; a
/// [`DensitySpec`] takes exactly its own ([`DensitySpec::parameters`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DensityParameters {
    /// The standard deviation of `gaussian`.
    pub sigma: Option<f64>,
    /// The largest velocity of `uniform`.
    pub vmax: Option<f64>,
    /// The still mass of `trimodal`.
    pub p0: Option<f64>,
    /// The speed of `trimodal`, `delta` and `still-mixture`.
    pub speed: Option<f64>,
    /// The moving fraction of `still-mixture`.
    pub epsilon: Option<f64>,
}

impl DensityParameters {
    /// Every parameter with its name, in the order errors report them.
    fn named(&self) -> [(&'static str, Option<f64>); 5] {
        [
            ("sigma", self.sigma),
            ("vmax", self.vmax),
            ("p0", self.p0),
            ("speed", self.speed),
            ("epsilon", self.epsilon),
        ]
    }

    fn get(&self, name: &str) -> Option<f64> {
        self.named()
            .into_iter()
            .find(|(n, _)| *n == name)
            .and_then(|(_, v)| v)
    }
}

impl DensitySpec {
    /// The families, in the order the accepted forms list them.
    pub const FAMILIES: [DensitySpec; 5] = [
        DensitySpec::Gaussian,
        DensitySpec::Uniform,
        DensitySpec::Trimodal,
        DensitySpec::Delta,
        DensitySpec::StillMixture,
    ];

    /// The accepted forms, as the parse errors list them.
    pub const FORMS: &'static str =
        "gaussian, uniform, trimodal, delta, still-mixture or file:PATH";

    /// The name of the family (`gaussian`, …, `still-mixture`), `file` for a histogram file.
    ///
    /// ```
    /// use photonlab_flutter::density::DensitySpec;
    /// assert_eq!(DensitySpec::StillMixture.name(), "still-mixture");
    /// assert_eq!(DensitySpec::File("h.csv".into()).name(), "file");
    /// ```
    pub fn name(&self) -> &'static str {
        match self {
            DensitySpec::Gaussian => "gaussian",
            DensitySpec::Uniform => "uniform",
            DensitySpec::Trimodal => "trimodal",
            DensitySpec::Delta => "delta",
            DensitySpec::StillMixture => "still-mixture",
            DensitySpec::File(_) => "file",
        }
    }

    /// The parameters the density takes, in the order they are required.
    ///
    /// ```
    /// use photonlab_flutter::density::DensitySpec;
    /// assert_eq!(DensitySpec::Trimodal.parameters(), &["p0", "speed"]);
    /// assert!(DensitySpec::File("h.csv".into()).parameters().is_empty());
    /// ```
    pub fn parameters(&self) -> &'static [&'static str] {
        match self {
            DensitySpec::Gaussian => &["sigma"],
            DensitySpec::Uniform => &["vmax"],
            DensitySpec::Trimodal => &["p0", "speed"],
            DensitySpec::Delta => &["speed"],
            DensitySpec::StillMixture => &["epsilon", "speed"],
            DensitySpec::File(_) => &[],
        }
    }

    /// The histogram file of a `file:PATH` density.
    ///
    /// ```
    /// use photonlab_flutter::density::DensitySpec;
    /// use std::path::Path;
    /// assert_eq!(DensitySpec::File("Lines.csv".into()).path(), Some(Path::new("Lines.csv")));
    /// assert_eq!(DensitySpec::Uniform.path(), None);
    /// ```
    pub fn path(&self) -> Option<&Path> {
        match self {
            DensitySpec::File(p) => Some(p),
            _ => None,
        }
    }

    /// The density: its own parameters required, any other refused (errors name `density`
    /// and, in backticks, the parameter), then the family's constructor or the histogram file.
    ///
    /// ```
    /// use photonlab_flutter::density::{DensityParameters, DensitySpec};
    /// use photonlab_flutter::VelocityDensity;
    /// let p = DensityParameters { sigma: Some(0.25), ..DensityParameters::default() };
    /// assert_eq!(DensitySpec::Gaussian.density(&p)?, VelocityDensity::gaussian(0.25)?);
    /// let e = DensitySpec::Uniform.density(&p).unwrap_err().to_string();
    /// assert!(e.contains("uniform needs `vmax`"), "{e}");
    /// let both = DensityParameters { vmax: Some(1.0), ..p };
    /// let e = DensitySpec::Uniform.density(&both).unwrap_err().to_string();
    /// assert!(e.contains("`sigma` is not a parameter of uniform"), "{e}");
    /// # Ok::<(), photonlab_flutter::FlutterError>(())
    /// ```
    pub fn density(&self, parameters: &DensityParameters) -> Result<VelocityDensity> {
        let own = self.parameters();
        let need = |name: &str| {
            parameters.get(name).ok_or_else(|| {
                FlutterError::param("density", format!("{} needs `{name}`", self.name()))
            })
        };
        let values = own.iter().map(|p| need(p)).collect::<Result<Vec<f64>>>()?;
        if let Some((extra, _)) = parameters
            .named()
            .into_iter()
            .find(|(n, v)| v.is_some() && !own.contains(n))
        {
            let takes = match own {
                [] => "none".to_string(),
                [one] => format!("`{one}`"),
                [a, b] => format!("`{a}` and `{b}`"),
                more => more.join(", "),
            };
            return Err(FlutterError::param(
                "density",
                format!(
                    "`{extra}` is not a parameter of {} (it takes {takes})",
                    self.name()
                ),
            ));
        }
        match self {
            DensitySpec::Gaussian => VelocityDensity::gaussian(values[0]),
            DensitySpec::Uniform => VelocityDensity::uniform(values[0]),
            DensitySpec::Trimodal => VelocityDensity::trimodal(values[0], values[1]),
            DensitySpec::Delta => VelocityDensity::delta(values[0]),
            DensitySpec::StillMixture => VelocityDensity::still_mixture(values[0], values[1]),
            DensitySpec::File(path) => VelocityDensity::read_histogram(path),
        }
    }
}

impl FromStr for DensitySpec {
    type Err = FlutterError;

    /// Parses a family's name (any case) or `file:PATH`, surrounding white space ignored.
    fn from_str(s: &str) -> Result<Self> {
        let text = s.trim();
        if let Some(path) = text.strip_prefix("file:") {
            if path.is_empty() {
                return Err(FlutterError::param(
                    "density",
                    "\"file:\" needs a path: file:PATH names a histogram file",
                ));
            }
            return Ok(DensitySpec::File(PathBuf::from(path)));
        }
        DensitySpec::FAMILIES
            .into_iter()
            .find(|d| d.name().eq_ignore_ascii_case(text))
            .ok_or_else(|| {
                FlutterError::param(
                    "density",
                    format!("{:?}: use {}", truncate(text, 40), DensitySpec::FORMS),
                )
            })
    }
}

impl fmt::Display for DensitySpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DensitySpec::File(p) => write!(f, "file:{}", p.display()),
            family => f.write_str(family.name()),
        }
    }
}

#[allow(clippy::unwrap_used)]
#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_form_the_command_line_takes_parses() {
        for (text, spec) in [
            ("gaussian", DensitySpec::Gaussian),
            ("Gaussian", DensitySpec::Gaussian),
            ("  UNIFORM\t", DensitySpec::Uniform),
            ("trimodal", DensitySpec::Trimodal),
            ("Delta", DensitySpec::Delta),
            ("still-mixture", DensitySpec::StillMixture),
            ("STILL-MIXTURE", DensitySpec::StillMixture),
            ("file:h.csv", DensitySpec::File("h.csv".into())),
            (
                " file:/data/Lines.csv ",
                DensitySpec::File("/data/Lines.csv".into()),
            ),
            (
                "file:C:/Velocities.CSV",
                DensitySpec::File("C:/Velocities.CSV".into()),
            ),
            ("file: spaced.csv", DensitySpec::File(" spaced.csv".into())),
        ] {
            assert_eq!(text.parse::<DensitySpec>().unwrap(), spec, "{text:?}");
        }
    }

    #[test]
    fn other_forms_are_refused_naming_the_value_and_the_forms() {
        for bad in [
            "",
            "cauchy",
            "still_mixture",
            "gauss",
            "FILE:h.csv",
            "File:h.csv",
            "file:",
            " file:  ",
        ] {
            let e = bad.parse::<DensitySpec>().unwrap_err();
            assert!(
                matches!(
                    e,
                    FlutterError::Parameter {
                        name: "density",
                        ..
                    }
                ),
                "{bad:?}"
            );
            let m = e.to_string();
            if bad.trim().starts_with("file:") {
                assert!(m.contains("\"file:\" needs a path"), "{m}");
            } else {
                assert!(m.contains(&format!("\"{}\"", bad.trim())), "{m}");
                assert!(m.contains(DensitySpec::FORMS), "{m}");
            }
        }
        let long = "x".repeat(100);
        let m = long.parse::<DensitySpec>().unwrap_err().to_string();
        assert!(m.contains('…') && !m.contains(&long), "{m}");
    }

    #[test]
    fn display_is_canonical_and_parses_back() {
        let mut all = DensitySpec::FAMILIES.to_vec();
        all.push(DensitySpec::File("/Data/Lines.csv".into()));
        for spec in all {
            let text = spec.to_string();
            assert_eq!(text.parse::<DensitySpec>().unwrap(), spec, "{text}");
        }
        assert_eq!(DensitySpec::StillMixture.to_string(), "still-mixture");
        assert_eq!(
            "FILE:x".parse::<DensitySpec>().is_err(),
            "file:x".parse::<DensitySpec>().is_ok()
        );
    }

    #[test]
    fn a_file_density_keeps_the_case_of_its_path() {
        let dir = tempfile::tempdir().unwrap();
        let sub = dir.path().join("Data");
        std::fs::create_dir(&sub).unwrap();
        let path = sub.join("Lines.CSV");
        std::fs::write(&path, "velocity,weight\n0.5,1\n1.5,3\n").unwrap();
        let spec: DensitySpec = format!("file:{}", path.display()).parse().unwrap();
        assert_eq!(spec.path(), Some(path.as_path()));
        let d = spec.density(&DensityParameters::default()).unwrap();
        assert_eq!(
            d,
            VelocityDensity::histogram(&[(0.5, 1.0), (1.5, 3.0)]).unwrap()
        );
        // A file takes no parameter.
        let p = DensityParameters {
            speed: Some(1.0),
            ..DensityParameters::default()
        };
        let e = spec.density(&p).unwrap_err().to_string();
        assert!(
            e.contains("`speed` is not a parameter of file (it takes none)"),
            "{e}"
        );
    }

    #[test]
    fn each_family_takes_exactly_its_own_parameters() {
        let all = DensityParameters {
            sigma: Some(0.25),
            vmax: Some(1.0),
            p0: Some(0.5),
            speed: Some(2.0),
            epsilon: Some(0.1),
        };
        let only = |names: &[&str]| DensityParameters {
            sigma: names.contains(&"sigma").then_some(0.25),
            vmax: names.contains(&"vmax").then_some(1.0),
            p0: names.contains(&"p0").then_some(0.5),
            speed: names.contains(&"speed").then_some(2.0),
            epsilon: names.contains(&"epsilon").then_some(0.1),
        };
        let built = [
            VelocityDensity::gaussian(0.25).unwrap(),
            VelocityDensity::uniform(1.0).unwrap(),
            VelocityDensity::trimodal(0.5, 2.0).unwrap(),
            VelocityDensity::delta(2.0).unwrap(),
            VelocityDensity::still_mixture(0.1, 2.0).unwrap(),
        ];
        for (spec, want) in DensitySpec::FAMILIES.iter().zip(built) {
            let own = spec.parameters();
            assert_eq!(spec.density(&only(own)).unwrap(), want, "{spec}");
            // The first missing parameter is named, in the order they are required.
            let e = spec.density(&only(&own[1..])).unwrap_err().to_string();
            assert!(e.contains(&format!("{spec} needs `{}`", own[0])), "{e}");
            // Any other parameter is refused, after the required ones.
            let e = spec.density(&all).unwrap_err().to_string();
            assert!(e.contains("is not a parameter of"), "{e}");
        }
        // The constructor's own checks come last.
        let bad = DensityParameters {
            sigma: Some(-1.0),
            ..DensityParameters::default()
        };
        let e = DensitySpec::Gaussian.density(&bad).unwrap_err();
        assert!(
            matches!(e, FlutterError::Parameter { name: "sigma", .. }),
            "{e}"
        );
    }
}

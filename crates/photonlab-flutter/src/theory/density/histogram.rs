//! Densities made of point masses from a histogram: rows `(velocity, weight)`, their text
//! form and files (thesis ch. VII designs a code for any `ρ`).

use super::velocity::{DensityKind, VelocityDensity};
use crate::code::parse_finite;
use crate::error::{FlutterError, Result};
use std::path::Path;

/// The largest histogram file read, in bytes (16 MiB): room for [`MAX_HISTOGRAM_ROWS`] rows
/// with comments, and a bound on what a device or a runaway file costs.
pub const MAX_HISTOGRAM_FILE_BYTES: u64 = 16 << 20;

/// The largest number of histogram rows accepted (100 000): the design's cost grows with
/// the number of point masses.
pub const MAX_HISTOGRAM_ROWS: usize = 100_000;

impl VelocityDensity {
    /// A histogram: point masses `weight_i δ_{v_i}`, normalised. Weights must be finite and
    /// non-negative; some mass must sit at a non-zero velocity.
    ///
    /// ```
    /// use photonlab_flutter::VelocityDensity;
    /// let d = VelocityDensity::histogram(&[(0.5, 1.0), (1.5, 3.0)])?;
    /// assert_eq!(d.v_max(), 1.5);
    /// assert!(d.is_atomic());
    /// assert!(VelocityDensity::histogram(&[(0.0, 1.0)]).is_err()); // no moving mass
    /// # Ok::<(), photonlab_flutter::FlutterError>(())
    /// ```
    pub fn histogram(rows: &[(f64, f64)]) -> Result<Self> {
        if rows.len() > MAX_HISTOGRAM_ROWS {
            return Err(FlutterError::param(
                "density",
                format!(
                    "{} histogram rows, at most {MAX_HISTOGRAM_ROWS} are accepted",
                    rows.len()
                ),
            ));
        }
        let mut atoms: Vec<(f64, f64)> = Vec::new();
        for (i, &(v, m)) in rows.iter().enumerate() {
            if !v.is_finite() || !m.is_finite() || m < 0.0 {
                return Err(FlutterError::param(
                    "density",
                    format!(
                        "histogram row {}: ({v}, {m}); velocities must be finite and weights \
                         finite and non-negative",
                        i + 1
                    ),
                ));
            }
            if m > 0.0 {
                atoms.push((v, m));
            }
        }
        // Weights are relative: divide by the largest before summing, so weights near the
        // top of the double range (1e308) do not overflow the total.
        let largest = atoms.iter().fold(0.0_f64, |m, a| m.max(a.1));
        if largest == 0.0 {
            return Err(FlutterError::param(
                "density",
                "the histogram has no mass (every weight is zero)",
            ));
        }
        for a in &mut atoms {
            a.1 /= largest;
        }
        // A weight below ~1e-308 of the largest underflows to zero: it carries no mass.
        atoms.retain(|a| a.1 > 0.0);
        // 1 <= total <= rows: finite.
        let total: f64 = atoms.iter().map(|a| a.1).sum();
        let moving: f64 = atoms.iter().filter(|a| a.0 != 0.0).map(|a| a.1).sum();
        if moving <= 0.0 {
            return Err(FlutterError::param(
                "density",
                "all the histogram's mass is at v = 0: a still scene needs no flutter shutter \
                 (use a long exposure)",
            ));
        }
        for a in &mut atoms {
            a.1 /= total;
        }
        Ok(VelocityDensity {
            kind: DensityKind::Histogram { rows: atoms.len() },
            shape: None,
            shape_mass: 0.0,
            atoms,
        })
    }

    /// Parses a histogram: two numbers per line (velocity, weight) separated by commas,
    /// semicolons or white space; `#` starts a comment; one header line of words is allowed
    /// before the data. At most [`MAX_HISTOGRAM_ROWS`] rows (parsing stops at the first row
    /// past the cap); every number finite.
    ///
    /// ```
    /// use photonlab_flutter::VelocityDensity;
    /// let d = VelocityDensity::parse_histogram("velocity, weight\n0.5, 1\n1.5; 3 # fast\n")?;
    /// assert_eq!(d, VelocityDensity::histogram(&[(0.5, 1.0), (1.5, 3.0)])?);
    /// assert!(VelocityDensity::parse_histogram("0.5 x").is_err());
    /// # Ok::<(), photonlab_flutter::FlutterError>(())
    /// ```
    pub fn parse_histogram(text: &str) -> Result<Self> {
        let mut rows = Vec::new();
        let mut header_seen = false;
        for (line_no, line) in text.lines().enumerate() {
            let body = line.split('#').next().unwrap_or("");
            let fields: Vec<&str> = body
                .split(|c: char| c.is_whitespace() || c == ',' || c == ';')
                .filter(|t| !t.is_empty())
                .collect();
            if fields.is_empty() {
                continue;
            }
            let nums: Option<Vec<f64>> = fields
                .iter()
                .map(|t| t.replace('\u{2212}', "-").parse::<f64>().ok())
                .collect();
            match nums {
                Some(n) if n.len() == 2 => {
                    // Words are a header; numbers that are not finite are an error here,
                    // named by their line.
                    for t in &fields {
                        parse_finite(t).map_err(|why| {
                            FlutterError::param(
                                "density",
                                format!("histogram line {}: {why}", line_no + 1),
                            )
                        })?;
                    }
                    if rows.len() == MAX_HISTOGRAM_ROWS {
                        return Err(FlutterError::param(
                            "density",
                            format!(
                                "more than {MAX_HISTOGRAM_ROWS} histogram rows; merge neighbouring \
                                 velocities into fewer bins"
                            ),
                        ));
                    }
                    rows.push((n[0], n[1]));
                }
                None if rows.is_empty() && !header_seen => header_seen = true,
                _ => {
                    return Err(FlutterError::param(
                        "density",
                        format!(
                            "histogram line {}: expected two numbers `velocity weight`, got \"{}\"",
                            line_no + 1,
                            body.trim().chars().take(60).collect::<String>()
                        ),
                    ))
                }
            }
        }
        if rows.is_empty() {
            return Err(FlutterError::param(
                "density",
                "the histogram has no row `velocity weight`",
            ));
        }
        Self::histogram(&rows)
    }

    /// Reads a histogram file (see [`VelocityDensity::parse_histogram`]): a regular file of
    /// at most [`MAX_HISTOGRAM_FILE_BYTES`] bytes. A missing path, a directory, a device or a
    /// pipe is refused before anything is read (an input error); the operating system failing
    /// to read a file that exists is an I/O error.
    ///
    /// ```
    /// use photonlab_flutter::VelocityDensity;
    /// let text = "velocity,weight\n0.5,1\n1.5,3\n";
    /// let dir = tempfile::tempdir()?;
    /// let path = dir.path().join("velocities.csv");
    /// std::fs::write(&path, text)?;
    /// assert_eq!(VelocityDensity::read_histogram(&path)?, VelocityDensity::parse_histogram(text)?);
    /// // A missing file, or a directory, is the caller's mistake.
    /// assert!(VelocityDensity::read_histogram(&dir.path().join("none.csv")).unwrap_err().is_input_error());
    /// assert!(VelocityDensity::read_histogram(dir.path()).unwrap_err().is_input_error());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn read_histogram(path: &Path) -> Result<Self> {
        let fail = |why: String| {
            FlutterError::param(
                "density",
                format!("cannot read histogram {}: {why}", path.display()),
            )
        };
        let bytes = photonlab_core::input::read_input_file(path, MAX_HISTOGRAM_FILE_BYTES)
            .map_err(|e| match e {
                photonlab_core::CoreError::InputPath { reason, .. } => fail(reason),
                photonlab_core::CoreError::Limits(_) => fail(format!(
                    "larger than {} MiB, the limit for a histogram file (at most \
                     {MAX_HISTOGRAM_ROWS} rows; merge neighbouring velocities into fewer bins)",
                    MAX_HISTOGRAM_FILE_BYTES >> 20
                )),
                other => other.into(),
            })?;
        let text = String::from_utf8(bytes).map_err(|_| fail("not UTF-8 text".into()))?;
        Self::parse_histogram(&text).map_err(|e| match e {
            FlutterError::Parameter { reason, .. } => fail(reason),
            other => other,
        })
    }
}

//! Velocities per band of lines and their histogram: the data a velocity density `ρ(v)` is
//! learned from (thesis ch. VII designs a code for `ρ`; VIII §4 reads one velocity per line).

use super::scores::{line_scores, refine_on_log_grid, score_contrast, EstimateOptions};
use crate::code::Code;
use crate::error::{FlutterError, Result};
use crate::theory::density::VelocityDensity;
use photonlab_core::number::Num;
use photonlab_core::Image;

/// A velocity read off a band of consecutive lines ([`estimate_velocity_per_line`]).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct LineVelocity {
    /// The first image line (row of the row-blurred image) of the band.
    pub first_line: usize,
    /// The lines of the band.
    pub lines: usize,
    /// Its lines that carried enough signal to be scored (at least 1).
    pub lines_used: usize,
    /// The estimated |v| (the grid minimum of the band's mean score, refined by a parabola
    /// in ln v through it and its two neighbours).
    pub velocity: f64,
    /// The [`score_contrast`] of the band's minimum (0 at an end of the range).
    pub contrast: f64,
}

/// One velocity estimate per band of `lines_per_region` consecutive lines (1: per line) of a
/// row-blurred image: the data from which a velocity density ρ(v) is learned (thesis ch. VII
/// designs a code for ρ; [`velocity_histogram`] turns these estimates into one). Bands none
/// of whose lines carries signal above the noise are left out. A single line's estimate is
/// noisy (VIII §4); bands of 8–32 lines are reliable on 512-pixel lines.
///
/// ```
/// use photonlab_io::read_image;
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/images/camera.png");
/// let scene = read_image(std::path::Path::new(path))?.image;
/// use photonlab_flutter::estimate::{estimate_velocity_per_line, EstimateOptions};
/// use photonlab_flutter::simulate::{simulate, SimulationConfig};
/// use photonlab_flutter::BuiltinCode;
/// let code = BuiltinCode::Agrawal.code(1.0)?;
/// let sim = simulate(&scene, &SimulationConfig::new(code.clone(), 1.3))?;
/// // 512 lines in bands of 64: at most 8 estimates, most of them near the true 1.3.
/// let bands = estimate_velocity_per_line(&sim.acquired, &code, EstimateOptions::default(), 64)?;
/// assert!(!bands.is_empty() && bands.len() <= 8);
/// assert!(bands.iter().all(|b| b.lines == 64 && b.first_line % 64 == 0));
/// let close = bands.iter().filter(|b| (b.velocity - 1.3).abs() < 0.05).count();
/// assert!(2 * close > bands.len(), "{bands:?}");
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn estimate_velocity_per_line(
    acquired: &Image,
    code: &Code,
    opts: EstimateOptions,
    lines_per_region: usize,
) -> Result<Vec<LineVelocity>> {
    if lines_per_region == 0 {
        return Err(FlutterError::param(
            "lines_per_region",
            "a region must hold at least one line",
        ));
    }
    let ls = line_scores(acquired, code, opts)?;
    let grid = &ls.grid;
    let mut out = Vec::new();
    let mut i = 0;
    while i < ls.lines.len() {
        let region = ls.lines[i] / lines_per_region;
        let which: Vec<usize> = (i..ls.lines.len())
            .take_while(|&k| ls.lines[k] / lines_per_region == region)
            .collect();
        i += which.len();
        let combined = ls.combined(&which);
        let curve: Vec<[f64; 2]> = grid.iter().zip(&combined).map(|(&v, &s)| [v, s]).collect();
        let (best, mut contrast) = score_contrast(&curve);
        if best == 0 || best + 1 == grid.len() {
            contrast = 0.0;
        }
        let velocity = refine_on_log_grid(grid, &combined, best);
        let first_line = region * lines_per_region;
        out.push(LineVelocity {
            first_line,
            lines: lines_per_region.min(acquired.height() - first_line),
            lines_used: which.len(),
            velocity,
            contrast,
        });
    }
    Ok(out)
}

/// A histogram of per-band velocity estimates: rows `(v, weight)` in the density-file format
/// of [`VelocityDensity::parse_histogram`] (the format `design --density file:` reads).
///
/// Each band whose contrast reaches `min_contrast` adds its line count to the bin
/// `round(|v|/bin_width)·bin_width`; bins are returned in increasing `v`, empty ones left
/// out. The round trip:
///
/// ```
/// # use photonlab_flutter::estimate::{velocity_histogram, histogram_text, LineVelocity};
/// # use photonlab_flutter::VelocityDensity;
/// let bands = [
///     LineVelocity { first_line: 0, lines: 16, lines_used: 16, velocity: 0.52, contrast: 0.05 },
///     LineVelocity { first_line: 16, lines: 16, lines_used: 16, velocity: 1.21, contrast: 0.04 },
/// ];
/// let rows = velocity_histogram(&bands, 0.05, 0.004).unwrap();
/// let file = histogram_text(&rows); // write it to lines.csv
/// let rho = VelocityDensity::parse_histogram(&file).unwrap(); // = design --density file:lines.csv
/// assert_eq!(rho.atoms(), VelocityDensity::histogram(&rows).unwrap().atoms());
/// ```
pub fn velocity_histogram(
    estimates: &[LineVelocity],
    bin_width: f64,
    min_contrast: f64,
) -> Result<Vec<(f64, f64)>> {
    if !(bin_width.is_finite() && bin_width > 0.0) {
        return Err(FlutterError::param(
            "bin_width",
            format!(
                "{bin_width}: must be a finite positive velocity",
                bin_width = Num(bin_width)
            ),
        ));
    }
    if !min_contrast.is_finite() {
        return Err(FlutterError::param(
            "min_contrast",
            format!(
                "{min_contrast}: must be a finite number",
                min_contrast = Num(min_contrast)
            ),
        ));
    }
    let mut bins: std::collections::BTreeMap<u64, f64> = std::collections::BTreeMap::new();
    for e in estimates {
        if !(e.velocity.is_finite() && e.contrast >= min_contrast) {
            continue;
        }
        let k = (e.velocity.abs() / bin_width).round();
        if k > 1e15 {
            return Err(FlutterError::param(
                "bin_width",
                format!(
                    "{bin_width} is too small for a velocity of {}",
                    e.velocity,
                    bin_width = Num(bin_width)
                ),
            ));
        }
        *bins.entry(k as u64).or_insert(0.0) += e.lines as f64;
    }
    if bins.is_empty() {
        return Err(FlutterError::param(
            "min_contrast",
            format!(
                "no band reaches the contrast {min_contrast}: nothing to build a density from",
                min_contrast = Num(min_contrast)
            ),
        ));
    }
    Ok(bins
        .into_iter()
        .map(|(k, w)| (k as f64 * bin_width, w))
        .collect())
}

/// The text of a histogram density file: a `velocity,weight` header and one `v,w` row per
/// bin, numbers printed so that they read back exactly.
///
/// ```
/// use photonlab_flutter::estimate::histogram_text;
/// use photonlab_flutter::VelocityDensity;
/// let rows = [(0.5, 1.0), (1.25, 3.0)];
/// let text = histogram_text(&rows);
/// assert_eq!(text, "velocity,weight\n0.5,1\n1.25,3\n");
/// // It reads back as the same density.
/// assert_eq!(VelocityDensity::parse_histogram(&text)?, VelocityDensity::histogram(&rows)?);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn histogram_text(rows: &[(f64, f64)]) -> String {
    let mut s = String::from("velocity,weight\n");
    for (v, w) in rows {
        s.push_str(&format!("{v},{w}\n"));
    }
    s
}

/// The velocity density learned from per-band estimates: [`velocity_histogram`] read as
/// [`VelocityDensity::histogram`].
///
/// ```
/// use photonlab_flutter::estimate::{density_from_line_estimates, LineVelocity};
/// use photonlab_flutter::VelocityDensity;
/// let band = |first_line, velocity, contrast| LineVelocity {
///     first_line,
///     lines: 8,
///     lines_used: 8,
///     velocity,
///     contrast,
/// };
/// let bands = [band(0, 1.02, 0.4), band(8, 0.98, 0.3), band(16, 2.04, 0.5), band(24, 3.0, 0.01)];
/// // Bins of 0.5 px per time unit; the last band is too uncertain to count.
/// let rho = density_from_line_estimates(&bands, 0.5, 0.1)?;
/// assert_eq!(rho, VelocityDensity::histogram(&[(1.0, 16.0), (2.0, 8.0)])?);
/// assert!(density_from_line_estimates(&bands, 0.5, 0.9).is_err()); // no band that clear
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn density_from_line_estimates(
    estimates: &[LineVelocity],
    bin_width: f64,
    min_contrast: f64,
) -> Result<VelocityDensity> {
    VelocityDensity::histogram(&velocity_histogram(estimates, bin_width, min_contrast)?)
}

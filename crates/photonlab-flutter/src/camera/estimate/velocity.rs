//! The speed `|v|` read off a coded image blurred along its rows (thesis VIII §4): the
//! argmin of the summed line scores, refined, with the spread of the per-line argmins.

use super::scores::{check_minimum, line_scores, refine_on_log_grid, EstimateOptions, LineScores};
use crate::code::Code;
use crate::error::Result;
use photonlab_core::quad::minimize;
use photonlab_core::Image;

/// The result of [`estimate_velocity`].
#[derive(Clone, Debug, serde::Serialize)]
pub struct VelocityEstimate {
    /// The estimated |v|.
    pub velocity: f64,
    /// Robust spread (1.4826 × median absolute deviation) of the per-line argmins.
    pub spread: f64,
    /// Lines that carried enough signal to be used.
    pub lines_used: usize,
    /// The combined score on the coarse grid: (v, mean total variation per line).
    pub curve: Vec<[f64; 2]>,
}

/// Estimates |v| from an image acquired with `code`, blurred along its rows (transpose a
/// column-blurred image first). This never fails on a flat score curve (it then returns an
/// end of the range); [`estimate_velocity_checked`] and `estimate_motion` refuse those.
///
/// A flutter-shutter code leaves its oscillations in the spectrum of every line along the
/// blur: `|ô(ξ)| ≈ |û(ξ)|·|α̂(v₀ξ)|`. For a candidate v, `D_v(ξ) = log|ô(ξ)| − log|α̂(vξ)|` is
/// free of the code's oscillations only at v = v₀, where it reduces to the (smooth on
/// average) log-spectrum of the scene. The score of v is the total variation of `D_v ∗ G`
/// (G a small Gaussian), summed over the lines before the argmin (a single line's spectrum
/// is too noisy to be trusted alone); the spread of the per-line argmins is reported as a
/// confidence figure. The sign of v does not matter to the score (|α̂(−ξ)| = |α̂(ξ)| for a
/// real code); `estimate_motion` reads it off the phase, and the blur axis off the two
/// axes' score curves, with the score contrast of the minimum as the confidence.
///
/// Only the frequencies where the scene dominates the photon noise are used: the noise floor
/// is read off the highest frequencies of the mean line spectrum.
///
/// ```
/// use photonlab_io::read_image;
/// use photonlab_flutter::estimate::{estimate_velocity, EstimateOptions};
/// use photonlab_flutter::simulate::{simulate, SimulationConfig};
/// use photonlab_flutter::BuiltinCode;
/// // The bundled camera image blurred at v = 1.3 by the Agrawal code, then estimated.
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/images/camera.png");
/// let scene = read_image(std::path::Path::new(path)).unwrap().image;
/// let code = BuiltinCode::Agrawal.code(1.0).unwrap();
/// let sim = simulate(&scene, &SimulationConfig::new(code.clone(), 1.3)).unwrap();
/// let e = estimate_velocity(&sim.acquired, &code, EstimateOptions::default()).unwrap();
/// assert!((e.velocity - 1.3).abs() < 0.01, "{}", e.velocity);
/// ```
pub fn estimate_velocity(
    acquired: &Image,
    code: &Code,
    opts: EstimateOptions,
) -> Result<VelocityEstimate> {
    let ls = line_scores(acquired, code, opts)?;
    velocity_from_scores(&ls)
}

fn velocity_from_scores(ls: &LineScores<'_>) -> Result<VelocityEstimate> {
    let grid = &ls.grid;
    let all: Vec<usize> = (0..ls.logs.len()).collect();
    let combined = ls.combined(&all);
    let best = (0..grid.len())
        .min_by(|&a, &b| combined[a].total_cmp(&combined[b]))
        .unwrap_or(0);
    // Fine: Brent on the combined score between the neighbours of the best grid point.
    let lo = grid[best.saturating_sub(1)];
    let hi = grid[(best + 1).min(grid.len() - 1)];
    let velocity = if hi > lo {
        let m = minimize(|v| ls.score(&all, v), lo, hi, 1e-4 * hi)?;
        if m.fx <= combined[best] {
            m.x
        } else {
            grid[best]
        }
    } else {
        grid[best]
    };
    // Each line's own argmin, refined between grid points: the bare grid argmins are
    // quantised to the grid step (1.7% at the default 240 candidates over 0.1..5), so on a
    // clean blur every line lands on the same candidate and the spread would read 0.
    let mut per_line: Vec<f64> = ls
        .scores
        .iter()
        .map(|s| {
            let j = (0..s.len())
                .min_by(|&a, &b| s[a].total_cmp(&s[b]))
                .unwrap_or(0);
            refine_on_log_grid(grid, s, j)
        })
        .collect();
    per_line.sort_by(f64::total_cmp);
    let median = per_line[per_line.len() / 2];
    let mut dev: Vec<f64> = per_line.iter().map(|v| (v - median).abs()).collect();
    dev.sort_by(f64::total_cmp);
    let spread = 1.4826 * dev[dev.len() / 2];
    Ok(VelocityEstimate {
        velocity,
        spread,
        lines_used: ls.logs.len(),
        curve: grid.iter().zip(&combined).map(|(&v, &s)| [v, s]).collect(),
    })
}

/// [`estimate_velocity`] that refuses a score curve without a clear minimum
/// ([`FlutterError::NoClearMinimum`][crate::error::FlutterError::NoClearMinimum]); returns
/// the estimate and its [`score_contrast`][super::scores::score_contrast].
///
/// ```
/// use photonlab_io::read_image;
/// use photonlab_flutter::estimate::{estimate_velocity_checked, EstimateOptions};
/// use photonlab_flutter::simulate::{simulate, SimulationConfig};
/// use photonlab_flutter::{BuiltinCode, FlutterError};
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/images/camera.png");
/// let scene = read_image(std::path::Path::new(path)).unwrap().image;
/// let code = BuiltinCode::Agrawal.code(1.0).unwrap();
/// let sim = simulate(&scene, &SimulationConfig::new(code.clone(), 1.3)).unwrap();
/// let (e, contrast) = estimate_velocity_checked(&sim.acquired, &code, EstimateOptions::default()).unwrap();
/// assert!((e.velocity - 1.3).abs() < 0.01 && contrast > 0.0, "{} {contrast}", e.velocity);
/// // Blurred along the columns, not the rows: no clear minimum, refused (where
/// // `estimate_velocity` would return an end of the range).
/// let r = estimate_velocity_checked(&sim.acquired.transpose(), &code, EstimateOptions::default());
/// assert!(matches!(r, Err(FlutterError::NoClearMinimum { .. })), "{r:?}");
/// ```
pub fn estimate_velocity_checked(
    acquired: &Image,
    code: &Code,
    opts: EstimateOptions,
) -> Result<(VelocityEstimate, f64)> {
    let e = estimate_velocity(acquired, code, opts)?;
    let contrast = check_minimum(&e.curve, "rows")?;
    Ok((e, contrast))
}

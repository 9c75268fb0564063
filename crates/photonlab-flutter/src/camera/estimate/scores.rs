//! The score of a candidate velocity (thesis VIII §4): each line's log-spectrum with the
//! code's oscillations divided out, its total variation, and the contrast of the minimum of
//! the score curve.

use crate::camera::deconvolve::centred_transfer;
use crate::code::Code;
use crate::error::{FlutterError, Result};
use photonlab_core::fft::Fft1d;
use photonlab_core::Image;
use rayon::prelude::*;

/// Settings of the velocity estimation (`estimate_velocity`, per line and per axis).
#[derive(Clone, Copy, Debug)]
pub struct EstimateOptions {
    /// Smallest |v| searched (pixels per unit time).
    pub v_min: f64,
    /// Largest |v| searched.
    pub v_max: f64,
    /// Candidates of the coarse grid (log-spaced).
    pub grid: usize,
    /// Standard deviation of the Gaussian G, in frequency bins.
    pub smoothing: f64,
}

impl Default for EstimateOptions {
    fn default() -> Self {
        EstimateOptions {
            v_min: 0.1,
            v_max: 3.0,
            grid: 240,
            smoothing: 1.0,
        }
    }
}

impl EstimateOptions {
    /// The default settings searching `|v|` in `[v_min, v_max]` (checked by the estimators).
    ///
    /// ```
    /// use photonlab_flutter::estimate::EstimateOptions;
    /// let o = EstimateOptions::with_range(0.5, 2.0);
    /// assert_eq!((o.v_min, o.v_max), (0.5, 2.0));
    /// assert_eq!(o.grid, EstimateOptions::default().grid);
    /// ```
    pub fn with_range(v_min: f64, v_max: f64) -> Self {
        EstimateOptions {
            v_min,
            v_max,
            ..Default::default()
        }
    }
}

/// How much a code's spectrum oscillates: the total variation of log|α̂(vξ)| over the band
/// at |v|Δt = 1, in nats. Smooth codes (sinc, snapshot) leave nothing to estimate from.
///
/// ```
/// use photonlab_flutter::estimate::{spectral_oscillation, MIN_OSCILLATION};
/// use photonlab_flutter::BuiltinCode;
/// let agrawal = BuiltinCode::Agrawal.code(1.0)?;
/// assert!(spectral_oscillation(&agrawal) > MIN_OSCILLATION);
/// assert!(spectral_oscillation(&BuiltinCode::Snapshot.code(1.0)?) < MIN_OSCILLATION);
/// // Neither the scale nor the time step matter.
/// let s = spectral_oscillation(&agrawal.scaled(3.0)?.with_dt(0.5)?);
/// assert!((s / spectral_oscillation(&agrawal) - 1.0).abs() < 1e-9);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn spectral_oscillation(code: &Code) -> f64 {
    let v = 1.0 / code.dt();
    let n = 512;
    let logs: Vec<f64> = (0..=n)
        .map(|k| {
            let xi = std::f64::consts::PI * k as f64 / n as f64;
            (centred_transfer(code, v, xi).norm() / code.l1_norm())
                .max(1e-6)
                .ln()
        })
        .collect();
    logs.windows(2).map(|w| (w[1] - w[0]).abs()).sum()
}

/// The smallest [`spectral_oscillation`] for which estimation is attempted (nats).
pub const MIN_OSCILLATION: f64 = 6.0;

fn gaussian_smooth(x: &[f64], sigma: f64) -> Vec<f64> {
    if sigma <= 0.0 {
        return x.to_vec();
    }
    let r = (3.0 * sigma).ceil() as isize;
    let w: Vec<f64> = (-r..=r)
        .map(|k| (-(k * k) as f64 / (2.0 * sigma * sigma)).exp())
        .collect();
    let n = x.len() as isize;
    (0..n)
        .map(|i| {
            let (mut s, mut ws) = (0.0, 0.0);
            for (j, &wk) in (-r..=r).zip(&w) {
                let t = i + j;
                if (0..n).contains(&t) {
                    s += wk * x[t as usize];
                    ws += wk;
                }
            }
            s / ws
        })
        .collect()
}

fn total_variation(a: &[f64], b: &[f64]) -> f64 {
    let mut tv = 0.0;
    for k in 1..a.len() {
        tv += ((a[k] - b[k]) - (a[k - 1] - b[k - 1])).abs();
    }
    tv
}

/// The per-line scores of an image: everything the speed (`estimate_velocity`), the per-line
/// and the direction estimates share.
pub(super) struct LineScores<'a> {
    pub(super) code: &'a Code,
    pub(super) smoothing: f64,
    pub(super) fft: Fft1d,
    pub(super) band: std::ops::Range<usize>,
    /// The log-grid of candidates.
    pub(super) grid: Vec<f64>,
    /// The smoothed log-spectra of the lines used, on the band.
    pub(super) logs: Vec<Vec<f64>>,
    /// The image line of each entry of `logs`.
    pub(super) lines: Vec<usize>,
    /// `scores[line][candidate]`: the total variation of `D_v ∗ G`.
    pub(super) scores: Vec<Vec<f64>>,
}

impl LineScores<'_> {
    pub(super) fn code_log(&self, v: f64) -> Vec<f64> {
        let l: Vec<f64> = self
            .band
            .clone()
            .map(|k| {
                let a = centred_transfer(self.code, v, self.fft.frequency(k)).norm();
                (a / self.code.l1_norm()).max(1e-6).ln()
            })
            .collect();
        gaussian_smooth(&l, self.smoothing)
    }

    /// The mean score over the lines `which` (indices into `logs`) at `v`.
    pub(super) fn score(&self, which: &[usize], v: f64) -> f64 {
        let c = self.code_log(v);
        which
            .iter()
            .map(|&i| total_variation(&self.logs[i], &c))
            .sum::<f64>()
            / which.len() as f64
    }

    /// The mean grid scores over the lines `which`.
    pub(super) fn combined(&self, which: &[usize]) -> Vec<f64> {
        let n = which.len() as f64;
        (0..self.grid.len())
            .map(|j| which.iter().map(|&i| self.scores[i][j]).sum::<f64>() / n)
            .collect()
    }
}

pub(super) fn line_scores<'a>(
    acquired: &Image,
    code: &'a Code,
    opts: EstimateOptions,
) -> Result<LineScores<'a>> {
    acquired.check_finite()?;
    let osc = spectral_oscillation(code);
    if osc < MIN_OSCILLATION {
        return Err(FlutterError::param(
            "code",
            format!(
                "its spectrum is too smooth to read a velocity from (oscillation {osc:.2} nats < {MIN_OSCILLATION}); \
                 smooth codes such as sinc cannot be used for estimation: acquire a companion image with the \
                 accumulation code or give `velocity`"
            ),
        ));
    }
    if !(opts.v_min > 0.0 && opts.v_max > opts.v_min && opts.v_max.is_finite()) {
        return Err(FlutterError::param(
            "range",
            format!("{}:{} must satisfy 0 < vmin < vmax", opts.v_min, opts.v_max),
        ));
    }
    // The longest blur the range can explain, L·vmax·Δt pixels: under one pixel no velocity
    // of the range leaves a trace to read (`dt` = 1e-300 read "no clear minimum").
    let longest = code.len() as f64 * opts.v_max * code.dt();
    if longest < 1.0 {
        return Err(FlutterError::param(
            "dt",
            format!(
                "{:e}: the fastest velocity of `range` ({}) blurs the image by {longest:.3e} \
                 pixels, under one: give `dt` in the time unit of the velocities",
                code.dt(),
                opts.v_max
            ),
        ));
    }
    if opts.grid < 2 {
        return Err(FlutterError::param(
            "grid",
            format!("{} candidates: at least 2 are needed", opts.grid),
        ));
    }
    let (w, h) = (acquired.width(), acquired.height());
    if w < 32 {
        return Err(FlutterError::param(
            "input",
            format!("{w} pixels along the blur: at least 32 are needed"),
        ));
    }
    // A blur longer than the line leaves nothing of the line to read the code from, and the
    // score of such candidates is numerical noise: the search stops at a blur of w pixels.
    let longest = code.len() as f64 * opts.v_max * code.dt();
    if longest > w as f64 {
        return Err(FlutterError::param(
            "range",
            format!(
                "{}:{}: the largest candidate blurs over L vmax dt = {longest:.3e} pixels, more \
                 than the {w} pixels of a line; use vmax <= {:.4}",
                opts.v_min,
                opts.v_max,
                w as f64 / (code.len() as f64 * code.dt())
            ),
        ));
    }
    let grey = acquired.to_grey();
    let fft = Fft1d::new(w)?;
    let bins = fft.bins();
    // Log-spectra of the lines (DC excluded), with the line mean removed and a Hann window
    // against the leakage of the non-periodic line.
    let hann: Vec<f64> = (0..w)
        .map(|i| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * (i as f64 + 0.5) / w as f64).cos())
        .collect();
    let spectra: Vec<Vec<f64>> = grey
        .plane(0)
        .par_chunks(w)
        .map_init(
            || fft.scratch(),
            |s, row| {
                let mean = row.iter().map(|&v| f64::from(v)).sum::<f64>() / w as f64;
                for ((r, &v), &hw) in s.real.iter_mut().zip(row).zip(&hann) {
                    *r = (f64::from(v) - mean) * hw;
                }
                fft.forward(s);
                s.spectrum.iter().map(|z| z.norm_sqr()).collect()
            },
        )
        .collect();
    // Noise floor: the mean power over the top 15% of the frequencies; keep the bins whose
    // mean power is 4x above it.
    let mean_power: Vec<f64> = (0..bins)
        .map(|k| spectra.iter().map(|p| p[k]).sum::<f64>() / h as f64)
        .collect();
    let top = (bins as f64 * 0.85) as usize;
    let floor = mean_power[top..].iter().sum::<f64>() / (bins - top).max(1) as f64;
    let k_max = (2..bins)
        .take_while(|&k| mean_power[k] > 4.0 * floor)
        .last()
        .unwrap_or(1)
        + 1;
    let band = 2..k_max.max(8).min(bins);
    if band.len() < 8 {
        return Err(FlutterError::param(
            "input",
            "the image spectrum is at the noise floor: nothing to estimate",
        ));
    }
    // Lines with signal above the noise in the band.
    let (lines, logs): (Vec<usize>, Vec<Vec<f64>>) = spectra
        .iter()
        .enumerate()
        .filter(|(_, p)| p[band.clone()].iter().sum::<f64>() > 4.0 * floor * band.len() as f64)
        .map(|(y, p)| {
            let l: Vec<f64> = p[band.clone()]
                .iter()
                .map(|&q| 0.5 * q.max(1e-300).ln())
                .collect();
            (y, gaussian_smooth(&l, opts.smoothing))
        })
        .unzip();
    if logs.is_empty() {
        return Err(FlutterError::param(
            "input",
            "no line carries enough signal to estimate a velocity",
        ));
    }
    // Coarse grid, log-spaced.
    let ratio = (opts.v_max / opts.v_min).ln();
    let grid: Vec<f64> = (0..opts.grid)
        .map(|i| opts.v_min * (ratio * i as f64 / (opts.grid - 1) as f64).exp())
        .collect();
    let mut ls = LineScores {
        code,
        smoothing: opts.smoothing,
        fft,
        band,
        grid,
        logs,
        lines,
        scores: Vec::new(),
    };
    let code_logs: Vec<Vec<f64>> = ls.grid.par_iter().map(|&v| ls.code_log(v)).collect();
    ls.scores = ls
        .logs
        .par_iter()
        .map(|l| code_logs.iter().map(|c| total_variation(l, c)).collect())
        .collect();
    Ok(ls)
}

/// The minimum of `scores` (sampled on the log-spaced `grid`) near its grid argmin `best`: the
/// vertex of the parabola through the three grid points around it, in ln v where the grid is
/// uniform (offset δ = (s₋ − s₊) / (2(s₋ − 2s₀ + s₊)) steps, kept within half a step). At either
/// end of the grid, or where the three points are not convex, the grid point itself.
pub(super) fn refine_on_log_grid(grid: &[f64], scores: &[f64], best: usize) -> f64 {
    if best == 0 || best + 1 >= grid.len() || best + 1 >= scores.len() {
        return grid[best];
    }
    let (sm, s0, sp) = (scores[best - 1], scores[best], scores[best + 1]);
    let curv = sm - 2.0 * s0 + sp;
    let delta = if curv > 0.0 && curv.is_finite() {
        (0.5 * (sm - sp) / curv).clamp(-0.5, 0.5)
    } else {
        0.0
    };
    let step = (grid[best + 1] / grid[best]).ln();
    grid[best] * (delta * step).exp()
}

/// Candidates closer than this relative distance to the minimum belong to its basin and do
/// not compete with it in [`score_contrast`] (`|ln(v/v*)| ≤ 0.1`).
pub const CONTRAST_EXCLUSION: f64 = 0.1;

/// The smallest [`score_contrast`] accepted as a clear minimum.
///
/// Chosen between the contrasts of simulated acquisitions (camera and brick, Agrawal and
/// random codes, v ∈ {0.5, 1, 1.3}, SNR 100): above it along the true axis, below it along
/// the wrong one.
pub const MIN_CONTRAST: f64 = 0.004;

/// The score contrast of the minimum of a score curve `(v, score)` (the curve of a velocity
/// estimate): `1 − S(v*)/min{S(v) : |ln(v/v*)| > 0.1}`, how much lower the minimum
/// is than the best candidate outside its basin. Returns the index of the minimum and the
/// contrast; the contrast is 0 when nothing lies outside the basin (a range narrower than
/// ±10% around the minimum cannot tell a minimum from a slope).
///
/// ```
/// use photonlab_flutter::estimate::score_contrast;
/// let curve = [[0.5, 3.0], [1.0, 1.0], [1.05, 1.2], [2.0, 2.0]];
/// let (i, contrast) = score_contrast(&curve);
/// assert_eq!(i, 1);
/// // 1 − S(v*) / (least score outside ±10 % of v* = 2.0); 1.05 is inside the basin.
/// assert!((contrast - 0.5).abs() < 1e-15);
/// assert_eq!(score_contrast(&[[1.0, 1.0], [1.05, 2.0]]).1, 0.0); // nothing outside
/// ```
pub fn score_contrast(curve: &[[f64; 2]]) -> (usize, f64) {
    let Some((best, &[vb, sb])) = curve
        .iter()
        .enumerate()
        .min_by(|a, b| a.1[1].total_cmp(&b.1[1]))
    else {
        return (0, 0.0);
    };
    let rival = curve
        .iter()
        .filter(|c| (c[0] / vb).ln().abs() > CONTRAST_EXCLUSION)
        .map(|c| c[1])
        .fold(f64::INFINITY, f64::min);
    let contrast = if rival.is_finite() && rival > 0.0 {
        (1.0 - sb / rival).max(0.0)
    } else {
        0.0
    };
    (best, contrast)
}

/// Refuses a score curve without a clear minimum: the minimum at an end of the range (the
/// true velocity may lie outside it, or the blur is along the other axis) or a contrast
/// below [`MIN_CONTRAST`].
pub(super) fn check_minimum(curve: &[[f64; 2]], axis: &'static str) -> Result<f64> {
    let (best, contrast) = score_contrast(curve);
    let at_end = best == 0 || best + 1 == curve.len();
    if at_end || contrast < MIN_CONTRAST {
        let v = curve.get(best).map_or(f64::NAN, |c| c[0]);
        return Err(FlutterError::NoClearMinimum {
            axis,
            contrast,
            threshold: MIN_CONTRAST,
            reason: if at_end {
                format!(
                    "the score is least at the end of the range (v = {v:.4}): the velocity is \
                     outside the range, or the blur is not along the {axis}"
                )
            } else {
                format!(
                    "the least score (v = {v:.4}) is only {:.2}% below the best candidate \
                     outside its basin: the blur is not along the {axis}, or the image carries \
                     too little signal",
                    100.0 * contrast
                )
            },
        });
    }
    Ok(contrast)
}

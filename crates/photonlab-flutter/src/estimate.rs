//! Velocity estimation from a coded image (thesis VIII §4).
//!
//! A flutter-shutter code leaves its oscillations in the spectrum of every line along the
//! blur: `|ô(ξ)| ≈ |û(ξ)|·|α̂(v₀ξ)|`. For a candidate v, `D_v(ξ) = log|ô(ξ)| − log|α̂(vξ)|` is
//! free of the code's oscillations only at v = v₀, where it reduces to the (smooth on
//! average) log-spectrum of the scene. The score of v is the total variation of `D_v ∗ G`
//! (G a small Gaussian), summed over the lines before the argmin (a single line's spectrum
//! is too noisy to be trusted alone); the spread of the per-line argmins is reported as a
//! confidence figure. The sign of v does not matter (|α̂(−ξ)| = |α̂(ξ)| for a real code).
//!
//! Only the frequencies where the scene dominates the photon noise are used: the noise floor
//! is read off the highest frequencies of the mean line spectrum.

use crate::code::Code;
use crate::deconvolve::centred_transfer;
use crate::error::{FlutterError, Result};
use photonlab_core::fft::Fft1d;
use photonlab_core::quad::minimize;
use photonlab_core::Image;
use rayon::prelude::*;

/// Settings of [`estimate_velocity`].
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

/// How much a code's spectrum oscillates: the total variation of log|α̂(vξ)| over the band
/// at |v|Δt = 1, in nats. Smooth codes (sinc, snapshot) leave nothing to estimate from.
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

/// Estimates |v| from an image acquired with `code`, blurred along its rows (transpose a
/// column-blurred image first).
pub fn estimate_velocity(
    acquired: &Image,
    code: &Code,
    opts: EstimateOptions,
) -> Result<VelocityEstimate> {
    acquired.check_finite()?;
    let osc = spectral_oscillation(code);
    if osc < MIN_OSCILLATION {
        return Err(FlutterError::param(
            "code",
            format!(
                "its spectrum is too smooth to read a velocity from (oscillation {osc:.2} nats < {MIN_OSCILLATION}); \
                 smooth codes such as sinc cannot be used for estimation: acquire a companion image with the \
                 accumulation code or give --velocity"
            ),
        ));
    }
    if !(opts.v_min > 0.0 && opts.v_max > opts.v_min && opts.v_max.is_finite()) {
        return Err(FlutterError::param(
            "range",
            format!("{}:{} must satisfy 0 < vmin < vmax", opts.v_min, opts.v_max),
        ));
    }
    let (w, h) = (acquired.width(), acquired.height());
    if w < 32 {
        return Err(FlutterError::param(
            "input",
            format!("{w} pixels along the blur: at least 32 are needed"),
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
    let logs: Vec<Vec<f64>> = spectra
        .iter()
        .filter(|p| p[band.clone()].iter().sum::<f64>() > 4.0 * floor * band.len() as f64)
        .map(|p| {
            let l: Vec<f64> = p[band.clone()]
                .iter()
                .map(|&q| 0.5 * q.max(1e-300).ln())
                .collect();
            gaussian_smooth(&l, opts.smoothing)
        })
        .collect();
    if logs.is_empty() {
        return Err(FlutterError::param(
            "input",
            "no line carries enough signal to estimate a velocity",
        ));
    }
    let code_log = |v: f64| -> Vec<f64> {
        let l: Vec<f64> = band
            .clone()
            .map(|k| {
                let a = centred_transfer(code, v, fft.frequency(k)).norm();
                (a / code.l1_norm()).max(1e-6).ln()
            })
            .collect();
        gaussian_smooth(&l, opts.smoothing)
    };
    // Coarse grid, log-spaced.
    let ratio = (opts.v_max / opts.v_min).ln();
    let grid: Vec<f64> = (0..opts.grid)
        .map(|i| opts.v_min * (ratio * i as f64 / (opts.grid - 1) as f64).exp())
        .collect();
    let code_logs: Vec<Vec<f64>> = grid.par_iter().map(|&v| code_log(v)).collect();
    // scores[line][candidate]
    let scores: Vec<Vec<f64>> = logs
        .par_iter()
        .map(|l| code_logs.iter().map(|c| total_variation(l, c)).collect())
        .collect();
    let n_lines = scores.len() as f64;
    let combined: Vec<f64> = (0..grid.len())
        .map(|j| scores.iter().map(|s| s[j]).sum::<f64>() / n_lines)
        .collect();
    let best = (0..grid.len())
        .min_by(|&a, &b| combined[a].total_cmp(&combined[b]))
        .unwrap_or(0);
    // Fine: Brent on the combined score between the neighbours of the best grid point.
    let lo = grid[best.saturating_sub(1)];
    let hi = grid[(best + 1).min(grid.len() - 1)];
    let velocity = if hi > lo {
        let score = |v: f64| {
            let c = code_log(v);
            logs.iter().map(|l| total_variation(l, &c)).sum::<f64>() / n_lines
        };
        let m = minimize(score, lo, hi, 1e-4 * hi)?;
        if m.fx <= combined[best] {
            m.x
        } else {
            grid[best]
        }
    } else {
        grid[best]
    };
    let mut per_line: Vec<f64> = scores
        .iter()
        .map(|s| {
            let j = (0..s.len())
                .min_by(|&a, &b| s[a].total_cmp(&s[b]))
                .unwrap_or(0);
            grid[j]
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
        lines_used: logs.len(),
        curve: grid.iter().zip(&combined).map(|(&v, &s)| [v, s]).collect(),
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::code::BuiltinCode;
    use crate::deconvolve::{Boundary, Filter};
    use crate::simulate::{evaluate, simulate, Direction, SimulationConfig};
    use crate::ShutterKind;
    use photonlab_core::io::read_image;
    use std::path::PathBuf;

    fn asset(name: &str) -> Image {
        let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../assets/images")
            .join(name);
        read_image(&p).unwrap().image
    }

    fn cfg(code: &str, v: f64) -> SimulationConfig {
        SimulationConfig {
            code: BuiltinCode::from_name(code).unwrap().code(1.0).unwrap(),
            velocity: v,
            kind: ShutterKind::Numerical,
            snr: 100.0,
            seed: 4,
            direction: Direction::Rows,
            boundary: Boundary::Mirror,
            filter: Filter::Inverse,
            margin: None,
            interior: None,
        }
    }

    /// The coarse grid of [`estimate_velocity`] with `opts` (log-spaced), rebuilt here.
    fn coarse_grid(opts: EstimateOptions) -> Vec<f64> {
        let ratio = (opts.v_max / opts.v_min).ln();
        (0..opts.grid)
            .map(|i| opts.v_min * (ratio * i as f64 / (opts.grid - 1) as f64).exp())
            .collect()
    }

    #[test]
    fn estimates_to_the_precision_the_fine_search_achieves() {
        // The velocities: round ones, the demo's 1.3, and three in the middle between two
        // points of the coarse grid (1.43% apart), where the nearest grid point is 0.71% off:
        // an estimator without its fine search cannot meet the bound there.
        let opts = EstimateOptions::default();
        let grid = coarse_grid(opts);
        let mid = |i: usize| (grid[i] * grid[i + 1]).sqrt();
        let tol = 0.005;
        let mids = [mid(136), mid(180), mid(196)];
        for &v in &mids {
            let coarse = grid
                .iter()
                .map(|g| (g - v).abs() / v)
                .fold(f64::INFINITY, f64::min);
            assert!(
                coarse > 1.4 * tol,
                "{v}: a grid point is only {coarse} away"
            );
        }
        let mut worst: (f64, String) = (0.0, String::new());
        let cases: Vec<(&str, &str, f64)> = [
            ("camera.png", "agrawal", 1.3),
            ("camera.png", "agrawal", 0.5),
            ("camera.png", "agrawal", 1.0),
            ("camera.png", "agrawal", 1.7),
            ("brick.png", "agrawal", 1.0),
            ("camera.png", "random", 1.0),
            ("brick.png", "random", 0.5),
        ]
        .into_iter()
        .chain(mids.iter().map(|&v| ("camera.png", "agrawal", v)))
        .chain([("brick.png", "random", mids[1])])
        .collect();
        for (img, code, v) in cases {
            let u = asset(img);
            let c = cfg(code, v);
            let sim = simulate(&u, &c).unwrap();
            let e = estimate_velocity(&sim.acquired, &c.code, opts).unwrap();
            let err = (e.velocity - v).abs() / v;
            eprintln!(
                "{img} {code} v={v:.5}: {:.5} ({:.3}%) spread {:.4} lines {}",
                e.velocity,
                100.0 * err,
                e.spread,
                e.lines_used
            );
            if err > worst.0 {
                worst = (err, format!("{img} {code} v={v}"));
            }
            assert!(
                err < tol,
                "{img} {code} v={v}: estimated {} ({:.3}%)",
                e.velocity,
                100.0 * err
            );
            assert!(
                e.lines_used > u.height() / 2,
                "{img} {code} v={v}: {} lines",
                e.lines_used
            );
            // The reported curve is the coarse grid with its combined score, minimal near v.
            assert_eq!(e.curve.len(), opts.grid);
            let best = e.curve.iter().min_by(|a, b| a[1].total_cmp(&b[1])).unwrap()[0];
            assert!((best - v).abs() / v < 0.015, "coarse argmin {best} for {v}");
        }
        eprintln!("worst relative error {:.4}% ({})", 100.0 * worst.0, worst.1);
    }

    #[test]
    fn identical_at_any_thread_count() {
        let u = asset("camera.png").crop(0, 0, 512, 160).unwrap();
        let c = cfg("agrawal", 1.3);
        let sim = simulate(&u, &c).unwrap();
        let runs: Vec<VelocityEstimate> = [1, 2, 3]
            .into_iter()
            .map(|t| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(t)
                    .build()
                    .unwrap()
                    .install(|| {
                        estimate_velocity(&sim.acquired, &c.code, EstimateOptions::default())
                            .unwrap()
                    })
            })
            .collect();
        for r in &runs[1..] {
            assert_eq!(r.velocity.to_bits(), runs[0].velocity.to_bits());
            assert_eq!(r.spread.to_bits(), runs[0].spread.to_bits());
            assert_eq!(r.lines_used, runs[0].lines_used);
            assert_eq!(r.curve, runs[0].curve);
        }
    }

    #[test]
    fn smooth_codes_are_refused() {
        let u = asset("camera.png").crop(0, 0, 256, 16).unwrap();
        for code in ["sinc", "snapshot", "mip"] {
            let c = BuiltinCode::from_name(code).unwrap().code(1.0).unwrap();
            assert!(
                estimate_velocity(&u, &c, EstimateOptions::default()).is_err(),
                "{code}"
            );
        }
        let c = BuiltinCode::Agrawal.code(1.0).unwrap();
        assert!(spectral_oscillation(&c) > MIN_OSCILLATION);
    }

    #[test]
    fn auto_velocity_deblurs_nearly_as_well_as_the_truth() {
        let u = asset("moon.png");
        let c = cfg("agrawal", 1.0);
        let sim = simulate(&u, &c).unwrap();
        let e = estimate_velocity(&sim.acquired, &c.code, EstimateOptions::default()).unwrap();
        let truth = evaluate(&sim, &c).unwrap().rmse;
        let mut c2 = c.clone();
        c2.velocity = e.velocity;
        let restored = crate::deconvolve::deconvolve_rows(
            sim.acquired
                .crop(sim.margin, 0, u.width() - 2 * sim.margin, u.height())
                .unwrap()
                .plane(0),
            u.width() - 2 * sim.margin,
            &c.code,
            e.velocity,
            Filter::Inverse,
            Boundary::Mirror,
        )
        .unwrap();
        let r = Image::grey(u.width() - 2 * sim.margin, u.height(), restored).unwrap();
        let b = sim.interior;
        let w = r.width() - 2 * b;
        let est = photonlab_core::metrics::rmse(
            &sim.truth.crop(b, 0, w, u.height()).unwrap(),
            &r.crop(b, 0, w, u.height()).unwrap(),
            0,
        )
        .unwrap();
        assert!(est < 1.1 * truth, "auto {est} vs true-velocity {truth}");
    }
}

//! Repeated simulations: the same acquisition with the seeds `seed, seed + 1, …` and the mean
//! and standard deviation of its error figures (how far one run's RMSE is from the theory's,
//! Thm III.1.3, is a matter of these statistics).

use super::config::{Simulation, SimulationConfig, SimulationMetrics};
use super::restoration::{evaluate, simulate};
use crate::error::{FlutterError, Result};
use photonlab_core::Image;

/// The most runs [`simulate_runs`] accepts (each is a full simulation).
pub const MAX_RUNS: u64 = 10_000;

/// The error figures of [`simulate_runs`]: per run, their mean and their standard deviation.
#[derive(Clone, Debug)]
pub struct RunStatistics {
    /// The mean of every figure over the runs.
    pub mean: SimulationMetrics,
    /// The sample standard deviation (divisor `n − 1`) of every figure; zeros for one run.
    pub std: SimulationMetrics,
    /// The figures of each run, in seed order.
    pub per_run: Vec<SimulationMetrics>,
    /// The images of the first run (seed `cfg.seed`).
    pub first: Simulation,
}

/// Simulates `u` `runs` times with the seeds `cfg.seed, cfg.seed + 1, …` (wrapping) and
/// returns each run's [`SimulationMetrics`], their mean and standard deviation, and the
/// images of the first run. Runs are sequential and each is bit-identical whatever the
/// thread count, so the statistics are too. `progress`, when given, is called with the
/// number of runs done after each run.
///
/// ```
/// use photonlab_core::Image;
/// use photonlab_flutter::simulate::{evaluate, simulate, simulate_runs, SimulationConfig};
/// use photonlab_flutter::BuiltinCode;
/// let scene = Image::grey(224, 8, (0..224 * 8).map(|i| 100.0 + (i % 5) as f32).collect())?;
/// let cfg = SimulationConfig::new(BuiltinCode::Agrawal.code(1.0)?, 1.0).with_seed(4);
/// let stats = simulate_runs(&scene, &cfg, 3, None)?;
/// assert_eq!(stats.per_run.len(), 3);
/// // The second run is the single simulation with the next seed.
/// let second = evaluate(&simulate(&scene, &cfg.clone().with_seed(5))?, &cfg)?;
/// assert_eq!(stats.per_run[1].rmse, second.rmse);
/// let mean = stats.per_run.iter().map(|m| m.rmse).sum::<f64>() / 3.0;
/// assert_eq!(stats.mean.rmse, mean);
/// assert!(stats.std.rmse > 0.0);
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn simulate_runs(
    u: &Image,
    cfg: &SimulationConfig,
    runs: u64,
    progress: Option<&dyn Fn(u64)>,
) -> Result<RunStatistics> {
    if !(1..=MAX_RUNS).contains(&runs) {
        return Err(FlutterError::param(
            "runs",
            format!("{runs}: from 1 to {MAX_RUNS} runs"),
        ));
    }
    // Refuse what the theory or the image size forbids before the first run.
    cfg.validate(u.width(), u.height())?;
    cfg.check_photon_scale(f64::from(u.min_max().1))?;
    let mut per_run = Vec::new();
    let mut first = None;
    for r in 0..runs {
        let mut c = cfg.clone();
        c.seed = cfg.seed.wrapping_add(r);
        let sim = simulate(u, &c)?;
        per_run.push(evaluate(&sim, &c)?);
        if first.is_none() {
            first = Some(sim);
        }
        if let Some(p) = progress {
            p(r + 1);
        }
    }
    let Some(first) = first else {
        return Err(FlutterError::param("runs", "at least one run is needed"));
    };
    let (mean, std) = mean_std(&per_run);
    Ok(RunStatistics {
        mean,
        std,
        per_run,
        first,
    })
}

/// The mean and the sample standard deviation (divisor `n − 1`, zero for one value) of every
/// figure, summed in run order.
fn mean_std(all: &[SimulationMetrics]) -> (SimulationMetrics, SimulationMetrics) {
    let n = all.len() as f64;
    let stat = |f: fn(&SimulationMetrics) -> f64| -> (f64, f64) {
        let mean = all.iter().map(f).sum::<f64>() / n;
        let var = if all.len() > 1 {
            all.iter().map(|m| (f(m) - mean).powi(2)).sum::<f64>() / (n - 1.0)
        } else {
            0.0
        };
        (mean, var.sqrt())
    };
    let rmse = stat(|m| m.rmse);
    let psnr = stat(|m| m.psnr);
    let rmse_ci = stat(|m| m.rmse_ci);
    let psnr_ci = stat(|m| m.psnr_ci);
    let predicted_rmse = stat(|m| m.predicted_rmse);
    let noise_rmse = stat(|m| m.noise_rmse);
    let bias_rmse = stat(|m| m.bias_rmse);
    let build = |pick: fn((f64, f64)) -> f64| SimulationMetrics {
        rmse: pick(rmse),
        psnr: pick(psnr),
        rmse_ci: pick(rmse_ci),
        psnr_ci: pick(psnr_ci),
        predicted_rmse: pick(predicted_rmse),
        noise_rmse: pick(noise_rmse),
        bias_rmse: pick(bias_rmse),
    };
    (build(|s| s.0), build(|s| s.1))
}

#[allow(clippy::unwrap_used)]
#[cfg(test)]
mod tests {
    use super::*;

    fn metrics(x: f64) -> SimulationMetrics {
        SimulationMetrics {
            rmse: x,
            psnr: 2.0 * x,
            rmse_ci: x + 1.0,
            psnr_ci: -x,
            predicted_rmse: 3.0,
            noise_rmse: x * x,
            bias_rmse: 0.5,
        }
    }

    #[test]
    fn mean_and_sample_std_by_hand() {
        // Values 1, 2, 4: mean 7/3, sample variance ((4/3)² + (1/3)² + (5/3)²)/2 = 7/3.
        let (m, s) = mean_std(&[metrics(1.0), metrics(2.0), metrics(4.0)]);
        assert!((m.rmse - 7.0 / 3.0).abs() < 1e-15);
        assert!((s.rmse - (7.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert!((m.psnr - 14.0 / 3.0).abs() < 1e-14);
        assert!((s.psnr - 2.0 * (7.0f64 / 3.0).sqrt()).abs() < 1e-14);
        assert!((m.psnr_ci + 7.0 / 3.0).abs() < 1e-15);
        // Values 1, 4, 16: mean 7, sample variance (36 + 9 + 81)/2 = 63.
        assert!((m.noise_rmse - 7.0).abs() < 1e-15);
        assert!((s.noise_rmse - 63f64.sqrt()).abs() < 1e-14);
        // Constant figures: the mean is the value, the spread zero.
        assert_eq!((m.predicted_rmse, s.predicted_rmse), (3.0, 0.0));
        assert_eq!((m.bias_rmse, s.bias_rmse), (0.5, 0.0));
    }

    #[test]
    fn one_run_has_zero_spread() {
        let (m, s) = mean_std(&[metrics(1.5)]);
        assert_eq!(m.rmse, 1.5);
        assert_eq!(s.rmse, 0.0);
        assert_eq!(s.noise_rmse, 0.0);
    }

    #[test]
    fn runs_are_the_single_simulations_and_progress_counts_them() {
        use crate::code::catalog::BuiltinCode;
        let scene = Image::grey(
            224,
            6,
            (0..224 * 6).map(|i| 80.0 + (i % 11) as f32).collect(),
        )
        .unwrap();
        let cfg =
            SimulationConfig::new(BuiltinCode::Agrawal.code(1.0).unwrap(), 1.0).with_seed(u64::MAX);
        let calls = std::cell::RefCell::new(Vec::new());
        let record = |done: u64| calls.borrow_mut().push(done);
        let stats = simulate_runs(&scene, &cfg, 2, Some(&record)).unwrap();
        assert_eq!(*calls.borrow(), vec![1, 2]);
        // The seed wraps: u64::MAX, then 0.
        for (r, seed) in [(0usize, u64::MAX), (1, 0)] {
            let c = cfg.clone().with_seed(seed);
            let sim = simulate(&scene, &c).unwrap();
            let m = evaluate(&sim, &c).unwrap();
            assert_eq!(stats.per_run[r].rmse, m.rmse);
            assert_eq!(stats.per_run[r].noise_rmse, m.noise_rmse);
            if r == 0 {
                assert_eq!(stats.first.restored, sim.restored);
            }
        }
        assert_eq!(
            stats.mean.rmse,
            (stats.per_run[0].rmse + stats.per_run[1].rmse) / 2.0
        );
    }

    #[test]
    fn statistics_do_not_depend_on_the_thread_count() {
        use crate::code::catalog::BuiltinCode;
        let scene = Image::grey(
            224,
            5,
            (0..224 * 5).map(|i| 60.0 + (i % 7) as f32).collect(),
        )
        .unwrap();
        let cfg = SimulationConfig::new(BuiltinCode::Random.code(1.0).unwrap(), 0.8).with_seed(9);
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| simulate_runs(&scene, &cfg, 3, None).unwrap())
        };
        let (one, two) = (run(1), run(2));
        for (a, b) in one.per_run.iter().zip(&two.per_run) {
            assert_eq!(a.rmse.to_bits(), b.rmse.to_bits());
            assert_eq!(a.noise_rmse.to_bits(), b.noise_rmse.to_bits());
        }
        assert_eq!(one.std.rmse.to_bits(), two.std.rmse.to_bits());
        assert_eq!(one.first.acquired, two.first.acquired);
    }

    #[test]
    fn bad_run_counts_are_refused() {
        use crate::code::catalog::BuiltinCode;
        let scene = Image::constant(224, 2, 50.0).unwrap();
        let cfg = SimulationConfig::new(BuiltinCode::Agrawal.code(1.0).unwrap(), 1.0);
        for runs in [0, MAX_RUNS + 1] {
            let e = simulate_runs(&scene, &cfg, runs, None)
                .unwrap_err()
                .to_string();
            assert!(e.contains("runs"), "{e}");
        }
    }
}

//! One simulation: the acquisition cropped and deconvolved along the blur, and its error
//! split into the photon noise and the deterministic (boundary) bias (thesis VIII §1).

use super::acquisition::acquire_plane;
use super::config::{predicted_rmse, Simulation, SimulationConfig, SimulationMetrics};
use crate::camera::deconvolve::{deconvolve_rows, Boundary, LsqPlan};
use crate::camera::direction::Direction;
use crate::error::Result;
use photonlab_core::metrics;
use photonlab_core::Image;

fn crop_columns(plane: &[f32], width: usize, margin: usize) -> Vec<f32> {
    plane
        .chunks(width)
        .flat_map(|row| row[margin..width - margin].iter().copied())
        .collect()
}

/// Runs the simulation of `cfg` on the landscape `u` (grey or colour; channels independent).
///
/// ```
/// use photonlab_core::Image;
/// use photonlab_flutter::simulate::{simulate, SimulationConfig};
/// use photonlab_flutter::{BuiltinCode, Direction};
/// let scene = Image::grey(8, 224, (0..8 * 224).map(|i| (i % 13) as f32 * 10.0).collect())?;
/// let code = BuiltinCode::Agrawal.code(1.0)?;
/// let cfg = SimulationConfig::new(code, 1.0).with_direction(Direction::Columns);
/// let sim = simulate(&scene, &cfg)?;
/// // Vertical blur: the valid window loses the margin at the top and the bottom.
/// assert_eq!(sim.restored.height(), 224 - 2 * sim.margin);
/// assert_eq!(sim.truth.plane(0), &scene.plane(0)[8 * sim.margin..8 * (224 - sim.margin)]);
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn simulate(u: &Image, cfg: &SimulationConfig) -> Result<Simulation> {
    u.check_finite()?;
    let (margin, interior) = cfg.validate(u.width(), u.height())?;
    cfg.check_photon_scale(f64::from(u.min_max().1))?;
    // Work along rows; a column blur is a row blur of the transposed image.
    let rows_image = match cfg.direction {
        Direction::Rows => u.clone(),
        Direction::Columns => u.transpose(),
    };
    let (w, h) = (rows_image.width(), rows_image.height());
    let inner = w - 2 * margin;
    let mut acquired = Vec::new();
    let mut expected = Vec::new();
    let mut restored = Vec::new();
    let mut restored_noiseless = Vec::new();
    let mut truth = Vec::new();
    // Least squares explains every observed pixel; one plan serves every plane and both the
    // noisy and the noiseless acquisitions.
    let lsq = match cfg.boundary {
        Boundary::Lsq => Some(LsqPlan::new(
            &cfg.code,
            cfg.velocity,
            w,
            margin,
            cfg.filter,
        )?),
        Boundary::Mirror => None,
    };
    for (c, plane) in rows_image.planes().iter().enumerate() {
        let (acq, exp) = acquire_plane(plane, w, cfg, (c * h) as u64)?;
        let obs = crop_columns(&acq, w, margin);
        let obs0 = crop_columns(&exp, w, margin);
        let restore = |full: &[f32], cropped: &[f32]| match &lsq {
            Some(plan) => plan.restore(full),
            // Mirror needs the periodic-safe window.
            None => deconvolve_rows(
                cropped,
                inner,
                &cfg.code,
                cfg.velocity,
                cfg.filter,
                cfg.boundary,
            ),
        };
        restored.push(restore(&acq, &obs)?);
        restored_noiseless.push(restore(&exp, &obs0)?);
        truth.push(crop_columns(plane, w, margin));
        acquired.push(acq);
        expected.push(exp);
    }
    let orient = |img: Image| match cfg.direction {
        Direction::Rows => img,
        Direction::Columns => img.transpose(),
    };
    Ok(Simulation {
        acquired: orient(Image::new(w, h, acquired)?),
        expected: orient(Image::new(w, h, expected)?),
        restored: orient(Image::new(inner, h, restored)?),
        restored_noiseless: orient(Image::new(inner, h, restored_noiseless)?),
        truth: orient(Image::new(inner, h, truth)?),
        margin,
        interior,
    })
}

/// Measures a simulation against the truth and the theory.
///
/// ```
/// use photonlab_core::Image;
/// use photonlab_flutter::simulate::{evaluate, simulate, SimulationConfig};
/// use photonlab_flutter::BuiltinCode;
/// let scene = Image::constant(256, 16, 100.0)?;
/// let cfg = SimulationConfig::new(BuiltinCode::Agrawal.code(1.0)?, 1.0);
/// let m = evaluate(&simulate(&scene, &cfg)?, &cfg)?;
/// // A flat landscape has no boundary bias to speak of: the error is the photon noise, which
/// // the theory predicts (Thm III.1.3) to within the sampling error of 16 rows.
/// assert!(m.bias_rmse < 0.1 * m.noise_rmse);
/// assert!((m.noise_rmse / m.predicted_rmse - 1.0).abs() < 0.25);
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn evaluate(sim: &Simulation, cfg: &SimulationConfig) -> Result<SimulationMetrics> {
    let inner = |img: &Image| -> Result<Image> {
        let b = sim.interior;
        Ok(match cfg.direction {
            Direction::Rows => img.crop(b, 0, img.width() - 2 * b, img.height())?,
            Direction::Columns => img.crop(0, b, img.width(), img.height() - 2 * b)?,
        })
    };
    let (truth, restored, noiseless) = (
        inner(&sim.truth)?,
        inner(&sim.restored)?,
        inner(&sim.restored_noiseless)?,
    );
    let m = metrics::compare(&truth, &restored, 0, 255.0)?;
    let noise_rmse = metrics::rmse(&noiseless, &restored, 0)?;
    let bias_rmse = metrics::rmse(&truth, &noiseless, 0)?;
    // Per channel from that channel's mean, then averaged like the measured RMSE. The mean is
    // the landscape's mean on the measured interior.
    let mut predicted = 0.0;
    for c in 0..sim.truth.channels() {
        predicted += predicted_rmse(&cfg.code, cfg.velocity, cfg.kind, cfg.snr, truth.mean(c))?;
    }
    Ok(SimulationMetrics {
        rmse: m.rmse,
        psnr: m.psnr,
        rmse_ci: m.rmse_ci,
        psnr_ci: m.psnr_ci,
        predicted_rmse: predicted / truth.channels() as f64,
        noise_rmse,
        bias_rmse,
    })
}

//! Flutter-shutter bindings (thesis chapters III–VIII): thin calls of `photonlab_flutter`.

use crate::conv::{choice, compute, core_err, flutter_err, json, to_py_f32, Error, Held};
use photonlab_core::Image;
use photonlab_flutter::deconvolve::{Boundary, Filter};
use photonlab_flutter::estimate::{estimate_velocity, EstimateOptions};
use photonlab_flutter::simulate::{evaluate, simulate, Direction, SimulationConfig};
use photonlab_flutter::spectrum::abs_spectrum;
use photonlab_flutter::{
    best_snapshot, deblur, design, resolve_code, reverse_engineer, snr_report, BuiltinCode, Code,
    Constraint, DeblurConfig, DensityParameters, DensitySpec, DesignConfig, MipTableFixed,
    ShutterKind, VelocityDensity,
};
use pyo3::prelude::*;
use serde::Serialize;

fn code(coeffs: Vec<f64>, dt: f64) -> PyResult<Code> {
    Code::new(coeffs, dt).map_err(flutter_err)
}

fn kind(analog: bool) -> ShutterKind {
    if analog {
        ShutterKind::Analog
    } else {
        ShutterKind::Numerical
    }
}

/// The `direction` keyword, parsed by the library.
fn direction(d: &str) -> PyResult<Direction> {
    choice("direction", d)
}

/// `[(name, description, coeffs)]` of the built-in codes.
#[pyfunction]
pub fn codes_py() -> PyResult<Vec<(String, String, Vec<f64>)>> {
    BuiltinCode::ALL
        .iter()
        .map(|c| {
            Ok((
                c.name().to_string(),
                c.description().to_string(),
                c.coeffs().map_err(flutter_err)?,
            ))
        })
        .collect()
}

/// `(name, coeffs)` of a code given by name, coefficient list or file (as `--code`).
#[pyfunction]
pub fn resolve_code_py(spec: &str, dt: f64) -> PyResult<(String, Vec<f64>)> {
    let named = resolve_code(spec, dt).map_err(flutter_err)?;
    Ok((named.name, named.code.coeffs().to_vec()))
}

/// Validates coefficients and Δt (the library's `Code::new`).
#[pyfunction]
pub fn check_code_py(coeffs: Vec<f64>, dt: f64) -> PyResult<()> {
    code(coeffs, dt).map(|_| ())
}

/// `[(ξ, |α̂(vξ)|)]` on `n` points of `[-π, π]` (III.18).
#[pyfunction]
pub fn spectrum_py(
    coeffs: Vec<f64>,
    dt: f64,
    velocity: f64,
    n: usize,
) -> PyResult<Vec<(f64, f64)>> {
    abs_spectrum(&code(coeffs, dt)?, velocity, n).map_err(flutter_err)
}

/// The SNR report of a code (Thm III.1.3, IV.1.2) as JSON.
#[pyfunction]
pub fn snr_py(coeffs: Vec<f64>, dt: f64, velocity: f64, analog: bool) -> PyResult<String> {
    json(&snr_report(&code(coeffs, dt)?, velocity, kind(analog)).map_err(flutter_err)?)
}

/// A burst of `frames` registered exposures fused (Thm II.7.1) at `velocity`, as JSON. Each
/// frame is the best snapshot at that speed, or lasts `frame_exposure` when given (required at
/// v = 0, where the best snapshot's exposure is unbounded).
#[pyfunction]
#[pyo3(signature = (frames, velocity, frame_exposure))]
pub fn burst_py(frames: usize, velocity: f64, frame_exposure: Option<f64>) -> PyResult<String> {
    let burst = match frame_exposure {
        Some(t) => photonlab_flutter::Burst::new(frames, t),
        None => photonlab_flutter::Burst::best_for(frames, velocity),
    }
    .map_err(flutter_err)?;
    json(&photonlab_flutter::burst_report(&burst, velocity).map_err(flutter_err)?)
}

/// The still-scene (v = 0) figures of a code (Thm II.5.1) as JSON.
#[pyfunction]
pub fn still_scene_py(coeffs: Vec<f64>, dt: f64, analog: bool) -> PyResult<String> {
    let c = code(coeffs, dt)?;
    json(&photonlab_flutter::still_scene_report(&c, kind(analog)).map_err(flutter_err)?)
}

/// The accelerating-camera grid of Table V.A.1 (`mip-camera --table`) as JSON: rows over the
/// exposures T, columns over |v/a|, with `v` (`fixed = "velocity"`) or `a` (`"accel"`) = 1.
#[pyfunction]
#[pyo3(signature = (exposures, ratios, fixed))]
pub fn mip_camera_table_py(
    py: Python<'_>,
    exposures: Vec<f64>,
    ratios: Vec<f64>,
    fixed: &str,
) -> PyResult<String> {
    let param = choice::<MipTableFixed>("fixed", fixed)?.parametrisation();
    compute(py, None, || {
        json(
            &photonlab_flutter::mip_camera_table(&exposures, &ratios, param)
                .map_err(flutter_err)?,
        )
    })
}

/// The best snapshot (Thm V.1.2) as JSON.
#[pyfunction]
pub fn best_snapshot_py(velocity: f64) -> PyResult<String> {
    json(&best_snapshot(velocity).map_err(flutter_err)?)
}

#[derive(Serialize)]
struct SimInfo {
    #[serde(flatten)]
    metrics: photonlab_flutter::simulate::SimulationMetrics,
    margin: usize,
    interior: usize,
}

/// `(acquired_view, acquired_counts, restored, residual, truth, report_json)` of one simulated
/// camera.
#[pyfunction]
#[pyo3(signature = (image, coeffs, dt, velocity, snr, analog, direction_name, seed, boundary, wiener, margin, interior, threads))]
pub fn simulate_py(
    py: Python<'_>,
    image: &Bound<'_, PyAny>,
    coeffs: Vec<f64>,
    dt: f64,
    velocity: f64,
    snr: f64,
    analog: bool,
    direction_name: &str,
    seed: u64,
    boundary: &str,
    wiener: Option<f64>,
    margin: Option<usize>,
    interior: Option<usize>,
    threads: Option<usize>,
) -> PyResult<(PyObject, PyObject, PyObject, PyObject, PyObject, String)> {
    let held = Held::extract("image", image)?;
    let cfg = SimulationConfig {
        code: code(coeffs, dt)?,
        velocity,
        kind: kind(analog),
        snr,
        seed,
        direction: direction(direction_name)?,
        boundary: boundary_of(boundary)?,
        filter: wiener.map_or(Filter::Inverse, Filter::Wiener),
        margin,
        interior,
    };
    let view = held.view();
    let (sim, view, residual, info) = compute(py, threads, || {
        let u = view.image("image")?;
        // The CLI's order of checks: everything the theory or the size forbids, first.
        cfg.validate(u.width(), u.height()).map_err(flutter_err)?;
        cfg.check_photon_scale(f64::from(u.min_max().1))
            .map_err(flutter_err)?;
        let sim = simulate(&u, &cfg).map_err(flutter_err)?;
        let metrics = evaluate(&sim, &cfg).map_err(flutter_err)?;
        // restored − truth on the restored window (the CLI's residual.png before stretching).
        let residual = Image::new(
            sim.restored.width(),
            sim.restored.height(),
            sim.restored
                .planes()
                .iter()
                .zip(sim.truth.planes())
                .map(|(r, t)| r.iter().zip(t).map(|(a, b)| a - b).collect())
                .collect(),
        )
        .map_err(core_err)?;
        // The acquisition as `deblur` and `estimate_velocity` expect it (and as the CLI writes
        // acquired.tiff): divided by ∫α = ΔtΣα_k, so it reads like the landscape; stretched to
        // 0..255 when the code integrates to (nearly) zero.
        let view = match photonlab_flutter::deblur::display_scale(&cfg.code) {
            Some(k) => {
                let k = k as f32;
                sim.acquired
                    .map_planes(|p| p.iter().map(|v| v * k).collect())
                    .map_err(core_err)?
            }
            None => sim.acquired.stretched_to_u8_range(),
        };
        let info = json(&SimInfo {
            metrics,
            margin: sim.margin,
            interior: sim.interior,
        })?;
        Ok((sim, view, residual, info))
    })?;
    Ok((
        to_py_f32(py, &view)?,
        to_py_f32(py, &sim.acquired)?,
        to_py_f32(py, &sim.restored)?,
        to_py_f32(py, &residual)?,
        to_py_f32(py, &sim.truth)?,
        info,
    ))
}

/// The velocity read off a coded image (VIII §4) as JSON.
#[pyfunction]
#[pyo3(signature = (image, coeffs, dt, v_min, v_max, direction_name, threads))]
pub fn estimate_velocity_py(
    py: Python<'_>,
    image: &Bound<'_, PyAny>,
    coeffs: Vec<f64>,
    dt: f64,
    v_min: f64,
    v_max: f64,
    direction_name: &str,
    threads: Option<usize>,
) -> PyResult<String> {
    let held = Held::extract("image", image)?;
    let c = code(coeffs, dt)?;
    let d = direction(direction_name)?;
    let view = held.view();
    compute(py, threads, || {
        let img = d.along_rows(view.image("image")?);
        let opts = EstimateOptions::with_range(v_min, v_max);
        json(&estimate_velocity(&img, &c, opts).map_err(flutter_err)?)
    })
}

#[derive(Serialize)]
struct DeblurInfo {
    velocity: f64,
    estimated: bool,
    margin: usize,
    width: usize,
    height: usize,
}

/// The deconvolution boundary named `boundary`, parsed by the library.
fn boundary_of(boundary: &str) -> PyResult<Boundary> {
    choice("boundary", boundary)
}

/// `(restored, info_json)`: deblurring at a given or estimated velocity (`deblur` command).
#[pyfunction]
#[pyo3(signature = (image, coeffs, dt, velocity, v_min, v_max, direction_name, boundary, wiener, threads))]
pub fn deblur_py(
    py: Python<'_>,
    image: &Bound<'_, PyAny>,
    coeffs: Vec<f64>,
    dt: f64,
    velocity: Option<f64>,
    v_min: f64,
    v_max: f64,
    direction_name: &str,
    boundary: &str,
    wiener: Option<f64>,
    threads: Option<usize>,
) -> PyResult<(PyObject, String)> {
    let held = Held::extract("image", image)?;
    let c = code(coeffs, dt)?;
    let d = direction(direction_name)?;
    let b = boundary_of(boundary)?;
    let view = held.view();
    let (restored, info) = compute(py, threads, || {
        let img = view.image("image")?;
        let (velocity, estimated) = match velocity {
            Some(v) => (v, false),
            None => {
                let opts = EstimateOptions::with_range(v_min, v_max);
                let rows = d.along_rows(img.clone());
                (
                    estimate_velocity(&rows, &c, opts)
                        .map_err(flutter_err)?
                        .velocity,
                    true,
                )
            }
        };
        let mut cfg = DeblurConfig::new(c.clone(), velocity);
        cfg.direction = d;
        cfg.boundary = b;
        cfg.filter = wiener.map_or(Filter::Inverse, Filter::Wiener);
        let r = deblur(&img, &cfg).map_err(flutter_err)?;
        let info = DeblurInfo {
            velocity,
            estimated,
            margin: r.margin,
            width: r.image.width(),
            height: r.image.height(),
        };
        Ok((r.image, json(&info)?))
    })?;
    Ok((to_py_f32(py, &restored)?, info))
}

#[derive(Serialize)]
struct DesignInfo {
    constraint: Constraint,
    length: usize,
    exposure_factor: f64,
    best_snapshot_dt: f64,
    best_blur_on_average: f64,
    dt: f64,
    code: Vec<f64>,
    average_gain: f64,
}

/// The velocity density named like the CLI's `--density` (parsed by the library), built from
/// its own parameters.
fn density_of(
    density: &str,
    sigma: Option<f64>,
    vmax: Option<f64>,
    p0: Option<f64>,
    speed: Option<f64>,
    epsilon: Option<f64>,
) -> PyResult<VelocityDensity> {
    let spec: DensitySpec = choice("density", density)?;
    let parameters = DensityParameters {
        sigma,
        vmax,
        p0,
        speed,
        epsilon,
    };
    spec.density(&parameters).map_err(flutter_err)
}

/// An optimal code for a velocity density (ch. VII) as JSON.
#[pyfunction]
#[pyo3(signature = (density, sigma, vmax, p0, speed, epsilon, length, exposure_factor, constraint, seed, threads))]
pub fn design_py(
    py: Python<'_>,
    density: &str,
    sigma: Option<f64>,
    vmax: Option<f64>,
    p0: Option<f64>,
    speed: Option<f64>,
    epsilon: Option<f64>,
    length: usize,
    exposure_factor: f64,
    constraint: &str,
    seed: u64,
    threads: Option<usize>,
) -> PyResult<String> {
    let dens = density_of(density, sigma, vmax, p0, speed, epsilon)?;
    let constraint: Constraint = choice("constraint", constraint)?;
    let cfg = DesignConfig {
        length,
        exposure_factor,
        constraint,
        seed,
    };
    compute(py, threads, || {
        let d = design(&dens, &cfg).map_err(flutter_err)?;
        json(&DesignInfo {
            constraint: d.constraint,
            length: d.length,
            exposure_factor: d.exposure_factor,
            best_snapshot_dt: d.snapshot.best_exposure,
            best_blur_on_average: d.snapshot.best_blur_on_average,
            dt: d.dt,
            code: d.code.coeffs().to_vec(),
            average_gain: d.performance.average_gain,
        })
    })
}

#[derive(Serialize)]
struct ReverseInfo {
    dt: f64,
    v_max: f64,
    velocities: Vec<f64>,
    density: Vec<f64>,
    support: [f64; 2],
    mass_near_zero: f64,
    increasing_fraction: f64,
    dropped_fraction: f64,
}

/// The velocity density a code is optimal for (Algorithm 1, ch. VII) as JSON.
#[pyfunction]
#[pyo3(signature = (coeffs, dt, vmax))]
pub fn reverse_py(coeffs: Vec<f64>, dt: f64, vmax: Option<f64>) -> PyResult<String> {
    let r = reverse_engineer(&code(coeffs, dt)?, vmax).map_err(flutter_err)?;
    json(&ReverseInfo {
        dt: r.dt,
        v_max: r.v_max,
        velocities: r.velocities,
        density: r.density,
        support: r.support,
        mass_near_zero: r.mass_near_zero,
        increasing_fraction: r.increasing_fraction,
        dropped_fraction: r.dropped_fraction,
    })
}

/// RMSE, PSNR and their contrast-invariant versions (`metrics` command) as JSON.
#[pyfunction]
#[pyo3(signature = (reference, estimate, border, peak))]
pub fn metrics_py(
    py: Python<'_>,
    reference: &Bound<'_, PyAny>,
    estimate: &Bound<'_, PyAny>,
    border: usize,
    peak: f64,
) -> PyResult<String> {
    let r = Held::extract("reference", reference)?;
    let e = Held::extract("estimate", estimate)?;
    let (rv, ev) = (r.view(), e.view());
    compute(py, None, || {
        let (a, b) = (rv.image("reference")?, ev.image("estimate")?);
        if (a.width(), a.height()) != (b.width(), b.height()) {
            return Err(Error::new_err(format!(
                "invalid estimate: reference is {}x{} but estimate is {}x{}",
                a.width(),
                a.height(),
                b.width(),
                b.height()
            )));
        }
        json(&photonlab_core::metrics::compare(&a, &b, border, peak).map_err(core_err)?)
    })
}

/// A given code evaluated against a velocity density (ch. VIII §1–2; `design --evaluate`) as
/// JSON with the CLI's `--evaluate --json` fields (`density` is the name the caller gave).
#[pyfunction]
#[pyo3(signature = (coeffs, name, dt, dt_given, density, sigma, vmax, p0, speed, epsilon, exposure_factor, analog, points, threads))]
pub fn evaluate_code_py(
    py: Python<'_>,
    coeffs: Vec<f64>,
    name: String,
    dt: f64,
    dt_given: bool,
    density: &str,
    sigma: Option<f64>,
    vmax: Option<f64>,
    p0: Option<f64>,
    speed: Option<f64>,
    epsilon: Option<f64>,
    exposure_factor: f64,
    analog: bool,
    points: usize,
    threads: Option<usize>,
) -> PyResult<String> {
    use photonlab_flutter::{evaluate_code_on_density, CodeTiming};
    let dens = density_of(density, sigma, vmax, p0, speed, epsilon)?;
    let c = code(coeffs, dt)?;
    // As the CLI: a code given with its dt is evaluated as is, otherwise stretched to the
    // exposure factor c (L dt = c dt*, ch. VIII §3).
    let timing = if dt_given {
        CodeTiming::AsGiven
    } else {
        CodeTiming::ExposureFactor(exposure_factor)
    };
    let k = kind(analog);
    let density_name = density.trim().to_string();
    compute(py, threads, || {
        let e = evaluate_code_on_density(&c, k, &dens, timing, points).map_err(flutter_err)?;
        let p = &e.performance;
        Ok(serde_json::json!({
            "density": density_name,
            "code": name,
            "kind": e.kind,
            "length": e.code.len(),
            "dt": e.code.dt(),
            "exposure_factor": e.exposure_factor,
            "best_snapshot_dt": e.snapshot.best_exposure,
            "best_blur_on_average": e.snapshot.best_blur_on_average,
            "average_gain": p.average_gain,
            "risk": p.risk,
            "variance": e.variance,
            "expected_noise": p.expected_noise,
            "expected_noise_gain": p.expected_noise_gain,
            "curve": e.curve,
        })
        .to_string())
    })
}

/// The flutter shutter designed for a still background plus a moving fraction against a
/// burst of as many frames (ch. VII–VIII; `design --density still-mixture`) as JSON with the
/// CLI's fields.
#[pyfunction]
#[pyo3(signature = (epsilon, speed, length, exposure_factor, seed, threads))]
pub fn still_mixture_py(
    py: Python<'_>,
    epsilon: f64,
    speed: f64,
    length: usize,
    exposure_factor: f64,
    seed: u64,
    threads: Option<usize>,
) -> PyResult<String> {
    compute(py, threads, || {
        let c =
            photonlab_flutter::compare_still_mixture(epsilon, speed, length, exposure_factor, seed)
                .map_err(flutter_err)?;
        let f = c.flutter_performance();
        Ok(serde_json::json!({
            "epsilon": c.epsilon,
            "speed": c.speed,
            "length": c.flutter.length,
            "exposure_factor": c.flutter.exposure_factor,
            "dt": c.flutter.dt,
            "best_snapshot_dt": c.snapshot.best_exposure,
            "best_blur_on_average": c.snapshot.best_blur_on_average,
            "numerical_method": c.flutter.numerical_method.map(|m| m.name()),
            "flutter_average_gain": c.flutter_average_gain,
            "flutter_risk": f.risk,
            "flutter_expected_noise": f.expected_noise,
            "flutter_still": c.flutter_still,
            "flutter_moving": c.flutter_moving,
            "burst_still": c.burst_still,
            "burst_moving_registered": c.burst_moving_registered,
            "burst_moving_blurred": c.burst_moving_blurred,
            "burst_average_gain_registered": c.burst_average_gain_registered,
            "burst_average_gain_blurred": c.burst_average_gain_blurred,
            "burst_expected_noise_registered": c.burst_expected_noise_registered,
            "burst_expected_noise_blurred": c.burst_expected_noise_blurred,
            "snapshot_expected_noise": c.snapshot.expected_noise,
            "code": c.flutter.code.coeffs(),
        })
        .to_string())
    })
}

/// The snapshot simulated at several blurs `b = |v|Δt` (Thm V.1.2's optimum checked by
/// Monte Carlo; `snapshot --sweep`) as JSON: `{best, points}` with the CLI's fields.
#[pyfunction]
#[pyo3(signature = (image, b_min, b_max, points, velocity, snr, seed, threads))]
pub fn snapshot_sweep_py(
    py: Python<'_>,
    image: &Bound<'_, PyAny>,
    b_min: f64,
    b_max: f64,
    points: usize,
    velocity: f64,
    snr: f64,
    seed: u64,
    threads: Option<usize>,
) -> PyResult<String> {
    use photonlab_flutter::snapshot::blur_range;
    use photonlab_flutter::snapshot_sweep::snapshot_blur_sweep;
    let held = Held::extract("image", image)?;
    let blurs = blur_range(b_min, b_max, points).map_err(flutter_err)?;
    let best = best_snapshot(velocity).map_err(flutter_err)?;
    let view = held.view();
    compute(py, threads, || {
        let u = view.image("image")?;
        let pts = snapshot_blur_sweep(&u, &blurs, velocity, snr, seed).map_err(flutter_err)?;
        Ok(serde_json::json!({
            "velocity": velocity,
            "snr": snr,
            "seed": seed,
            "best": best,
            "points": pts,
        })
        .to_string())
    })
}

/// One accelerating (motion-invariant) camera analysed as an analog flutter shutter (Thm
/// V.2.1; `mip-camera --accel --exposure --velocity`) as JSON.
#[pyfunction]
#[pyo3(signature = (accel, exposure, velocity, reference_velocity))]
pub fn mip_camera_py(
    py: Python<'_>,
    accel: f64,
    exposure: f64,
    velocity: f64,
    reference_velocity: f64,
) -> PyResult<String> {
    let cam = photonlab_flutter::MipCamera::new(accel, exposure, velocity).map_err(flutter_err)?;
    compute(py, None, || {
        json(&photonlab_flutter::mip_camera_report(&cam, reference_velocity).map_err(flutter_err)?)
    })
}

/// The motion read off a coded image (VIII §4; `estimate-velocity` without `--per-line`):
/// the blur axis when `direction_name` is None, the speed and the sign, as JSON.
#[pyfunction]
#[pyo3(signature = (image, coeffs, dt, v_min, v_max, direction_name, threads))]
pub fn estimate_motion_py(
    py: Python<'_>,
    image: &Bound<'_, PyAny>,
    coeffs: Vec<f64>,
    dt: f64,
    v_min: f64,
    v_max: f64,
    direction_name: Option<&str>,
    threads: Option<usize>,
) -> PyResult<String> {
    let held = Held::extract("image", image)?;
    let c = code(coeffs, dt)?;
    let axis = direction_name.map(direction).transpose()?;
    let view = held.view();
    compute(py, threads, || {
        let img = view.image("image")?;
        let opts = EstimateOptions::with_range(v_min, v_max);
        let m = photonlab_flutter::estimate::estimate_motion(&img, &c, opts, axis)
            .map_err(flutter_err)?;
        Ok(serde_json::json!({
            "velocity": m.velocity,
            "speed": m.speed.velocity,
            "direction": m.direction,
            "direction_estimated": axis.is_none(),
            "contrast": m.contrast,
            "other_contrast": m.other_contrast,
            "sign_contrast": m.sign_contrast,
            "sign_determined": m.sign_determined,
            "spread": m.speed.spread,
            "lines_used": m.speed.lines_used,
            "curve": m.speed.curve,
        })
        .to_string())
    })
}

/// One speed per band of `lines_per_region` lines and their histogram (VIII §4, the data a
/// velocity density is learned from, ch. VII; `estimate-velocity --per-line`) as JSON.
#[pyfunction]
#[pyo3(signature = (image, coeffs, dt, v_min, v_max, direction_name, lines_per_region, bin_width, min_contrast, threads))]
pub fn estimate_per_line_py(
    py: Python<'_>,
    image: &Bound<'_, PyAny>,
    coeffs: Vec<f64>,
    dt: f64,
    v_min: f64,
    v_max: f64,
    direction_name: &str,
    lines_per_region: usize,
    bin_width: f64,
    min_contrast: Option<f64>,
    threads: Option<usize>,
) -> PyResult<String> {
    use photonlab_flutter::estimate::{
        estimate_velocity_per_line, velocity_histogram, MIN_CONTRAST,
    };
    let min_contrast = min_contrast.unwrap_or(MIN_CONTRAST);
    let held = Held::extract("image", image)?;
    let c = code(coeffs, dt)?;
    let d = direction(direction_name)?;
    let view = held.view();
    compute(py, threads, || {
        let img = d.along_rows(view.image("image")?);
        let opts = EstimateOptions::with_range(v_min, v_max);
        let bands =
            estimate_velocity_per_line(&img, &c, opts, lines_per_region).map_err(flutter_err)?;
        let hist = velocity_histogram(&bands, bin_width, min_contrast).map_err(flutter_err)?;
        let histogram: Vec<[f64; 2]> = hist.iter().map(|&(v, w)| [v, w]).collect();
        Ok(serde_json::json!({
            "direction": d,
            "lines_per_region": lines_per_region,
            "bin_width": bin_width,
            "min_contrast": min_contrast,
            "bands": bands,
            "histogram": histogram,
        })
        .to_string())
    })
}

//! The library's defaults under the Python keywords that set them (`photonlab._native.defaults`):
//! read off the library's `Default` impls and constructors, so the Python signatures show the
//! values the CLI's flags default to and never repeat them as literals.

use photonlab_flutter::deblur::DeblurConfig;
use photonlab_flutter::deconvolve::Boundary;
use photonlab_flutter::design::{Constraint, DesignConfig};
use photonlab_flutter::estimate::EstimateOptions;
use photonlab_flutter::mip_analytic::{THESIS_MIP_EXPOSURES, THESIS_MIP_RATIOS};
use photonlab_flutter::simulate::SimulationConfig as FlutterSimulation;
use photonlab_flutter::{BuiltinCode, Direction, ShutterKind};
use photonlab_io::radiometry::{TemperatureOptions, TemperatureUnit};
use photonlab_nuc::dct::DctRequest;
use photonlab_nuc::mire::ScaleChoice;
use photonlab_nuc::video::{ScalePolicy, VideoConfig};
use photonlab_nuc::{
    AdmireConfig, AdmireRule, Axis, MireConfig, NuFamily, Scale, SimulationConfig,
};
use pyo3::prelude::*;
use serde::Serialize;

/// `photonlab.design`'s, `evaluate`'s and `still_mixture`'s keywords.
#[derive(Serialize)]
struct Design {
    length: usize,
    exposure_factor: f64,
    constraint: Constraint,
    seed: u64,
    points: usize,
}

/// `photonlab.nuc.mire`'s keywords.
#[derive(Serialize)]
struct Mire {
    axis: Axis,
    s: ScaleChoice,
    s_max: f64,
    s_step: f64,
    margin: f64,
    coherence: f64,
}

/// `photonlab.nuc.admire`'s keywords that are not the rule's (those default to `None`).
#[derive(Serialize)]
struct Admire {
    axis: Axis,
    s: ScaleChoice,
    s_max: f64,
    s_step: f64,
    rule: AdmireRule,
    sigma: Option<f64>,
    gamma: f64,
    stride: usize,
    denoise: bool,
}

/// `photonlab.nuc.VideoCorrector`'s and `correct_video`'s keywords.
#[derive(Serialize)]
struct Video {
    window: usize,
    causal: bool,
    s: ScalePolicy,
    axis: Axis,
    denoise: bool,
    s_max: f64,
    s_step: f64,
    map_every: usize,
}

/// `photonlab.nuc.denoise_dct`'s keywords.
#[derive(Serialize)]
struct Dct {
    sigma: Option<f64>,
    patch: usize,
    anisotropic: Option<f64>,
    axis: Axis,
}

/// `photonlab.nuc.simulate_nu`'s keywords.
#[derive(Serialize)]
struct SimulateNu {
    strength: f64,
    seed: u64,
    noise: f64,
    photons: Option<f64>,
    correlation: f64,
    axis: Axis,
    family: NuFamily,
}

/// The temperature keywords (`photonlab.ir.temperature`, `calibration=` of `photonlab.nuc`).
#[derive(Serialize)]
struct Temperature {
    unit: TemperatureUnit,
}

/// `photonlab.simulate`'s keywords.
#[derive(Serialize)]
struct Simulate {
    snr: f64,
    seed: u64,
    analog: bool,
    direction: Direction,
    boundary: Boundary,
}

/// `photonlab.deblur`'s keywords (its `range` is [`Estimate`]'s).
#[derive(Serialize)]
struct Deblur {
    direction: Direction,
    boundary: Boundary,
}

/// The velocity search of `photonlab.estimate_velocity`, `estimate_motion`,
/// `estimate_velocity_per_line` and `deblur`, and the blur direction of an acquisition
/// (the deblurring's).
#[derive(Serialize)]
struct Estimate {
    range: (f64, f64),
    direction: Direction,
}

/// `photonlab.mip_camera_table`'s grid (Table V.A.1).
#[derive(Serialize)]
struct MipTable {
    exposures: [f64; 5],
    ratios: [f64; 5],
}

/// Every section, named after the functions that take it, and the readout axis of the NUC
/// functions without a section of their own (`tvline`, `stripe_index`, …).
#[derive(Serialize)]
struct Defaults {
    axis: Axis,
    mire: Mire,
    admire: Admire,
    video: Video,
    dct: Dct,
    simulate_nu: SimulateNu,
    temperature: Temperature,
    simulate: Simulate,
    deblur: Deblur,
    estimate: Estimate,
    design: Design,
    mip_camera_table: MipTable,
}

/// `(s_max, s_step)` of a default scale, which is an automatic scan.
fn scan(scale: Scale) -> PyResult<(f64, f64)> {
    match scale {
        Scale::Auto { s_max, s_step } => Ok((s_max, s_step)),
        Scale::Fixed(_) => Err(pyo3::exceptions::PyRuntimeError::new_err(
            "photonlab internal error: a default scale is not a scan",
        )),
    }
}

fn defaults() -> PyResult<Defaults> {
    let m = MireConfig::default();
    let (m_max, m_step) = scan(m.scale)?;
    let a = AdmireConfig::default();
    let (a_max, a_step) = scan(a.scale)?;
    let v = VideoConfig::default();
    let (v_max, v_step) = scan(v.scan)?;
    let d = DctRequest::default();
    let n = SimulationConfig::default();
    let code = BuiltinCode::Snapshot
        .code(1.0)
        .map_err(crate::conv::flutter_err)?;
    let f = FlutterSimulation::new(code.clone(), 1.0);
    let b = DeblurConfig::new(code, 1.0);
    let e = EstimateOptions::default();
    Ok(Defaults {
        axis: Axis::default(),
        mire: Mire {
            axis: m.axis,
            s: ScaleChoice::from(m.scale),
            s_max: m_max,
            s_step: m_step,
            margin: m.margin,
            coherence: m.coherence,
        },
        admire: Admire {
            axis: a.axis,
            s: ScaleChoice::from(a.scale),
            s_max: a_max,
            s_step: a_step,
            rule: AdmireRule::default(),
            sigma: a.sigma,
            gamma: f64::from(a.gamma),
            stride: a.stride,
            denoise: a.denoise,
        },
        video: Video {
            window: v.window,
            causal: v.causal,
            s: v.policy,
            axis: v.axis,
            denoise: v.denoise,
            s_max: v_max,
            s_step: v_step,
            map_every: v.map_every,
        },
        dct: Dct {
            sigma: d.sigma,
            patch: d.patch,
            anisotropic: d.anisotropic,
            axis: d.axis,
        },
        simulate_nu: SimulateNu {
            strength: n.strength,
            seed: n.seed,
            noise: n.noise_sigma,
            photons: n.photons_per_level,
            correlation: n.correlation,
            axis: n.axis,
            family: NuFamily::default(),
        },
        temperature: Temperature {
            unit: TemperatureOptions::default().unit,
        },
        simulate: Simulate {
            snr: f.snr,
            seed: f.seed,
            analog: f.kind == ShutterKind::Analog,
            direction: f.direction,
            boundary: f.boundary,
        },
        deblur: Deblur {
            direction: b.direction,
            boundary: b.boundary,
        },
        estimate: Estimate {
            range: (e.v_min, e.v_max),
            direction: b.direction,
        },
        design: {
            let d = DesignConfig::default();
            Design {
                length: d.length,
                exposure_factor: d.exposure_factor,
                constraint: d.constraint,
                seed: d.seed,
                points: DesignConfig::CURVE_POINTS,
            }
        },
        mip_camera_table: MipTable {
            exposures: THESIS_MIP_EXPOSURES,
            ratios: THESIS_MIP_RATIOS,
        },
    })
}

/// The library's defaults as a dict: `axis` and the sections (`mire`, `admire`, `video`, `dct`,
/// `simulate_nu`, `temperature`, `simulate`, `deblur`, `estimate`, `design`, `mip_camera_table`), each
/// keyed by the Python keywords; choices as the strings their parsers read back.
#[pyfunction]
pub fn defaults_py(py: Python<'_>) -> PyResult<PyObject> {
    let text = crate::conv::json(&defaults()?)?;
    Ok(py.import("json")?.call_method1("loads", (text,))?.unbind())
}

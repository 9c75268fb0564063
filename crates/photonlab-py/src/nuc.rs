//! Infrared NUC bindings (thesis Part II): thin calls of `photonlab_nuc`, numpy in and out
//! in the input's dtype.

use crate::conv::temperature_options;
use crate::conv::{
    choice, compute, core_err, from_py, json, named, nuc_err, to_py, to_value, Dtype, Error, Held,
    Samples,
};
use photonlab_app::thermal::{correct_then_temperature, TemperatureReport};
use photonlab_core::Image;
use photonlab_io::radiometry::{counts_to_temperature, Calibration, TemperatureOptions};
use photonlab_nuc::admire::{parse_cap_factor, AdmireOverrides};
use photonlab_nuc::dct::{denoise_reported, DctRequest};
use photonlab_nuc::mire::ScaleChoice;
use photonlab_nuc::video::{CorrectedFrame, ScalePolicy, VideoConfig};
use photonlab_nuc::{
    admire, baseline_reported, estimate_noise, mire, simulate_nu_family, stripe_index, tv_line,
    AdmireConfig, AdmireRule, Axis, BaselineMethod, MireConfig, NoiseConfig, NuFamily,
    SimulationConfig,
};
use pyo3::prelude::*;
use serde::Serialize;

/// The `axis` keyword, parsed by the library.
pub fn axis(a: &str) -> PyResult<Axis> {
    choice("axis", a)
}

/// The MIRE configuration of the Python arguments (`s`: `auto` or a scale, as `--s`).
pub fn mire_config(
    axis_name: &str,
    s: &str,
    s_max: f64,
    s_step: f64,
    margin: f64,
    coherence: f64,
) -> PyResult<MireConfig> {
    Ok(MireConfig {
        axis: axis(axis_name)?,
        scale: choice::<ScaleChoice>("s", s)?.scale(s_max, s_step),
        margin,
        coherence,
    })
}

/// The radiometric chain of a single-frame correction: a calibration (JSON of the library's
/// `Calibration`) and the overrides (JSON of `TemperatureOptions`), parsed and checked before
/// any work.
pub struct Thermal {
    pub calibration: Calibration,
    pub options: TemperatureOptions,
}

impl Thermal {
    /// `None` without a calibration.
    pub fn parse(
        calibration: Option<&Bound<'_, PyAny>>,
        options: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Option<Thermal>> {
        let Some(c) = calibration else {
            return Ok(None);
        };
        let calibration: Calibration = from_py("calibration", c)?;
        let options = match options {
            Some(o) => parse_options(o)?,
            None => TemperatureOptions::default(),
        };
        Ok(Some(Thermal {
            calibration,
            options,
        }))
    }
}

/// Temperature options (JSON of `TemperatureOptions`), their overrides checked against the
/// model's domains before any work (emissivity in (0, 1], humidity in [0, 1] ...).
pub fn parse_options(options: &Bound<'_, PyAny>) -> PyResult<TemperatureOptions> {
    let opts = temperature_options(options)?;
    // The overrides alone cannot be checked without a calibration; applied to the library's
    // example calibration, `validate` checks each overridden value against its domain.
    Calibration::example_t420()
        .with_overrides(&opts)
        .validate()
        .map_err(core_err)?;
    Ok(opts)
}

/// Runs `correct` on `img`, or with `thermal` corrects the counts and converts them
/// (`photonlab_app::thermal::correct_then_temperature`): `(output, report, temperature)`.
pub fn correct_maybe_thermal<R>(
    img: &Image,
    thermal: Option<&Thermal>,
    correct: impl FnOnce(&Image) -> photonlab_nuc::Result<(Image, R)>,
) -> PyResult<(Image, R, Option<TemperatureReport>)> {
    match thermal {
        None => {
            let (out, r) = correct(img).map_err(nuc_err)?;
            Ok((out, r, None))
        }
        Some(th) => {
            let mut report = None;
            let t = correct_then_temperature(img, &th.calibration, &th.options, |c| {
                let (out, r) = correct(c)?;
                report = Some(r);
                Ok(out)
            })
            .map_err(nuc_err)?;
            let r = report.ok_or_else(|| {
                pyo3::exceptions::PyRuntimeError::new_err("photonlab internal error: no report")
            })?;
            let rep = TemperatureReport::of(&t.temperatures);
            Ok((t.temperatures.image, r, Some(rep)))
        }
    }
}

/// A report's JSON with `temperature` added when the frame was converted.
pub fn with_temperature<T: Serialize>(
    report: &T,
    temperature: Option<&TemperatureReport>,
) -> PyResult<String> {
    let mut v = serde_json::to_value(report).map_err(|e| {
        pyo3::exceptions::PyRuntimeError::new_err(format!("photonlab internal error: {e}"))
    })?;
    if let (Some(t), Some(map)) = (temperature, v.as_object_mut()) {
        map.insert(
            "temperature".into(),
            serde_json::to_value(t).map_err(|e| {
                pyo3::exceptions::PyRuntimeError::new_err(format!("photonlab internal error: {e}"))
            })?,
        );
    }
    json(&v)
}

/// The dtype of a result: the input's, float32 for temperatures.
fn out_dtype(dtype: Dtype, thermal: Option<&Thermal>) -> Dtype {
    if thermal.is_some() {
        Dtype::F32
    } else {
        dtype
    }
}

/// `(corrected, info_json)` of MIRE (§4.3); with a calibration, the temperatures (float32)
/// of the corrected counts and the report with `temperature`.
#[pyfunction]
#[pyo3(signature = (frame, axis_name, s, s_max, s_step, margin, coherence, threads, calibration=None, options=None))]
pub fn mire_py(
    py: Python<'_>,
    frame: &Bound<'_, PyAny>,
    axis_name: &str,
    s: &str,
    s_max: f64,
    s_step: f64,
    margin: f64,
    coherence: f64,
    threads: Option<usize>,
    calibration: Option<&Bound<'_, PyAny>>,
    options: Option<&Bound<'_, PyAny>>,
) -> PyResult<(PyObject, String)> {
    let held = Held::extract("frame", frame)?;
    let cfg = mire_config(axis_name, s, s_max, s_step, margin, coherence)?;
    let thermal = Thermal::parse(calibration, options)?;
    let view = held.view();
    let dtype = out_dtype(held_dtype(&view), thermal.as_ref());
    let (out, info) = compute(py, threads, || {
        let img = view.image("frame")?;
        let (out, r, t) = correct_maybe_thermal(&img, thermal.as_ref(), |c| {
            let mut r = mire(c, &cfg)?;
            Ok((r.image.take(), r))
        })?;
        Ok((Samples::of(&out, dtype), with_temperature(&r, t.as_ref())?))
    })?;
    Ok((out.into_py(py, &held.shape())?, info))
}

fn held_dtype(v: &crate::conv::View<'_>) -> Dtype {
    match v {
        crate::conv::View::U8(_) => Dtype::U8,
        crate::conv::View::U16(_) => Dtype::U16,
        crate::conv::View::F32(_) => Dtype::F32,
        crate::conv::View::F64(_) => Dtype::F64,
    }
}

/// ADMIRE's keywords as `photonlab.nuc.admire` and `photonlab.batch.admire` hand them over, a
/// dict of every keyword (`None`: the rule's value), the choices as the user wrote them: mapped
/// here, once for both, onto the library's rule ([`AdmireRule`]) and overrides
/// ([`AdmireOverrides`]), each choice parsed by the library.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub struct AdmireKwargs {
    axis: String,
    /// `auto` or a scale (a number is handed over as its text).
    s: String,
    s_max: f64,
    s_step: f64,
    rule: String,
    patch: Option<usize>,
    /// `full`, `square` or a number of pixels.
    patch_along: Option<String>,
    anchor: Option<String>,
    stride: Option<usize>,
    /// A factor or `inf` (a number is handed over as its text).
    cap_factor: Option<String>,
    margin: Option<f64>,
    scan_margin: Option<f64>,
    scan_coherence: Option<f64>,
    denoise: Option<bool>,
    sigma: Option<f64>,
    gamma: Option<f64>,
}

impl AdmireKwargs {
    /// The rule and its configuration with the axis, the scale and the overrides given.
    pub fn config(&self) -> PyResult<(AdmireRule, AdmireConfig)> {
        let rule: AdmireRule = choice("rule", &self.rule)?;
        let overrides = AdmireOverrides {
            patch: self.patch,
            patch_along: self
                .patch_along
                .as_deref()
                .map(|t| choice("patch_along", t))
                .transpose()?,
            anchor: self
                .anchor
                .as_deref()
                .map(|t| choice("anchor", t))
                .transpose()?,
            stride: self.stride,
            cap_factor: self
                .cap_factor
                .as_deref()
                .map(|t| named("cap_factor", parse_cap_factor(t)))
                .transpose()?,
            margin: self.margin,
            scan_margin: self.scan_margin,
            scan_coherence: self.scan_coherence,
            denoise: self.denoise,
            sigma: self.sigma,
            gamma: self.gamma,
        };
        let base = AdmireConfig {
            axis: axis(&self.axis)?,
            scale: choice::<ScaleChoice>("s", &self.s)?.scale(self.s_max, self.s_step),
            ..rule.config()
        };
        Ok((rule, overrides.apply(base)))
    }
}

/// `(corrected, info_json)` of ADMIRE (§5.1 + §5.2); with a calibration, the temperatures
/// (float32) of the corrected counts and the report with `temperature`.
#[pyfunction]
#[pyo3(signature = (frame, kwargs, threads, calibration=None, options=None))]
pub fn admire_py(
    py: Python<'_>,
    frame: &Bound<'_, PyAny>,
    kwargs: AdmireKwargs,
    threads: Option<usize>,
    calibration: Option<&Bound<'_, PyAny>>,
    options: Option<&Bound<'_, PyAny>>,
) -> PyResult<(PyObject, String)> {
    let held = Held::extract("frame", frame)?;
    let (_, cfg) = kwargs.config()?;
    let thermal = Thermal::parse(calibration, options)?;
    let view = held.view();
    let dtype = out_dtype(held.dtype(), thermal.as_ref());
    let (out, info) = compute(py, threads, || {
        let img = view.image("frame")?;
        let (out, r, t) = correct_maybe_thermal(&img, thermal.as_ref(), |c| {
            let mut r = admire(c, &cfg)?;
            Ok((r.image.take(), r))
        })?;
        Ok((Samples::of(&out, dtype), with_temperature(&r, t.as_ref())?))
    })?;
    Ok((out.into_py(py, &held.shape())?, info))
}

/// The noise σ of a frame (`photonlab nuc sigma`): weak-texture patches, stripes projected
/// out (`photonlab_nuc::noise`); the JSON of the library's estimate.
#[pyfunction]
#[pyo3(signature = (frame, threads))]
pub fn estimate_noise_py(
    py: Python<'_>,
    frame: &Bound<'_, PyAny>,
    threads: Option<usize>,
) -> PyResult<String> {
    let held = Held::extract("frame", frame)?;
    let view = held.view();
    compute(py, threads, || {
        let img = view.image("frame")?;
        let r = estimate_noise(&img, &NoiseConfig::default()).map_err(nuc_err)?;
        json(&r)
    })
}

/// The spectral stripe index of a frame in dB (`photonlab nuc stripes`).
#[pyfunction]
#[pyo3(signature = (frame, axis_name))]
pub fn stripe_index_py(py: Python<'_>, frame: &Bound<'_, PyAny>, axis_name: &str) -> PyResult<f64> {
    let held = Held::extract("frame", frame)?;
    let ax = axis(axis_name)?;
    let view = held.view();
    compute(py, None, || {
        let img = view.image("frame")?;
        stripe_index(&img, ax).map_err(nuc_err)
    })
}

/// The line coherence of a frame (`photonlab nuc stripes`'s `line_coherence`); `None` for
/// a frame too small to measure it.
#[pyfunction]
#[pyo3(signature = (frame, axis_name))]
pub fn line_coherence_py(
    py: Python<'_>,
    frame: &Bound<'_, PyAny>,
    axis_name: &str,
) -> PyResult<Option<f64>> {
    let held = Held::extract("frame", frame)?;
    let ax = axis(axis_name)?;
    let view = held.view();
    compute(py, None, || {
        let img = view.image("frame")?;
        photonlab_nuc::metrics::line_coherence(&img, ax).map_err(nuc_err)
    })
}

/// The baseline of a method name, parsed by the library.
pub fn baseline_of(method: &str) -> PyResult<BaselineMethod> {
    choice("method", method)
}

/// `(corrected, info_json)` of a baseline: `tvline` (§6.1) or `colstats`; with a
/// calibration, the temperatures (float32) of the corrected counts.
#[pyfunction]
#[pyo3(signature = (frame, method, axis_name, threads, calibration=None, options=None))]
pub fn baseline_py(
    py: Python<'_>,
    frame: &Bound<'_, PyAny>,
    method: &str,
    axis_name: &str,
    threads: Option<usize>,
    calibration: Option<&Bound<'_, PyAny>>,
    options: Option<&Bound<'_, PyAny>>,
) -> PyResult<(PyObject, String)> {
    let held = Held::extract("frame", frame)?;
    let ax = axis(axis_name)?;
    let method = baseline_of(method)?;
    let thermal = Thermal::parse(calibration, options)?;
    let view = held.view();
    let dtype = out_dtype(held.dtype(), thermal.as_ref());
    let (out, info) = compute(py, threads, || {
        let img = view.image("frame")?;
        // TV-line of what the caller gets back (the rounded samples for integer dtypes, as the
        // CLI reports on the frame it wrote) would differ by the rounding; the library's own
        // figures are on the float planes (of the counts, with a calibration).
        let (out, info, t) =
            correct_maybe_thermal(&img, thermal.as_ref(), |c| baseline_reported(c, method, ax))?;
        Ok((
            Samples::of(&out, dtype),
            with_temperature(&info, t.as_ref())?,
        ))
    })?;
    Ok((out.into_py(py, &held.shape())?, info))
}

/// TV-line of a frame along `axis` (§4.3, the criterion MIRE minimises).
#[pyfunction]
#[pyo3(signature = (frame, axis_name))]
pub fn tv_line_py(py: Python<'_>, frame: &Bound<'_, PyAny>, axis_name: &str) -> PyResult<f64> {
    let held = Held::extract("frame", frame)?;
    let ax = axis(axis_name)?;
    let view = held.view();
    compute(py, None, || Ok(tv_line(&view.image("frame")?, ax)))
}

#[derive(Serialize)]
struct NuInfo {
    strength: f64,
    seed: u64,
    noise: f64,
    photons: Option<f64>,
    correlation: f64,
    axis: Axis,
    family: NuFamily,
    clipped: usize,
}

/// `(corrupted, truth, info_json)` of the NU simulator, transfer functions of `family`.
#[pyfunction]
#[pyo3(signature = (clean, strength, seed, noise, photons, correlation, axis_name, family, threads))]
pub fn simulate_nu_py(
    py: Python<'_>,
    clean: &Bound<'_, PyAny>,
    strength: f64,
    seed: u64,
    noise: f64,
    photons: Option<f64>,
    correlation: f64,
    axis_name: &str,
    family: &str,
    threads: Option<usize>,
) -> PyResult<(PyObject, PyObject, String)> {
    let held = Held::extract("clean", clean)?;
    let family: NuFamily = choice("family", family)?;
    let cfg = SimulationConfig {
        strength,
        seed,
        axis: axis(axis_name)?,
        noise_sigma: noise,
        photons_per_level: photons,
        correlation,
    };
    let view = held.view();
    let dtype = held.dtype();
    let (a, b, info) = compute(py, threads, || {
        let img = view.image("clean")?;
        let r = simulate_nu_family(&img, dtype.format(), &cfg, family).map_err(nuc_err)?;
        let info = NuInfo {
            strength,
            seed,
            noise,
            photons,
            correlation,
            axis: cfg.axis,
            family,
            clipped: r.clipped,
        };
        Ok((
            Samples::of(&r.corrupted, dtype),
            Samples::of(&r.truth, dtype),
            json(&info)?,
        ))
    })?;
    let shape = held.shape();
    Ok((a.into_py(py, &shape)?, b.into_py(py, &shape)?, info))
}

/// `(denoised, info_json)` of the sliding-DCT denoiser (§5.2).
#[pyfunction]
#[pyo3(signature = (image, sigma, patch, anisotropic, axis_name, threads))]
pub fn denoise_dct_py(
    py: Python<'_>,
    image: &Bound<'_, PyAny>,
    sigma: Option<f64>,
    patch: usize,
    anisotropic: Option<f64>,
    axis_name: &str,
    threads: Option<usize>,
) -> PyResult<(PyObject, String)> {
    let held = Held::extract("image", image)?;
    let ax = axis(axis_name)?;
    let view = held.view();
    let dtype = held.dtype();
    let (out, info) = compute(py, threads, || {
        let img = view.image("image")?;
        let request = DctRequest {
            sigma,
            patch,
            anisotropic,
            axis: ax,
        };
        let (r, info) = denoise_reported(&img, &request).map_err(nuc_err)?;
        Ok((Samples::of(&r, dtype), json(&info)?))
    })?;
    Ok((out.into_py(py, &held.shape())?, info))
}

/// The video configuration of the Python arguments (`s`: the scale policy, as `--s`).
fn video_config(
    window: usize,
    causal: bool,
    s: &str,
    axis_name: &str,
    denoise: bool,
    s_max: f64,
    s_step: f64,
    map_every: usize,
) -> PyResult<VideoConfig> {
    Ok(VideoConfig {
        axis: axis(axis_name)?,
        scan: ScaleChoice::Auto.scale(s_max, s_step),
        policy: choice::<ScalePolicy>("s", s)?,
        window,
        causal,
        denoise,
        map_every,
    })
}

/// What the scale policy `s` (as `--s`) does along a sequence, for the Dask blocks, which
/// cannot carry state from block to block: `"auto"` (a scan per frame), `"fixed"` (frozen
/// after the first frame), `"tracked"` (follows the previous frames) or `"given"` (a scale).
#[pyfunction]
pub fn scale_policy_py(s: &str) -> PyResult<&'static str> {
    Ok(match choice::<ScalePolicy>("s", s)? {
        ScalePolicy::PerFrame => "auto",
        ScalePolicy::FixedFromFirst { .. } => "fixed",
        ScalePolicy::Tracked { .. } => "tracked",
        ScalePolicy::Given(_) => "given",
    })
}

/// One calibration or one per frame (JSON: an object, or a list of objects).
pub enum Calibrations {
    /// The same for every frame.
    One(Calibration),
    /// Frame `t` has the `t`-th.
    PerFrame(Vec<Calibration>),
}

impl Calibrations {
    fn parse(obj: &Bound<'_, PyAny>) -> PyResult<Calibrations> {
        let v = to_value("calibration", obj)?;
        let bad = |e: serde_json::Error| Error::new_err(format!("invalid calibration: {e}"));
        if v.is_array() {
            Ok(Calibrations::PerFrame(
                serde_json::from_value(v).map_err(bad)?,
            ))
        } else {
            Ok(Calibrations::One(serde_json::from_value(v).map_err(bad)?))
        }
    }

    fn of(&self, t: usize) -> PyResult<&Calibration> {
        match self {
            Calibrations::One(c) => Ok(c),
            Calibrations::PerFrame(v) => v.get(t).ok_or_else(|| {
                Error::new_err(format!(
                    "invalid calibration: frame {t} has none (the list holds {})",
                    v.len()
                ))
            }),
        }
    }
}

/// The JSON of the temperatures of a corrected sequence (as `photonlab nuc video
/// --temperature --json`): the unit, the parameters used and the undefined pixels per frame.
#[derive(Serialize, Default)]
struct VideoTemperature {
    unit: photonlab_io::radiometry::TemperatureUnit,
    per_frame: Vec<photonlab_io::radiometry::UsedParameters>,
    undefined_pixels: Vec<usize>,
}

/// The streaming video corrector (temporal midway of per-frame MIRE/ADMIRE); with a
/// calibration, every corrected frame (counts) is converted to temperatures (float32) with
/// its own frame's calibration, as `photonlab nuc video --temperature` does.
#[pyclass(module = "photonlab._native", name = "VideoCorrector")]
pub struct PyVideoCorrector {
    inner: photonlab_nuc::video::VideoCorrector,
    /// dtype and shape (numpy) of the first frame; later frames must match.
    first: Option<(Dtype, Vec<usize>)>,
    /// dtype of each pushed frame not yet emitted, by index offset.
    dtypes: std::collections::VecDeque<Dtype>,
    /// The radiometric chain: the default calibration and the options.
    thermal: Option<Thermal>,
    /// The calibration of each pushed frame not yet emitted (with a calibration).
    calibrations: std::collections::VecDeque<Calibration>,
}

type Emitted = Vec<(usize, PyObject, f64)>;

fn emitted(
    py: Python<'_>,
    frames: Vec<CorrectedFrame>,
    dtypes: &mut std::collections::VecDeque<Dtype>,
    shape: &[usize],
) -> PyResult<Emitted> {
    frames
        .into_iter()
        .map(|f| {
            let dtype = dtypes.pop_front().unwrap_or(Dtype::F32);
            Ok((f.index, to_py(py, &f.image, dtype, shape.len() == 2)?, f.s))
        })
        .collect()
}

/// Converts emitted frames (corrected counts) to temperatures with the calibrations queued
/// for them, in order.
fn to_temperatures(
    frames: Vec<CorrectedFrame>,
    thermal: &Thermal,
    calibrations: &mut std::collections::VecDeque<Calibration>,
) -> PyResult<Vec<CorrectedFrame>> {
    frames
        .into_iter()
        .map(|f| {
            let cal = calibrations.pop_front().ok_or_else(|| {
                pyo3::exceptions::PyRuntimeError::new_err(
                    "photonlab internal error: a frame without its calibration",
                )
            })?;
            let t = counts_to_temperature(&f.image, &cal, &thermal.options).map_err(core_err)?;
            Ok(CorrectedFrame {
                index: f.index,
                image: t.image,
                s: f.s,
            })
        })
        .collect()
}

#[pymethods]
impl PyVideoCorrector {
    #[new]
    #[pyo3(signature = (window, causal, s, axis_name, denoise, s_max, s_step, calibration=None, options=None, map_every=1))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        window: usize,
        causal: bool,
        s: &str,
        axis_name: &str,
        denoise: bool,
        s_max: f64,
        s_step: f64,
        calibration: Option<&Bound<'_, PyAny>>,
        options: Option<&Bound<'_, PyAny>>,
        map_every: usize,
    ) -> PyResult<Self> {
        let cfg = video_config(
            window, causal, s, axis_name, denoise, s_max, s_step, map_every,
        )?;
        let thermal = Thermal::parse(calibration, options)?;
        if let Some(th) = &thermal {
            // The model of the default calibration, checked before the first frame.
            photonlab_io::radiometry::RadiometricModel::new(&th.calibration, &th.options)
                .map_err(core_err)?;
        }
        Ok(PyVideoCorrector {
            inner: photonlab_nuc::video::VideoCorrector::new(cfg).map_err(nuc_err)?,
            first: None,
            dtypes: Default::default(),
            thermal,
            calibrations: Default::default(),
        })
    }

    /// Pushes a frame; returns `(index, frame, s)` of the frames whose window is complete
    /// (temperatures with a calibration; `calibration` is this frame's, JSON, when it differs
    /// from the corrector's).
    #[pyo3(signature = (frame, threads=None, calibration=None))]
    fn push(
        &mut self,
        py: Python<'_>,
        frame: &Bound<'_, PyAny>,
        threads: Option<usize>,
        calibration: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Emitted> {
        let held = Held::extract("frame", frame)?;
        let (dtype, shape) = (held.dtype(), held.shape());
        let cal = match (&self.thermal, calibration) {
            (None, Some(_)) => {
                return Err(Error::new_err(
                    "invalid calibration: this corrector has none (give VideoCorrector a                      calibration to convert every frame to temperatures)",
                ))
            }
            (None, None) => None,
            (Some(th), None) => Some(th.calibration.clone()),
            (Some(th), Some(c)) => {
                let cal: Calibration = from_py("calibration", c)?;
                photonlab_io::radiometry::RadiometricModel::new(&cal, &th.options)
                    .map_err(core_err)?;
                Some(cal)
            }
        };
        match &self.first {
            None => self.first = Some((dtype, shape.clone())),
            Some((_, s)) if *s != shape => {
                return Err(Error::new_err(format!(
                    "invalid frame: frame {} has shape {shape:?}, the sequence started with {s:?}",
                    self.inner.received()
                )))
            }
            _ => {}
        }
        let view = held.view();
        let inner = &mut self.inner;
        let frames = compute(py, threads, || {
            let img = view.image("frame")?;
            inner.push_owned(img).map_err(nuc_err)
        })?;
        self.dtypes
            .push_back(out_dtype(dtype, self.thermal.as_ref()));
        if let Some(c) = cal {
            self.calibrations.push_back(c);
        }
        self.emit(py, frames, &shape)
    }

    /// Flushes the frames still waiting for their future neighbours.
    #[pyo3(signature = (threads=None))]
    fn finish(&mut self, py: Python<'_>, threads: Option<usize>) -> PyResult<Emitted> {
        let inner = &mut self.inner;
        let frames = compute(py, threads, || inner.finish().map_err(nuc_err))?;
        let shape = self.first.as_ref().map(|f| f.1.clone()).unwrap_or_default();
        self.emit(py, frames, &shape)
    }

    /// Frames pushed so far.
    #[getter]
    fn received(&self) -> usize {
        self.inner.received()
    }

    /// The frames MIRE corrected so far (the key frames with `map_every` > 1, all otherwise).
    #[getter]
    fn key_frames(&self) -> usize {
        self.inner.key_frames()
    }
}

impl PyVideoCorrector {
    fn emit(
        &mut self,
        py: Python<'_>,
        frames: Vec<CorrectedFrame>,
        shape: &[usize],
    ) -> PyResult<Emitted> {
        let frames = match &self.thermal {
            Some(th) => {
                let calibrations = &mut self.calibrations;
                py.allow_threads(|| to_temperatures(frames, th, calibrations))?
            }
            None => frames,
        };
        emitted(py, frames, &mut self.dtypes, shape)
    }
}

#[derive(Serialize)]
struct VideoInfo {
    frames: usize,
    s_per_frame: Vec<f64>,
    /// The frames MIRE corrected (`map_every` > 1: the key frames; all frames otherwise).
    key_frames: usize,
    flicker_before: f64,
    flicker_after: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    temperature: Option<VideoTemperature>,
}

/// `(corrected_stack, info_json)`: the whole stack (frames first) through one streaming
/// corrector, keeping only frames `keep_from..keep_to` (the Dask blocks' core). With a
/// calibration (JSON object, or a list with one per frame), the kept frames are converted to
/// float32 temperatures after the correction of their counts.
#[pyfunction]
#[pyo3(signature = (stack, window, causal, s, axis_name, denoise, s_max, s_step, keep_from, keep_to, threads, calibration=None, options=None, map_every=1))]
pub fn correct_video_py(
    py: Python<'_>,
    stack: &Bound<'_, PyAny>,
    window: usize,
    causal: bool,
    s: &str,
    axis_name: &str,
    denoise: bool,
    s_max: f64,
    s_step: f64,
    keep_from: usize,
    keep_to: Option<usize>,
    threads: Option<usize>,
    calibration: Option<&Bound<'_, PyAny>>,
    options: Option<&Bound<'_, PyAny>>,
    map_every: usize,
) -> PyResult<(PyObject, String)> {
    let cfg = video_config(
        window, causal, s, axis_name, denoise, s_max, s_step, map_every,
    )?;
    let held = Held::extract("stack", stack)?;
    let shape = held.shape();
    if !(shape.len() == 3 || shape.len() == 4) {
        return Err(Error::new_err(format!(
            "invalid stack: expected frames x H x W (or frames x H x W x C), got shape {shape:?}"
        )));
    }
    let n = shape[0];
    let keep_to = keep_to.unwrap_or(n).min(n);
    let keep_from = keep_from.min(keep_to);
    let thermal = match calibration {
        None => None,
        Some(c) => {
            let cals = Calibrations::parse(c)?;
            let opts = match options {
                Some(o) => parse_options(o)?,
                None => TemperatureOptions::default(),
            };
            // Every kept frame's model, checked before any work.
            for t in keep_from..keep_to {
                photonlab_io::radiometry::RadiometricModel::new(cals.of(t)?, &opts)
                    .map_err(core_err)?;
            }
            Some((cals, opts))
        }
    };
    let per_frame: usize = shape[1..].iter().product();
    let dtype = if thermal.is_some() {
        Dtype::F32
    } else {
        held.dtype()
    };
    let view = held.view();
    let (out, info) = compute(py, threads, || {
        let mut c = photonlab_nuc::video::VideoCorrector::new(cfg).map_err(nuc_err)?;
        let mut out = Samples::with_capacity(dtype, (keep_to - keep_from) * per_frame);
        let mut s_per_frame = Vec::with_capacity(keep_to - keep_from);
        let mut before = Vec::with_capacity(keep_to - keep_from);
        let mut after = Vec::with_capacity(keep_to - keep_from);
        let mut temps = thermal.as_ref().map(|(_, o)| VideoTemperature {
            unit: o.unit,
            ..Default::default()
        });
        let mut take = |frames: Vec<CorrectedFrame>| -> PyResult<()> {
            for f in frames {
                if (keep_from..keep_to).contains(&f.index) {
                    // The flicker is measured on the corrected counts, as the CLI does.
                    after.push(photonlab_app::video_stream::global_mean(&f.image));
                    s_per_frame.push(f.s);
                    match (&thermal, temps.as_mut()) {
                        (Some((cals, opts)), Some(tv)) => {
                            let t = counts_to_temperature(&f.image, cals.of(f.index)?, opts)
                                .map_err(core_err)?;
                            tv.per_frame.push(t.parameters.clone());
                            tv.undefined_pixels.push(t.undefined_pixels);
                            Samples::of(&t.image, dtype).append(&mut out);
                        }
                        _ => Samples::of(&f.image, dtype).append(&mut out),
                    }
                }
            }
            Ok(())
        };
        for t in 0..n {
            let img = view.frame("stack", t)?;
            if (keep_from..keep_to).contains(&t) {
                before.push(photonlab_app::video_stream::global_mean(&img));
            }
            take(c.push_owned(img).map_err(nuc_err)?)?;
            // Past the kept range with its window complete: the rest cannot change it.
            if t >= keep_to + window {
                break;
            }
        }
        take(c.finish().map_err(nuc_err)?)?;
        let info = VideoInfo {
            frames: s_per_frame.len(),
            key_frames: c.key_frames(),
            flicker_before: photonlab_app::video_stream::flicker(&before),
            flicker_after: photonlab_app::video_stream::flicker(&after),
            s_per_frame,
            temperature: temps,
        };
        Ok((out, json(&info)?))
    })?;
    let mut out_shape = shape.clone();
    out_shape[0] = keep_to - keep_from;
    Ok((out.into_py(py, &out_shape)?, info))
}

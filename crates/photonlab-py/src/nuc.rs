//! Infrared NUC bindings (thesis Part II): thin calls of `photonlab_nuc`, numpy in and out
//! in the input's dtype.

use crate::conv::{compute, json, nuc_err, to_py, Dtype, Error, Held, Samples};
use photonlab_core::Image;
use photonlab_nuc::video::{CorrectedFrame, ScalePolicy, VideoConfig};
use photonlab_nuc::{
    admire, column_statistics, dct_denoise, estimate_noise, estimate_sigma, mire, simulate_nu,
    stripe_index, tv_line, tv_line_correction, AdmireConfig, Anchor, Axis, DctConfig, MireConfig,
    NoiseConfig, Scale, SimulationConfig,
};
use pyo3::prelude::*;
use serde::Serialize;

fn axis(a: &str) -> PyResult<Axis> {
    a.parse::<Axis>().map_err(nuc_err)
}

fn scale(s: Option<f64>, s_max: f64, s_step: f64) -> Scale {
    match s {
        Some(v) => Scale::Fixed(v),
        None => Scale::Auto { s_max, s_step },
    }
}

/// `(corrected, info_json)` of MIRE (§4.3).
#[pyfunction]
#[pyo3(signature = (frame, axis_name, s, s_max, s_step, margin, threads))]
pub fn mire_py(
    py: Python<'_>,
    frame: &Bound<'_, PyAny>,
    axis_name: &str,
    s: Option<f64>,
    s_max: f64,
    s_step: f64,
    margin: f64,
    threads: Option<usize>,
) -> PyResult<(PyObject, String)> {
    let held = Held::extract("frame", frame)?;
    let cfg = MireConfig {
        axis: axis(axis_name)?,
        scale: scale(s, s_max, s_step),
        margin,
    };
    let view = held.view();
    let (out, info) = compute(py, threads, || {
        let img = view.image("frame")?;
        let r = mire(&img, &cfg).map_err(nuc_err)?;
        let info = json(&r)?;
        Ok((Samples::of(&r.image, held_dtype(&view)), info))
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

/// `(corrected, info_json)` of ADMIRE (§5.1 + §5.2). `rule` picks the library's rule
/// (`column-strip`, the default; `thesis`; `issue6`); the `None` parameters keep the rule's.
#[pyfunction]
#[pyo3(signature = (frame, axis_name, s, s_max, s_step, sigma, gamma, rule, patch, patch_along, anchor, stride, denoise, cap_factor, margin, scan_margin, threads))]
pub fn admire_py(
    py: Python<'_>,
    frame: &Bound<'_, PyAny>,
    axis_name: &str,
    s: Option<f64>,
    s_max: f64,
    s_step: f64,
    sigma: Option<f64>,
    gamma: f64,
    rule: &str,
    patch: Option<usize>,
    patch_along: Option<&str>,
    anchor: Option<&str>,
    stride: usize,
    denoise: bool,
    cap_factor: Option<f64>,
    margin: Option<f64>,
    scan_margin: Option<f64>,
    threads: Option<usize>,
) -> PyResult<(PyObject, String)> {
    let held = Held::extract("frame", frame)?;
    let d = AdmireConfig::default();
    let base = match rule {
        "column-strip" => d,
        "thesis" => d.thesis(),
        "issue6" => d.issue6(),
        other => {
            return Err(Error::new_err(format!(
                "invalid rule: {other:?}: use \"column-strip\", \"thesis\" or \"issue6\""
            )))
        }
    };
    let patch_along = match patch_along {
        None => base.patch_along,
        Some("full") => Some(usize::MAX),
        Some("square") => None,
        Some(n) => Some(n.parse::<usize>().ok().filter(|&n| n >= 2).ok_or_else(|| {
            Error::new_err(format!(
                "invalid patch_along: {n:?}: use \"full\", \"square\" or a number of pixels >= 2"
            ))
        })?),
    };
    let anchor = match anchor {
        None => base.anchor,
        Some("global") => Anchor::Global,
        Some("identity") => Anchor::Identity,
        Some(other) => {
            return Err(Error::new_err(format!(
                "invalid anchor: {other:?}: use \"global\" or \"identity\""
            )))
        }
    };
    let cfg = AdmireConfig {
        axis: axis(axis_name)?,
        scale: scale(s, s_max, s_step),
        patch: patch.unwrap_or(base.patch),
        patch_along,
        anchor,
        stride,
        denoise,
        sigma,
        gamma: gamma as f32,
        cap_factor: cap_factor.unwrap_or(base.cap_factor),
        margin: margin.unwrap_or(base.margin),
        scan_margin: scan_margin.unwrap_or(base.scan_margin),
        ..base
    };
    let view = held.view();
    let dtype = held.dtype();
    let (out, info) = compute(py, threads, || {
        let img = view.image("frame")?;
        let r = admire(&img, &cfg).map_err(nuc_err)?;
        Ok((Samples::of(&r.image, dtype), json(&r)?))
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

/// A baseline correction of the library.
type Baseline = fn(&Image, Axis) -> photonlab_nuc::Result<Image>;

#[derive(Serialize)]
struct BaselineInfo {
    method: &'static str,
    axis: Axis,
    tv_before: f64,
    tv_after: f64,
    width: usize,
    height: usize,
}

/// `(corrected, info_json)` of a baseline: `tvline` (§6.1) or `colstats`.
#[pyfunction]
#[pyo3(signature = (frame, method, axis_name, threads))]
pub fn baseline_py(
    py: Python<'_>,
    frame: &Bound<'_, PyAny>,
    method: &str,
    axis_name: &str,
    threads: Option<usize>,
) -> PyResult<(PyObject, String)> {
    let held = Held::extract("frame", frame)?;
    let ax = axis(axis_name)?;
    let (method, f): (&'static str, Baseline) = match method {
        "tvline" => ("tvline", tv_line_correction),
        "colstats" => ("colstats", column_statistics),
        other => {
            return Err(Error::new_err(format!(
                "invalid method: {other:?}: use tvline or colstats"
            )))
        }
    };
    let view = held.view();
    let dtype = held.dtype();
    let (out, info) = compute(py, threads, || {
        let img = view.image("frame")?;
        let r = f(&img, ax).map_err(nuc_err)?;
        // TV-line of what the caller gets back (the rounded samples for integer dtypes, as the
        // CLI reports on the frame it wrote) would differ by the rounding; the library's own
        // figures are on the float planes.
        let info = BaselineInfo {
            method,
            axis: ax,
            tv_before: tv_line(&img, ax),
            tv_after: tv_line(&r, ax),
            width: img.width(),
            height: img.height(),
        };
        Ok((Samples::of(&r, dtype), json(&info)?))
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
    clipped: usize,
}

/// `(corrupted, truth, info_json)` of the NU simulator.
#[pyfunction]
#[pyo3(signature = (clean, strength, seed, noise, photons, correlation, axis_name, threads))]
pub fn simulate_nu_py(
    py: Python<'_>,
    clean: &Bound<'_, PyAny>,
    strength: f64,
    seed: u64,
    noise: f64,
    photons: Option<f64>,
    correlation: f64,
    axis_name: &str,
    threads: Option<usize>,
) -> PyResult<(PyObject, PyObject, String)> {
    let held = Held::extract("clean", clean)?;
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
        let r = simulate_nu(&img, dtype.format(), &cfg).map_err(nuc_err)?;
        let info = NuInfo {
            strength,
            seed,
            noise,
            photons,
            correlation,
            axis: cfg.axis,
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

#[derive(Serialize)]
struct DctInfo {
    sigma: f64,
    sigma_estimated: bool,
    threshold: f64,
    patch: usize,
    anisotropic: Option<f64>,
    axis: Option<Axis>,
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
        let (sigma, estimated) = match sigma {
            Some(s) => (s, false),
            None => (estimate_sigma(&img), true),
        };
        let cfg = DctConfig {
            patch,
            anisotropy: anisotropic.map(|g| (ax, g as f32)),
            ..DctConfig::new(sigma as f32)
        };
        let r = dct_denoise(&img, &cfg).map_err(nuc_err)?;
        let info = DctInfo {
            sigma,
            sigma_estimated: estimated,
            threshold: 3.0 * sigma,
            patch,
            anisotropic,
            axis: anisotropic.map(|_| ax),
        };
        Ok((Samples::of(&r, dtype), json(&info)?))
    })?;
    Ok((out.into_py(py, &held.shape())?, info))
}

fn video_config(
    window: usize,
    causal: bool,
    policy: &str,
    given: Option<f64>,
    axis_name: &str,
    denoise: bool,
    s_max: f64,
    s_step: f64,
) -> PyResult<VideoConfig> {
    let policy = match (policy, given) {
        ("auto", _) => ScalePolicy::PerFrame,
        ("fixed", _) => ScalePolicy::FixedFromFirst { frames: 1 },
        ("tracked", _) => photonlab_nuc::video::TRACKED_DEFAULT,
        ("given", Some(s)) => ScalePolicy::Given(s),
        (other, _) => {
            return Err(Error::new_err(format!(
                "invalid s: {other:?}: use \"auto\", \"fixed\", \"tracked\" or a scale in [0, 1024] lines"
            )))
        }
    };
    Ok(VideoConfig {
        axis: axis(axis_name)?,
        scan: Scale::Auto { s_max, s_step },
        policy,
        window,
        causal,
        denoise,
    })
}

/// The streaming video corrector (temporal midway of per-frame MIRE/ADMIRE).
#[pyclass(module = "photonlab._native", name = "VideoCorrector")]
pub struct PyVideoCorrector {
    inner: photonlab_nuc::video::VideoCorrector,
    /// dtype and shape (numpy) of the first frame; later frames must match.
    first: Option<(Dtype, Vec<usize>)>,
    /// dtype of each pushed frame not yet emitted, by index offset.
    dtypes: std::collections::VecDeque<Dtype>,
}

fn emitted(
    py: Python<'_>,
    frames: Vec<CorrectedFrame>,
    dtypes: &mut std::collections::VecDeque<Dtype>,
    shape: &[usize],
) -> PyResult<Vec<(usize, PyObject, f64)>> {
    frames
        .into_iter()
        .map(|f| {
            let dtype = dtypes.pop_front().unwrap_or(Dtype::F32);
            Ok((f.index, to_py(py, &f.image, dtype, shape.len() == 2)?, f.s))
        })
        .collect()
}

#[pymethods]
impl PyVideoCorrector {
    #[new]
    #[pyo3(signature = (window, causal, policy, given, axis_name, denoise, s_max, s_step))]
    fn new(
        window: usize,
        causal: bool,
        policy: &str,
        given: Option<f64>,
        axis_name: &str,
        denoise: bool,
        s_max: f64,
        s_step: f64,
    ) -> PyResult<Self> {
        let cfg = video_config(
            window, causal, policy, given, axis_name, denoise, s_max, s_step,
        )?;
        Ok(PyVideoCorrector {
            inner: photonlab_nuc::video::VideoCorrector::new(cfg).map_err(nuc_err)?,
            first: None,
            dtypes: Default::default(),
        })
    }

    /// Pushes a frame; returns `(index, frame, s)` of the frames whose window is complete.
    #[pyo3(signature = (frame, threads=None))]
    fn push(
        &mut self,
        py: Python<'_>,
        frame: &Bound<'_, PyAny>,
        threads: Option<usize>,
    ) -> PyResult<Vec<(usize, PyObject, f64)>> {
        let held = Held::extract("frame", frame)?;
        let (dtype, shape) = (held.dtype(), held.shape());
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
            inner.push(&img).map_err(nuc_err)
        })?;
        self.dtypes.push_back(dtype);
        emitted(py, frames, &mut self.dtypes, &shape)
    }

    /// Flushes the frames still waiting for their future neighbours.
    #[pyo3(signature = (threads=None))]
    fn finish(
        &mut self,
        py: Python<'_>,
        threads: Option<usize>,
    ) -> PyResult<Vec<(usize, PyObject, f64)>> {
        let inner = &mut self.inner;
        let frames = compute(py, threads, || inner.finish().map_err(nuc_err))?;
        let shape = self.first.as_ref().map(|f| f.1.clone()).unwrap_or_default();
        emitted(py, frames, &mut self.dtypes, &shape)
    }

    /// Frames pushed so far.
    #[getter]
    fn received(&self) -> usize {
        self.inner.received()
    }
}

#[derive(Serialize)]
struct VideoInfo {
    frames: usize,
    s_per_frame: Vec<f64>,
    flicker_before: f64,
    flicker_after: f64,
}

/// `(corrected_stack, info_json)`: the whole stack (frames first) through one streaming
/// corrector, keeping only frames `keep_from..keep_to` (the Dask blocks' core).
#[pyfunction]
#[pyo3(signature = (stack, window, causal, policy, given, axis_name, denoise, s_max, s_step, keep_from, keep_to, threads))]
pub fn correct_video_py(
    py: Python<'_>,
    stack: &Bound<'_, PyAny>,
    window: usize,
    causal: bool,
    policy: &str,
    given: Option<f64>,
    axis_name: &str,
    denoise: bool,
    s_max: f64,
    s_step: f64,
    keep_from: usize,
    keep_to: Option<usize>,
    threads: Option<usize>,
) -> PyResult<(PyObject, String)> {
    let cfg = video_config(
        window, causal, policy, given, axis_name, denoise, s_max, s_step,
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
    let per_frame: usize = shape[1..].iter().product();
    let dtype = held.dtype();
    let view = held.view();
    let (out, info) = compute(py, threads, || {
        let mut c = photonlab_nuc::video::VideoCorrector::new(cfg).map_err(nuc_err)?;
        let mut out = Samples::with_capacity(dtype, (keep_to - keep_from) * per_frame);
        let mut s_per_frame = Vec::with_capacity(keep_to - keep_from);
        let mut before = Vec::with_capacity(keep_to - keep_from);
        let mut after = Vec::with_capacity(keep_to - keep_from);
        let mut take = |frames: Vec<CorrectedFrame>| {
            for f in frames {
                if (keep_from..keep_to).contains(&f.index) {
                    after.push(photonlab_nuc::video_stream::global_mean(&f.image));
                    s_per_frame.push(f.s);
                    Samples::of(&f.image, dtype).append(&mut out);
                }
            }
        };
        for t in 0..n {
            let img = view.frame("stack", t)?;
            if (keep_from..keep_to).contains(&t) {
                before.push(photonlab_nuc::video_stream::global_mean(&img));
            }
            take(c.push(&img).map_err(nuc_err)?);
            // Past the kept range with its window complete: the rest cannot change it.
            if t >= keep_to + window {
                break;
            }
        }
        take(c.finish().map_err(nuc_err)?);
        let info = VideoInfo {
            frames: s_per_frame.len(),
            flicker_before: photonlab_nuc::video_stream::flicker(&before),
            flicker_after: photonlab_nuc::video_stream::flicker(&after),
            s_per_frame,
        };
        Ok((out, json(&info)?))
    })?;
    let mut out_shape = shape.clone();
    out_shape[0] = keep_to - keep_from;
    Ok((out.into_py(py, &out_shape)?, info))
}

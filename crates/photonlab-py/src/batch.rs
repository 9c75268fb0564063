//! Batch bindings: a folder of files through one correction, the Python
//! face of `photonlab nuc mire|admire|tvline|colstats`, `denoise dct` and `ir temperature`
//! with a folder `--input`. The folder is the library's (`photonlab_app::folder`:
//! `collect_inputs`, `prepare_batch`, `run_batch`), the per-file work too
//! (`photonlab_app::per_file::correct_file`, `temperature_file`); this file only builds the
//! configurations and the per-file JSON reports (the CLI's `--json` lines' `result`).

use crate::conv::{compute, core_err, from_py, json, Error};
use crate::nuc::{axis, baseline_of, mire_config, parse_options, AdmireKwargs};
use photonlab_app::folder::{
    collect_inputs, output_extension, parse_format, prepare_batch, run_batch, BatchOptions, Outcome,
};
use photonlab_app::per_file::{correct_file, temperature_file, FileMode, TEMPERATURE_INPUTS};
use photonlab_app::thermal::TemperatureReport;
use photonlab_core::Image;
use photonlab_io::radiometry::TemperatureOptions;
use photonlab_nuc::dct::{denoise_reported, DctRequest};
use photonlab_nuc::{admire, baseline_reported, mire, AdmireRule, Anchor};
use pyo3::prelude::*;
use serde::{Deserialize, Serialize};
// `params_json`: a dict of the method's parameters (floats exact, see `conv::to_value`).
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The largest `jobs=` accepted (as `threads=`).
const MAX_JOBS: usize = 1024;

/// The per-file record handed to Python: `(input, output, status, result_json, error)`.
type Record = (
    PathBuf,
    PathBuf,
    &'static str,
    Option<String>,
    Option<String>,
);

#[derive(Deserialize)]
struct MireParams {
    axis: String,
    s: String,
    s_max: f64,
    s_step: f64,
    margin: f64,
    coherence: f64,
}

#[derive(Deserialize)]
struct BaselineParams {
    axis: String,
}

#[derive(Deserialize)]
struct DctParams {
    axis: String,
    sigma: Option<f64>,
    patch: usize,
    anisotropic: Option<f64>,
}

fn params<T: serde::de::DeserializeOwned>(obj: &Bound<'_, PyAny>) -> PyResult<T> {
    from_py("parameters", obj)
}

fn value<T: Serialize>(v: &T) -> Result<Value, String> {
    serde_json::to_value(v).map_err(|e| e.to_string())
}

/// A report's JSON with `method` first (every `nuc` JSON has it) and `temperature` when the
/// counts were converted: the CLI's per-file `result`.
fn report(
    method: Option<&'static str>,
    fields: Value,
    temperature: Option<&TemperatureReport>,
) -> Result<Value, String> {
    let mut map = serde_json::Map::new();
    if let Some(m) = method {
        map.insert("method".into(), Value::from(m));
    }
    if let Value::Object(f) = fields {
        map.extend(f);
    }
    if let Some(t) = temperature {
        map.insert("temperature".into(), value(t)?);
    }
    Ok(Value::Object(map))
}

/// The ADMIRE rule actually run (the CLI's JSON: the patch clamped to the frame).
#[derive(Serialize)]
struct AdmireHead {
    rule: AdmireRule,
    patch: usize,
    patch_along: usize,
    anchor: Anchor,
    margin: f64,
    cap_factor: Option<f64>,
}

/// The per-file work of a method: `input, output -> result JSON`.
type Work = Box<dyn Fn(&Path, &Path) -> Result<Value, String> + Sync>;

fn work(
    method: &str,
    params_json: &Bound<'_, PyAny>,
    mode: FileMode,
    temperature: Option<TemperatureOptions>,
) -> PyResult<Work> {
    let err = |e: photonlab_nuc::NucError| e.to_string();
    Ok(match method {
        "mire" => {
            let p: MireParams = params(params_json)?;
            let cfg = mire_config(&p.axis, &p.s, p.s_max, p.s_step, p.margin, p.coherence)?;
            Box::new(move |i, o| {
                let r = correct_file(i, o, &mode, |c| {
                    let mut r = mire(c, &cfg)?;
                    Ok((r.image.take(), r))
                })
                .map_err(err)?;
                report(Some("mire"), value(&r.report)?, r.temperature.as_ref())
            })
        }
        "admire" => {
            let (rule, cfg) = params_json.extract::<AdmireKwargs>()?.config()?;
            Box::new(move |i, o| {
                let r = correct_file(i, o, &mode, |c| {
                    let mut r = admire(c, &cfg)?;
                    Ok((r.image.take(), r))
                })
                .map_err(err)?;
                let (patch, patch_along) = cfg.patch_extent(r.report.width, r.report.height);
                let head = AdmireHead {
                    rule,
                    patch,
                    patch_along,
                    anchor: cfg.anchor,
                    margin: cfg.margin,
                    cap_factor: cfg.cap_factor.is_finite().then_some(cfg.cap_factor),
                };
                let mut fields = value(&head)?;
                if let (Value::Object(h), Value::Object(rest)) = (&mut fields, value(&r.report)?) {
                    h.extend(rest);
                }
                report(Some("admire"), fields, r.temperature.as_ref())
            })
        }
        "tvline" | "colstats" => {
            let p: BaselineParams = params(params_json)?;
            let ax = axis(&p.axis)?;
            let m = baseline_of(method)?;
            Box::new(move |i, o| {
                let r = correct_file(i, o, &mode, |c| baseline_reported(c, m, ax)).map_err(err)?;
                report(Some(m.name()), value(&r.report)?, r.temperature.as_ref())
            })
        }
        "dct" => {
            let p: DctParams = params(params_json)?;
            let ax = axis(&p.axis)?;
            if !matches!(p.patch, 8 | 16) {
                return Err(Error::new_err(format!(
                    "invalid patch: {}: use 8 or 16",
                    p.patch
                )));
            }
            if matches!(mode, FileMode::Temperature(_)) {
                return Err(Error::new_err(
                    "invalid temperature: denoise_dct works on images; temperatures are for the \
                     NUC corrections",
                ));
            }
            Box::new(move |i, o| {
                let r = correct_file(i, o, &mode, |c: &Image| {
                    // σ estimated from each image unless given, as `denoise dct` does.
                    let request = DctRequest {
                        sigma: p.sigma,
                        patch: p.patch,
                        anisotropic: p.anisotropic,
                        axis: ax,
                    };
                    denoise_reported(c, &request)
                })
                .map_err(err)?;
                report(None, value(&r.report)?, None)
            })
        }
        "temperature" => {
            let opts = temperature.unwrap_or_default();
            Box::new(move |i, o| {
                let r = temperature_file(i, o, &opts).map_err(err)?;
                value(&r)
            })
        }
        other => {
            return Err(Error::new_err(format!(
                "invalid method: {other:?}: use mire, admire, tvline, colstats, dct or temperature"
            )))
        }
    })
}

/// Runs a batch: `method` over the files `input` names (a directory or a `*`/`?` pattern) or
/// `inputs` lists, into the directory `out`. Bad arguments raise `photonlab.Error` before
/// any work; a failing file is a `"failed"` record and the batch goes on. Returns one record
/// per file in input order.
#[pyfunction]
#[pyo3(signature = (method, input, inputs, out, jobs, skip_existing, format, float, temperature, params_json))]
#[allow(clippy::too_many_arguments)]
pub fn batch_py(
    py: Python<'_>,
    method: &str,
    input: Option<PathBuf>,
    inputs: Option<Vec<PathBuf>>,
    out: PathBuf,
    jobs: Option<usize>,
    skip_existing: bool,
    format: Option<&str>,
    float: bool,
    temperature: Option<&Bound<'_, PyAny>>,
    params_json: &Bound<'_, PyAny>,
) -> PyResult<Vec<Record>> {
    // Arguments first, all of them, before any file is touched.
    if let Some(j) = jobs {
        if !(1..=MAX_JOBS).contains(&j) {
            return Err(Error::new_err(format!(
                "invalid jobs: {j}: use 1 to {MAX_JOBS} (or None for one per core)"
            )));
        }
    }
    let is_temperature = method == "temperature";
    let options = temperature.map(parse_options).transpose()?;
    let thermal = options.is_some() && !is_temperature;
    let format = format
        .map(|f| parse_format(f, thermal || is_temperature))
        .transpose()
        .map_err(core_err)?;
    if float && (thermal || is_temperature) {
        return Err(Error::new_err(
            "invalid float: temperatures are always float32",
        ));
    }
    let mode = match &options {
        Some(o) if !is_temperature => FileMode::Temperature(o.clone()),
        _ => FileMode::Image { float },
    };
    let (extensions, fixed): (&[&str], Option<&str>) = if is_temperature {
        (&TEMPERATURE_INPUTS, Some("tiff"))
    } else {
        (mode.inputs(), mode.fixed_format())
    };
    let work = work(method, params_json, mode, options)?;
    let records = compute(py, None, || {
        let files = match (&input, inputs) {
            (Some(i), None) => collect_inputs(i, extensions).map_err(core_err)?,
            (None, Some(list)) => {
                if list.is_empty() {
                    return Err(Error::new_err("invalid input: the list of files is empty"));
                }
                list
            }
            _ => {
                return Err(Error::new_err(
                    "invalid input: give a directory, a pattern or a list of files",
                ))
            }
        };
        // The CLI's folder rules: a new, empty or photonlab folder, created only once the
        // batch is planned, removed again if nothing was written in it.
        let (_folder, plan) = prepare_batch(&files, &out, |p| {
            output_extension(p, format.as_deref(), fixed)
        })
        .map_err(core_err)?;
        let reports = run_batch(
            &plan,
            BatchOptions {
                jobs: jobs.unwrap_or(0),
                skip_existing,
            },
            |i, o| work(i, o),
            |_| {},
        )
        .map_err(core_err)?;
        reports
            .into_iter()
            .map(|r| {
                let (status, result, error) = match r.outcome {
                    Outcome::Done(v) => ("done", Some(json(&v)?), None),
                    Outcome::Skipped => ("skipped", None, None),
                    Outcome::Failed(e) => ("failed", None, Some(e)),
                };
                Ok((r.item.input, r.item.output, status, result, error))
            })
            .collect::<PyResult<Vec<Record>>>()
    })?;
    Ok(records)
}

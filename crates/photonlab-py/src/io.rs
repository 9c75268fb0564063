//! File bindings: `photonlab_io` readers and writers, the frame streams, and the FLIR
//! radiometric model (counts -> temperatures).

use crate::conv::{
    choice, compute, core_err, from_py, json, temperature_options, to_py, to_py_f32, Dtype, Error,
    Held,
};
use photonlab_core::error::CoreError;
use photonlab_core::{Image, SampleFormat};
use photonlab_io::flir::{decode_flir, FlirSequence};
use photonlab_io::megawave::{decode_megawave, megawave_header};
use photonlab_io::radiometry::{counts_to_temperature, Calibration};
use photonlab_io::stream::{FrameSource, StreamError};
use photonlab_io::{
    decode_image_with_options, read_input_file, read_raw, rjpeg, write_image, DecodeLimits,
    RawSpec, ReadOptions,
};
use pyo3::prelude::*;
use std::path::{Path, PathBuf};

fn raw_spec(raw: Option<&str>) -> PyResult<Option<RawSpec>> {
    raw.map(|r| choice::<RawSpec>("raw", r)).transpose()
}

fn lower_ext(path: &Path) -> String {
    path.extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase()
}

/// `(array, format, metadata_json_or_None)`: one image in the file's own dtype; FLIR files
/// (`.fff`, radiometric JPEG) carry their metadata (calibration, camera, lens, date), MegaWave
/// `.img` files their size and comment.
#[pyfunction]
#[pyo3(signature = (path, raw, page))]
pub fn read_py(
    py: Python<'_>,
    path: PathBuf,
    raw: Option<&str>,
    page: Option<usize>,
) -> PyResult<(PyObject, &'static str, Option<String>)> {
    let spec = raw_spec(raw)?;
    let (image, format, meta) = compute(py, None, || {
        if let Some(spec) = spec {
            let l = read_raw(&path, spec).map_err(core_err)?;
            return Ok((l.image, l.format, None));
        }
        let ext = lower_ext(&path);
        if matches!(ext.as_str(), "seq" | "csq") {
            // As a multi-page TIFF: one frame, chosen by `page` when the file holds several.
            let seq = FlirSequence::open(&path).map_err(core_err)?;
            let index = match page {
                Some(p) => p,
                None if seq.len() == 1 => 0,
                None => {
                    return Err(Error::new_err(format!(
                        "{} is a FLIR sequence ({} frames): choose one frame with page=, or \
                         read them with photonlab.io.frames or photonlab.io.Sequence",
                        path.display(),
                        seq.len()
                    )))
                }
            };
            let f = seq.frame(index).map_err(|e| match e {
                CoreError::Parameter { reason, .. } => {
                    Error::new_err(format!("invalid page: {reason}"))
                }
                other => core_err(other),
            })?;
            let meta = json(&f.metadata)?;
            return Ok((f.counts, SampleFormat::U16, Some(meta)));
        }
        if page.is_none() && ext == "img" {
            // MegaWave IM: the comment holds the history of the modules that made the file.
            let limits = DecodeLimits::default();
            let bytes = read_input_file(&path, limits.max_bytes).map_err(core_err)?;
            let header = megawave_header(&path, &bytes).map_err(core_err)?;
            let l = decode_megawave(&path, &bytes, limits).map_err(core_err)?;
            let meta = serde_json::json!({ "format": "megawave", "megawave": header });
            return Ok((l.image, l.format, Some(meta.to_string())));
        }
        if page.is_none() && matches!(ext.as_str(), "fff" | "jpg" | "jpeg") {
            let limits = DecodeLimits::default();
            let bytes = read_input_file(&path, limits.max_bytes).map_err(core_err)?;
            if ext == "fff" || rjpeg::is_radiometric_jpeg(&bytes) {
                let f = decode_flir(&path, &bytes, limits).map_err(core_err)?;
                let meta = json(&f.metadata)?;
                return Ok((f.counts, SampleFormat::U16, Some(meta)));
            }
            let l = decode_image_with_options(
                &path,
                &bytes,
                ReadOptions {
                    limits,
                    ..ReadOptions::default()
                },
            )
            .map_err(core_err)?;
            return Ok((l.image, l.format, None));
        }
        let opts = match page {
            Some(p) => ReadOptions::page(p),
            None => ReadOptions::default(),
        };
        let l = photonlab_io::read_image_with_options(&path, opts).map_err(core_err)?;
        Ok((l.image, l.format, None))
    })?;
    let dtype = Dtype::of_format(format);
    Ok((to_py(py, &image, dtype, true)?, dtype.name(), meta))
}

/// Writes an array with the file's encoder, at the array's depth (float64 as float32), or
/// at `format` (`uint8`, `uint16`, `float32`).
#[pyfunction]
#[pyo3(signature = (path, array, format))]
pub fn write_py(
    py: Python<'_>,
    path: PathBuf,
    array: &Bound<'_, PyAny>,
    format: Option<&str>,
) -> PyResult<()> {
    let held = Held::extract("array", array)?;
    let fmt = match format {
        None => held.dtype().format(),
        Some("uint8" | "u8") => SampleFormat::U8,
        Some("uint16" | "u16") => SampleFormat::U16,
        Some("float32" | "f32") => SampleFormat::F32,
        Some(other) => {
            return Err(Error::new_err(format!(
                "invalid format: {other:?}: use uint8, uint16 or float32"
            )))
        }
    };
    let view = held.view();
    compute(py, None, || {
        let img = view.samples("array")?;
        write_image(&path, &img, fmt).map_err(core_err)
    })
}

/// Iterator over the frames of a multi-page TIFF, a FLIR `.seq`, a directory of frames or a
/// raw stream, restricted to `frames` (the library's `FrameSource::select`).
#[pyclass(module = "photonlab._native", name = "Frames", unsendable)]
pub struct PyFrames {
    source: Option<FrameSource>,
}

#[pymethods]
impl PyFrames {
    #[new]
    #[pyo3(signature = (path, raw, frames=None))]
    fn new(path: PathBuf, raw: Option<&str>, frames: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let spec = raw_spec(raw)?;
        let range = crate::seq::frame_range(frames)?;
        let source = FrameSource::open(&path, spec, DecodeLimits::default()).map_err(core_err)?;
        let source = if range.is_all() {
            source
        } else {
            source.select(range).map_err(core_err)?
        };
        Ok(PyFrames {
            source: Some(source),
        })
    }

    fn __iter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    /// `(array, format)` of the next frame; a truncated stream raises `photonlab.Error` after
    /// the complete frames.
    fn __next__(&mut self, py: Python<'_>) -> PyResult<Option<(PyObject, &'static str)>> {
        let Some(src) = self.source.as_mut() else {
            return Ok(None);
        };
        match src.next() {
            None => {
                self.source = None;
                Ok(None)
            }
            Some(Ok(l)) => {
                let dtype = Dtype::of_format(l.format);
                Ok(Some((to_py(py, &l.image, dtype, true)?, dtype.name())))
            }
            Some(Err(e)) => {
                self.source = None;
                Err(match e {
                    StreamError::Core(c) => core_err(c),
                    t @ StreamError::Truncated { .. } => Error::new_err(t.to_string()),
                })
            }
        }
    }
}

/// `(temperatures_f32, info_json)`: FLIR counts to object temperatures with a calibration
/// (JSON of the library's `Calibration`) and options (JSON of `TemperatureOptions`).
#[pyfunction]
#[pyo3(signature = (counts, calibration, options))]
pub fn temperature_py(
    py: Python<'_>,
    counts: &Bound<'_, PyAny>,
    calibration: &Bound<'_, PyAny>,
    options: &Bound<'_, PyAny>,
) -> PyResult<(PyObject, String)> {
    // From the Python values, floats exact (`conv::to_value`): a JSON string would go
    // through serde_json's float parser, which may round a calibration's last digit.
    let cal: Calibration = from_py("calibration", calibration)?;
    let opts = temperature_options(options)?;
    let held = Held::extract("counts", counts)?;
    let view = held.view();
    let (t, info): (Image, String) = compute(py, None, || {
        let img = view.samples("counts")?;
        let t = counts_to_temperature(&img, &cal, &opts).map_err(core_err)?;
        #[derive(serde::Serialize)]
        struct Info<'a> {
            unit: &'a photonlab_io::radiometry::TemperatureUnit,
            parameters: &'a photonlab_io::radiometry::UsedParameters,
            undefined_pixels: usize,
        }
        let info = json(&Info {
            unit: &t.unit,
            parameters: &t.parameters,
            undefined_pixels: t.undefined_pixels,
        })?;
        Ok((t.image, info))
    })?;
    Ok((to_py_f32(py, &t)?, info))
}

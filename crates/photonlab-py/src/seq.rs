//! FLIR sequences (`.seq`, `.csq`) for Python: `photonlab_io::flir::FlirSequence` behind
//! `photonlab.io.Sequence`, `frames=` as the library's `FrameRange` (the CLI's `--frames`),
//! and a private writer of test sequences.

use crate::conv::temperature_options;
use crate::conv::{choice, compute, core_err, from_py, json, Error, Held, Samples};
use photonlab_core::error::CoreError;
use photonlab_core::Image;
use photonlab_io::flir::{FlirFile, FlirSequence};
use photonlab_io::flir_meta::{encode_fff_frame, CameraInfo, RawEncoding};
use photonlab_io::radiometry::{counts_to_temperature, Calibration, UsedParameters};
use photonlab_io::stream::StreamError;
use photonlab_io::FrameRange;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyInt, PyString};
use std::path::{Path, PathBuf};

/// `frames=`: `None` (every frame), the CLI's text (`"10:20:2"`), a frame index, or a Python
/// `slice`/`range`, written as that text and parsed by the library's `FromStr`, so that every
/// form is refused with the same message (negative bounds included).
pub fn frame_range(frames: Option<&Bound<'_, PyAny>>) -> PyResult<FrameRange> {
    let Some(obj) = frames.filter(|o| !o.is_none()) else {
        return Ok(FrameRange::ALL);
    };
    let got = || {
        let t = obj
            .get_type()
            .name()
            .map(|n| n.to_string())
            .unwrap_or_default();
        PyTypeError::new_err(format!(
            "frames: expected a string such as \"10:20:2\", a slice, a range or a frame index, \
             got {t}"
        ))
    };
    let text = if let Ok(s) = obj.downcast::<PyString>() {
        s.extract::<String>()?
    } else if let Some(n) = whole(obj)? {
        n
    } else if is_bool(obj) {
        return Err(got());
    } else {
        let kind = obj.get_type().name()?.to_string();
        if kind != "slice" && kind != "range" {
            return Err(got());
        }
        let mut parts = Vec::with_capacity(3);
        for field in ["start", "stop", "step"] {
            let v = obj.getattr(field)?;
            if v.is_none() {
                parts.push(String::new());
            } else if let Some(n) = whole(&v)? {
                parts.push(n);
            } else {
                return Err(got());
            }
        }
        parts.join(":")
    };
    choice("frames", &text)
}

fn is_bool(obj: &Bound<'_, PyAny>) -> bool {
    obj.is_instance_of::<PyBool>()
        || obj
            .get_type()
            .name()
            .is_ok_and(|n| n == "bool" || n == "bool_")
}

/// A Python or numpy integer (anything with `__index__`, bools excepted) as decimal text.
fn whole(obj: &Bound<'_, PyAny>) -> PyResult<Option<String>> {
    if is_bool(obj) {
        return Ok(None);
    }
    if obj.is_instance_of::<PyInt>() {
        return Ok(Some(obj.extract::<i128>()?.to_string()));
    }
    if obj.hasattr("__index__")? {
        let n = obj.call_method0("__index__")?;
        return Ok(Some(n.extract::<i128>()?.to_string()));
    }
    Ok(None)
}

/// The frame indices `frames` selects in a stream of `len` frames (refused as `--frames`).
#[pyfunction]
#[pyo3(signature = (frames, len))]
pub fn frame_indices_py(frames: Option<&Bound<'_, PyAny>>, len: usize) -> PyResult<Vec<usize>> {
    frame_range(frames)?.indices(len).map_err(core_err)
}

/// `photonlab ir temperature --input <sequence> --out <tiff> --frames ...`: the app layer's
/// `per_file::temperature_frames` (all outputs or none), its report as JSON.
#[pyfunction]
#[pyo3(signature = (input, out, frames, options))]
pub fn temperature_file_py(
    py: Python<'_>,
    input: PathBuf,
    out: PathBuf,
    frames: Option<&Bound<'_, PyAny>>,
    options: &Bound<'_, PyAny>,
) -> PyResult<String> {
    let range = frame_range(frames)?;
    let opts = temperature_options(options)?;
    let report = compute(py, None, || {
        photonlab_app::per_file::temperature_frames(&input, &out, &opts, range)
            .map_err(crate::conv::nuc_err)
    })?;
    json(&report)
}

/// The number of pages of a TIFF, read from its directories without decoding an image.
#[pyfunction]
#[pyo3(signature = (path))]
pub fn tiff_pages_py(py: Python<'_>, path: PathBuf) -> PyResult<usize> {
    compute(py, None, || {
        photonlab_io::count_tiff_pages(&path).map_err(core_err)
    })
}

/// A stream error of `path`: a truncation names the file and the cut frame.
pub fn stream_err(path: &Path, e: StreamError) -> PyErr {
    match e {
        StreamError::Core(c) => core_err(c),
        t @ StreamError::Truncated { .. } => {
            Error::new_err(format!("cannot decode {}: {t}", path.display()))
        }
    }
}

/// One frame's entry: the keys of `ir info`'s `frames_info` (the library's `FrameInfo`), with
/// the frame's own calibration always given (the CLI lists it where it changes).
#[derive(serde::Serialize)]
struct FrameInfo {
    #[serde(flatten)]
    entry: photonlab_io::flir::FrameInfo,
    calibration: Option<Calibration>,
}

/// A FLIR `.seq`/`.csq` opened through its frame index (see `photonlab.io.Sequence`).
#[pyclass(module = "photonlab._native", name = "Sequence", frozen)]
pub struct PySequence {
    seq: FlirSequence,
    height: usize,
    width: usize,
}

impl PySequence {
    fn decoded(&self, py: Python<'_>, range: FrameRange) -> PyResult<Vec<FlirFile>> {
        let seq = &self.seq;
        let (h, w) = (self.height, self.width);
        compute(py, None, || {
            let mut out = Vec::new();
            for f in seq.frames(range).map_err(core_err)? {
                let f = f.map_err(|e| stream_err(seq.path(), e))?;
                if (f.counts.height(), f.counts.width()) != (h, w) {
                    let i = f.metadata.frame_index.unwrap_or_default();
                    return Err(Error::new_err(format!(
                        "cannot stack {}: frame {i} (counted from 0) is {}x{}, frame 0 is {w}x{h}",
                        seq.path().display(),
                        f.counts.width(),
                        f.counts.height()
                    )));
                }
                out.push(f);
            }
            Ok(out)
        })
    }

    fn stack(&self, py: Python<'_>, planes: Vec<Samples>, n: usize) -> PyResult<PyObject> {
        let mut it = planes.into_iter();
        let Some(mut all) = it.next() else {
            return Samples::U16(Vec::new()).into_py(py, &[0, self.height, self.width]);
        };
        for p in it {
            p.append(&mut all);
        }
        all.into_py(py, &[n, self.height, self.width])
    }
}

#[pymethods]
impl PySequence {
    #[new]
    #[pyo3(signature = (path))]
    fn new(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        compute(py, None, || {
            let seq = FlirSequence::open(&path).map_err(core_err)?;
            let first = seq.frame(0).map_err(core_err)?;
            Ok(PySequence {
                height: first.counts.height(),
                width: first.counts.width(),
                seq,
            })
        })
    }

    fn __len__(&self) -> usize {
        self.seq.len()
    }

    /// `(frames, height, width)`.
    #[getter]
    fn shape(&self) -> (usize, usize, usize) {
        (self.seq.len(), self.height, self.width)
    }

    #[getter]
    fn path(&self) -> PathBuf {
        self.seq.path().to_path_buf()
    }

    /// Reopened by path when unpickled (a Dask worker indexes the file itself).
    fn __reduce__(slf: &Bound<'_, Self>) -> PyResult<(PyObject, (PathBuf,))> {
        let path = slf.get().seq.path().to_path_buf();
        Ok((slf.get_type().into_any().unbind(), (path,)))
    }

    /// The error a reader of every frame meets after the last complete one, or `None`.
    fn end_error(&self) -> Option<String> {
        self.seq.end_error().map(|e| match e {
            t @ StreamError::Truncated { .. } => {
                format!("cannot decode {}: {t}", self.seq.path().display())
            }
            StreamError::Core(c) => c.to_string(),
        })
    }

    /// The indices `frames` selects.
    #[pyo3(signature = (frames=None))]
    fn indices(&self, frames: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<usize>> {
        frame_range(frames)?
            .indices(self.seq.len())
            .map_err(core_err)
    }

    /// True when `frames` runs to the end of the file (no stop), where a cut or corrupt last
    /// frame is met.
    #[pyo3(signature = (frames=None))]
    fn reaches_end(&self, frames: Option<&Bound<'_, PyAny>>) -> PyResult<bool> {
        Ok(frame_range(frames)?.stop.is_none())
    }

    /// `(counts_u16, metadata_json)` of frame `index`.
    fn frame(&self, py: Python<'_>, index: usize) -> PyResult<(PyObject, String)> {
        let seq = &self.seq;
        let f = compute(py, None, || seq.frame(index).map_err(core_err))?;
        let meta = json(&f.metadata)?;
        let arr = Samples::of(&f.counts, crate::conv::Dtype::U16)
            .into_py(py, &[f.counts.height(), f.counts.width()])?;
        Ok((arr, meta))
    }

    /// The counts of `frames` stacked, uint16 (n, height, width), decoded in parallel.
    #[pyo3(signature = (frames=None))]
    fn read(&self, py: Python<'_>, frames: Option<&Bound<'_, PyAny>>) -> PyResult<PyObject> {
        let range = frame_range(frames)?;
        let files = self.decoded(py, range)?;
        let n = files.len();
        let planes = files
            .iter()
            .map(|f| Samples::of(&f.counts, crate::conv::Dtype::U16))
            .collect();
        self.stack(py, planes, n)
    }

    /// `(temperatures_f32 (n, height, width), info_json)`: each frame with its own
    /// calibration; the info lists each frame's index, parameters and undefined pixels.
    #[pyo3(signature = (frames, options))]
    fn temperature(
        &self,
        py: Python<'_>,
        frames: Option<&Bound<'_, PyAny>>,
        options: &Bound<'_, PyAny>,
    ) -> PyResult<(PyObject, String)> {
        let range = frame_range(frames)?;
        let opts = temperature_options(options)?;
        let files = self.decoded(py, range)?;
        #[derive(serde::Serialize)]
        struct Info {
            index: usize,
            unit: photonlab_io::radiometry::TemperatureUnit,
            parameters: UsedParameters,
            undefined_pixels: usize,
        }
        let path = self.seq.path();
        let (planes, infos) = compute(py, None, || {
            use rayon::prelude::*;
            let done: Vec<(Image, Info)> = files
                .par_iter()
                .map(|f| {
                    let index = f.metadata.frame_index.unwrap_or_default();
                    let in_frame = |e: CoreError| {
                        Error::new_err(format!(
                            "{}: frame {index} (counted from 0): {e}",
                            path.display()
                        ))
                    };
                    let cal = f.calibration().map_err(in_frame)?;
                    let t = counts_to_temperature(&f.counts, cal, &opts).map_err(in_frame)?;
                    Ok((
                        t.image,
                        Info {
                            index,
                            unit: t.unit,
                            parameters: t.parameters,
                            undefined_pixels: t.undefined_pixels,
                        },
                    ))
                })
                .collect::<PyResult<_>>()?;
            Ok(done.into_iter().unzip::<_, _, Vec<_>, Vec<_>>())
        })?;
        let n = planes.len();
        let samples = planes
            .iter()
            .map(|t| Samples::of(t, crate::conv::Dtype::F32))
            .collect::<Vec<_>>();
        let arr = if n == 0 {
            Samples::F32(Vec::new()).into_py(py, &[0, self.height, self.width])?
        } else {
            self.stack(py, samples, n)?
        };
        Ok((arr, json(&infos)?))
    }

    /// JSON list of `{"index", "offset", "bytes", "timestamp", "calibration"}` for `frames`,
    /// read from each frame's camera record without decoding its pixels.
    #[pyo3(signature = (frames=None))]
    fn frame_info(&self, py: Python<'_>, frames: Option<&Bound<'_, PyAny>>) -> PyResult<String> {
        let range = frame_range(frames)?;
        let seq = &self.seq;
        let infos = compute(py, None, || {
            let entries = seq.frame_infos(range).map_err(core_err)?;
            let cams = seq.cameras(range).map_err(core_err)?;
            Ok(entries
                .into_iter()
                .zip(cams)
                .map(|(mut entry, c)| {
                    entry.calibration = None;
                    FrameInfo {
                        entry,
                        calibration: c.and_then(|c| c.calibration),
                    }
                })
                .collect::<Vec<_>>())
        })?;
        json(&infos)
    }

    /// An iterator over `(counts_u16, metadata_json)` of `frames`, decoded in parallel
    /// batches; a cut or corrupt frame raises after the complete ones.
    #[pyo3(signature = (frames=None))]
    fn iter(&self, frames: Option<&Bound<'_, PyAny>>) -> PyResult<PySequenceFrames> {
        let range = frame_range(frames)?;
        let it = self.seq.frames(range).map_err(core_err)?;
        Ok(PySequenceFrames {
            path: self.seq.path().to_path_buf(),
            frames: Some(it),
        })
    }
}

/// The frames of a [`PySequence`] range, in order.
#[pyclass(module = "photonlab._native", name = "SequenceFrames", unsendable)]
pub struct PySequenceFrames {
    path: PathBuf,
    frames: Option<photonlab_io::flir::SequenceFrames>,
}

#[pymethods]
impl PySequenceFrames {
    fn __iter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    fn __next__(&mut self, py: Python<'_>) -> PyResult<Option<(PyObject, String)>> {
        let Some(it) = self.frames.as_mut() else {
            return Ok(None);
        };
        let next = compute(py, None, || Ok(it.next()))?;
        match next {
            None => {
                self.frames = None;
                Ok(None)
            }
            Some(Ok(f)) => {
                let arr = Samples::of(&f.counts, crate::conv::Dtype::U16)
                    .into_py(py, &[f.counts.height(), f.counts.width()])?;
                Ok(Some((arr, json(&f.metadata)?)))
            }
            Some(Err(e)) => {
                self.frames = None;
                Err(stream_err(&self.path, e))
            }
        }
    }
}

/// Test helper (not public API): writes `counts` (uint16 H x W arrays) as FFF frames back to
/// back, each with its calibration, raw records `"jpegls"` (a `.csq`) or `"u16le"` (a `.seq`,
/// or with one frame an `.fff`). The file is written atomically.
#[pyfunction]
#[pyo3(name = "_write_test_sequence", signature = (path, counts, calibrations, encoding))]
pub fn write_test_sequence(
    py: Python<'_>,
    path: PathBuf,
    counts: Vec<Bound<'_, PyAny>>,
    calibrations: Vec<Bound<'_, PyAny>>,
    encoding: &str,
) -> PyResult<()> {
    let encoding = match encoding {
        "jpegls" => RawEncoding::JpegLs,
        "u16le" => RawEncoding::U16Le,
        other => {
            return Err(Error::new_err(format!(
                "invalid encoding: {other:?}: use jpegls or u16le"
            )))
        }
    };
    if counts.len() != calibrations.len() {
        return Err(Error::new_err(
            "invalid calibrations: one per frame of counts",
        ));
    }
    let mut frames = Vec::with_capacity(counts.len());
    for (k, (c, cal)) in counts.iter().zip(&calibrations).enumerate() {
        let held = Held::extract(&format!("counts[{k}]"), c)?;
        let img = held.view().samples(&format!("counts[{k}]"))?;
        let cal: Calibration = from_py("calibration", cal)?;
        frames.push((img, cal));
    }
    compute(py, None, || {
        let mut bytes = Vec::new();
        for (img, cal) in &frames {
            let info = CameraInfo::from_calibration(cal.clone(), img.width(), img.height());
            let fff = encode_fff_frame(&info, img, encoding).map_err(core_err)?;
            bytes.extend_from_slice(&fff);
        }
        photonlab_io::write_atomic(&path, &bytes).map_err(core_err)
    })
}

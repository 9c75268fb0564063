//! numpy <-> [`Image`] conversion, error mapping, the GIL-free compute wrapper and the
//! per-thread-count rayon pools. No algorithm lives here.

use numpy::ndarray::{ArrayViewD, Axis as NdAxis, IxDyn};
use numpy::{IntoPyArray, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use photonlab_core::{CoreError, Image, SampleFormat};
use photonlab_io::radiometry::{TemperatureOptions, TemperatureUnit};
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

pyo3::create_exception!(
    photonlab,
    Error,
    PyValueError,
    "Invalid input or parameter for a photonlab function (a ValueError); the message is the library's."
);

/// The numpy dtype of an input, kept for the output (NUC never rescales, like the CLI).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dtype {
    /// uint8
    U8,
    /// uint16
    U16,
    /// float32
    F32,
    /// float64 (computed in f32 like every photonlab image, returned as float64)
    F64,
}

impl Dtype {
    /// The on-disk format of this dtype (f64 is stored as f32).
    pub fn format(self) -> SampleFormat {
        match self {
            Dtype::U8 => SampleFormat::U8,
            Dtype::U16 => SampleFormat::U16,
            Dtype::F32 | Dtype::F64 => SampleFormat::F32,
        }
    }

    /// The dtype of a sample format.
    pub fn of_format(f: SampleFormat) -> Dtype {
        match f {
            SampleFormat::U8 => Dtype::U8,
            SampleFormat::U16 => Dtype::U16,
            SampleFormat::F32 => Dtype::F32,
        }
    }

    /// The numpy name.
    pub fn name(self) -> &'static str {
        match self {
            Dtype::U8 => "uint8",
            Dtype::U16 => "uint16",
            Dtype::F32 => "float32",
            Dtype::F64 => "float64",
        }
    }
}

/// A borrowed numpy array of one of the accepted dtypes, any strides. `Send`, so it can be
/// read with the GIL released.
pub enum View<'a> {
    /// uint8
    U8(ArrayViewD<'a, u8>),
    /// uint16
    U16(ArrayViewD<'a, u16>),
    /// float32
    F32(ArrayViewD<'a, f32>),
    /// float64
    F64(ArrayViewD<'a, f64>),
}

/// The owner of the borrow behind a [`View`] (keeps numpy's read-only borrow alive).
pub enum Held<'py> {
    /// uint8
    U8(PyReadonlyArrayDyn<'py, u8>),
    /// uint16
    U16(PyReadonlyArrayDyn<'py, u16>),
    /// float32
    F32(PyReadonlyArrayDyn<'py, f32>),
    /// float64
    F64(PyReadonlyArrayDyn<'py, f64>),
}

impl<'py> Held<'py> {
    /// Accepts a numpy array of dtype u8, u16, f32 or f64, any strides, in either byte order
    /// (a non-native one is copied to the native order first); anything else is a
    /// `photonlab.Error` naming `name`.
    pub fn extract(name: &str, obj: &Bound<'py, PyAny>) -> PyResult<Self> {
        match Self::native(obj) {
            Some(held) => Ok(held),
            None => match native_copy(obj)? {
                Some(copy) => Self::native(&copy).ok_or_else(|| refused(name, obj)),
                None => Err(refused(name, obj)),
            },
        }
    }

    fn native(obj: &Bound<'py, PyAny>) -> Option<Self> {
        if let Ok(a) = obj.extract::<PyReadonlyArrayDyn<'py, u16>>() {
            return Some(Held::U16(a));
        }
        if let Ok(a) = obj.extract::<PyReadonlyArrayDyn<'py, u8>>() {
            return Some(Held::U8(a));
        }
        if let Ok(a) = obj.extract::<PyReadonlyArrayDyn<'py, f32>>() {
            return Some(Held::F32(a));
        }
        if let Ok(a) = obj.extract::<PyReadonlyArrayDyn<'py, f64>>() {
            return Some(Held::F64(a));
        }
        None
    }

    /// The borrowed view.
    pub fn view(&self) -> View<'_> {
        match self {
            Held::U8(a) => View::U8(a.as_array()),
            Held::U16(a) => View::U16(a.as_array()),
            Held::F32(a) => View::F32(a.as_array()),
            Held::F64(a) => View::F64(a.as_array()),
        }
    }

    /// The dtype.
    pub fn dtype(&self) -> Dtype {
        match self {
            Held::U8(_) => Dtype::U8,
            Held::U16(_) => Dtype::U16,
            Held::F32(_) => Dtype::F32,
            Held::F64(_) => Dtype::F64,
        }
    }

    /// The shape.
    pub fn shape(&self) -> Vec<usize> {
        match self {
            Held::U8(a) => a.shape().to_vec(),
            Held::U16(a) => a.shape().to_vec(),
            Held::F32(a) => a.shape().to_vec(),
            Held::F64(a) => a.shape().to_vec(),
        }
    }
}

/// A native-byte-order copy of a numpy array of an accepted kind stored in the other byte
/// order (`>u2`, `>f4`, `>f8` on a little-endian machine), which numpy does not count as the
/// same dtype; `None` for anything else.
fn native_copy<'py>(obj: &Bound<'py, PyAny>) -> PyResult<Option<Bound<'py, PyAny>>> {
    use numpy::{PyArrayDescrMethods, PyUntypedArray};
    let Ok(array) = obj.downcast::<PyUntypedArray>() else {
        return Ok(None);
    };
    let descr = array.dtype();
    let accepted = matches!(
        (descr.kind(), descr.itemsize()),
        (b'u', 1 | 2) | (b'f', 4 | 8)
    );
    if !accepted || descr.is_native_byteorder() != Some(false) {
        return Ok(None);
    }
    let native = descr.call_method1("newbyteorder", ("=",))?;
    Ok(Some(obj.call_method1("astype", (native,))?))
}

/// The refusal of an argument that is not an array of an accepted dtype.
fn refused(name: &str, obj: &Bound<'_, PyAny>) -> PyErr {
    let what = match obj.getattr("dtype") {
        Ok(d) => format!("a numpy array of dtype {d}"),
        Err(_) => match obj.get_type().name() {
            Ok(t) => format!("a {t}"),
            Err(e) => return e,
        },
    };
    Error::new_err(format!(
        "invalid {name}: expected a numpy array of dtype uint8, uint16, float32 or float64 \
         (bool, signed integers, float16 and object arrays are not images), got {what}"
    ))
}

fn planes_of<T: Copy + Sync>(
    v: &ArrayViewD<'_, T>,
    conv: impl Fn(T) -> f32 + Sync + Send,
) -> Result<Image, String> {
    use numpy::ndarray::{Ix2, Ix3};
    use rayon::prelude::*;
    // Dynamic-dimension iteration costs an index computation per sample (about a third of a
    // MIRE call on a 640x512 frame), so C-contiguous arrays, the common case, are read as one
    // slice and the others through a fixed-dimension view, row by row.
    match v.ndim() {
        2 => {
            let (h, w) = (v.shape()[0], v.shape()[1]);
            let samples: Vec<f32> = match v.as_slice() {
                // A sample-wise map (the same values at any thread count), split over threads
                // only from a megapixel: a 640x512 u16 frame converts in 0.04 ms on one
                // thread (`nuc_timing conv`), less than waking a second one costs; on two
                // threads the Python call measured 1-2% slower (bench/py_overhead.py).
                Some(s) if s.len() >= 1 << 20 => s
                    .par_iter()
                    .with_min_len(1 << 15)
                    .map(|&x| conv(x))
                    .collect(),
                Some(s) => s.iter().map(|&x| conv(x)).collect(),
                None => {
                    let v2 = v
                        .view()
                        .into_dimensionality::<Ix2>()
                        .map_err(|e| e.to_string())?;
                    let mut out = Vec::with_capacity(h * w);
                    for row in v2.rows() {
                        out.extend(row.iter().map(|&x| conv(x)));
                    }
                    out
                }
            };
            Image::grey(w, h, samples).map_err(|e| e.to_string())
        }
        3 => {
            let (h, w, c) = (v.shape()[0], v.shape()[1], v.shape()[2]);
            let planes = match v.as_slice() {
                // H x W x C interleaved: plane k is every c-th sample from k.
                Some(s) => (0..c)
                    .map(|k| {
                        s.iter()
                            .skip(k)
                            .step_by(c.max(1))
                            .map(|&x| conv(x))
                            .collect()
                    })
                    .collect(),
                None => {
                    let v3 = v
                        .view()
                        .into_dimensionality::<Ix3>()
                        .map_err(|e| e.to_string())?;
                    (0..c)
                        .map(|k| {
                            let plane = v3.index_axis(NdAxis(2), k);
                            let mut out = Vec::with_capacity(h * w);
                            for row in plane.rows() {
                                out.extend(row.iter().map(|&x| conv(x)));
                            }
                            out
                        })
                        .collect()
                }
            };
            Image::new(w, h, planes).map_err(|e| e.to_string())
        }
        n => Err(format!(
            "expected a 2-D (H x W) or 3-D (H x W x C) array, got {n} dimensions"
        )),
    }
}

impl View<'_> {
    /// The image (one plane per channel) of intensities: NaN and infinite samples, which no
    /// computation defines, are refused naming `name` and the first such sample.
    pub fn image(&self, name: &str) -> PyResult<Image> {
        let img = self.samples(name)?;
        if matches!(self, View::F32(_) | View::F64(_)) {
            img.check_finite().map_err(|e| in_argument(name, e))?;
        }
        Ok(img)
    }

    /// The image with its samples as they are, NaN and infinities included (files written
    /// as given, counts whose temperature is undefined).
    pub fn samples(&self, name: &str) -> PyResult<Image> {
        match self {
            View::U8(v) => planes_of(v, f32::from),
            View::U16(v) => planes_of(v, f32::from),
            View::F32(v) => planes_of(v, |x| x),
            View::F64(v) => planes_of(v, |x| x as f32),
        }
        .map_err(|reason| Error::new_err(format!("invalid {name}: {reason}")))
    }

    /// Frame `t` of a stack (frames first), as an image of intensities ([`View::image`]).
    pub fn frame(&self, name: &str, t: usize) -> PyResult<Image> {
        fn sub<'b, T>(v: &'b ArrayViewD<'_, T>, t: usize) -> ArrayViewD<'b, T> {
            v.index_axis(NdAxis(0), t)
        }
        let framed = format!("{name}: frame {t}");
        match self {
            View::U8(v) => View::U8(sub(v, t)).image(&framed),
            View::U16(v) => View::U16(sub(v, t)).image(&framed),
            View::F32(v) => View::F32(sub(v, t)).image(&framed),
            View::F64(v) => View::F64(sub(v, t)).image(&framed),
        }
    }
}

/// A library refusal of an argument's samples, naming the argument instead of the
/// library's `image`.
fn in_argument(name: &str, e: CoreError) -> PyErr {
    match e {
        CoreError::Parameter { reason, .. } => Error::new_err(format!("invalid {name}: {reason}")),
        other => core_err(other),
    }
}

/// The samples of `image` interleaved (H x W x C order) as `dtype`, rounded and clamped for
/// integers exactly as the CLI writes them.
pub enum Samples {
    /// uint8
    U8(Vec<u8>),
    /// uint16
    U16(Vec<u16>),
    /// float32
    F32(Vec<f32>),
    /// float64
    F64(Vec<f64>),
}

fn interleaved_f32(image: &Image) -> Vec<f32> {
    if image.channels() == 1 {
        return image.plane(0).to_vec();
    }
    let mut out = Vec::with_capacity(image.len() * image.channels());
    for i in 0..image.len() {
        for p in image.planes() {
            out.push(p[i]);
        }
    }
    out
}

impl Samples {
    /// Converts `image` to `dtype`.
    pub fn of(image: &Image, dtype: Dtype) -> Samples {
        match dtype {
            Dtype::U8 => Samples::U8(image.to_u8_interleaved()),
            Dtype::U16 => Samples::U16(image.to_u16_interleaved()),
            Dtype::F32 => Samples::F32(interleaved_f32(image)),
            Dtype::F64 => Samples::F64(interleaved_f32(image).into_iter().map(f64::from).collect()),
        }
    }

    /// Appends to a stack buffer of the same variant.
    pub fn append(self, to: &mut Samples) {
        match (self, to) {
            (Samples::U8(a), Samples::U8(b)) => b.extend(a),
            (Samples::U16(a), Samples::U16(b)) => b.extend(a),
            (Samples::F32(a), Samples::F32(b)) => b.extend(a),
            (Samples::F64(a), Samples::F64(b)) => b.extend(a),
            _ => {}
        }
    }

    /// An empty buffer of `dtype` with room for `n` samples.
    pub fn with_capacity(dtype: Dtype, n: usize) -> Samples {
        match dtype {
            Dtype::U8 => Samples::U8(Vec::with_capacity(n)),
            Dtype::U16 => Samples::U16(Vec::with_capacity(n)),
            Dtype::F32 => Samples::F32(Vec::with_capacity(n)),
            Dtype::F64 => Samples::F64(Vec::with_capacity(n)),
        }
    }

    /// An owned numpy array of `shape`.
    pub fn into_py(self, py: Python<'_>, shape: &[usize]) -> PyResult<PyObject> {
        fn arr<T: numpy::Element>(
            py: Python<'_>,
            v: Vec<T>,
            shape: &[usize],
        ) -> PyResult<PyObject> {
            let a = numpy::ndarray::Array::from_shape_vec(IxDyn(shape), v)
                .map_err(|e| PyRuntimeError::new_err(format!("photonlab internal error: {e}")))?;
            Ok(a.into_pyarray(py).into_any().unbind())
        }
        match self {
            Samples::U8(v) => arr(py, v, shape),
            Samples::U16(v) => arr(py, v, shape),
            Samples::F32(v) => arr(py, v, shape),
            Samples::F64(v) => arr(py, v, shape),
        }
    }
}

/// The numpy shape of `image`: H x W for grey when `grey_2d`, else H x W x C.
pub fn shape_of(image: &Image, grey_2d: bool) -> Vec<usize> {
    if grey_2d && image.channels() == 1 {
        vec![image.height(), image.width()]
    } else {
        vec![image.height(), image.width(), image.channels()]
    }
}

/// `image` as an owned numpy array of `dtype`, 2-D when `grey_2d` and it has one plane.
pub fn to_py(py: Python<'_>, image: &Image, dtype: Dtype, grey_2d: bool) -> PyResult<PyObject> {
    Samples::of(image, dtype).into_py(py, &shape_of(image, grey_2d))
}

/// A float32 numpy array of the image (simulations, restorations, temperatures).
pub fn to_py_f32(py: Python<'_>, image: &Image) -> PyResult<PyObject> {
    to_py(py, image, Dtype::F32, true)
}

/// Maps a core error: an I/O failure is an `OSError` (`FileNotFoundError` for a missing
/// file), everything else a `photonlab.Error` (a `ValueError`) with the library's message.
pub fn core_err(e: CoreError) -> PyErr {
    let msg = e.to_string();
    core_class(&e, msg)
}

/// The exception type of a core error, carrying `msg`.
fn core_class(e: &CoreError, msg: String) -> PyErr {
    match e {
        CoreError::Io { source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(msg)
        }
        CoreError::InputPath { path, .. } if !path.exists() => PyFileNotFoundError::new_err(msg),
        CoreError::Io { .. } | CoreError::InputPath { .. } => PyOSError::new_err(msg),
        _ => Error::new_err(msg),
    }
}

/// Maps a NUC error.
pub fn nuc_err(e: photonlab_nuc::NucError) -> PyErr {
    use photonlab_nuc::NucError;
    match e {
        NucError::Core(c) => core_err(c),
        // The message says which file; the exception type is the innermost error's.
        NucError::Within { .. } => {
            let msg = e.to_string();
            match e.root() {
                NucError::Core(c) => core_class(c, msg),
                _ => Error::new_err(msg),
            }
        }
        other => Error::new_err(other.to_string()),
    }
}

/// Maps a flutter error. The library names the image it is given `input` (the CLI's
/// `--input`); every Python function taking one calls it `image`.
pub fn flutter_err(e: photonlab_flutter::FlutterError) -> PyErr {
    match e {
        photonlab_flutter::FlutterError::Core(c) => core_err(c),
        photonlab_flutter::FlutterError::Parameter {
            name: "input",
            reason,
        } => Error::new_err(format!("invalid image: {reason}")),
        other => Error::new_err(other.to_string()),
    }
}

/// A library error that may be a refused parameter: its reason, to name the keyword instead.
pub trait ParameterError: Sized {
    /// `Ok(reason)` for a refused parameter, otherwise the error as a Python exception.
    fn reason(self) -> Result<String, PyErr>;
}

impl ParameterError for photonlab_nuc::NucError {
    fn reason(self) -> Result<String, PyErr> {
        match self {
            photonlab_nuc::NucError::Parameter { reason, .. } => Ok(reason),
            other => Err(nuc_err(other)),
        }
    }
}

impl ParameterError for photonlab_flutter::FlutterError {
    fn reason(self) -> Result<String, PyErr> {
        match self {
            photonlab_flutter::FlutterError::Parameter { reason, .. } => Ok(reason),
            other => Err(flutter_err(other)),
        }
    }
}

impl ParameterError for CoreError {
    fn reason(self) -> Result<String, PyErr> {
        match self {
            CoreError::Parameter { reason, .. } => Ok(reason),
            other => Err(core_err(other)),
        }
    }
}

/// A choice string parsed by the library's `FromStr` (the parser the CLI uses), a refusal
/// raised as `photonlab.Error` naming the Python keyword `keyword`.
pub fn choice<T>(keyword: &str, text: &str) -> PyResult<T>
where
    T: std::str::FromStr,
    T::Err: ParameterError,
{
    named(keyword, text.parse::<T>())
}

/// A library result whose refused parameter is raised as `photonlab.Error` naming the Python
/// keyword `keyword` (other errors as [`nuc_err`], [`flutter_err`], [`core_err`]).
pub fn named<T, E: ParameterError>(keyword: &str, result: Result<T, E>) -> PyResult<T> {
    result.map_err(|e| match e.reason() {
        Ok(reason) => Error::new_err(format!("invalid {keyword}: {reason}")),
        Err(other) => other,
    })
}

/// A JSON report (the library's serde form) as a string for the Python layer.
pub fn json<T: serde::Serialize>(v: &T) -> PyResult<String> {
    serde_json::to_string(v)
        .map_err(|e| PyRuntimeError::new_err(format!("photonlab internal error: {e}")))
}

/// The largest `threads=` accepted.
const MAX_THREADS: usize = 1024;

fn pool(n: usize) -> PyResult<Arc<rayon::ThreadPool>> {
    static POOLS: OnceLock<Mutex<HashMap<usize, Arc<rayon::ThreadPool>>>> = OnceLock::new();
    let pools = POOLS.get_or_init(|| Mutex::new(HashMap::new()));
    let mut map = pools
        .lock()
        .map_err(|_| PyRuntimeError::new_err("photonlab internal error: thread pool lock"))?;
    if let Some(p) = map.get(&n) {
        return Ok(Arc::clone(p));
    }
    let p = Arc::new(
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| PyRuntimeError::new_err(format!("cannot start {n} threads: {e}")))?,
    );
    map.insert(n, Arc::clone(&p));
    Ok(p)
}

/// Runs `f` with the GIL released, on a rayon pool of `threads` threads (the global pool when
/// `None`), turning a Rust panic into a `RuntimeError` instead of aborting the interpreter.
///
/// `f` itself runs on one of the pool's workers (`install`, or `rayon::scope` for the global
/// pool), not on the Python thread: every parallel loop inside it then starts from a worker,
/// where rayon pushes onto its own deque, instead of injecting from outside and blocking on a
/// latch once per loop. An automatic MIRE runs dozens of such loops; started from outside it
/// was ~10% slower (bench/py_overhead.py).
pub fn compute<T, F>(py: Python<'_>, threads: Option<usize>, f: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> PyResult<T> + Send,
{
    let pool = match threads {
        None => None,
        Some(n) if (1..=MAX_THREADS).contains(&n) => Some(pool(n)?),
        Some(n) => {
            return Err(Error::new_err(format!(
                "invalid threads: {n}: use 1 to {MAX_THREADS} (or None for all cores)"
            )))
        }
    };
    py.allow_threads(move || {
        let run = std::panic::AssertUnwindSafe(move || match &pool {
            Some(p) => p.install(f),
            None => rayon::scope(|_| f()),
        });
        std::panic::catch_unwind(run).unwrap_or_else(|p| {
            let msg = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            Err(PyRuntimeError::new_err(format!(
                "photonlab internal error (please report): {msg}"
            )))
        })
    })
}

/// A Python value (None, bool, int, float, str, list/tuple, mapping with str keys) as JSON,
/// floats kept exactly: handing the library a calibration or options as a JSON *string*
/// would go through serde_json's float parser, which may round the last digit (its exact
/// mode is a feature the workspace does not enable), and a calibration read from a file
/// must reach the model bit for bit to give the CLI's temperatures and reports.
pub fn to_value(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<serde_json::Value> {
    use pyo3::types::{PyBool, PyDict, PyInt, PyList, PyString, PyTuple};
    use serde_json::Value;
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = obj.downcast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    if obj.is_instance_of::<PyInt>() {
        if let Ok(i) = obj.extract::<i64>() {
            return Ok(Value::from(i));
        }
        if let Ok(u) = obj.extract::<u64>() {
            return Ok(Value::from(u));
        }
    }
    if let Ok(s) = obj.downcast::<PyString>() {
        return Ok(Value::String(s.extract::<String>()?));
    }
    if let Ok(l) = obj.downcast::<PyList>() {
        return l
            .iter()
            .map(|x| to_value(name, &x))
            .collect::<PyResult<Vec<_>>>()
            .map(Value::Array);
    }
    if let Ok(t) = obj.downcast::<PyTuple>() {
        return t
            .iter()
            .map(|x| to_value(name, &x))
            .collect::<PyResult<Vec<_>>>()
            .map(Value::Array);
    }
    if let Ok(d) = obj.downcast::<PyDict>() {
        let mut map = serde_json::Map::new();
        for (k, v) in d.iter() {
            let key: String = k
                .extract()
                .map_err(|_| Error::new_err(format!("invalid {name}: keys must be strings")))?;
            map.insert(key, to_value(name, &v)?);
        }
        return Ok(Value::Object(map));
    }
    // Floats last (numpy scalars too): exact f64.
    if let Ok(f) = obj.extract::<f64>() {
        return serde_json::Number::from_f64(f)
            .map(Value::Number)
            .ok_or_else(|| Error::new_err(format!("invalid {name}: {f} is not a finite number")));
    }
    Err(Error::new_err(format!(
        "invalid {name}: cannot read a {} as a value",
        obj.get_type().name()?
    )))
}

/// A library type (serde) from a Python value ([`to_value`], floats exact).
pub fn from_py<T: serde::de::DeserializeOwned>(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<T> {
    serde_json::from_value(to_value(name, obj)?)
        .map_err(|e| Error::new_err(format!("invalid {name}: {e}")))
}

/// Temperature options (a dict of the library's `TemperatureOptions`, floats exact), the unit
/// parsed by the library's `FromStr` (as `--unit`).
pub fn temperature_options(options: &Bound<'_, PyAny>) -> PyResult<TemperatureOptions> {
    let mut v = to_value("options", options)?;
    if let Some(unit) = v.get_mut("unit") {
        if let Some(text) = unit.as_str() {
            let parsed: TemperatureUnit = choice("unit", text)?;
            *unit = serde_json::to_value(parsed).map_err(|e| {
                pyo3::exceptions::PyRuntimeError::new_err(format!("photonlab internal error: {e}"))
            })?;
        }
    }
    serde_json::from_value(v).map_err(|e| Error::new_err(format!("invalid options: {e}")))
}

//! # photonlab-py
//!
//! The native half of the `photonlab` Python package (`photonlab._native`): thin pyo3
//! wrappers of the photonlab-core, photonlab-flutter and photonlab-nuc public API, numpy in and
//! numpy out. No algorithm lives here: every function converts its arrays, releases the GIL,
//! calls the library on a rayon pool of the requested size and converts back; library errors
//! become `photonlab.Error` (a `ValueError`) or `OSError`, and a panic a `RuntimeError`. The
//! Pythonic API (keyword defaults, result objects, docstrings, Dask) is the pure-Python layer
//! in `python/photonlab/`.

mod batch;
mod conv;
mod defaults;
mod flutter;
mod io;
mod nuc;
mod seq;

use pyo3::prelude::*;

/// The `photonlab._native` extension module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("Error", m.py().get_type::<conv::Error>())?;
    m.add_function(wrap_pyfunction!(defaults::defaults_py, m)?)?;
    m.add_function(wrap_pyfunction!(nuc::mire_py, m)?)?;
    m.add_function(wrap_pyfunction!(nuc::admire_py, m)?)?;
    m.add_function(wrap_pyfunction!(nuc::estimate_noise_py, m)?)?;
    m.add_function(wrap_pyfunction!(nuc::stripe_index_py, m)?)?;
    m.add_function(wrap_pyfunction!(nuc::line_coherence_py, m)?)?;
    m.add_function(wrap_pyfunction!(nuc::baseline_py, m)?)?;
    m.add_function(wrap_pyfunction!(nuc::tv_line_py, m)?)?;
    m.add_function(wrap_pyfunction!(nuc::simulate_nu_py, m)?)?;
    m.add_function(wrap_pyfunction!(nuc::denoise_dct_py, m)?)?;
    m.add_function(wrap_pyfunction!(nuc::correct_video_py, m)?)?;
    m.add_function(wrap_pyfunction!(nuc::scale_policy_py, m)?)?;
    m.add_class::<nuc::PyVideoCorrector>()?;
    m.add_function(wrap_pyfunction!(flutter::codes_py, m)?)?;
    m.add_function(wrap_pyfunction!(flutter::resolve_code_py, m)?)?;
    m.add_function(wrap_pyfunction!(flutter::check_code_py, m)?)?;
    m.add_function(wrap_pyfunction!(flutter::spectrum_py, m)?)?;
    m.add_function(wrap_pyfunction!(flutter::snr_py, m)?)?;
    m.add_function(wrap_pyfunction!(flutter::best_snapshot_py, m)?)?;
    m.add_function(wrap_pyfunction!(flutter::burst_py, m)?)?;
    m.add_function(wrap_pyfunction!(flutter::still_scene_py, m)?)?;
    m.add_function(wrap_pyfunction!(flutter::mip_camera_table_py, m)?)?;
    m.add_function(wrap_pyfunction!(flutter::simulate_py, m)?)?;
    m.add_function(wrap_pyfunction!(flutter::estimate_velocity_py, m)?)?;
    m.add_function(wrap_pyfunction!(flutter::deblur_py, m)?)?;
    m.add_function(wrap_pyfunction!(flutter::design_py, m)?)?;
    m.add_function(wrap_pyfunction!(flutter::reverse_py, m)?)?;
    m.add_function(wrap_pyfunction!(flutter::metrics_py, m)?)?;
    m.add_function(wrap_pyfunction!(flutter::evaluate_code_py, m)?)?;
    m.add_function(wrap_pyfunction!(flutter::still_mixture_py, m)?)?;
    m.add_function(wrap_pyfunction!(flutter::snapshot_sweep_py, m)?)?;
    m.add_function(wrap_pyfunction!(flutter::mip_camera_py, m)?)?;
    m.add_function(wrap_pyfunction!(flutter::estimate_motion_py, m)?)?;
    m.add_function(wrap_pyfunction!(flutter::estimate_per_line_py, m)?)?;
    m.add_function(wrap_pyfunction!(batch::batch_py, m)?)?;
    m.add_function(wrap_pyfunction!(io::read_py, m)?)?;
    m.add_function(wrap_pyfunction!(io::write_py, m)?)?;
    m.add_function(wrap_pyfunction!(io::temperature_py, m)?)?;
    m.add_class::<io::PyFrames>()?;
    m.add_class::<seq::PySequence>()?;
    m.add_class::<seq::PySequenceFrames>()?;
    m.add_function(wrap_pyfunction!(seq::write_test_sequence, m)?)?;
    m.add_function(wrap_pyfunction!(seq::frame_indices_py, m)?)?;
    m.add_function(wrap_pyfunction!(seq::tiff_pages_py, m)?)?;
    m.add_function(wrap_pyfunction!(seq::temperature_file_py, m)?)?;
    Ok(())
}

"""photonlab: photon-limited imaging from Y. Tendero's thesis *Mathematical theory of the
flutter shutter* (flutter-shutter cameras: SNR theory, code design, a Poisson camera
simulator, velocity estimation, deblurring) and its infrared part (non-uniformity correction:
MIRE, ADMIRE, DCT denoising, video NUC).

numpy in, numpy out; the computation runs in Rust with the GIL released.

- flutter-shutter functions at the top level: :func:`codes`, :class:`Code`, :func:`snr`,
  :func:`best_snapshot`, :func:`simulate`, :func:`design`, :func:`reverse`,
  :func:`estimate_velocity`, :func:`deblur`, :func:`metrics`;
- :mod:`photonlab.nuc`: infrared NUC (MIRE, ADMIRE, baselines, NU simulator, video);
- :func:`denoise_dct`; :mod:`photonlab.io` (files, FLIR metadata, frame streams);
  :mod:`photonlab.ir` (FLIR counts to temperatures); :mod:`photonlab.batch` (folders of
  files, as the CLI's folder ``--input``); :mod:`photonlab.dask` (scale-out).

Bad input raises :class:`photonlab.Error` (a ``ValueError``) with the library's message; file
system failures raise ``OSError``.
"""

from ._native import Error
from ._report import Report
from .flutter import (
    Code,
    Simulation,
    best_snapshot,
    burst,
    codes,
    deblur,
    design,
    estimate_motion,
    estimate_velocity,
    estimate_velocity_per_line,
    evaluate,
    metrics,
    mip_camera,
    mip_camera_table,
    reverse,
    simulate,
    snapshot_sweep,
    snr,
    still_mixture,
    still_scene,
)
from .nuc import denoise_dct
from . import batch, io, ir, nuc

__all__ = [
    "Error",
    "Report",
    "Code",
    "Simulation",
    "best_snapshot",
    "burst",
    "codes",
    "deblur",
    "design",
    "estimate_motion",
    "estimate_velocity",
    "estimate_velocity_per_line",
    "evaluate",
    "metrics",
    "mip_camera",
    "mip_camera_table",
    "reverse",
    "simulate",
    "snapshot_sweep",
    "snr",
    "still_mixture",
    "still_scene",
    "denoise_dct",
    "batch",
    "io",
    "ir",
    "nuc",
]

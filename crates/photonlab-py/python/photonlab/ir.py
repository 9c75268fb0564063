"""Thermography: FLIR raw counts to object temperatures (the FLIR radiometric model of
``photonlab_io::radiometry``: Planck constants R1, R2, B, F, O, emissivity, reflected and
atmospheric temperatures, humidity, distance, IR window), for one frame or the frames of a
FLIR ``.seq``/``.csq``."""

from __future__ import annotations

import json
from typing import Any, Dict, List, Mapping, Optional, Tuple

import numpy as np

from . import _native
from ._args import path as _path, real as _real, text as _text
from ._report import Report

__all__ = ["temperature", "temperature_frames", "temperature_file"]

# The library's default unit (``TemperatureOptions::default()``, the CLI's ``--unit``).
_UNIT = _native.defaults_py()["temperature"]["unit"]


def _options(*, unit: str = _UNIT, emissivity: Optional[float] = None,
             object_distance: Optional[float] = None,
             reflected_temperature: Optional[float] = None,
             atmospheric_temperature: Optional[float] = None,
             relative_humidity: Optional[float] = None,
             ir_window_temperature: Optional[float] = None,
             ir_window_transmission: Optional[float] = None) -> Dict[str, Any]:
    """The library's ``TemperatureOptions`` (the overrides and the unit), as a dict: handed
    to the native layer as Python floats, never through a JSON string, so that every value
    reaches the model exactly."""
    given = {
        "emissivity": emissivity,
        "object_distance": object_distance,
        "reflected_temperature": reflected_temperature,
        "atmospheric_temperature": atmospheric_temperature,
        "relative_humidity": relative_humidity,
        "ir_window_temperature": ir_window_temperature,
        "ir_window_transmission": ir_window_transmission,
    }
    opts: Dict[str, Any] = {k: None if v is None else _real(k, v) for k, v in given.items()}
    opts["unit"] = _text("unit", unit)
    return opts


#: The keyword arguments of the temperature overrides (shared by ``ir.temperature``, the
#: ``calibration=`` path of :mod:`photonlab.nuc` and :mod:`photonlab.batch`).
OVERRIDES = ("emissivity", "object_distance", "reflected_temperature",
             "atmospheric_temperature", "relative_humidity", "ir_window_temperature",
             "ir_window_transmission")


def _calibration_dict(calibration: Any, got: str = "") -> Dict[str, Any]:
    """One calibration mapping as a plain dict; anything else is refused, naming it."""
    if not isinstance(calibration, Mapping):
        raise _native.Error("invalid calibration: expected a mapping such as "
                            "photonlab.io.read('x.fff').metadata['camera']['calibration'], got "
                            f"{got}{type(calibration).__name__}")
    return dict(calibration)


def _calibration_json(calibration: Any) -> Any:
    """A calibration mapping (or a list of them, one per frame) as plain dicts."""
    if isinstance(calibration, (list, tuple)):
        return [_calibration_dict(c, got="a sequence holding ") for c in calibration]
    return _calibration_dict(calibration)


def temperature(counts: np.ndarray, calibration: Mapping[str, Any], *,
                emissivity: Optional[float] = None, object_distance: Optional[float] = None,
                reflected_temperature: Optional[float] = None,
                atmospheric_temperature: Optional[float] = None,
                relative_humidity: Optional[float] = None,
                ir_window_temperature: Optional[float] = None,
                ir_window_transmission: Optional[float] = None,
                unit: str = _UNIT) -> Tuple[np.ndarray, Report]:
    """Object temperatures (float32, NaN where the model is undefined) from FLIR counts.

    ``calibration`` is the file's calibration, e.g.
    ``photonlab.io.read("x.fff").metadata["camera"]["calibration"]``; the keyword arguments
    override its object parameters (°C, metres, humidity in [0, 1]); ``unit`` is ``"C"``
    (the default), ``"K"`` or ``"F"``, read by the library's parser as the CLI's ``--unit``.
    Returns ``(temperatures, info)`` with the parameters used.

    To correct stripes, correct the counts first (``photonlab.nuc.mire(counts,
    calibration=cal)``): the non-uniformity model is about counts, not temperatures.

    >>> import photonlab
    >>> img = photonlab.io.read("assets/infrared/flir_t420.fff")
    >>> cal = img.metadata["camera"]["calibration"]
    >>> t, info = photonlab.ir.temperature(img, cal, emissivity=0.95)
    >>> t.dtype, t.shape, info.unit
    (dtype('float32'), (240, 320), 'C')
    """
    opts = _options(emissivity=emissivity, object_distance=object_distance,
                    reflected_temperature=reflected_temperature,
                    atmospheric_temperature=atmospheric_temperature,
                    relative_humidity=relative_humidity,
                    ir_window_temperature=ir_window_temperature,
                    ir_window_transmission=ir_window_transmission, unit=unit)
    t, info = _native.temperature_py(counts, _calibration_dict(calibration), opts)
    return t, Report._from_json("Temperatures", info)


def temperature_frames(sequence: Any, *, frames: Any = None,
                       emissivity: Optional[float] = None,
                       object_distance: Optional[float] = None,
                       reflected_temperature: Optional[float] = None,
                       atmospheric_temperature: Optional[float] = None,
                       relative_humidity: Optional[float] = None,
                       ir_window_temperature: Optional[float] = None,
                       ir_window_transmission: Optional[float] = None,
                       unit: str = _UNIT) -> Tuple[np.ndarray, List[Report]]:
    """Object temperatures of the frames of a FLIR ``.seq`` or ``.csq`` (a path or a
    :class:`photonlab.io.Sequence`), each frame with its own calibration, as ``ir temperature``
    converts a sequence: float32 (n, H, W), NaN where the model is undefined.

    ``frames`` selects frames as the CLI's ``--frames`` (``"10:20:2"``, a frame index, a
    ``slice`` or ``range``; see :func:`photonlab.io.frames`); the keyword arguments are those
    of :func:`temperature`. Returns ``(temperatures, infos)``, one ``info`` per frame with its
    ``index``, ``unit``, ``parameters`` and ``undefined_pixels``. Frames are decoded and
    converted in parallel with the GIL released; a cut or corrupt frame in the range raises
    :class:`photonlab.Error` naming it.

    >>> import numpy as np, os, tempfile, photonlab
    >>> from photonlab import _native
    >>> img = photonlab.io.read("assets/infrared/flir_t420.fff")
    >>> cal = img.metadata["camera"]["calibration"]
    >>> path = os.path.join(tempfile.mkdtemp(), "two.csq")
    >>> _native._write_test_sequence(path, [img, img], [cal, cal], "jpegls")
    >>> t, infos = photonlab.ir.temperature_frames(path, frames="1:", emissivity=0.95)
    >>> t.dtype, t.shape, [i.index for i in infos]
    (dtype('float32'), (1, 240, 320), [1])
    >>> bool(np.array_equal(t[0], photonlab.ir.temperature(img, cal, emissivity=0.95)[0]))
    True
    """
    opts = _options(emissivity=emissivity, object_distance=object_distance,
                    reflected_temperature=reflected_temperature,
                    atmospheric_temperature=atmospheric_temperature,
                    relative_humidity=relative_humidity,
                    ir_window_temperature=ir_window_temperature,
                    ir_window_transmission=ir_window_transmission, unit=unit)
    native = getattr(sequence, "_native", None)
    if not isinstance(native, _native.Sequence):
        native = _native.Sequence(_path("sequence", sequence))
    t, infos = native.temperature(frames, opts)
    return t, [Report("Temperatures", i) for i in json.loads(infos)]


def temperature_file(input: Any, out: Any, *, frames: Any = None,
                     emissivity: Optional[float] = None,
                     object_distance: Optional[float] = None,
                     reflected_temperature: Optional[float] = None,
                     atmospheric_temperature: Optional[float] = None,
                     relative_humidity: Optional[float] = None,
                     ir_window_temperature: Optional[float] = None,
                     ir_window_transmission: Optional[float] = None,
                     unit: str = _UNIT) -> Report:
    """``photonlab ir temperature --input INPUT --out OUT [--frames ...]``: a FLIR frame
    (``.fff``, radiometric ``.jpg``) or the frames of a ``.seq``/``.csq`` (``frames`` as the
    CLI's ``--frames``) converted to float32 temperatures in ``out`` (a multi-page TIFF for a
    sequence, one page per frame in order, each with its own calibration), by the CLI's output
    rules (written atomically; never onto the input). Returns the CLI's ``--json`` report
    (``frames``, ``per_frame``, ...).

    >>> import os, tempfile, photonlab
    >>> img = photonlab.io.read("assets/infrared/flir_t420.fff")
    >>> cal = img.metadata["camera"]["calibration"]
    >>> d = tempfile.mkdtemp()
    >>> path = os.path.join(d, "three.csq")
    >>> photonlab._native._write_test_sequence(path, [img] * 3, [cal] * 3, "jpegls")
    >>> r = photonlab.ir.temperature_file(path, os.path.join(d, "t.tiff"), frames="1:")
    >>> r.frames, photonlab.io.read(os.path.join(d, "t.tiff"), page=1).dtype
    (2, dtype('float32'))
    """
    opts = _options(emissivity=emissivity, object_distance=object_distance,
                    reflected_temperature=reflected_temperature,
                    atmospheric_temperature=atmospheric_temperature,
                    relative_humidity=relative_humidity,
                    ir_window_temperature=ir_window_temperature,
                    ir_window_transmission=ir_window_transmission, unit=unit)
    return Report._from_json("FileTemperatures", _native.temperature_file_py(
        _path("input", input), _path("out", out), frames, opts))

"""Thermography: FLIR raw counts to object temperatures (the FLIR radiometric model of
``photonlab_core::radiometry``: Planck constants R1, R2, B, F, O, emissivity, reflected and
atmospheric temperatures, humidity, distance, IR window)."""

from __future__ import annotations

import json
from typing import Any, Dict, Mapping, Optional, Tuple

import numpy as np

from . import _native
from ._report import Report

__all__ = ["temperature"]


def _options(*, unit: str = "C", emissivity: Optional[float] = None,
             object_distance: Optional[float] = None,
             reflected_temperature: Optional[float] = None,
             atmospheric_temperature: Optional[float] = None,
             relative_humidity: Optional[float] = None,
             ir_window_temperature: Optional[float] = None,
             ir_window_transmission: Optional[float] = None) -> Dict[str, Any]:
    """The library's ``TemperatureOptions`` (the overrides and the unit), as a dict: handed
    to the native layer as Python floats, never through a JSON string, so that every value
    reaches the model exactly."""
    return {
        "emissivity": emissivity,
        "object_distance": object_distance,
        "reflected_temperature": reflected_temperature,
        "atmospheric_temperature": atmospheric_temperature,
        "relative_humidity": relative_humidity,
        "ir_window_temperature": ir_window_temperature,
        "ir_window_transmission": ir_window_transmission,
        "unit": unit,
    }


#: The keyword arguments of the temperature overrides (shared by ``ir.temperature``, the
#: ``calibration=`` path of :mod:`photonlab.nuc` and :mod:`photonlab.batch`).
OVERRIDES = ("emissivity", "object_distance", "reflected_temperature",
             "atmospheric_temperature", "relative_humidity", "ir_window_temperature",
             "ir_window_transmission")


def _calibration_json(calibration: Any) -> Any:
    """A calibration mapping (or a list of them, one per frame) as plain dicts."""
    if isinstance(calibration, Mapping):
        return dict(calibration)
    if isinstance(calibration, (list, tuple)):
        return [dict(c) for c in calibration]
    raise _native.Error(
        f"invalid calibration: expected a mapping such as "
        f"photonlab.io.read('x.fff').metadata['camera']['calibration'], got "
        f"{type(calibration).__name__}")


def temperature(counts: np.ndarray, calibration: Mapping[str, Any], *,
                emissivity: Optional[float] = None, object_distance: Optional[float] = None,
                reflected_temperature: Optional[float] = None,
                atmospheric_temperature: Optional[float] = None,
                relative_humidity: Optional[float] = None,
                ir_window_temperature: Optional[float] = None,
                ir_window_transmission: Optional[float] = None,
                unit: str = "C") -> Tuple[np.ndarray, Report]:
    """Object temperatures (float32, NaN where the model is undefined) from FLIR counts.

    ``calibration`` is the file's calibration, e.g.
    ``photonlab.io.read("x.fff").metadata["camera"]["calibration"]``; the keyword arguments
    override its object parameters (°C, metres, humidity in [0, 1]); ``unit`` is ``"C"``,
    ``"K"`` or ``"F"``. Returns ``(temperatures, info)`` with the parameters used.

    To correct stripes, correct the counts first (``photonlab.nuc.mire(counts,
    calibration=cal)``): the non-uniformity model is about counts, not temperatures.
    """
    opts = _options(emissivity=emissivity, object_distance=object_distance,
                    reflected_temperature=reflected_temperature,
                    atmospheric_temperature=atmospheric_temperature,
                    relative_humidity=relative_humidity,
                    ir_window_temperature=ir_window_temperature,
                    ir_window_transmission=ir_window_transmission, unit=unit)
    t, info = _native.temperature_py(counts, dict(calibration), opts)
    return t, Report._from_json("Temperatures", info)

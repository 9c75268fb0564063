"""Folders of files through one correction: the Python face of ``photonlab nuc
mire|admire|tvline|colstats``, ``photonlab denoise dct`` and ``photonlab ir temperature`` with a
folder ``--input``.

``input`` is a directory (its image files, sorted by name; hidden files and sub-directories
left out), a file-name pattern with ``*`` / ``?`` (``"flight/*.jpg"``), or a list of paths
(kept in its order); ``out`` is a new folder (created when its parent exists), an empty one or
a previous photonlab output (it holds ``.photonlab-output``), never a user's folder. Each
output is named after its input (``out/<stem>.<ext>``) in the input's own file type and bit depth
(TIFF for inputs photonlab does not write, such as ``.fff`` and ``.jpg``) unless ``format``
(``"png"``, ``"tiff"``, ``"pgm"``, ``"ppm"``, ``"raw"``) says otherwise, written atomically
(a failure never leaves half a file). photonlab never overwrites an input or a device: an
``out`` it refuses, an output that would be an input (by path, link or hard link), or two
inputs with the same output raise :class:`photonlab.Error` naming ``out`` before any work,
and nothing is created.

Files run ``jobs`` at a time (``None``: one per core) with the GIL released; every file's
result is the one of correcting it alone, whatever ``jobs`` is. A file that fails is
reported (``status == "failed"``, with the error) and the others go on: a batch never raises
for one bad file. ``skip_existing=True`` leaves files whose output exists alone (to resume).
Bad arguments raise :class:`photonlab.Error` (a ``ValueError``) before any file is read; a
missing input directory raises ``FileNotFoundError``.

``temperature=True`` (mire, admire, tvline, colstats) reads FLIR frames (``.fff``,
radiometric ``.jpg``) with their calibration, corrects the raw counts and writes float32
temperatures (TIFF or raw), with ``unit`` and the overrides of
:func:`photonlab.ir.temperature` (``emissivity``, ``object_distance``,
``reflected_temperature``, ``atmospheric_temperature``, ``relative_humidity``,
``ir_window_temperature``, ``ir_window_transmission``).

Every function returns a :class:`BatchResult`: one :class:`FileRecord` per file in input
order, with the report the CLI prints for that file with ``--json``, and the counts.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from typing import Any, Dict, Iterator, List, Optional, Sequence, Union

from . import _native
from ._args import maybe as _maybe, path as _path, real as _real, text as _text, whole as _whole
from ._report import Report
from .ir import _UNIT, _options
from .nuc import Scale, _ADMIRE, _AXIS, _DCT, _MIRE, _OVERRIDES, _admire_kwargs, _scale

__all__ = ["FileRecord", "BatchResult", "mire", "admire", "tvline", "colstats", "denoise_dct",
           "temperature"]

PathLike = Union[str, "os.PathLike[str]"]
Inputs = Union[PathLike, Sequence[PathLike]]


@dataclass(frozen=True)
class FileRecord:
    """What became of one file: ``status`` is ``"done"``, ``"skipped"`` (its output existed
    and ``skip_existing`` was set) or ``"failed"``; ``result`` is the correction's report
    (the fields of the CLI's ``--json`` line) when done, ``error`` the message when failed."""

    input: str
    output: str
    status: str
    result: Optional[Report] = None
    error: Optional[str] = None

    def __repr__(self) -> str:
        tail = f", error={self.error!r}" if self.error is not None else ""
        return (f"FileRecord(input={self.input!r}, output={self.output!r}, "
                f"status={self.status!r}{tail})")


@dataclass(frozen=True)
class BatchResult:
    """The records of a batch, one per file in input order, and the counts."""

    records: List[FileRecord] = field(default_factory=list)

    @property
    def done(self) -> int:
        """Files processed."""
        return sum(r.status == "done" for r in self.records)

    @property
    def skipped(self) -> int:
        """Files left alone because their output existed."""
        return sum(r.status == "skipped" for r in self.records)

    @property
    def failed(self) -> int:
        """Files that failed (the batch went on)."""
        return sum(r.status == "failed" for r in self.records)

    @property
    def failures(self) -> List[FileRecord]:
        """The failed records."""
        return [r for r in self.records if r.status == "failed"]

    def __iter__(self) -> Iterator[FileRecord]:
        return iter(self.records)

    def __len__(self) -> int:
        return len(self.records)

    def __getitem__(self, i: int) -> FileRecord:
        return self.records[i]

    def __repr__(self) -> str:
        return (f"BatchResult({len(self.records)} files: {self.done} done, {self.failed} failed, "
                f"{self.skipped} skipped)")


def _kind(method: str) -> str:
    return {"mire": "MireInfo", "admire": "AdmireInfo", "tvline": "BaselineInfo",
            "colstats": "BaselineInfo", "dct": "DctInfo", "temperature": "FileTemperatures"}[method]


def _run(method: str, input: Inputs, out: PathLike, *, jobs: Optional[int],
         skip_existing: bool, format: Optional[str], float: bool,
         temperature: Optional[Dict[str, Any]],
         params: Dict[str, Any]) -> BatchResult:
    if isinstance(input, (str, bytes)) or hasattr(input, "__fspath__"):
        one, many = _path("input", input), None
    elif hasattr(input, "__iter__"):
        one, many = None, [_path("input", p) for p in input]
    else:
        raise TypeError(f"invalid input: {input!r}: use a directory, a glob, a path or a sequence "
                        f"of paths (got {type(input).__name__})")
    records = _native.batch_py(method, one, many, _path("out", out),
                               _maybe("jobs", jobs), bool(skip_existing),
                               _text("format", format, optional=True), bool(float), temperature,
                               params)
    kind = _kind(method)
    return BatchResult([
        FileRecord(os.fspath(i), os.fspath(o), status,
                   Report._from_json(kind, res) if res is not None else None, err)
        for i, o, status, res, err in records
    ])


def _thermal(temperature: bool, unit: str, overrides: Dict[str, Any]) -> Optional[Dict[str, Any]]:
    unknown = set(overrides) - set(_OVERRIDES)
    if unknown:
        raise TypeError(f"unexpected keyword argument(s): {', '.join(sorted(unknown))}")
    if not temperature:
        given = [k for k, v in overrides.items() if v is not None]
        if given or unit != _UNIT:
            first = given[0] if given else "unit"
            raise _native.Error(f"invalid {first}: it applies to temperatures; add temperature=True")
        return None
    return _options(unit=unit, **overrides)


def mire(input: Inputs, out: PathLike, *, axis: str = _MIRE["axis"], s: Scale = _MIRE["s"],
         s_max: float = _MIRE["s_max"], s_step: float = _MIRE["s_step"],
         margin: float = _MIRE["margin"], coherence: float = _MIRE["coherence"],
         jobs: Optional[int] = None, skip_existing: bool = False,
         format: Optional[str] = None, float: bool = False, temperature: bool = False, unit: str = _UNIT,
         **overrides: Optional[float]) -> BatchResult:
    """:func:`photonlab.nuc.mire` on every file (``photonlab nuc mire --input DIR --out DIR``);
    the keyword arguments of the correction are those of :func:`photonlab.nuc.mire`, the
    others are described in :mod:`photonlab.batch`. ``float=True`` writes float32 samples
    (the CLI's ``--float``).

    >>> import numpy as np, os, tempfile, photonlab
    >>> d = tempfile.mkdtemp()
    >>> f = (np.arange(32 * 32, dtype=np.uint16).reshape(32, 32) % 251) * 7
    >>> photonlab.io.write(os.path.join(d, "a.tiff"), f)
    >>> r = photonlab.batch.mire(d, os.path.join(d, "out"), jobs=1)
    >>> r.done, r.failed, [os.path.basename(x.output) for x in r]
    (1, 0, ['a.tiff'])
    """
    # Every parameter checked here, naming its keyword: the extension reads the dict as one
    # JSON value, whose type errors would name no keyword.
    params = {"axis": _text("axis", axis), "s": _scale(s), "s_max": _real("s_max", s_max),
              "s_step": _real("s_step", s_step), "margin": _real("margin", margin),
              "coherence": _real("coherence", coherence)}
    return _run("mire", input, out, jobs=jobs, skip_existing=skip_existing, format=format,
                float=float, temperature=_thermal(temperature, unit, overrides), params=params)


def admire(input: Inputs, out: PathLike, *, axis: str = _ADMIRE["axis"],
           s: Scale = _ADMIRE["s"], s_max: float = _ADMIRE["s_max"],
           s_step: float = _ADMIRE["s_step"], sigma: Optional[float] = _ADMIRE["sigma"],
           gamma: float = _ADMIRE["gamma"], rule: str = _ADMIRE["rule"],
           patch: Optional[int] = None, patch_along: Optional[Union[str, int]] = None,
           anchor: Optional[str] = None, stride: int = _ADMIRE["stride"],
           denoise: bool = _ADMIRE["denoise"], cap_factor: Union[None, float, str] = None,
           margin: Optional[float] = None, scan_margin: Optional[float] = None,
           scan_coherence: Optional[float] = None, jobs: Optional[int] = None,
           skip_existing: bool = False, format: Optional[str] = None, float: bool = False, temperature: bool = False,
           unit: str = _UNIT, **overrides: Optional[float]) -> BatchResult:
    """:func:`photonlab.nuc.admire` on every file (``photonlab nuc admire --input DIR --out
    DIR``); the noise σ is estimated per file unless given. See :mod:`photonlab.batch`.

    >>> import numpy as np, os, tempfile, photonlab
    >>> d = tempfile.mkdtemp()
    >>> photonlab.io.write(os.path.join(d, "a.tiff"), (np.arange(32 * 32, dtype=np.uint16).reshape(32, 32) % 251) * 7)
    >>> photonlab.batch.admire(d, os.path.join(d, "out"), s=1.0).done
    1
    """
    params = _admire_kwargs(axis, s, s_max, s_step, sigma, gamma, rule, patch, patch_along,
                            anchor, stride, denoise, cap_factor, margin, scan_margin,
                            scan_coherence)
    return _run("admire", input, out, jobs=jobs, skip_existing=skip_existing, format=format,
                float=float, temperature=_thermal(temperature, unit, overrides), params=params)


def tvline(input: Inputs, out: PathLike, *, axis: str = _AXIS, jobs: Optional[int] = None,
           skip_existing: bool = False, format: Optional[str] = None, float: bool = False,
           temperature: bool = False, unit: str = _UNIT,
           **overrides: Optional[float]) -> BatchResult:
    """:func:`photonlab.nuc.tvline` on every file (``photonlab nuc tvline --input DIR --out
    DIR``). See :mod:`photonlab.batch`.

    >>> import numpy as np, os, tempfile, photonlab
    >>> d = tempfile.mkdtemp()
    >>> photonlab.io.write(os.path.join(d, "a.png"), (np.arange(32 * 32).reshape(32, 32) % 200).astype(np.uint8))
    >>> photonlab.batch.tvline(d, os.path.join(d, "out")).done
    1
    """
    return _run("tvline", input, out, jobs=jobs, skip_existing=skip_existing, format=format,
                float=float, temperature=_thermal(temperature, unit, overrides),
                params={"axis": _text("axis", axis)})


def colstats(input: Inputs, out: PathLike, *, axis: str = _AXIS, jobs: Optional[int] = None,
             skip_existing: bool = False, format: Optional[str] = None, float: bool = False,
             temperature: bool = False, unit: str = _UNIT,
             **overrides: Optional[float]) -> BatchResult:
    """:func:`photonlab.nuc.colstats` on every file (``photonlab nuc colstats --input DIR --out
    DIR``). See :mod:`photonlab.batch`.

    >>> import numpy as np, os, tempfile, photonlab
    >>> d = tempfile.mkdtemp()
    >>> photonlab.io.write(os.path.join(d, "a.png"), (np.arange(32 * 32).reshape(32, 32) % 200).astype(np.uint8))
    >>> photonlab.batch.colstats(d, os.path.join(d, "out")).done
    1
    """
    return _run("colstats", input, out, jobs=jobs, skip_existing=skip_existing, format=format,
                float=float, temperature=_thermal(temperature, unit, overrides),
                params={"axis": _text("axis", axis)})


def denoise_dct(input: Inputs, out: PathLike, *, sigma: Optional[float] = _DCT["sigma"],
                patch: int = _DCT["patch"], anisotropic: Optional[float] = _DCT["anisotropic"],
                axis: str = _DCT["axis"],
                jobs: Optional[int] = None, skip_existing: bool = False,
                format: Optional[str] = None, float: bool = False) -> BatchResult:
    """:func:`photonlab.denoise_dct` on every file (``photonlab denoise dct --input DIR --out
    DIR``); σ is estimated per file unless given. See :mod:`photonlab.batch`.

    >>> import numpy as np, os, tempfile, photonlab
    >>> d = tempfile.mkdtemp()
    >>> photonlab.io.write(os.path.join(d, "a.png"), (np.arange(32 * 32).reshape(32, 32) % 200).astype(np.uint8))
    >>> photonlab.batch.denoise_dct(d, os.path.join(d, "out"), sigma=5.0).done
    1
    """
    params = {"axis": _text("axis", axis), "sigma": _real("sigma", sigma, optional=True),
              "patch": _whole("patch", patch),
              "anisotropic": _real("anisotropic", anisotropic, optional=True)}
    return _run("dct", input, out, jobs=jobs, skip_existing=skip_existing, format=format,
                float=float, temperature=None, params=params)


def temperature(input: Inputs, out: PathLike, *, unit: str = _UNIT, jobs: Optional[int] = None,
                skip_existing: bool = False, format: Optional[str] = None,
                **overrides: Optional[float]) -> BatchResult:
    """FLIR files to float32 temperatures (``photonlab ir temperature --input DIR --out DIR``):
    ``.fff`` and radiometric ``.jpg`` frames, and ``.seq`` sequences frame by frame (each with
    its own calibration) into multi-page TIFFs; ``unit`` and the overrides are those of
    :func:`photonlab.ir.temperature`. ``format`` is ``"tiff"`` (the default) or ``"raw"``.
    Each record's ``result`` has ``width, height, frames, per_frame`` (unit, parameters
    used, min, max, undefined pixels of each frame).

    >>> import os, tempfile, photonlab
    >>> out = tempfile.mkdtemp()
    >>> r = photonlab.batch.temperature(["assets/infrared/flir_t420.fff"], out, unit="K")
    >>> r.done, [os.path.basename(x.output) for x in r]
    (1, ['flir_t420.tiff'])
    """
    return _run("temperature", input, out, jobs=jobs, skip_existing=skip_existing,
                format=format, float=False, temperature=_thermal(True, unit, overrides),
                params={})

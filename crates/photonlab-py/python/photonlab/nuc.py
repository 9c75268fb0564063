"""Infrared non-uniformity correction (NUC), after Y. Tendero's thesis, Part II.

Uncooled infrared sensors read each column (or row) through its own unknown, nonlinear,
drifting transfer function, o(i,j) = φ_j(u(i,j) + η(i,j)) (Part II, I.1), which shows as
stripes. Every function takes a 2-D (H x W) or H x W x C numpy array of dtype uint8, uint16,
float32 or float64, C- or F-ordered or strided, and returns a new array of the same dtype and
shape (integer results rounded and clamped exactly as ``photonlab nuc`` writes them; 16-bit
counts are never rescaled). ``threads=`` sets the number of threads (results do not depend on
it); the GIL is released during the computation.
"""

from __future__ import annotations

import json
from typing import Any, Dict, Iterable, List, Mapping, Optional, Tuple, Union

import numpy as np

from . import _native
from ._args import maybe as _maybe, real as _real, spelled as _spelled, text as _text
from ._args import whole as _whole
from ._report import Report
from .ir import _UNIT, _calibration_json, _options

Calibration = Mapping[str, Any]

# The library's defaults (its ``Default`` impls, the CLI flags' defaults), by function.
_D = _native.defaults_py()
_MIRE, _ADMIRE, _VIDEO = _D["mire"], _D["admire"], _D["video"]
_DCT, _NU, _AXIS = _D["dct"], _D["simulate_nu"], _D["axis"]

_THERMAL_DOC = """
    With ``calibration`` (the FLIR calibration mapping of
    ``photonlab.io.read("x.fff").metadata["camera"]["calibration"]``, as
    :func:`photonlab.ir.temperature` takes), ``frame`` holds the file's raw counts: they are
    corrected, then converted to object temperatures with the calibration, ``unit`` (``"C"``,
    ``"K"``, ``"F"``) and the overrides ``emissivity``, ``object_distance``,
    ``reflected_temperature``, ``atmospheric_temperature``, ``relative_humidity``,
    ``ir_window_temperature``, ``ir_window_transmission`` (°C, metres, humidity in [0, 1]).
    The result is then float32 temperatures (the CLI's ``--temperature``) and the report gains
    ``temperature`` (``unit``, ``parameters`` used, ``min``, ``max``, ``undefined_pixels``).
    The correction works on counts, never on temperatures: the non-uniformity model
    o = φ_j(u) (Part II, I.1) is a property of the readout, and Planck's law is nonlinear, so
    a column offset in counts is not one offset in °C (``photonlab_app::thermal``).
"""


def _thermal(calibration: Optional[Any], unit: str, overrides: Dict[str, Any]):
    """``(calibration_json, options_json)`` or ``(None, None)``; overrides without a
    calibration are refused."""
    unknown = set(overrides) - set(_OVERRIDES)
    if unknown:
        raise TypeError(f"unexpected keyword argument(s): {', '.join(sorted(unknown))}")
    if calibration is None:
        given = [k for k, v in overrides.items() if v is not None]
        if given or unit != _UNIT:
            first = given[0] if given else "unit"
            raise _native.Error(
                f"invalid {first}: it applies to temperatures; give calibration= as well")
        return None, None
    return _calibration_json(calibration), _options(unit=unit, **overrides)


_OVERRIDES = ("emissivity", "object_distance", "reflected_temperature",
              "atmospheric_temperature", "relative_humidity", "ir_window_temperature",
              "ir_window_transmission")

__all__ = [
    "mire",
    "admire",
    "estimate_noise",
    "stripe_index",
    "line_coherence",
    "tvline",
    "colstats",
    "tv_line",
    "simulate_nu",
    "denoise_dct",
    "VideoCorrector",
    "correct_video",
]

Scale = Union[str, float]


def _patch_along(patch_along: Optional[Union[str, int]]) -> Optional[str]:
    # A string as given, a whole number of pixels as its digits: the text the library's
    # parser reads, as from the CLI's --patch-along.
    if patch_along is None or isinstance(patch_along, str):
        return _text("patch_along", patch_along, optional=True)
    try:
        return str(_whole("patch_along", patch_along))
    except TypeError:
        raise TypeError(f"invalid patch_along: {patch_along!r}: use a string or a whole number "
                        f"of pixels (got {type(patch_along).__name__})") from None


def _scale(s: Scale) -> str:
    # The text of ``s`` for the library's parser (``"auto"``, a scale; a number as its repr).
    return _spelled("s", s)


def _admire_kwargs(axis: Any, s: Any, s_max: Any, s_step: Any, sigma: Any, gamma: Any,
                   rule: Any, patch: Any, patch_along: Any, anchor: Any, stride: Any,
                   denoise: Any, cap_factor: Any, margin: Any, scan_margin: Any,
                   scan_coherence: Any) -> Dict[str, Any]:
    # ADMIRE's keywords, types checked (naming each), for the extension, which maps them onto
    # the library's rule and overrides (shared by photonlab.nuc.admire and photonlab.batch).
    return {"axis": _text("axis", axis), "s": _scale(s), "s_max": _real("s_max", s_max),
            "s_step": _real("s_step", s_step), "rule": _text("rule", rule),
            "patch": _maybe("patch", patch), "patch_along": _patch_along(patch_along),
            "anchor": _text("anchor", anchor, optional=True), "stride": _whole("stride", stride),
            "cap_factor": _spelled("cap_factor", cap_factor, optional=True),
            "margin": _real("margin", margin, optional=True),
            "scan_margin": _real("scan_margin", scan_margin, optional=True),
            "scan_coherence": _real("scan_coherence", scan_coherence, optional=True),
            "denoise": bool(denoise), "sigma": _real("sigma", sigma, optional=True),
            "gamma": _real("gamma", gamma)}


def mire(frame: np.ndarray, axis: str = _MIRE["axis"], s: Scale = _MIRE["s"], *,
         s_max: float = _MIRE["s_max"], s_step: float = _MIRE["s_step"],
         margin: float = _MIRE["margin"], coherence: float = _MIRE["coherence"],
         threads: Optional[int] = None, calibration: Optional[Calibration] = None,
         unit: str = _UNIT, **overrides: Optional[float]) -> Tuple[np.ndarray, Report]:
    """MIRE, the midway infrared equalisation (thesis Part II §4.3; ``photonlab nuc mire``).

    Every column's (``axis="rows"``: row's) histogram is specified onto the Gaussian-weighted
    midway of its neighbours' histograms; the scale s (in lines) is the one of least TV-line
    among 0, s_step, …, s_max (``s="auto"``) unless given (a number, or its text as the CLI's
    ``--s`` takes it). ``s = 0`` is the identity. The scan
    leaves the identity only for a relative TV-line decrease of at least ``margin`` (0 is the
    thesis' literal argmin) and a :func:`line_coherence` of at least ``coherence`` (stripes
    repeat along the lines, vertical objects do not; 0 turns the test off).

    Returns ``(corrected, info)``: the corrected frame in the input's dtype and a report with
    ``s_star, tv_before, tv_after, tv_by_s, line_coherence, axis, width, height``.

    >>> import numpy as np, photonlab
    >>> f = (np.arange(64 * 64, dtype=np.uint16).reshape(64, 64) % 251) * 7
    >>> out, info = photonlab.nuc.mire(f)
    >>> out.dtype, out.shape
    (dtype('uint16'), (64, 64))
    """
    cal, opts = _thermal(calibration, unit, overrides)
    out, info = _native.mire_py(frame, _text("axis", axis), _scale(s), _real("s_max", s_max),
                                _real("s_step", s_step), _real("margin", margin),
                                _real("coherence", coherence), _maybe("threads", threads),
                                cal, opts)
    return out, Report._from_json("MireInfo", info)


def admire(frame: np.ndarray, axis: str = _ADMIRE["axis"], s: Scale = _ADMIRE["s"], *,
           s_max: float = _ADMIRE["s_max"], s_step: float = _ADMIRE["s_step"],
           sigma: Optional[float] = _ADMIRE["sigma"], gamma: float = _ADMIRE["gamma"],
           rule: str = _ADMIRE["rule"], patch: Optional[int] = None,
           patch_along: Optional[Union[str, int]] = None, anchor: Optional[str] = None,
           stride: int = _ADMIRE["stride"], denoise: bool = _ADMIRE["denoise"],
           cap_factor: Union[None, float, str] = None,
           margin: Optional[float] = None, scan_margin: Optional[float] = None,
           scan_coherence: Optional[float] = None,
           threads: Optional[int] = None, calibration: Optional[Calibration] = None,
           unit: str = _UNIT, **overrides: Optional[float]) -> Tuple[np.ndarray, Report]:
    """ADMIRE (thesis Part II §5; ``photonlab nuc admire``): MIRE with one scale per patch
    (§5.1), then the anisotropic sliding-DCT denoiser (§5.2; stripe threshold γ·3σ, σ
    estimated when ``sigma`` is None). ``rule`` is the adaptive rule: ``"column-strip"`` (the
    default, a variant of the thesis: strips 32 lines wide and as long as the lines),
    ``"thesis"`` (§5.1 as written, 8x8 patches) or ``"patch"`` (8x8 patches, scales up to s*,
    the identity unless a patch gains 5%); ``patch``, ``patch_along`` (``"full"``,
    ``"square"`` or pixels), ``anchor`` (``"global"`` or ``"identity"``), ``cap_factor`` (a
    factor or ``"inf"``), ``margin``, ``scan_margin`` and ``scan_coherence`` (the global
    scan's :func:`mire` ``coherence``) override the rule's values when given, like the CLI
    flags; the library parses every choice, as it does the CLI's.
    Returns ``(corrected, info)`` with ``s_star, tv_before, tv_after, tv_by_s,
    line_coherence, sigma, sigma_estimated, s_histogram``.

    >>> import numpy as np, photonlab
    >>> f = (np.arange(64 * 64, dtype=np.uint16).reshape(64, 64) % 251) * 7
    >>> out, info = photonlab.nuc.admire(f, s=1.0)
    >>> out.dtype, out.shape, info.s_star
    (dtype('uint16'), (64, 64), 1.0)
    """
    kwargs = _admire_kwargs(axis, s, s_max, s_step, sigma, gamma, rule, patch, patch_along,
                            anchor, stride, denoise, cap_factor, margin, scan_margin,
                            scan_coherence)
    cal, opts = _thermal(calibration, unit, overrides)
    out, info = _native.admire_py(frame, kwargs, _maybe("threads", threads), cal, opts)
    return out, Report._from_json("AdmireInfo", info)


def estimate_noise(frame: np.ndarray, *, threads: Optional[int] = None) -> Report:
    """The noise standard deviation of a frame (``photonlab nuc sigma``): weak-texture patches,
    σ² from the smallest eigenvalues of their covariance, column and row stripes projected out,
    so neither texture nor stripes read as noise. Returns ``sigma, patches, selected,
    iterations``.

    >>> import numpy as np, photonlab
    >>> rng = np.random.default_rng(0)
    >>> f = (100 + 2 * rng.standard_normal((128, 128))).astype(np.float32)
    >>> r = photonlab.nuc.estimate_noise(f)
    >>> round(r.sigma, 1)
    1.9
    """
    return Report._from_json("NoiseEstimate",
                             _native.estimate_noise_py(frame, _maybe("threads", threads)))


def stripe_index(frame: np.ndarray, axis: str = _AXIS) -> float:
    """The no-reference spectral stripe index of a frame in dB (``photonlab nuc stripes``):
    ≈ 0 without stripes along ``axis``.

    >>> import numpy as np, photonlab
    >>> rng = np.random.default_rng(0)
    >>> scene = rng.standard_normal((64, 64)).astype(np.float32)
    >>> stripes = scene + np.tile(rng.normal(0, 5, 64), (64, 1)).astype(np.float32)
    >>> photonlab.nuc.stripe_index(stripes) > 5 > photonlab.nuc.stripe_index(scene)
    True
    """
    return float(_native.stripe_index_py(frame, _text("axis", axis)))


def line_coherence(frame: np.ndarray, axis: str = _AXIS) -> Optional[float]:
    """The line coherence of a frame (``photonlab nuc stripes``'s ``line_coherence``): the
    median, over pairs of bands along the lines, of the correlation of their line-to-line
    profiles; close to 1 for stripes, close to 0 for a scene without them (the test of
    :func:`mire`'s ``coherence``). None for a frame too small to measure it (fewer than 16
    lines or 32 samples along them).

    >>> import numpy as np, photonlab
    >>> rng = np.random.default_rng(1)
    >>> frame = rng.normal(100, 2, (64, 64)) + rng.normal(0, 8, 64)  # column offsets
    >>> photonlab.nuc.line_coherence(frame) > 0.8
    True
    >>> photonlab.nuc.line_coherence(rng.normal(100, 2, (64, 64))) < 0.5
    True
    """
    c = _native.line_coherence_py(frame, _text("axis", axis))
    return None if c is None else float(c)


def tvline(frame: np.ndarray, axis: str = _AXIS, *,
           threads: Optional[int] = None, calibration: Optional[Calibration] = None,
           unit: str = _UNIT, **overrides: Optional[float]) -> Tuple[np.ndarray, Report]:
    """Baseline: the TV-line correction (thesis Part II §6.1, MegaWave ``resthline``), one
    offset per column; ``photonlab nuc tvline``. Returns ``(corrected, info)``, info with the
    fields of the CLI's ``--json``: ``method, s_star`` (None: no scale), ``tv_before, tv_after,
    axis, width, height``.

    >>> import numpy as np, photonlab
    >>> f = (np.arange(32 * 32, dtype=np.uint16).reshape(32, 32) % 13) + 100 * (np.arange(32) % 2).astype(np.uint16)
    >>> out, info = photonlab.nuc.tvline(f)
    >>> out.dtype, photonlab.nuc.tv_line(out) < photonlab.nuc.tv_line(f)
    (dtype('uint16'), True)
    """
    cal, opts = _thermal(calibration, unit, overrides)
    out, info = _native.baseline_py(frame, "tvline", _text("axis", axis),
                                    _maybe("threads", threads), cal, opts)
    return out, Report._from_json("BaselineInfo", info)


def colstats(frame: np.ndarray, axis: str = _AXIS, *,
             threads: Optional[int] = None, calibration: Optional[Calibration] = None,
             unit: str = _UNIT, **overrides: Optional[float]) -> Tuple[np.ndarray, Report]:
    """Baseline: constant-statistics equalisation of every column's mean and standard
    deviation (thesis Part II §6); ``photonlab nuc colstats``. Returns ``(corrected, info)``
    with the fields of :func:`tvline`'s.

    >>> import numpy as np, photonlab
    >>> f = (np.arange(32 * 32, dtype=np.uint16).reshape(32, 32) % 13) + 100 * (np.arange(32) % 2).astype(np.uint16)
    >>> out, info = photonlab.nuc.colstats(f)
    >>> out.dtype, out.shape
    (dtype('uint16'), (32, 32))
    """
    cal, opts = _thermal(calibration, unit, overrides)
    out, info = _native.baseline_py(frame, "colstats", _text("axis", axis),
                                    _maybe("threads", threads), cal, opts)
    return out, Report._from_json("BaselineInfo", info)


def tv_line(frame: np.ndarray, axis: str = _AXIS) -> float:
    """The TV-line of a frame: Σ |u(i, j+1) − u(i, j)| across the lines (thesis Part II §4.3,
    the criterion MIRE's scale minimises).

    >>> import numpy as np, photonlab
    >>> photonlab.nuc.tv_line(np.array([[0, 1, 3], [0, 1, 3]], dtype=np.float32))
    6.0
    """
    return _native.tv_line_py(frame, _text("axis", axis))


def simulate_nu(clean: np.ndarray, *, strength: float = _NU["strength"],
                seed: int = _NU["seed"], noise: float = _NU["noise"],
                photons: Optional[float] = _NU["photons"],
                correlation: float = _NU["correlation"], axis: str = _NU["axis"],
                family: str = _NU["family"],
                threads: Optional[int] = None) -> Tuple[np.ndarray, np.ndarray, Report]:
    """Simulates random monotone per-column transfer functions φ_j plus noise (the model of
    Part II, I.1; ``photonlab nuc simulate``). ``family`` is the shape of the φ_j, as the
    CLI's ``--family``: ``"bowed"`` (gain, offset and a gamma-like bowing, the default),
    ``"offset"``, ``"gain-offset"``, ``"gamma"`` or ``"drift"``. Returns ``(corrupted, truth,
    info)``, the corrupted frame quantised to the input's dtype; ``info.clipped`` counts
    clipped samples.

    >>> import numpy as np, photonlab
    >>> clean = (np.arange(64 * 64).reshape(64, 64) % 200).astype(np.uint8)
    >>> bad, truth, info = photonlab.nuc.simulate_nu(clean, strength=1.0, seed=1)
    >>> bad.dtype, bad.shape, np.array_equal(bad, clean)
    (dtype('uint8'), (64, 64), False)
    """
    a, b, info = _native.simulate_nu_py(clean, _real("strength", strength), _whole("seed", seed),
                                        _real("noise", noise), photons,
                                        _real("correlation", correlation), _text("axis", axis),
                                        _text("family", family), _maybe("threads", threads))
    return a, b, Report._from_json("NuSimulation", info)


def denoise_dct(image: np.ndarray, sigma: Optional[float] = _DCT["sigma"], *,
                patch: int = _DCT["patch"], anisotropic: Optional[float] = _DCT["anisotropic"],
                axis: str = _DCT["axis"],
                threads: Optional[int] = None) -> Tuple[np.ndarray, Report]:
    """Sliding-DCT denoising (Yu & Sapiro; thesis Part II §5.2; ``photonlab denoise dct``).

    Hard thresholding at 3σ of the DCT coefficients of every ``patch`` x ``patch`` window (8
    or 16), aggregated; σ is estimated when None. ``anisotropic=γ`` thresholds the stripe
    coefficients along ``axis`` at γ·3σ. Returns ``(denoised, info)``.

    >>> import numpy as np, photonlab
    >>> rng = np.random.default_rng(0)
    >>> noisy = np.clip(128 + 10 * rng.standard_normal((64, 64)), 0, 255).astype(np.uint8)
    >>> out, info = photonlab.nuc.denoise_dct(noisy, 10.0)
    >>> out.dtype, bool(out.std() < noisy.std() / 2)
    (dtype('uint8'), True)
    """
    out, info = _native.denoise_dct_py(image, sigma, _whole("patch", patch), anisotropic,
                                       _text("axis", axis),
                                       _maybe("threads", threads))
    return out, Report._from_json("DctInfo", info)


def _policy(s: Scale) -> str:
    # The text of the scale policy ``s`` for the library's parser (a number as its repr).
    return _spelled("s", s)


class VideoCorrector:
    """Streaming, flicker-free NUC of an infrared sequence (``photonlab nuc video``).

    Each frame is corrected alone by MIRE (ADMIRE with ``denoise=True``), which removes the
    stripes without ghosts, then specified onto the Gaussian-weighted midway of the global
    histograms of frames t−W..t+W (t−W..t with ``causal=True``): the temporal midway of
    thesis Part II, which removes the flicker. The window never straddles a scene cut. At most
    2W+1 frames are held. ``s`` is the scale policy, as ``photonlab nuc video --s`` takes it:
    ``"auto"`` (scan every frame, the default), ``"fixed"`` (scan the first frame and reuse
    its s*, the fast path), ``"tracked"`` (scan every frame near the previous s* only;
    ``"tracked:R:N"``: R steps each side, a full scan every N frames) or a scale.

    ``push(frame)`` returns the list of frames whose window is complete (frame t leaves once
    t+W is in; at once when causal), ``finish()`` the rest. The outputs are bit-identical to
    ``photonlab nuc video`` on the same frames.

    ``map_every=N`` (``photonlab nuc video --map-every N``, 1 to 1000) runs MIRE on every
    N-th frame only (and on the first frame after a scene cut) and corrects the frames in
    between with that key frame's column maps, one look-up per pixel: an approximation of
    MIRE on every frame (docs/video.md gives its measured error); MIRE only, not
    with ``denoise=True``. ``key_frames`` counts the frames MIRE corrected.

    With ``calibration`` (a FLIR calibration mapping, see :func:`mire`), the frames pushed are
    raw counts and every frame returned is float32 temperatures: its corrected counts
    converted with ``unit`` and the overrides (``emissivity=`` …), like ``photonlab nuc video
    --temperature``. ``push(frame, calibration=c)`` gives one frame its own calibration (a
    ``.seq`` carries one per frame); the others use the corrector's.

    >>> import numpy as np, photonlab
    >>> f = (np.arange(32 * 32, dtype=np.uint16).reshape(32, 32) % 251) * 7
    >>> v = photonlab.nuc.VideoCorrector(window=1)
    >>> v.push(f)
    []
    >>> [g.shape for g in v.push(f)]
    [(32, 32)]
    >>> [g.dtype for g in v.finish()]
    [dtype('uint16')]
    """

    def __init__(self, window: int = _VIDEO["window"], causal: bool = _VIDEO["causal"],
                 s: Scale = _VIDEO["s"], *, axis: str = _VIDEO["axis"],
                 denoise: bool = _VIDEO["denoise"], s_max: float = _VIDEO["s_max"],
                 s_step: float = _VIDEO["s_step"], map_every: int = _VIDEO["map_every"],
                 calibration: Optional[Calibration] = None,
                 unit: str = _UNIT, **overrides: Optional[float]) -> None:
        policy = _policy(s)
        window = _whole("window", window)
        cal, opts = _thermal(calibration, unit, overrides)
        self._inner = _native.VideoCorrector(window, bool(causal), policy,
                                             _text("axis", axis),
                                             bool(denoise), _real("s_max", s_max),
                                             _real("s_step", s_step), cal, opts,
                                             _whole("map_every", map_every))
        self.window = window
        self.causal = bool(causal)
        self.scales: List[float] = []

    def push(self, frame: np.ndarray, *, threads: Optional[int] = None,
             calibration: Optional[Calibration] = None) -> List[np.ndarray]:
        """Corrects the next frame; returns the corrected frames now complete, in order
        (temperatures with a calibration; ``calibration`` is this frame's own)."""
        cal = None if calibration is None else _calibration_json(calibration)
        out = self._inner.push(frame, threads, cal)
        self.scales.extend(s for _, _, s in out)
        return [f for _, f, _ in out]

    def finish(self, *, threads: Optional[int] = None) -> List[np.ndarray]:
        """Flushes the frames still waiting for their future neighbours (end of the stream)."""
        out = self._inner.finish(threads)
        self.scales.extend(s for _, _, s in out)
        return [f for _, f, _ in out]

    @property
    def received(self) -> int:
        """Frames pushed so far."""
        return self._inner.received

    @property
    def key_frames(self) -> int:
        """Frames MIRE corrected so far: the key frames with ``map_every`` > 1 (the others
        used their key frame's maps), every frame pushed otherwise."""
        return self._inner.key_frames

    def __repr__(self) -> str:
        return (f"VideoCorrector(window={self.window}, causal={self.causal}, "
                f"received={self.received})")


def correct_video(stack: np.ndarray, window: int = _VIDEO["window"],
                  causal: bool = _VIDEO["causal"], s: Scale = _VIDEO["s"], *,
                  axis: str = _VIDEO["axis"], denoise: bool = _VIDEO["denoise"],
                  s_max: float = _VIDEO["s_max"], s_step: float = _VIDEO["s_step"],
                  map_every: int = _VIDEO["map_every"], info: bool = False,
                  threads: Optional[int] = None,
                  calibration: Union[None, Calibration, List[Calibration]] = None,
                  unit: str = _UNIT, **overrides: Optional[float]):
    """Video NUC of a whole stack (frames x H x W, or frames x H x W x C) in one call: the
    :class:`VideoCorrector` over every frame (same bits as ``photonlab nuc video``;
    ``map_every`` as there).

    Returns the corrected stack in the input's dtype, or ``(stack, report)`` with
    ``info=True`` (``frames, s_per_frame, key_frames, flicker_before, flicker_after``).

    With ``calibration`` (one FLIR calibration mapping, or a list with one per frame), the
    stack holds raw counts and the result is float32 temperatures of the corrected counts
    (``photonlab nuc video --temperature``); the report gains ``temperature`` (``unit``, the
    ``per_frame`` parameters used, ``undefined_pixels`` per frame). ``unit`` and the
    overrides are those of :func:`photonlab.ir.temperature`.

    >>> import numpy as np, photonlab
    >>> f = (np.arange(32 * 32, dtype=np.uint16).reshape(32, 32) % 251) * 7
    >>> out = photonlab.nuc.correct_video(np.stack([f] * 4), window=1)
    >>> out.shape, out.dtype
    ((4, 32, 32), dtype('uint16'))
    """
    policy = _policy(s)
    cal, opts = _thermal(calibration, unit, overrides)
    out, rep = _native.correct_video_py(stack, _whole("window", window), bool(causal), policy,
                                        _text("axis", axis),
                                        bool(denoise), _real("s_max", s_max),
                                        _real("s_step", s_step), 0, None,
                                        _maybe("threads", threads), cal, opts,
                                        _whole("map_every", map_every))
    return (out, Report._from_json("VideoInfo", rep)) if info else out


# The radiometric chain's paragraph, shared by the single-frame corrections' docstrings.
for _f in (mire, admire, tvline, colstats):
    _f.__doc__ = (_f.__doc__ or "").rstrip() + "\n" + _THERMAL_DOC
del _f

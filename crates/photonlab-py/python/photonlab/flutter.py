"""Flutter-shutter (coded exposure) cameras, after Y. Tendero's thesis, chapters III–VIII.

Units: positions in pixels, velocities in pixels per unit time, ``dt`` (the slot Δt) in that
time unit; the landscape is band-limited to [-π, π].
"""

from __future__ import annotations

from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from ._args import maybe as _maybe, real as _real, real_pair as _real_pair, reals as _reals
from ._args import text as _text, whole as _whole
from ._report import Report

# The library's defaults (its constructors' and ``Default`` impls', the CLI flags' defaults).
_D = _native.defaults_py()
_SIM, _DEBLUR, _EST, _MIP = _D["simulate"], _D["deblur"], _D["estimate"], _D["mip_camera_table"]
_DESIGN = _D["design"]
_RANGE: Tuple[float, float] = tuple(_EST["range"])  # type: ignore[assignment]

__all__ = [
    "Code",
    "Simulation",
    "codes",
    "snr",
    "best_snapshot",
    "burst",
    "still_scene",
    "mip_camera_table",
    "mip_camera",
    "snapshot_sweep",
    "evaluate",
    "still_mixture",
    "estimate_motion",
    "estimate_velocity_per_line",
    "simulate",
    "design",
    "reverse",
    "estimate_velocity",
    "deblur",
    "metrics",
]


class Code:
    """A flutter-shutter code: gains α₀…α_{L-1} of L slots of duration ``dt``.

    ``Code("agrawal")`` takes a built-in code (see :func:`codes`), a comma-separated list or
    a code file, like the CLI's ``--code``; ``Code([1, 0, 1, 1], dt=0.5)`` takes coefficients.

    >>> import photonlab
    >>> c = photonlab.flutter.Code("agrawal")
    >>> c.name, len(c.coeffs), c.dt
    ('agrawal', 52, 1.0)
    >>> photonlab.flutter.Code([1, 0, 1, 1], dt=0.5).coeffs
    array([1., 0., 1., 1.])
    """

    __slots__ = ("name", "_coeffs", "dt")

    def __init__(self, name_or_coeffs: Union[str, Sequence[float]], dt: float = 1.0) -> None:
        dt = _real("dt", dt)
        if isinstance(name_or_coeffs, str):
            name, coeffs = _native.resolve_code_py(name_or_coeffs, dt)
        else:
            coeffs = _reals("code", np.asarray(name_or_coeffs, dtype=object).ravel())
            _native.check_code_py(coeffs, dt)
            name = "custom"
        self.name: str = name
        self._coeffs: List[float] = list(coeffs)
        self.dt: float = dt

    @property
    def coeffs(self) -> np.ndarray:
        """The gains α_k (a new float64 array)."""
        return np.array(self._coeffs, dtype=np.float64)

    def __len__(self) -> int:
        return len(self._coeffs)

    def spectrum(self, velocity: float = 1.0, n: int = 1024) -> np.ndarray:
        """|α̂(vξ)| on ``n`` points of [-π, π] as an ``(n, 2)`` array of ``(ξ, |α̂(vξ)|)``.

        α̂(ξ) = Δt sinc(ξΔt/2π) e^{-iξΔt/2} Σ α_k e^{-ikξΔt} (thesis III.18); the code is
        invertible at ``velocity`` iff this never vanishes.
        """
        return np.array(_native.spectrum_py(self._coeffs, self.dt, _real("velocity", velocity),
                                            _whole("n", n)))

    def __repr__(self) -> str:
        return f"Code({self.name!r}, L={len(self)}, dt={self.dt})"


def _code(code: Union[Code, str, Sequence[float]], dt: float = 1.0) -> Code:
    return code if isinstance(code, Code) else Code(code, dt)


def codes() -> List[Dict[str, Any]]:
    """The built-in codes: ``[{"name", "description", "coeffs"}]`` (``photonlab code list``).

    >>> import photonlab
    >>> [c["name"] for c in photonlab.flutter.codes()][:3]
    ['snapshot', 'accumulation', 'agrawal']
    """
    return [
        {"name": n, "description": d, "coeffs": np.array(c)} for n, d, c in _native.codes_py()
    ]


def snr(code: Union[Code, str, Sequence[float]], velocity: float = 1.0, dt: float = 1.0,
        analog: bool = False) -> Report:
    """The SNR of the deconvolved image of a code at a velocity (``photonlab snr``).

    Noise N = ∫ ‖α‖² / |α̂(vξ)|² dξ with ‖α‖₂² for a numerical shutter (thesis Thm III.1.3)
    and ‖α‖₁ for an analog one (Thm IV.1.2); the gain over the best snapshot is
    √(N_snapshot / N). Fields: ``kind, invertible, min_abs_ft, l1_norm, l2_norm_sq,
    noise_integral, gain_vs_best_snapshot``. ``dt`` is used when ``code`` is a name/list.

    >>> import photonlab
    >>> r = photonlab.flutter.snr("agrawal", velocity=1.0)
    >>> r.invertible, round(r.gain_vs_best_snapshot, 3)
    (True, 0.564)
    """
    c = _code(code, dt)
    return Report._from_json("SnrReport", _native.snr_py(c._coeffs, c.dt,
                                                         _real("velocity", velocity),
                                                         bool(analog)))


def best_snapshot(velocity: float = 1.0) -> Report:
    """The best snapshot at a velocity (thesis Thm V.1.2): blur |v|Δt* ≈ 1.0903 px.

    Fields: ``velocity, best_blur, best_exposure, noise_integral, snr_constant,
    ideal_flutter_gain`` (Cor VI.1.7: no flutter shutter beats it by more than ≈ 1.17).

    >>> import photonlab
    >>> r = photonlab.flutter.best_snapshot()
    >>> round(r.best_blur, 4), round(r.snr_constant, 4)
    (1.0903, 0.1359)
    """
    return Report._from_json("BestSnapshot", _native.best_snapshot_py(_real("velocity", velocity)))


def burst(frames: int, velocity: float = 1.0, *,
          frame_exposure: Optional[float] = None) -> Report:
    """A burst of ``frames`` registered short exposures fused (thesis Thm II.7.1; ``photonlab
    snr --burst``): with perfect registration it gains √L over the best snapshot. Each frame is
    the best snapshot at ``velocity`` unless ``frame_exposure`` is given (needed at v = 0).

    >>> import photonlab
    >>> r = photonlab.flutter.burst(16, velocity=1.0)
    >>> r.frames, round(r.gain_vs_best_snapshot, 3)
    (16, 4.0)
    """
    return Report._from_json("BurstReport", _native.burst_py(_whole("frames", frames),
                                                             _real("velocity", velocity),
                                                             frame_exposure))


def still_scene(code: Union[Code, str, Sequence[float]], *, dt: float = 1.0,
                analog: bool = False) -> Report:
    """The still-scene figures of a code, v = 0 (thesis Thm II.5.1; ``photonlab snr --velocity
    0``): its SNR and gain over the accumulation; the gains over the best snapshot are ``None``
    (its exposure is unbounded at v = 0).

    >>> import photonlab
    >>> r = photonlab.flutter.still_scene("agrawal")
    >>> r.kind, round(r.gain_vs_accumulation, 3)
    ('numerical', 0.707)
    """
    c = _code(code, dt)
    return Report._from_json("StillSceneReport", _native.still_scene_py(c._coeffs, c.dt,
                                                                        bool(analog)))


def mip_camera_table(exposures: Sequence[float] = tuple(_MIP["exposures"]),
                     ratios: Sequence[float] = tuple(_MIP["ratios"]), *,
                     fixed: str = "velocity") -> List[List[Dict[str, Any]]]:
    """The accelerating (motion-invariant) camera's gain over the best snapshot on a grid of
    exposures T x ratios |v/a| (thesis Table V.A.1, Thm V.2.1; ``photonlab mip-camera
    --table``), the analytic kernel; ``fixed`` keeps ``"velocity"`` or ``"accel"`` at 1.

    >>> import photonlab
    >>> rows = photonlab.flutter.mip_camera_table(exposures=(1.0, 10.0), ratios=(1.0, 0.1))
    >>> len(rows)
    2
    """
    import json

    return json.loads(_native.mip_camera_table_py(_reals("exposures", exposures),
                                                  _reals("ratios", ratios),
                                                  _text("fixed", fixed)))


class Simulation(Report):
    """A simulated acquisition and restoration, float32 numpy images: ``acquired`` (divided by
    ∫α = ΔtΣα_k so it reads like the landscape, the input :func:`deblur` and
    :func:`estimate_velocity` expect, the CLI's ``acquired.tiff``), ``acquired_counts`` (the
    photon counts), ``restored``, ``residual`` (restored − truth), ``truth``; and the fields
    ``rmse, psnr, rmse_ci, psnr_ci, predicted_rmse, noise_rmse, bias_rmse, margin, interior``."""

    __slots__ = ()


def simulate(image: np.ndarray, code: Union[Code, str, Sequence[float]] = "agrawal", *,
             velocity: float = 1.0, dt: float = 1.0, snr: float = _SIM["snr"],
             analog: bool = _SIM["analog"], direction: str = _SIM["direction"],
             seed: int = _SIM["seed"], boundary: str = _SIM["boundary"],
             wiener: Optional[float] = None, margin: Optional[int] = None,
             interior: Optional[int] = None, threads: Optional[int] = None) -> Simulation:
    """Simulates a flutter-shutter camera on a landscape (``photonlab simulate``).

    Exact Poisson photon counts of the coded, motion-blurred landscape (thesis ch. II–III),
    then the inverse filter 1/α̂(vξ) (III.15) or a Wiener filter, with the least-squares
    boundary (``"lsq"``, the default, as the CLI's) or the thesis' ``"mirror"``; the measured RMSE is compared with the theory's (Thm III.1.3 / IV.1.2).
    ``snr`` is that of a grey level 100 seen during one unit of time; results depend only on
    ``seed`` (not on ``threads``).

    >>> import numpy as np, photonlab
    >>> img = (np.arange(256 * 256).reshape(256, 256) % 200).astype(np.float32)
    >>> sim = photonlab.flutter.simulate(img, "agrawal", velocity=1.0, snr=100.0, seed=1)
    >>> sim.restored.shape, sim.restored.dtype
    ((256, 152), dtype('float32'))
    """
    c = _code(code, dt)
    acq, counts, res, resid, truth, info = _native.simulate_py(
        image, c._coeffs, c.dt, _real("velocity", velocity), _real("snr", snr), bool(analog),
        _text("direction", direction),
        _whole("seed", seed), _text("boundary", boundary), wiener, _maybe("margin", margin),
        _maybe("interior", interior), _maybe("threads", threads))
    fields = {"acquired": acq, "acquired_counts": counts, "restored": res, "residual": resid,
              "truth": truth}
    import json

    fields.update(json.loads(info))
    return Simulation("Simulation", fields)


def estimate_velocity(image: np.ndarray, code: Union[Code, str, Sequence[float]], *,
                      dt: float = 1.0, range: Tuple[float, float] = _RANGE,
                      direction: str = _EST["direction"],
                      threads: Optional[int] = None) -> Report:
    """Reads |v| off a coded image (thesis VIII §4; ``photonlab estimate-velocity``).

    The code must oscillate in frequency (agrawal, random, binary designs). Fields:
    ``velocity, spread, lines_used, curve``.

    >>> import numpy as np, photonlab
    >>> img = photonlab.io.read("assets/images/camera.png").astype(np.float32)
    >>> sim = photonlab.flutter.simulate(img, "agrawal", velocity=1.5, snr=1000.0, seed=1)
    >>> r = photonlab.flutter.estimate_velocity(sim.acquired, "agrawal")
    >>> round(r.velocity, 1)
    1.5
    """
    c = _code(code, dt)
    lo, hi = _real_pair("range", range)
    return Report._from_json("VelocityEstimate", _native.estimate_velocity_py(
        image, c._coeffs, c.dt, float(lo), float(hi), _text("direction", direction),
        _maybe("threads", threads)))


def deblur(image: np.ndarray, code: Union[Code, str, Sequence[float]], *,
           velocity: Optional[float] = None, dt: float = 1.0,
           range: Tuple[float, float] = _RANGE, direction: str = _DEBLUR["direction"],
           boundary: str = _DEBLUR["boundary"], wiener: Optional[float] = None,
           threads: Optional[int] = None) -> Tuple[np.ndarray, Report]:
    """Deblurs a coded acquisition (``photonlab deblur``): ``(restored_f32, info)``.

    ``velocity=None`` estimates it first (VIII §4). The inverse filter (III.15) with the
    least-squares boundary (``"lsq"``, the CLI's default) or the thesis' ``"mirror"``; ``margin`` pixels are cropped on each side along the blur.

    >>> import numpy as np, photonlab
    >>> img = photonlab.io.read("assets/images/camera.png").astype(np.float32)
    >>> sim = photonlab.flutter.simulate(img, "agrawal", velocity=1.5, snr=1000.0, seed=1)
    >>> out, info = photonlab.flutter.deblur(sim.acquired, "agrawal", velocity=1.5)
    >>> out.shape, out.dtype
    ((512, 356), dtype('float32'))
    """
    c = _code(code, dt)
    lo, hi = _real_pair("range", range)
    out, info = _native.deblur_py(image, c._coeffs, c.dt, velocity, float(lo), float(hi),
                                  _text("direction", direction),
                                  _text("boundary", boundary), wiener, _maybe("threads", threads))
    return out, Report._from_json("Deblurred", info)


def design(density: str = "gaussian", *, sigma: Optional[float] = None,
           vmax: Optional[float] = None, p0: Optional[float] = None,
           speed: Optional[float] = None, epsilon: Optional[float] = None,
           length: int = _DESIGN["length"],
           exposure_factor: float = _DESIGN["exposure_factor"],
           constraint: str = _DESIGN["constraint"], seed: int = _DESIGN["seed"],
           threads: Optional[int] = None) -> Report:
    """An optimal code for a velocity density (thesis ch. VII; ``photonlab design``).

    The optimal |α̂| is w^{1/4} (Thm VII.1.1) discretised by Thm III.2.1; analog and binary
    constraints are searched. ``density`` is ``"gaussian"`` (``sigma``), ``"uniform"``
    (``vmax``), ``"trimodal"`` (``p0``, ``speed``), ``"delta"`` (``speed``),
    ``"still-mixture"`` (``epsilon``, ``speed``: (1-ε)δ₀ + εδ_speed; :func:`still_mixture`
    compares its design with a burst, as ``photonlab design --density still-mixture`` does) or
    ``"file:PATH"`` (a histogram file, the path as written), read by the library's parser as
    the CLI's ``--density``; a density takes its own parameters only. Fields: ``constraint,
    length, exposure_factor, best_snapshot_dt, best_blur_on_average, dt, code,
    average_gain``.

    >>> import photonlab
    >>> d = photonlab.flutter.design("gaussian", sigma=0.25, length=16, exposure_factor=5.0)
    >>> len(d.code), sorted(d)[:3]
    (16, ['average_gain', 'best_blur_on_average', 'best_snapshot_dt'])
    """
    return Report._from_json("Design", _native.design_py(
        _text("density", density), sigma, vmax, p0, speed, epsilon, _whole("length", length),
        _real("exposure_factor", exposure_factor),
        _text("constraint", constraint), _whole("seed", seed), _maybe("threads", threads)))


def reverse(code: Union[Code, str, Sequence[float]], *, dt: float = 1.0,
            vmax: Optional[float] = None) -> Report:
    """The velocity density a code is optimal for (thesis ch. VII, Algorithm 1;
    ``photonlab reverse``). Fields: ``dt, v_max, velocities, density, support,
    mass_near_zero, increasing_fraction, dropped_fraction``.

    >>> import photonlab
    >>> r = photonlab.flutter.reverse("agrawal")
    >>> sorted(r)[:3]
    ['density', 'dropped_fraction', 'dt']
    """
    c = _code(code, dt)
    return Report._from_json("ReverseEngineered", _native.reverse_py(c._coeffs, c.dt, vmax))


def metrics(reference: np.ndarray, estimate: np.ndarray, *, border: int = 0,
            peak: float = 255.0) -> Report:
    """RMSE, PSNR and their contrast-invariant versions (``photonlab metrics``).

    Fields ``rmse, psnr, rmse_ci, psnr_ci``; ``border`` pixels are ignored on each side.

    >>> import numpy as np, photonlab
    >>> a = np.zeros((8, 8), np.float32)
    >>> r = photonlab.flutter.metrics(a, a + 2)
    >>> r.rmse, round(r.rmse_ci, 6)
    (2.0, 0.0)
    """
    return Report._from_json("Metrics", _native.metrics_py(reference, estimate,
                                                           _whole("border", border),
                                                           _real("peak", peak)))


def evaluate(code: Union[Code, str, Sequence[float]], density: str = "gaussian", *,
             sigma: Optional[float] = None, vmax: Optional[float] = None,
             p0: Optional[float] = None, speed: Optional[float] = None,
             epsilon: Optional[float] = None, dt: Optional[float] = None,
             exposure_factor: float = _DESIGN["exposure_factor"], analog: bool = False,
             points: int = _DESIGN["points"],
             threads: Optional[int] = None) -> Report:
    """A given code against a velocity density (thesis ch. VIII; ``photonlab design
    --evaluate``): its efficiency R(v) (VIII.1), average gain (VIII.2), risk (VIII.3) and
    expected noise (VII.1) against the best snapshot on average.

    The density is named as in :func:`design`. With ``dt`` the code keeps that slot length;
    without it (even for a :class:`Code` that has one, as the CLI's ``--evaluate`` without
    ``--dt``) the code is stretched so that L dt = ``exposure_factor`` · dt* (ch. VIII §3).
    Fields: ``density, code, kind, length, dt, exposure_factor, best_snapshot_dt,
    best_blur_on_average, average_gain, risk, variance, expected_noise, expected_noise_gain,
    curve`` (``[{"v", "efficiency", "density", "mass"}]`` on ``points`` velocities).

    >>> import photonlab
    >>> r = photonlab.flutter.evaluate("agrawal", "gaussian", sigma=0.25, points=21)
    >>> sorted(r)[:4]
    ['average_gain', 'best_blur_on_average', 'best_snapshot_dt', 'code']
    """
    c = _code(code, 1.0 if dt is None else dt)
    if dt is not None and float(dt) != c.dt:
        c = Code(c._coeffs, dt)
    given = dt is not None
    return Report._from_json("CodeEvaluation", _native.evaluate_code_py(
        c._coeffs, c.name, c.dt, bool(given), _text("density", density), sigma, vmax, p0,
        speed, epsilon,
        _real("exposure_factor", exposure_factor), bool(analog), _whole("points", points),
        _maybe("threads", threads)))


def still_mixture(epsilon: float, speed: float, *, length: int = _DESIGN["length"],
                  exposure_factor: float = _DESIGN["exposure_factor"],
                  seed: int = _DESIGN["seed"],
                  threads: Optional[int] = None) -> Report:
    """A still background with a moving fraction, ρ = (1-ε)δ₀ + εδ_speed: the flutter
    shutter designed for ρ against a burst of ``length`` frames of the same dt, registered on
    the background only or on every object (Thm II.7.1; ``photonlab design --density
    still-mixture``). Fields as the CLI's ``--json`` plus ``code`` (the designed gains).

    >>> import photonlab
    >>> r = photonlab.flutter.still_mixture(0.01, 15.0, length=32, exposure_factor=9.0)
    >>> len(r.code)
    32
    """
    return Report._from_json("StillMixtureComparison", _native.still_mixture_py(
        _real("epsilon", epsilon), _real("speed", speed), _whole("length", length),
        _real("exposure_factor", exposure_factor),
        _whole("seed", seed), _maybe("threads", threads)))


def snapshot_sweep(image: np.ndarray, sweep: Tuple[float, float] = (0.3, 1.8),
                   *, points: int = 16, velocity: float = 1.0, snr: float = 100.0,
                   seed: int = 0, threads: Optional[int] = None) -> Report:
    """Simulated snapshots at ``points`` blurs b = |v|Δt in ``sweep`` (``photonlab snapshot
    --sweep``): Poisson photons at ``snr``, inverse filter, mirror boundary; the measured RMSE
    against the prediction, to check the optimum b* ≈ 1.0903 of Thm V.1.2 (the CLI's default
    image is the bundled ``assets/images/camera.png``). Fields: ``velocity, snr, seed, best`` (the
    :func:`best_snapshot` report) and ``points`` (``[{"blur", "noise_at_unit_speed",
    "predicted_rmse", "rmse", ...}]``).

    >>> import numpy as np, photonlab
    >>> img = (np.arange(48 * 48).reshape(48, 48) % 200).astype(np.float32)
    >>> r = photonlab.flutter.snapshot_sweep(img, (0.5, 1.5), points=3)
    >>> sorted(r)
    ['best', 'points', 'seed', 'snr', 'velocity']
    """
    lo, hi = _real_pair("sweep", sweep)
    return Report._from_json("SnapshotSweep", _native.snapshot_sweep_py(
        image, float(lo), float(hi), _whole("points", points), _real("velocity", velocity),
        _real("snr", snr),
        _whole("seed", seed), _maybe("threads", threads)))


def mip_camera(accel: float, exposure: float, *, velocity: float = 0.0,
               reference_velocity: Optional[float] = None) -> Report:
    """One accelerating (motion-invariant) camera analysed as an analog flutter shutter
    (thesis ch. V §2, Thm V.2.1; ``photonlab mip-camera``): its gain over the best snapshot
    tuned for ``reference_velocity`` (default |velocity|, or 1 when it is 0).

    >>> import photonlab
    >>> r = photonlab.flutter.mip_camera(10.0, 1.0)
    >>> r.invertible, round(r.gain_vs_best_snapshot, 3)
    (True, 0.874)
    """
    ref = reference_velocity
    if ref is None:
        ref = abs(_real("velocity", velocity)) or 1.0
    return Report._from_json("MipReport", _native.mip_camera_py(
        _real("accel", accel), _real("exposure", exposure), _real("velocity", velocity),
        _real("reference_velocity", ref)))


def estimate_motion(image: np.ndarray, code: Union[Code, str, Sequence[float]], *,
                    dt: float = 1.0, range: Tuple[float, float] = _RANGE,
                    direction: Optional[str] = None,
                    threads: Optional[int] = None) -> Report:
    """The motion read off a coded image (thesis VIII §4; ``photonlab estimate-velocity``):
    the blur axis (estimated when ``direction`` is None), the speed and the sign. Fields:
    ``velocity`` (signed), ``speed, direction, direction_estimated, contrast,
    other_contrast, sign_contrast, sign_determined, spread, lines_used, curve``.

    >>> import numpy as np, photonlab
    >>> img = photonlab.io.read("assets/images/camera.png").astype(np.float32)
    >>> sim = photonlab.flutter.simulate(img, "agrawal", velocity=1.5, snr=1000.0, seed=1)
    >>> r = photonlab.flutter.estimate_motion(sim.acquired, "agrawal")
    >>> r.direction, round(r.velocity, 1)
    ('rows', 1.5)
    """
    c = _code(code, dt)
    lo, hi = _real_pair("range", range)
    return Report._from_json("MotionEstimate", _native.estimate_motion_py(
        image, c._coeffs, c.dt, float(lo), float(hi),
        _text("direction", direction, optional=True), _maybe("threads", threads)))


def estimate_velocity_per_line(image: np.ndarray, code: Union[Code, str, Sequence[float]], *,
                               dt: float = 1.0, range: Tuple[float, float] = _RANGE,
                               direction: str = _EST["direction"], lines_per_region: int = 16,
                               bin_width: float = 0.05, min_contrast: Optional[float] = None,
                               threads: Optional[int] = None) -> Report:
    """One speed per band of ``lines_per_region`` lines and their histogram (thesis VIII §4,
    the data a velocity density is learned from, ch. VII; ``photonlab estimate-velocity
    --per-line``). Fields: ``direction, lines_per_region, bin_width, min_contrast, bands``
    (``[{"first_line", "lines", "lines_used", "velocity", "contrast", ...}]``) and
    ``histogram`` (``[[v, weight]]``, the ``--per-line`` file, a density :func:`design`
    reads as ``"file:PATH"``). ``min_contrast=None`` keeps the CLI's default.

    >>> import numpy as np, photonlab
    >>> img = photonlab.io.read("assets/images/camera.png").astype(np.float32)
    >>> sim = photonlab.flutter.simulate(img, "agrawal", velocity=1.5, snr=1000.0, seed=1)
    >>> r = photonlab.flutter.estimate_velocity_per_line(sim.acquired, "agrawal", lines_per_region=64)
    >>> sorted(r)[:3]
    ['bands', 'bin_width', 'direction']
    """
    c = _code(code, dt)
    lo, hi = _real_pair("range", range)
    mc = None if min_contrast is None else _real("min_contrast", min_contrast)
    return Report._from_json("LineVelocities", _native.estimate_per_line_py(
        image, c._coeffs, c.dt, float(lo), float(hi), _text("direction", direction),
        _whole("lines_per_region", lines_per_region), _real("bin_width", bin_width), mc,
        _maybe("threads", threads)))


"""Dask scale-out: lazy stacks of FLIR ``.seq``/``.csq`` frames, NUC of frame stacks larger
than memory, and Monte-Carlo sweeps of the flutter-shutter simulator, as Dask tasks
(``pip install photonlab[dask]``).

Stacks are ``dask.array`` arrays of frames x H x W (or frames x H x W x C) chunked along time
(whole frames per chunk; spatial chunks are merged first). Every NUC function is lazy and
returns a dask array of the input's dtype (float32 temperatures when :func:`mire` or
:func:`admire` get ``calibration=``), bit-identical to the single-process functions of
:mod:`photonlab.nuc` (and to ``photonlab nuc video``) whatever the chunking and the scheduler.
:func:`mire` and :func:`admire` run once on a blank frame when called, so that a bad keyword
raises at once (naming itself) rather than in a worker.
"""

from __future__ import annotations

import functools
import itertools
import os
from typing import Any, Dict, List, Optional, Sequence, Union

import numpy as np

try:
    import dask
    import dask.array as da
except ImportError as e:  # pragma: no cover - exercised only without dask
    raise ImportError(
        "photonlab.dask needs dask: pip install 'photonlab[dask]' (dask[array])") from e

from . import _native
from ._args import maybe as _maybe, path as _path, real as _real, text as _text, whole as _whole
from . import ir as _ir
from . import flutter as _flutter
from . import nuc as _nuc

__all__ = ["read_stack", "mire", "admire", "correct_video", "simulate_sweep"]


@functools.lru_cache(maxsize=8)
def _open(path: str, mtime_ns: int, size: int) -> Any:
    # One frame index per file and process (a worker reads many chunks of the same file); a
    # file changed on disk is indexed again.
    return _native.Sequence(path)


def _sequence(path: str) -> Any:
    st = os.stat(path)
    return _open(path, st.st_mtime_ns, st.st_size)


def _read_chunk(path: str, frames: str, *, temperature: bool,
                options: tuple) -> np.ndarray:
    if _is_tiff(path):
        pages = _native.frame_indices_py(frames, _native.tiff_pages_py(path))
        return np.stack([_native.read_py(path, None, p)[0] for p in pages])
    seq = _sequence(path)
    if temperature:
        return seq.temperature(frames, dict(options))[0]
    return seq.read(frames)


def _is_tiff(path: str) -> bool:
    return path.lower().endswith((".tif", ".tiff"))


def _chunk_text(indices: List[int]) -> str:
    # The chunk's frames as the library's range text: they are evenly spaced.
    if len(indices) == 1:
        return str(indices[0])
    step = indices[1] - indices[0]
    return f"{indices[0]}:{indices[-1] + 1}:{step}"


def read_stack(path: Any, nframes: int = 1, *, frames: Any = None, temperature: bool = False,
               unit: str = _ir._UNIT, **overrides: Optional[float]) -> "da.Array":
    """A FLIR ``.seq`` or ``.csq`` (or a multi-page TIFF) as a lazy ``dask.array`` of shape
    (frames, H, W), named and chunked as dask-image's ``imread``: ``nframes`` frames per chunk
    (``-1``: one chunk).

    The raw counts are uint16; ``temperature=True`` gives float32 temperatures, each frame with
    its own calibration, with ``unit`` and the overrides of :func:`photonlab.ir.temperature`
    (``emissivity=...``). ``frames`` selects frames as the CLI's ``--frames`` (see
    :func:`photonlab.io.frames`). The file is indexed once here, to know the shape; each task
    reopens it by path (cached per process, so the graph pickles as a path and runs on a
    ``distributed`` cluster) and reads only its own frames through the index. Values are the
    same whatever the chunking and the scheduler. A file that ends with a cut or corrupt frame
    raises here, naming the frame, when ``frames`` runs to the end (select the complete ones,
    e.g. ``frames=":N"``). A multi-page TIFF gives its pages in their own dtype (each task
    reading its pages with :func:`photonlab.io.read` ``page=``); it has no calibration, so
    ``temperature=True`` is refused.

    >>> import numpy as np, os, tempfile, photonlab, photonlab.dask
    >>> from photonlab import _native
    >>> cal = photonlab.io.read("assets/infrared/flir_t420.fff").metadata["camera"]["calibration"]
    >>> path = os.path.join(tempfile.mkdtemp(), "five.csq")
    >>> stack = (17000 + np.arange(5 * 4 * 6)).astype(np.uint16).reshape(5, 4, 6)
    >>> _native._write_test_sequence(path, list(stack), [cal] * 5, "jpegls")
    >>> x = photonlab.dask.read_stack(path, 2)
    >>> x.shape, x.dtype, x.chunks[0]
    ((5, 4, 6), dtype('uint16'), (2, 2, 1))
    >>> bool((x.compute() == stack).all())
    True
    >>> photonlab.dask.read_stack(path, frames="1::2", temperature=True).shape
    (2, 4, 6)
    """
    p = _path("path", path)
    n_chunk = _whole("nframes", nframes) if nframes != -1 else -1
    if n_chunk == 0:
        raise _native.Error("invalid nframes: 0: use at least 1 frame per chunk, or -1 for one "
                            "chunk")
    if not isinstance(temperature, bool):
        raise TypeError(f"temperature: expected a bool, got {type(temperature).__name__}")
    opts = _ir._options(unit=unit, **overrides) if temperature else {}
    if _is_tiff(p):
        if temperature:
            raise _native.Error(f"invalid temperature: {p} is a TIFF, which carries no "
                                "calibration; read a FLIR .seq/.csq, or convert the stack "
                                "with photonlab.ir.temperature")
        indices = _native.frame_indices_py(frames, _native.tiff_pages_py(p))
        first, _fmt, _meta = _native.read_py(p, None, indices[0])
        if first.ndim != 2:
            raise _native.Error(f"invalid path: {p}: read_stack reads grey pages, page "
                                f"{indices[0]} has {first.shape[2]} channels")
        shape, dtype = first.shape, first.dtype
    else:
        seq = _sequence(p)
        indices = seq.indices(frames)
        end = seq.end_error()
        if end is not None and seq.reaches_end(frames):
            raise _native.Error(f"{end}: select the {len(seq)} complete frames with "
                                f"frames=':{len(seq)}'")
        if temperature:
            # A frame without a calibration, or a bad override, raises here, not in a task.
            seq.temperature(str(indices[0]), opts)
        shape = seq.shape[1:]
        dtype = np.dtype(np.float32 if temperature else np.uint16)
    size = len(indices) if n_chunk == -1 else n_chunk
    groups = [indices[i:i + size] for i in range(0, len(indices), size)]
    st = os.stat(p)
    options = tuple(sorted(opts.items()))
    name = "photonlab-read-stack-" + dask.base.tokenize(
        os.path.abspath(p), st.st_mtime_ns, st.st_size, indices, size, temperature, options)
    read = functools.partial(_read_chunk, p, temperature=temperature, options=options)
    dsk = {(name, k, 0, 0): (read, _chunk_text(g)) for k, g in enumerate(groups)}
    h, w = shape
    return da.Array(dsk, name, (tuple(len(g) for g in groups), (h,), (w,)), dtype=dtype)


def _check_dtype(dtype: Any) -> None:
    # The native layer's dtypes, in either byte order; checked before dask sees the stack
    # (dask cannot even chunk an object array, and a worker would name a frame, not the stack).
    d = np.dtype(dtype)
    if (d.kind, d.itemsize) not in (("u", 1), ("u", 2), ("f", 4), ("f", 8)):
        raise _native.Error(f"invalid stack: expected a dtype uint8, uint16, float32 or "
                            f"float64, got {d}")


def _whole_frames(stack: Any) -> "da.Array":
    if getattr(stack, "dtype", None) is not None:
        _check_dtype(stack.dtype)
    stack = stack if isinstance(stack, da.Array) else da.asarray(stack)
    _check_dtype(stack.dtype)
    if stack.ndim not in (3, 4):
        raise _native.Error(
            f"invalid stack: expected frames x H x W (or frames x H x W x C), got {stack.ndim} "
            "dimensions")
    if any(len(c) > 1 for c in stack.chunks[1:]):
        stack = stack.rechunk({i: -1 for i in range(1, stack.ndim)})
    return stack


def _in_stack(e: Exception, where: str) -> Exception:
    # A frame the per-frame function refused is the stack's: say which (a keyword's
    # refusal names the keyword and is left as it is).
    msg = str(e)
    prefix = "invalid frame: "
    if isinstance(e, _native.Error) and msg.startswith(prefix):
        return _native.Error(f"invalid stack: {where}: {msg[len(prefix):]}")
    return e


def _frames_block(block: np.ndarray, *, fn: Any, axis: str, s: Any,
                  kwargs: Dict[str, Any], out_dtype: np.dtype,
                  block_info: Any = None) -> np.ndarray:
    first = block_info[0]["array-location"][0][0] if block_info else 0
    out = np.empty(block.shape, dtype=out_dtype)
    for t in range(block.shape[0]):
        try:
            out[t] = fn(block[t], axis, s, **kwargs)[0]
        except _native.Error as e:
            raise _in_stack(e, f"frame {first + t}") from None
    return out


def _per_frame(stack: Any, fn: Any, axis: str, s: Any, kwargs: Dict[str, Any]) -> "da.Array":
    stack = _whole_frames(stack)
    # One call on a blank frame of the stack's size and dtype, now: a bad keyword raises here,
    # naming itself, rather than in a worker at compute time, and the output dtype is the
    # function's own (float32 temperatures with ``calibration=``, the input's dtype otherwise),
    # never the input's dtype forced onto temperatures.
    # With a calibration the probe's counts must have a temperature (a frame with none is
    # refused): mid-range counts, not zeros.
    fill = 0
    if kwargs.get("calibration") is not None:
        dt = np.dtype(stack.dtype)
        fill = np.iinfo(dt).max // 2 if dt.kind in "ui" else 1e4
    try:
        probe = fn(np.full(stack.shape[1:], fill, dtype=stack.dtype), axis, s, **kwargs)[0]
    except _native.Error as e:
        raise _in_stack(e, f"frames of shape {stack.shape[1:]}") from None
    return stack.map_blocks(_frames_block, fn=fn, axis=axis, s=s, kwargs=kwargs,
                            out_dtype=probe.dtype, dtype=probe.dtype,
                            meta=np.empty((0,) * stack.ndim, probe.dtype))


def mire(stack: Any, axis: str = _nuc._MIRE["axis"], s: _nuc.Scale = _nuc._MIRE["s"],
         **kwargs: Any) -> "da.Array":
    """:func:`photonlab.nuc.mire` (thesis Part II §4.3) on every frame (``map_blocks``),
    lazily; the keyword arguments are those of :func:`photonlab.nuc.mire`.

    >>> import numpy as np, dask.array as da, photonlab.dask
    >>> f = (np.arange(32 * 32, dtype=np.uint16).reshape(32, 32) % 251) * 7
    >>> stack = da.from_array(np.stack([f] * 4), chunks=(2, 32, 32))
    >>> out = photonlab.dask.mire(stack).compute(scheduler="synchronous")
    >>> out.shape, out.dtype, bool((out == photonlab.nuc.mire(f)[0]).all())
    ((4, 32, 32), dtype('uint16'), True)
    """
    return _per_frame(stack, _nuc.mire, axis, s, kwargs)


def admire(stack: Any, axis: str = _nuc._ADMIRE["axis"], s: _nuc.Scale = _nuc._ADMIRE["s"],
           **kwargs: Any) -> "da.Array":
    """:func:`photonlab.nuc.admire` (thesis Part II §5) on every frame (``map_blocks``),
    lazily; the keyword arguments are those of :func:`photonlab.nuc.admire`.

    >>> import numpy as np, dask.array as da, photonlab.dask
    >>> f = (np.arange(32 * 32, dtype=np.uint16).reshape(32, 32) % 251) * 7
    >>> stack = da.from_array(np.stack([f] * 2), chunks=(1, 32, 32))
    >>> photonlab.dask.admire(stack, s=1.0).compute(scheduler="synchronous").shape
    (2, 32, 32)
    """
    return _per_frame(stack, _nuc.admire, axis, s, kwargs)


def _first_scale(frame: np.ndarray, axis: str, denoise: bool, s_max: float,
                 s_step: float) -> float:
    # The scale the streaming corrector freezes with a fixed policy: the automatic scan of
    # the first frame with the library's default settings (VideoCorrector::correct_alone).
    if denoise:
        return float(_nuc.admire(frame, axis, "auto", s_max=s_max, s_step=s_step)[1].s_star)
    return float(_nuc.mire(frame, axis, "auto", s_max=s_max, s_step=s_step)[1].s_star)


def _video_block(block: np.ndarray, s_star: Optional[float] = None, *, window: int,
                 causal: bool, s: str, frozen: bool, axis: str, denoise: bool,
                 s_max: float, s_step: float, threads: Optional[int],
                 block_id=None, block_info=None) -> np.ndarray:
    i = block_id[0]
    n = block_info[None]["num-chunks"][0]
    # map_overlap added `window` frames on each side, except at the ends of the stack.
    left = 0 if i == 0 else window
    right = 0 if i == n - 1 else window
    if frozen and i > 0:
        # Only the first block sees frame 0 first; the others are given the scale it freezes.
        s = repr(float(s_star))
    out, _ = _native.correct_video_py(block, window, causal, s, axis, denoise,
                                      s_max, s_step, left, block.shape[0] - right, threads)
    return out


def _min_chunks(chunks: Sequence[int], minimum: int) -> tuple:
    # Merge neighbouring time chunks until each holds at least `minimum` frames (the overlap
    # depth); the results do not depend on the chunking.
    out: List[int] = []
    for c in chunks:
        if out and out[-1] < minimum:
            out[-1] += c
        else:
            out.append(c)
    if len(out) > 1 and out[-1] < minimum:
        last = out.pop()
        out[-1] += last
    return tuple(out)


def correct_video(stack: Any, window: int = _nuc._VIDEO["window"],
                  causal: bool = _nuc._VIDEO["causal"], s: _nuc.Scale = _nuc._VIDEO["s"], *,
                  axis: str = _nuc._VIDEO["axis"], denoise: bool = _nuc._VIDEO["denoise"],
                  s_max: float = _nuc._VIDEO["s_max"], s_step: float = _nuc._VIDEO["s_step"],
                  threads: Optional[int] = 1,
                  map_every: int = _nuc._VIDEO["map_every"]) -> "da.Array":
    """Video NUC (:class:`photonlab.nuc.VideoCorrector`, thesis Part II temporal midway) of a
    dask stack, lazily: ``map_overlap`` with depth ``window`` along time, so every frame sees
    the frames t−W..t+W it needs (scene cuts inside them handled as the streaming corrector
    does). With ``s="fixed"`` the scale is scanned once on frame 0 (a small task every block
    depends on). Bit-identical to ``photonlab nuc video`` whatever the chunking. A tracked
    policy (``"tracked"``, ``"tracked:R:N"``) is refused: it follows s* from frame to frame.

    ``threads`` is per task (default 1: one task per Dask worker thread). ``map_every``
    must stay 1: the key frames of :class:`photonlab.nuc.VideoCorrector` depend on the
    frames before a block.

    >>> import numpy as np, dask.array as da, photonlab.dask
    >>> f = (np.arange(32 * 32, dtype=np.uint16).reshape(32, 32) % 251) * 7
    >>> stack = np.stack([f + k for k in range(6)]).astype(np.uint16)
    >>> lazy = photonlab.dask.correct_video(da.from_array(stack, chunks=(3, 32, 32)), window=1)
    >>> bool((lazy.compute(scheduler="synchronous") == photonlab.nuc.correct_video(stack, window=1)).all())
    True
    """
    s = _nuc._policy(s)
    # What the policy does along the sequence, by the library's parser (which checks it).
    policy = _native.scale_policy_py(s)
    if map_every != 1:
        # Key frames and their maps carry over from block to block, like the tracked scan.
        raise _native.Error(f"invalid map_every: {map_every!r}: the key frames' maps depend "
                            "on every earlier frame; use 1 with dask (or "
                            "photonlab.nuc.correct_video)")
    if policy == "tracked":
        # The tracked scan follows s* from frame to frame: a block would start without the
        # history of the frames before it, so the result would depend on the chunking.
        raise _native.Error(f"invalid s: {s!r}: a tracked scale depends on every earlier "
                            "frame; use 'auto', 'fixed' or a scale with dask")
    w = _whole("window", window)
    if w > 1000:
        raise _native.Error(f"invalid window: {window}: use 0 to 1000 frames")
    stack = _whole_frames(stack)
    s_max, s_step = _real("s_max", s_max), _real("s_step", s_step)
    # Validate the settings now rather than in a worker.
    axis = _text("axis", axis)
    _native.VideoCorrector(w, bool(causal), s, axis, bool(denoise), s_max, s_step)
    time_chunks = _min_chunks(stack.chunks[0], max(w, 1))
    if time_chunks != stack.chunks[0]:
        stack = stack.rechunk({0: time_chunks})
    kwargs = dict(window=w, causal=bool(causal), s=s, frozen=policy == "fixed", axis=axis,
                  denoise=bool(denoise), s_max=s_max, s_step=s_step,
                  threads=_maybe("threads", threads))
    s_star = None
    if policy == "fixed" and stack.numblocks[0] > 1:
        s_star = dask.delayed(_first_scale, pure=True)(
            stack[0], axis, bool(denoise), _real("s_max", s_max), _real("s_step", s_step))
    # One block holds every frame's window already; dask refuses a depth beyond the stack
    # (a stack shorter than the window, or no frame at all).
    depth = {0: w if stack.numblocks[0] > 1 else 0}
    depth.update({i: 0 for i in range(1, stack.ndim)})
    return da.map_overlap(_video_block, stack, s_star=s_star, depth=depth, boundary="none",
                          trim=False, chunks=stack.chunks,
                          dtype=stack.dtype.newbyteorder("="), **kwargs)


_METRICS = ("rmse", "psnr", "rmse_ci", "psnr_ci", "predicted_rmse", "noise_rmse", "bias_rmse",
            "margin", "interior")


def _one_simulation(image: np.ndarray, code: Any, velocity: float, seed: int,
                    kwargs: Dict[str, Any]) -> Dict[str, Any]:
    c = code if isinstance(code, _flutter.Code) else _flutter.Code(code, kwargs.get("dt", 1.0))
    kw = {k: v for k, v in kwargs.items() if k != "dt"}
    r = _flutter.simulate(image, c, velocity=velocity, seed=seed, **kw)
    rec: Dict[str, Any] = {"code": c.name if isinstance(code, (str, _flutter.Code)) else "custom",
                           "velocity": velocity, "seed": seed}
    rec.update({k: r[k] for k in _METRICS})
    return rec


def simulate_sweep(image: np.ndarray, codes: Sequence[Any] = ("agrawal",),
                   velocities: Sequence[float] = (1.0,), seeds: Sequence[int] = (0,), *,
                   as_frame: Optional[bool] = None, scheduler: Any = None,
                   **kwargs: Any):
    """A Monte-Carlo grid of :func:`photonlab.simulate` (thesis ch. III/VIII: measured RMSE
    against the theory's) over ``codes`` x ``velocities`` x ``seeds``, one Dask task per
    simulation (on the active ``dask.distributed`` client if any).

    The other keyword arguments go to :func:`photonlab.simulate` (``snr``, ``analog``,
    ``direction``, ``boundary``, ``dt``, ``threads`` …). Returns one record per simulation in
    grid order (``code, velocity, seed, rmse, psnr, rmse_ci, psnr_ci, predicted_rmse,
    noise_rmse, bias_rmse, margin, interior``), identical to sequential runs: a pandas
    DataFrame when pandas is installed (``as_frame=None``) or asked for, else a list of dicts.

    >>> import numpy as np, photonlab.dask
    >>> img = (np.arange(256 * 256).reshape(256, 256) % 200).astype(np.float32)
    >>> rows = photonlab.dask.simulate_sweep(img, codes=("agrawal",), velocities=(0.5, 1.0), as_frame=False, scheduler="synchronous")
    >>> [(r["code"], r["velocity"]) for r in rows]
    [('agrawal', 0.5), ('agrawal', 1.0)]
    """
    img = dask.delayed(np.asarray(image), pure=True)
    # Checked here, before any task runs: int() would have truncated a seed of 2.7 to 2.
    velocities = [_real("velocities", v) for v in velocities]
    seeds = [_whole("seeds", s) for s in seeds]
    tasks = [dask.delayed(_one_simulation, pure=True)(img, c, v, s, kwargs)
             for c, v, s in itertools.product(codes, velocities, seeds)]
    records = list(dask.compute(*tasks, scheduler=scheduler))
    if as_frame is False:
        return records
    try:
        import pandas as pd
    except ImportError:
        if as_frame:
            raise
        return records
    return pd.DataFrame.from_records(records)

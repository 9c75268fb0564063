"""Reading and writing images and frame streams with their own bit depth (thesis data: FLIR
``.fff`` and radiometric JPEG thermal counts, FLIR ``.seq``/``.csq`` sequences, MegaWave
``.img``, 16-bit TIFF/PNG/PGM, raw).
"""

from __future__ import annotations

import json
from typing import Any, Dict, Iterator, List, Optional, Tuple, Union
import os

import numpy as np

from . import _native
from ._args import maybe as _maybe, path as _path, text as _text, whole as _whole

__all__ = ["read", "frames", "write", "Image", "Sequence"]

PathLike = Union[str, "os.PathLike[str]"]
#: ``frames=``: the CLI's ``--frames`` text (``"10:20:2"``, ``"5:"``, ``":8"``, ``"3"``), a
#: frame index, a ``slice`` or a ``range``; ``None`` for every frame.
FrameSelection = Union[None, str, int, slice, range]

_SEQUENCES = (".seq", ".csq")


def _is_sequence(path: str) -> bool:
    return os.fspath(path).lower().endswith(_SEQUENCES)


def _image(arr: np.ndarray, fmt: str, meta: Optional[str]) -> "Image":
    out = arr.view(Image)
    out.format = fmt
    out.metadata = json.loads(meta) if meta is not None else None
    return out


class Image(np.ndarray):
    """A numpy array read from a file, with ``format`` (the file's sample type) and
    ``metadata`` (FLIR: container, creator, camera info with the radiometric ``calibration``,
    records; ``None`` for other files)."""

    format: str
    metadata: Optional[Dict[str, Any]]

    def __array_finalize__(self, obj: Any) -> None:
        self.format = getattr(obj, "format", str(self.dtype))
        self.metadata = getattr(obj, "metadata", None)


def read(path: PathLike, raw: Optional[str] = None, *, page: Optional[int] = None) -> Image:
    """Reads one image in the file's dtype (uint8, uint16 or float32; grey H x W, colour
    H x W x 3). ``raw="640x512:u16le"`` reads a headerless frame (u8|u16le|u16be|f32le);
    ``page`` picks a page of a multi-page TIFF or a frame (counted from 0) of a FLIR
    ``.seq``/``.csq``, which, like a multi-page TIFF, needs ``page`` when it holds more than one
    (:func:`frames` and :class:`Sequence` read many). FLIR files return the raw 16-bit thermal
    counts with ``.metadata`` (see :func:`photonlab.ir.temperature`); MegaWave ``.img`` files
    have ``.metadata == {"format": "megawave", "megawave": {"width", "height", "comment"}}``
    (the comment is the history MegaWave modules wrote); other files ``.metadata is None``.

    Raises ``OSError`` (``FileNotFoundError``) for files that cannot be read and
    :class:`photonlab.Error` for files that cannot be decoded.

    >>> import photonlab
    >>> img = photonlab.io.read("assets/images/camera.png")
    >>> img.shape, img.dtype, img.format
    ((512, 512), dtype('uint8'), 'uint8')
    """
    arr, fmt, meta = _native.read_py(_path("path", path), _text("raw", raw, optional=True),
                                     _maybe("page", page))
    return _image(arr, fmt, meta)


def frames(path: PathLike, raw: Optional[str] = None, *,
           frames: FrameSelection = None) -> Iterator[np.ndarray]:
    """Iterates over the frames of a multi-page TIFF, a FLIR ``.seq`` or ``.csq``, a directory
    of numbered frames or (with ``raw``) a raw stream, one numpy array per frame in the file's
    dtype (FLIR frames as :class:`Image` with their own ``.metadata``: frame index,
    calibration). Every frame must share the first one's size and type; a stream cut inside a
    frame raises :class:`photonlab.Error` after the complete frames, naming the frame.

    ``frames`` selects frames as the CLI's ``--frames``: ``"A:B[:STEP]"``, ``"A:"``, ``":B"``,
    ``"A"``, a frame index, or a ``slice``/``range`` read as that text by the library's parser.
    Unlike Python slicing, bounds are never clipped or counted from the end: a negative bound or
    a range past the last frame raises :class:`photonlab.Error` naming ``frames``. A ``.seq`` or
    ``.csq`` reads only the selected frames (through its frame index, decoded in parallel).

    >>> import numpy as np, os, tempfile, photonlab
    >>> d = tempfile.mkdtemp()
    >>> photonlab.io.write(os.path.join(d, "a.png"), np.zeros((4, 6), np.uint8))
    >>> photonlab.io.write(os.path.join(d, "b.png"), np.ones((4, 6), np.uint8))
    >>> [int(f.max()) for f in photonlab.io.frames(d)]
    [0, 1]
    >>> [int(f.max()) for f in photonlab.io.frames(d, frames="1:")]
    [1]
    """
    p = _path("path", path)
    r = _text("raw", raw, optional=True)
    if r is None and _is_sequence(p):
        for arr, meta in _native.Sequence(p).iter(frames):
            yield _image(arr, "uint16", meta)
        return
    for arr, _fmt in _native.Frames(p, r, frames):
        yield arr


def write(path: PathLike, array: np.ndarray, *, format: Optional[str] = None) -> None:
    """Writes an array (.png, .tif/.tiff, .pgm, .raw, …) at its own depth (float64 as
    float32), or at ``format`` (``"uint8"``, ``"uint16"``, ``"float32"``); integer formats
    round and clamp. The file is written atomically.

    >>> import numpy as np, os, tempfile, photonlab
    >>> path = os.path.join(tempfile.mkdtemp(), "x.tiff")
    >>> photonlab.io.write(path, np.arange(12, dtype=np.uint16).reshape(3, 4))
    >>> photonlab.io.read(path).tolist()
    [[0, 1, 2, 3], [4, 5, 6, 7], [8, 9, 10, 11]]
    """
    _native.write_py(_path("path", path), array, _text("format", format, optional=True))


class Sequence:
    """A FLIR ``.seq`` or ``.csq`` opened through its frame index (built once from the frame
    headers, without decoding a pixel), read at random.

    - ``len(seq)``, ``seq.shape`` (frames, H, W), ``seq.dtype`` (uint16: the raw counts);
    - ``seq[i]``: frame ``i`` as an :class:`Image` with its ``.metadata`` (negative ``i``
      counts from the end, as in Python);
    - ``seq[a:b:s]``: the frames of a Python slice (clipped, as numpy slices) stacked into one
      uint16 array (n, H, W), decoded in parallel; ``seq.read(frames=...)`` does the same with
      the CLI's ``--frames`` rules (bounds refused, not clipped);
    - ``seq.metadata(i)`` and ``seq.frame_info(frames=None)``: ``{"index", "offset",
      "bytes", "timestamp", "calibration"}`` per frame (the keys of ``ir info --json``'s
      ``frames_info``), read from each frame's camera record without decoding its pixels;
    - ``seq.temperature(frames=None, unit=..., emissivity=...)``: float32 temperatures, each
      frame with its own calibration (:func:`photonlab.ir.temperature_frames`);
    - ``iter(seq)`` and ``seq.iter(frames)``: the frames one by one;
    - ``seq.end_error``: why the file ends early (a cut or corrupt frame, named by index), or
      ``None``; the complete frames before it are read normally;
    - a context manager (``with photonlab.io.Sequence(p) as seq:``); it pickles as its path
      (reopened where unpickled, e.g. on a Dask worker).

    Decoding releases the GIL. A file that is not a FLIR sequence raises
    :class:`photonlab.Error`; a missing one ``FileNotFoundError``.

    >>> import numpy as np, os, tempfile, photonlab
    >>> from photonlab import _native
    >>> cal = photonlab.io.read("assets/infrared/flir_t420.fff").metadata["camera"]["calibration"]
    >>> path = os.path.join(tempfile.mkdtemp(), "three.csq")
    >>> stack = np.arange(3 * 4 * 6, dtype=np.uint16).reshape(3, 4, 6)
    >>> _native._write_test_sequence(path, list(stack), [cal] * 3, "jpegls")
    >>> with photonlab.io.Sequence(path) as seq:
    ...     len(seq), seq.shape, seq.dtype, int(seq[2][0, 0]), seq[0:3:2].shape
    (3, (3, 4, 6), dtype('uint16'), 48, (2, 4, 6))
    >>> seq.read(frames="1:").shape, seq.metadata(1)["index"]
    ((2, 4, 6), 1)
    """

    def __init__(self, path: PathLike) -> None:
        self._native = _native.Sequence(_path("path", path))

    @property
    def path(self) -> str:
        """The file's path."""
        return os.fspath(self._native.path)

    @property
    def shape(self) -> Tuple[int, int, int]:
        """``(frames, height, width)``."""
        return tuple(self._native.shape)  # type: ignore[return-value]

    @property
    def dtype(self) -> np.dtype:
        """``uint16``: the raw thermal counts."""
        return np.dtype(np.uint16)

    @property
    def end_error(self) -> Optional[str]:
        """The error a reader of every frame meets after the last complete one (a cut or
        corrupt frame, named by its index), or ``None`` when the file ends cleanly."""
        return self._native.end_error()

    def __len__(self) -> int:
        return len(self._native)

    def __repr__(self) -> str:
        n, h, w = self.shape
        return f"Sequence({self.path!r}, {n} frames of {w}x{h})"

    def __enter__(self) -> "Sequence":
        return self

    def __exit__(self, *exc: Any) -> None:
        return None

    def __reduce__(self) -> Any:
        return (Sequence, (self.path,))

    def __iter__(self) -> Iterator[Image]:
        return self.iter()

    def iter(self, frames: FrameSelection = None) -> Iterator[Image]:
        """The frames of ``frames`` (the CLI's ``--frames`` rules) one by one, each an
        :class:`Image` with its ``.metadata``; a cut or corrupt frame raises
        :class:`photonlab.Error` naming it, after the complete ones."""
        for arr, meta in self._native.iter(frames):
            yield _image(arr, "uint16", meta)

    def __getitem__(self, key: Union[int, slice]) -> Any:
        if isinstance(key, slice):
            start, stop, step = key.indices(len(self))
            if step < 0:
                raise _native.Error("invalid frames: a sequence is read forwards (step >= 1)")
            if start >= stop:
                return np.empty((0,) + self.shape[1:], dtype=np.uint16)
            return self.read(frames=slice(start, stop, step))
        if isinstance(key, (bool, np.bool_)) or not isinstance(key, (int, np.integer)):
            raise TypeError(f"Sequence indices must be integers or slices, not "
                            f"{type(key).__name__}")
        i = int(key)
        n = len(self)
        if i < -n or i >= n:
            raise IndexError(f"frame {i} out of range: the sequence holds {n} frames")
        arr, meta = self._native.frame(i % n)
        return _image(arr, "uint16", meta)

    def read(self, frames: FrameSelection = None) -> np.ndarray:
        """The counts of ``frames`` (the CLI's ``--frames`` rules; ``None`` for every frame)
        stacked into one uint16 array (n, H, W), decoded in parallel with the GIL released."""
        return self._native.read(frames)

    def indices(self, frames: FrameSelection = None) -> List[int]:
        """The frame indices ``frames`` selects (refused as ``--frames`` refuses them)."""
        return self._native.indices(frames)

    def frame_info(self, frames: FrameSelection = None) -> List[Dict[str, Any]]:
        """``{"index", "offset", "bytes", "timestamp", "calibration"}`` for each frame of
        ``frames`` (the keys of ``ir info --json``'s ``frames_info``; ``calibration`` is each
        frame's own, given for every frame), read from the frames' camera records without
        decoding pixels (``None`` where a frame has no such record or field)."""
        return json.loads(self._native.frame_info(frames))

    def metadata(self, index: int) -> Dict[str, Any]:
        """:meth:`frame_info` of frame ``index`` alone."""
        return self.frame_info(_whole("index", index))[0]

    def temperature(self, frames: FrameSelection = None, **options: Any) -> np.ndarray:
        """Float32 temperatures of ``frames`` (n, H, W), each frame with its own calibration;
        ``options`` as :func:`photonlab.ir.temperature` (``unit``, ``emissivity``, ...)."""
        from . import ir
        return ir.temperature_frames(self, frames=frames, **options)[0]

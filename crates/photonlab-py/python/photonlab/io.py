"""Reading and writing images and frame streams with their own bit depth (thesis data: FLIR
``.fff`` and radiometric JPEG thermal counts, MegaWave ``.img``, 16-bit TIFF/PNG/PGM, raw).
"""

from __future__ import annotations

import json
from typing import Any, Dict, Iterator, Optional, Tuple, Union
import os

import numpy as np

from . import _native
from ._args import maybe as _maybe, path as _path, text as _text

__all__ = ["read", "frames", "write", "Image"]

PathLike = Union[str, "os.PathLike[str]"]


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
    ``page`` picks a page of a multi-page TIFF. FLIR files return the raw 16-bit thermal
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
    out = arr.view(Image)
    out.format = fmt
    out.metadata = json.loads(meta) if meta is not None else None
    return out


def frames(path: PathLike, raw: Optional[str] = None) -> Iterator[np.ndarray]:
    """Iterates over the frames of a multi-page TIFF, a FLIR ``.seq``, a directory of numbered
    frames or (with ``raw``) a raw stream, one numpy array per frame in the file's dtype. Every
    frame must share the first one's size and type; a stream cut inside a frame raises
    :class:`photonlab.Error` after the complete frames.

    >>> import numpy as np, os, tempfile, photonlab
    >>> d = tempfile.mkdtemp()
    >>> photonlab.io.write(os.path.join(d, "a.png"), np.zeros((4, 6), np.uint8))
    >>> photonlab.io.write(os.path.join(d, "b.png"), np.ones((4, 6), np.uint8))
    >>> [int(f.max()) for f in photonlab.io.frames(d)]
    [0, 1]
    """
    for arr, _fmt in _native.Frames(_path("path", path), _text("raw", raw, optional=True)):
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

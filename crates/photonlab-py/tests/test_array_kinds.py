"""Every function taking a numpy array, on every kind of array a user may hand it: empty, one
line, NaN or infinite, big-endian, bool or object, too many dimensions, non-contiguous.

The rule (docs/python.md, "Arrays"): an array the function cannot take is refused with
``photonlab.Error`` (a ``ValueError``) naming the argument, never another exception or a Rust
panic; big-endian and non-contiguous arrays are converted and give the bits of the
native-endian contiguous copy, in the same dtype."""

import os
import tempfile

import numpy as np
import pytest

import photonlab
import photonlab.dask as pdask
from photonlab import flutter, nuc

from conftest import ASSETS

# NUC frames: uint16 with texture along both axes.
FRAME = ((np.arange(48 * 40, dtype=np.uint32).reshape(48, 40) * 37) % 4001).astype(np.uint16)
# FLIR-like counts for temperatures.
COUNTS = FRAME + np.uint16(16000)
# Flutter-shutter landscapes: wide enough along the blur for the Agrawal code at v = 1.
IMAGE = np.random.default_rng(0).uniform(0, 200, (64, 256)).round().astype(np.float32)
STACK = np.stack([FRAME + np.uint16(k) for k in range(4)])
# A coded acquisition, for the velocity estimator (a landscape carries no velocity to read).
CODED = flutter.simulate(
    photonlab.io.read(ASSETS / "images" / "camera.png")[:64, :400].astype(np.float32),
    "agrawal", velocity=1.3, snr=1000.0, seed=1).acquired

_CAL = None


def calibration():
    global _CAL
    if _CAL is None:
        _CAL = photonlab.io.read(ASSETS / "infrared" / "flir_t420.fff").metadata["camera"][
            "calibration"]
    return _CAL


_OUT = tempfile.mkdtemp(prefix="photonlab-array-kinds-")


def _write_read(a):
    path = os.path.join(_OUT, "x.tiff")
    photonlab.io.write(path, a)
    return photonlab.io.read(path)


def _push(a):
    v = nuc.VideoCorrector(window=1)
    return v.push(a) + v.push(a) + v.finish()


def _sync(lazy):
    return lazy.compute(scheduler="synchronous")


# (id, the argument's name, the base array, the call). The base is what each kind is made
# from; the call returns something comparable (arrays, reports, numbers).
FUNCTIONS = [
    ("nuc.mire", "frame", FRAME, lambda a: nuc.mire(a)),
    ("nuc.admire", "frame", FRAME, lambda a: nuc.admire(a, s=1.0)),
    ("nuc.tvline", "frame", FRAME, lambda a: nuc.tvline(a)),
    ("nuc.colstats", "frame", FRAME, lambda a: nuc.colstats(a)),
    ("nuc.estimate_noise", "frame", FRAME, lambda a: nuc.estimate_noise(a)),
    ("nuc.stripe_index", "frame", FRAME, lambda a: nuc.stripe_index(a)),
    ("nuc.line_coherence", "frame", FRAME, lambda a: nuc.line_coherence(a)),
    ("nuc.tv_line", "frame", FRAME, lambda a: nuc.tv_line(a)),
    ("nuc.simulate_nu", "clean", FRAME, lambda a: nuc.simulate_nu(a, seed=1)),
    ("nuc.denoise_dct", "image", FRAME, lambda a: nuc.denoise_dct(a, 5.0)),
    ("nuc.VideoCorrector.push", "frame", FRAME, _push),
    ("nuc.mire(calibration)", "frame", COUNTS,
     lambda a: nuc.mire(a, calibration=calibration())),
    ("ir.temperature", "counts", COUNTS, lambda a: photonlab.ir.temperature(a, calibration())),
    ("io.write", "array", FRAME, _write_read),
    ("flutter.simulate", "image", IMAGE, lambda a: flutter.simulate(a, "agrawal", seed=0)),
    ("flutter.estimate_velocity", "image", CODED,
     lambda a: flutter.estimate_velocity(a, "agrawal")),
    ("flutter.deblur", "image", IMAGE, lambda a: flutter.deblur(a, "agrawal", velocity=1.0)),
    ("flutter.metrics", "reference", IMAGE, lambda a: flutter.metrics(a, a)),
    ("flutter.snapshot_sweep", "image", IMAGE,
     lambda a: flutter.snapshot_sweep(a, points=2, seed=0)),
    ("dask.simulate_sweep", "image", IMAGE,
     lambda a: pdask.simulate_sweep(a, as_frame=False, scheduler="synchronous")),
    ("nuc.correct_video", "stack", STACK, lambda a: nuc.correct_video(a, window=1)),
    ("dask.mire", "stack", STACK, lambda a: _sync(pdask.mire(a))),
    ("dask.admire", "stack", STACK, lambda a: _sync(pdask.admire(a, s=1.0))),
    ("dask.correct_video", "stack", STACK, lambda a: _sync(pdask.correct_video(a, window=1))),
]
IDS = [f[0] for f in FUNCTIONS]


def _refused(call, a, name):
    """Asserts that ``call(a)`` raises photonlab.Error naming the argument; returns the
    message."""
    with pytest.raises(photonlab.Error) as e:
        call(a)
    msg = str(e.value)
    assert f"invalid {name}" in msg, msg
    return msg


def _same(a, b):
    """Equal results: arrays of the same shape, dtype and bits (NaN equal to NaN), reports
    with the same fields."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        assert a.shape == b.shape and a.dtype == b.dtype, (a.shape, a.dtype, b.shape, b.dtype)
        assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f")
    elif hasattr(a, "keys"):
        assert sorted(a.keys()) == sorted(b.keys())
        for k in a.keys():
            _same(a[k], b[k])
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b)
        for x, y in zip(a, b):
            _same(x, y)
    elif isinstance(a, float) and np.isnan(a):
        assert isinstance(b, float) and np.isnan(b)
    else:
        assert a == b, (a, b)


def _frame_shape(base, h, w):
    """``base``'s shape with H x W replaced (frames first for a stack)."""
    return base.shape[:-2] + (h, w)


@pytest.mark.parametrize("fid,name,base,call", FUNCTIONS, ids=IDS)
@pytest.mark.parametrize("hw", [(0, 0), (0, 40), (48, 0)], ids=["0x0", "0xN", "Nx0"])
def test_empty_arrays_are_refused_naming_the_argument(fid, name, base, call, hw):
    _refused(call, np.zeros(_frame_shape(base, *hw), base.dtype), name)


@pytest.mark.parametrize("fid,name,base,call", FUNCTIONS, ids=IDS)
def test_a_stack_of_no_frames_gives_an_empty_stack(fid, name, base, call):
    if base.ndim != 3:
        pytest.skip("not a stack")
    out = call(base[:0])
    assert out.shape == base[:0].shape and out.dtype == base.dtype


@pytest.mark.parametrize("fid,name,base,call", FUNCTIONS, ids=IDS)
@pytest.mark.parametrize("line", ["1xN", "Nx1"])
def test_one_line_arrays_are_corrected_or_refused(fid, name, base, call, line):
    h, w = base.shape[-2:]
    a = base[..., :1, :] if line == "1xN" else base[..., :, :1]
    a = np.ascontiguousarray(a)
    try:
        call(a)
    except photonlab.Error as e:
        # The library's reason: too few lines for the axis, too short for the blur.
        msg = str(e)
        assert f"invalid {name}" in msg or "image" in msg, msg


@pytest.mark.parametrize("fid,name,base,call", FUNCTIONS, ids=IDS)
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf], ids=["nan", "inf", "-inf"])
@pytest.mark.parametrize("filled", [True, False], ids=["filled", "one-sample"])
def test_non_finite_samples_are_refused_naming_the_argument(fid, name, base, call, bad,
                                                            filled):
    a = base.astype(np.float32)
    if filled:
        a[...] = bad
    else:
        a[(0,) * (a.ndim - 2) + (3, 4)] = bad
    if fid == "ir.temperature":
        if filled:
            # No pixel has a temperature: refused, as every all-undefined frame is.
            with pytest.raises(photonlab.Error, match="no pixel has a temperature"):
                call(a)
            return
        # Counts whose temperature is undefined give NaN there, counted.
        t, info = call(a)
        assert np.isnan(t[3, 4]) and info.undefined_pixels >= 1
        assert not np.isnan(t).all()
        return
    if fid == "io.write":
        # A float TIFF holds any float: written as given.
        back = call(a)
        assert np.array_equal(back, a, equal_nan=True)
        return
    msg = _refused(call, a, name)
    assert ("NaN" if np.isnan(bad) else "inf") in msg, msg


@pytest.mark.parametrize("fid,name,base,call", FUNCTIONS, ids=IDS)
@pytest.mark.parametrize("kind", ["u2", "f4", "f8"])
def test_big_endian_arrays_give_the_native_result(fid, name, base, call, kind):
    a = base.astype(kind)
    swapped = a.astype(a.dtype.newbyteorder("S"))
    assert not swapped.dtype.isnative
    _same(call(swapped), call(a))


@pytest.mark.parametrize("fid,name,base,call", FUNCTIONS, ids=IDS)
@pytest.mark.parametrize("dtype", [bool, object, np.int32, np.int64, np.float16, np.complex64],
                         ids=["bool", "object", "int32", "int64", "float16", "complex64"])
def test_other_dtypes_are_refused_naming_the_argument(fid, name, base, call, dtype):
    msg = _refused(call, base.astype(dtype), name)
    assert "uint8, uint16, float32 or float64" in msg, msg


@pytest.mark.parametrize("fid,name,base,call", FUNCTIONS, ids=IDS)
@pytest.mark.parametrize("extra", [1, 2], ids=["one-more", "two-more"])
def test_too_many_dimensions_are_refused_naming_the_argument(fid, name, base, call, extra):
    # A frame may be H x W x C, a stack frames x H x W x C: one more (with a single channel
    # plane of one sample) and two more are refused.
    a = base.reshape(base.shape + (1,) * (extra + 1))
    _refused(call, a, name)


@pytest.mark.parametrize("fid,name,base,call", FUNCTIONS, ids=IDS)
def test_one_dimension_is_refused_naming_the_argument(fid, name, base, call):
    _refused(call, base.ravel(), name)


def _strided(base):
    # Every other sample of an array twice the size (and every other frame of a stack).
    big = np.repeat(np.repeat(base, 2, axis=-2), 2, axis=-1)
    if base.ndim == 3:
        big = np.repeat(big, 2, axis=0)[::2]
    return big[..., ::2, ::2]


def _transposed(base):
    return np.swapaxes(np.ascontiguousarray(np.swapaxes(base, -1, -2)), -1, -2)


@pytest.mark.parametrize("fid,name,base,call", FUNCTIONS, ids=IDS)
@pytest.mark.parametrize("layout", [_strided, _transposed, np.asfortranarray],
                         ids=["strided", "transposed", "fortran"])
def test_non_contiguous_arrays_give_the_contiguous_result(fid, name, base, call, layout):
    a = layout(base)
    assert not a.flags.c_contiguous
    assert np.array_equal(a, base)
    _same(call(a), call(np.ascontiguousarray(base)))


@pytest.mark.parametrize("fid,name,base,call", FUNCTIONS, ids=IDS)
def test_the_dtype_is_kept(fid, name, base, call):
    # A correction returns its input's dtype (the native one for a byte-swapped input).
    corrections = ("nuc.mire", "nuc.admire", "nuc.tvline", "nuc.colstats", "nuc.denoise_dct",
                   "nuc.simulate_nu", "nuc.VideoCorrector.push", "nuc.correct_video",
                   "dask.mire", "dask.admire", "dask.correct_video")
    if fid not in corrections:
        pytest.skip("not a correction returning its input's dtype")

    def first(out):
        out = out[0] if isinstance(out, tuple) else out
        return np.asarray(out)

    for dtype in (np.uint8, np.uint16, np.float32, np.float64):
        a = (base % 200).astype(dtype)
        out = first(call(a))
        assert out.dtype == dtype, (fid, out.dtype)
        swapped = first(call(a.astype(a.dtype.newbyteorder("S"))))
        _same(swapped, out)


@pytest.mark.parametrize("frames", [1, 3])
def test_a_stack_shorter_than_the_window_is_corrected_by_dask(frames):
    stack = STACK[:frames]
    lazy = pdask.correct_video(stack, window=8)
    _same(_sync(lazy), nuc.correct_video(stack, window=8))

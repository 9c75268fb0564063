"""FLIR `.csq` (JPEG-LS frames) and `.seq` from Python: exact counts on every frame, `frames=`
as the CLI's `--frames`, each frame's own calibration and temperatures equal to the same frame
read as `.fff`, the lazy Dask stack against the eager one, and bad or cut files named by frame.
The sequences are written into a temporary directory by the native test writer."""

import os
import pickle
import subprocess

import numpy as np
import pytest

import photonlab
from photonlab import _native, ir
from photonlab.io import Sequence

from conftest import ASSETS, _cli_path

H, W, N = 23, 37, 7
RAW_JPEG_LS = "jpeg_ls"  # the library's serde name of RawEncoding::JpegLs


def _calibration():
    return photonlab.io.read(ASSETS / "infrared" / "flir_t420.fff").metadata["camera"][
        "calibration"]


def _scenes():
    """Near-constant, full-range, ramp and noisy frames (JPEG-LS run and regular modes)."""
    rng = np.random.default_rng(3)
    out = np.empty((N, H, W), np.uint16)
    out[0] = 17000
    out[1] = 17000 + (rng.random((H, W)) < 0.02)
    out[2] = rng.integers(0, 65536, (H, W), dtype=np.uint16)
    out[3] = (np.arange(H * W).reshape(H, W) * 97) % 65536
    out[4] = np.where(np.arange(W)[None, :] % 2, 65535, 0)
    for k in (5, 6):
        out[k] = np.clip(18000 + 300 * rng.standard_normal((H, W)), 0, 65535)
    return out


def _calibrations(n=N):
    base = _calibration()
    cals = []
    for k in range(n):
        c = dict(base)
        c["planck_o"] = base["planck_o"] + 25.0 * k
        c["emissivity"] = 0.9 + 0.01 * k
        cals.append(c)
    return cals


@pytest.fixture(scope="module")
def scenes():
    return _scenes()


@pytest.fixture(scope="module")
def csq(scenes, tmp_path_factory):
    path = tmp_path_factory.mktemp("csq") / "scenes.csq"
    _native._write_test_sequence(str(path), list(scenes), _calibrations(), "jpegls")
    return path


def test_counts_round_trip_on_every_frame(csq, scenes):
    with Sequence(csq) as seq:
        assert len(seq) == N and seq.shape == (N, H, W) and seq.dtype == np.uint16
        for k in range(N):
            f = seq[k]
            assert f.dtype == np.uint16 and np.array_equal(f, scenes[k]), k
            assert f.metadata["frame_index"] == k
            assert f.metadata["raw_encoding"] == RAW_JPEG_LS
        assert np.array_equal(seq[-1], scenes[-1])
        whole = seq.read()
        assert whole.dtype == np.uint16 and np.array_equal(whole, scenes)
        assert np.array_equal(seq[1:6:2], scenes[1:6:2])
        assert np.array_equal(seq[5:100], scenes[5:])
        assert seq[4:2].shape == (0, H, W)
        assert seq.end_error is None
    got = list(photonlab.io.frames(csq))
    assert len(got) == N and all(np.array_equal(g, s) for g, s in zip(got, scenes))
    assert [g.metadata["frame_index"] for g in got] == list(range(N))


def test_read_takes_one_frame_with_page_as_a_multi_page_tiff(csq, scenes, tmp_path):
    f = photonlab.io.read(csq, page=3)
    assert np.array_equal(f, scenes[3]) and f.metadata["frame_index"] == 3
    with pytest.raises(photonlab.Error, match=r"FLIR sequence \(7 frames\).*page="):
        photonlab.io.read(csq)
    with pytest.raises(photonlab.Error, match="holds 7 frames"):
        photonlab.io.read(csq, page=7)
    one = tmp_path / "one.csq"
    _native._write_test_sequence(str(one), [scenes[2]], _calibrations(1), "jpegls")
    assert np.array_equal(photonlab.io.read(one), scenes[2])
    # The same frames as a .seq (uncompressed records) read the same.
    seq = tmp_path / "scenes.seq"
    _native._write_test_sequence(str(seq), list(scenes), _calibrations(), "u16le")
    assert np.array_equal(photonlab.io.read(seq, page=5), scenes[5])
    assert np.array_equal(Sequence(seq).read(), scenes)


SELECTIONS = [
    ("2:6", slice(2, 6)),
    ("1::3", slice(1, None, 3)),
    ("4", slice(4, 5)),
    (":3", slice(0, 3)),
    ("5:", slice(5, None)),
    (slice(2, 6, 2), slice(2, 6, 2)),
    (slice(None, None, 2), slice(None, None, 2)),
    (range(1, 7, 3), slice(1, 7, 3)),
    (3, slice(3, 4)),
    (np.int64(6), slice(6, 7)),
]


@pytest.mark.parametrize("frames,same", SELECTIONS, ids=[repr(s[0]) for s in SELECTIONS])
def test_frames_select_what_python_slicing_selects(csq, scenes, frames, same):
    want = scenes[same]
    seq = Sequence(csq)
    assert np.array_equal(seq.read(frames=frames), want)
    assert seq.indices(frames) == list(range(N))[same]
    got = list(photonlab.io.frames(csq, frames=frames))
    assert len(got) == len(want) and all(np.array_equal(g, w) for g, w in zip(got, want))
    assert [g.metadata["frame_index"] for g in got] == list(range(N))[same]
    assert [i["index"] for i in seq.frame_info(frames)] == list(range(N))[same]


def _cli_supports_frames():
    exe = _cli_path()
    if not exe.is_file():
        return None
    p = subprocess.run([str(exe), "ir", "info", "--help"], capture_output=True, check=False)
    return exe if b"--frames" in p.stdout else None


def test_frames_select_the_same_frames_as_the_cli(csq):
    exe = _cli_supports_frames()
    if exe is None:
        pytest.skip("the photonlab binary at PHOTONLAB_BIN has no `ir info --frames`")
    import json
    seq = Sequence(csq)
    for text, same in [("2:6", slice(2, 6)), ("1::3", slice(1, None, 3)), ("4", slice(4, 5)),
                       ("5:", slice(5, None))]:
        p = subprocess.run([str(exe), "ir", "info", "--input", str(csq), "--frames", text,
                            "--json"], capture_output=True, check=False)
        assert p.returncode == 0, p.stderr.decode()
        listed = json.loads(p.stdout)["frames_info"]
        assert [f["index"] for f in listed] == seq.indices(text) == list(range(N))[same]
        # The same keys and values, the calibration given for every frame in Python.
        for cli_frame, py_frame in zip(listed, seq.frame_info(same)):
            assert {k: v for k, v in py_frame.items() if k != "calibration"} == \
                {k: v for k, v in cli_frame.items() if k != "calibration"}
            assert py_frame["calibration"] is not None
    p = subprocess.run([str(exe), "ir", "info", "--input", str(csq), "--frames", "0:99"],
                       capture_output=True, check=False)
    assert p.returncode == 2
    with pytest.raises(photonlab.Error) as e:
        seq.read(frames="0:99")
    assert "the sequence holds 7 frames (0 to 6)" in p.stderr.decode()
    assert "the sequence holds 7 frames (0 to 6)" in str(e.value)


@pytest.mark.parametrize("frames,message", [
    ("9:4", "stop must be after the start"),
    ("0:99", "holds 7 frames"),
    ("7", "holds 7 frames"),
    ("-1:", "not a whole number"),
    (slice(-1, None), "not a whole number"),
    (slice(2, 2), "stop must be after the start"),
    ("0:4:0", "step must be at least 1"),
    ("a:b", "not a whole number"),
    ("1:2:3:4", "too many"),
])
def test_bad_ranges_raise_the_library_message_naming_frames(csq, frames, message):
    seq = Sequence(csq)
    for call in (lambda: seq.read(frames=frames), lambda: list(photonlab.io.frames(
            csq, frames=frames)), lambda: seq.frame_info(frames),
            lambda: photonlab.dask.read_stack(csq, frames=frames),
            lambda: ir.temperature_frames(csq, frames=frames)):
        with pytest.raises(photonlab.Error, match="frames") as e:
            call()
        assert message in str(e.value), str(e.value)


def test_frames_of_the_wrong_type_are_a_type_error(csq):
    for bad in (1.5, True, [1, 2], slice(0.5, 2)):
        with pytest.raises(TypeError, match="frames"):
            Sequence(csq).read(frames=bad)


def test_frames_on_other_streams_use_the_same_rules(tmp_path):
    d = tmp_path / "pngs"
    d.mkdir()
    for k in range(4):
        photonlab.io.write(str(d / f"f{k}.png"), np.full((3, 5), k, np.uint8))
    assert [int(f[0, 0]) for f in photonlab.io.frames(d, frames="1::2")] == [1, 3]
    assert [int(f[0, 0]) for f in photonlab.io.frames(d, frames=slice(None, 2))] == [0, 1]
    with pytest.raises(photonlab.Error, match="frames.*holds 4 frames"):
        list(photonlab.io.frames(d, frames="2:9"))


def test_each_frame_has_its_own_calibration_and_temperatures_equal_the_fff(csq, scenes,
                                                                          tmp_path):
    cals = _calibrations()
    seq = Sequence(csq)
    info = seq.frame_info()
    assert [i["calibration"]["planck_o"] for i in info] == [c["planck_o"] for c in cals]
    assert seq.metadata(3)["calibration"] == info[3]["calibration"]
    assert seq[3].metadata["camera"]["calibration"] == info[3]["calibration"]
    t, infos = ir.temperature_frames(csq, unit="K", reflected_temperature=21.5)
    assert t.dtype == np.float32 and t.shape == (N, H, W)
    assert [r.index for r in infos] == list(range(N))
    for k in range(N):
        fff = tmp_path / f"frame{k}.fff"
        _native._write_test_sequence(str(fff), [scenes[k]], [cals[k]], "u16le")
        img = photonlab.io.read(fff)
        assert np.array_equal(img, scenes[k])
        want, rep = ir.temperature(img, img.metadata["camera"]["calibration"], unit="K",
                                   reflected_temperature=21.5)
        assert t[k].tobytes() == want.tobytes(), k
        assert infos[k].parameters == rep.parameters
    # Different calibrations give different temperatures for the same counts.
    assert infos[0].parameters != infos[1].parameters
    sub, _ = ir.temperature_frames(seq, frames="2:5", unit="K", reflected_temperature=21.5)
    assert sub.tobytes() == t[2:5].tobytes()
    assert seq.temperature("2:5", unit="K", reflected_temperature=21.5).tobytes() == \
        t[2:5].tobytes()


def test_a_truncated_csq_gives_the_complete_frames_then_names_the_cut_one(csq, scenes,
                                                                         tmp_path):
    data = csq.read_bytes()
    cut = tmp_path / "cut.csq"
    # Cut inside the last frame.
    cut.write_bytes(data[:len(data) - 40])
    seq = Sequence(cut)
    assert len(seq) == N - 1
    assert "frame 6 (counted from 0)" in seq.end_error
    got = []
    with pytest.raises(photonlab.Error, match=r"frame 6 \(counted from 0\)"):
        for f in photonlab.io.frames(cut):
            got.append(f)
    assert len(got) == N - 1 and all(np.array_equal(g, s) for g, s in zip(got, scenes))
    with pytest.raises(photonlab.Error, match=r"frame 6 \(counted from 0\)"):
        seq.read()
    # A range that stops before the cut reads normally, eagerly and lazily.
    assert np.array_equal(seq.read(frames=":6"), scenes[:6])
    with pytest.raises(photonlab.Error, match=r"frame 6 \(counted from 0\).*frames=':6'"):
        photonlab.dask.read_stack(cut)
    assert np.array_equal(photonlab.dask.read_stack(cut, 4, frames=":6").compute(), scenes[:6])


def test_decoding_releases_the_gil(tmp_path, assert_gil_released):
    t420 = photonlab.io.read(ASSETS / "infrared" / "flir_t420.fff")
    path = tmp_path / "long.csq"
    _native._write_test_sequence(str(path), [t420] * 60, [_calibration()] * 60, "jpegls")
    seq = Sequence(path)
    out = assert_gil_released(lambda: seq.read())
    assert out.shape == (60, 240, 320) and np.array_equal(out[59], t420)


def test_a_sequence_pickles_as_its_path(csq, scenes):
    seq = pickle.loads(pickle.dumps(Sequence(csq)))
    assert np.array_equal(seq[2], scenes[2])
    native = pickle.loads(pickle.dumps(_native.Sequence(str(csq))))
    assert len(native) == N


# ---- Dask -------------------------------------------------------------------------------

da = pytest.importorskip("dask.array", reason="photonlab[test] installs dask")
import dask  # noqa: E402
import photonlab.dask  # noqa: E402,F401


@pytest.mark.parametrize("nframes", [1, 3, 4, -1])
def test_read_stack_equals_the_eager_stack_whatever_the_chunks(csq, scenes, nframes):
    x = photonlab.dask.read_stack(csq, nframes)
    assert isinstance(x, da.Array) and x.dtype == np.uint16 and x.shape == (N, H, W)
    size = N if nframes == -1 else nframes
    assert x.chunks[0] == tuple(min(size, N - i) for i in range(0, N, size))
    with dask.config.set(scheduler="threads"):
        assert np.array_equal(x.compute(), scenes)
    with dask.config.set(scheduler="synchronous"):
        assert np.array_equal(x[2:5].compute(), scenes[2:5])
    # One task per chunk, each reading its own frames.
    assert len(dict(x.__dask_graph__())) == len(x.chunks[0])
    # The same graph name for the same file and arguments (deterministic).
    assert photonlab.dask.read_stack(csq, nframes).name == x.name


def test_read_stack_with_frames_and_temperatures(csq, scenes):
    x = photonlab.dask.read_stack(csq, 2, frames="1::2")
    assert x.chunks[0] == (2, 1)
    with dask.config.set(scheduler="threads"):
        assert np.array_equal(x.compute(), scenes[1::2])
    t = photonlab.dask.read_stack(csq, 3, temperature=True, unit="F", emissivity=0.8)
    assert t.dtype == np.float32
    want, _ = ir.temperature_frames(csq, unit="F", emissivity=0.8)
    with dask.config.set(scheduler="threads"):
        assert t.compute().tobytes() == want.tobytes()
    with pytest.raises(TypeError):
        photonlab.dask.read_stack(csq, temperature=True, emisivity=0.8)
    with pytest.raises(photonlab.Error, match="nframes"):
        photonlab.dask.read_stack(csq, 0)


def test_read_stack_of_a_multi_page_tiff(cli, tmp_path):
    stack = (np.arange(5 * 16 * 24).reshape(5, 16, 24) * 97 % 4000).astype(np.uint16)
    raw = tmp_path / "s.raw"
    raw.write_bytes(stack.astype("<u2").tobytes())
    # s = 0 and W = 0: the identity, written as a multi-page TIFF by the CLI.
    cli("nuc", "video", "--input", raw, "--raw", "24x16:u16le", "--out", tmp_path / "o.tiff",
        "--window", "0", "--s", "0", "--json")
    x = photonlab.dask.read_stack(tmp_path / "o.tiff", 2, frames="1:")
    assert x.dtype == np.uint16 and x.chunks[0] == (2, 2)
    with dask.config.set(scheduler="threads"):
        assert x.compute().tobytes() == stack[1:].tobytes()
    with pytest.raises(photonlab.Error, match="holds 5 frames"):
        photonlab.dask.read_stack(tmp_path / "o.tiff", frames="0:6")
    with pytest.raises(photonlab.Error, match="calibration"):
        photonlab.dask.read_stack(tmp_path / "o.tiff", temperature=True)


def test_temperature_file_writes_the_frames_of_a_range_as_the_eager_stack(csq, tmp_path):
    out = tmp_path / "t.tiff"
    r = ir.temperature_file(csq, out, frames="1::2", unit="K")
    assert r.frames == 3
    want, _ = ir.temperature_frames(csq, frames="1::2", unit="K")
    pages = np.stack(list(photonlab.io.frames(out)))
    assert pages.dtype == np.float32 and pages.tobytes() == want.tobytes()
    with pytest.raises(photonlab.Error, match="holds 7 frames"):
        ir.temperature_file(csq, tmp_path / "u.tiff", frames="5:9")
    assert not (tmp_path / "u.tiff").exists()

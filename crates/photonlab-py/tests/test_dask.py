"""photonlab.dask on a real dask.distributed LocalCluster (2 worker processes, 1 thread each)
with Zarr stores as input and output, byte for byte against the single-process results and
`photonlab nuc video`, whatever the chunking."""

import numpy as np
import pytest

import photonlab
import photonlab.dask  # noqa: F401
from photonlab import nuc

da = pytest.importorskip("dask.array", reason="photonlab[test] installs dask")  # noqa: F841
import dask  # noqa: E402
import dask.array as da  # noqa: E402,F811
import zarr  # noqa: E402,F401
from distributed import Client, LocalCluster  # noqa: E402

from conftest import ir_sequence  # noqa: E402

FRAMES, H, W = 200, 512, 640
WINDOW = 8


@pytest.fixture(scope="module")
def client():
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                           dashboard_address=None)
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


@pytest.fixture(scope="module")
def stack():
    return ir_sequence(FRAMES, H, W, cut=130, seed=1)


@pytest.fixture(scope="module")
def zarr_in(stack, tmp_path_factory):
    path = str(tmp_path_factory.mktemp("zarr") / "in.zarr")
    # Written in this process (not shipped to the cluster as a 125 MiB graph).
    with dask.config.set(scheduler="synchronous"):
        da.from_array(stack, chunks=(25, H, W)).to_zarr(path)
    return path


@pytest.fixture(scope="module")
def single(stack):
    return nuc.correct_video(stack, window=WINDOW, s="fixed")


def test_correct_video_equals_single_process_and_cli(client, cli, stack, zarr_in, single,
                                                      tmp_path):
    x = da.from_zarr(zarr_in)
    assert x.dtype == np.uint16 and x.numblocks[0] == 8
    y = photonlab.dask.correct_video(x, window=WINDOW, s="fixed")
    assert isinstance(y, da.Array) and y.dtype == np.uint16 and y.chunks == x.chunks
    out_path = str(tmp_path / "out.zarr")
    y.to_zarr(out_path)  # computed on the cluster
    got = np.asarray(da.from_zarr(out_path))
    assert got.tobytes() == single.tobytes()
    # The CLI on the same frames (raw stream in, raw frames out).
    raw = tmp_path / "in.raw"
    raw.write_bytes(stack.astype("<u2").tobytes())
    cli("nuc", "video", "--input", raw, "--raw", f"{W}x{H}:u16le", "--out", tmp_path / "cli",
        "--frame-ext", "raw", "--window", str(WINDOW), "--s", "fixed", "--json")
    files = sorted((tmp_path / "cli").glob("*.raw"))
    assert len(files) == FRAMES
    cli_bytes = b"".join(p.read_bytes() for p in files)
    assert got.astype("<u2").tobytes() == cli_bytes


@pytest.fixture(scope="module")
def short(stack):
    # 70 frames across the scene cut at 130 (a smaller crop keeps the test quick).
    part = np.ascontiguousarray(stack[90:160, :192, :256])
    return part, nuc.correct_video(part, window=WINDOW, s="fixed")


@pytest.mark.parametrize("chunks", [(WINDOW, 20, 13, 29), 16, 3, 70])
def test_correct_video_is_chunking_independent(client, short, chunks):
    part, ref = short
    x = da.from_array(part, chunks=(5, 192, 256)).rechunk({0: chunks})
    got = photonlab.dask.correct_video(x, window=WINDOW, s="fixed").compute()
    assert got.dtype == np.uint16 and got.tobytes() == ref.tobytes()


def test_causal_and_auto_on_a_short_stack(client, stack):
    part = stack[:40, :128, :160]
    for causal, s in ((True, "auto"), (False, "2")):
        ref = nuc.correct_video(part, window=4, causal=causal, s=s)
        got = photonlab.dask.correct_video(da.from_array(part, chunks=(7, 128, 160)), window=4,
                                           causal=causal, s=s).compute()
        assert got.tobytes() == ref.tobytes()


def test_mire_and_admire_per_frame(client, stack):
    part = stack[:12, :128, :160]
    x = da.from_array(part, chunks=(5, 64, 160))  # spatial chunks are merged
    got = photonlab.dask.mire(x, s="auto").compute()
    ref = np.stack([nuc.mire(f)[0] for f in part])
    assert got.dtype == np.uint16 and got.tobytes() == ref.tobytes()
    got = photonlab.dask.admire(x.astype(np.float32), denoise=False).compute()
    ref = np.stack([nuc.admire(f.astype(np.float32), denoise=False)[0] for f in part])
    assert got.dtype == np.float32 and got.tobytes() == ref.tobytes()


def test_mire_with_a_calibration_gives_the_temperatures_not_their_integer_part(assets):
    # The output dtype is the function's: float32 temperatures from uint16 counts (the input's
    # dtype forced onto them would keep 25 of 25.37 °C).
    img = photonlab.io.read(assets / "infrared" / "flir_t420.fff")
    counts, cal = np.asarray(img), img.metadata["camera"]["calibration"]
    seq = np.stack([counts, counts[::-1].copy()])
    lazy = photonlab.dask.mire(da.from_array(seq, chunks=(1,) + counts.shape), calibration=cal,
                               emissivity=0.9)
    assert lazy.dtype == np.float32
    got = lazy.compute(scheduler="synchronous")
    ref = np.stack([nuc.mire(f, calibration=cal, emissivity=0.9)[0] for f in seq])
    assert got.dtype == np.float32 and got.tobytes() == ref.tobytes()
    assert np.any(got != np.round(got))


def test_bad_keywords_raise_when_the_graph_is_built_naming_themselves():
    x = da.from_array(np.zeros((4, 16, 16), np.uint16), chunks=(2, 16, 16))
    with pytest.raises(TypeError, match="invalid axis: 3"):
        photonlab.dask.mire(x, axis=3)
    with pytest.raises(photonlab.Error, match="axis"):
        photonlab.dask.admire(x, axis="diagonal")
    with pytest.raises(photonlab.Error, match="invalid threads: -1"):
        photonlab.dask.mire(x, threads=-1)
    with pytest.raises(TypeError, match="invalid axis: 3"):
        photonlab.dask.correct_video(x, axis=3)


def test_simulate_sweep_names_bad_seeds_and_velocities():
    img = np.full((32, 256), 50.0, np.float32)
    with pytest.raises(TypeError, match=r"invalid seeds: 2\.7: use a whole number"):
        photonlab.dask.simulate_sweep(img, seeds=[0, 2.7], scheduler="synchronous")
    with pytest.raises(photonlab.Error, match="invalid seeds: -1"):
        photonlab.dask.simulate_sweep(img, seeds=[-1], scheduler="synchronous")
    with pytest.raises(TypeError, match="invalid velocities: '1'"):
        photonlab.dask.simulate_sweep(img, velocities=["1"], scheduler="synchronous")
    rows = photonlab.dask.simulate_sweep(img, seeds=[np.int64(3)], as_frame=False,
                                         scheduler="synchronous")
    assert rows[0]["seed"] == 3 and type(rows[0]["seed"]) is int


def test_simulate_sweep_equals_sequential_runs(client, assets):
    cam = np.asarray(photonlab.io.read(assets / "images" / "camera.png"))[:64, :320]
    codes, velocities, seeds = ["agrawal", "random"], [0.7, 1.3], [0, 1]
    table = photonlab.dask.simulate_sweep(cam, codes=codes, velocities=velocities, seeds=seeds,
                                          snr=50, as_frame=False)
    assert len(table) == 8
    i = 0
    for c in codes:
        for v in velocities:
            for s in seeds:
                ref = photonlab.simulate(cam, c, velocity=v, seed=s, snr=50)
                row = table[i]
                assert (row["code"], row["velocity"], row["seed"]) == (c, v, s)
                for k in ("rmse", "psnr", "rmse_ci", "psnr_ci", "predicted_rmse", "noise_rmse",
                          "bias_rmse", "margin", "interior"):
                    assert row[k] == ref[k], k
                i += 1
    try:
        import pandas  # noqa: F401
    except ImportError:
        return
    df = photonlab.dask.simulate_sweep(cam, codes=codes, velocities=velocities, seeds=seeds,
                                       snr=50)
    assert list(df["rmse"]) == [r["rmse"] for r in table]


def test_read_stack_of_a_csq_on_the_cluster(client, tmp_path):
    # One cluster per test session: the tasks reopen the file by path in each worker process.
    from photonlab import _native, ir
    from conftest import ASSETS
    img = photonlab.io.read(ASSETS / "infrared" / "flir_t420.fff")
    cal = img.metadata["camera"]["calibration"]
    stack = np.stack([np.roll(np.asarray(img), 7 * k, axis=1) for k in range(5)])
    path = str(tmp_path / "five.csq")
    _native._write_test_sequence(path, list(stack), [cal] * 5, "jpegls")
    x = photonlab.dask.read_stack(path, 2)
    assert np.array_equal(client.compute(x).result(), stack)
    t = photonlab.dask.read_stack(path, 3, temperature=True)
    want, _ = ir.temperature_frames(path)
    assert client.compute(t).result().tobytes() == want.tobytes()

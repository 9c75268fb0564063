"""photonlab.nuc against the CLI (same bytes, same figures), dtype and layout rules, errors."""

import json

import numpy as np
import pytest

import photonlab
from photonlab import nuc

from conftest import ir_sequence


@pytest.fixture(scope="module")
def flir(assets):
    return photonlab.io.read(assets / "infrared" / "flir_t420.fff")


def test_mire_equals_cli_on_flir(cli, assets, flir, tmp_path):
    out, info = nuc.mire(flir)
    rep = cli("nuc", "mire", "--input", assets / "infrared" / "flir_t420.fff",
              "--out", tmp_path / "t.tiff", "--json")
    # docs/nuc/single-frame.md: s* = 1, TV-line 267998 -> 257826.
    assert info.s_star == rep["s_star"] == 1.0
    assert round(info.tv_before) == 267998 and round(info.tv_after) == 257826
    assert info.tv_after == rep["tv_after"] and info.tv_by_s == rep["tv_by_s"]
    written = photonlab.io.read(tmp_path / "t.tiff")
    assert out.dtype == np.uint16 == written.dtype
    assert out.tobytes() == np.asarray(written).tobytes()


def test_mire_rows_megawave_equals_cli(cli, assets, tmp_path):
    src = assets / "infrared" / "megawave_infrared.img"
    img = photonlab.io.read(src)
    out, info = nuc.mire(img, axis="rows")
    rep = cli("nuc", "mire", "--input", src, "--axis", "rows", "--out", tmp_path / "m.tiff",
              "--json")
    assert info.s_star == rep["s_star"] == 2.5  # docs/nuc/single-frame.md
    assert info.axis == "rows" and img.dtype == out.dtype == np.uint8
    written = np.asarray(photonlab.io.read(tmp_path / "m.tiff"))
    assert out.tobytes() == written.tobytes()
    # The float path equals the CLI's --float output.
    fout, _ = nuc.mire(np.asarray(img, dtype=np.float32), axis="rows")
    cli("nuc", "mire", "--input", src, "--axis", "rows", "--out", tmp_path / "f.tiff", "--float",
        "--json")
    assert fout.tobytes() == np.asarray(photonlab.io.read(tmp_path / "f.tiff")).tobytes()


@pytest.mark.parametrize("method,flags", [
    ("admire", []), ("tvline", []), ("colstats", []),
])
def test_other_corrections_equal_cli(cli, assets, flir, tmp_path, method, flags):
    fn = getattr(nuc, method)
    out, info = fn(flir)
    rep = cli("nuc", method, "--input", assets / "infrared" / "flir_t420.fff", *flags,
              "--out", tmp_path / "o.tiff", "--json")
    written = np.asarray(photonlab.io.read(tmp_path / "o.tiff"))
    assert out.tobytes() == written.tobytes()
    assert info.tv_before == pytest.approx(rep["tv_before"], rel=1e-12)
    if method == "admire":
        assert info.s_star == rep["s_star"] and info.sigma == rep["sigma"]
        assert info.tv_after == rep["tv_after"]
    else:
        # One library report (`baseline_reported`) behind both: the same fields, same values.
        assert dict(info) == rep


def test_rgb_hxwxc_equals_cli(cli, assets, tmp_path):
    rgb = photonlab.io.read(assets / "images" / "astronaut.png")
    assert rgb.shape == (512, 512, 3) and rgb.dtype == np.uint8
    out, info = nuc.mire(rgb, s=1.5)
    cli("nuc", "mire", "--input", assets / "images" / "astronaut.png", "--s", "1.5",
        "--out", tmp_path / "a.png", "--json")
    written = np.asarray(photonlab.io.read(tmp_path / "a.png"))
    assert out.shape == rgb.shape and out.dtype == np.uint8
    assert out.tobytes() == written.tobytes()


def test_simulate_nu_and_denoise_equal_cli(cli, assets, tmp_path):
    cam = photonlab.io.read(assets / "images" / "camera.png")
    corrupted, truth, info = nuc.simulate_nu(cam, strength=1.0, seed=1, noise=6.0)
    rep = cli("nuc", "simulate", "--input", assets / "images" / "camera.png", "--strength", "1",
              "--seed", "1", "--noise", "6", "--out", tmp_path / "nu.png", "--json")
    assert info.clipped == rep["clipped"]
    assert corrupted.tobytes() == np.asarray(photonlab.io.read(tmp_path / "nu.png")).tobytes()
    assert truth.tobytes() == np.asarray(cam).tobytes()
    assert not np.array_equal(corrupted, cam)

    den, dinfo = photonlab.denoise_dct(corrupted, 10.0)
    cli("denoise", "dct", "--sigma", "10", "--input", tmp_path / "nu.png",
        "--out", tmp_path / "d.png", "--json")
    assert den.tobytes() == np.asarray(photonlab.io.read(tmp_path / "d.png")).tobytes()
    assert dinfo.threshold == 30.0 and dinfo.sigma_estimated is False


@pytest.mark.parametrize("dtype", [np.uint8, np.uint16, np.float32, np.float64])
def test_dtype_is_kept(flir, dtype):
    f = np.asarray(flir)
    if dtype == np.uint8:
        f = (f // 64).astype(np.uint8)
    else:
        f = f.astype(dtype)
    for fn in (nuc.mire, nuc.admire, nuc.tvline, nuc.colstats):
        out, _ = fn(f)
        assert out.dtype == np.dtype(dtype) and out.shape == f.shape
        assert out.flags.owndata or out.base is not None
    out, _ = nuc.mire(f)
    if dtype == np.uint16:
        # 16-bit counts are never rescaled to 8 bits.
        assert out.max() > 255 and abs(int(out.mean()) - int(f.mean())) < 200
    if dtype in (np.float32, np.float64):
        # The float path equals the f32 computation.
        ref, _ = nuc.mire(f.astype(np.float32))
        np.testing.assert_array_equal(out.astype(np.float32), ref)


def test_strided_and_fortran_inputs(flir):
    f = np.asarray(flir)
    ref, _ = nuc.mire(f)
    fortran = np.asfortranarray(f)
    assert not fortran.flags.c_contiguous
    assert nuc.mire(fortran)[0].tobytes() == ref.tobytes()
    big = np.zeros((f.shape[0] * 2, f.shape[1] * 3), dtype=f.dtype)
    big[::2, ::3] = f
    view = big[::2, ::3]
    assert not view.flags.c_contiguous
    assert nuc.mire(view)[0].tobytes() == ref.tobytes()
    # A transposed view corrects the rows of the original along the other axis.
    t_out, _ = nuc.mire(f.T, axis="rows")
    np.testing.assert_array_equal(t_out, ref.T)
    # Nothing was written into the input.
    assert np.array_equal(view, f)


def test_threads_do_not_change_results(flir):
    a = nuc.mire(flir, threads=1)[0]
    b = nuc.mire(flir, threads=2)[0]
    c = nuc.admire(flir, threads=1)[0]
    d = nuc.admire(flir, threads=3)[0]
    assert a.tobytes() == b.tobytes() and c.tobytes() == d.tobytes()


def test_errors_are_value_errors_with_the_library_message(flir, tmp_path):
    assert issubclass(photonlab.Error, ValueError)
    with pytest.raises(photonlab.Error, match="axis"):
        nuc.mire(flir, axis="diagonal")
    with pytest.raises(ValueError, match="dtype"):
        nuc.mire(np.zeros((8, 8), dtype=np.int32))
    with pytest.raises(photonlab.Error, match="2-D"):
        nuc.mire(np.zeros(16, dtype=np.float32))
    with pytest.raises(photonlab.Error):
        nuc.mire(flir, s=5000)
    bad = np.asarray(flir).astype(np.float32)
    bad[3, 4] = np.nan
    with pytest.raises(photonlab.Error):
        nuc.mire(bad)
    with pytest.raises(photonlab.Error, match="at least 2"):
        nuc.mire(np.zeros((5, 1), dtype=np.float32))
    with pytest.raises(photonlab.Error, match="threads"):
        nuc.mire(flir, threads=0)
    with pytest.raises(photonlab.Error, match="window"):
        nuc.VideoCorrector(window=5000)
    with pytest.raises(FileNotFoundError):
        photonlab.io.read(tmp_path / "missing.png")
    with pytest.raises(OSError):
        photonlab.io.read(tmp_path / "missing.fff")
    (tmp_path / "junk.png").write_bytes(b"not a png")
    with pytest.raises(photonlab.Error):
        photonlab.io.read(tmp_path / "junk.png")


def test_gil_is_released(flir, assert_gil_released):
    # Another Python thread runs in the middle of a long native call.
    big = np.tile(np.asarray(flir), (3, 3))
    assert_gil_released(lambda: nuc.admire(big, threads=1))


def _video_cli(cli, stack, tmp_path, *flags):
    raw = tmp_path / "in.raw"
    raw.write_bytes(stack.astype("<u2").tobytes())
    outdir = tmp_path / "cli_out"
    h, w = stack.shape[1:]
    rep = cli("nuc", "video", "--input", raw, "--raw", f"{w}x{h}:u16le", "--out", outdir,
              "--frame-ext", "raw", *flags, "--json")
    files = sorted(outdir.glob("*.raw"))
    assert len(files) == stack.shape[0]
    return rep, np.stack([np.frombuffer(p.read_bytes(), dtype="<u2").reshape(h, w)
                          for p in files])


@pytest.mark.parametrize("window,causal,s", [(4, False, "fixed"), (3, True, "auto"),
                                             (0, False, "1.5"), (3, False, "tracked")])
def test_video_corrector_equals_correct_video_and_cli(cli, tmp_path, window, causal, s):
    stack = ir_sequence(36, 96, 128, cut=20)
    vc = nuc.VideoCorrector(window=window, causal=causal, s=s)
    got = []
    for f in stack:
        out = vc.push(f)
        if causal:
            assert len(out) == 1
        got.extend(out)
    got.extend(vc.finish())
    streamed = np.stack(got)
    whole, info = nuc.correct_video(stack, window=window, causal=causal, s=s, info=True)
    flags = ["--window", str(window), "--s", s] + (["--causal"] if causal else [])
    rep, cli_frames = _video_cli(cli, stack, tmp_path, *flags)
    assert streamed.dtype == whole.dtype == np.uint16
    assert streamed.tobytes() == whole.tobytes() == cli_frames.astype(np.uint16).tobytes()
    assert info.s_per_frame == rep["s_per_frame"] == vc.scales
    assert info.flicker_after == pytest.approx(rep["flicker_after"], rel=1e-12)
    if window > 0:
        assert info.flicker_after < info.flicker_before


@pytest.mark.parametrize("s,window", [("fixed", 2), ("auto", 0)])
def test_key_frame_maps_equal_the_cli_and_keep_key_frames_exact(cli, tmp_path, s, window):
    """map_every=N (``--map-every N``): the same bytes as the CLI, every N-th frame MIRE's
    own, the key frames counted in both reports."""
    stack = ir_sequence(24, 96, 128, cut=14)
    vc = nuc.VideoCorrector(window=window, s=s, map_every=4)
    got = []
    for f in stack:
        got.extend(vc.push(f))
    got.extend(vc.finish())
    whole, info = nuc.correct_video(stack, window=window, s=s, map_every=4, info=True)
    rep, cli_frames = _video_cli(cli, stack, tmp_path, "--window", str(window), "--s", s,
                                 "--map-every", "4")
    assert np.stack(got).tobytes() == whole.tobytes() == cli_frames.astype(np.uint16).tobytes()
    assert vc.key_frames == info.key_frames == rep["key_frames"]
    # 0, 4, 8, 12, 16, 20: the flipped scene after frame 14 has the same histogram, which is
    # no cut for the histogram test (the columns' maps belong to the camera, not the scene).
    assert rep["key_frames"] == 6 and rep["map_every"] == 4
    exact = nuc.correct_video(stack, window=window, s=s)
    assert not np.array_equal(whole, exact)
    if window == 0:
        for k in (0, 4, 8, 12, 16, 20):
            assert np.array_equal(whole[k], exact[k]), k
    # Every frame MIRE corrected with the default.
    assert nuc.correct_video(stack, window=window, s=s, info=True)[1].key_frames == 24


def test_map_every_errors_name_it():
    for bad in (0, 1001):
        with pytest.raises(ValueError, match="map_every"):
            nuc.VideoCorrector(map_every=bad)
    with pytest.raises(ValueError, match="map_every.*denoise"):
        nuc.correct_video(ir_sequence(3, 32, 32), denoise=True, map_every=2)
    with pytest.raises(TypeError, match="map_every"):
        nuc.VideoCorrector(map_every=2.5)
    # Dask blocks would start without the key frame before them.
    import dask.array as da
    import photonlab.dask
    with pytest.raises(ValueError, match="map_every"):
        photonlab.dask.correct_video(da.from_array(ir_sequence(4, 32, 32)), map_every=2)


def test_noise_estimate_and_stripe_index_match_the_cli(cli, assets, flir):
    """nuc.estimate_noise / nuc.stripe_index give the numbers of `photonlab nuc sigma|stripes`."""
    src = assets / "infrared" / "flir_t420.fff"
    est = nuc.estimate_noise(flir)
    rep = cli("nuc", "sigma", "--input", src, "--json")
    assert est.sigma == pytest.approx(rep["sigma"], rel=1e-12)
    assert est.sigma > 0
    idx = nuc.stripe_index(flir)
    rep = cli("nuc", "stripes", "--input", src, "--json")
    assert idx == pytest.approx(rep["stripe_index_db"], rel=1e-12)
    assert nuc.line_coherence(flir) == rep["line_coherence"] > 0.2
    # MIRE's report carries the same measure of its input.
    assert nuc.mire(flir)[1].line_coherence == rep["line_coherence"]
    with pytest.raises(photonlab.Error):
        nuc.admire(flir, rule="nonsense")
    # The rule's defaults are the CLI's: --rule thesis gives the same bytes.
    out, _ = nuc.admire(flir, rule="thesis", denoise=False)
    out2, _ = nuc.admire(flir, rule="thesis", denoise=False, patch=8)
    assert np.array_equal(out, out2)


def test_tracked_scan_equals_the_full_scan_and_is_refused_by_dask():
    """s="tracked" (scan near the previous s*) gives the frames of s="auto" on this sequence;
    photonlab.dask refuses it (a block would lack the earlier frames)."""
    stack = ir_sequence(30, 96, 128, cut=15)
    auto, a = nuc.correct_video(stack, window=3, s="auto", info=True)
    tracked, t = nuc.correct_video(stack, window=3, s="tracked", info=True)
    assert tracked.tobytes() == auto.tobytes()
    assert t.s_per_frame == a.s_per_frame
    import photonlab.dask
    da = pytest.importorskip("dask.array")
    with pytest.raises(photonlab.Error, match="tracked"):
        photonlab.dask.correct_video(da.from_array(stack, chunks=(10, 96, 128)), s="tracked")


def test_coherence_keeps_a_vertical_object_and_matches_the_cli(cli, assets, tmp_path):
    """The rocket crop of the single-frame benchmark: MIRE's scan would flatten the rocket (its
    TV-line falls by 7%), the coherence test keeps the frame as is; coherence=0 is the
    thesis' rule; the CLI's --coherence gives the same bytes; bad values are ValueErrors."""
    rocket = np.asarray(photonlab.io.read(assets / "images" / "rocket.png"))
    grey = rocket.astype(np.float32).mean(axis=2) if rocket.ndim == 3 else rocket
    crop = np.ascontiguousarray(np.round(grey[0:256, 200:456]).astype(np.uint8))
    out, info = nuc.mire(crop)
    assert info.s_star == 0.0 and info.line_coherence < 0.12
    assert np.array_equal(out, crop)
    out0, info0 = nuc.mire(crop, coherence=0)
    assert info0.s_star > 0 and info0.line_coherence is None
    assert np.abs(out0.astype(float) - crop).mean() > 1
    src = tmp_path / "crop.png"
    photonlab.io.write(src, crop)
    for flags, expect in (([], out), (["--coherence", "0"], out0)):
        rep = cli("nuc", "mire", "--input", src, *flags, "--out", tmp_path / "o.png", "--json")
        assert rep["s_star"] == (info.s_star if not flags else info0.s_star)
        assert np.array_equal(np.asarray(photonlab.io.read(tmp_path / "o.png")), expect)
    a, ainfo = nuc.admire(crop, denoise=False)
    assert ainfo.s_star == 0.0 and np.array_equal(a, crop)
    _, ainfo0 = nuc.admire(crop, denoise=False, scan_coherence=0)
    assert ainfo0.s_star > 0
    for bad in (-0.1, 1.0, float("nan")):
        with pytest.raises(ValueError, match="coherence"):
            nuc.mire(crop, coherence=bad)
        with pytest.raises(ValueError, match="scan_coherence"):
            nuc.admire(crop, scan_coherence=bad)
    assert nuc.line_coherence(np.zeros((8, 8), np.float32)) is None

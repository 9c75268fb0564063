"""photonlab.io and photonlab.ir: dtypes, FLIR metadata, temperatures, frame streams."""

import numpy as np
import pytest

import photonlab


def test_read_flir_with_metadata_and_temperature(assets):
    f = photonlab.io.read(assets / "infrared" / "flir_t420.fff")
    assert f.dtype == np.uint16 and f.ndim == 2 and f.format == "uint16"
    cal = f.metadata["camera"]["calibration"]
    assert cal["planck_o"] == -5588.0
    t, info = photonlab.ir.temperature(f, cal)
    # The library's doctest figures for this frame (°C).
    assert abs(float(np.nanmin(t)) - 22.942) < 1e-3 and abs(float(np.nanmax(t)) - 29.497) < 1e-3
    assert info.unit == "C" and info.undefined_pixels == 0
    k, _ = photonlab.ir.temperature(f, cal, unit="K")
    np.testing.assert_allclose(k, t + 273.15, atol=2e-3)
    warmer, _ = photonlab.ir.temperature(f, cal, emissivity=0.5)
    assert float(np.nanmax(warmer)) > float(np.nanmax(t))


def test_read_dtypes_and_write_roundtrip(assets, tmp_path):
    cam = photonlab.io.read(assets / "images" / "camera.png")
    assert cam.dtype == np.uint8 and cam.shape == (512, 512) and cam.metadata is None
    mw = photonlab.io.read(assets / "infrared" / "megawave_infrared.img")
    assert mw.dtype == np.uint8 and mw.shape == (288, 358)
    assert mw.metadata == {"format": "megawave", "megawave": {
        "width": 358, "height": 288,
        "comment": "[extract_img Vers. 1.2] Extrait de l'image \"Saved by Xv\""}}
    png = photonlab.io.read(assets / "infrared" / "megawave_infrared.png")
    assert png.tobytes() == mw.tobytes()
    x = (np.arange(60 * 70, dtype=np.uint32).reshape(60, 70) * 13 % 65536).astype(np.uint16)
    photonlab.io.write(tmp_path / "x.tiff", x)
    back = photonlab.io.read(tmp_path / "x.tiff")
    assert back.dtype == np.uint16 and back.tobytes() == x.tobytes()
    photonlab.io.write(tmp_path / "x.png", x[::2, ::-1], format="uint8")
    y = photonlab.io.read(tmp_path / "x.png")
    assert y.dtype == np.uint8 and y.shape == (30, 70)
    assert y.tobytes() == np.clip(x[::2, ::-1], 0, 255).astype(np.uint8).tobytes()
    with pytest.raises(photonlab.Error):
        photonlab.io.write(tmp_path / "x.xyz", x)


def test_frames_of_raw_stream_and_tiff(cli, tmp_path):
    stack = (np.arange(5 * 16 * 24).reshape(5, 16, 24) * 97 % 4000).astype(np.uint16)
    raw = tmp_path / "s.raw"
    raw.write_bytes(stack.astype("<u2").tobytes())
    got = list(photonlab.io.frames(raw, raw="24x16:u16le"))
    assert len(got) == 5 and all(g.dtype == np.uint16 for g in got)
    assert np.stack(got).tobytes() == stack.tobytes()
    # A multi-page TIFF written by the CLI.
    cli("nuc", "video", "--input", raw, "--raw", "24x16:u16le", "--out", tmp_path / "o.tiff",
        "--window", "0", "--s", "0", "--json")
    pages = list(photonlab.io.frames(tmp_path / "o.tiff"))
    assert np.stack(pages).tobytes() == stack.tobytes()  # s = 0 and W = 0: the identity
    with pytest.raises(photonlab.Error):
        photonlab.io.read(tmp_path / "o.tiff")  # multi-page: pick a page
    assert photonlab.io.read(tmp_path / "o.tiff", page=2).tobytes() == stack[2].tobytes()
    # A truncated stream: the complete frames, then an error.
    raw.write_bytes(stack.astype("<u2").tobytes()[:-10])
    it = photonlab.io.frames(raw, raw="24x16:u16le")
    assert len([next(it) for _ in range(4)]) == 4
    with pytest.raises(photonlab.Error, match="truncated"):
        next(it)

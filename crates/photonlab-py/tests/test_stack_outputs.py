"""A FLIR sequence's temperatures written by `photonlab ir temperature --out x.zarr` and read
by the `zarr` package equal the multi-page TIFF of the same run, frame for frame, with the
calibration and per-frame metadata as the store's attributes."""

import numpy as np
import pytest

import photonlab

zarr = pytest.importorskip("zarr", reason="photonlab[test] installs zarr (3.x on Python >= 3.11)")
if int(zarr.__version__.split(".")[0]) < 3:
    pytest.skip("reading a Zarr v3 store needs zarr >= 3 (Python >= 3.11)", allow_module_level=True)


@pytest.fixture
def two_frame_seq(assets, tmp_path):
    t420 = (assets / "infrared" / "flir_t420.fff").read_bytes()
    seq = tmp_path / "two.seq"
    seq.write_bytes(t420 + t420)
    return seq


def test_zarr_store_read_by_zarr_equals_the_tiff(cli, two_frame_seq, tmp_path):
    tiff, store = tmp_path / "t.tiff", tmp_path / "t.zarr"
    rt = cli("ir", "temperature", "--input", two_frame_seq, "--out", tiff, "--json")
    rz = cli("ir", "temperature", "--input", two_frame_seq, "--out", store, "--json")
    assert rt["per_frame"] == rz["per_frame"]
    a = zarr.open_array(str(store), mode="r")
    assert a.shape == (2, 240, 320)
    assert a.dtype == np.float32
    assert a.chunks == (1, 240, 320)
    pages = np.stack(list(photonlab.io.frames(tiff)))
    assert pages.dtype == np.float32
    np.testing.assert_array_equal(a[:], pages)
    assert a.metadata.dimension_names == ("t", "y", "x")
    attrs = a.attrs.asdict()
    assert attrs["photonlab"]["unit"] == "C"
    assert [f["index"] for f in attrs["frames"]] == [0, 1]
    assert attrs["frames"][1]["calibration"] == attrs["calibration"]
    assert attrs["frames"][0]["parameters"] == rt["per_frame"][0]["parameters"]
    # The single-frame reader agrees with both.
    one = photonlab.io.read(tiff, page=1)
    np.testing.assert_array_equal(np.asarray(one), a[1])

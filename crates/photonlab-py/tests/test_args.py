"""Whole-number keyword arguments (``threads``, ``seed``, ``patch``, ``window``...): a value the
extension cannot hold raises ``photonlab.Error`` (a ``ValueError``) or ``TypeError`` naming the
keyword, never PyO3's anonymous ``OverflowError`` (``can't convert negative int to unsigned``),
and a float is refused rather than truncated (``border=2.7`` once ran as ``border=2``).
Real-number arguments take Python or numpy numbers; a string (``float("3")`` accepted it), a
bool, None or a sequence is a ``TypeError`` naming the keyword."""

import numpy as np
import pytest

import photonlab
from photonlab import batch, flutter, nuc

FRAME = ((np.arange(48 * 40, dtype=np.uint32).reshape(48, 40) * 37) % 4001).astype(np.uint16)
IMAGE = ((np.arange(40 * 40).reshape(40, 40) * 13) % 251).astype(np.float32)

# (call taking the keyword, keyword): every whole-number argument of the package.
CASES = [
    (lambda **k: nuc.mire(FRAME, **k), "threads"),
    (lambda **k: nuc.admire(FRAME, **k), "patch"),
    (lambda **k: nuc.admire(FRAME, **k), "stride"),
    (lambda **k: nuc.admire(FRAME, **k), "threads"),
    (lambda **k: nuc.tvline(FRAME, **k), "threads"),
    (lambda **k: nuc.colstats(FRAME, **k), "threads"),
    (lambda **k: nuc.estimate_noise(FRAME, **k), "threads"),
    (lambda **k: nuc.simulate_nu(FRAME, **k), "seed"),
    (lambda **k: nuc.simulate_nu(FRAME, **k), "threads"),
    (lambda **k: nuc.denoise_dct(FRAME, 5.0, **k), "patch"),
    (lambda **k: nuc.denoise_dct(FRAME, 5.0, **k), "threads"),
    (lambda **k: nuc.correct_video(np.stack([FRAME] * 3), **k), "window"),
    (lambda **k: nuc.correct_video(np.stack([FRAME] * 3), **k), "threads"),
    (lambda **k: nuc.VideoCorrector(**k), "window"),
    (lambda **k: flutter.simulate(IMAGE, **k), "seed"),
    (lambda **k: flutter.simulate(IMAGE, **k), "margin"),
    (lambda **k: flutter.simulate(IMAGE, **k), "interior"),
    (lambda **k: flutter.simulate(IMAGE, **k), "threads"),
    (lambda **k: flutter.burst(**k), "frames"),
    (lambda **k: flutter.design(sigma=0.25, **k), "length"),
    (lambda **k: flutter.design(sigma=0.25, **k), "seed"),
    (lambda **k: flutter.metrics(IMAGE, IMAGE, **k), "border"),
    (lambda **k: flutter.evaluate("agrawal", sigma=0.25, **k), "points"),
    (lambda **k: flutter.snapshot_sweep(IMAGE, **k), "points"),
    (lambda **k: flutter.still_mixture(0.01, 15.0, **k), "length"),
    (lambda **k: flutter.estimate_velocity_per_line(IMAGE, "agrawal", **k), "lines_per_region"),
    (lambda **k: flutter.estimate_velocity(IMAGE, "agrawal", **k), "threads"),
    (lambda **k: flutter.Code("agrawal").spectrum(1.0, **k), "n"),
    (lambda **k: photonlab.io.read("unused.png", **k), "page"),
]


@pytest.mark.parametrize("call,name", CASES, ids=[f"{i}-{c[1]}" for i, c in enumerate(CASES)])
@pytest.mark.parametrize("value", [-1, 2**64, 10**30])
def test_out_of_range_counts_are_value_errors_naming_the_keyword(call, name, value):
    with pytest.raises(photonlab.Error, match=f"invalid {name}: {value}"):
        call(**{name: value})


@pytest.mark.parametrize("call,name", CASES, ids=[f"{i}-{c[1]}" for i, c in enumerate(CASES)])
@pytest.mark.parametrize("value", [2.7, float("inf"), "3", True])
def test_non_integers_are_type_errors_naming_the_keyword(call, name, value):
    with pytest.raises(TypeError, match=f"invalid {name}: "):
        call(**{name: value})


def test_numpy_integers_are_whole_numbers_and_give_the_same_result():
    a, _, _ = nuc.simulate_nu(FRAME, seed=7, threads=2)
    b, _, _ = nuc.simulate_nu(FRAME, seed=np.int64(7), threads=np.uint8(2))
    assert np.array_equal(a, b)
    r = flutter.metrics(IMAGE, IMAGE + 1, border=np.int32(3))
    assert r.rmse == pytest.approx(1.0)


def test_the_library_still_checks_its_own_ranges():
    # In range for the extension, out of range for the function: the library's message.
    with pytest.raises(photonlab.Error, match="threads"):
        nuc.mire(FRAME, threads=10**6)
    with pytest.raises(photonlab.Error, match="patch"):
        nuc.denoise_dct(FRAME, 5.0, patch=2**40)


def test_batch_jobs_and_patch(tmp_path):
    (tmp_path / "in").mkdir()
    with pytest.raises(photonlab.Error, match="invalid jobs: -1"):
        batch.mire(tmp_path / "in", tmp_path / "out", jobs=-1)
    with pytest.raises(TypeError, match="invalid jobs: 2.5"):
        batch.mire(tmp_path / "in", tmp_path / "out", jobs=2.5)
    with pytest.raises(photonlab.Error, match="invalid stride: -2"):
        batch.admire(tmp_path / "in", tmp_path / "out", stride=-2)
    assert not (tmp_path / "out").exists()


# (call taking the keyword, keyword): real-number arguments the wrappers convert.
REAL_CASES = [
    (lambda **k: nuc.mire(FRAME, **k), "s_max"),
    (lambda **k: nuc.mire(FRAME, **k), "margin"),
    (lambda **k: nuc.mire(FRAME, **k), "coherence"),
    (lambda **k: nuc.admire(FRAME, **k), "gamma"),
    (lambda **k: nuc.simulate_nu(FRAME, **k), "strength"),
    (lambda **k: nuc.simulate_nu(FRAME, **k), "noise"),
    (lambda **k: nuc.VideoCorrector(**k), "s_step"),
    (lambda **k: flutter.snr("agrawal", **k), "velocity"),
    (lambda **k: flutter.simulate(IMAGE, **k), "snr"),
    (lambda **k: flutter.design(sigma=0.25, **k), "exposure_factor"),
    (lambda **k: flutter.metrics(IMAGE, IMAGE, **k), "peak"),
    (lambda **k: flutter.mip_camera(1.0, 1.0, **k), "velocity"),
    (lambda **k: flutter.estimate_velocity_per_line(IMAGE, "agrawal", **k), "bin_width"),
]


@pytest.mark.parametrize("call,name", REAL_CASES,
                         ids=[f"{i}-{c[1]}" for i, c in enumerate(REAL_CASES)])
@pytest.mark.parametrize("value", ["3", None, True, 1 + 2j, [1.0]])
def test_non_numbers_are_type_errors_naming_the_keyword(call, name, value):
    # float("3") once accepted the string, float(None) named no argument.
    with pytest.raises(TypeError, match=f"invalid {name}: "):
        call(**{name: value})


def test_pairs_and_sequences_name_their_keyword():
    with pytest.raises(TypeError, match="invalid range: 3.0: use a pair"):
        flutter.estimate_velocity(IMAGE, "agrawal", range=3.0)
    with pytest.raises(TypeError, match="invalid range: "):
        flutter.estimate_velocity(IMAGE, "agrawal", range=(0.1, "3"))
    with pytest.raises(TypeError, match="invalid sweep: "):
        flutter.snapshot_sweep(IMAGE, sweep=(1.0, 2.0, 3.0))
    with pytest.raises(TypeError, match="invalid exposures: "):
        flutter.mip_camera_table(exposures=1.0)
    with pytest.raises(TypeError, match="invalid ratios: "):
        flutter.mip_camera_table(ratios=["a"])
    # numpy scalars are numbers.
    r = flutter.snr("agrawal", velocity=np.float32(1.0))
    assert r.gain_vs_best_snapshot == flutter.snr("agrawal", velocity=1.0).gain_vs_best_snapshot


def test_temperature_overrides_and_calibration_name_themselves(flir_raw):
    counts, cal = flir_raw
    with pytest.raises(TypeError, match="invalid emissivity: 'high'"):
        photonlab.ir.temperature(counts, cal, emissivity="high")
    with pytest.raises(TypeError, match="invalid relative_humidity: "):
        nuc.mire(counts, calibration=cal, relative_humidity=[0.5])
    for bad in (None, [cal]):
        with pytest.raises(photonlab.Error, match="invalid calibration: expected a mapping"):
            photonlab.ir.temperature(counts, bad)


@pytest.fixture(scope="module")
def flir_raw():
    from conftest import ASSETS
    img = photonlab.io.read(ASSETS / "infrared" / "flir_t420.fff")
    return np.asarray(img), img.metadata["camera"]["calibration"]


def test_code_coefficients_optional_reals_and_calibrations_name_themselves():
    with pytest.raises(TypeError, match="invalid code: 'x'"):
        flutter.snr([1, "x", 1])
    with pytest.raises(TypeError, match="invalid code: "):
        flutter.Code([[1.0], [1.0, 2.0]])
    assert flutter.Code(np.array([1, 0, 1], np.float32)).coeffs.tolist() == [1.0, 0.0, 1.0]
    with pytest.raises(TypeError, match="invalid reference_velocity: "):
        flutter.mip_camera(1.0, 1.0, reference_velocity="fast")
    with pytest.raises(TypeError, match="invalid min_contrast: "):
        flutter.estimate_velocity_per_line(IMAGE, "agrawal", min_contrast="high")
    with pytest.raises(photonlab.Error, match="invalid calibration: .*sequence holding int"):
        nuc.mire(FRAME, calibration=[1, 2])


def test_an_absurd_velocity_is_refused_not_computed_for_minutes():
    # velocity = 2**64 (a count where a speed was meant) once ran for minutes.
    with pytest.raises(photonlab.Error, match="invalid velocity: .*pixels swept"):
        flutter.mip_camera(10.0, 1.0, velocity=2**64)


# (call taking the keyword, keyword, a valid value): every string (choice) argument. Left to
# PyO3 a wrong type named the extension's own parameter (``argument 'axis_name'``), and in
# the batch functions a serde message naming no keyword at all.
TEXT_CASES = [
    (lambda **k: nuc.mire(FRAME, **k), "axis"),
    (lambda **k: nuc.admire(FRAME, **k), "axis"),
    (lambda **k: nuc.admire(FRAME, **k), "rule"),
    (lambda **k: nuc.admire(FRAME, **k), "anchor"),
    (lambda **k: nuc.admire(FRAME, **k), "patch_along"),
    (lambda **k: nuc.stripe_index(FRAME, **k), "axis"),
    (lambda **k: nuc.line_coherence(FRAME, **k), "axis"),
    (lambda **k: nuc.tvline(FRAME, **k), "axis"),
    (lambda **k: nuc.colstats(FRAME, **k), "axis"),
    (lambda **k: nuc.tv_line(FRAME, **k), "axis"),
    (lambda **k: nuc.simulate_nu(FRAME, **k), "axis"),
    (lambda **k: nuc.denoise_dct(FRAME, 5.0, **k), "axis"),
    (lambda **k: nuc.correct_video(np.stack([FRAME] * 3), **k), "axis"),
    (lambda **k: nuc.VideoCorrector(**k), "axis"),
    (lambda **k: flutter.simulate(IMAGE, **k), "direction"),
    (lambda **k: flutter.simulate(IMAGE, **k), "boundary"),
    (lambda **k: flutter.estimate_velocity(IMAGE, "agrawal", **k), "direction"),
    (lambda **k: flutter.estimate_motion(IMAGE, "agrawal", **k), "direction"),
    (lambda **k: flutter.estimate_velocity_per_line(IMAGE, "agrawal", **k), "direction"),
    (lambda **k: flutter.deblur(IMAGE, "agrawal", velocity=1.0, **k), "direction"),
    (lambda **k: flutter.deblur(IMAGE, "agrawal", velocity=1.0, **k), "boundary"),
    (lambda **k: flutter.design(sigma=0.25, **k), "density"),
    (lambda **k: flutter.design(sigma=0.25, **k), "constraint"),
    (lambda **k: flutter.evaluate("agrawal", sigma=0.25, **k), "density"),
    (lambda **k: flutter.mip_camera_table([1.0], [1.0], **k), "fixed"),
    (lambda **k: photonlab.io.read("unused.png", **k), "raw"),
    (lambda **k: photonlab.io.write("unused.png", IMAGE, **k), "format"),
]


# ``patch_along`` also takes a whole number of pixels, so 3 is not a wrong type for it.
TEXT_VALUES = [(call, name, value) for call, name in TEXT_CASES
               for value in (3, 2.5, b"rows", ["rows"])
               if not (name == "patch_along" and value == 3)]


@pytest.mark.parametrize("call,name,value", TEXT_VALUES,
                         ids=[f"{i}-{c[1]}-{c[2]!r}" for i, c in enumerate(TEXT_VALUES)])
def test_non_strings_are_type_errors_naming_the_keyword(call, name, value):
    with pytest.raises(TypeError, match=f"invalid {name}: "):
        call(**{name: value})


def test_batch_parameters_name_their_keyword(tmp_path):
    # The batch functions hand their parameters over as one JSON value: each is checked first.
    f = tmp_path / "a.tiff"
    photonlab.io.write(f, FRAME)
    out = tmp_path / "out"
    for call, name, value in [
        (batch.mire, "axis", 3), (batch.mire, "s_max", "8"), (batch.mire, "coherence", None),
        (batch.admire, "rule", 1), (batch.admire, "sigma", "2"), (batch.admire, "gamma", [3]),
        (batch.admire, "patch_along", 2.5), (batch.admire, "scan_margin", "x"),
        (batch.tvline, "axis", 0), (batch.colstats, "axis", None),
        (batch.denoise_dct, "anisotropic", "1"), (batch.mire, "format", 16),
        (batch.temperature, "unit", 1),
    ]:
        with pytest.raises(TypeError, match=f"invalid {name}: "):
            call(str(f), str(out), **{name: value})
    assert not out.exists()


def test_unit_of_a_temperature_names_itself(flir_raw):
    counts, cal = flir_raw
    with pytest.raises(TypeError, match="invalid unit: 1"):
        photonlab.ir.temperature(counts, cal, unit=1)
    with pytest.raises(TypeError, match="invalid unit: "):
        nuc.mire(counts, calibration=cal, unit=None)


def test_paths_name_their_keyword(tmp_path):
    # os.fspath's own message ("expected str, bytes or os.PathLike object, not int") names
    # no argument; a batch input that is neither a path nor a sequence was iterated.
    for call, name in [
        (lambda: photonlab.io.read(3), "path"),
        (lambda: list(photonlab.io.frames(None)), "path"),
        (lambda: photonlab.io.write(2.5, IMAGE), "path"),
        (lambda: batch.mire(str(tmp_path), 7), "out"),
        (lambda: batch.mire(42, str(tmp_path / "o")), "input"),
        (lambda: batch.tvline([str(tmp_path), 1], str(tmp_path / "o")), "input"),
    ]:
        with pytest.raises(TypeError, match=f"invalid {name}: "):
            call()


def test_bytes_and_pathlib_paths_read_the_same_file(tmp_path):
    f = tmp_path / "a.tiff"
    photonlab.io.write(f, FRAME)
    for p in (f, str(f), bytes(f)):
        assert np.array_equal(photonlab.io.read(p), FRAME)
    r = batch.mire([bytes(f)], tmp_path / "out")
    assert r.done == 1 and r.failed == 0

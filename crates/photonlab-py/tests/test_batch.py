"""photonlab.batch against the CLI's folder runs (same bytes, same per-file JSON), against the
single-frame functions, and its rules (jobs, skip_existing, failures, refusals); the NUC
radiometric chain (calibration=) against `photonlab nuc ... --temperature`."""

import json
import shutil
import subprocess

import numpy as np
import pytest

import photonlab
from photonlab import batch, nuc

from conftest import _cli_path, ir_sequence


def _cli_lines(*args, expect=0):
    """The CLI's JSON lines (one per file with a folder --input)."""
    p = subprocess.run([str(_cli_path()), *map(str, args)], capture_output=True, check=False)
    assert p.returncode == expect, p.stderr.decode()
    return [json.loads(line) for line in p.stdout.decode().splitlines() if line.strip()]


def _flir_variant(src, k):
    """The bundled .fff with k·(5 + 3·(x mod 4)) counts added to column x of its raw block
    (found by content: the counts as little-endian u16), so that frames differ."""
    data = bytearray(src.read_bytes())
    counts = np.asarray(photonlab.io.read(src))
    raw = counts.astype("<u2").tobytes()
    at = data.find(raw)
    assert at > 0 and data.find(raw, at + 1) < 0
    h, w = counts.shape
    add = (k * (5 + 3 * (np.arange(w) % 4))).astype(np.uint16)
    new = (counts + add[None, :]).astype("<u2")
    data[at:at + len(raw)] = new.tobytes()
    return bytes(data), new.astype(np.uint16)


@pytest.fixture(scope="module")
def folder(assets, tmp_path_factory):
    """A folder of mixed inputs: FLIR counts (.fff), an 8-bit PNG, a 16-bit TIFF, a PGM."""
    d = tmp_path_factory.mktemp("frames")
    shutil.copy(assets / "infrared" / "flir_t420.fff", d / "a_t420.fff")
    shutil.copy(assets / "infrared" / "megawave_infrared.png", d / "b_megawave.png")
    seq = ir_sequence(2, 96, 128, seed=3)
    photonlab.io.write(d / "c_ir16.tiff", seq[0])
    photonlab.io.write(d / "d_ir8.pgm", (seq[1] // 64).astype(np.uint8))
    (d / "notes.txt").write_text("not an image")
    return d


@pytest.fixture(scope="module")
def flir_folder(assets, tmp_path_factory):
    """Three FLIR frames that differ (counts shifted column by column)."""
    d = tmp_path_factory.mktemp("flir")
    src = assets / "infrared" / "flir_t420.fff"
    for k in range(3):
        data, _ = _flir_variant(src, k)
        (d / f"frame_{k}.fff").write_bytes(data)
    return d


def _files(d):
    return sorted(p.name for p in d.iterdir() if not p.name.startswith("."))


def _same_outputs(a, b):
    assert _files(a) == _files(b)
    for name in _files(a):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name


def test_mire_folder_equals_cli_jobs_and_single_frame(folder, tmp_path):
    r1 = batch.mire(folder, tmp_path / "j1", jobs=1)
    r2 = batch.mire(folder, tmp_path / "j2", jobs=2)
    lines = _cli_lines("nuc", "mire", "--input", folder, "--out", tmp_path / "cli", "--json")
    assert (r1.done, r1.failed, r1.skipped) == (4, 0, 0) and len(r1) == 4
    assert "4 done" in repr(r1)
    assert [p.rsplit("/", 1)[-1] for p in (r.input for r in r1)] == [
        "a_t420.fff", "b_megawave.png", "c_ir16.tiff", "d_ir8.pgm"]
    assert _files(tmp_path / "j1") == ["a_t420.tiff", "b_megawave.png", "c_ir16.tiff",
                                       "d_ir8.pgm"]
    _same_outputs(tmp_path / "j1", tmp_path / "j2")
    _same_outputs(tmp_path / "j1", tmp_path / "cli")
    # The per-file report is the CLI's JSON line's `result`.
    assert [ln["status"] for ln in lines] == ["done"] * 4
    for rec, rec2, ln in zip(r1, r2, lines):
        assert rec.result.as_dict() == ln["result"] == rec2.result.as_dict()
        assert rec.input == ln["input"]
        assert rec.output.rsplit("/", 1)[-1] == ln["output"].rsplit("/", 1)[-1]
    # Each output is the single-frame function's result on that file.
    for rec in r1:
        want, info = nuc.mire(photonlab.io.read(rec.input))
        got = photonlab.io.read(rec.output)
        assert got.dtype == want.dtype and got.tobytes() == want.tobytes(), rec.input
        assert info.s_star == rec.result.s_star and info.tv_by_s == rec.result.tv_by_s


@pytest.mark.parametrize("method,kwargs,cli_args", [
    ("admire", {}, ["nuc", "admire"]),
    ("tvline", {"axis": "rows"}, ["nuc", "tvline", "--axis", "rows"]),
    ("colstats", {}, ["nuc", "colstats"]),
    ("denoise_dct", {"sigma": 4.0, "anisotropic": 2.0},
     ["denoise", "dct", "--sigma", "4", "--anisotropic", "2"]),
    ("denoise_dct", {}, ["denoise", "dct"]),
    ("mire", {"s": 1.5, "format": "tiff", "float": True},
     ["nuc", "mire", "--s", "1.5", "--format", "tiff", "--float"]),
])
def test_other_methods_equal_cli(folder, tmp_path, method, kwargs, cli_args):
    fn = getattr(batch, method)
    r = fn(folder, tmp_path / "py", jobs=2, **kwargs)
    lines = _cli_lines(*cli_args, "--input", folder, "--out", tmp_path / "cli", "--json",
                       "--jobs", "1")
    assert r.done == len(lines) == 4
    _same_outputs(tmp_path / "py", tmp_path / "cli")
    for rec, ln in zip(r, lines):
        assert rec.result.as_dict() == ln["result"]
    if method == "denoise_dct":
        for rec in r:
            want, _ = photonlab.denoise_dct(photonlab.io.read(rec.input), kwargs.get("sigma"),
                                            anisotropic=kwargs.get("anisotropic"))
            assert np.asarray(photonlab.io.read(rec.output)).tobytes() == want.tobytes()


def test_glob_and_list_inputs(folder, tmp_path):
    r = batch.tvline(str(folder / "*.p??"), tmp_path / "g")
    assert [rec.input.rsplit("/", 1)[-1] for rec in r] == ["b_megawave.png", "d_ir8.pgm"]
    # A list keeps its order; outputs are the same files as the folder run's.
    lst = [folder / "d_ir8.pgm", folder / "a_t420.fff"]
    r2 = batch.tvline(lst, tmp_path / "l")
    assert [rec.input for rec in r2] == [str(p) for p in lst]
    assert (tmp_path / "l" / "d_ir8.pgm").read_bytes() == (tmp_path / "g" / "d_ir8.pgm").read_bytes()


def test_a_corrupt_file_fails_alone_and_skip_existing_resumes(folder, tmp_path):
    d = tmp_path / "in"
    shutil.copytree(folder, d)
    (d / "bb_corrupt.png").write_bytes(b"\x89PNG\r\n\x1a\n not really")
    out = tmp_path / "out"
    r = batch.mire(d, out, jobs=2)
    assert (r.done, r.failed, r.skipped) == (4, 1, 0)
    bad = r.failures[0]
    assert bad.input.endswith("bb_corrupt.png") and bad.status == "failed"
    assert bad.error and bad.result is None
    assert not (out / "bb_corrupt.png").exists()
    # The CLI reports the same file failed and exits 1 after the others.
    lines = _cli_lines("nuc", "mire", "--input", d, "--out", tmp_path / "cli", "--json",
                       expect=1)
    assert [ln["status"] for ln in lines] == [rec.status for rec in r]
    # skip_existing leaves an existing output untouched (here: replaced by a marker).
    marker = b"left alone"
    (out / "b_megawave.png").write_bytes(marker)
    r2 = batch.mire(d, out, skip_existing=True)
    status = {rec.input.rsplit("/", 1)[-1]: rec.status for rec in r2}
    assert status["b_megawave.png"] == "skipped" and status["bb_corrupt.png"] == "failed"
    assert status["a_t420.fff"] == "skipped" and r2.skipped == 4 and r2.done == 0
    assert (out / "b_megawave.png").read_bytes() == marker
    # Without it the output is rewritten.
    r3 = batch.mire(d, out)
    assert r3.done == 4 and (out / "b_megawave.png").read_bytes() != marker


def test_bad_arguments_raise_before_any_work(folder, tmp_path):
    out = tmp_path / "never"
    with pytest.raises(ValueError, match="never overwrites an input"):
        batch.mire(folder, folder)
    for kwargs, what in [({"jobs": 0}, "jobs"), ({"format": "bmp"}, "format"),
                         ({"axis": "diagonal"}, "axis"), ({"emissivity": 0.9}, "emissivity"),
                         ({"unit": "K"}, "unit"), ({"temperature": True, "format": "png"}, "format"),
                         ({"temperature": True, "emissivity": 1.5}, "emissivity"),
                         ({"s": "often"}, "s")]:
        with pytest.raises(ValueError, match=what):
            batch.mire(folder, out, **kwargs)
        assert not out.exists(), kwargs
    with pytest.raises(ValueError, match="patch"):
        batch.denoise_dct(folder, out, patch=12)
    with pytest.raises(ValueError, match="rule"):
        batch.admire(folder, out, rule="nonsense")
    with pytest.raises(TypeError):
        batch.mire(folder, out, emisivity=0.9)
    assert not out.exists()
    with pytest.raises(OSError):
        batch.mire(tmp_path / "missing", out)
    (tmp_path / "file.txt").write_text("x")
    with pytest.raises(ValueError, match="directory"):
        batch.mire(folder, tmp_path / "file.txt")
    # Two inputs with the same output name.
    clash = tmp_path / "clash"
    clash.mkdir()
    shutil.copy(folder / "b_megawave.png", clash / "x.png")
    shutil.copy(folder / "c_ir16.tiff", clash / "x.tif")
    with pytest.raises(ValueError, match="both be written"):
        batch.tvline(clash, tmp_path / "o", format="tiff")


def test_temperature_batches_equal_cli(flir_folder, tmp_path):
    # nuc mire --temperature on a folder.
    r = batch.mire(flir_folder, tmp_path / "py", temperature=True, emissivity=0.9, jobs=2)
    lines = _cli_lines("nuc", "mire", "--input", flir_folder, "--temperature", "--emissivity",
                       "0.9", "--out", tmp_path / "cli", "--json")
    assert r.done == 3 and _files(tmp_path / "py") == [f"frame_{k}.tiff" for k in range(3)]
    _same_outputs(tmp_path / "py", tmp_path / "cli")
    for rec, ln in zip(r, lines):
        assert rec.result.as_dict() == ln["result"]
        assert rec.result.temperature["parameters"]["emissivity"] == 0.9
        t = photonlab.io.read(rec.output)
        assert t.dtype == np.float32
        # The single-frame chain gives the same bytes.
        f = photonlab.io.read(rec.input)
        want, _ = nuc.mire(f, calibration=f.metadata["camera"]["calibration"], emissivity=0.9)
        assert t.tobytes() == want.tobytes()
    # ir temperature on a folder (with a .seq among the frames), unit K.
    d = tmp_path / "withseq"
    shutil.copytree(flir_folder, d)
    (d / "seq3.seq").write_bytes(b"".join((flir_folder / f"frame_{k}.fff").read_bytes()
                                          for k in range(3)))
    rt = batch.temperature(d, tmp_path / "tpy", unit="K", jobs=2)
    lines = _cli_lines("ir", "temperature", "--input", d, "--unit", "K", "--out",
                       tmp_path / "tcli", "--json")
    assert rt.done == 4 and [rec.result.frames for rec in rt] == [1, 1, 1, 3]
    _same_outputs(tmp_path / "tpy", tmp_path / "tcli")
    for rec, ln in zip(rt, lines):
        # The same report but for the output directory's name.
        mine = dict(rec.result.as_dict(), output=ln["result"]["output"])
        assert mine == ln["result"] and rec.result.output == rec.output
    pages = list(photonlab.io.frames(tmp_path / "tpy" / "seq3.tiff"))
    single = photonlab.io.read(tmp_path / "tpy" / "frame_2.tiff")
    assert len(pages) == 3 and pages[2].tobytes() == single.tobytes()
    # Temperatures of a non-FLIR file fail for that file only.
    shutil.copy(tmp_path / "tpy" / "frame_0.tiff", d / "zz_plain.jpg")
    r = batch.tvline(d, tmp_path / "mixed", temperature=True)
    assert r.failed == 1 and r.failures[0].input.endswith("zz_plain.jpg")


def test_nuc_with_calibration_equals_cli_temperature(cli, assets, tmp_path):
    src = assets / "infrared" / "flir_t420.fff"
    f = photonlab.io.read(src)
    cal = f.metadata["camera"]["calibration"]
    t, info = nuc.mire(f, calibration=cal)
    rep = cli("nuc", "mire", "--input", src, "--temperature", "--out", tmp_path / "t.tiff",
              "--json")
    written = photonlab.io.read(tmp_path / "t.tiff")
    assert t.dtype == np.float32 == written.dtype and t.shape == f.shape
    assert t.tobytes() == np.asarray(written).tobytes()
    assert info.temperature == rep["temperature"] and info.s_star == rep["s_star"]
    # = ir.temperature of the corrected counts (unrounded: the float path of MIRE).
    counts, _ = nuc.mire(np.asarray(f, dtype=np.float32))
    ref, _ = photonlab.ir.temperature(counts, cal)
    assert t.tobytes() == ref.tobytes()
    # ... which is not the temperature of the rounded u16 counts exactly, nor of the raw counts.
    raw_t, _ = photonlab.ir.temperature(f, cal)
    assert not np.array_equal(raw_t, t)
    # ADMIRE with overrides, as `nuc admire --temperature --unit F --distance 3`.
    ta, ia = nuc.admire(f, calibration=cal, unit="F", object_distance=3.0)
    rep = cli("nuc", "admire", "--input", src, "--temperature", "--unit", "F", "--distance",
              "3", "--out", tmp_path / "a.tiff", "--json")
    assert ta.tobytes() == np.asarray(photonlab.io.read(tmp_path / "a.tiff")).tobytes()
    assert ia.temperature == rep["temperature"] and ia.temperature["unit"] == "F"
    assert ia.temperature["parameters"]["object_distance"] == 3.0
    # The baselines: counts first, then the model.
    tt, it = nuc.tvline(f, calibration=cal, unit="K")
    c, _ = nuc.tvline(np.asarray(f, dtype=np.float64))
    ref, _ = photonlab.ir.temperature(c.astype(np.float32), cal, unit="K")
    assert tt.tobytes() == ref.tobytes() and it.temperature["unit"] == "K"
    with pytest.raises(ValueError, match="emissivity"):
        nuc.mire(f, emissivity=0.9)  # an override needs the calibration
    with pytest.raises(ValueError, match="emissivity"):
        nuc.mire(f, calibration=cal, emissivity=0.0)
    with pytest.raises(ValueError, match="calibration"):
        nuc.mire(f, calibration={"planck_r1": 1.0})


def test_video_with_calibration_equals_cli_temperature(cli, assets, tmp_path):
    src = assets / "infrared" / "flir_t420.fff"
    frames, stack = [], []
    for k in range(5):
        data, counts = _flir_variant(src, k)
        frames.append(data)
        stack.append(counts)
    seq = tmp_path / "five.seq"
    seq.write_bytes(b"".join(frames))
    stack = np.stack(stack)
    cal = photonlab.io.read(src).metadata["camera"]["calibration"]
    rep = cli("nuc", "video", "--input", seq, "--temperature", "--window", "2", "--s", "fixed",
              "--out", tmp_path / "v.tiff", "--json")
    cli_frames = np.stack(list(photonlab.io.frames(tmp_path / "v.tiff")))
    assert cli_frames.dtype == np.float32 and cli_frames.shape == stack.shape
    vc = nuc.VideoCorrector(window=2, s="fixed", calibration=cal)
    got = []
    for f in stack:
        got.extend(vc.push(f))
    got.extend(vc.finish())
    streamed = np.stack(got)
    assert streamed.dtype == np.float32
    assert streamed.tobytes() == cli_frames.tobytes()
    whole, info = nuc.correct_video(stack, window=2, s="fixed", calibration=cal, info=True)
    assert whole.tobytes() == cli_frames.tobytes()
    assert info.temperature["per_frame"] == rep["temperature"]["per_frame"]
    assert info.s_per_frame == rep["s_per_frame"] == vc.scales
    assert info.flicker_after == pytest.approx(rep["flicker_after"], rel=1e-12)
    # One calibration per frame: frame 3 with another emissivity.
    other = dict(cal, emissivity=0.6)
    cals = [cal, cal, cal, other, cal]
    per, pinfo = nuc.correct_video(stack, window=2, s="fixed", calibration=cals, info=True)
    e = cal["emissivity"]
    assert [p["emissivity"] for p in pinfo.temperature["per_frame"]] == [e, e, e, 0.6, e]
    assert per[:3].tobytes() == whole[:3].tobytes() and not np.array_equal(per[3], whole[3])
    vc = nuc.VideoCorrector(window=2, s="fixed", calibration=cal)
    got = []
    for k, f in enumerate(stack):
        got.extend(vc.push(f, calibration=cals[k]))
    got.extend(vc.finish())
    assert np.stack(got).tobytes() == per.tobytes()
    # Without a calibration the corrector returns counts in the input dtype, as before.
    plain = nuc.correct_video(stack, window=2, s="fixed")
    assert plain.dtype == np.uint16
    with pytest.raises(ValueError, match="calibration"):
        nuc.VideoCorrector(window=2).push(stack[0], calibration=cal)
    with pytest.raises(ValueError, match="calibration"):
        nuc.correct_video(stack, calibration=[cal, cal])


def test_batch_releases_the_gil(assets, tmp_path, assert_gil_released):
    big = np.tile(np.asarray(photonlab.io.read(assets / "infrared" / "flir_t420.fff")), (3, 3))
    d = tmp_path / "big"
    d.mkdir()
    for k in range(2):
        photonlab.io.write(d / f"f{k}.tiff", big)
    r = assert_gil_released(lambda: batch.admire(d, tmp_path / "out", jobs=1))
    assert r.done == 2


def test_the_output_rules_are_the_clis(folder, tmp_path):
    # A user's folder: refused, its files kept, as `photonlab nuc mire --out user` does.
    user = tmp_path / "user"
    user.mkdir()
    (user / "b_megawave.png").write_bytes(b"precious")
    with pytest.raises(photonlab.Error, match="out .*not a photonlab output"):
        batch.mire(folder, user)
    assert (user / "b_megawave.png").read_bytes() == b"precious"
    # A device, or a link to one, is never an output folder.
    link = tmp_path / "null"
    link.symlink_to("/dev/null")
    for out in ("/dev/null", link):
        with pytest.raises(photonlab.Error, match="out"):
            batch.mire(folder, out)
    # A hard link to an input where an output would go: stopped before any file is written.
    out = tmp_path / "out"
    assert batch.tvline(folder, out).done == 4
    for p in out.iterdir():
        if not p.name.startswith("."):
            p.unlink()
    (out / "b_megawave.png").hardlink_to(folder / "b_megawave.png")
    before = (folder / "b_megawave.png").read_bytes()
    with pytest.raises(photonlab.Error, match="hard link to the input"):
        batch.mire(folder, out)
    assert _files(out) == ["b_megawave.png"]
    assert (folder / "b_megawave.png").read_bytes() == before
    # Every file failing leaves no folder behind.
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "a.png").write_bytes(b"not a png")
    r = batch.tvline(bad, tmp_path / "none")
    assert r.failed == 1 and not (tmp_path / "none").exists()

"""One parser, two front ends: every choice string the CLI accepts (the possible values its
``-h`` lists, and the free-form forms: scales, scale policies, patch extents, cap factors,
velocity densities with ``file:PATH``, code names) Python accepts too, with the numbers and
bytes of the CLI's ``--json`` run on the same input; and the strings the CLI refuses, Python
refuses (``photonlab.Error`` naming the keyword). The library parses both."""

import re
import subprocess

import numpy as np
import pytest

import photonlab
from photonlab import nuc

from conftest import ASSETS, _cli_path, ir_sequence


def possible_values(cli, command, flag):
    """The ``[possible values: …]`` of ``flag`` in ``photonlab COMMAND -h``."""
    lines = cli(*command, "-h", json_out=False).splitlines()
    start = next(i for i, line in enumerate(lines) if line.lstrip().startswith(flag + " "))
    block = [lines[start]]
    for line in lines[start + 1:]:
        if line.lstrip().startswith("-") or not line.strip():
            break
        block.append(line)
    m = re.search(r"\[possible values: ([^\]]+)\]", " ".join(block))
    assert m, f"{command} {flag} lists no possible values"
    return [v.strip() for v in m.group(1).split(",")]


def refused_by_cli(*args):
    """Whether the CLI refuses the arguments as a user error (exit code 2)."""
    p = subprocess.run([str(_cli_path()), *map(str, args)], capture_output=True, check=False)
    return p.returncode == 2 and p.stderr.strip() != b""


def same_fields(py, cli_json, skip=()):
    """Every field of the Python report is the CLI's, value for value."""
    keys = [k for k in py if k not in skip]
    assert keys
    assert {k: py[k] for k in keys} == {k: cli_json[k] for k in keys}


def read(path):
    return np.asarray(photonlab.io.read(path))


@pytest.fixture(scope="module")
def frame(tmp_path_factory):
    """A 64x96 crop of the bundled FLIR counts (uint16) and its TIFF."""
    counts = read(ASSETS / "infrared" / "flir_t420.fff")
    crop = np.ascontiguousarray(counts[40:104, 100:196])
    path = tmp_path_factory.mktemp("frame") / "crop.tiff"
    photonlab.io.write(path, crop)
    return crop, path


# --- NUC: single frames ------------------------------------------------------------------------

MIRE_SCALES = ["auto", "0", "1.5", "1e0"]


@pytest.mark.parametrize("s", MIRE_SCALES)
def test_mire_axes_and_scales_equal_the_cli(cli, frame, tmp_path, s):
    crop, path = frame
    for axis in possible_values(cli, ("nuc", "mire"), "--axis"):
        out, info = nuc.mire(crop, axis=axis, s=s)
        rep = cli("nuc", "mire", "--input", path, "--axis", axis, "--s", s,
                  "--out", tmp_path / "o.tiff", "--json")
        same_fields(info, rep)
        assert out.tobytes() == read(tmp_path / "o.tiff").tobytes()
    # A number is the same scale as its text.
    if s != "auto":
        assert nuc.mire(crop, s=float(s))[1] == nuc.mire(crop, s=s)[1]


def test_admire_rules_anchors_and_extents_equal_the_cli(cli, frame, tmp_path):
    crop, path = frame
    rules = possible_values(cli, ("nuc", "admire"), "--rule")
    assert "patch" in rules and "column-strip" in rules
    cases = [{"rule": r} for r in rules]
    cases += [{"anchor": a} for a in possible_values(cli, ("nuc", "admire"), "--anchor")]
    cases += [{"patch_along": p} for p in ("full", "square", "16")]
    cases += [{"rule": "thesis", "cap_factor": c} for c in ("inf", "0.5")]
    cases += [{"s": "1"}]
    for kw in cases:
        flags = [x for k, v in kw.items() for x in (f"--{k.replace('_', '-')}", v)]
        out, info = nuc.admire(crop, denoise=False, **kw)
        rep = cli("nuc", "admire", "--input", path, "--no-denoise", *flags,
                  "--out", tmp_path / "o.tiff", "--json")
        same_fields(info, rep)
        assert out.tobytes() == read(tmp_path / "o.tiff").tobytes(), kw
        # The folder form takes the same strings and writes the same bytes.
        b = photonlab.batch.admire([path], tmp_path / "b", denoise=False, **kw)
        assert b.done == 1, b.failures
        assert read(b[0].output).tobytes() == out.tobytes()
        same_fields(b[0].result, rep)
    # Numbers are their text.
    assert (nuc.admire(crop, denoise=False, patch_along=16)[0].tobytes()
            == nuc.admire(crop, denoise=False, patch_along="16")[0].tobytes())
    assert (nuc.admire(crop, denoise=False, rule="thesis", cap_factor=float("inf"))[1]
            == nuc.admire(crop, denoise=False, rule="thesis", cap_factor="inf")[1])


@pytest.mark.parametrize("command", ["tvline", "colstats", "stripes"])
def test_axes_of_the_baselines_and_measures_equal_the_cli(cli, frame, tmp_path, command):
    crop, path = frame
    for axis in possible_values(cli, ("nuc", command), "--axis"):
        if command == "stripes":
            rep = cli("nuc", "stripes", "--input", path, "--axis", axis, "--json")
            assert nuc.stripe_index(crop, axis) == rep["stripe_index_db"]
            assert nuc.line_coherence(crop, axis) == rep["line_coherence"]
            assert nuc.tv_line(crop, axis) == rep["tv_line"]
            continue
        out, info = getattr(nuc, command)(crop, axis=axis)
        rep = cli("nuc", command, "--input", path, "--axis", axis, "--out",
                  tmp_path / "o.tiff", "--json")
        assert dict(info) == rep
        assert out.tobytes() == read(tmp_path / "o.tiff").tobytes()


def test_denoise_axes_equal_the_cli(cli, frame, tmp_path):
    crop, path = frame
    for axis in possible_values(cli, ("denoise", "dct"), "--axis"):
        out, info = nuc.denoise_dct(crop, 20.0, anisotropic=2.0, axis=axis)
        rep = cli("denoise", "dct", "--input", path, "--sigma", "20", "--anisotropic", "2",
                  "--axis", axis, "--out", tmp_path / "o.tiff", "--json")
        same_fields(info, rep)
        assert out.tobytes() == read(tmp_path / "o.tiff").tobytes()


def test_nu_families_equal_the_cli(cli, frame, tmp_path):
    crop, path = frame
    families = possible_values(cli, ("nuc", "simulate"), "--family")
    assert "bowed" in families and len(families) == 5
    for family in families:
        for axis in possible_values(cli, ("nuc", "simulate"), "--axis"):
            bad, truth, info = nuc.simulate_nu(crop, strength=2.0, seed=3, family=family,
                                               axis=axis)
            rep = cli("nuc", "simulate", "--input", path, "--strength", "2", "--seed", "3",
                      "--family", family, "--axis", axis, "--out", tmp_path / "c.tiff",
                      "--truth", tmp_path / "t.tiff", "--json")
            same_fields(info, rep, skip=("photons", "correlation"))
            assert bad.tobytes() == read(tmp_path / "c.tiff").tobytes(), family
            assert truth.tobytes() == read(tmp_path / "t.tiff").tobytes()


# --- NUC: video --------------------------------------------------------------------------------

VIDEO_POLICIES = ["auto", "fixed", "tracked", "tracked:2:30", "tracked:1:0", "1.5"]


@pytest.fixture(scope="module")
def sequence(tmp_path_factory):
    stack = ir_sequence(10, 48, 64, cut=6, seed=2)
    raw = tmp_path_factory.mktemp("seq") / "in.raw"
    raw.write_bytes(stack.astype("<u2").tobytes())
    return stack, raw


@pytest.mark.parametrize("s", VIDEO_POLICIES)
def test_video_scale_policies_equal_the_cli(cli, sequence, tmp_path, s):
    stack, raw = sequence
    h, w = stack.shape[1:]
    whole, info = nuc.correct_video(stack, window=2, s=s, info=True)
    vc = nuc.VideoCorrector(window=2, s=s)
    streamed = [g for f in stack for g in vc.push(f)] + vc.finish()
    rep = cli("nuc", "video", "--input", raw, "--raw", f"{w}x{h}:u16le", "--out",
              tmp_path / "o", "--frame-ext", "raw", "--window", "2", "--s", s, "--json")
    frames = np.stack([np.frombuffer(p.read_bytes(), dtype="<u2").reshape(h, w)
                       for p in sorted((tmp_path / "o").glob("*.raw"))])
    assert whole.tobytes() == np.stack(streamed).tobytes() == frames.astype(np.uint16).tobytes()
    assert info.s_per_frame == rep["s_per_frame"] == vc.scales
    assert info.flicker_after == pytest.approx(rep["flicker_after"], rel=1e-12)


def test_the_video_default_policy_is_the_cli_default(cli, sequence, tmp_path):
    stack, raw = sequence
    h, w = stack.shape[1:]
    rep = cli("nuc", "video", "--input", raw, "--raw", f"{w}x{h}:u16le", "--out",
              tmp_path / "o", "--frame-ext", "raw", "--json")
    assert nuc.correct_video(stack, info=True)[1].s_per_frame == rep["s_per_frame"]


# --- Flutter shutter -----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def landscape(tmp_path_factory):
    camera = read(ASSETS / "images" / "camera.png")
    crop = np.ascontiguousarray(camera[100:228, 150:278])
    path = tmp_path_factory.mktemp("land") / "crop.png"
    photonlab.io.write(path, crop)
    return crop, path


def test_directions_and_boundaries_of_simulate_and_deblur_equal_the_cli(cli, landscape,
                                                                        tmp_path):
    crop, path = landscape
    directions = possible_values(cli, ("simulate",), "--direction")
    boundaries = possible_values(cli, ("simulate",), "--boundary")
    assert possible_values(cli, ("deblur",), "--direction") == directions
    assert possible_values(cli, ("deblur",), "--boundary") == boundaries
    for d in directions:
        for b in boundaries:
            sim = photonlab.simulate(crop, "agrawal", velocity=0.5, seed=2, direction=d,
                                     boundary=b)
            out = tmp_path / f"s_{d}_{b}"
            rep = cli("simulate", "--input", path, "--code", "agrawal", "--velocity", "0.5",
                      "--seed", "2", "--direction", d, "--boundary", b, "--out", out, "--json")
            for k in ("rmse", "psnr", "predicted_rmse", "noise_rmse", "bias_rmse"):
                assert sim[k] == (rep[k] if k in rep else rep["metrics"][k]), (d, b, k)
            assert sim.restored.tobytes() == read(out / "restored.tiff").tobytes()
            restored, info = photonlab.deblur(read(out / "acquired.tiff"), "agrawal",
                                              velocity=0.5, direction=d, boundary=b)
            rd = cli("deblur", "--input", out / "acquired.tiff", "--code", "agrawal",
                     "--velocity", "0.5", "--direction", d, "--boundary", b,
                     "--out", tmp_path / "d.tiff", "--json")
            same_fields(info, rd)
            assert restored.tobytes() == read(tmp_path / "d.tiff").tobytes()


def test_directions_of_the_velocity_estimate_equal_the_cli(cli, tmp_path):
    for d in possible_values(cli, ("estimate-velocity",), "--direction"):
        out = tmp_path / d
        cli("simulate", "--code", "agrawal", "--velocity", "1.3", "--direction", d,
            "--out", out, "--json")
        acq = read(out / "acquired.tiff")
        rep = cli("estimate-velocity", "--input", out / "acquired.tiff", "--code", "agrawal",
                  "--direction", d, "--json")
        assert dict(photonlab.estimate_motion(acq, "agrawal", direction=d)) == rep
        assert photonlab.estimate_velocity(acq, "agrawal", direction=d).velocity \
            == rep["speed"]


def _histogram(tmp_path):
    """A velocity histogram (``velocity,weight`` rows) under a directory with upper case."""
    d = tmp_path / "Velocity Data"
    d.mkdir(exist_ok=True)
    f = d / "Lines.CSV"
    f.write_text("velocity,weight\n0.25,1\n0.75,3\n1.5,2\n")
    return f


def test_a_density_file_keeps_the_case_of_its_path(cli, tmp_path):
    f = _histogram(tmp_path)
    d = photonlab.design(f"file:{f}", length=16, exposure_factor=5)
    rep = cli("design", "--density", f"file:{f}", "--length", "16", "--exposure-factor", "5",
              "--json")
    same_fields(d, rep)
    assert len(d.code) == 16


DENSITY_PARAMETERS = {
    "gaussian": {"sigma": 0.25},
    "uniform": {"vmax": 1.0},
    "trimodal": {"p0": 0.5, "speed": 2.0},
    "delta": {"speed": 1.0},
    "still-mixture": {"epsilon": 0.1, "speed": 2.0},
}


def _flags(params):
    return [x for k, v in params.items() for x in (f"--{k}", str(v))]


def test_every_density_form_evaluates_as_the_cli(cli, tmp_path):
    names = re.search(r"--density <([^>]+)>", cli("design", "-h", json_out=False)).group(1)
    forms = names.split("|")
    assert forms[-1] == "file:PATH" and set(forms[:-1]) == set(DENSITY_PARAMETERS)
    cases = [(name, p) for name, p in DENSITY_PARAMETERS.items()]
    # Names in any case and with blanks, as the library reads them; a file in upper case.
    cases += [("Gaussian", DENSITY_PARAMETERS["gaussian"]), (" STILL-MIXTURE ",
              DENSITY_PARAMETERS["still-mixture"]), (f"file:{_histogram(tmp_path)}", {})]
    for name, params in cases:
        e = photonlab.evaluate("agrawal", name, exposure_factor=5, points=21, **params)
        rep = cli("design", "--density", name, *_flags(params), "--evaluate", "agrawal",
                  "--exposure-factor", "5", "--points", "21", "--json")
        same_fields(e, rep)


def test_every_constraint_designs_as_the_cli(cli):
    for c in possible_values(cli, ("design",), "--constraint"):
        d = photonlab.design("gaussian", sigma=0.25, length=16, exposure_factor=5,
                             constraint=c)
        rep = cli("design", "--density", "gaussian", "--sigma", "0.25", "--length", "16",
                  "--exposure-factor", "5", "--constraint", c, "--json")
        same_fields(d, rep)
        assert d.constraint == c


def test_every_mip_table_parametrisation_equals_the_cli(cli):
    for fixed in possible_values(cli, ("mip-camera",), "--fixed"):
        rows = photonlab.mip_camera_table(fixed=fixed)
        cells = cli("mip-camera", "--table", "--fixed", fixed, "--json")
        flat = [c for row in rows for c in row]
        assert len(flat) == len(cells) == 25
        for py, c in zip(flat, cells):
            assert (py["exposure"], py["ratio"], py["path_length"], py["integration"]) == (
                c["exposure"], c["ratio"], c["path_length"], c["integration"])
            assert py["report"]["gain_vs_best_snapshot"] == c["gain_vs_best_snapshot"]


def test_every_code_name_equals_the_cli(cli):
    names = [c["name"] for c in cli("code", "list", "--json")]
    assert names == [c["name"] for c in photonlab.codes()]
    for name in names + [names[2].upper()]:
        # The still scene (v = 0): defined for every code, invertible or not at v = 1.
        r = photonlab.still_scene(name)
        same_fields(r, cli("snr", "--code", name, "--velocity", "0", "--json"))


def test_every_unit_equals_the_cli(cli, tmp_path):
    fff = ASSETS / "infrared" / "flir_t420.fff"
    img = photonlab.io.read(fff)
    cal = img.metadata["camera"]["calibration"]
    units = possible_values(cli, ("ir", "temperature"), "--unit")
    assert units == ["C", "K", "F"]
    for unit in units + ["k"]:
        t, info = photonlab.ir.temperature(img, cal, unit=unit)
        rep = cli("ir", "temperature", "--input", fff, "--unit", unit, "--out",
                  tmp_path / "t.tiff", "--json")
        assert info.unit == rep["per_frame"][0]["unit"] == unit.upper()
        assert t.tobytes() == read(tmp_path / "t.tiff").tobytes()


# --- The strings both refuse ---------------------------------------------------------------------

FRAME = np.asarray(((np.arange(40 * 48) * 37) % 4001).reshape(40, 48), dtype=np.uint16)
IMAGE = (np.arange(64 * 64, dtype=np.float32).reshape(64, 64) % 200)

# (keyword, bad value, the Python call, the CLI arguments before the flag, the flag)
REFUSED = [
    ("axis", v, lambda v: nuc.mire(FRAME, axis=v), ("nuc", "mire"), "--axis")
    for v in ("diagonal", "")
] + [
    ("s", v, lambda v: nuc.mire(FRAME, s=v), ("nuc", "mire"), "--s")
    for v in ("-1", "2000", "fixed", "tracked", "often", "")
] + [
    ("rule", v, lambda v: nuc.admire(FRAME, rule=v), ("nuc", "admire"), "--rule")
    for v in ("Thesis", "column_strip", "8x8", "")
] + [
    ("anchor", v, lambda v: nuc.admire(FRAME, anchor=v), ("nuc", "admire"), "--anchor")
    for v in ("Global", "s0")
] + [
    ("patch_along", v, lambda v: nuc.admire(FRAME, patch_along=v), ("nuc", "admire"),
     "--patch-along")
    for v in ("1", "0", "1000001", "long", "Full", "2.5")
] + [
    ("cap_factor", v, lambda v: nuc.admire(FRAME, cap_factor=v), ("nuc", "admire"),
     "--cap-factor")
    for v in ("-1", "1e7", "nan", "Inf", "lots")
] + [
    ("family", v, lambda v: nuc.simulate_nu(FRAME, family=v), ("nuc", "simulate"), "--family")
    for v in ("sine", "gain offset")
] + [
    ("s", v, lambda v: nuc.VideoCorrector(s=v), ("nuc", "video"), "--s")
    for v in ("Fixed", "tracked:2", "tracked:x:30", "tracked:2000:1", "-1", "often")
] + [
    ("direction", v, lambda v: photonlab.simulate(IMAGE, direction=v), ("simulate",),
     "--direction")
    for v in ("Rows", "diagonal", "row")
] + [
    ("boundary", v, lambda v: photonlab.simulate(IMAGE, boundary=v), ("simulate",),
     "--boundary")
    for v in ("periodic", "LSQ")
] + [
    ("density", v, lambda v: photonlab.design(v, sigma=0.25), ("design", "--sigma", "0.25"),
     "--density")
    for v in ("cauchy", "still_mixture", "FILE:h.csv", "file:", "")
] + [
    ("constraint", v, lambda v: photonlab.design("gaussian", sigma=0.25, constraint=v),
     ("design", "--sigma", "0.25", "--density", "gaussian"), "--constraint")
    for v in ("ternary", "Binary")
] + [
    ("fixed", v, lambda v: photonlab.mip_camera_table(fixed=v), ("mip-camera", "--table"),
     "--fixed")
    for v in ("time", "Velocity")
] + [
    ("code", v, lambda v: photonlab.snr(v), ("snr",), "--code")
    for v in ("barker",)
]


@pytest.mark.parametrize("name,value,call,before,flag", REFUSED,
                         ids=[f"{r[0]}={r[1]!r}" for r in REFUSED])
def test_both_refuse_the_same_strings(tmp_path, name, value, call, before, flag):
    src = tmp_path / "f.tiff"
    photonlab.io.write(src, FRAME)
    needs_io = before[0] in ("nuc",)
    io = ["--input", src, "--out", tmp_path / "o.tiff"] if needs_io else []
    if before[:2] == ("nuc", "video"):
        io = ["--input", src, "--out", tmp_path / "o"]
    if before[0] == "simulate":
        io = ["--code", "agrawal", "--out", tmp_path / "o"]
    assert refused_by_cli(*before, *io, f"{flag}={value}"), (flag, value)
    with pytest.raises(photonlab.Error, match=f"invalid {name}: "):
        call(value)


def test_a_density_takes_its_own_parameters_only_in_both(tmp_path):
    for params in ({"sigma": 0.25, "vmax": 1.0}, {}):
        assert refused_by_cli("design", "--density", "gaussian", *_flags(params))
        with pytest.raises(photonlab.Error, match="invalid density: "):
            photonlab.design("gaussian", **params)


def test_the_defaults_are_the_librarys(cli):
    """The Python signatures show the CLI flags' defaults (one library owns them)."""
    import inspect

    d = photonlab._native.defaults_py()
    sig = inspect.signature(nuc.mire).parameters
    assert (sig["s"].default, sig["s_max"].default, sig["margin"].default) == (
        d["mire"]["s"], d["mire"]["s_max"], d["mire"]["margin"])
    assert inspect.signature(nuc.admire).parameters["rule"].default == d["admire"]["rule"]
    assert inspect.signature(nuc.VideoCorrector).parameters["s"].default == d["video"]["s"]
    help_of = {
        ("nuc", "mire"): {"--s": d["mire"]["s"], "--s-max": d["mire"]["s_max"],
                          "--s-step": d["mire"]["s_step"]},
        ("nuc", "admire"): {"--rule": d["admire"]["rule"], "--gamma": d["admire"]["gamma"]},
        ("nuc", "video"): {"--s": d["video"]["s"], "--window": d["video"]["window"]},
        ("nuc", "simulate"): {"--family": d["simulate_nu"]["family"],
                              "--strength": d["simulate_nu"]["strength"]},
        ("simulate",): {"--snr": d["simulate"]["snr"], "--boundary": d["simulate"]["boundary"],
                        "--direction": d["simulate"]["direction"]},
    }
    for command, flags in help_of.items():
        text = cli(*command, "-h", json_out=False)
        for flag, want in flags.items():
            line = next(ln for ln in text.splitlines() if ln.lstrip().startswith(flag + " "))
            got = re.search(r"\[default: ([^\]]+)\]", line).group(1)
            number = isinstance(want, (int, float)) and not isinstance(want, bool)
            assert got == want if not number else float(got) == want, (command, flag, got)

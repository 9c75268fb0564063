"""Every capability of the CLI is reachable from Python: each leaf subcommand of
`photonlab --help`, walked recursively, maps to the Python callables that do its work, and each
of those exists, is callable and has a docstring. A new subcommand without a Python face fails
this test, and so does a mapping left behind by a removed subcommand."""

import importlib
import re

import pytest

import photonlab

# CLI path -> the Python callables that cover it (dotted, relative to the package); the
# folder form of a subcommand (`--input DIR`) is its photonlab.batch function.
PYTHON_FACE = {
    ("code", "list"): ["codes"],
    ("code", "show"): ["Code", "Code.spectrum"],
    ("snr",): ["snr", "burst", "still_scene"],
    ("snapshot",): ["best_snapshot", "snapshot_sweep"],
    ("mip-camera",): ["mip_camera", "mip_camera_table"],
    ("nuc", "mire"): ["nuc.mire", "batch.mire"],
    ("nuc", "admire"): ["nuc.admire", "batch.admire"],
    ("nuc", "tvline"): ["nuc.tvline", "batch.tvline"],
    ("nuc", "colstats"): ["nuc.colstats", "batch.colstats"],
    ("nuc", "simulate"): ["nuc.simulate_nu"],
    ("nuc", "sigma"): ["nuc.estimate_noise"],
    ("nuc", "stripes"): ["nuc.stripe_index", "nuc.line_coherence", "nuc.tv_line"],
    ("nuc", "video"): ["nuc.VideoCorrector", "nuc.correct_video", "io.frames"],
    ("ir", "info"): ["io.read", "io.Sequence", "io.Sequence.frame_info"],
    ("ir", "temperature"): ["ir.temperature", "ir.temperature_frames", "ir.temperature_file",
                            "io.read",
                            "batch.temperature", "dask.read_stack"],
    ("denoise", "dct"): ["denoise_dct", "batch.denoise_dct"],
    ("simulate",): ["simulate"],
    ("metrics",): ["metrics"],
    ("estimate-velocity",): ["estimate_velocity", "estimate_motion",
                             "estimate_velocity_per_line"],
    ("deblur",): ["deblur"],
    ("design",): ["design", "evaluate", "still_mixture"],
    ("reverse",): ["reverse"],
}

# Subcommands with no Python face, and why.
CLI_ONLY = {
    # The offline HTML tour of everything above on the bundled data: a report for people,
    # built from the same library calls the functions above wrap.
    ("demo",),
}


def _subcommands(cli, path):
    text = cli(*path, "--help", json_out=False)
    if "\nCommands:\n" not in text:
        return []
    block = text.split("\nCommands:\n", 1)[1].split("\n\n", 1)[0]
    names = [m.group(1) for m in re.finditer(r"^  (\S+)", block, re.M)]
    return [n for n in names if n != "help"]


def _leaves(cli, path=()):
    subs = _subcommands(cli, path)
    if not subs:
        return [path]
    out = []
    for s in subs:
        out += _leaves(cli, path + (s,))
    return out


def _resolve(dotted):
    obj = photonlab
    for part in dotted.split("."):
        if not hasattr(obj, part):
            # A submodule not imported by the package's __init__.
            obj = importlib.import_module(f"{obj.__name__}.{part}")
        else:
            obj = getattr(obj, part)
    return obj


def test_every_cli_subcommand_has_a_python_face(cli):
    leaves = set(_leaves(cli))
    assert ("nuc", "mire") in leaves and ("code", "list") in leaves, leaves  # the walk works
    missing = sorted(leaves - set(PYTHON_FACE) - CLI_ONLY)
    assert not missing, f"CLI subcommands with no Python function: {missing}"
    stale = sorted((set(PYTHON_FACE) | CLI_ONLY) - leaves)
    assert not stale, f"mappings for subcommands the CLI no longer has: {stale}"


@pytest.mark.parametrize("dotted", sorted({d for v in PYTHON_FACE.values() for d in v}))
def test_every_python_face_exists_and_is_documented(dotted):
    obj = _resolve(dotted)
    assert callable(obj), dotted
    doc = getattr(obj, "__doc__", None) or ""
    assert len(doc.strip()) > 20, f"{dotted} has no useful docstring"

"""Shared fixtures: the repository's assets and the `photonlab` CLI binary built from the same
sources (the reference the bindings must agree with byte for byte)."""

import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]
ASSETS = ROOT / "assets"


def _cli_path() -> pathlib.Path:
    env = os.environ.get("PHOTONLAB_BIN")
    if env:
        return pathlib.Path(env)
    return ROOT / "target" / "release" / "photonlab"


@pytest.fixture(scope="session")
def assets() -> pathlib.Path:
    assert (ASSETS / "infrared" / "flir_t420.fff").is_file(), "the repository's assets/ is missing"
    return ASSETS


@pytest.fixture(scope="session")
def cli():
    """Runs the CLI; returns its parsed --json output (or stdout when not JSON)."""
    exe = _cli_path()
    if not exe.is_file():
        pytest.fail(f"the photonlab binary is missing at {exe}: run `cargo build --release -p "
                    "photonlab-cli` or set PHOTONLAB_BIN (scripts/test-all.sh does it)")

    def run(*args, json_out=True, input_bytes=None):
        p = subprocess.run([str(exe), *map(str, args)], capture_output=True, input=input_bytes,
                           check=False)
        assert p.returncode == 0, p.stderr.decode()
        out = p.stdout.decode()
        return json.loads(out) if json_out else out

    return run


@pytest.fixture
def assert_gil_released():
    """Runs ``call()`` while another Python thread ticks every millisecond, asserts that a tick
    landed in the middle half of the call (with the GIL held no bytecode of that thread could
    run between the call's entry and its return), and returns the call's result."""
    import threading
    import time

    def check(call):
        stamps, done = [], threading.Event()

        def spin():
            while not done.is_set():
                stamps.append(time.perf_counter())
                time.sleep(0.001)

        t = threading.Thread(target=spin)
        t.start()
        time.sleep(0.01)
        t0 = time.perf_counter()
        try:
            result = call()
        finally:
            t1 = time.perf_counter()
            done.set()
            t.join()
        lo, hi = t0 + 0.25 * (t1 - t0), t0 + 0.75 * (t1 - t0)
        assert any(lo < s < hi for s in stamps), (t1 - t0, len(stamps))
        return result

    return check


def ir_sequence(frames: int, height: int, width: int, *, cut=None, seed=0) -> np.ndarray:
    """A synthetic infrared u16 sequence built from the bundled FLIR frame: the scene panning,
    fixed per-column gains and offsets (the stripes), a global gain jittering frame to frame
    (the flicker), Gaussian noise, and optionally a cut to the flipped scene at frame `cut`."""
    import photonlab

    counts = np.asarray(photonlab.io.read(ASSETS / "infrared" / "flir_t420.fff"), dtype=np.float64)
    reps = (-(-(height + frames) // counts.shape[0]), -(-(width + frames) // counts.shape[1]))
    scene = np.tile(counts, reps)
    other = scene[::-1, ::-1]
    rng = np.random.default_rng(seed)
    gain = 1.0 + 0.03 * rng.standard_normal(width)
    offset = 40.0 * rng.standard_normal(width)
    out = np.empty((frames, height, width), dtype=np.uint16)
    for t in range(frames):
        src = other if (cut is not None and t >= cut) else scene
        f = src[t // 2: t // 2 + height, t: t + width]
        jitter = 1.0 + 0.02 * np.sin(0.7 * t)
        f = (f - 14000.0) * gain[None, :] * jitter + 14000.0 + offset[None, :]
        f = f + 3.0 * rng.standard_normal(f.shape)
        out[t] = np.clip(np.rint(f), 0, 65535).astype(np.uint16)
    return out

#!/usr/bin/env python3
"""Reference temperatures of the bundled FLIR T420 frame from flirpy's `get_radiometric_image`.

Not run by CI; its output is committed and read by
`crates/photonlab-io/tests/flirpy_reference.rs`. Usage (a venv with flirpy from PyPI is
created on first use if flirpy is not importable):

    python3 bench/flirpy_reference.py [--venv /tmp/photonlab-flirpy-venv] [--flirpy 0.6.2]

writes `crates/photonlab-io/tests/data/flirpy_t420_reference.json`.

flirpy's `raw2temp` is per pixel: a pixel's temperature depends on its count only. So the
reference stores, for every distinct count present in the frame (1294 of them), the
temperature flirpy computed for the pixels with that count (checked equal across those
pixels), plus flirpy's min/max/mean over the whole frame: that covers every pixel of the
frame in 1/60 of the space.

Parameter sets. `flirpy_default` is flirpy's own reading of the file (`Fff(path).meta`), which
converts the stored kelvin temperatures to °C with 273.14 instead of 273.15 (flirpy 0.6.2
`_get_camera_info`, `get_float_kelvin`), so its reflected, atmospheric and window temperatures
are 0.01 K above the file's. Every other set starts from the file's values converted exactly
(K − 273.15), the values photonlab reads, then changes the object parameters it names
(photonlab's `TemperatureOptions` field names; flirpy meta keys in `flirpy_meta`). The
relative humidity is passed to flirpy as a fraction, as its `raw2temp` expects.
"""

import argparse
import datetime
import hashlib
import json
import os
import platform
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FRAME = os.path.join(ROOT, "assets", "infrared", "flir_t420.fff")
OUT = os.path.join(ROOT, "crates", "photonlab-io", "tests", "data", "flirpy_t420_reference.json")

# photonlab TemperatureOptions field -> flirpy meta key.
FLIRPY_KEY = {
    "emissivity": "Emissivity",
    "object_distance": "Object Distance",
    "reflected_temperature": "Reflected Apparent Temperature",
    "atmospheric_temperature": "Atmospheric Temperature",
    "relative_humidity": "Relative Humidity",
    "ir_window_temperature": "IR Window Temperature",
    "ir_window_transmission": "IR Window Transmission",
}

SETS = [
    ("flirpy_default", "flirpy's own metadata of the file (temperatures 0.01 K high, see docstring)", None),
    ("file_values", "the file's object parameters converted exactly (distance 0: tau = 1)", {}),
    (
        "near_humid",
        "5 m through humid warm air, lower emissivity",
        {
            "emissivity": 0.90,
            "object_distance": 5.0,
            "relative_humidity": 0.80,
            "atmospheric_temperature": 30.0,
            "reflected_temperature": 25.0,
        },
    ),
    (
        "far_dry",
        "50 m through dry cool air",
        {
            "emissivity": 0.98,
            "object_distance": 50.0,
            "relative_humidity": 0.20,
            "atmospheric_temperature": 10.0,
            "reflected_temperature": 15.0,
        },
    ),
    (
        "ir_window",
        "an external IR window (transmission 0.85 at 35 C), 2 m",
        {
            "object_distance": 2.0,
            "ir_window_transmission": 0.85,
            "ir_window_temperature": 35.0,
            "relative_humidity": 0.5,
        },
    ),
    (
        "low_emissivity_cold_sky",
        "emissivity 0.6 reflecting a cold -10 C surrounding, 1 m",
        {
            "emissivity": 0.6,
            "reflected_temperature": -10.0,
            "object_distance": 1.0,
            "relative_humidity": 0.4,
            "atmospheric_temperature": 20.0,
        },
    ),
]


def ensure_flirpy(venv, version):
    try:
        import flirpy  # noqa: F401

        return
    except ImportError:
        pass
    py = os.path.join(venv, "bin", "python")
    if not os.path.exists(py):
        subprocess.check_call([sys.executable, "-m", "venv", venv])
    subprocess.check_call([py, "-m", "pip", "install", "-q", f"flirpy=={version}"])
    os.execv(py, [py, os.path.abspath(__file__)] + sys.argv[1:])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--venv", default="/tmp/photonlab-flirpy-venv")
    ap.add_argument("--flirpy", default="0.6.2", help="flirpy version to install")
    ap.add_argument("--out", default=OUT)
    args = ap.parse_args()
    ensure_flirpy(args.venv, args.flirpy)

    from importlib.metadata import version

    import numpy as np
    from flirpy.io.fff import Fff

    f = Fff(FRAME)
    counts = f.get_image().astype(np.int64)
    distinct = np.unique(counts)
    own = dict(f.meta)
    exact = dict(own)
    # The stored kelvin values, converted exactly (flirpy used 273.14).
    for key in ("Reflected Apparent Temperature", "Atmospheric Temperature", "IR Window Temperature"):
        exact[key] = own[key] + 273.14 - 273.15

    sets = []
    for name, description, overrides in SETS:
        meta = dict(own) if overrides is None else dict(exact)
        for field, value in (overrides or {}).items():
            meta[FLIRPY_KEY[field]] = value
        t = f.get_radiometric_image(meta=meta)
        by_count = []
        for c in distinct:
            vals = t[counts == c]
            assert np.all(vals == vals[0]), f"{name}: count {c} maps to several temperatures"
            by_count.append(float(vals[0]))
        sets.append(
            {
                "name": name,
                "description": description,
                "exact_inputs": overrides is not None,
                "overrides": overrides or {},
                "flirpy_meta": {k: float(meta[k]) for k in FLIRPY_KEY.values()},
                "frame_min_c": float(t.min()),
                "frame_max_c": float(t.max()),
                "frame_mean_c": float(t.mean()),
                "temperatures_c": by_count,
            }
        )
        print(f"{name:24s} min {t.min():.6f} max {t.max():.6f} mean {t.mean():.6f} C")

    with open(FRAME, "rb") as fh:
        sha = hashlib.sha256(fh.read()).hexdigest()
    doc = {
        "provenance": {
            "generator": "bench/flirpy_reference.py",
            "command": "python3 bench/flirpy_reference.py",
            "function": "flirpy.io.fff.Fff(path).get_radiometric_image(meta=...)",
            "flirpy_version": version("flirpy"),
            "numpy_version": np.__version__,
            "python_version": platform.python_version(),
            "date": datetime.date.today().isoformat(),
            "input": "assets/infrared/flir_t420.fff",
            "input_sha256": sha,
        },
        "frame": {
            "width": int(counts.shape[1]),
            "height": int(counts.shape[0]),
            "distinct_counts": [int(c) for c in distinct],
        },
        "parameter_sets": sets,
    }
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    with open(args.out, "w") as fh:
        json.dump(doc, fh, indent=1)
        fh.write("\n")
    print(f"wrote {os.path.relpath(args.out, ROOT)}")


if __name__ == "__main__":
    main()

"""Peer stripe-removal tools for the NUC benchmark (not run by CI).

Runs algotom's `remove_stripe_based_sorting` (Vo et al., Opt. Express 26, 2018, algorithm 3)
and `remove_stripe_based_wavelet_fft` (Münch et al., Opt. Express 17, 2009) on the corrupted
frames that `nuc_quality --export` wrote, and writes their outputs back for the
Rust side to score with the same RMSE^CI:

    WORK/manifest.csv               case,file,axis   (written by the Rust example)
    WORK/cases/CASE.npy             float32 frames
    WORK/peers/METHOD/CASE.npy      float32 outputs  (written here)
    WORK/peer_times.csv             method,case,ms   (wall time of the call alone)
    WORK/peers.json                 versions and parameters

algotom treats stripes as vertical (the angular axis of a sinogram is axis 0), which is the
`columns` axis; `rows` frames are transposed in and out. Each method runs with algotom's
defaults and with one stronger setting, so that the comparison does not rest on defaults.

Setup (once): python3 -m venv bench/.venv && bench/.venv/bin/pip install algotom==1.7.0
Usage: bench/.venv/bin/python bench/nuc_peers.py bench/work   (or bench/nuc_benchmark.sh)
"""
import csv
import json
import os
import sys
import time
import warnings

import numpy as np

warnings.filterwarnings("ignore")
import algotom  # noqa: E402
import algotom.prep.removal as rem  # noqa: E402
import pywt  # noqa: E402
import scipy  # noqa: E402

METHODS = {
    # name: (function, keyword arguments)
    "algotom-sorting": (rem.remove_stripe_based_sorting, {"size": 21, "dim": 1}),
    "algotom-sorting-41": (rem.remove_stripe_based_sorting, {"size": 41, "dim": 1}),
    "algotom-wavelet-fft": (rem.remove_stripe_based_wavelet_fft, {"level": 5, "size": 1}),
    "algotom-wavelet-fft-3": (rem.remove_stripe_based_wavelet_fft, {"level": 5, "size": 3}),
}


def main(work):
    with open(os.path.join(work, "manifest.csv")) as f:
        cases = list(csv.DictReader(f))
    only = sys.argv[2].split(",") if len(sys.argv) > 2 else list(METHODS)
    times = []
    for name in only:
        fn, kw = METHODS[name]
        out_dir = os.path.join(work, "peers", name)
        os.makedirs(out_dir, exist_ok=True)
        t_all = time.perf_counter()
        for k, c in enumerate(cases):
            a = np.load(os.path.join(work, "cases", c["file"])).astype(np.float32)
            rows = c["axis"] == "rows"
            x = np.ascontiguousarray(a.T) if rows else a
            t = time.perf_counter()
            y = fn(x, **kw)
            ms = (time.perf_counter() - t) * 1e3
            y = np.asarray(y, dtype=np.float32)
            if rows:
                y = y.T
            # C order always (the sorting method returns a Fortran-ordered array).
            y = np.ascontiguousarray(y)
            np.save(os.path.join(out_dir, c["file"]), y)
            times.append((name, c["case"], ms))
            if k % 500 == 499:
                print(f"{name}: {k + 1}/{len(cases)}", file=sys.stderr, flush=True)
        print(f"{name}: {len(cases)} frames in {time.perf_counter() - t_all:.1f} s", file=sys.stderr)
    path = os.path.join(work, "peer_times.csv")
    old = []
    if os.path.exists(path):
        with open(path) as f:
            old = [r for r in csv.reader(f)][1:]
        old = [r for r in old if r[0] not in only]
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["method", "case", "ms"])
        w.writerows(old)
        w.writerows((n, c, f"{ms:.3f}") for n, c, ms in times)
    with open(os.path.join(work, "peers.json"), "w") as f:
        json.dump(
            {
                "algotom": algotom.__version__ if hasattr(algotom, "__version__") else "1.7.0",
                "numpy": np.__version__,
                "scipy": scipy.__version__,
                "pywavelets": pywt.__version__,
                "methods": {n: {"function": fn.__name__, **kw} for n, (fn, kw) in METHODS.items()},
            },
            f,
            indent=2,
        )


if __name__ == "__main__":
    main(sys.argv[1])

"""Python overhead of photonlab.nuc.mire on a 640x512 u16 frame against the Rust library call.

The frame is the bundled FLIR T420 frame mirror-tiled to 640x512, the frame of the criterion
bench (crates/photonlab-nuc/benches/nuc.rs) and of `nuc_timing auto-min`, which times the same
library call (`photonlab_nuc::mire` with default settings, fresh buffers) from Rust. The two are
run alternately, several rounds, and the medians and minima reported. Not a test: timings on a
shared machine vary; say the load when quoting them.

    python bench/py_overhead.py [rounds]
"""
import os
import pathlib
import re
import subprocess
import sys
import time

import numpy as np

import photonlab

ROOT = pathlib.Path(__file__).resolve().parents[1]


def frame(w=640, h=512):
    t = np.asarray(photonlab.io.read(ROOT / "assets/infrared/flir_t420.fff"))
    th, tw = t.shape

    def m(i, n):
        k = i % (2 * n)
        return np.where(k < n, k, 2 * n - 1 - k)

    return t[m(np.arange(h), th)[:, None], m(np.arange(w), tw)[None, :]]


def py_times(f, n):
    out = []
    for _ in range(n):
        s = time.perf_counter()
        photonlab.nuc.mire(f)
        out.append((time.perf_counter() - s) * 1e3)
    return out


def rust_times(n):
    exe = ROOT / "target/release/examples/nuc_timing"
    if not exe.exists():
        subprocess.run(["cargo", "build", "--release", "-p", "photonlab-nuc", "--example",
                        "nuc_timing"], cwd=ROOT, check=True)
    p = subprocess.run([str(exe), "auto-min", str(n)], capture_output=True, text=True,
                       check=True, cwd=ROOT)
    mn, med = map(float, re.findall(r"min ([0-9.]+) ms, median ([0-9.]+) ms", p.stdout)[0])
    return mn, med


def main():
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    f = frame()
    assert f.shape == (512, 640) and f.dtype == np.uint16
    photonlab.nuc.mire(f)  # warm-up
    py_all, rust_med, rust_min = [], [], []
    for _ in range(rounds):
        py_all += py_times(f, 30)
        mn, med = rust_times(30)
        rust_min.append(mn)
        rust_med.append(med)
    py_all.sort()
    pm, pmin = py_all[len(py_all) // 2], py_all[0]
    rm, rmin = float(np.median(rust_med)), min(rust_min)
    print(f"load average: {os.getloadavg()}")
    print(f"python nuc.mire 640x512 u16: median {pm:.2f} ms, min {pmin:.2f} ms "
          f"({len(py_all)} calls)")
    print(f"rust   mire (library):       median {rm:.2f} ms, min {rmin:.2f} ms "
          f"(median of {rounds} medians of 30)")
    print(f"overhead: median {100 * (pm / rm - 1):+.1f}%, min {100 * (pmin / rmin - 1):+.1f}%")


if __name__ == "__main__":
    main()

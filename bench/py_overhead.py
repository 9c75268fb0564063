"""Python overhead of photonlab.nuc.mire on a 640x512 u16 frame against the Rust library call.

The frame is the bundled FLIR T420 frame mirror-tiled to 640x512, the frame of the criterion
bench (crates/photonlab-nuc/benches/nuc.rs) and of `nuc_timing`, which times the same library
call (`photonlab_nuc::mire` with default settings on a ready f32 image, fresh buffers) from
Rust. `nuc_timing serve` stays running beside this script and makes one library call per line
it reads, so every Python call is paired with a Rust call made right after it: a noisy host
then slows both alike, and the median of the pairs' ratios is the overhead. The Python call
includes everything a user pays: reading the uint16 array into f32 planes, the library call,
rounding back to uint16, the JSON report and its Python object. A third series, `u16`, makes
the same dtype conversions in Rust (the cost any caller holding 16-bit samples pays, the CLI
too), so that what the binding itself adds is the ratio of the Python call to it. Not a test: timings on a
shared machine vary; say the load when quoting them.

    python bench/py_overhead.py [pairs]
"""
import os
import pathlib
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


def nuc_timing():
    exe = ROOT / "target/release/examples/nuc_timing"
    if not exe.exists():
        subprocess.run(["cargo", "build", "--release", "-p", "photonlab-nuc", "--example",
                        "nuc_timing"], cwd=ROOT, check=True)
    return subprocess.Popen([str(exe), "serve"], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            text=True, cwd=ROOT)


def rust_call(p, what="go"):
    p.stdin.write(what + "\n")
    p.stdin.flush()
    return float(p.stdout.readline())


def py_call(f):
    s = time.perf_counter()
    photonlab.nuc.mire(f)
    return (time.perf_counter() - s) * 1e3


def main():
    pairs = int(sys.argv[1]) if len(sys.argv) > 1 else 300
    f = frame()
    assert f.shape == (512, 640) and f.dtype == np.uint16
    server = nuc_timing()
    try:
        for _ in range(10):  # warm-up: pools, plans, page cache
            py_call(f)
            rust_call(server)
        py, rust, rust16 = [], [], []
        for k in range(pairs):
            # Alternate which side goes first, so neither always follows the other's frees.
            if k % 2:
                py.append(py_call(f))
                rust.append(rust_call(server))
                rust16.append(rust_call(server, "u16"))
            else:
                rust16.append(rust_call(server, "u16"))
                rust.append(rust_call(server))
                py.append(py_call(f))
        server.stdin.write("quit\n")
        server.stdin.flush()
    finally:
        server.wait(timeout=30)
    py, rust, rust16 = np.array(py), np.array(rust), np.array(rust16)
    ratio = py / rust
    q = lambda a, p: float(np.percentile(a, p))
    print(f"load average: {os.getloadavg()}")
    print(f"python nuc.mire 640x512 u16: median {np.median(py):.2f} ms, "
          f"quartiles [{q(py, 25):.2f}, {q(py, 75):.2f}], min {py.min():.2f} ms ({pairs} calls)")
    print(f"rust   mire (library):       median {np.median(rust):.2f} ms, "
          f"quartiles [{q(rust, 25):.2f}, {q(rust, 75):.2f}], min {rust.min():.2f} ms")
    print(f"overhead: median of the pairs' ratios {100 * (np.median(ratio) - 1):+.1f}% "
          f"(quartiles [{100 * (q(ratio, 25) - 1):+.1f}%, {100 * (q(ratio, 75) - 1):+.1f}%]); "
          f"of the medians {100 * (np.median(py) / np.median(rust) - 1):+.1f}%; "
          f"of the minima {100 * (py.min() / rust.min() - 1):+.1f}%")
    r16 = py / rust16
    print(f"rust   u16 -> mire -> u16:   median {np.median(rust16):.2f} ms, "
          f"quartiles [{q(rust16, 25):.2f}, {q(rust16, 75):.2f}], min {rust16.min():.2f} ms")
    print(f"binding alone (python over rust u16 -> u16): median of ratios "
          f"{100 * (np.median(r16) - 1):+.1f}% (quartiles [{100 * (q(r16, 25) - 1):+.1f}%, "
          f"{100 * (q(r16, 75) - 1):+.1f}%])")


if __name__ == "__main__":
    main()

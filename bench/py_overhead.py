"""Python overhead of photonlab.nuc.mire on a 640x512 u16 frame against the Rust library call.

The frame is the bundled FLIR T420 frame mirror-tiled to 640x512, the frame of the criterion
bench (crates/photonlab-nuc/benches/nuc.rs) and of `nuc_timing`, which times the same library
call (`photonlab_nuc::mire` with default settings on a ready f32 image, fresh buffers) from
Rust. `nuc_timing serve` stays running beside this script and makes one library call per line
it reads. The calls are made in blocks (B Python calls, B library calls, B `u16` calls, a
50 ms rest before each block), the blocks of the three series alternating R times: a drifting
host then weighs on all three alike, and no call runs while the other process's thread pool
is still awake. (An earlier version paired single calls; the pool that had just finished
spins for a while before sleeping, and on 2 cores that slowed whichever call came next by
2-3%: an artefact of the harness, not a cost a user pays.) The overhead is the median over
the rounds of the ratio of the block medians.

The Python call includes everything a user pays: reading the uint16 array into f32 planes,
the library call, rounding back to uint16, the JSON report and its Python object. The `u16`
series makes the same dtype conversions in Rust (`Image::from_u16`, `mire`,
`to_u16_interleaved`: what a Rust caller holding the same 16-bit frame pays, the CLI too), so
the ratio of the Python call to it is what the binding itself adds. Not a test: timings on a
shared machine vary; say the load when quoting them.

    python bench/py_overhead.py [calls_per_block] [rounds]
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
    exe = ROOT / "target/release/nuc_timing"
    if not exe.exists():
        subprocess.run(["cargo", "build", "--release", "-p", "photonlab-experiments", "--bin",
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
    block = int(sys.argv[1]) if len(sys.argv) > 1 else 30
    rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 10
    f = frame()
    assert f.shape == (512, 640) and f.dtype == np.uint16
    server = nuc_timing()
    series = {"python": [], "rust": [], "u16": []}
    ratios = {"rust": [], "u16": []}
    try:
        for _ in range(10):  # warm-up: pools, plans, page cache
            py_call(f)
            rust_call(server)
            rust_call(server, "u16")
        for _ in range(rounds):
            medians = {}
            for name, call in (("python", lambda: py_call(f)),
                               ("rust", lambda: rust_call(server)),
                               ("u16", lambda: rust_call(server, "u16"))):
                time.sleep(0.05)  # both thread pools asleep before the block starts
                t = [call() for _ in range(block)]
                series[name] += t
                medians[name] = float(np.median(t))
            for name in ratios:
                ratios[name].append(medians["python"] / medians[name])
        server.stdin.write("quit\n")
        server.stdin.flush()
    finally:
        server.wait(timeout=30)
    q = lambda a, p: float(np.percentile(a, p))
    print(f"load average: {os.getloadavg()}; {rounds} rounds of {block} calls per series")
    labels = {"python": "python nuc.mire 640x512 u16", "rust": "rust   mire (library, f32)",
              "u16": "rust   u16 -> mire -> u16"}
    for name, t in series.items():
        a = np.array(t)
        print(f"{labels[name]:28s} median {np.median(a):.2f} ms, quartiles "
              f"[{q(a, 25):.2f}, {q(a, 75):.2f}], min {a.min():.2f} ms")
    for name, what in (("rust", "over the library call on a ready f32 image"),
                       ("u16", "over the same u16 -> u16 call in Rust (the binding alone)")):
        r = 100 * (np.array(ratios[name]) - 1)
        print(f"overhead {what}: median {np.median(r):+.1f}% "
              f"(rounds {r.min():+.1f}% to {r.max():+.1f}%)")


if __name__ == "__main__":
    main()

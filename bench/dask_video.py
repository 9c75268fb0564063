"""photonlab.dask.correct_video on an N-frame 640x512 u16 Zarr stack on a 2-process LocalCluster
(1 thread each) against `photonlab nuc video --s fixed` on the same frames (raw stream in,
multi-page TIFF out), frames per second of both. Not a test; quote the load.

    python bench/dask_video.py [frames] [chunk] [codec] [rounds]

codec: "default" (Zarr's default compressor, zstd in Zarr 3) or "none" (uncompressed chunks, the
same bytes on disk as the CLI's raw input and TIFF output).
"""
import os
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "crates/photonlab-py/tests"))

import dask.array as da  # noqa: E402
from distributed import Client, LocalCluster  # noqa: E402

import photonlab  # noqa: E402
import photonlab.dask  # noqa: E402
from conftest import ir_sequence  # noqa: E402


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 1000
    chunk = int(sys.argv[2]) if len(sys.argv) > 2 else 100
    codec = sys.argv[3] if len(sys.argv) > 3 else "default"
    zkw = {} if codec == "default" else {"compressors": None}
    rounds = int(sys.argv[4]) if len(sys.argv) > 4 else 3
    h, w = 512, 640
    stack = ir_sequence(n, h, w, cut=n // 2, seed=2)
    with tempfile.TemporaryDirectory(dir=ROOT / "target") as d:
        d = pathlib.Path(d)
        da.from_array(stack, chunks=(chunk, h, w)).to_zarr(str(d / "in.zarr"), **zkw)
        (d / "in.raw").write_bytes(stack.astype("<u2").tobytes())
        cli = ROOT / "target/release/photonlab"
        cli_t, dask_t = [], []
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                          dashboard_address=None) as cluster, Client(cluster):
            x = da.from_zarr(str(d / "in.zarr"))
            # Warm the workers (imports) on a tiny stack first.
            photonlab.dask.correct_video(x[:20], window=8).compute()
            # Alternate the two, `rounds` times each: medians and ranges, same conditions.
            for r in range(rounds):
                s = time.perf_counter()
                subprocess.run([str(cli), "nuc", "video", "--input", str(d / "in.raw"), "--raw",
                                f"{w}x{h}:u16le", "--out", str(d / "cli.tiff"), "--s", "fixed",
                                "--json"], check=True, capture_output=True)
                cli_t.append(time.perf_counter() - s)
                out = d / f"out{r}.zarr"
                s = time.perf_counter()
                photonlab.dask.correct_video(x, window=8, s="fixed").to_zarr(str(out), **zkw)
                dask_t.append(time.perf_counter() - s)
        got = np.asarray(da.from_zarr(str(d / "out0.zarr")))
        ref = np.stack(list(photonlab.io.frames(d / "cli.tiff")))
        same = got.tobytes() == ref.tobytes()
    cli_s, dask_s = float(np.median(cli_t)), float(np.median(dask_t))
    print(f"load average: {os.getloadavg()}")
    print(f"{n} frames 640x512 u16, window 8, s fixed, chunks of {chunk}, Zarr codec {codec}")
    def fps(ts):
        return f"{n / max(ts):.1f}-{n / min(ts):.1f}"

    print(f"photonlab nuc video (raw in, TIFF out): median {cli_s:.2f} s = {n / cli_s:.1f} fps "
          f"(range {fps(cli_t)} over {rounds} runs)")
    print(f"photonlab.dask.correct_video, 2 procs x 1 thread, Zarr in/out: median {dask_s:.2f} s "
          f"= {n / dask_s:.1f} fps (range {fps(dask_t)}; {100 * cli_s / dask_s:.0f}% of the CLI)")
    print(f"byte-identical to the CLI: {same}")


if __name__ == "__main__":
    main()

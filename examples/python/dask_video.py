"""Video NUC of a Zarr archive on a Dask cluster, bit-identical to `photonlab nuc video`.

    pip install './crates/photonlab-py[test]'
    python examples/python/dask_video.py
"""
import tempfile

import dask.array as da
import numpy as np
from distributed import Client, LocalCluster

import photonlab
import photonlab.dask

if __name__ == "__main__":
    frame = np.asarray(photonlab.io.read("assets/infrared/flir_t420.fff"))
    rng = np.random.default_rng(0)
    stack = np.stack([np.clip(frame * (1 + 0.02 * rng.standard_normal()), 0, 65535)
                      for _ in range(64)]).astype(np.uint16)
    with tempfile.TemporaryDirectory() as d, LocalCluster(n_workers=2, threads_per_worker=1) as cl, Client(cl):
        da.from_array(stack, chunks=(16,) + stack.shape[1:]).to_zarr(f"{d}/in.zarr")
        x = da.from_zarr(f"{d}/in.zarr")
        photonlab.dask.correct_video(x, window=8, s="fixed").to_zarr(f"{d}/out.zarr")
        got = np.asarray(da.from_zarr(f"{d}/out.zarr"))
        print("identical to the single-process corrector:",
              np.array_equal(got, photonlab.nuc.correct_video(stack, window=8, s="fixed")))
        # A strip 512 pixels along the blur: at |v| = 1.5 the 52-slot codes need 320 of them.
        table = photonlab.dask.simulate_sweep(
            np.asarray(photonlab.io.read("assets/images/camera.png"))[:64, :],
            codes=["agrawal", "random"], velocities=[0.5, 1.0, 1.5], seeds=range(4))
        print(table)

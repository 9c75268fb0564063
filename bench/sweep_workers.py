"""photonlab.dask.simulate_sweep of 64 simulations (512x512 camera.png; 2 codes x 4 velocities x
8 seeds) on a LocalCluster of 1 and of 2 worker processes (1 thread each, threads=1 per task).
Not a test; quote the load.

    python bench/sweep_workers.py
"""
import os
import pathlib
import time

import numpy as np
from distributed import Client, LocalCluster

import photonlab
import photonlab.dask

ROOT = pathlib.Path(__file__).resolve().parents[1]


def main():
    cam = np.asarray(photonlab.io.read(ROOT / "assets/images/camera.png"))
    grid = dict(codes=["agrawal", "snapshot"], velocities=[0.5, 0.8, 1.1, 1.4],
                seeds=list(range(8)))
    tables = {}
    for workers in (1, 2):
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                          dashboard_address=None) as cluster, Client(cluster):
            photonlab.dask.simulate_sweep(cam[:64, :256], codes=["agrawal"], as_frame=False)
            s = time.perf_counter()
            tables[workers] = photonlab.dask.simulate_sweep(cam, threads=1, as_frame=False,
                                                            **grid)
            t = time.perf_counter() - s
        print(f"{workers} worker(s): 64 simulations in {t:.2f} s ({64 / t:.1f} per s)")
    print("identical tables:", tables[1] == tables[2])
    print(f"load average: {os.getloadavg()}")


if __name__ == "__main__":
    main()

"""The Dask farm's overhead over a single-process render, on a LocalCluster of this machine.

    python3 bench/farm/overhead.py [SCENE] [--tiles 8 16] [--runs 3] [--width W]

Single process: `lucent.load(SCENE).render(threads=CORES)` (load, BVH build and render, as a
script would). Farm: `lucent.farm.render(SCENE, client, tiles=N)` on an already running
LocalCluster of CORES single-threaded worker processes, the file touched before each run, so
every worker loads the scene and builds its BVH again (the farm's real cost), plus the
assembly. The runs interleave; medians are printed, with the images checked bit-identical.
"""

import argparse
import os
import pathlib
import statistics
import time

import numpy as np

import lucent
import lucent.farm
from distributed import Client, LocalCluster

REPO = pathlib.Path(__file__).resolve().parents[2]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("scene", nargs="?", default=str(REPO / "scenes" / "appearance.yaml"))
    parser.add_argument("--tiles", type=int, nargs="+", default=[8, 16])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--width", type=int)
    args = parser.parse_args()
    cores = len(os.sched_getaffinity(0))
    started = time.perf_counter()
    cluster = LocalCluster(n_workers=cores, threads_per_worker=1, processes=True, dashboard_address=None)
    client = Client(cluster)
    print(f"LocalCluster of {cores} workers up in {time.perf_counter() - started:.2f} s")
    times = {"single": []}
    times.update({n: [] for n in args.tiles})
    reference = None
    for run in range(args.runs):
        t = time.perf_counter()
        image = lucent.load(args.scene).render(width=args.width, threads=cores)
        times["single"].append(time.perf_counter() - t)
        reference = image
        for n in args.tiles:
            # A new modification time: the workers' caches miss, as for a new scene.
            os.utime(args.scene)
            t = time.perf_counter()
            image = lucent.farm.render(args.scene, client, tiles=n, width=args.width)
            times[n].append(time.perf_counter() - t)
            assert np.array_equal(image, reference), "farm image differs"
    single = statistics.median(times["single"])
    print(f"{'':>14} {'median s':>9} {'runs':>30}")
    print(f"{'single process':>14} {single:9.3f} {' '.join(f'{x:.3f}' for x in times['single']):>30}")
    for n in args.tiles:
        m = statistics.median(times[n])
        print(f"{f'farm, {n} tiles':>14} {m:9.3f} {' '.join(f'{x:.3f}' for x in times[n]):>30}  overhead {100 * (m / single - 1):+.1f}%")
    client.close()
    cluster.close()


if __name__ == "__main__":
    main()

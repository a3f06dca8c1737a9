"""The Dask rows of tools/bench: a terrain written to an uncompressed Zarr store in
chunks of 1024 x 1024 vertices, by Dask on a distributed.LocalCluster of 1, 2 and 4
worker processes (one thread each), and by one process computing the same chunks with
texfrac.terrain_tile on a thread pool of the same number of cores (at most the machine's).

    .venv/bin/python tools/bench-dask.py LEVEL [DIR]

prints one JSON object a line: {"run": "single", "threads": T, "seconds": S} and
{"run": "dask", "workers": W, "peer_threads": T, "default_environ": B, "seconds": S}
(the last run with distributed's MALLOC_TRIM_THRESHOLD_ left unset), each the best of two, the store written
under DIR and deleted. DIR defaults to /dev/shm (memory), so that the times are those of
computing and storing the chunks rather than of the disk's writeback, which moved them
by 30% from run to run; target/bench where there is no /dev/shm.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import dask
import distributed
import numpy as np
import zarr

import texfrac.dask

CHUNK = 1024
PARAMS = dict(h=0.8, sigma=0.3, seed=1)


def single(level: int, threads: int, store: Path) -> None:
    side = 2**level + 1
    z = zarr.create_array(store, shape=(side, side), chunks=(CHUNK, CHUNK), dtype=np.float64,
                          compressors=None, overwrite=True)
    starts = range(0, side, CHUNK)

    def one(r0: int, c0: int) -> None:
        r1, c1 = min(r0 + CHUNK, side), min(c0 + CHUNK, side)
        # The very tiles texfrac.dask's tasks compute, by terrain_tile on one thread.
        z[r0:r1, c0:c1] = texfrac.dask._chunk(level, 0, 0, (r0, r1), (c0, c1),
                                              dict(threads=1, **PARAMS))

    with ThreadPoolExecutor(threads) as pool:
        list(pool.map(lambda rc: one(*rc), [(r, c) for r in starts for c in starts]))


def on_dask(level: int, workers: int, store: Path) -> None:
    texfrac.dask.write_terrain(store, levels=level, chunk=CHUNK, overwrite=True,
                               compressors=None, **PARAMS)


def best_of_two(run, store: Path) -> float:
    times = []
    for _ in range(2):
        # Each run writes 2 GiB at level 14: on a disk, start each with no dirty pages of
        # the one before, so no run pays for another's writeback.
        os.sync()
        start = time.perf_counter()
        run(store)
        times.append(time.perf_counter() - start)
        shutil.rmtree(store)
    return min(times)


def dask_run(level: int, workers: int, store: Path, environ: dict | None) -> float:
    """Best of two on a LocalCluster of `workers` processes; `environ` replaces what
    distributed's nannies set in their workers' environment (None: its defaults)."""
    settings = {} if environ is None else {"distributed.nanny.pre-spawn-environ": environ}
    if environ is not None:
        # A LocalCluster's nannies set their variables in this process's environment,
        # which later workers inherit: take back what an earlier cluster set.
        for key in dask.config.get("distributed.nanny.pre-spawn-environ"):
            os.environ.pop(key, None)
    with dask.config.set(settings):
        cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1,
                                           processes=True, dashboard_address=None)
        with cluster, distributed.Client(cluster) as client:
            trim = set(client.run(lambda: os.environ.get("MALLOC_TRIM_THRESHOLD_")).values())
            assert trim == ({"65536"} if environ is None else {None}), trim
            return best_of_two(lambda s: on_dask(level, workers, s), store)


def main() -> None:
    level = int(sys.argv[1])
    default = "/dev/shm" if os.access("/dev/shm", os.W_OK) else "target/bench"
    root = Path(sys.argv[2] if len(sys.argv) > 2 else default)
    root.mkdir(parents=True, exist_ok=True)
    store = root / f"dask-L{level}.zarr"
    cores = os.cpu_count() or 1
    single_seconds = {}
    # distributed's default worker environment sets MALLOC_TRIM_THRESHOLD_=65536, which
    # makes every allocation over 128 KiB a fresh mmap; the last run leaves it unset, to
    # show what that costs.
    for workers, environ in ((1, None), (2, None), (4, None), (1, {})):
        threads = min(workers, cores)
        if threads not in single_seconds:
            single_seconds[threads] = best_of_two(lambda s: single(level, threads, s), store)
            print(json.dumps({"run": "single", "threads": threads,
                              "seconds": single_seconds[threads]}), flush=True)
        seconds = dask_run(level, workers, store, environ)
        print(json.dumps({"run": "dask", "workers": workers, "peer_threads": threads,
                          "default_environ": environ is None, "seconds": seconds}), flush=True)


if __name__ == "__main__":
    main()

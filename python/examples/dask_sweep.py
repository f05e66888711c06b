"""A 2D-IDM parameter map with Dask: ``Client.map`` over chunks of ``run_batch``.

10 x 10 values of (T1, p) x 10 seeds on the paper's 95-car scenario: 1000 runs, 1.4e9
vehicle-updates. Each task runs a chunk of parameter sets on one core (``threads=1``; Dask
runs one task per worker thread), at least a second of engine work, so scheduling costs
little. The scores (RMSE of each cell's seed-mean curve against the paper's field fit) come
from the engine too (``platoon_lab.score``).

    python dask_sweep.py                               # a LocalCluster, one worker per core
    python dask_sweep.py --workers 2 --chunk 10
    python dask_sweep.py --address tcp://10.0.0.5:8786 # a running cluster (dask scheduler)

Every worker needs ``pip install platoon-lab`` (the same version). The numbers do not depend on
the cluster: chunk i returns the same bits on any worker.
"""

import argparse
import os
import time

import numpy as np

import platoon_lab as pl


def grid(n=10):
    t1 = np.linspace(0.3, 1.2, n)
    p = np.linspace(0.005, 0.05, n)
    return [{"t1": float(a), "p": float(b)} for a in t1 for b in p]


def run_chunk(params, seeds, scenario=None):
    """One task: the chunk's std curves [len(params), len(seeds), cars] and its compute time."""
    import time

    import platoon_lab as pl

    t0 = time.perf_counter()
    curves = pl.run_batch("2d-idm", params, seeds, scenario=scenario, threads=1)
    return curves, time.perf_counter() - t0


def sweep(client, params, seeds, chunk, scenario=None):
    """Maps the chunks over the cluster; returns the curves in order and the summed task time."""
    chunks = [params[i:i + chunk] for i in range(0, len(params), chunk)]
    futures = client.map(run_chunk, chunks, seeds=seeds, scenario=scenario, pure=False)
    results = client.gather(futures)
    return np.concatenate([c for c, _ in results]), sum(t for _, t in results)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--address", help="scheduler address of a running Dask cluster")
    ap.add_argument("--workers", type=int, default=os.cpu_count(), help="local worker processes")
    ap.add_argument("--chunk", type=int, default=10, help="parameter sets per task")
    ap.add_argument("--seeds", type=int, default=10)
    args = ap.parse_args()

    from dask.distributed import Client, LocalCluster

    if args.address:
        client = Client(args.address)
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True)
        client = Client(cluster)
    workers = sum(w["nthreads"] for w in client.scheduler_info()["workers"].values())
    params, seeds = grid(), list(range(1, args.seeds + 1))
    # Warm-up: import the module in every worker before the clock starts.
    client.run(lambda: __import__("platoon_lab").__version__)

    t0 = time.perf_counter()
    curves, busy = sweep(client, params, seeds, args.chunk)
    wall = time.perf_counter() - t0
    overhead = 1 - busy / (workers * wall)
    runs = curves.shape[0] * curves.shape[1]
    print(f"{runs} runs in {wall:.2f} s on {workers} workers; tasks busy {busy:.2f} s; "
          f"scheduling overhead {100 * overhead:.1f} % of the run time")

    rmse = np.array([pl.score(c)["mean_curve_errors"]["rmse"] for c in curves]).reshape(10, 10)
    i, j = np.unravel_index(np.argmin(rmse), rmse.shape)
    print(f"best cell: {params[i * 10 + j]}, RMSE {rmse[i, j]:.3f} m/s against the paper's fit")
    client.close()


if __name__ == "__main__":
    main()

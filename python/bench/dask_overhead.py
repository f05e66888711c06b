"""Dask scheduling overhead: examples/dask_sweep.py's map (2D-IDM, 100 sets x 10 seeds in 10
tasks of 10 sets, each ~1 s) on a 2-worker LocalCluster. Overhead = 1 - (summed task compute
time) / (workers x wall time): the share of the workers' time not spent in the engine
(scheduling, pickling the 10 x 10 x 95 results, waiting). Medians of --repeats.

    python python/bench/dask_overhead.py [--repeats 5] [--chunk 10]
"""

import argparse
import pathlib
import statistics
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "examples"))
import dask_sweep  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--chunk", type=int, default=10)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    from dask.distributed import Client, LocalCluster

    with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        client.run(lambda: __import__("platoon_lab").__version__)
        params, seeds = dask_sweep.grid(), list(range(1, 11))
        overheads, walls, tasks = [], [], []
        for r in range(args.repeats):
            t0 = time.perf_counter()
            curves, busy = dask_sweep.sweep(client, params, seeds, args.chunk)
            wall = time.perf_counter() - t0
            overheads.append(1 - busy / (args.workers * wall))
            walls.append(wall)
            tasks.append(busy / (len(params) / args.chunk))
            print(f"round {r + 1}: wall {wall:.2f} s, busy {busy:.2f} s, mean task {tasks[-1]:.2f} s,"
                  f" overhead {100 * overheads[-1]:.1f} %", flush=True)
    print(f"\n{args.workers} workers, {len(params) // args.chunk} tasks of {args.chunk} sets x 10 "
          f"seeds: median wall {statistics.median(walls):.2f} s, median task "
          f"{statistics.median(tasks):.2f} s, median overhead {100 * statistics.median(overheads):.1f} %")


if __name__ == "__main__":
    main()

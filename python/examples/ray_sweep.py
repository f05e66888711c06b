"""The same 2D-IDM parameter map as dask_sweep.py, with Ray tasks.

    python ray_sweep.py                        # a local Ray instance, one task per core
    python ray_sweep.py --address auto         # the cluster this node belongs to
    python ray_sweep.py --address ray://10.0.0.5:10001

Every node needs ``pip install platoon-lab``. Each task runs a chunk of parameter sets on one
core (``threads=1``, ``num_cpus=1``); the GIL is released inside ``run_batch``.
"""

import argparse
import time

import numpy as np

import platoon_lab as pl
from dask_sweep import grid


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--address", help="Ray cluster address (auto, ray://host:10001)")
    ap.add_argument("--chunk", type=int, default=10)
    ap.add_argument("--seeds", type=int, default=10)
    args = ap.parse_args()

    import ray

    ray.init(address=args.address)

    @ray.remote(num_cpus=1)
    def run_chunk(params, seeds):
        import platoon_lab as pl

        t0 = time.perf_counter()
        return pl.run_batch("2d-idm", params, seeds, threads=1), time.perf_counter() - t0

    params, seeds = grid(), list(range(1, args.seeds + 1))
    chunks = [params[i:i + args.chunk] for i in range(0, len(params), args.chunk)]
    cpus = int(ray.cluster_resources().get("CPU", 1))
    t0 = time.perf_counter()
    results = ray.get([run_chunk.remote(c, seeds) for c in chunks])
    wall = time.perf_counter() - t0
    curves = np.concatenate([c for c, _ in results])
    busy = sum(t for _, t in results)
    print(f"{curves.shape[0] * curves.shape[1]} runs in {wall:.2f} s on {cpus} CPUs; "
          f"tasks busy {busy:.2f} s; overhead {100 * (1 - busy / (cpus * wall)):.1f} %")
    rmse = np.array([pl.score(c)["mean_curve_errors"]["rmse"] for c in curves])
    best = int(np.argmin(rmse))
    print(f"best cell: {params[best]}, RMSE {rmse[best]:.3f} m/s against the paper's fit")


if __name__ == "__main__":
    main()

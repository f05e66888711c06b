"""run_batch speed: 2D-IDM, 100 parameter sets (10 x 10 values of T1 and p) x 10 seeds on the
paper's 95-car, 1500 s scenario (1000 runs, 1.43e9 vehicle-updates), on 1 and on 2 threads;
and the binding's per-core speed against the CLI's (`platoon-lab bench --models 2d-idm`, the
same preset on the same scenario). Medians of --repeats alternating rounds.

    python python/bench/run_batch.py [--repeats 3] [--cli target/release/platoon-lab]
"""

import argparse
import json
import os
import pathlib
import statistics
import subprocess
import time

import numpy as np

import platoon_lab as pl

ROOT = pathlib.Path(__file__).resolve().parents[2]


def grid():
    return [{"t1": float(a), "p": float(b)}
            for a in np.linspace(0.3, 1.2, 10) for b in np.linspace(0.005, 0.05, 10)]


def timed(f):
    t0 = time.perf_counter()
    out = f()
    return time.perf_counter() - t0, out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--cli", default=os.environ.get(
        "PLATOON_LAB_CLI",
        pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "release" / "platoon-lab"))
    args = ap.parse_args()
    params, seeds = grid(), list(range(1, 11))
    updates = len(params) * len(seeds) * 95 * 15000
    t1s, t2s, core, cli = [], [], [], []
    for r in range(args.repeats):
        t1, a = timed(lambda: pl.run_batch("2d-idm", params, seeds, threads=1))
        t2, b = timed(lambda: pl.run_batch("2d-idm", params, seeds, threads=2))
        assert a.tobytes() == b.tobytes()
        t1s.append(t1)
        t2s.append(t2)
        # Per core, the CLI's workload: the preset, seeds 1.. (100 runs, one thread).
        tc, _ = timed(lambda: pl.run_batch("2d-idm", [{}] * 10, seeds, threads=1))
        core.append(100 * 95 * 15000 / tc)
        out = subprocess.run([str(args.cli), "bench", "--models", "2d-idm", "--seconds", "3",
                              "--json"], check=True, capture_output=True, text=True).stdout
        cli.append(json.loads(out)["results"][0]["median_vehicle_updates_per_s"])
        print(f"round {r + 1}: 1 thread {t1:.2f} s, 2 threads {t2:.2f} s ({t1 / t2:.2f}x); "
              f"per core: binding {core[-1] / 1e6:.1f} M/s, CLI {cli[-1] / 1e6:.1f} M/s", flush=True)
    m1, m2 = statistics.median(t1s), statistics.median(t2s)
    mc, ml = statistics.median(core), statistics.median(cli)
    print(f"\n2d-idm, 100 sets x 10 seeds ({updates:.3g} vehicle-updates), medians of "
          f"{args.repeats}: 1 thread {m1:.2f} s ({updates / m1 / 1e6:.0f} M/s), 2 threads "
          f"{m2:.2f} s ({updates / m2 / 1e6:.0f} M/s): {m1 / m2:.2f}x")
    print(f"per core: binding {mc / 1e6:.1f} M/s, CLI bench {ml / 1e6:.1f} M/s "
          f"(binding/CLI {mc / ml:.3f})")


if __name__ == "__main__":
    main()

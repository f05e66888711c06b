"""The GIL while the engine works: two threads each call run_batch (2D-IDM, 30 runs of the
paper's 95-car, 1500 s scenario, one thread each) at once. Prints, per round, how much of the
shorter call the two calls overlap (near 100 % with the GIL released; microseconds held) and
the process's CPU time over its wall time (near 2 on two free cores; at most 1 held), then the
medians. The load average is printed beside: on a busy machine both figures fall.

    python python/bench/gil.py [--rounds 5]

(The test suite asserts the behaviour instead: another thread's calls come back while a long
call runs, python/tests/test_batch.py.)
"""

import argparse
import os
import statistics
import threading
import time

import platoon_lab as pl

WORK = dict(model="2d-idm", params=[{}] * 3, seeds=list(range(10)), threads=1)


def two_threads():
    spans = {}

    def call(name):
        t0 = time.perf_counter()
        pl.run_batch(**WORK)
        spans[name] = (t0, time.perf_counter())

    wall0, cpu0 = time.perf_counter(), time.process_time()
    threads = [threading.Thread(target=call, args=(n,)) for n in "ab"]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    (a0, a1), (b0, b1) = spans["a"], spans["b"]
    overlap = (min(a1, b1) - max(a0, b0)) / min(a1 - a0, b1 - b0)
    return overlap, cpu / wall, wall


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()
    overlaps, ratios = [], []
    for i in range(args.rounds):
        overlap, ratio, wall = two_threads()
        overlaps.append(overlap)
        ratios.append(ratio)
        print(f"round {i + 1}: overlap {100 * overlap:.1f} % of the shorter call, "
              f"CPU/wall {ratio:.2f}, wall {wall:.2f} s, load average {os.getloadavg()[0]:.1f}")
    print(f"median: overlap {100 * statistics.median(overlaps):.1f} %, "
          f"CPU/wall {statistics.median(ratios):.2f} on {os.cpu_count()} cores")


if __name__ == "__main__":
    main()

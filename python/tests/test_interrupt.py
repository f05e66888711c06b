"""Ctrl-C during every long call: `KeyboardInterrupt` within 0.5 s of the signal, never a
panic, and the next call in the same process returns the same numbers as before.

Each workload would run 10 s or more to its end (seconds to minutes on a 2-core machine);
the signal comes 0.5 s in, from another thread, as Ctrl-C would (`os.kill` of SIGINT: the
interpreter's handler only sets a flag while native code runs, which the call must look at).
The latency asked for is 0.5 s; the assertion allows 1.0 s for a loaded machine and the test
prints what it measured (`pytest -s`, or the -ra summary on a failure)."""

import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import platoon_lab as pl

if not hasattr(signal, "SIGINT") or sys.platform == "win32":
    pytest.skip("SIGINT by os.kill is POSIX", allow_module_level=True)

# Seconds into the call the signal is sent, and the most it may take to raise.
AFTER = 0.5
ALLOWED = 1.0
LATENCIES = {}


def interrupted(name, call):
    """Runs `call` with a SIGINT AFTER s in; asserts it raises KeyboardInterrupt within ALLOWED
    s of the signal and returns the latency."""
    sent = []

    def fire():
        sent.append(time.perf_counter())
        os.kill(os.getpid(), signal.SIGINT)

    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(AFTER, fire)
    t0 = time.perf_counter()
    outcome = None
    try:
        timer.start()
        try:
            call()
            outcome = "returned"
        except KeyboardInterrupt:
            outcome = "interrupted"
        raised = time.perf_counter()
        # A signal that came after the call returned (the workload was too short) surfaces
        # here, not in pytest.
        try:
            timer.join()
            time.sleep(0.05)
        except KeyboardInterrupt:
            pass
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    assert outcome == "interrupted", f"{name} {outcome} after {raised - t0:.2f} s"
    assert sent, f"{name} raised before the signal"
    latency = raised - sent[0]
    LATENCIES[name] = latency
    print(f"\n{name}: KeyboardInterrupt {latency:.3f} s after SIGINT")
    assert latency < ALLOWED, f"{name}: {latency:.3f} s from SIGINT to KeyboardInterrupt"
    return latency


SMALL = {"n_vehicles": 20, "duration": 300.0, "window": [100.0, 300.0]}


def same(a, b):
    """Equal results, arrays bit for bit and NaN equal to NaN (the leader's spacing)."""
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, np.ndarray):
        return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
    if isinstance(a, float) and a != a:
        return b != b
    return a == b


def test_simulate():
    before = pl.simulate("2d-idm", scenario=SMALL, seed=3)
    # 20000 cars for 6000 s: 1.2e9 vehicle-updates, about 10 s on a free core.
    interrupted("simulate", lambda: pl.simulate(
        "idm", scenario={"n_vehicles": 20000, "duration": 6000.0, "window": [300.0, 6000.0]},
        interval=0.0))
    assert same(pl.simulate("2d-idm", scenario=SMALL, seed=3), before)


def test_std_curve():
    before = pl.std_curve("2d-idm", seeds=3, scenario=SMALL)
    # 100 seeds of the paper's 95 cars for 15000 s: 1.4e10 vehicle-updates (minutes).
    interrupted("std_curve", lambda: pl.std_curve(
        "2d-idm", seeds=100, scenario={"duration": 15000.0, "window": [300.0, 15000.0]}))
    assert same(pl.std_curve("2d-idm", seeds=3, scenario=SMALL), before)


def test_run_batch():
    params = [{"t": 1 + 0.001 * i} for i in range(3)]
    before = pl.run_batch("idm", params, [1, 2], SMALL, full=True)
    # 130 sets x 10 seeds of the paper's scenario: 1300 runs, 1.9e9 vehicle-updates.
    interrupted("run_batch", lambda: pl.run_batch(
        "idm", [{"t": 1 + 0.001 * i} for i in range(130)], seeds=list(range(1, 11))))
    assert same(pl.run_batch("idm", params, [1, 2], SMALL, full=True), before)


def test_run_batch_on_one_thread():
    # The batch on the helper thread itself (no pool): stopped the same way.
    interrupted("run_batch threads=1", lambda: pl.run_batch(
        "idm", [{"t": 1 + 0.001 * i} for i in range(30)], seeds=list(range(1, 11)), threads=1))


def test_sweep():
    small = dict(model="2d-idm", x="t1=0.5:1.0:2", seeds=1, scenario=SMALL)
    before = pl.sweep(**small)
    # 40 cells x 20 seeds of the paper's scenario: 800 runs.
    interrupted("sweep", lambda: pl.sweep(model="2d-idm", x="t1=0.3:1.2:40", seeds=20))
    assert same(pl.sweep(**small), before)


def calibration(**kw):
    r = pl.calibrate(model="2d-idm", free="t1=0.4:1.2", **kw)
    r.pop("seconds")
    return r


def test_calibrate():
    small = dict(objective={"kind": "std-curve", "seeds": 1, "scenario": SMALL}, budget=6,
                 recheck_seeds=1)
    before = calibration(**small)
    # One generation is many candidates x 200 seeds of the paper's scenario.
    interrupted("calibrate", lambda: pl.calibrate(
        model="2d-idm", free="t1=0.4:1.2", objective={"kind": "std-curve", "seeds": 200},
        budget=50, recheck_seeds=1))
    assert same(calibration(**small), before)


def test_calibrate_recheck():
    # A search of a few runs, then a re-check of the best on 1000 fresh seeds (the report).
    seen = []
    interrupted("calibrate re-check", lambda: pl.calibrate(
        model="2d-idm", free="t1=0.4:1.2", objective={"kind": "std-curve", "seeds": 1},
        budget=4, recheck_seeds=1000, progress=lambda n, best: seen.append(n)))
    assert seen and seen[-1] <= 4, "the signal came after the search, in the re-check"


def test_a_fresh_process_raises_keyboard_interrupt_not_a_panic():
    # The first arrays of a process are made after the interrupt: the NumPy API must already
    # be imported (it is, with the module), or its import fails inside the numpy crate.
    code = (
        "import os, signal, threading\n"
        # Python's own SIGINT handler even when the launcher ignores SIGINT (a background job
        # of a non-interactive shell inherits it ignored, and Python then keeps it ignored)
        "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
        "import platoon_lab as pl\n"
        "threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT)).start()\n"
        "pl.simulate('idm', scenario={'n_vehicles': 20000, 'duration': 6000.0,"
        " 'window': [300.0, 6000.0]}, interval=0.0)\n"
    )
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    took = time.perf_counter() - t0
    assert "KeyboardInterrupt" in p.stderr, p.stderr
    assert "panic" not in p.stderr.lower(), p.stderr
    assert took < 0.5 + 5.0, took  # start-up and numpy's import, then well under the run


def test_sliced_runs_are_the_clis_bits(cli):
    # 2000 cars: slices of 524 steps, so each 3000-step run is made in 6 slices here (with a
    # look for signals between them) and whole by the CLI; the same bits.
    args = ["--n", "2000", "--duration", "300", "--window", "100:300"]
    scenario = {"n_vehicles": 2000, "duration": 300.0, "window": [100.0, 300.0]}
    c = cli("simulate", "--model", "2d-idm", "--seed", "5", *args)
    r = pl.simulate("2d-idm", scenario=scenario, seed=5, interval=0.0)
    assert r["std_speed"] == c["std_speed"] and r["steps"] == c["steps"] == 3000
    assert r["min_spacing"] == c["min_spacing"] and r["collisions"] == c["collisions"]
    c = cli("std", "--model", "2d-idm", "--seeds", "2", "--seed", "5", *args)
    s = pl.std_curve("2d-idm", scenario=scenario, seeds=2, seed=5)
    assert s["mean"].tolist() == c["mean"] and s["sd"].tolist() == c["sd"]
    b = pl.run_batch("2d-idm", [{}], [5, 6], scenario)
    assert b[0].tolist() == s["per_seed"].tolist()

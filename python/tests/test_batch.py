"""run_batch: shape, the same bits as std_curve and the CLI, any number of threads, the GIL
released (another thread runs during a call), the same numbers from a Dask cluster, limits
checked before anything runs."""

import os
import threading

import numpy as np
import pytest

import platoon_lab as pl
from conftest import need

SCENARIO = {"n_vehicles": 30, "duration": 600.0, "window": [200.0, 600.0]}
PARAMS = [{"t1": 0.4, "p": 0.01}, {}, {"t1": 0.8, "p": 0.03}]
SEEDS = [3, 4, 5, 9]


def same_bits(a, b):
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


def test_shape_and_values_are_std_curve_and_cli(cli):
    curves = pl.run_batch("2d-idm", PARAMS, SEEDS, scenario=SCENARIO)
    assert curves.shape == (3, 4, 30) and curves.dtype == np.float64
    for i, p in enumerate(PARAMS):
        for j, seed in enumerate(SEEDS):
            one = pl.std_curve("2d-idm", p, SCENARIO, seeds=1, seed=seed)
            assert curves[i, j].tolist() == one["per_seed"][0].tolist()
    c = cli("std", "--model", "2d-idm", "--set", "t1=0.8", "--set", "p=0.03", "--seeds", "3",
            "--seed", "3", "--n", "30", "--duration", "600", "--window", "200:600")
    mean = pl.std_curve("2d-idm", PARAMS[2], SCENARIO, seeds=3, seed=3)["mean"]
    assert mean.tolist() == c["mean"]
    assert same_bits(pl.run_batch("2d-idm", [PARAMS[2]], [3, 4, 5], SCENARIO).mean(axis=1)[0],
                     np.asarray(curves[2, :3].mean(axis=0)))


def test_threads_do_not_change_the_bits():
    one = pl.run_batch("sdam", [{"sigma": 0.5}, {"sigma": 1.2}], SEEDS, SCENARIO, threads=1)
    two = pl.run_batch("sdam", [{"sigma": 0.5}, {"sigma": 1.2}], SEEDS, SCENARIO, threads=2)
    every = pl.run_batch("sdam", [{"sigma": 0.5}, {"sigma": 1.2}], SEEDS, SCENARIO)
    assert same_bits(one, two) and same_bits(one, every)


def test_structured_array_and_full_results():
    arr = np.array([(0.4, 0.01), (0.8, 0.03)], dtype=[("t1", "f8"), ("p", "f8")])
    a = pl.run_batch("2d-idm", arr, SEEDS, SCENARIO)
    b = pl.run_batch("2d-idm", [PARAMS[0], PARAMS[2]], SEEDS, SCENARIO)
    assert same_bits(a, b)
    full = pl.run_batch("2d-idm", [PARAMS[0]], SEEDS, SCENARIO, full=True)
    assert same_bits(full["curves"], a[:1])
    assert full["collisions"].shape == full["min_spacing"].shape == (1, 4)
    assert full["seeds"] == SEEDS and not full["non_finite"].any()
    one = pl.simulate("2d-idm", PARAMS[0], SCENARIO, seed=SEEDS[2], interval=0.0)
    assert full["min_spacing"][0, 2] == one["min_spacing"]


def test_bad_requests_raise_value_error_before_running():
    with pytest.raises(ValueError, match=r"^params\[1\]: parameter `p`: "):
        pl.run_batch("2d-idm", [{}, {"p": 2.0}], SEEDS, SCENARIO)
    with pytest.raises(ValueError, match=r'^params\[0\]\["t1"\]: expected a number'):
        pl.run_batch("2d-idm", [{"t1": None}], SEEDS, SCENARIO)
    with pytest.raises(ValueError, match=r"^params: expected a list of dicts"):
        pl.run_batch("2d-idm", 3.0, SEEDS, SCENARIO)
    with pytest.raises(ValueError, match=r"seeds"):
        pl.run_batch("2d-idm", [{}], [], SCENARIO)
    # 10^4 sets x 1000 seeds of the paper's scenario would be 1.4e13 vehicle-updates (a day):
    # an error instead of a result means it was refused before it ran, the limit named.
    with pytest.raises(ValueError) as e:
        pl.run_batch("2d-idm", [{}] * 10_000, list(range(1000)))
    # 10^7 runs x 95 cars x 15000 steps = 1.425e13, printed to three digits.
    assert str(e.value).startswith("run_batch: 1.42e13 vehicle-updates (10000000 runs")
    assert "is more than the limit of 2e10 vehicle-updates" in str(e.value)
    # The way out is spelled for Python, never as the CLI's flag.
    assert str(e.value).endswith("; to raise it: platoon_lab.set_limits(updates=N)"), str(e.value)
    assert "--limit" not in str(e.value)
    with pytest.raises(ValueError, match=r"^seeds: 1001 seeds is more than the limit of 1000") as e:
        pl.run_batch("2d-idm", [{}], list(range(1001)), SCENARIO)
    assert "platoon_lab.set_limits(seeds=N)" in str(e.value) and "--limit" not in str(e.value)


def test_limits_can_be_read_and_raised():
    before = pl.limits()
    assert before["seeds"] == 1000 and before["updates"] == 20_000_000_000
    try:
        pl.set_limits(seeds=1001)
        assert pl.limits()["seeds"] == 1001
        assert pl.run_batch("idm", [{}], list(range(1001)),
                            {"n_vehicles": 2, "duration": 1.0, "window": [0.0, 1.0]}).shape == (1, 1001, 2)
        with pytest.raises(ValueError, match=r"^set_limits\(speed=3\): unknown limit `speed`"):
            pl.set_limits({"speed": 3})
    finally:
        pl.set_limits(seeds=before["seeds"])
    assert pl.limits() == before


# Seconds of engine work (30 runs of 95 cars x 1500 s on one thread), and a call of
# microseconds (one run of 2 cars x 1 s).
LONG = dict(model="2d-idm", params=[{}] * 3, seeds=list(range(10)), threads=1)
SHORT = dict(model="idm", params=[{}], seeds=[1], threads=1,
             scenario={"n_vehicles": 2, "duration": 1.0, "window": [0.0, 1.0]})


def test_the_gil_is_released_during_a_call():
    # While one thread is inside a long run_batch, another thread's Python code runs and its
    # own run_batch calls come back. With the GIL held for the call, the second thread could
    # not run a line until the long call returned: it would finish no call inside it. (How
    # much two calls overlap, and CPU time above wall time, are measured by
    # python/bench/gil.py, not asserted.)
    entering, done = threading.Event(), threading.Event()
    inside = []

    def short_calls():
        entering.wait()
        while not done.is_set():
            out = pl.run_batch(**SHORT)
            if not done.is_set():
                inside.append(out.shape)

    other = threading.Thread(target=short_calls)
    other.start()
    try:
        entering.set()
        long = pl.run_batch(**LONG)
    finally:
        done.set()
        other.join()
    assert long.shape == (3, 10, 95)
    assert len(inside) >= 3 and inside[0] == (1, 1, 2), len(inside)


def test_dask_cluster_gives_the_same_numbers():
    distributed = need("dask.distributed")
    import sys

    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "examples"))
    import dask_sweep

    params = [{"t1": 0.3 + 0.1 * i, "p": 0.01 + 0.004 * i} for i in range(6)]
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        pids = client.run(os.getpid)
        assert len(set(pids.values())) == 2 and os.getpid() not in pids.values()
        curves, busy = dask_sweep.sweep(client, params, SEEDS, chunk=2, scenario=SCENARIO)
    assert busy > 0
    assert same_bits(curves, pl.run_batch("2d-idm", params, SEEDS, SCENARIO))


def test_ray_gives_the_same_numbers():
    ray = pytest.importorskip("ray", reason="ray is not installed (examples only; pip install ray)")
    ray.init(num_cpus=2, include_dashboard=False)
    try:
        task = ray.remote(lambda p: pl.run_batch("2d-idm", p, SEEDS, SCENARIO, threads=1))
        got = np.concatenate(ray.get([task.remote(PARAMS[:2]), task.remote(PARAMS[2:])]))
    finally:
        ray.shutdown()
    assert same_bits(got, pl.run_batch("2d-idm", PARAMS, SEEDS, SCENARIO))


# The CLI's calibrate and sweep: the same request through the core's request types, the same
# numbers. Small on purpose (the paper's scenario, 2 seeds): a few seconds of engine work.
def _without(d, *keys):
    return {k: v for k, v in d.items() if k not in keys}


def test_sweep_equals_the_cli(cli):
    from conftest import json_form

    c = cli("sweep", "--model", "2d-idm", "--x", "t1=0.5:1.0:3", "--seeds", "2", "--seed", "4",
            "--set", "p=0.02")
    r = pl.sweep(model="2d-idm", params={"p": 0.02}, x="t1=0.5:1.0:3", seeds=2, seed=4)
    assert r["model"] == c["model"] and r["seeds"] == c["seeds"] == [4, 5]
    assert r["x"] == c["x"] and r["y"] is None and c["y"] is None
    # The CLI's cells are the core's cells without the seed-mean curve.
    assert [json_form(_without(cell, "mean")) for cell in r["cells"]] == c["cells"]
    # A cell is a standalone std run with its values and seeds (the mean curve included).
    s = pl.std_curve("2d-idm", {"p": 0.02, "t1": 0.75}, seeds=2, seed=4)
    assert r["cells"][1]["mean"] == s["mean"].tolist()
    # The same request as the core's JSON form (axis as a dict), and threads=1: the same bits.
    again = pl.sweep({"spec": {"model": "2d-idm", "params": {"p": 0.02}},
                      "x": {"name": "t1", "lo": 0.5, "hi": 1.0, "n": 3},
                      "seeds": 2, "seed": 4}, threads=1)
    assert again == r


def test_calibrate_equals_the_cli(cli):
    from conftest import json_form

    c = cli("calibrate", "--model", "2d-idm", "--reference", "paper", "--free", "t1=0.4:1.2",
            "--seeds", "2", "--budget", "12", "--recheck-seeds", "2")
    seen = []
    r = pl.calibrate(model="2d-idm", free="t1=0.4:1.2",
                     objective={"kind": "std-curve", "seeds": 2}, budget=12, recheck_seeds=2,
                     progress=lambda n, best: seen.append((n, best)))
    assert c["evaluations"] == r["evaluations"] == 12
    assert json_form(_without(r, "seconds")) == _without(c, "seconds")
    assert 0.4 <= r["best"]["params"]["t1"] <= 1.2
    # Progress after each generation: evaluations grow to the budget, the best never worsens.
    assert [n for n, _ in seen] == sorted(n for n, _ in seen) and seen[-1][0] == 12
    bests = [b for _, b in seen]
    assert all(a >= b for a, b in zip(bests, bests[1:])) and bests[-1] == r["best"]["value"]


def test_calibrate_stops_when_progress_says_so_and_refuses_bad_requests():
    r = pl.calibrate(model="2d-idm", free="t1", objective={"kind": "std-curve", "seeds": 1},
                     budget=200, recheck_seeds=1, progress=lambda n, best: False)
    assert r["evaluations"] < 200 and r["best"]["value"] > 0
    with pytest.raises(ValueError, match=r"`budget`: 0 evaluations"):
        pl.calibrate(model="2d-idm", free="t1", objective={"kind": "std-curve"}, budget=0)
    with pytest.raises(ValueError, match=r"`budget`: 5001 evaluations is more than the limit of 5000"):
        pl.calibrate(model="2d-idm", free="t1", objective={"kind": "std-curve"}, budget=5001)
    with pytest.raises(ValueError, match=r"^request: .*unknown field `budgett`"):
        pl.calibrate(model="2d-idm", free="t1", objective={"kind": "std-curve"}, budgett=3)
    with pytest.raises(ValueError, match=r"`cells`: 1000000 sweep cells is more than the limit of 10000"):
        pl.sweep(model="2d-idm", x="t1=0.3:1.2:1000", y="p=0:0.05:1000")


def _follower_csv(path):
    """A small leader-follower file: a sine leader and an IDM-like follower (the exact
    dynamics do not matter: the CLI and Python read and fit the same file)."""
    import math
    rows = ["t,v1,v2,gap"]
    gap, v2 = 20.0, 10.0
    for i in range(600):
        t = i * 0.1
        v1 = 10.0 + 2.0 * math.sin(t / 5.0)
        rows.append(f"{t:.1f},{v1:.4f},{v2:.4f},{gap:.4f}")
        a = 0.5 * (v1 - v2) + 0.05 * (gap - 2.0 - 1.5 * v2)
        v2 = max(0.0, v2 + 0.1 * a)
        gap += 0.1 * (v1 - v2)
    path.write_text("\n".join(rows) + "\n")


def test_calibrate_and_sweep_read_files_as_the_cli_does(cli, tmp_path):
    from conftest import json_form

    ref = tmp_path / "ref.csv"
    # The paper's platoon (95 cars): the sweep runs the paper's scenario.
    ref.write_text("car,std\n" + "".join(f"{k},{0.1 * k ** 0.5:.4f}\n" for k in range(1, 96)))
    c = cli("sweep", "--model", "2d-idm", "--x", "t1=0.5:1.0:2", "--seeds", "1",
            "--reference", ref)
    r = pl.sweep(model="2d-idm", x="t1=0.5:1.0:2", seeds=1, reference=ref)
    assert [json_form(_without(cell, "mean")) for cell in r["cells"]] == c["cells"]
    # The same path as a string, and as the core's form: the same cells.
    assert pl.sweep(model="2d-idm", x="t1=0.5:1.0:2", seeds=1,
                    reference=str(ref))["cells"] == r["cells"]

    plat = tmp_path / "pair.csv"
    _follower_csv(plat)
    c = cli("calibrate", "--model", "idm", "--platoon", plat, "--time-col", "t",
            "--speed-cols", "v1,v2", "--gap-cols", "gap", "--free", "t,d0", "--budget", "30",
            "--fit-window", "0:40", "--check-window", "40:59")
    record = pl.load_platoon_record(plat, "t", "v1,v2", gap_cols=["gap"])
    assert record["columns"] == ["v1", "v2", "gap"] and len(record["speeds"]) == 2
    r = pl.calibrate(model="idm", free="t,d0", budget=30,
                     objective={"kind": "trajectory", "record": record,
                                "fit_window": [0, 40], "check_window": [40, 59]})
    assert json_form(_without(r, "seconds")) == _without(c, "seconds")

    # Files refused as the CLI refuses them, file:line:column named.
    bad = tmp_path / "bad.csv"
    bad.write_text("car,std\n1,0.1\n2,abc\n3,0.3\n")
    with pytest.raises(ValueError, match=r"bad\.csv:3:3: \"abc\" is not a number"):
        pl.sweep(model="2d-idm", x="t1=0.5:1.0:2", seeds=1, reference=bad)
    with pytest.raises(ValueError, match=r"bad\.csv:3:3"):
        pl.calibrate(model="2d-idm", free="t1", budget=5,
                     objective={"kind": "std-curve", "reference": bad})
    with pytest.raises(ValueError, match=r"missing\.csv"):
        pl.sweep(model="2d-idm", x="t1=0.5:1.0:2", seeds=1, reference=tmp_path / "missing.csv")
    with pytest.raises(ValueError, match=r"pair\.csv: .*gap columns"):
        pl.load_platoon_record(plat, "t", "v1,v2")
    with pytest.raises(ValueError, match=r"^gap_cols: expected a glob"):
        pl.load_platoon_record(plat, "t", "v1,v2", gap_cols=3)

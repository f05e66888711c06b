"""The binding returns the CLI's numbers bit for bit: same runs, same scores, same messages.

Floats are compared with ==: the CLI prints shortest round-trip decimals (serde_json/ryu),
which parse back to the same double, so any difference is a real difference."""

import math

import numpy as np
import pytest

import platoon_lab as pl

SMALL = ["--n", "30", "--duration", "600", "--window", "200:600"]
SMALL_SCENARIO = {"n_vehicles": 30, "duration": 600.0, "window": [200.0, 600.0]}


def test_models_are_the_cli_registry(cli):
    assert pl.models() == cli("models")["models"]
    # The ids come from the core's one declaration (models::MODELS): no list to keep here.
    ids = [m["id"] for m in pl.models()]
    assert len(ids) == len(set(ids)) >= 8, ids


def test_simulate_equals_cli_summary_and_trajectories(cli, tmp_path):
    csv = tmp_path / "run.csv"
    c = cli("simulate", "--model", "2d-idm", "--seed", "7", "--set", "p=0.02", "--interval", "5",
            "--out", csv, *SMALL)
    r = pl.simulate("2d-idm", {"p": 0.02}, SMALL_SCENARIO, seed=7, interval=5.0)
    for key in ["model", "seed", "cars", "dt", "steps", "window_samples", "collisions",
                "std_speed", "vehicle_updates", "first_collision", "non_finite"]:
        assert r[key] == c[key], key
    assert list(r["window"]) == c["window"]
    assert r["min_spacing"] == c["min_spacing"] and r["min_gap"] == c["min_gap"]
    # Trajectories: the CLI's CSV rows t,car,x,v,spacing against the [time, car] arrays.
    lines = csv.read_text().splitlines()
    assert lines[0] == "t,car,x,v,spacing"
    rows = [line.split(",") for line in lines[1:]]
    assert len(rows) == r["x"].size == len(r["t"]) * 30
    assert r["x"].shape == (len(r["t"]), 30) and r["x"].dtype == np.float64
    for t, car, x, v, s in rows:
        i = round(float(t) / 5.0)
        k = int(car) - 1
        assert (r["t"][i], r["x"][i, k], r["v"][i, k]) == (float(t), float(x), float(v))
        assert math.isnan(r["spacing"][i, k]) if s == "" else r["spacing"][i, k] == float(s)


def test_a_trace_starts_its_window_where_the_std_does():
    r = pl.simulate("2d-idm", scenario={**SMALL_SCENARIO, "trace_cars": [1, 12]}, seed=4)
    for tr in r["traces"]:
        k = tr["window_start"]
        assert tr["t"][k - 1] < 200.0 <= tr["t"][k] + 1e-9
        assert len(tr["t"]) - k == r["window_samples"]
        assert np.std(tr["v"][k:]) == pytest.approx(r["std_speed"][tr["car"] - 1], rel=1e-9)


def test_simulate_with_leader_noise_equals_cli(cli):
    c = cli("simulate", "--model", "ovm", "--seed", "3", "--leader-noise", "0.1,10", *SMALL)
    r = pl.simulate("ovm", scenario={**SMALL_SCENARIO, "perturbation": {
        "kind": "ornstein-uhlenbeck", "sd": 0.1, "correlation_time": 10.0}}, seed=3)
    assert r["std_speed"] == c["std_speed"]
    assert r["collisions"] == c["collisions"]


def test_std_curve_equals_cli(cli):
    c = cli("std", "--model", "sdam", "--seeds", "3", "--seed", "5", "--set", "sigma=0.8", *SMALL)
    s = pl.std_curve("sdam", {"sigma": 0.8}, SMALL_SCENARIO, seeds=3, seed=5)
    assert s["mean"].tolist() == c["mean"] and s["sd"].tolist() == c["sd"]
    assert s["seeds"] == c["seeds"] == [5, 6, 7]
    assert s["per_seed"].shape == (3, 30)
    assert s["collisions"] == c["collisions"]
    # The per-seed curves are the seeds' own runs.
    one = pl.simulate("sdam", {"sigma": 0.8}, SMALL_SCENARIO, seed=6, interval=0.0)
    assert s["per_seed"][1].tolist() == one["std_speed"]


def test_std_curve_table1_equals_reproduce(cli):
    rows = {r["model"]: r for r in cli("reproduce", "--seeds", "3", "--seed", "2")["models"]}
    for model in ["2d-idm", "kkw"]:
        t = pl.std_curve(model, seeds=3, seed=2)
        row = rows[model]
        assert t["mean"].tolist() == row["mean"] and t["sd"].tolist() == row["sd"]
        for key, value in t["table1"].items():
            assert value == row[key], (model, key)
        assert t["table1"]["verdict"] == "concave"


@pytest.mark.parametrize(
    "cli_args, call",
    [
        (["--model", "idm", "--set", "t=-1"], lambda: pl.std_curve("idm", {"t": -1.0})),
        (["--model", "gipps"], lambda: pl.std_curve("gipps")),
        (["--model", "idm", "--set", "speed=3"], lambda: pl.std_curve("idm", {"speed": 3.0})),
        (["--model", "idm", "--n", "0"], lambda: pl.std_curve("idm", scenario={"n_vehicles": 0})),
        (["--model", "kkw", "--window", "0:2000"],
         lambda: pl.std_curve("kkw", scenario={"window": [0.0, 2000.0]})),
    ],
)
def test_errors_are_the_cli_messages(cli, cli_args, call):
    message = cli("std", "--seeds", "2", *cli_args, fail=True)
    with pytest.raises(ValueError) as e:
        call()
    # The same message, but a limit's way out spelled for Python rather than as the CLI's flag.
    assert str(e.value) == message.replace("; to raise it: --limit cars=N",
                                           "; to raise it: platoon_lab.set_limits(cars=N)")
    assert message.startswith("parameter `")


def test_bad_python_values_raise_value_error_naming_them():
    with pytest.raises(ValueError, match=r"scenario: unknown field `cars`"):
        pl.simulate("idm", scenario={"cars": 10})
    with pytest.raises(ValueError, match=r'params\["t"\]: expected a number, got str'):
        pl.simulate("idm", {"t": "slow"})
    with pytest.raises(ValueError, match=r"params: expected a dict"):
        pl.simulate("idm", [1.0])
    with pytest.raises(ValueError, match=r"^seeds: 0 is not allowed: the number of seeds is a "
                                         r"whole number from 1 to 1000$"):
        pl.std_curve("idm", seeds=0)
    # The seeds would wrap past 2^64 - 1 to 0, 1, ...: refused, naming the first seed.
    with pytest.raises(ValueError, match=r"^seed: 18446744073709551615 with 2 seeds would pass "
                                         r"the largest seed .* at most 18446744073709551614$"):
        pl.std_curve("idm", seeds=2, seed=2**64 - 1, scenario=SMALL_SCENARIO)
    with pytest.raises(ValueError, match=r"reference: seed curve 1: field std at car 1 is NaN"):
        pl.std_curve("idm", seeds=1, scenario=SMALL_SCENARIO, reference=[float("nan")] * 30)


def test_requests_are_bounded_before_they_run():
    # 10^6 seeds would be 1.4e12 vehicle-updates: refused at once, the limit in the message.
    with pytest.raises(ValueError, match=r"^seeds: 1000000 seeds is more than the limit of 1000 "
                                         r".*; to raise it: platoon_lab\.set_limits\(seeds=N\)$"):
        pl.std_curve("idm", seeds=1_000_000)
    with pytest.raises(ValueError, match=r"^std_curve: .* vehicle-updates .* is more than the "
                                         r"limit of 2e10 vehicle-updates"):
        pl.std_curve("idm", scenario={"n_vehicles": 20000, "duration": 1.0e5,
                                      "window": [0.0, 1.0e5]}, seeds=1000)


def test_the_default_window_follows_the_duration_as_in_the_cli(cli):
    """Without a window the std window is 300 s (or a fifth of a shorter run) to the end."""
    c = cli("std", "--model", "idm", "--n", "8", "--duration", "400", "--seeds", "2")
    r = pl.std_curve("idm", scenario={"n_vehicles": 8, "duration": 400.0}, seeds=2)
    assert c["window"] == [80.0, 400.0]
    assert list(r["mean"]) == c["mean"]


def test_an_interval_the_step_does_not_divide_is_refused_alike(cli):
    msg = cli("simulate", "--model", "idm", "--n", "3", "--duration", "20", "--window",
              "10:20", "--interval", "0.05", fail=True)
    with pytest.raises(ValueError) as e:
        pl.simulate("idm", scenario={"n_vehicles": 3, "duration": 20.0, "window": [10.0, 20.0]},
                    interval=0.05)
    assert "0.05 s is not a multiple of the model's step 0.1 s" in msg
    assert "0.05 s is not a multiple of the model's step 0.1 s" in str(e.value)

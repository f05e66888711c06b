"""Growth along the platoon: transfer() and the per-link amplification are the CLI's
`transfer --json`, `std --json` and `platoon --json` bit for bit, refused with the CLI's
messages, and the estimate means what it says (a known transfer is measured)."""

import math
import os
import re
import signal
import sys
import threading
import time

import numpy as np
import pytest

import platoon_lab as pl
from conftest import json_form, need

SERIES = ["omega", "gain", "phase", "coherence"]
ACC = "openacc-astazero-040719-platoon9.csv"


def assert_transfer_is_cli(t, c):
    """A transfer result against the CLI's document, float for float."""
    for key in SERIES + (["theory_gain"] if "theory_gain" in c else []):
        assert json_form(t[key].tolist()) == c[key], key
    assert ("theory_gain" in t) == ("theory_gain" in c)
    for key in ["car", "dt", "segment_s", "segment_samples", "segments"]:
        assert t[key] == c[key], key
    assert list(t["window"]) == c["window"]


def test_simulated_transfer_equals_cli(cli):
    c = cli("transfer", "--model", "idm", "--n", "12", "--car", "3")
    t = pl.transfer("idm", scenario={"n_vehicles": 12}, car=3)
    assert_transfer_is_cli(t, c)
    assert c["segment_s"] == 204.8 and c["segments"] == 10
    # The IDM's linear theory beside the estimate: within 3 % where the two cars are coherent.
    coherent = (t["coherence"] >= 0.99) & (t["omega"] >= 0.08) & (t["omega"] <= 0.5)
    assert coherent.sum() >= 5
    rel = np.abs(t["gain"][coherent] / t["theory_gain"][coherent] - 1)
    assert rel.max() < 0.03, rel


def test_stochastic_model_has_no_theory_and_scenario_flags_are_the_cli_s(cli):
    c = cli("transfer", "--model", "kkw", "--n", "5", "--seed", "4", "--duration", "1200",
            "--window", "200:1200", "--segment", "100", "--leader-noise", "0.2,20")
    t = pl.transfer("kkw", scenario={"n_vehicles": 5, "duration": 1200.0, "perturbation": {
        "kind": "ornstein-uhlenbeck", "sd": 0.2, "correlation_time": 20.0}}, seed=4,
        window=(200.0, 1200.0), segment=100.0)
    assert "theory_gain" not in t
    assert_transfer_is_cli(t, c)


def test_measured_transfer_from_file_and_arrays_equals_cli(cli, data_dir):
    path = data_dir / ACC
    c = cli("transfer", "--platoon", path, "--time-col", "Time", "--speed-cols",
            "SpeedDoppler*", "--car", "4", "--window", "100:800")
    t = pl.transfer(platoon=path, time_col="Time", speed_cols="SpeedDoppler*", car=4,
                    window=(100.0, 800.0))
    assert_transfer_is_cli(t, c)
    # The same record as arrays, read by load_platoon_csv over the whole file.
    p = pl.load_platoon_csv(path, "Time", ["SpeedDoppler1", "SpeedDoppler2", "SpeedDoppler3",
                                           "SpeedDoppler4", "SpeedDoppler5"],
                            window=(1.0, 906.0))
    a = pl.transfer(time=p["time"], speeds=p["speeds"], car=4, window=(100.0, 800.0))
    assert_transfer_is_cli(a, c)


def test_a_known_transfer_is_measured(tmp_path):
    # The follower copies the leader 1 s late at 0.9 of its swings: gain 0.9, phase −ω·1 s.
    t = np.arange(4000) * 0.1
    lead = 10 + np.sin(0.4 * t) + 0.5 * np.sin(0.13 * t)
    follow = 10 + 0.9 * (np.interp(t - 1.0, t, lead) - 10)
    r = pl.transfer(time=t[10:], speeds=[lead[10:], follow[10:]], segment=102.4)
    i = int(np.argmin(np.abs(r["omega"] - 0.4)))
    assert r["gain"][i] == pytest.approx(0.9, abs=0.03)
    assert r["phase"][i] == pytest.approx(-r["omega"][i], abs=0.05)
    assert r["coherence"][i] > 0.99


@pytest.mark.parametrize("cli_args, kwargs", [
    (["--model", "idm", "--n", "5", "--car", "6"], dict(scenario={"n_vehicles": 5}, car=6)),
    (["--model", "idm", "--n", "5", "--car", "1"], dict(scenario={"n_vehicles": 5}, car=1)),
    (["--model", "idm", "--n", "5", "--segment", "1000"],
     dict(scenario={"n_vehicles": 5}, segment=1000.0)),
    (["--model", "idm", "--n", "5", "--segment", "0.5"],
     dict(scenario={"n_vehicles": 5}, segment=0.5)),
    (["--model", "idm", "--n", "5", "--window", "1499:1500"],
     dict(scenario={"n_vehicles": 5}, window=(1499.0, 1500.0))),
    (["--model", "idm", "--set", "t=-1"], dict(params={"t": -1.0})),
])
def test_refusals_are_the_cli_messages(cli, cli_args, kwargs):
    message = cli("transfer", *cli_args, fail=True)
    with pytest.raises(ValueError) as e:
        pl.transfer("idm", **kwargs)
    # The same message, the field named as each front end spells it: the CLI's flag
    # (`--car: ...`), Python's keyword (`parameter `car`: ...`); a model parameter as it is.
    python = re.sub(r"^--([a-z]+): ", r"parameter `\1`: ", message)
    assert str(e.value) == python
    assert python.startswith("parameter `")


def test_refusals_name_the_parameter(data_dir):
    with pytest.raises(ValueError, match=r"^parameter `car`: car 6: the transfer is to a "
                                         r"follower, car 2 to 5$"):
        pl.transfer("idm", scenario={"n_vehicles": 5}, car=6)
    with pytest.raises(ValueError, match=r"^parameter `window`: holds 11 samples of 0.1 s; a "
                                         r"transfer needs at least 32"):
        pl.transfer("idm", scenario={"n_vehicles": 5}, window=(1499.0, 1500.0))
    with pytest.raises(ValueError, match=r"^transfer: give model= .* exactly one"):
        pl.transfer()
    with pytest.raises(ValueError, match=r"^transfer: give model="):
        pl.transfer("idm", time=[0.0, 0.1], speeds=[[1.0, 1.0], [1.0, 1.0]])
    with pytest.raises(ValueError, match=r"^transfer: .* needs both time= and speeds="):
        pl.transfer(time=[0.0, 0.1])
    with pytest.raises(ValueError, match=r"^speeds\[1\]: 2 samples where time has 3"):
        pl.transfer(time=[0.0, 0.1, 0.2], speeds=[[1.0] * 3, [1.0] * 2])
    with pytest.raises(ValueError, match=r"^parameter `platoon`: .*equally spaced"):
        pl.transfer(time=[0.0, 0.1, 0.2, 0.35, 0.4], speeds=[[10.0] * 5] * 2)
    with pytest.raises(ValueError, match=r"^platoon: a platoon file needs time_col="):
        pl.transfer(platoon=data_dir / ACC, speed_cols="SpeedDoppler*")
    with pytest.raises(ValueError, match=r"^unit: "):
        pl.transfer(platoon=data_dir / ACC, time_col="Time", speed_cols="SpeedDoppler*",
                    unit="furlongs")


def test_std_curve_amplification_equals_cli(cli):
    args = ["--n", "12", "--duration", "600", "--window", "200:600"]
    scenario = {"n_vehicles": 12, "duration": 600.0, "window": [200.0, 600.0],
                "perturbation": {"kind": "ornstein-uhlenbeck", "sd": 0.1,
                                 "correlation_time": 10.0}}
    c = cli("std", "--model", "2d-idm", "--seeds", "3", "--seed", "2", "--leader-noise",
            "0.1,10", *args)
    s = pl.std_curve("2d-idm", scenario=scenario, seeds=3, seed=2)
    assert json_form(s["amplification"].tolist()) == c["amplification"]
    assert json_form(s["amplification_sd"].tolist()) == c["amplification_sd"]
    assert json_form(s["amplification_summary"]) == c["amplification_summary"]
    for key in ["amplitude_ratio", "amplitude_ratio_sd"]:
        assert json_form(s[key].tolist()) == c[key], key
    assert json_form(s["amplitude_ratio_summary"]) == c["amplitude_ratio_summary"]
    # The amplitude ratio of each seed is the ratio of its cars' peak-to-peak speeds, the
    # runs' own (simulate's peak_to_peak_speed, seed by seed).
    amp = np.array([pl.simulate("2d-idm", scenario=scenario, seed=k, interval=0)
                    ["peak_to_peak_speed"] for k in (2, 3, 4)])
    assert (amp > 0).all() and amp.shape == (3, 12)
    np.testing.assert_allclose(s["amplitude_ratio"], (amp[:, 1:] / amp[:, :-1]).mean(axis=0),
                               rtol=1e-12)
    # Γ of each seed is the ratio of its own curve; the result is their mean over the seeds.
    ratios = s["per_seed"][:, 1:] / s["per_seed"][:, :-1]
    assert s["amplification"].shape == (11,)
    assert np.allclose(s["amplification"], ratios.mean(axis=0), rtol=1e-12)
    assert np.allclose(s["amplification_sd"], ratios.std(axis=0, ddof=1), rtol=1e-9)


def test_a_deterministic_platoon_s_gamma_is_its_std_ratio():
    s = pl.std_curve("ovm", scenario={"n_vehicles": 10, "duration": 600.0, "perturbation": {
        "kind": "ornstein-uhlenbeck", "sd": 0.1, "correlation_time": 10.0}}, seeds=1)
    m = s["mean"]
    assert s["amplification"].tolist() == (m[1:] / m[:-1]).tolist()
    assert s["amplification_sd"].tolist() == [0.0] * 9
    # Without leader noise the leader's std is 0: Γ₂ does not exist (NaN), the rest do.
    q = pl.std_curve("idm", scenario={"n_vehicles": 5, "duration": 300.0,
                                      "perturbation": {"kind": "none"}}, seeds=1)
    assert math.isnan(q["amplification"][0])


def test_platoon_csv_amplification_equals_cli(cli, data_dir):
    path = data_dir / ACC
    c = cli("platoon", path, "--time-col", "Time", "--speed-cols", "SpeedDoppler*")
    p = pl.load_platoon_csv(path, "Time", "SpeedDoppler*")
    assert json_form(p["amplification"]) == c["amplification"]
    assert json_form(p["amplification_summary"]) == c["amplification_summary"]
    assert p["amplification"] == [b / a for a, b in zip(p["std"], p["std"][1:])]


@pytest.mark.skipif(sys.platform == "win32", reason="SIGINT by os.kill is POSIX")
def test_a_long_transfer_is_interrupted_and_the_next_is_the_same():
    before = pl.transfer("idm", scenario={"n_vehicles": 5})
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    # 5000 cars for 3000 s: 1.5e8 vehicle-updates with two traced cars, seconds of work.
    sent = []

    def interrupt():
        sent.append(time.perf_counter())
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(0.3, interrupt)
    outcome, latency = "returned", None
    try:
        timer.start()
        try:
            pl.transfer("idm", scenario={"n_vehicles": 5000, "duration": 3000.0})
        except KeyboardInterrupt:
            outcome, latency = "interrupted", time.perf_counter() - sent[0]
        try:
            timer.join()
        except KeyboardInterrupt:
            pass
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    assert outcome == "interrupted"
    # The call stops waiting within one poll (0.05 s) of the signal; 1 s, as test_interrupt.py
    # allows, for a loaded machine. (The run itself ends in the background: no stop hook.)
    assert latency < 1.0, f"{latency:.3f} s from SIGINT to KeyboardInterrupt"
    after = pl.transfer("idm", scenario={"n_vehicles": 5})
    for key in SERIES + ["theory_gain"]:
        assert after[key].tobytes() == before[key].tobytes(), key


def assert_occupancy_is_cli(o, c):
    """An occupancy result against the CLI's document, value for value."""
    assert set(o) == set(c), (set(o) ^ set(c))
    for key in ["spacing_edges", "speed_edges", "counts"]:
        assert json_form(o[key].tolist()) == c[key], key
    for key in ["car", "dt", "samples", "outside", "spacing_axis", "speed_axis", "distance"]:
        if key in c:
            assert json_form(o[key]) == c[key], key
    assert list(o["window"]) == c["window"]
    if "against" in c:
        a, b = o["against"], c["against"]
        assert json_form(a["counts"].tolist()) == b["counts"]
        assert [a["samples"], a["outside"], a["dt"], list(a["window"])] == \
            [b["samples"], b["outside"], b["dt"], b["window"]]


def test_simulated_occupancy_against_a_model_equals_cli(cli):
    c = cli("occupancy", "--model", "idm", "--n", "8", "--car", "3", "--leader-noise", "0.1,10",
            "--against", "ovm", "--against-seed", "2", "--bins", "30:20")
    o = pl.occupancy("idm", scenario={"n_vehicles": 8, "perturbation": {
        "kind": "ornstein-uhlenbeck", "sd": 0.1, "correlation_time": 10}}, car=3,
        against="ovm", against_seed=2, bins=(30, 20))
    assert_occupancy_is_cli(o, c)
    assert o["counts"].shape == (30, 20) and o["counts"].sum() == o["samples"]
    assert o["distance"]["kind"] == "overlap" and 0 < o["distance"]["value"] <= 1


def test_occupancy_as_frame_has_one_row_per_cell():
    need("pandas")
    kw = dict(scenario={"n_vehicles": 6, "duration": 400, "perturbation": {
        "kind": "ornstein-uhlenbeck", "sd": 0.1, "correlation_time": 10}}, car=3,
        against="ovm", bins=(4, 3))
    o = pl.occupancy("idm", **kw)
    f = pl.occupancy("idm", as_frame=True, **kw)["cells"]
    assert len(f) == 12
    # spacing bin outer, speed bin inner, as counts[spacing bin][speed bin]
    assert list(f["count"]) == o["counts"].ravel().tolist()
    assert list(f["against_count"]) == np.asarray(o["against"]["counts"]).ravel().tolist()
    assert f["spacing_lo"].iloc[3] == o["spacing_edges"][1] and f["speed_hi"].iloc[3] == o["speed_edges"][1]
    assert abs(f["share"].sum() - (o["samples"] - o["outside"]) / o["samples"]) < 1e-12


def test_measured_occupancy_against_itself_is_at_distance_zero(cli, data_dir):
    path = data_dir / ACC
    cols = ["--time-col", "Time", "--speed-cols", "SpeedDoppler*", "--gap-cols", "Spacing*"]
    c = cli("occupancy", "--platoon", path, *cols, "--car", "4", "--window", "100:800",
            "--against", path)
    o = pl.occupancy(platoon=path, time_col="Time", speed_cols="SpeedDoppler*",
                     gap_cols="Spacing*", car=4, window=(100.0, 800.0), against=path)
    assert_occupancy_is_cli(o, c)
    assert o["distance"] == {"kind": "overlap", "value": 0.0}


@pytest.mark.parametrize("cli_args, kwargs", [
    (["--car", "9"], dict(car=9)),
    (["--bins", "0:10"], dict(bins=(0, 10))),
    (["--spacing-range", "5:1"], dict(spacing_range=(5.0, 1.0))),
])
def test_occupancy_refusals_are_the_cli_messages(cli, cli_args, kwargs):
    message = cli("occupancy", "--model", "idm", "--n", "8", *cli_args, fail=True)
    with pytest.raises(ValueError) as e:
        pl.occupancy("idm", scenario={"n_vehicles": 8}, **kwargs)
    # The CLI's flag (`--car: ...`, `--bins ...`), Python's keyword (`parameter `car`: ...`,
    # `bins: ...`): the same words after it.
    tail = re.sub(r"^--[a-z-]+( \d+:\d+)?: ", "", message)
    assert str(e.value).endswith(tail), (str(e.value), message)
    with pytest.raises(ValueError, match=r"^occupancy: give model= .* exactly one"):
        pl.occupancy()

"""as_frame=True: the same numbers as pandas DataFrames, one row per observation; without
pandas, dicts of numpy arrays by default and an ImportError naming pandas when a frame is
asked for."""

import builtins

import numpy as np
import pytest

import platoon_lab as pl
from conftest import need

@pytest.fixture
def pd():
    """pandas, for the tests of frames: skipped saying so when it is genuinely absent, a
    failure under CI, which installs it (the no-pandas tests below run either way)."""
    return need("pandas", " (as_frame=True)")


SMALL = {"n_vehicles": 6, "duration": 300.0, "window": [100.0, 300.0]}
ACC = "openacc-astazero-040719-platoon9.csv"


def test_simulate_frames_are_the_arrays(pd):
    a = pl.simulate("2d-idm", scenario={**SMALL, "trace_cars": [2]}, seed=3, interval=5.0)
    f = pl.simulate("2d-idm", scenario={**SMALL, "trace_cars": [2]}, seed=3, interval=5.0,
                    as_frame=True)
    tr = f["trajectories"]
    assert list(tr.columns) == ["t", "car", "x", "v", "spacing"]
    assert len(tr) == a["x"].size and "x" not in f and "t" not in f
    # Row (sample i, car k) of the long table is element [i, k] of the arrays.
    row = tr[(tr["car"] == 4) & (tr["t"] == a["t"][7])]
    assert row["x"].item() == a["x"][7, 3] and row["v"].item() == a["v"][7, 3]
    assert tr[tr["car"] == 1]["spacing"].isna().all()
    traces = f["traces"]
    assert list(traces.columns) == ["car", "t", "v", "v_ahead", "spacing", "in_window"]
    one = a["traces"][0]
    assert (traces["v"].to_numpy() == one["v"]).all()
    assert traces["in_window"].sum() == len(one["t"]) - one["window_start"]
    assert f["std_speed"] == a["std_speed"]


def test_std_curve_frame_is_the_arrays(pd):
    a = pl.std_curve("sdam", scenario=SMALL, seeds=3, seed=2)
    f = pl.std_curve("sdam", scenario=SMALL, seeds=3, seed=2, as_frame=True)
    c = f["curve"]
    assert list(c.columns) == ["car", "mean", "sd", "reference", "amplification",
                               "amplification_sd", "amplitude_ratio", "amplitude_ratio_sd"]
    assert c["car"].tolist() == list(range(1, 7))
    assert c["mean"].tolist() == a["mean"].tolist() and c["sd"].tolist() == a["sd"].tolist()
    # Car 1 has no car ahead; SDAM's leader drives at a constant speed here (σ₁ = 0), so Γ₂ is
    # NaN in the engine's arrays too: compared with NaN equal to NaN, in the same places.
    assert np.isnan(c["amplification"].iloc[0])
    np.testing.assert_array_equal(c["amplification"].iloc[1:], a["amplification"])
    np.testing.assert_array_equal(c["amplification_sd"].iloc[1:], a["amplification_sd"])
    assert np.isfinite(a["amplification"][1:]).all()
    np.testing.assert_array_equal(c["amplitude_ratio"].iloc[1:], a["amplitude_ratio"])
    np.testing.assert_array_equal(c["amplitude_ratio_sd"].iloc[1:], a["amplitude_ratio_sd"])
    p = f["per_seed"]
    assert list(p.columns) == ["seed", "car", "std"] and len(p) == 18
    assert p[(p["seed"] == 3) & (p["car"] == 5)]["std"].item() == a["per_seed"][1, 4]
    assert f["table1"] == a["table1"]


def test_run_batch_frames(pd):
    params = [{"sigma": 0.5}, {"sigma": 1.0}]
    a = pl.run_batch("sdam", params, [4, 9], SMALL, full=True)
    f = pl.run_batch("sdam", params, [4, 9], SMALL, full=True, as_frame=True)
    c = f["curves"]
    assert list(c.columns) == ["set", "seed", "car", "std"] and len(c) == 2 * 2 * 6
    assert c[(c["set"] == 1) & (c["seed"] == 9) & (c["car"] == 6)]["std"].item() == \
        a["curves"][1, 1, 5]
    r = f["runs"]
    assert list(r.columns) == ["set", "seed", "collisions", "non_finite", "min_spacing"]
    assert r["min_spacing"].tolist() == a["min_spacing"].ravel().tolist()
    plain = pl.run_batch("sdam", params, [4, 9], SMALL, as_frame=True)
    assert plain["std"].tolist() == a["curves"].ravel().tolist()
    assert plain["seed"].unique().tolist() == [4, 9]


def test_platoon_csv_and_transfer_and_ngsim_frames(data_dir, pd):
    a = pl.load_platoon_csv(data_dir / ACC, "Time", "SpeedDoppler*")
    f = pl.load_platoon_csv(data_dir / ACC, "Time", "SpeedDoppler*", as_frame=True)
    s = f["speeds"]
    assert list(s.columns) == ["Time"] + a["columns"]
    assert s["SpeedDoppler3"].tolist() == a["speeds"][2].tolist()
    assert s["Time"].tolist() == a["time"].tolist() and "time" not in f
    t = pl.transfer("idm", scenario={"n_vehicles": 4}, as_frame=True)
    sp = t["spectrum"]
    assert list(sp.columns) == ["omega", "gain", "phase", "coherence", "theory_gain"]
    assert sp["gain"].tolist() == pl.transfer("idm", scenario={"n_vehicles": 4})["gain"].tolist()
    n = pl.load_ngsim(data_dir / "ngsim-portal-peachtree-sample.csv", as_frame=True)
    assert isinstance(n["rows"], pd.DataFrame) and isinstance(n["vehicles"], pd.DataFrame)
    assert len(n["rows"]) == n["summary"]["rows_kept"]


def test_default_is_dicts_of_numpy_arrays(data_dir):
    n = pl.load_ngsim(data_dir / "ngsim-portal-peachtree-sample.csv")
    assert isinstance(n["rows"], dict) and isinstance(n["rows"]["t"], np.ndarray)
    assert isinstance(pl.std_curve("idm", scenario=SMALL, seeds=1)["mean"], np.ndarray)


@pytest.fixture
def no_pandas(monkeypatch):
    """pandas made unimportable, as in a venv without it."""
    real = builtins.__import__

    def fake(name, *args, **kwargs):
        if name == "pandas" or name.startswith("pandas."):
            raise ImportError("No module named 'pandas'")
        return real(name, *args, **kwargs)

    monkeypatch.delitem(__import__("sys").modules, "pandas", raising=False)
    monkeypatch.setattr(builtins, "__import__", fake)


@pytest.mark.parametrize("call", [
    lambda d: pl.simulate("idm", scenario=SMALL, as_frame=True),
    lambda d: pl.std_curve("idm", scenario=SMALL, seeds=1, as_frame=True),
    lambda d: pl.run_batch("idm", [{}], [1], SMALL, as_frame=True),
    lambda d: pl.load_platoon_csv(d / ACC, "Time", "SpeedDoppler*", as_frame=True),
    lambda d: pl.transfer("idm", scenario={"n_vehicles": 3}, as_frame=True),
    lambda d: pl.load_ngsim(d / "ngsim-portal-peachtree-sample.csv", as_frame=True),
])
def test_without_pandas_a_frame_is_refused_naming_pandas(no_pandas, data_dir, call):
    with pytest.raises(ImportError, match=r"^as_frame=True needs pandas, which is not "
                                          r"installed: pip install pandas"):
        call(data_dir)


def test_without_pandas_results_are_dicts_of_arrays(no_pandas, data_dir):
    n = pl.load_ngsim(data_dir / "ngsim-portal-peachtree-sample.csv")
    assert isinstance(n["rows"], dict) and isinstance(n["rows"]["v"], np.ndarray)
    t = pl.transfer("idm", scenario={"n_vehicles": 3})
    assert isinstance(t["gain"], np.ndarray)

"""Identifiability of a calibration: calibrate(...) returns the CLI's
``identifiability``, ``profile``, ``threshold`` and ``profile_budget``; ``profile=0`` turns them
off; ``profile_mode="slice"`` slices through the best set; bad options and profiles past the
evaluations limit raise ValueError with the core's message before anything runs."""

import pytest

import platoon_lab as pl


PAIR_CLI = ("--time-col", "t", "--speed-cols", "v_leader,v_follower", "--gap-cols", "spacing",
            "--fit-window", "100:1000", "--free", "a_max,b=0.1:15,d0,t", "--budget", "400")


def _pair(data_dir, **kw):
    path = data_dir / "openacc-pair-050719-platoon1-f3.csv"
    record = pl.load_platoon_record(path, "t", "v_leader,v_follower", gap_cols=["spacing"])
    return pl.calibrate(model="idm", free="a_max,b=0.1:15,d0,t", budget=400,
                        objective={"kind": "trajectory", "record": record,
                                   "fit_window": [100, 1000]}, **kw)


def test_calibrate_returns_the_clis_identifiability(cli, data_dir):
    from conftest import json_form

    path = data_dir / "openacc-pair-050719-platoon1-f3.csv"
    c = cli("calibrate", "--model", "idm", "--platoon", path, *PAIR_CLI, "--profile", "9")
    r = _pair(data_dir, profile=9)
    r.pop("seconds")
    c.pop("seconds")
    assert json_form(r) == c
    assert r["profile_budget"] == 16 and r["profile_evaluations"] == 9 * 4 * 16
    assert r["threshold"]["kind"] == "tolerance"
    assert r["threshold"]["value"] == 0.05 * r["best"]["value"]
    names = [i["name"] for i in r["identifiability"]]
    assert names == ["a_max", "b", "d0", "t"] == [p["name"] for p in r["profile"]]
    assert r["best_improved"] is False
    for i, p in zip(r["identifiability"], r["profile"]):
        lo, hi = i["interval"]
        assert lo <= i["best"] <= hi
        assert i["verdict"] in ("determined", "weak", "unidentified", "at bound")
        assert len(p["values"]) == len(p["objective"]) == 9 and p["mode"] == "profile"


def test_profile_options(data_dir):
    off = _pair(data_dir, profile=0)
    assert "identifiability" not in off and "profile" not in off
    wide = _pair(data_dir, profile=5, profile_mode="slice", tolerance=0.5)
    assert wide["profile_budget"] == 1 and wide["profile"][0]["mode"] == "slice"
    assert wide["threshold"]["value"] == 0.5 * wide["best"]["value"]
    short = _pair(data_dir, profile=5, profile_budget=3)
    assert short["profile_budget"] == 3 and short["profile_evaluations"] == 5 * 4 * 3


def test_bad_profiles_raise_value_error_before_anything_runs():
    req = dict(model="2d-idm", free="t1,t2,p", objective={"kind": "std-curve"})
    with pytest.raises(ValueError, match=r"`profile`: 1000 points × 3 free parameters × 11 "
                                         r"evaluations per point: 33000 evaluations is more "
                                         r"than the limit of 5000 evaluations"):
        pl.calibrate(**req, profile=1000)
    with pytest.raises(ValueError, match=r"`profile`: 1 point"):
        pl.calibrate(**req, profile=1)
    with pytest.raises(ValueError, match=r"`tolerance`"):
        pl.calibrate(**req, tolerance=0.0)
    with pytest.raises(ValueError, match=r'^profile_mode: "grid"'):
        pl.calibrate(**req, profile_mode="grid")
    with pytest.raises(ValueError, match=r"`profile_budget`: 0 evaluations per point"):
        pl.calibrate(**req, profile_budget=0)

"""compare(): the CLI's `compare --json` bit for bit, refused by field with the core's
messages, and meaning what it says (a run against itself ties at 0; the calibrated 2D-IDM
beats the preset on common seeds)."""

import pytest

import platoon_lab as pl
from conftest import json_form, need

CALIBRATED = {"t1": 0.467, "t2": 1.212, "p": 0.0164}


def test_compare_equals_cli(cli):
    c = cli("compare", "--run", "idm", "--run", "2d-idm:t1=0.467,t2=1.212,p=0.0164",
            "--seeds", "6", "--n", "20", "--duration", "400", "--first-seed", "3")
    r = pl.compare([{"model": "idm"}, {"model": "2d-idm", "params": CALIBRATED}], seeds=6,
                   first_seed=3, scenario={"n_vehicles": 20, "duration": 400})
    # The CLI adds its wall-clock time; everything else is the same document.
    assert c.pop("seconds") >= 0
    assert json_form(r) == c
    assert r["runs"][1]["label"] == "2d-idm:t1=0.467,t2=1.212,p=0.0164"
    assert r["seeds"] == {"first": 3, "count": 6}


def test_a_run_against_itself_ties_at_zero():
    r = pl.compare([{"model": "ovm", "label": "a"}, {"model": "ovm", "label": "b"}], seeds=4,
                   scenario={"n_vehicles": 15, "duration": 400})
    (p,) = r["pairs"]
    assert (p["a"], p["b"]) == (0, 1)
    assert p["diff_mean"] == 0 and p["ci95"] == [0, 0] and p["verdict"] == "tie"
    assert r["runs"][0]["rmse_per_seed"] == r["runs"][1]["rmse_per_seed"]


def test_calibrated_2d_idm_beats_the_preset_on_common_seeds():
    # The paper's platoon (the reference is its curve); 10 seeds from 11, not the fit's 1-10.
    r = pl.compare([{"model": "2d-idm", "label": "preset"},
                    {"model": "2d-idm", "params": CALIBRATED, "label": "calibrated"}],
                   seeds=10, first_seed=11)
    (p,) = r["pairs"]
    assert p["verdict"] == "b better", p
    assert p["ci95"][0] > 0 and p["diff_mean"] > 0
    assert r["runs"][1]["rmse"] < r["runs"][0]["rmse"]


def test_refusals_name_the_field():
    with pytest.raises(ValueError, match=r"runs\[1\]: .*zz"):
        pl.compare([{"model": "idm"}, {"model": "idm", "params": {"zz": 1}}], seeds=3)
    with pytest.raises(ValueError, match=r'runs\[0\]: unknown field "colour"'):
        pl.compare([{"model": "idm", "colour": 1}, {"model": "idm"}], seeds=3)
    with pytest.raises(ValueError, match="runs"):
        pl.compare([{"model": "idm"}], seeds=3)
    with pytest.raises(ValueError, match="seeds"):
        pl.compare([{"model": "idm"}, {"model": "ovm"}], seeds=1)
    with pytest.raises(ValueError, match="reference"):
        pl.compare([{"model": "idm"}, {"model": "ovm"}], reference="/nonexistent.csv", seeds=3)


def test_frames():
    need("pandas")
    r = pl.compare([{"model": "idm"}, {"model": "ovm"}, {"model": "fvdm"}], seeds=3,
                   scenario={"n_vehicles": 12, "duration": 400}, as_frame=True)
    assert list(r["runs"]["label"]) == ["idm", "ovm", "fvdm"]
    assert len(r["pairs"]) == 3
    assert list(r["pairs"][["a", "b"]].itertuples(index=False, name=None)) == [
        (0, 1), (0, 2), (1, 2)]

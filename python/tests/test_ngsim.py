"""NGSIM files, platoons and experiment CSVs: the CLI's documents, the same problems."""

import numpy as np
import pytest

import platoon_lab as pl
from conftest import json_form, need


@pytest.fixture(scope="module")
def sample(cli, tmp_path_factory):
    """The page's simulated NGSIM sample file (cars 25 and 60 leave lane 1, car 40 cuts in)."""
    path = tmp_path_factory.mktemp("ngsim") / "sample.txt"
    cli("export-ngsim", "--model", "2d-idm", "--seed", "4", "--out", path)
    return path


def test_load_ngsim_summary_equals_cli(cli, sample):
    # --platoons makes the CLI keep the rows, as load_ngsim does.
    c = cli("ngsim", sample, "--lane", "1", "--platoons")
    del c["platoons"]
    d = pl.load_ngsim(sample, lane=1)
    assert json_form(d["summary"]) == c
    assert d["problems"] == d["summary"]["problems"]
    rows = d["rows"]
    assert len(rows["t"]) == d["summary"]["rows_kept"] > 0
    assert set(np.unique(np.asarray(rows["lane"]))) == {1}
    assert len(d["vehicles"]["vehicle_id"]) == d["summary"]["vehicles_kept"]


def test_load_ngsim_gives_dataframes_with_pandas(sample):
    pd = need("pandas")
    # Dicts of numpy columns by default, with or without pandas; DataFrames when asked.
    assert isinstance(pl.load_ngsim(sample)["rows"], dict)
    d = pl.load_ngsim(sample, as_frame=True)
    assert isinstance(d["rows"], pd.DataFrame) and isinstance(d["vehicles"], pd.DataFrame)
    assert list(d["rows"].columns[:3]) == ["vehicle", "vehicle_id", "line"]
    # Every row's vehicle_id is its vehicle's.
    v = d["vehicles"]
    assert (v["vehicle_id"].to_numpy()[d["rows"]["vehicle"].to_numpy()]
            == d["rows"]["vehicle_id"].to_numpy()).all()


def test_platoons_equal_cli(cli, sample):
    c = cli("ngsim", sample, "--platoons")["platoons"]
    p = pl.platoons(sample)
    # The CLI adds each candidate's growth along the chain (Γ of its std curve, the ratio of
    # its cars' peak-to-peak speeds) where it has them; platoons() has the core's platoons
    # only (pl.load_platoon_csv and pl.std_curve give Γ). Everything else is the same.
    for period in c:
        for cand in period["candidates"]:
            for key in [k for k in cand if k.startswith(("amplification", "amplitude_ratio"))]:
                del cand[key]
    assert json_form(p) == c
    assert len(p) >= 1 and p[0]["candidates"], "the sample has an oscillation platoon"
    assert len(p[0]["candidates"][0]["std"]) >= 10


def test_ngsim_problems_and_refusals_are_the_cli_messages(cli, tmp_path):
    bad = tmp_path / "bad.txt"
    bad.write_text(
        "2 13 437 1118846980200 16.4 35.3 6451137.6 1873344.9 14.5 4.9 2 40.0 0 2 0 0 0 0\n"
        "2 14 437 1118846980300 x 35.4 6451137.6 1873344.9 14.5 4.9 2 40.0 0 2 0 0 0 0\n"
        "garbage\n")
    c = cli("ngsim", bad, "--platoons")
    d = pl.load_ngsim(bad)
    assert json_form(d["problems"]) == c["problems"]
    messages = {p["kind"]: p["first"]["message"] for p in d["problems"]}
    assert messages["bad_number"] == "bad.txt:2:5: Local_X 'x' is not a number; line skipped"
    refused = tmp_path / "header.csv"
    refused.write_text("Vehicle_ID,Frame_ID,Local_Y\n1,2,3\n")
    message = cli("ngsim", refused, fail=True)
    with pytest.raises(ValueError) as e:
        pl.load_ngsim(refused)
    assert str(e.value) == message
    assert message.startswith("header.csv:1: the header lacks the column(s) v_Vel, Lane_ID")
    with pytest.raises(ValueError, match="missing.txt: "):
        pl.load_ngsim(tmp_path / "missing.txt")


def test_platoon_csv_equals_cli(cli, tmp_path):
    path = tmp_path / "exp.csv"
    rng = np.random.default_rng(1)
    t = np.arange(0, 60, 0.1)
    speeds = 10 + rng.normal(0, 1, (4, t.size)).cumsum(axis=1) * 0.01
    lines = ["time,v1,v2,v3,v4,note"] + [
        f"{t[i]:.1f}," + ",".join(f"{speeds[k, i]:.4f}" for k in range(4)) + ",x"
        for i in range(t.size)]
    path.write_text("\n".join(lines) + "\n")
    c = cli("platoon", path, "--time-col", "time", "--speed-cols", "v*", "--unit", "km/h")
    p = pl.load_platoon_csv(path, "time", "v*", unit="km/h")
    assert p["std"] == c["std"] and p["samples"] == c["samples"] and p["columns"] == c["columns"]
    assert p["speeds"].shape == (4, t.size)
    q = pl.load_platoon_csv(path, "time", ["v4", "v1"], unit="kmh")
    assert q["std"] == [p["std"][3], p["std"][0]]
    with pytest.raises(ValueError, match="unit: `furlongs` is not a speed unit"):
        pl.load_platoon_csv(path, "time", "v*", unit="furlongs")
    message = cli("platoon", path, "--time-col", "clock", "--speed-cols", "v*", fail=True)
    with pytest.raises(ValueError) as e:
        pl.load_platoon_csv(path, "clock", "v*")
    assert str(e.value) == message and "exp.csv:1:" in message


def test_real_files(cli, data_dir):
    portal = data_dir / "ngsim-portal-peachtree-sample.csv"
    c = cli("ngsim", portal, "--platoons")
    d = pl.load_ngsim(portal)
    assert json_form(pl.platoons(portal)) == c.pop("platoons")
    assert json_form(d["summary"]) == c
    assert any(p["kind"] == "reused_vehicle_id" for p in d["problems"])
    acc = data_dir / "openacc-astazero-040719-platoon9.csv"
    c = cli("platoon", acc, "--time-col", "Time", "--speed-cols", "SpeedDoppler*")
    p = pl.load_platoon_csv(acc, "Time", "SpeedDoppler*")
    assert p["std"] == c["std"] and p["cars"] == 5

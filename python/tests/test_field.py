"""The speed field: field() is the CLI's `field --json` bit for bit (numpy arrays, NaN for
the JSON's null), of a simulated run and of an NGSIM lane, with the CLI's refusals; the
DataFrame is the CLI's --out CSV."""

import numpy as np
import pytest

import platoon_lab as pl
from conftest import json_form, need

QUANTITIES = ["speed", "flow", "density"]


def assert_field_is_cli(f, c):
    """A field against the CLI's document, float for float."""
    assert json_form(f["t_edges"].tolist()) == c["t_edges"]
    assert json_form(f["x_edges"].tolist()) == c["x_edges"]
    for q in QUANTITIES:
        assert f[q].shape == (len(c["t_edges"]) - 1, len(c["x_edges"]) - 1), q
        assert json_form(f[q].tolist()) == c[q], q
    for key in ["cell", "occupied", "units", "source"]:
        assert json_form(f[key]) == c[key], key


def test_simulated_field_equals_cli(cli):
    c = cli("field", "--model", "2d-idm", "--n", "20", "--duration", "300", "--seed", "3",
            "--cell", "7.5:80", "--window", "20:280", "--leader-noise", "0.1,10")
    f = pl.field("2d-idm", scenario={"n_vehicles": 20, "duration": 300.0, "perturbation": {
        "kind": "ornstein-uhlenbeck", "sd": 0.1, "correlation_time": 10.0}}, seed=3,
        cell=(7.5, 80.0), window=(20.0, 280.0))
    assert_field_is_cli(f, c)
    # Empty cells are NaN in every quantity, and flow = density × speed elsewhere.
    empty = np.isnan(f["speed"])
    assert empty.any() and (~empty).sum() == f["occupied"]
    assert (np.isnan(f["flow"]) == empty).all() and (np.isnan(f["density"]) == empty).all()
    q, k, v = f["flow"][~empty], f["density"][~empty], f["speed"][~empty]
    assert np.allclose(q, k * v, rtol=1e-12, atol=0)


def test_ngsim_lane_field_equals_cli(cli, data_dir):
    path = data_dir / "ngsim-portal-peachtree-sample.csv"
    c = cli("field", "--ngsim", path, "--location", "peachtree", "--lane", "1", "--cell",
            "5:20")
    f = pl.field(ngsim=path, location="peachtree", lane=1, cell=[5, 20])
    assert_field_is_cli(f, c)
    assert f["source"]["kind"] == "ngsim" and f["source"]["lane"] == 1


def test_the_frame_has_one_row_per_cell(cli):
    need("pandas")
    f = pl.field("idm", scenario={"n_vehicles": 5, "duration": 100.0}, cell=(10, 50),
                 as_frame=True)
    cells = f["cells"]
    nt, nx = f["speed"].shape
    assert len(cells) == nt * nx
    assert list(cells.columns) == ["t_start", "t_end", "x_start", "x_end", *QUANTITIES]
    row = cells.iloc[nx + 2]
    assert (row["t_start"], row["x_end"]) == (f["t_edges"][1], f["x_edges"][3])
    assert np.array_equal(cells["speed"].to_numpy(), f["speed"].ravel(), equal_nan=True)


@pytest.mark.parametrize("kwargs, flags, words", [
    ({"cell": (0, 100)}, ["--cell", "0:100"], "finite numbers above 0"),
    ({"cell": (0.01, 0.1)}, ["--cell", "0.01:0.1"], "speed-field cells"),
    ({"window": (200, 100)}, ["--window", "200:100"], "the start before the end"),
    ({"interval": 0.15}, ["--interval", "0.15"], "not a multiple of the model's step"),
])
def test_refusals_are_the_cli_s(cli, kwargs, flags, words):
    message = cli("field", "--model", "idm", "--duration", "300", *flags, fail=True)
    assert words in message
    with pytest.raises(ValueError) as e:
        pl.field("idm", scenario={"duration": 300.0}, **kwargs)
    # The same sentence after the field's name (the CLI names the flag, Python the argument).
    assert str(e.value).split(": ", 1)[1].split("; to raise it")[0] == \
        message.split(": ", 1)[1].split("; to raise it")[0]
    with pytest.raises(ValueError, match="give model= .* or ngsim="):
        pl.field()

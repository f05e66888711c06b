"""The installed package: an abi3 wheel for CPython >= 3.9, the documented functions."""

import importlib.metadata
import pathlib

import platoon_lab as pl
from platoon_lab import _native


def test_wheel_is_abi3_for_cpython_39_and_up():
    wheel = importlib.metadata.distribution("platoon-lab").read_text("WHEEL")
    tags = [line.split(": ", 1)[1] for line in wheel.splitlines() if line.startswith("Tag: ")]
    assert tags and all(t.startswith("cp39-abi3-") for t in tags), wheel
    assert pathlib.Path(_native.__file__).name.startswith("_native.abi3."), _native.__file__


def test_public_functions():
    for name in ["models", "simulate", "std_curve", "load_ngsim", "platoons",
                 "load_platoon_csv", "load_platoon_record", "score", "paper_experiments",
                 "run_batch", "calibrate", "sweep", "limits", "set_limits", "transfer"]:
        assert callable(getattr(pl, name)), name
        assert getattr(pl, name).__doc__, name

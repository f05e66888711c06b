"""Python values the binding refuses, naming them: bools and ints too large for a float as
parameter values, trajectory intervals that are not whole model steps, curves past the car
limit; and a run too large for memory raises MemoryError instead of aborting the process."""

import pathlib

import numpy as np
import pytest

import platoon_lab as pl

SMALL = {"n_vehicles": 20, "duration": 300.0, "window": [100.0, 300.0]}


def test_bools_are_not_numbers():
    with pytest.raises(ValueError, match=r'^params\["t"\]: expected a number, got bool \(True\)$'):
        pl.simulate("idm", {"t": True}, SMALL)
    with pytest.raises(ValueError, match=r'^params\[1\]\["p"\]: expected a number, got bool'):
        pl.run_batch("2d-idm", [{}, {"p": False}], [1], SMALL)
    arr = np.array([(0.8, True)], dtype=[("t1", "f8"), ("p", "?")])
    with pytest.raises(ValueError, match=r'^params: structured array field "p" is bool'):
        pl.run_batch("2d-idm", arr, [1], SMALL)
    with pytest.raises(ValueError, match=r'^params\["t1"\]: expected a number, got bool'):
        pl.sweep(model="2d-idm", params={"t1": True}, x="p=0:0.05:2", seeds=1)
    # Ints and floats are numbers; numpy's too.
    assert pl.simulate("idm", {"t": 1, "a_max": np.float64(1.2)}, SMALL, interval=0.0)["steps"] == 3000


def test_an_int_too_large_for_a_float_says_so():
    with pytest.raises(ValueError, match=r'^params\["t"\]: the int of about 10\^400 is too '
                                         r'large for a float \(at most about 1\.8e308\)$'):
        pl.simulate("idm", {"t": 10**400})
    # Past the digits Python itself prints (4300): still named, without printing it.
    with pytest.raises(ValueError, match=r"the int of about 10\^5000 is too large"):
        pl.std_curve("idm", {"t": 10**5000})


def test_a_trajectory_interval_must_be_whole_model_steps():
    msg = ("parameter `scenario.trajectory_interval`: 0.05 s is not a multiple of the model's "
           "step 0.1 s; use 0.1, 0.2, 0.3 s, … (the nearest: 0.1 s), or 0 for no trajectories")
    with pytest.raises(ValueError) as e:
        pl.simulate("idm", scenario=SMALL, interval=0.05)
    assert str(e.value) == msg
    with pytest.raises(ValueError, match=r"1\.05 s is not a multiple .* \(the nearest: 1 s or 1\.1 s\)"):
        pl.simulate("idm", scenario=SMALL, interval=1.05)
    # In the scenario as in the argument; KKW's step is 1 s.
    with pytest.raises(ValueError, match=r"0\.05 s is not a multiple of the model's step 0\.1 s"):
        pl.simulate("idm", scenario={**SMALL, "trajectory_interval": 0.05})
    with pytest.raises(ValueError, match=r"2\.5 s is not a multiple of the model's step 1 s"):
        pl.simulate("kkw", scenario=SMALL, interval=2.5)
    with pytest.raises(ValueError, match=r'^interval: expected a number, got bool'):
        pl.simulate("idm", scenario=SMALL, interval=True)
    # Whole steps pass and are the samples asked for.
    r = pl.simulate("idm", scenario=SMALL, interval=0.3)
    assert len(r["t"]) == 1001 and r["t"][1] == pytest.approx(0.3)
    assert pl.simulate("idm", scenario={**SMALL, "trajectory_interval": 2.0})["interval"] == 2.0
    # Unasked, the default 1 s is taken as whole steps: SDAM's τ of 1.2 s samples every step.
    r = pl.simulate("sdam", scenario=SMALL)
    assert r["interval"] == 1.2 and r["t"][1] == 1.2
    assert pl.simulate("idm", scenario=SMALL)["interval"] == 1.0


def test_score_is_bounded_by_the_car_and_seed_limits():
    with pytest.raises(ValueError, match=r"^per_seed: 100001 cars is more than the limit of "
                                         r"100000 cars .*; to raise it: platoon_lab\.set_limits\(cars=N\)$"):
        pl.score(np.ones((2, 100_001)))
    with pytest.raises(ValueError, match=r"^per_seed: 1001 seeds is more than the limit of 1000"):
        pl.score([[1.0, 2.0]] * 1001)
    ok = pl.score(np.full((2, 30), 0.5))
    assert ok["seeds"] == 2 and ok["cars"] == 30 and ok["rmse"]["mean"] > 0


@pytest.fixture
def no_limits():
    before = pl.limits()
    pl.set_limits(updates=2**64 - 1, samples=2**64 - 1, cars=2**64 - 1)
    try:
        yield
    finally:
        pl.set_limits({k: before[k] for k in ["updates", "samples", "cars"]})
        assert pl.limits() == before


def test_a_run_too_large_for_memory_raises_memory_error(no_limits):
    overcommit = pathlib.Path("/proc/sys/vm/overcommit_memory")
    if overcommit.exists() and overcommit.read_text().strip() == "1":
        pytest.skip("overcommit mode 1 hands out 8.8e12 bytes and kills the process when "
                    "they are filled")
    huge = {"n_vehicles": 2**40}
    want = r"^could not allocate 8\.8e12 bytes for the cars' positions"
    with pytest.raises(MemoryError, match=want):
        pl.simulate("idm", scenario=huge)
    with pytest.raises(MemoryError, match=want):
        pl.std_curve("2d-idm", scenario=huge, seeds=1)
    with pytest.raises(MemoryError, match=want):
        pl.run_batch("idm", [{}], [1], scenario=huge)
    # The process goes on.
    assert pl.simulate("idm", scenario=SMALL, interval=0.0)["cars"] == 20

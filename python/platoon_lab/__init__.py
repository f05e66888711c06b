"""Platoon Lab from Python: the same Rust engine as the command line and the web page.

Every function releases the GIL while the engine works; results are bit-identical to
``platoon-lab ... --json``. Bad input raises ``ValueError`` with the engine's message (the
parameter, the scenario field, or file:line:column); a run whose memory cannot be allocated
raises ``MemoryError``. Ctrl-C raises ``KeyboardInterrupt`` during every long call: the engine
looks for signals between slices of its work. Results are dicts of numpy arrays;
``as_frame=True`` gives pandas DataFrames where the result is a table (pandas is optional:
``pip install "./python[pandas]"``).
"""

from ._api import (
    calibrate,
    compare,
    field,
    limits,
    load_ngsim,
    load_platoon_csv,
    load_platoon_record,
    models,
    occupancy,
    paper_experiments,
    platoons,
    run_batch,
    score,
    set_limits,
    simulate,
    std_curve,
    sweep,
    transfer,
)
from ._native import __version__

__all__ = [
    "__version__",
    "calibrate",
    "compare",
    "field",
    "limits",
    "load_ngsim",
    "load_platoon_csv",
    "load_platoon_record",
    "models",
    "occupancy",
    "paper_experiments",
    "platoons",
    "run_batch",
    "score",
    "set_limits",
    "simulate",
    "std_curve",
    "sweep",
    "transfer",
]

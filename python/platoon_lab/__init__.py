"""Platoon Lab from Python: the same Rust engine as the command line and the web page.

Every function releases the GIL while the engine works; results are bit-identical to
``platoon-lab ... --json``. Bad input raises ``ValueError`` with the engine's message (the
parameter, the scenario field, or file:line:column); a run whose memory cannot be allocated
raises ``MemoryError``. Ctrl-C raises ``KeyboardInterrupt`` during every long call: the engine
looks for signals between slices of its work.
"""

import os as _os

from ._native import (
    __version__,
    calibrate,
    limits,
    load_platoon_csv,
    load_platoon_record,
    models,
    paper_experiments,
    platoons,
    run_batch,
    score,
    set_limits,
    simulate,
    std_curve,
    sweep,
)
from ._native import load_ngsim as _load_ngsim

__all__ = [
    "__version__",
    "calibrate",
    "limits",
    "load_ngsim",
    "load_platoon_csv",
    "load_platoon_record",
    "models",
    "paper_experiments",
    "platoons",
    "run_batch",
    "score",
    "set_limits",
    "simulate",
    "std_curve",
    "sweep",
]


def load_ngsim(path, location=None, lane=None):
    """Loads an NGSIM file (original text or data-portal CSV), keeping ``location`` and ``lane``
    when given. Returns a dict with ``rows`` (one row per kept sample, SI units) and ``vehicles``
    (one row per vehicle) as pandas DataFrames when pandas is installed, else as dicts of numpy
    columns, plus the load ``summary`` and its ``problems`` (kind, action, count, first lines,
    first message)."""
    out = _load_ngsim(_os.fspath(path), location, lane)
    try:
        import pandas
    except ImportError:
        return out
    out["rows"] = pandas.DataFrame(out["rows"])
    out["vehicles"] = pandas.DataFrame(out["vehicles"])
    return out

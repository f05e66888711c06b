"""The documentation cannot rot: every ```python block of README.md and python/README.md runs
as written from the repository's root in a fresh interpreter, and every public function's
docstring has numpydoc sections naming each of its parameters.

A block that does not mention pandas or matplotlib runs with both made unimportable, as in a
fresh venv after ``pip install ./python``; a block that does says which extra it needs."""

import inspect
import os
import pathlib
import re
import subprocess
import sys

import pytest

import platoon_lab as pl
from conftest import need

ROOT = pathlib.Path(__file__).resolve().parents[2]
DOCS = [ROOT / "README.md", ROOT / "python" / "README.md"]

# Run before a block that needs neither extra: imports of pandas and matplotlib fail as if
# they were not installed.
WITHOUT_EXTRAS = """\
import builtins as _b
_real = _b.__import__
def _no_extras(name, *a, **k):
    if name.split(".")[0] in ("pandas", "matplotlib"):
        raise ImportError(f"No module named {name!r} (not installed in a fresh venv)")
    return _real(name, *a, **k)
_b.__import__ = _no_extras
"""


def blocks():
    out = []
    for doc in DOCS:
        text = doc.read_text(encoding="utf-8")
        for m in re.finditer(r"^```python\n(.*?)^```", text, re.S | re.M):
            line = text[: m.start()].count("\n") + 1
            out.append(pytest.param(m.group(1), id=f"{doc.relative_to(ROOT)}:{line}"))
    return out


def test_the_docs_have_python_examples():
    names = {b.id.split(":")[0] for b in blocks()}
    assert names == {"README.md", "python/README.md"}, names


@pytest.mark.parametrize("code", blocks())
def test_python_block_runs_as_written(code):
    needs = [x for x in ("pandas", "matplotlib") if x in code]
    for extra in needs:
        need(extra, " (the block uses it)")
        assert f"./python[" in code, f"the block needs {extra} and does not say how to install it"
    prelude = "" if needs else WITHOUT_EXTRAS
    env = {**os.environ, "MPLBACKEND": "Agg"}
    p = subprocess.run([sys.executable, "-c", prelude + code], cwd=ROOT, env=env,
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr


def public_functions():
    return [(n, getattr(pl, n)) for n in pl.__all__ if callable(getattr(pl, n))]


def sections(doc):
    """numpydoc section name -> its text."""
    doc = inspect.cleandoc(doc)
    parts = re.split(r"^(\w[\w ]*)\n-{3,}\n", doc, flags=re.M)
    return {parts[i]: parts[i + 1] for i in range(1, len(parts) - 1, 2)}


def test_every_public_function_is_listed():
    names = [n for n, _ in public_functions()]
    assert names == sorted(names) and len(names) == 18, names
    assert "transfer" in names and "compare" in names and "occupancy" in names


@pytest.mark.parametrize("name, f", public_functions())
def test_docstring_has_numpydoc_sections(name, f):
    doc = f.__doc__
    assert doc and doc.strip().split("\n")[0].endswith("."), f"{name}: a one-line summary"
    s = sections(doc)
    assert "Returns" in s and s["Returns"].strip(), f"{name}: no Returns section"
    params = [p for p in inspect.signature(f).parameters.values()]
    if params:
        assert "Parameters" in s, f"{name}: no Parameters section"
        documented = re.findall(r"^(\*{0,2}\w+)(?: :|$)", s["Parameters"], re.M)
        want = [("**" if p.kind == p.VAR_KEYWORD else "") + p.name for p in params]
        assert documented == want, f"{name}: documents {documented}, takes {want}"
    # Functions that take input say what bad input raises.
    if params:
        assert "Raises" in s and "ValueError" in s["Raises"], f"{name}: no Raises section"

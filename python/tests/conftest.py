"""Shared fixtures: the CLI binary the results are compared with, the real data folder, and
the optional packages the tests need."""

import importlib
import json
import math
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]

# Optional packages that `./lab test` installs into its venv (ensure_python_venv), module ->
# what to pip install. Under CI (CI set, as .ci/run and GitHub set it) a test that needs one
# fails when it is missing, so that no test is skipped unseen because an install broke;
# elsewhere it is skipped, saying what to install.
CI_INSTALLS = {"pandas": "pandas", "dask.distributed": "dask[distributed]"}


def need(module, why=""):
    """The optional ``module``, imported; if it is not installed, a skip naming what to
    install, or under CI for a package CI installs, a failure."""
    try:
        return importlib.import_module(module)
    except ImportError:
        pass
    what = CI_INSTALLS.get(module, module)
    message = f"{module} is not installed{why}: pip install {what!r}"
    if module in CI_INSTALLS and os.environ.get("CI", "").lower() not in ("", "0", "false"):
        pytest.fail(f"{message} (CI installs it for these tests: ./lab test's python step)",
                    pytrace=False)
    pytest.skip(message)


def _cli_path():
    env = os.environ.get("PLATOON_LAB_CLI")
    if env:
        return pathlib.Path(env)
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    return target / "release" / "platoon-lab"


@pytest.fixture(scope="session")
def cli():
    """Runs `platoon-lab ARGS --json` and returns the parsed document (or, with
    ``fail=True``, the error message it printed)."""
    path = _cli_path()
    if not path.exists():
        pytest.fail(
            f"{path} not found: build it with `cargo build --release` (or set PLATOON_LAB_CLI)"
        )

    def run(*args, fail=False):
        p = subprocess.run([str(path), *map(str, args), "--json"], capture_output=True, text=True)
        if fail:
            assert p.returncode == 2, p.stdout
            return p.stderr.strip().removeprefix("platoon-lab: error: ")
        assert p.returncode == 0, p.stderr
        return json.loads(p.stdout)

    return run


@pytest.fixture(scope="session")
def data_dir():
    """The real data files of the repository (tests/data, or $PLATOON_LAB_DATA)."""
    d = pathlib.Path(os.environ.get("PLATOON_LAB_DATA", ROOT / "tests" / "data"))
    if not d.is_dir():
        pytest.fail(f"real data folder {d} is missing (tests/data is part of the repository)")
    return d


def json_form(value):
    """A Python value as the CLI's JSON prints it: NaN and infinities become null."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: json_form(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_form(v) for v in value]
    return value

"""Fixtures of the package's tests: the repository, the CLI built beside the module, and
the jobs of data/ as dicts."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def cli() -> str:
    """The CLI: $SHAKETRAJ_CLI (ctest sets it), else build/bin/shaketraj."""
    path = os.environ.get("SHAKETRAJ_CLI") or str(ROOT / "build" / "bin" / "shaketraj")
    if not os.access(path, os.X_OK):
        pytest.skip(f"no CLI at {path} (set SHAKETRAJ_CLI)")
    return path


@pytest.fixture(autouse=True)
def at_root(monkeypatch: pytest.MonkeyPatch) -> None:
    """Jobs name data/ paths from the project root, as the CLI's examples do."""
    monkeypatch.chdir(ROOT)


def run_cli(cli: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([cli, *args], cwd=ROOT, capture_output=True, text=True, check=False)


def without_times(value: Any) -> Any:
    """A summary without its wall times (they differ between any two runs)."""
    if isinstance(value, dict):
        return {k: without_times(v) for k, v in value.items() if not (k.startswith("time_") or k.endswith("time_s"))}
    if isinstance(value, list):
        return [without_times(v) for v in value]
    return value


def read_json(path: Path) -> Any:
    return json.loads(path.read_text())


#: data/elcentro.yaml as a dict (paths from the project root).
ELCENTRO = {
    "table": "data/table_a.yaml",
    "record": {
        "path": "data/records/elcentro_1940_ns.csv",
        "format": "csv",
        "units": "g",
        "scale": 1.0,
        "window": [0, 10],
    },
    "prepare": {"Q": [0.156, 0.395], "R": 1.0},
    "weights": {"Q": [1.0e4, 1.0e2, 1.0e-12, 1.0e-12], "R": 1.0e6, "P1": "are"},
    "bounds": {"u_max": 1.5e-3, "stroke": 0.245},
    "solver": {"method": "pronto", "tolerance": 1.0e-8, "max_iterations": 100},
    "output": {"directory": "out/elcentro"},
}


@pytest.fixture
def elcentro() -> dict:
    return json.loads(json.dumps(ELCENTRO))


def has_gnuplot() -> bool:
    return shutil.which("gnuplot") is not None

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


#: A short qualification to AC156 at S_DS = 0.5 g on table A (data/qualify_ac156.yaml with
#: a 5 s strong part), its level search stopped at 2 x: a tenth of a second a level.
QUALIFY = {
    "table": "data/table_a.yaml",
    "rrs": {"standard": "ac156", "sds": 0.5},
    "duration": {"ramp_up": 1, "strong": 5, "ramp_down": 1},
    "qualify": {"level_search": {"max_level": 2}},
    "output": {"directory": "out/qualify_short"},
}

#: A short online trial (tests/test_cli_online.cpp's): El Centro 1.5-3.5 s planned on table
#: A, played on the true table of data/identify/, nine re-plans; 3 s at pace realtime.
ONLINE = {
    "table": "data/table_a.yaml",
    "record": {"path": "data/records/elcentro_1940_ns.csv", "units": "g", "window": [1.5, 3.5]},
    "prepare": {"Q": [0.156, 0.395], "R": 1.0},
    "ends": {"lead_in": 0.5, "settle": 0.5, "taper": 0.5},
    "plant": {"table": "data/identify/true_table.yaml", "noise": {"fraction": 0.01, "seed": 3}},
    "online": {"min_estimation_window": 0.5, "estimate": ["Mt", "Kl", "Cd", "kappa", "valve_tau"]},
    "output": {"directory": "out/online_short"},
}


@pytest.fixture
def elcentro() -> dict:
    return json.loads(json.dumps(ELCENTRO))


def has_gnuplot() -> bool:
    return shutil.which("gnuplot") is not None

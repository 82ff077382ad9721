"""The results of the shaketraj jobs: the CLI's summary, columns and files as Python objects."""

from __future__ import annotations

import csv
import io
import json
import os
from functools import cached_property
from typing import Any, NamedTuple, Optional, Union

import numpy as np

PathLike = Union[str, "os.PathLike[str]"]


class Result:
    """What a job computed, as the CLI reports it.

    ``status`` is the solver's status name (``"converged"``, ``"max_iterations"``, ...),
    ``converged`` whether it converged, ``objective`` its objective, ``summary`` the dict of
    the CLI's summary.json, ``report`` the text the CLI prints. The columns of the CLI's main
    CSV file (trajectory.csv for solve) are numpy arrays under their names: ``result.t``,
    ``result["a_table"]``, all of them in ``result.columns``. ``write(directory)`` writes the
    CLI's files. ``warnings`` are the CLI's warnings (also issued as UserWarning).
    """

    #: The CSV file whose columns the result holds.
    columns_file = "trajectory.csv"

    def __init__(self, run: Any) -> None:
        self._run = run

    @property
    def status(self) -> str:
        return str(self._run.status)

    @property
    def converged(self) -> bool:
        return bool(self._run.converged)

    @property
    def objective(self) -> Optional[float]:
        return float(self._run.objective)

    @property
    def warnings(self) -> list[str]:
        return list(getattr(self._run, "warnings", []))

    @cached_property
    def summary(self) -> dict[str, Any]:
        """The dict of the CLI's summary.json."""
        return json.loads(self._run.summary_json())

    @cached_property
    def report(self) -> str:
        """The text the CLI prints."""
        return str(self._run.report())

    @cached_property
    def columns(self) -> dict[str, np.ndarray]:
        """The columns of the CLI's CSV file (`columns_file`) by name, in the file's order,
        with its values (10 significant digits, as the file)."""
        return dict(self._run.columns())

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    def __getattr__(self, name: str) -> np.ndarray:
        if name.startswith("_"):
            raise AttributeError(name)
        columns = self.columns
        if name in columns:
            return columns[name]
        raise AttributeError(
            f"{type(self).__name__} has no attribute or column '{name}' (columns: {', '.join(columns)})"
        )

    def __dir__(self) -> list[str]:
        return sorted(set(super().__dir__()) | set(self.columns))

    def write(self, directory: Optional[PathLike] = None, *, plot: bool = True) -> list[str]:
        """Writes the CLI's files into `directory` (default: the job's output.directory),
        each atomically, through the CLI's writers; the figures when `plot` and gnuplot is
        on the PATH. Returns the paths written."""
        return list(self._run.write("" if directory is None else os.fspath(directory), plot))

    def __repr__(self) -> str:
        objective = self.objective
        shown = "None" if objective is None else f"{objective:.6g}"
        return f"<{type(self).__name__} status={self.status!r} objective={shown}>"


class SolveResult(Result):
    """`shaketraj.solve`: paper Example I. Columns: trajectory.csv (t, x_d, v_d, dP_d, sP_d,
    x, v, dP, sP, u, a_desired, a_table, and u_cmd with a spool lag), SI units, record time."""


class CheckResult(Result):
    """`shaketraj.check`: the verdict of a record on a table (docs/check.md). ``passed``,
    ``max_scale`` (None when no scale passed or no search ran), ``spectra`` (the columns of
    spectra.csv); ``columns`` are the trajectory of the solve at scale 1; ``report`` is
    report.txt. ``status``, ``converged`` and ``objective`` are that solve's."""

    @property
    def passed(self) -> bool:
        return bool(self._run.passed)

    @property
    def max_scale(self) -> Optional[float]:
        return self._run.max_scale

    @cached_property
    def spectra(self) -> dict[str, np.ndarray]:
        return dict(self._run.spectra())


class IdentifyResult(Result):
    """`shaketraj.identify`: the calibrated table (docs/identification.md). ``estimates``:
    {name: value [SI]}; ``table_yaml``: identified.yaml; ``columns``: fit.csv; ``objective``:
    the fit's cost."""

    columns_file = "fit.csv"

    @cached_property
    def estimates(self) -> dict[str, float]:
        return {name: p["value"] for name, p in self.summary["parameters"].items()}

    @cached_property
    def table_yaml(self) -> str:
        return str(self._run.table_yaml())


class IterateResult(Result):
    """`shaketraj.iterate`: the next drive from a trial (docs/iteration.md). ``columns``:
    its trajectory.csv (empty when the step failed); the drive files come with `write`."""


class PeriodicResult(Result):
    """`shaketraj.periodic`: paper Example II (docs/hybrid.md). ``columns``: periodic.csv;
    ``objective``: the running cost of the periodic period; ``sweep``: the columns of
    sweep.csv (empty without sweep:)."""

    columns_file = "periodic.csv"

    @cached_property
    def sweep(self) -> dict[str, np.ndarray]:
        return dict(self._run.sweep())


class QualifyResult(Result):
    """`shaketraj.qualify`: the qualification of the table to a required response spectrum
    (docs/qualify.md). ``columns``: trs.csv (``f_hz, rrs_m_s2, trs_desired_m_s2,
    trs_achieved_m_s2, ratio`` at the check frequencies, at the configured level);
    ``passed``: the verdict there; ``max_level``: the largest passing level (absolute; None
    when none passed or no search ran); ``limiting_factor``; ``trials``: every level's
    verdict in the order solved (``scale`` the level relative to the job's, ``pass``,
    ``limiting_factor``, ...); ``trajectory``: the columns of trajectory.csv; ``report``:
    report.txt. ``status``, ``converged`` and ``objective`` (eq. 14 [s]) are the kept solve's
    at the configured level. A failing verdict is a result; SolveError only when that solve
    failed numerically."""

    columns_file = "trs.csv"

    @property
    def passed(self) -> bool:
        return bool(self._run.passed)

    @property
    def max_level(self) -> Optional[float]:
        return self.summary["max_level"]

    @property
    def limiting_factor(self) -> str:
        return str(self.summary["limiting_factor"])

    @property
    def trials(self) -> list[dict[str, Any]]:
        return list(self.summary["trials"])

    @cached_property
    def trajectory(self) -> dict[str, np.ndarray]:
        return dict(self._run.trajectory())


def _csv_table(text: str) -> dict[str, np.ndarray]:
    """The columns of CSV text with a header row: float arrays, or arrays of str for a
    column that holds text."""
    rows = list(csv.reader(io.StringIO(text)))
    table: dict[str, np.ndarray] = {}
    for k, name in enumerate(rows[0] if rows else []):
        values = [r[k] for r in rows[1:]]
        try:
            table[name] = np.array([float(v) for v in values])
        except ValueError:
            table[name] = np.array(values, dtype=str)
    return table


class OnlineFault(NamedTuple):
    """Why an online trial stopped before its end: ``kind`` (``"none"``, ``"stroke"``,
    ``"pressure"``, ``"measurement"``, ``"fit_diverged"``, ``"plan_ended"``,
    ``"plant_stopped"``), ``message`` (empty for none) and ``time``, where it was raised [s,
    record time; None for none]: summary.json's ``fault``, ``message`` and ``fault_time``."""

    kind: str
    message: str
    time: Optional[float]


class OnlineResult(Result):
    """`shaketraj.online`: one trial that estimates the table and re-plans beside the loop,
    on an emulated table (docs/online.md). ``columns``: trial.csv (``t, u, u_ff, x_ref, x, v,
    a, dP, a_desired, a_true``, one row per tick); ``plans``: the columns of plans.csv (one
    row per re-plan: its times, ``outcome``, the fit's and the solve's status, iterations and
    times, ``replan_time_s``, the estimate after it); ``status``: ``"completed"`` or
    ``"aborted"`` (``converged`` is completed); ``objective``: the RMS error of the emulated
    table's acceleration over the record window [m/s^2] (summary ``rms_accel_error``);
    ``fault``: the fault record (an OnlineFault: kind, message, time); ``missed_deadlines``,
    ``replans`` (published in time and taken); ``estimate``: {parameter: value at the end [SI]};
    ``floor``: summary ``floor`` with ``floor=True`` (else None). An aborted trial raises
    SolveError with this result."""

    columns_file = "trial.csv"

    @property
    def completed(self) -> bool:
        return bool(self._run.converged)

    @property
    def fault(self) -> OnlineFault:
        s = self.summary
        return OnlineFault(str(s["fault"]), str(s["message"]), s.get("fault_time"))

    @property
    def missed_deadlines(self) -> int:
        return int(self.summary["missed_deadlines"])

    @cached_property
    def plans(self) -> dict[str, np.ndarray]:
        return _csv_table(str(self._run.plans_csv()))

    @property
    def replans(self) -> int:
        return int(self.summary["replans"])

    @cached_property
    def estimate(self) -> dict[str, float]:
        return {name: p["value"] for name, p in self.summary["estimate"].items()}

    @property
    def floor(self) -> Optional[dict[str, Any]]:
        return self.summary.get("floor")


class EmulateResult(Result):
    """`shaketraj.emulate`: a trial played on a model table (docs/identification.md).
    ``columns``: measured.csv (t, u, x, a and dP when recorded). No solver: ``status`` is
    ``"emulated"``, ``objective`` None, ``summary`` the trial's size and step."""

    columns_file = "measured.csv"

    @property
    def status(self) -> str:
        return "emulated" if not self._run.failure else "failed"

    @property
    def converged(self) -> bool:
        return not self._run.failure

    @property
    def objective(self) -> Optional[float]:
        return None

    @cached_property
    def summary(self) -> dict[str, Any]:
        t = self.columns.get("t", np.empty(0))
        return {"samples": int(t.size), "dt": float(t[1] - t[0]) if t.size > 1 else None}

    @cached_property
    def report(self) -> str:
        return f"emulate: {self.summary['samples']} samples"

    def write(self, directory: Optional[PathLike] = None, *, plot: bool = True) -> list[str]:
        return list(self._run.write("" if directory is None else os.fspath(directory)))


class PrepareResult(Result):
    """`shaketraj.prepare`: the consistent motion of eq. 13 (docs/config.md). ``columns``:
    the -o CSV (t, a, a_c, v_d, x_d); ``spectra``: the --spectra CSV; ``report``: the
    printed summary. No solver: ``status`` is ``"prepared"``, ``objective`` None,
    ``summary`` the peaks of the columns."""

    columns_file = "motion.csv"

    @property
    def status(self) -> str:
        return "prepared"

    @property
    def converged(self) -> bool:
        return True

    @property
    def objective(self) -> Optional[float]:
        return None

    @cached_property
    def summary(self) -> dict[str, Any]:
        return {f"max_abs_{k}": float(np.max(np.abs(v))) for k, v in self.columns.items() if k != "t"}

    @cached_property
    def spectra(self) -> dict[str, np.ndarray]:
        return dict(self._run.spectra())

    def write(self, directory: Optional[PathLike] = None, *, plot: bool = True) -> list[str]:
        """motion.csv and spectra.csv in `directory` (default: the working directory)."""
        return list(self._run.write("" if directory is None else os.fspath(directory)))


class TableDescription:
    """`shaketraj.describe`: a table's parameters and derived quantities. ``params``: the
    table keys [SI]; ``derived``: oil-column frequency [Hz] and damping, eigenvalues of eq.
    11 [1/s], no-load flow [m^3/s] and velocity [m/s], force capacity [N], bare-table
    acceleration [m/s^2], stroke [m], valve gain [Pa/(m s)], laminar slope [1/s];
    ``yaml``: the table as a table file; ``report``: the CLI's text."""

    def __init__(self, d: dict[str, Any]) -> None:
        self.name: str = d["name"]
        self.params: dict[str, float] = dict(d["params"])
        self.derived: dict[str, Any] = dict(d["derived"])
        self.yaml: str = d["yaml"]
        self.report: str = d["report"]

    def __repr__(self) -> str:
        return f"<TableDescription {self.name!r}: oil column {self.derived['oil_column_hz']:.4g} Hz>"

"""shaketraj: compatible trajectories for servo-hydraulic shaketables, from Python.

The CLI's jobs as functions (docs/python.md). A job is the path of a YAML file, or a dict
with exactly the YAML schema (docs/config.md and the command's page); a dict's record may
be arrays, ``{"t": t, "a": a, "units": "g"}`` or ``{"dt": 0.01, "a": a, "units": "g"}``,
and its table a dict of the table keys. Each job is read by the CLI's own loader, so the
keys, defaults and messages are the CLI's.

    import shaketraj
    r = shaketraj.solve("data/elcentro.yaml")
    r.objective, r.status, r.summary["rms_accel_error"]
    r.t, r.x, r.u, r.a_table           # trajectory.csv's columns, numpy arrays
    r.write("out/elcentro")            # the CLI's files

A bad job raises `InputError` (a ValueError naming the key, and the file and line of a
file); a numerical failure raises `SolveError` (a RuntimeError with the result in
``.result``). A run releases the GIL while it computes; Ctrl-C stops it at its next progress
line (KeyboardInterrupt). Progress lines go to ``progress`` (a callable taking a str) or,
without it, to the logger ``shaketraj`` at INFO.
"""

from __future__ import annotations

import logging
import warnings
from collections.abc import Sequence
from typing import Any, Callable, NamedTuple, Optional, Union

import numpy as np

from . import _core
from ._errors import InputError, SolveError
from ._jobs import JobLike, core_job, finite
from ._results import (
    CheckResult,
    EmulateResult,
    IdentifyResult,
    IterateResult,
    OnlineFault,
    OnlineResult,
    PeriodicResult,
    PrepareResult,
    QualifyResult,
    Result,
    SolveResult,
    TableDescription,
)

__version__: str = _core.__version__

__all__ = [
    "__version__",
    "InputError",
    "SolveError",
    "Result",
    "SolveResult",
    "CheckResult",
    "IdentifyResult",
    "IterateResult",
    "PeriodicResult",
    "QualifyResult",
    "OnlineResult",
    "OnlineFault",
    "EmulateResult",
    "PrepareResult",
    "TableDescription",
    "Spectrum",
    "solve",
    "check",
    "identify",
    "iterate",
    "emulate",
    "periodic",
    "qualify",
    "online",
    "prepare",
    "describe",
    "spectrum",
]

#: The logger of the progress lines (INFO) when no `progress` callable is given.
logger = logging.getLogger("shaketraj")

Progress = Optional[Callable[[str], Any]]


def _progress(progress: Progress) -> Progress:
    if progress is not None:
        return progress
    return logger.info if logger.isEnabledFor(logging.INFO) else None


def _finish(result: Result, run: Any) -> Any:
    """Issues the run's warnings; raises SolveError on a numerical failure."""
    for w in result.warnings:
        warnings.warn(w, UserWarning, stacklevel=3)
    if getattr(run, "failed", False):
        raise SolveError(str(run.failure), result)
    return result


def solve(job: JobLike, *, progress: Progress = None) -> SolveResult:
    """Paper Example I (`shaketraj solve`): the table trajectory compatible with a record.

    `job`: a solve job (docs/config.md): table, record, prepare, weights, bounds, ends,
    initial_state, solver, output, drive. Returns a SolveResult (the columns of
    trajectory.csv). Raises InputError for a bad job, SolveError when the solver did not
    converge or the record is infeasible on the table."""
    with core_job(job) as j:
        run = _core.solve(j, _progress(progress))
    return _finish(SolveResult(run), run)


def check(job: JobLike, *, scale_search: bool = True, progress: Progress = None) -> CheckResult:
    """Will this table reproduce this record? (`shaketraj check`, docs/check.md): the
    spectral verdict, the limiting factor, and, with `scale_search`, the largest passing
    scale. A failing verdict is a result (``passed`` False); SolveError only when the
    solve at scale 1 failed numerically."""
    with core_job(job) as j:
        run = _core.check(j, bool(scale_search), _progress(progress))
    return _finish(CheckResult(run), run)


def identify(job: JobLike, *, progress: Progress = None) -> IdentifyResult:
    """Calibrates the table from a measured trial (`shaketraj identify`,
    docs/identification.md). SolveError when the fit did not converge with every unknown
    free of its bounds (its ``result`` has the estimates as far as they went)."""
    with core_job(job, records=False) as j:
        run = _core.identify(j, _progress(progress))
    return _finish(IdentifyResult(run), run)


def iterate(job: JobLike, *, progress: Progress = None) -> IterateResult:
    """The next drive from a trial (`shaketraj iterate`, docs/iteration.md): the solve job's
    blocks with drive, measured and iteration. SolveError when no step was taken."""
    with core_job(job) as j:
        run = _core.iterate(j, _progress(progress))
    return _finish(IterateResult(run), run)


def emulate(job: JobLike, *, noise_seed: Optional[int] = None) -> EmulateResult:
    """A trial played on a model table and recorded as a lab records it (`shaketraj
    emulate`, docs/identification.md); `noise_seed` overrides noise.seed."""
    seed = None
    if noise_seed is not None:
        if isinstance(noise_seed, bool) or not isinstance(noise_seed, (int, np.integer)) or not 0 <= noise_seed < 2**64:
            raise InputError(
                f"'noise_seed': expected a whole number in [0, 2^64), got {noise_seed!r}", key="noise_seed"
            )
        seed = int(noise_seed)
    with core_job(job, records=False) as j:
        run = _core.emulate(j, seed)
    result = EmulateResult(run)
    if run.failure:
        raise SolveError(f"emulate: {run.failure}", result)
    return result


def periodic(job: JobLike, *, method: Optional[str] = None, progress: Progress = None) -> PeriodicResult:
    """Paper Example II (`shaketraj periodic`, docs/hybrid.md): the periodic compatible
    trajectory of a hybrid test, and the sweep: when the job has one. `method` overrides
    periodic.method (newton, picard or optimum). SolveError when no periodic trajectory was
    found."""
    if method is not None and not isinstance(method, str):
        raise InputError(f"'method': expected newton, picard or optimum, got {method!r}", key="method")
    with core_job(job, records=False) as j:
        run = _core.periodic(j, method or "", _progress(progress))
    return _finish(PeriodicResult(run), run)


def qualify(job: JobLike, *, level_search: bool = True, progress: Progress = None) -> QualifyResult:
    """Can this table meet this required response spectrum? (`shaketraj qualify`,
    docs/qualify.md): a motion synthesised to the RRS, its compatible trajectory, the verdict
    on the TRS of the table's achieved acceleration, the limiting factor and, with
    `level_search` (``False`` is ``--no-level-search``), the largest passing level. `from`
    may be arrays, as a record. A failing verdict is a result (``passed`` False); SolveError
    only when the solve at the configured level failed numerically."""
    with core_job(job, record_key="from") as j:
        run = _core.qualify(j, bool(level_search), _progress(progress))
    return _finish(QualifyResult(run), run)


def online(
    job: JobLike, *, pace: Optional[str] = None, floor: bool = False, progress: Progress = None
) -> OnlineResult:
    """One trial that estimates the table and re-plans beside the controller's loop, on an
    emulated table (`shaketraj online`, docs/online.md). `pace` overrides online.pace
    (``"realtime"``: paced by the wall clock; ``"fast"``: as fast as the threads go, each
    plan in force from its first tick, deterministic); `floor` (``--floor``) also plays the
    optimum planned on the plant's table and the nominal plan (summary ``floor``,
    ``nominal_plan``). Progress: a line for the first plan and per re-plan; Ctrl-C (or an
    exception of `progress`) ramps the command down, stops both threads and raises. SolveError
    when the trial was aborted (a fault: its ``result`` has what was measured)."""
    if pace is not None and not isinstance(pace, str):
        raise InputError(f"'pace': expected realtime or fast, got {pace!r}", key="pace")
    with core_job(job) as j:
        run = _core.online(j, pace or "", bool(floor), _progress(progress))
    return _finish(OnlineResult(run), run)


def prepare(job: JobLike) -> PrepareResult:
    """The consistent motion of a record (`shaketraj prepare -c job`, paper eq. 13): a
    prepare job (record, prepare, limits, spectrum, baseline, intensity) or a solve job,
    which must name its record."""
    with core_job(job) as j:
        run = _core.prepare(j)
    return _finish(PrepareResult(run), run)


def describe(table: JobLike) -> TableDescription:
    """The parameters and derived quantities of a table (`shaketraj describe`): a table
    file, or a dict of the table keys (docs/models.md#table-a)."""
    with core_job(table, records=False) as j:
        return TableDescription(_core.describe(j))


class Spectrum(NamedTuple):
    """A response spectrum: oscillator periods [s], pseudo-acceleration PSA = w^2 SD, pseudo-
    velocity PSV = w SD, spectral displacement SD, peak absolute acceleration SA; the
    accelerations in the units of the record's acceleration."""

    period: np.ndarray
    psa: np.ndarray
    psv: np.ndarray
    sd: np.ndarray
    sa: np.ndarray


def _vector(value: Any, key: str, least: int) -> np.ndarray:
    try:
        x = np.ascontiguousarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"'{key}': expected an array of numbers", key=key) from None
    if x.ndim != 1 or x.size < least:
        raise InputError(f"'{key}': expected a one-dimensional array of at least {least}, got shape {x.shape}", key=key)
    bad = np.flatnonzero(~np.isfinite(x))
    if bad.size:
        raise InputError(f"'{key}': element {bad[0]} is {x[bad[0]]}: expected finite numbers", key=key)
    return x


#: Largest deviation of a time step from the first one, relative to it (the record
#: reader's tolerance, RecordReadOptions::time_step_tolerance).
TIME_STEP_TOLERANCE = 1e-6


def spectrum(
    t: Union[float, Sequence[float], np.ndarray],
    a: Union[Sequence[float], np.ndarray],
    periods: Union[Sequence[float], np.ndarray],
    damping: float = 0.05,
) -> Spectrum:
    """The response spectrum of ground acceleration `a` (`shaketraj spectrum`): the exact
    response of each damped oscillator to `a` linear between samples (Nigam-Jennings), its
    peaks between samples included (signal/response_spectrum.hpp).

    `t`: the sample times [s] (uniform steps) or the step itself; `periods` [s], > 0;
    `damping`: the damping ratio in [0, 1). Returns a Spectrum of numpy arrays."""
    x = _vector(a, "a", 2)
    if np.ndim(t) == 0:
        dt = finite(t, "t")
    else:
        times = _vector(t, "t", 2)
        if times.size != x.size:
            raise InputError(f"'t': {times.size} times for {x.size} samples of a", key="t")
        steps = np.diff(times)
        if not np.all(steps > 0):
            i = int(np.flatnonzero(~(steps > 0))[0]) + 1
            raise InputError(f"'t': time does not increase at sample {i}", key="t")
        off = np.flatnonzero(np.abs(steps - steps[0]) > TIME_STEP_TOLERANCE * steps[0])
        if off.size:
            raise InputError(f"'t': non-uniform time step at sample {off[0] + 1}", key="t")
        dt = (times[-1] - times[0]) / (times.size - 1)
    if not dt > 0:
        raise InputError(f"'t': the step must be positive, got {dt}", key="t")
    p = _vector(periods, "periods", 1)
    if not np.all(p > 0):
        raise InputError("'periods': every period must be positive [s]", key="periods")
    zeta = finite(damping, "damping")
    if not 0 <= zeta < 1:
        raise InputError(f"'damping': must be in [0, 1), got {zeta}", key="damping")
    return Spectrum(*_core.response_spectrum(x, dt, p, zeta))

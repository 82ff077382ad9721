"""A job as the CLI's loaders read it: a YAML file, or a dict turned into YAML text.

A dict goes through the same parser as a file (JSON is YAML), so its keys, defaults and
errors are the CLI's. A record given as arrays is written to a temporary text file at full
precision and read by the CLI's record reader.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import tempfile
from collections.abc import Iterator, Mapping
from typing import Any, Union

import numpy as np

from . import _core
from ._errors import InputError

#: The name of a dict job in messages (and where the CLI would name the job file).
DICT_ORIGIN = "<job>"
#: The name of a record given as arrays in results (summary.json's record.path).
ARRAY_RECORD = "<record arrays>"
#: The keys of a record given as arrays.
ARRAY_RECORD_KEYS = ("a", "t", "dt", "units", "scale", "window")

JobLike = Union[str, "os.PathLike[str]", Mapping[str, Any]]


def _fail(key: str, problem: str) -> InputError:
    where = f"'{key}': " if key else ""
    return InputError(f"{DICT_ORIGIN}: {where}{problem}", DICT_ORIGIN, 0, key)


def _plain(value: Any, key: str) -> Any:
    """`value` as the JSON types (numpy arrays and scalars, paths, tuples converted)."""
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, np.ndarray):
        return _plain(value.tolist(), key)
    if isinstance(value, np.generic):
        return _plain(value.item(), key)
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    if isinstance(value, Mapping):
        out = {}
        for k, v in value.items():
            if not isinstance(k, str):
                raise _fail(key, f"the key {k!r} is not text: the keys of a job are the names of docs/config.md")
            out[k] = _plain(v, f"{key}.{k}" if key else k)
        return out
    if isinstance(value, (list, tuple)):
        return [_plain(v, f"{key}[{i}]") for i, v in enumerate(value)]
    raise _fail(
        key, f"a {type(value).__name__} is not a job value: expected a number, text, true/false, a list or a dict"
    )


def _samples(value: Any, key: str) -> np.ndarray:
    try:
        x = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as e:
        raise _fail(key, f"expected an array of numbers ({e})") from None
    if x.ndim != 1:
        raise _fail(key, f"expected a one-dimensional array, got shape {x.shape}")
    if x.size < 2:
        raise _fail(key, f"the record needs at least two samples, got {x.size}")
    bad = np.flatnonzero(~np.isfinite(x))
    if bad.size:
        raise _fail(key, f"sample {bad[0]} is {x[bad[0]]}: expected finite numbers")
    return x


def _array_record(record: Mapping[str, Any], directory: str, key: str) -> tuple[dict[str, Any], str]:
    """The record block `key` for arrays `record` and the text file that holds them."""
    for k in record:
        if k not in ARRAY_RECORD_KEYS:
            raise _fail(
                f"{key}.{k}", "unknown key; a record given as arrays has the keys: " + ", ".join(ARRAY_RECORD_KEYS)
            )
    a = _samples(record["a"], f"{key}.a")
    if "units" not in record:
        raise _fail(f"{key}.units", f"missing required key: the units of {key}.a (g, m/s^2 or cm/s^2)")
    block: dict[str, Any] = {k: _plain(v, f"{key}.{k}") for k, v in record.items() if k not in ("a", "t")}
    path = os.path.join(directory, "record.txt")
    if "t" in record:
        t = _samples(record["t"], f"{key}.t")
        if t.size != a.size:
            raise _fail(f"{key}.t", f"{t.size} times for {a.size} samples of {key}.a")
        lines = (f"{ti!r} {ai!r}\n" for ti, ai in zip(t.tolist(), a.tolist()))
    elif "dt" in record:
        lines = (f"{ai!r}\n" for ai in a.tolist())
    else:
        raise _fail(key, "give t (the sample times [s]) or dt (the step [s]) with a")
    with open(path, "w", encoding="ascii") as f:
        f.writelines(lines)
    block.update(path=path, format="column")
    return block, path


def _message_problem(e: InputError) -> str:
    """The problem of a library message "<file>:<line>: '<key>': <problem>"."""
    prefix = (e.file or "<input>") + (f":{e.line}" if e.line > 0 else "") + ": " + (f"'{e.key}': " if e.key else "")
    message = str(e)
    return message[len(prefix) :] if message.startswith(prefix) else message


def _unplaced(e: InputError) -> InputError:
    """`e` without the "<input>: " of a message that names no file (a keyword argument's)."""
    if e.file:
        return e
    return InputError(_message_problem(e) if not e.key else f"'{e.key}': {_message_problem(e)}", "", 0, e.key)


def _from_array_record(e: InputError, record_key: str) -> InputError:
    """An error of the record reader on the arrays' file, named by the keys of the record
    block `record_key`."""
    key = {"time": f"{record_key}.t", "": f"{record_key}.a"}.get(e.key, f"{record_key}.{e.key}")
    at = f" (sample {e.line - 1})" if e.line > 0 else ""
    return _fail(key, _message_problem(e) + at)


@contextlib.contextmanager
def core_job(job: JobLike, *, records: bool = True, record_key: str = "record") -> Iterator[_core.Job]:
    """The `_core.Job` of `job` (a path, or a dict with the YAML schema); with `records`, a
    record block `record_key` of arrays is accepted. InputErrors of a dict name its keys (no
    line: a dict has none); of a file, the file, the line and the key."""
    j = _core.Job()
    if isinstance(job, (str, os.PathLike)):
        j.path = os.fspath(job)
        try:
            yield j
        except InputError as e:
            raise _unplaced(e) from None
        return
    if not isinstance(job, Mapping):
        raise InputError(
            f"a job is a dict with the keys of docs/config.md or the path of a YAML file, not a {type(job).__name__}"
        )
    with tempfile.TemporaryDirectory(prefix="shaketraj-") as directory:
        record_file = ""
        body = dict(job)
        record = body.get(record_key)
        if records and isinstance(record, Mapping) and "a" in record:
            body[record_key], record_file = _array_record(record, directory, record_key)
            j.record_label = ARRAY_RECORD
        try:
            plain = _plain(body, "")
            j.text = json.dumps(plain, allow_nan=True)
        except RecursionError:
            raise _fail("", "the job is nested too deeply (or holds itself)") from None
        j.origin = DICT_ORIGIN
        try:
            yield j
        except InputError as e:
            if record_file and e.file == record_file:
                raise _from_array_record(e, record_key) from None
            if e.file == DICT_ORIGIN and e.line > 0:
                raise _fail(e.key, _message_problem(e)) from None
            raise _unplaced(e) from None


def finite(value: Any, key: str) -> float:
    """`value` as a finite float, or an InputError naming `key`."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"'{key}': expected a number, got {value!r}", key=key) from None
    if not math.isfinite(v):
        raise InputError(f"'{key}': expected a finite number, got {v}", key=key)
    return v

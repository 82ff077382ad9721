"""The exceptions of the shaketraj package (docs/python.md, "Errors")."""

from __future__ import annotations

from typing import Any


class InputError(ValueError):
    """A bad job: an unknown, missing or impossible key, a record that cannot be read.

    The message names the key (``'weights.Q'``) and, when the job came from a file, the file
    and the line, as the CLI's messages do (its exit code 2). ``file``, ``line`` (1-based; 0
    when not known) and ``key`` (the dotted key path; empty when not known) hold the parts.
    """

    def __init__(self, message: str, file: str = "", line: int = 0, key: str = "") -> None:
        super().__init__(message)
        self.file = file
        self.line = line
        self.key = key


class SolveError(RuntimeError):
    """A numerical failure: the solver stopped without converging, or the problem is
    infeasible (the CLI's exit code 3). ``result`` is the result as far as it went (its
    ``summary`` says why), or None when there is none."""

    def __init__(self, message: str, result: Any = None) -> None:
        super().__init__(message)
        self.result = result

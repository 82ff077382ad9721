"""Ctrl-C stops a run at its next progress line and raises KeyboardInterrupt; the next run
is unaffected."""

from __future__ import annotations

import _thread
import threading
import time

import pytest

import shaketraj
from conftest import ELCENTRO


def test_ctrl_c_stops_a_long_check() -> None:
    """The check of El Centro with its scale search takes about 20 s of solves; a SIGINT
    (as Ctrl-C sends; _thread.interrupt_main) 0.3 s in stops it within a solve's time."""
    timer = threading.Timer(0.3, _thread.interrupt_main)
    start = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            shaketraj.check(ELCENTRO)
    finally:
        timer.cancel()
    assert time.perf_counter() - start < 3.0
    assert shaketraj.solve(dict(ELCENTRO, record=dict(ELCENTRO["record"], window=[0, 2]))).converged


def test_a_keyboard_interrupt_in_the_progress_callable_stops_the_run() -> None:
    lines = []

    def progress(line: str) -> None:
        lines.append(line)
        if len(lines) == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        shaketraj.periodic("data/hybrid.yaml", progress=progress)
    assert len(lines) == 2

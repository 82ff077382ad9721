"""Ctrl-C stops a run at its next progress line and raises KeyboardInterrupt; the next run
is unaffected."""

from __future__ import annotations

import _thread
import os
import threading
import time

import pytest

import shaketraj
from conftest import ELCENTRO, ONLINE, QUALIFY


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


def threads() -> int:
    """The threads of this process (the trial's C++ threads among them)."""
    return len(os.listdir("/proc/self/task"))


def test_ctrl_c_stops_an_online_trial_and_its_threads() -> None:
    """The trial of ONLINE takes 3 s at pace realtime; a SIGINT 0.3 s in is seen at the next
    re-plan's line: the loop ramps the command down (0.5 s), both threads end, and
    KeyboardInterrupt is raised."""
    before = threads()
    timer = threading.Timer(0.3, _thread.interrupt_main)
    start = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            shaketraj.online(ONLINE, pace="realtime")
    finally:
        timer.cancel()
        timer.join()
    assert time.perf_counter() - start < 2.0
    assert threads() == before


def test_an_exception_of_the_progress_callable_stops_online_and_qualify() -> None:
    for run, kwargs in ((shaketraj.online, {"pace": "fast"}), (shaketraj.qualify, {})):
        lines = []

        def progress(line: str) -> None:
            lines.append(line)
            if len(lines) == 2:
                raise LookupError("enough")

        job = ONLINE if run is shaketraj.online else QUALIFY
        with pytest.raises(LookupError, match="enough"):
            run(job, progress=progress, **kwargs)
        assert len(lines) == 2, lines
    assert lines[0].startswith("qualify: level 1, correction 0: pass")

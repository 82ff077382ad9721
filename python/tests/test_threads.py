"""A run releases the GIL: Python threads run beside it, and runs in threads give the
results of runs in sequence. (The wall time of two solves in two threads against one is a
benchmark, bench/python_threads.py, not a test.)"""

from __future__ import annotations

import threading
import time

import numpy as np

import shaketraj
from conftest import ELCENTRO


def count_for(seconds: float) -> int:
    """Loop iterations of pure Python in `seconds` of wall time."""
    n = 0
    end = time.perf_counter() + seconds
    while time.perf_counter() < end:
        n += 1
    return n


def test_python_runs_beside_a_solve() -> None:
    """While a solve runs in a thread, the main thread's Python keeps at least a quarter of
    its pace alone (a solve that held the GIL would leave it almost none; on one free core
    the two share it: half)."""
    job = ELCENTRO  # 0.1 s of CPU a solve; solved again and again for the whole measurement
    alone = count_for(0.2) / 0.2
    done = threading.Event()
    solves = 0

    def work() -> None:
        nonlocal solves
        while not done.is_set():
            shaketraj.solve(job)
            solves += 1

    worker = threading.Thread(target=work)
    worker.start()
    time.sleep(0.05)  # into the solve
    beside = count_for(0.5) / 0.5
    done.set()
    worker.join()
    assert solves >= 1
    assert beside > 0.25 * alone, f"{beside:.3g} iterations/s beside a solve, {alone:.3g} alone"


def test_runs_in_threads_are_runs_in_sequence() -> None:
    jobs = [dict(ELCENTRO, record=dict(ELCENTRO["record"], window=w)) for w in ([0, 4], [2, 6], [4, 8])]
    sequence = [shaketraj.solve(j) for j in jobs]
    results: list = [None] * len(jobs)

    def work(i: int) -> None:
        results[i] = shaketraj.solve(jobs[i])

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(jobs))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(sequence, results):
        assert a.objective == b.objective
        np.testing.assert_array_equal(a.u, b.u)

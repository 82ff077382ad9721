"""Two solves in two Python threads against one solve: the GIL is released while a run
computes, so on two free cores the pair takes about as long as one (docs/python.md).

    PYTHONPATH=build/python build/venv/bin/python bench/python_threads.py [--repeat 5] [--window 20]

Prints the min / median / max wall time of one solve and of two in two threads, and the
ratio of the medians (1: the threads run in parallel; 2: one after the other).
"""

from __future__ import annotations

import argparse
import statistics
import threading
import time

import shaketraj

JOB = {
    "table": "data/table_a.yaml",
    "record": {"path": "data/records/elcentro_1940_ns.csv", "units": "g"},
    "solver": {"discretization": {"step": 5e-4}},
}


def wall(fn) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def pair(job: dict) -> None:
    threads = [threading.Thread(target=shaketraj.solve, args=(job,)) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--window", type=float, default=20.0, help="record window [s] from 0")
    args = ap.parse_args()
    job = dict(JOB, record=dict(JOB["record"], window=[0, args.window]))
    shaketraj.solve(job)  # warm up (page cache, first allocations)
    one = [wall(lambda: shaketraj.solve(job)) for _ in range(args.repeat)]
    two = [wall(lambda: pair(job)) for _ in range(args.repeat)]
    for name, times in (("one solve", one), ("two in two threads", two)):
        print(f"{name:20s} min {min(times):.3f} s  median {statistics.median(times):.3f} s  max {max(times):.3f} s")
    print(f"ratio of the medians {statistics.median(two) / statistics.median(one):.2f}")


if __name__ == "__main__":
    main()

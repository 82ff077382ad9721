"""Two solves in two Python threads against one solve: the GIL is released while a run
computes, so on two free cores the pair takes about as long as one (docs/python.md).

    PYTHONPATH=build/python build/venv/bin/python bench/python_threads.py [--repeat 5] [--window 20]
        [--cli build/bin/shaketraj]

With --cli, also two CLI processes on the same job at once: the control under the same
load (processes share no GIL), which two threads should match.

Prints the min / median / max wall time of one solve and of two in two threads, the ratio
of the medians (1: the threads run in parallel; 2: one after the other), and the pair's
parallelism: the CPU time of its two threads over its wall time (at most 1 if the GIL
serialised them, whatever the load; 2 on two free cores). Other jobs on the cores raise the
ratio and lower the parallelism: the load average is printed with them.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import tempfile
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


def pair(job: dict, cpu: list) -> None:
    def solve() -> None:
        start = time.thread_time()
        shaketraj.solve(job)
        cpu.append(time.thread_time() - start)

    threads = [threading.Thread(target=solve) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()


def processes(cli: str, path: str) -> None:
    runs = [
        subprocess.Popen(
            [cli, "solve", path, "-q", "--no-plot", "-o", f"{path}.out{i}"],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        for i in range(2)
    ]
    for r in runs:
        r.wait()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--window", type=float, default=20.0, help="record window [s] from 0")
    ap.add_argument("--cli", help="the CLI, for two processes as the control")
    args = ap.parse_args()
    job = dict(JOB, record=dict(JOB["record"], window=[0, args.window]))
    shaketraj.solve(job)  # warm up (page cache, first allocations)
    one = [wall(lambda: shaketraj.solve(job)) for _ in range(args.repeat)]
    cpu: list = []
    two = [wall(lambda: pair(job, cpu)) for _ in range(args.repeat)]
    rows = [("one solve", one), ("two in two threads", two)]
    if args.cli:
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "job.yaml")
            with open(path, "w") as f:
                json.dump(
                    dict(
                        job,
                        table=os.path.abspath(job["table"]),
                        record=dict(job["record"], path=os.path.abspath(job["record"]["path"])),
                    ),
                    f,
                )
            rows.append(("two CLI processes", [wall(lambda: processes(args.cli, path)) for _ in range(args.repeat)]))
    for name, times in rows:
        print(f"{name:20s} min {min(times):.3f} s  median {statistics.median(times):.3f} s  max {max(times):.3f} s")
    print(
        f"ratio of the medians {statistics.median(two) / statistics.median(one):.2f}, "
        f"parallelism of the pairs {sum(cpu) / sum(two):.2f}, load average {os.getloadavg()[0]:.2f}"
    )
    if args.cli:
        print(f"two threads / two processes (medians) {statistics.median(two) / statistics.median(rows[2][1]):.2f}")


if __name__ == "__main__":
    main()

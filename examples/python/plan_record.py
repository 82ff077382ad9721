"""Plan a record on table A from Python and plot it (docs/python.md).

A record made with numpy (band-limited noise under an envelope, in g), given to
shaketraj.solve as arrays in a dict job; the compatible table trajectory (paper Example I)
and the record's and the table's response spectra, plotted with matplotlib.

    PYTHONPATH=build/python build/venv/bin/python examples/python/plan_record.py [-o out/python_plan]

Run it from the project root (the job names data/table_a.yaml). Writes the figure plan.png
and the CLI's files of the solve (trajectory.csv, summary.json, the drive files) into the
output directory.
"""

from __future__ import annotations

import argparse

import matplotlib

matplotlib.use("Agg")  # files only: no display needed
import matplotlib.pyplot as plt
import numpy as np

import shaketraj


def synthetic_record(dt: float = 0.005, seconds: float = 12.0, seed: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """Times [s] and ground acceleration [g]: noise of 0.3-12 Hz, peak 0.3 g."""
    rng = np.random.default_rng(seed)
    n = int(round(seconds / dt))
    t = dt * np.arange(n)
    spectrum = np.fft.rfft(rng.standard_normal(n))
    f = np.fft.rfftfreq(n, dt)
    spectrum[(f < 0.3) | (f > 12.0)] = 0.0
    a = np.fft.irfft(spectrum, n) * (t / 2.5) ** 2 * np.exp(2.0 * (1.0 - t / 2.5))
    return t, 0.3 * a / np.max(np.abs(a))


def main() -> None:
    ap = argparse.ArgumentParser(description="Plan a numpy record on table A and plot it")
    ap.add_argument("-o", "--output-dir", default="out/python_plan", help="where the figure and the files go")
    args = ap.parse_args()

    t, a_g = synthetic_record()
    job = {
        "table": "data/table_a.yaml",
        "record": {"t": t, "a": a_g, "units": "g"},
        "drive": {"rate": 1024},
        "output": {"directory": args.output_dir},
    }
    try:
        plan = shaketraj.solve(job)
    except shaketraj.SolveError as e:  # infeasible, or no convergence: plot what there is
        print(e)
        plan = e.result
    s = plan.summary
    print(
        f"{plan.status}: objective {plan.objective:.4g} s, rms acceleration error {s['rms_accel_error']:.3g} m/s^2, "
        f"max |u| {1e3 * s['max_abs_u']:.3f} mm, max |x| {1e3 * s['max_abs_x']:.1f} mm"
    )
    for path in plan.write(plot=False):
        print("wrote", path)

    periods = np.geomspace(0.05, 4.0, 60)
    step = plan.t[1] - plan.t[0]
    desired = shaketraj.spectrum(step, plan.a_desired, periods)
    achieved = shaketraj.spectrum(step, plan.a_table, periods)

    fig, ax = plt.subplots(4, 1, figsize=(9, 10), constrained_layout=True)
    ax[0].plot(plan.t, plan.a_desired, label="desired (eq. 13)")
    ax[0].plot(plan.t, plan.a_table, label="table", lw=0.8)
    ax[0].set_ylabel("acceleration [m/s²]")
    ax[0].legend(loc="upper right")
    ax[1].plot(plan.t, 1e3 * plan.x_d, label="desired")
    ax[1].plot(plan.t, 1e3 * plan.x, label="table", lw=0.8)
    ax[1].set_ylabel("position [mm]")
    ax[1].legend(loc="upper right")
    ax[2].plot(plan.t, 1e3 * plan.u)
    ax[2].axhline(1.5, color="k", lw=0.5)
    ax[2].axhline(-1.5, color="k", lw=0.5)
    ax[2].set_ylabel("spool u [mm]")
    ax[2].set_xlabel("t [s]")
    ax[3].loglog(periods, desired.psa, label="desired")
    ax[3].loglog(periods, achieved.psa, label="table", ls="--")
    ax[3].set_xlabel("period [s]")
    ax[3].set_ylabel("PSA 5 % [m/s²]")
    ax[3].legend()
    fig.suptitle(f"shaketraj {shaketraj.__version__}: a numpy record on table A ({plan.status})")
    png = f"{args.output_dir}/plan.png"
    fig.savefig(png, dpi=90)
    print("wrote", png)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Peer benchmark: Example I (paper eq. 14) solved by CasADi + IPOPT, against our three solvers.

One run: calls build/bench/bench_backends (PRONTO, our Ipopt transcription, our NLopt
shooting) on a window of data/synthetic_default.csv and exports the reference curve, the
weights and some model evaluations; checks this file's port of the table model (paper
eqs. 10 and 12, docs/models.md) against the C++ model on those points; transcribes the same problem on the same
grid (Hermite-Simpson, Simpson cost, same bounds, same scaling) with CasADi and solves it
with CasADi's IPOPT (exact Hessian by CasADi's AD); prints the times and the ratios.

Usage (after bench/casadi/setup.sh and a Release build of bench_backends):
  bench/casadi/.venv/bin/python bench/casadi/peer_benchmark.py [--T 10] [--h 0.002] [--no-nlopt]
      [--record data/records/elcentro_1940_ns.csv] [--steps 0.001,0.0005]
"""
import argparse
import csv
import math
import os
import re
import subprocess
import sys
import tempfile
import time

import casadi as ca
import numpy as np

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))

# Table A (docs/models.md#table-a; data/table_a.yaml). Checked against the C++ model below.
P = dict(Mt=1500.0, Ap=0.01, x0=0.25, kappa=1.0e9, Kl=1.5e-11, Ps=21.0e6, Pr=0.0, Cd=0.61, rho=870.0, nu=4.0e-5,
         Rtr=12.0, w=0.05, A_leak=1.0e-7, delta=1.0e-5, alpha=1.0e-4, u_max=1.5e-3)


def area(xv, np_=ca):
    """Orifice area (paper Fig. 2): leakage, port opening, C2 Hermite blend (smoothstep integral)."""
    d, w, leak = P["delta"], P["w"], P["A_leak"]
    s = (xv + d) / (2 * d)
    blend = leak + w * 2 * d * (s ** 3 - 0.5 * s ** 4)
    return np_.if_else(xv <= -d, leak, np_.if_else(xv >= d, leak + w * xv, blend))


def flow(p, xv):
    """Orifice flow Q(P, xv) (paper eq. 10, with the erratum's factor P in the laminar term)."""
    A = area(xv)
    k1 = 2 * P["Cd"] ** 2 / P["rho"] * A ** 2
    k2 = P["nu"] * P["Rtr"] / (4 * P["w"]) * (P["w"] ** 2 + A)
    t = ca.tanh(P["alpha"] * p)
    return (ca.sqrt(k1 * p * t + k2 ** 2) - k2) * t + 0.5 * (k1 / k2) * p * (1 - t ** 2)


def table_rhs(x, u):
    """The table in (x, v, dP, sP) (paper eqs. 9 and 12)."""
    x1, x2, x3, x4 = x[0], x[1], x[2], x[3]
    Ps, Pr = P["Ps"], P["Pr"]
    tot = x4 + Ps + Pr
    P1, P2 = 0.5 * (tot + x3), 0.5 * (tot - x3)
    QA = flow(Ps - P1, u) - flow(P1 - Pr, -u)
    QB = flow(Ps - P2, -u) - flow(P2 - Pr, u)
    QI, QII = QA - QB, QA + QB
    x0, Ap, Kl = P["x0"], P["Ap"], P["Kl"]
    c = P["kappa"] / (Ap * (x0 * x0 - x1 * x1))
    N3 = x0 * QI - x1 * QII - 2 * Kl * x0 * x3 - 2 * Ap * x0 * x2
    N4 = x0 * QII - x1 * QI + 2 * Kl * x1 * x3 + 2 * Ap * x1 * x2
    return ca.vertcat(x2, Ap / P["Mt"] * x3, c * N3, c * N4)


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def run_ours(T, h, nlopt, export_dir, record=None, steps=None):
    exe = os.path.join(ROOT, "build", "bench", "bench_backends")
    cmd = [exe, "--T", str(T), "--grids", str(h), "--export", export_dir] + (["--record", record] if record else [])
    if steps:
        cmd += ["--steps", steps]
    if not nlopt:
        cmd.append("--no-nlopt")
    print("running:", " ".join(cmd), flush=True)
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    print(out, flush=True)
    rows = {}
    for line in out.splitlines():
        m = re.match(r"^(pronto-discrete h = [0-9.]+ ms|pronto|ipopt|nlopt)\b.*?\s(converged|\w+)\s+([-0-9.e+]+)\s+([-0-9.e+]+)\s+"
                     r"([-0-9.e+]+)\s+(\d+)\s+([0-9.]+)", line)
        if m:
            rows[m.group(1)] = dict(status=m.group(2), objective=float(m.group(3)), iterations=int(m.group(6)),
                                    time=float(m.group(7)))
    return rows


def check_model(path):
    worst = 0.0
    xs, us = ca.MX.sym("x", 4), ca.MX.sym("u")
    F = ca.Function("f", [xs, us], [table_rhs(xs, us)])
    for r in read_csv(path):
        x = [float(r[k]) for k in ("x", "v", "dP", "sP")]
        f_cpp = np.array([float(r[k]) for k in ("f_x", "f_v", "f_dP", "f_sP")])
        f_py = np.array(F(x, float(r["u"]))).ravel()
        err = np.abs(f_py - f_cpp) / np.maximum(np.abs(f_cpp), 1e-300)
        worst = max(worst, float(np.max(np.where(np.abs(f_cpp) > 1e-12 * np.max(np.abs(f_cpp)), err, 0.0))))
    return worst


def solve_casadi(export_dir):
    prob = {r["key"]: float(r["value"]) for r in read_csv(os.path.join(export_dir, "problem.csv"))}
    ref = np.array([[float(r[k]) for k in ("x_d", "v_d", "dP_d", "sP_d")]
                    for r in read_csv(os.path.join(export_dir, "reference.csv"))]).T
    T, N = prob["T"], int(prob["intervals"])
    h, npts = T / N, 2 * N + 1
    assert ref.shape[1] == npts
    # Scaling as the C++ model's stateScale()/inputScale().
    vmax = float(ca.Function("q", [], [flow(0.5 * (P["Ps"] - P["Pr"]), P["u_max"])])()["o0"]) / P["Ap"]
    sx = np.array([P["x0"], vmax, P["Ps"] - P["Pr"], P["Ps"] - P["Pr"]])
    su = P["u_max"]
    Qs = np.array([prob["Q%d" % i] for i in range(4)]) * sx ** 2
    Rs = prob["R"] * su ** 2
    P1 = np.array([[prob["P1_%d%d" % (i, j)] for j in range(4)] for i in range(4)])
    P1s = np.diag(sx) @ P1 @ np.diag(sx)

    t_build = time.perf_counter()
    xs, us = ca.MX.sym("xs", 4), ca.MX.sym("us")
    fs = table_rhs(xs * sx, us * su) / sx
    F = ca.Function("fs", [xs, us], [fs]).map(npts)
    z = ca.MX.sym("z", 5 * npts)
    Z = ca.reshape(z, 5, npts)
    X, U = Z[0:4, :], Z[4, :]
    Fall = F(X, U)
    ia, im, ib = list(range(0, npts - 1, 2)), list(range(1, npts, 2)), list(range(2, npts, 2))
    Xa, Xm, Xb = X[:, ia], X[:, im], X[:, ib]
    Fa, Fm, Fb = Fall[:, ia], Fall[:, im], Fall[:, ib]
    c1 = Xm - 0.5 * (Xa + Xb) - h / 8 * (Fa - Fb)
    c2 = Xb - Xa - h / 6 * (Fa + 4 * Fm + Fb)
    span = 1.0  # pressures scaled by Ps - Pr: |dP + sP| <= 1 and |sP - dP| <= 1
    g = ca.vertcat(ca.vec(c1), ca.vec(c2), ca.vec(X[2, :] + X[3, :]), ca.vec(X[3, :] - X[2, :]))
    lbg = np.concatenate([np.zeros(8 * N), -span * np.ones(2 * npts)])
    ubg = np.concatenate([np.zeros(8 * N), span * np.ones(2 * npts)])
    wts = np.full(npts, 2 * h / 6)
    wts[1::2] = 4 * h / 6
    wts[0] = wts[-1] = h / 6
    Xd = ref / sx[:, None]
    E = X - Xd
    J = 0.5 * ca.sum2(ca.mtimes(ca.DM(Qs).T, E ** 2) * wts[None, :]) + 0.5 * Rs * ca.sum2(U ** 2 * wts[None, :])
    eT = E[:, -1]
    J = J + 0.5 * ca.mtimes([eT.T, ca.DM(P1s), eT])
    lbx = np.tile([-prob["stroke"] / P["x0"], -np.inf, -np.inf, -np.inf, -prob["u_max"] / su], npts)
    ubx = np.tile([prob["stroke"] / P["x0"], np.inf, np.inf, np.inf, prob["u_max"] / su], npts)
    lbx[0:4] = ubx[0:4] = 0.0  # x(0) = 0, the equilibrium at rest
    z0 = np.vstack([Xd, np.zeros((1, npts))]).T.ravel()
    z0 = np.minimum(np.maximum(z0, lbx), ubx)
    solver = ca.nlpsol("hs", "ipopt", {"x": z, "f": J, "g": g},
                       {"ipopt.tol": 1e-9, "ipopt.constr_viol_tol": 1e-9, "ipopt.mu_strategy": "adaptive",
                        "ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes"})
    t_build = time.perf_counter() - t_build
    t_solve = time.perf_counter()
    sol = solver(x0=z0, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
    t_solve = time.perf_counter() - t_solve
    st = solver.stats()
    return dict(objective=float(sol["f"]), status=st["return_status"], iterations=st["iter_count"], time=t_solve,
                build=t_build)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--T", type=float, default=10.0, help="window [0, T] of the record [s]")
    ap.add_argument("--h", type=float, default=0.002, help="collocation interval of both transcriptions [s]")
    ap.add_argument("--no-nlopt", action="store_true", help="skip our NLopt back end")
    ap.add_argument("--record", default=None, help="a CSV record in g (default: data/synthetic_default.csv)")
    ap.add_argument("--steps", default=None, help="steps of the discrete-time PRONTO [s], comma-separated (default 0.001)")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        ours = run_ours(a.T, a.h, not a.no_nlopt, d, a.record, a.steps)
        err = check_model(os.path.join(d, "model_points.csv"))
        print("model port: worst relative difference of f against the C++ model on 20 points: %.2e" % err)
        if err > 1e-9:
            sys.exit("the Python port of the table model disagrees with the C++ model")
        cas = solve_casadi(d)
    pronto = ours["pronto"]
    print("\nwindow [0, %g] s, Hermite-Simpson h = %g ms for both transcriptions" % (a.T, 1e3 * a.h))
    print("%-26s %-26s %16s %11s %6s %10s %12s" % ("method", "status", "objective", "rel.diff", "iters", "time [s]",
                                                  "CasADi/this"))
    rows = [("pronto (CVODES)", pronto)]
    rows += [(k.replace("pronto-discrete", "pronto discrete"), v) for k, v in ours.items() if k.startswith("pronto-discrete")]
    rows.append(("ipopt (ours)", ours.get("ipopt")))
    if "nlopt" in ours:
        rows.append(("nlopt (ours)", ours["nlopt"]))
    rows.append(("casadi + ipopt", cas))
    for name, r in rows:
        if r is None:
            continue
        rel = (r["objective"] - pronto["objective"]) / pronto["objective"]
        print("%-26s %-26s %16.10g %11.3e %6d %10.2f %12.2f" % (name, r["status"], r["objective"], rel, r["iterations"],
                                                               r["time"], cas["time"] / r["time"]))
    print("casadi: NLP construction %.2f s (not in its time); times are wall clock on this machine" % cas["build"])


if __name__ == "__main__":
    main()

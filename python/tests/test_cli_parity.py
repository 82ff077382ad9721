"""The module's numbers are the CLI's: the same job through both gives the same objective,
summary and columns (the same loaders, library calls and writers)."""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import shaketraj
from conftest import ELCENTRO, ONLINE, QUALIFY, read_json, run_cli, without_times


def csv_columns(path: Path) -> dict[str, np.ndarray]:
    with open(path, newline="") as f:
        rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
    return {name: np.array([float(r[k]) for r in rows[1:]]) for k, name in enumerate(rows[0])}


def assert_same_columns(module: dict[str, np.ndarray], path: Path) -> None:
    file = csv_columns(path)
    assert list(module) == list(file)
    for name in file:
        np.testing.assert_array_equal(module[name], file[name], err_msg=name)


@pytest.fixture(scope="module")
def elcentro_cli(cli: str, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("cli_elcentro")
    p = run_cli(cli, "solve", "data/elcentro.yaml", "-o", str(out), "-q", "--no-plot")
    assert p.returncode == 0, p.stderr
    return out


def test_solve_from_a_dict_is_the_cli_on_its_file(elcentro_cli: Path, tmp_path: Path) -> None:
    r = shaketraj.solve(ELCENTRO)
    cli_summary = read_json(elcentro_cli / "summary.json")
    assert r.converged and r.status == "converged"
    assert r.objective == cli_summary["objective"]
    assert without_times(r.summary) == without_times(cli_summary)
    assert_same_columns(r.columns, elcentro_cli / "trajectory.csv")
    assert isinstance(r.x, np.ndarray) and r.x is r.columns["x"]
    for name in ("t", "x", "v", "dP", "sP", "u", "a_table", "a_desired", "x_d", "v_d"):
        assert r[name].shape == r.t.shape
    written = r.write(tmp_path, plot=False)
    assert sorted(Path(p).name for p in written) == ["summary.json", "trajectory.csv"]
    assert (tmp_path / "trajectory.csv").read_bytes() == (elcentro_cli / "trajectory.csv").read_bytes()
    assert without_times(read_json(tmp_path / "summary.json")) == without_times(cli_summary)


def test_a_job_file_and_its_dict_solve_alike(elcentro_cli: Path) -> None:
    r = shaketraj.solve("data/elcentro.yaml")
    assert r.objective == read_json(elcentro_cli / "summary.json")["objective"]


def test_a_record_given_as_arrays_is_the_record_file(elcentro_cli: Path) -> None:
    rec = csv_columns(Path("data/records/elcentro_1940_ns.csv"))
    job = dict(ELCENTRO, record={"t": rec["time_s"], "a": rec["accel_g"], "units": "g", "window": [0, 10]})
    r = shaketraj.solve(job)
    assert r.objective == read_json(elcentro_cli / "summary.json")["objective"]
    assert r.summary["record"]["path"] == "<record arrays>"
    assert_same_columns(r.columns, elcentro_cli / "trajectory.csv")
    # the step alone: the same samples from t = 0
    r_dt = shaketraj.solve(dict(job, record={"dt": 0.02, "a": rec["accel_g"], "units": "g", "window": [0, 10]}))
    assert r_dt.objective == r.objective


def test_check_is_the_cli(cli: str, tmp_path: Path) -> None:
    job = dict(ELCENTRO, record=dict(ELCENTRO["record"], window=[0, 4]))
    r = shaketraj.check(job, scale_search=False)
    r.write(tmp_path / "module", plot=False)
    # the CLI on the same job, written as the package writes a dict (JSON is YAML)
    (tmp_path / "job.yaml").write_text(__import__("json").dumps(job))
    p = run_cli(cli, "check", str(tmp_path / "job.yaml"), "-o", str(tmp_path / "cli"), "--no-scale-search", "--no-plot")
    assert p.returncode == 0, p.stderr
    cli_summary = read_json(tmp_path / "cli" / "summary.json")
    assert r.passed == (cli_summary["verdict"] == "pass")
    assert without_times(r.summary) == without_times(cli_summary)
    assert_same_columns(r.spectra, tmp_path / "cli" / "spectra.csv")

    def untimed(report: str) -> list[str]:
        return [line for line in report.splitlines() if not line.startswith("time ")]

    assert untimed((tmp_path / "module" / "report.txt").read_text()) == untimed(
        (tmp_path / "cli" / "report.txt").read_text()
    )
    assert untimed(r.report) == untimed((tmp_path / "cli" / "report.txt").read_text())


def test_periodic_is_the_cli(cli: str, tmp_path: Path) -> None:
    r = shaketraj.periodic("data/hybrid.yaml")
    p = run_cli(cli, "periodic", "data/hybrid.yaml", "-o", str(tmp_path), "-q", "--no-plot")
    assert p.returncode == 0, p.stderr
    cli_summary = read_json(tmp_path / "summary.json")
    assert r.converged and r.objective == cli_summary["running_cost"]
    assert without_times(r.summary) == without_times(cli_summary)
    assert_same_columns(r.columns, tmp_path / "periodic.csv")


def test_emulate_then_identify_is_the_cli(cli: str, tmp_path: Path) -> None:
    emulate_job = {
        "table": "data/identify/true_table.yaml",
        "drive": {
            "random": {
                "duration": 4,
                "rate_hz": 1000,
                "f_min": 0.5,
                "f_max": 40,
                "rms": 2.25e-4,
                "fade": 0.5,
                "seed": 11,
            }
        },
        "servo": {"kp": 0.0133},
        "noise": {"fraction": 0.01, "seed": 12},
        "output": {"directory": str(tmp_path / "trial")},
    }
    trial = shaketraj.emulate(emulate_job)
    trial.write()
    (tmp_path / "emulate.yaml").write_text(__import__("json").dumps(emulate_job))
    p = run_cli(cli, "emulate", str(tmp_path / "emulate.yaml"), "-o", str(tmp_path / "cli_trial"))
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "trial" / "measured.csv").read_bytes() == (tmp_path / "cli_trial" / "measured.csv").read_bytes()
    assert_same_columns(trial.columns, tmp_path / "cli_trial" / "measured.csv")

    identify_job = {
        "table": "data/table_a.yaml",
        "measured": {"path": str(tmp_path / "trial" / "measured.csv")},
        "estimate": ["Mt", "Kl", "Cd", "kappa"],
        "output": {"directory": str(tmp_path / "id")},
    }
    # the true table's 5 ms spool lag is not estimated: the residuals show it, as the CLI warns
    with pytest.warns(UserWarning, match="is not white"):
        r = shaketraj.identify(identify_job)
    assert all("is not white" in w for w in r.warnings) and len(r.warnings) == 3
    (tmp_path / "identify.yaml").write_text(__import__("json").dumps(identify_job))
    p = run_cli(cli, "identify", str(tmp_path / "identify.yaml"), "-o", str(tmp_path / "cli_id"), "-q", "--no-plot")
    cli_summary = read_json(tmp_path / "cli_id" / "summary.json")
    assert r.converged == (p.returncode == 0)
    assert r.objective == cli_summary["cost"]
    assert without_times(r.summary) == without_times(cli_summary)
    assert r.estimates == {name: p["value"] for name, p in cli_summary["parameters"].items()}
    assert list(r.estimates) == ["Mt", "Kl", "Cd", "kappa"]
    assert_same_columns(r.columns, tmp_path / "cli_id" / "fit.csv")


def test_iterate_is_the_cli(cli: str, tmp_path: Path) -> None:
    rec = {"path": "data/records/elcentro_1940_ns.csv", "units": "g", "window": [0, 3]}
    plan = shaketraj.solve(
        {
            "table": "data/table_a.yaml",
            "record": rec,
            "drive": {"rate": 1000},
            "output": {"directory": str(tmp_path / "plan")},
        }
    )
    plan.write(plot=False)
    shaketraj.emulate(
        {
            "table": "data/identify/true_table.yaml",
            "drive": {"file": str(tmp_path / "plan" / "drive.json")},
            "noise": {"fraction": 0.01, "seed": 100},
            "output": {"directory": str(tmp_path / "trial")},
        }
    ).write()
    job = {
        "table": "data/table_a.yaml",
        "record": rec,
        "drive": str(tmp_path / "plan" / "drive.json"),
        "measured": {"path": str(tmp_path / "trial" / "measured.csv")},
        "iteration": {"method": "model"},
        "output": {"directory": str(tmp_path / "step")},
    }
    r = shaketraj.iterate(job)
    (tmp_path / "step.yaml").write_text(__import__("json").dumps(job))
    p = run_cli(cli, "iterate", str(tmp_path / "step.yaml"), "-o", str(tmp_path / "cli_step"), "-q")
    assert p.returncode == 0, p.stderr
    cli_summary = read_json(tmp_path / "cli_step" / "summary.json")
    assert r.converged and r.objective == cli_summary["solver"]["objective"]
    assert without_times(r.summary) == without_times(cli_summary)
    assert_same_columns(r.columns, tmp_path / "cli_step" / "trajectory.csv")
    written = {Path(f).name for f in r.write(tmp_path / "module_step")}
    assert written == {"trajectory.csv", "drive.csv", "drive.f64", "drive.json", "summary.json"}
    assert (tmp_path / "module_step" / "drive.f64").read_bytes() == (tmp_path / "cli_step" / "drive.f64").read_bytes()


def test_prepare_is_the_cli(cli: str, tmp_path: Path) -> None:
    r = shaketraj.prepare("data/elcentro.yaml")
    p = run_cli(
        cli,
        "prepare",
        "-c",
        "data/elcentro.yaml",
        "-o",
        str(tmp_path / "motion.csv"),
        "--spectra",
        str(tmp_path / "spectra.csv"),
    )
    assert p.returncode == 0, p.stderr
    assert r.report == p.stdout.split("wrote")[0]
    assert_same_columns(r.columns, tmp_path / "motion.csv")
    assert_same_columns(r.spectra, tmp_path / "spectra.csv")


def test_describe_is_the_cli(cli: str) -> None:
    d = shaketraj.describe("data/table_a.yaml")
    p = run_cli(cli, "describe", "data/table_a.yaml")
    assert d.report == p.stdout
    assert d.params["Mt"] == 1500 and d.params["u_max"] == 1.5e-3
    assert d.derived["oil_column_hz"] == pytest.approx(36.7553, rel=1e-5)
    # a dict of the table keys is the same table
    inline = shaketraj.describe({k: v for k, v in d.params.items()})
    assert inline.params == d.params and inline.derived == d.derived


def test_spectrum_is_the_cli(cli: str, tmp_path: Path) -> None:
    rec = csv_columns(Path("data/records/elcentro_1940_ns.csv"))
    p = run_cli(cli, "spectrum", "data/records/elcentro_1940_ns.csv", "-o", str(tmp_path / "s.csv"), "--no-plot")
    assert p.returncode == 0, p.stderr
    file = csv_columns(tmp_path / "s.csv")
    s = shaketraj.spectrum(rec["time_s"], rec["accel_g"] * 9.80665, file["period_s"])
    # at the file's periods, which it prints to 8 digits: PSA within 1e-6
    np.testing.assert_allclose(s.psa, file["psa_m_s2"], rtol=1e-6)
    np.testing.assert_allclose(s.sd, file["sd_m"], rtol=1e-6)


def test_qualify_is_the_cli(cli: str, tmp_path: Path) -> None:
    r = shaketraj.qualify(QUALIFY)
    (tmp_path / "job.yaml").write_text(json.dumps(QUALIFY))
    p = run_cli(cli, "qualify", str(tmp_path / "job.yaml"), "-o", str(tmp_path / "cli"), "--no-plot")
    assert p.returncode == 0, p.stderr
    cli_summary = read_json(tmp_path / "cli" / "summary.json")
    assert r.passed and cli_summary["verdict"] == "pass"
    assert r.max_level == cli_summary["max_level"] == 2.0  # the search's cap: both levels pass
    assert [t["pass"] for t in r.trials] == [t["pass"] for t in cli_summary["trials"]] == [True, True]
    assert r.objective == cli_summary["at_configured_level"]["objective"]
    assert without_times(r.summary) == without_times(cli_summary)
    assert_same_columns(r.columns, tmp_path / "cli" / "trs.csv")
    assert list(r.columns) == ["f_hz", "rrs_m_s2", "trs_desired_m_s2", "trs_achieved_m_s2", "ratio"]
    assert_same_columns(r.trajectory, tmp_path / "cli" / "trajectory.csv")
    written = {Path(f).name for f in r.write(tmp_path / "module", plot=False)}
    drive = {"drive.csv", "drive.f64", "drive.json"}
    assert written == {"trs.csv", "trajectory.csv", "report.txt", "summary.json"} | drive
    assert (tmp_path / "module" / "drive.f64").read_bytes() == (tmp_path / "cli" / "drive.f64").read_bytes()
    untimed = [line for line in r.report.splitlines() if not line.startswith("time ")]
    cli_report = (tmp_path / "cli" / "report.txt").read_text()
    assert untimed == [line for line in cli_report.splitlines() if not line.startswith("time ")]


#: The wall-clock figures of an online summary.json (the rest is deterministic at pace fast).
ONLINE_TIMES = {"tick_mean_us", "tick_worst_us", "wake_late_worst_us", "loop_seconds", "replan_mean_s"}
ONLINE_TIMES |= {"replan_worst_s", "fit_mean_s", "solve_mean_s", "time_s"}


def untimed_online(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: untimed_online(v) for k, v in value.items() if k not in ONLINE_TIMES | {"job"}}
    return value


def test_online_is_the_cli(cli: str, tmp_path: Path) -> None:
    """At pace fast a trial is deterministic: the same trial, plans and floor as the CLI's."""
    r = shaketraj.online(ONLINE, pace="fast", floor=True)
    (tmp_path / "job.yaml").write_text(json.dumps(ONLINE))
    args = ("--pace", "fast", "--floor", "--no-plot", "-q")
    p = run_cli(cli, "online", str(tmp_path / "job.yaml"), "-o", str(tmp_path / "cli"), *args)
    assert p.returncode == 0, p.stderr
    cli_summary = read_json(tmp_path / "cli" / "summary.json")
    assert r.completed and r.status == cli_summary["status"] == "completed"
    assert r.fault == ("none", "", None)
    assert r.objective == cli_summary["rms_accel_error"]
    assert r.missed_deadlines == cli_summary["missed_deadlines"] == 0
    assert r.replans == cli_summary["replans"] == 9
    assert r.floor is not None and r.floor["rms_accel_error"] == cli_summary["floor"]["rms_accel_error"]
    assert untimed_online(r.summary) == untimed_online(cli_summary)
    assert_same_columns(r.columns, tmp_path / "cli" / "trial.csv")
    assert list(r.columns) == ["t", "u", "u_ff", "x_ref", "x", "v", "a", "dP", "a_desired", "a_true"]
    written = {Path(f).name for f in r.write(tmp_path / "module", plot=False)}
    assert written == {"trial.csv", "plans.csv", "summary.json"}
    assert (tmp_path / "module" / "trial.csv").read_bytes() == (tmp_path / "cli" / "trial.csv").read_bytes()
    with open(tmp_path / "cli" / "plans.csv", newline="") as f:
        rows = list(csv.reader(f))
    assert list(r.plans) == rows[0]
    for k, name in enumerate(rows[0]):
        column = [row[k] for row in rows[1:]]
        if name.endswith("time_s"):
            continue  # wall times
        if r.plans[name].dtype.kind == "U":
            assert list(r.plans[name]) == column, name
        else:
            np.testing.assert_array_equal(r.plans[name], np.array(column, dtype=float), err_msg=name)
    assert set(r.plans["outcome"]) == {"published"}
    assert r.plans["replan_time_s"].dtype == np.float64 and np.all(r.plans["replan_time_s"] > 0)


def test_qualify_from_a_record_given_as_arrays_is_from_its_file() -> None:
    rec = csv_columns(Path("data/records/elcentro_1940_ns.csv"))
    file = {"path": "data/records/elcentro_1940_ns.csv", "format": "csv", "units": "g"}
    from_file = shaketraj.qualify(dict(QUALIFY, **{"from": file}), level_search=False)
    arrays = {"t": rec["time_s"], "a": rec["accel_g"], "units": "g"}
    from_arrays = shaketraj.qualify(dict(QUALIFY, **{"from": arrays}), level_search=False)
    assert from_arrays.summary["from"] == "<record arrays>"
    assert from_arrays.objective == from_file.objective
    for name, column in from_file.columns.items():
        np.testing.assert_array_equal(from_arrays.columns[name], column, err_msg=name)
    # the record's phases, not the seed's
    assert from_file.objective != shaketraj.qualify(QUALIFY, level_search=False).objective

"""Bad jobs raise InputError (a ValueError) naming the key, and the file and line of a file;
numerical failures raise SolveError (a RuntimeError) with the result; no input crashes."""

from __future__ import annotations

import copy
import json
import random
import warnings
from pathlib import Path

import numpy as np
import pytest

import shaketraj
from conftest import ELCENTRO, ONLINE, QUALIFY


def test_the_exceptions_are_a_value_error_and_a_runtime_error() -> None:
    assert issubclass(shaketraj.InputError, ValueError)
    assert issubclass(shaketraj.SolveError, RuntimeError)


def test_an_unknown_key_of_a_dict_is_named() -> None:
    job = copy.deepcopy(ELCENTRO)
    job["solver"]["tolerence"] = 1e-8
    with pytest.raises(shaketraj.InputError) as e:
        shaketraj.solve(job)
    assert e.value.key == "solver.tolerence"
    assert "'solver.tolerence': unknown key; expected one of:" in str(e.value)
    assert "tolerance" in str(e.value)
    assert e.value.line == 0  # a dict has no lines


def test_an_unknown_key_of_a_file_names_the_file_and_the_line(tmp_path: Path) -> None:
    text = Path("data/elcentro.yaml").read_text().replace("solver: {method: pronto", "solver: {metod: pronto")
    (tmp_path / "job.yaml").write_text(
        text.replace("table_a.yaml", str(Path("data/table_a.yaml").resolve())).replace(
            "records/", str(Path("data/records").resolve()) + "/"
        )
    )
    with pytest.raises(shaketraj.InputError) as e:
        shaketraj.solve(tmp_path / "job.yaml")
    line = next(i for i, l in enumerate(text.splitlines(), 1) if "metod" in l)
    assert (e.value.file, e.value.line, e.value.key) == (str(tmp_path / "job.yaml"), line, "solver.metod")
    assert str(e.value).startswith(f"{tmp_path / 'job.yaml'}:{line}: 'solver.metod': unknown key")


def test_a_bad_value_in_a_nested_table_dict_is_named() -> None:
    table = dict(shaketraj.describe("data/table_a.yaml").params, Mt=-1.0)
    with pytest.raises(shaketraj.InputError) as e:
        shaketraj.solve(dict(ELCENTRO, table=table))
    assert e.value.key == "table.Mt"


def test_nan_and_infinity_are_not_numbers() -> None:
    for value in (float("nan"), float("inf"), np.float64("nan")):
        job = copy.deepcopy(ELCENTRO)
        job["weights"]["R"] = value
        with pytest.raises(shaketraj.InputError, match="expected a finite number") as e:
            shaketraj.solve(job)
        assert e.value.key == "weights.R"


@pytest.mark.parametrize(
    "record, key, words",
    [
        ({"t": [0, 0.01, 0.02], "a": [0, np.nan, 0], "units": "g"}, "record.a", "sample 1 is nan"),
        ({"t": [0, 0.01, 0.02], "a": [0, 1, 0, 0], "units": "g"}, "record.t", "3 times for 4 samples"),
        ({"t": [0, 0.01, 0.03, 0.04], "a": [0, 1, 0, 0], "units": "g"}, "record.t", "non-uniform time step"),
        ({"t": [0, 0.01, 0.01, 0.02], "a": [0, 1, 0, 0], "units": "g"}, "record.t", "does not increase"),
        ({"dt": 0.01, "a": [[0, 1], [1, 0]], "units": "g"}, "record.a", "one-dimensional"),
        ({"dt": 0.01, "a": ["x", "y"], "units": "g"}, "record.a", "array of numbers"),
        ({"dt": 0.01, "a": [0.1], "units": "g"}, "record.a", "at least two samples"),
        ({"dt": 0.01, "a": [0.0, 0.1]}, "record.units", "missing required key"),
        ({"dt": 0.01, "a": [0.0, 0.1], "units": "furlongs"}, "record.units", "unknown units"),
        ({"dt": -0.01, "a": [0.0, 0.1], "units": "g"}, "record.dt", "positive"),
        ({"a": [0.0, 0.1], "units": "g"}, "record", "give t"),
        ({"dt": 0.01, "a": [0.0, 0.1], "units": "g", "path": "x.csv"}, "record.path", "unknown key"),
        ({"dt": 0.01, "a": [0.0, 0.1, 0.0], "units": "g", "window": [1, 2]}, "record.window", "not inside"),
    ],
)
def test_bad_record_arrays_name_their_key(record: dict, key: str, words: str) -> None:
    with pytest.raises(shaketraj.InputError) as e:
        shaketraj.solve(dict(ELCENTRO, record=record))
    assert e.value.key == key, str(e.value)
    assert words in str(e.value)
    assert "shaketraj-" not in str(e.value)  # not the temporary file's name


def test_what_is_not_a_job_is_an_input_error() -> None:
    for job in (5, None, [ELCENTRO], b"table: x"):
        with pytest.raises(shaketraj.InputError, match="a job is a dict"):
            shaketraj.solve(job)  # type: ignore[arg-type]
    with pytest.raises(shaketraj.InputError, match="is not text") as e:
        shaketraj.solve({**ELCENTRO, "weights": {1: 2}})
    assert e.value.key == "weights"
    with pytest.raises(shaketraj.InputError, match="a object is not a job value"):
        shaketraj.solve({**ELCENTRO, "solver": object()})
    cyclic: dict = {}
    cyclic["a"] = cyclic
    with pytest.raises(shaketraj.InputError, match="nested too deeply"):
        shaketraj.solve(dict(ELCENTRO, prepare=cyclic))
    with pytest.raises(shaketraj.InputError, match="cannot open the file"):
        shaketraj.solve("data/no_such_job.yaml")


def test_keyword_arguments_are_checked() -> None:
    with pytest.raises(shaketraj.InputError, match="^'method': unknown method 'fastest'"):
        shaketraj.periodic("data/hybrid.yaml", method="fastest")
    with pytest.raises(shaketraj.InputError, match="noise_seed"):
        shaketraj.emulate("data/identify/emulate.yaml", noise_seed=-1)
    with pytest.raises(shaketraj.InputError, match="'damping'"):
        shaketraj.spectrum(0.01, [0, 1, 0], [1.0], damping=1.5)
    with pytest.raises(shaketraj.InputError, match="'periods'"):
        shaketraj.spectrum(0.01, [0, 1, 0], [0.0])
    with pytest.raises(shaketraj.InputError, match="'a': element 1"):
        shaketraj.spectrum(0.01, [0, np.inf, 0], [1.0])
    with pytest.raises(shaketraj.InputError, match="'t': non-uniform"):
        shaketraj.spectrum([0, 0.01, 0.03], [0, 1, 0], [1.0])


def test_a_numerical_failure_is_a_solve_error_with_the_result() -> None:
    job = copy.deepcopy(ELCENTRO)
    job["record"]["window"] = [0, 2]
    job["solver"]["max_iterations"] = 1
    with pytest.raises(shaketraj.SolveError, match="stopped without converging") as e:
        shaketraj.solve(job)
    r = e.value.result
    assert isinstance(r, shaketraj.SolveResult)
    assert not r.converged and r.status == "max_iterations"
    assert r.summary["status"] == "max_iterations" and r.t.size > 0


def test_qualify_and_online_name_their_bad_keys() -> None:
    bad = [
        (shaketraj.qualify, {**QUALIFY, "rrs": {**QUALIFY["rrs"], "tolerance": [1.1, 1.3]}}, "rrs.tolerance"),
        (shaketraj.qualify, {**QUALIFY, "from": {"dt": 0.002, "a": [0.0, np.nan], "units": "g"}}, "from.a"),
        (shaketraj.qualify, {**QUALIFY, "record": ELCENTRO["record"]}, "record"),
        (shaketraj.online, {**ONLINE, "online": {**ONLINE["online"], "rate_hz": 0}}, "online.rate_hz"),
        (shaketraj.online, {**ONLINE, "online": {**ONLINE["online"], "estimate": ["mass"]}}, "online.estimate[0]"),
        (shaketraj.online, {**ONLINE, "drive": {"rate": 1000}}, "drive"),
    ]
    for run, job, key in bad:
        with pytest.raises(shaketraj.InputError) as e:
            run(job)
        assert e.value.key == key, str(e.value)
        assert f"'{key}'" in str(e.value)
    with pytest.raises(shaketraj.InputError, match="^'pace': unknown pace 'slow'") as e:
        shaketraj.online(ONLINE, pace="slow")
    assert e.value.key == "pace"


def test_qualify_and_online_failures_are_solve_errors_with_the_result() -> None:
    job = copy.deepcopy(QUALIFY)
    job["solver"] = {"max_iterations": 1}
    with pytest.raises(shaketraj.SolveError, match="stopped without converging") as e:
        shaketraj.qualify(job, level_search=False)
    q = e.value.result
    assert isinstance(q, shaketraj.QualifyResult)
    assert not q.passed and q.limiting_factor == "solver" and q.summary["verdict"] == "fail"
    # a table whose chambers close at 1 cm: the record's motion takes it past its pressures
    job = copy.deepcopy(ONLINE)
    job["plant"]["table"] = dict(shaketraj.describe("data/identify/true_table.yaml").params, x0=0.01)
    with pytest.raises(shaketraj.SolveError, match="^online: aborted: the measured") as e:
        shaketraj.online(job, pace="fast")
    r = e.value.result
    assert isinstance(r, shaketraj.OnlineResult)
    assert not r.completed and r.status == "aborted" and r.fault.kind in ("stroke", "pressure", "plant_stopped")
    assert r.fault.time is not None and r.t[0] < r.fault.time <= r.t[-1]
    assert r.fault.message and r.fault.message in str(e.value)


def mutations(job: dict, rng: random.Random, count: int):
    """`count` copies of `job`, each with one value replaced by something of another kind."""
    junk = [
        None,
        -1,
        0,
        1e300,
        float("nan"),
        "",
        "x" * 300,
        "\udcff",
        [],
        [1, 2],
        {},
        {"k": 1},
        True,
        2**70,
        np.array([[1.0]]),
        -0.0,
    ]
    paths = []

    def walk(node, path):
        if isinstance(node, dict):
            for k, v in node.items():
                paths.append(path + [k])
                walk(v, path + [k])

    walk(job, [])
    for _ in range(count):
        m = copy.deepcopy(job)
        path = rng.choice(paths)
        node = m
        for k in path[:-1]:
            node = node[k]
        if rng.random() < 0.2:
            del node[path[-1]]
        else:
            node[path[-1]] = rng.choice(junk)
        yield m


def test_no_mutated_job_crashes() -> None:
    rng = random.Random(24)
    short = copy.deepcopy(ELCENTRO)
    short["record"]["window"] = [0, 1]
    short["solver"]["max_iterations"] = 3
    outcomes = {"result": 0, "input": 0, "solve": 0}
    for job in mutations(short, rng, 40):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # a scale of 1e300 is implausible: a warning, then the solve
                shaketraj.solve(job)
            outcomes["result"] += 1
        except shaketraj.InputError as e:
            assert str(e)
            outcomes["input"] += 1
        except shaketraj.SolveError as e:
            assert e.result is not None
            outcomes["solve"] += 1
    assert outcomes["input"] > 20, outcomes
    table = shaketraj.describe("data/table_a.yaml").params
    for t in mutations(table, rng, 40):
        try:
            shaketraj.describe(t)
        except shaketraj.InputError:
            pass


def test_an_error_in_a_progress_callable_is_raised() -> None:
    def progress(line: str) -> None:
        raise LookupError("from the callable")

    with pytest.raises(LookupError, match="from the callable"):
        shaketraj.solve(ELCENTRO, progress=progress)
    assert shaketraj.solve(ELCENTRO).converged  # and nothing is left behind


def test_progress_goes_to_the_logger(caplog: pytest.LogCaptureFixture) -> None:
    with caplog.at_level("INFO", logger="shaketraj"):
        shaketraj.solve(dict(ELCENTRO, record=dict(ELCENTRO["record"], window=[0, 2])))
    assert any(r.name == "shaketraj" and "pronto" in r.getMessage() for r in caplog.records)


def test_version_is_the_project_version() -> None:
    text = Path("CMakeLists.txt").read_text()
    assert f"project(shaketraj VERSION {shaketraj.__version__} " in text


def test_json_of_a_dict_job_is_the_yaml_the_cli_reads(tmp_path: Path, cli: str) -> None:
    """The package's reading of a dict is the CLI's reading of its JSON text."""
    job = copy.deepcopy(ELCENTRO)
    job["bounds"]["stroke"] = 0.3  # beyond the table's x0 = 0.25
    (tmp_path / "job.yaml").write_text(json.dumps(job))
    from conftest import run_cli

    p = run_cli(cli, "solve", str(tmp_path / "job.yaml"), "-o", str(tmp_path))
    with pytest.raises(shaketraj.InputError) as e:
        shaketraj.solve(job)
    assert p.returncode == 2
    problem = str(e.value).split("'bounds.stroke': ", 1)[1]
    assert problem in p.stderr

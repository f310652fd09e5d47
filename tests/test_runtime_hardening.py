"""Bad input, output paths, locked output folders and the evaluation log under damage: every case
ends in its exit status with one line on stderr, before anything is simulated where it can be."""

import fcntl
import json
import logging
import os
import pathlib
import subprocess
import sys
import time

import numpy as np
import pytest

from pbmva_exudyn.absorbers.evaluation_log import EvaluationLog, read_log, record_key
from pbmva_exudyn.absorbers.optimization import optimize
from pbmva_exudyn.analysis.sweeps import failure_text
from pbmva_exudyn.cli import main
from pbmva_exudyn.drivetrain.solve import scenarios
from pbmva_exudyn.drivetrain.build.builder import SolverError
from pbmva_exudyn.drivetrain.files.model_file import load_model
from pbmva_exudyn.files import LOCK_NAME, FolderInUse, JsonLines, folder_lock, write_atomic
from pbmva_exudyn.study.reproduce import paper
from pbmva_exudyn.study.design_study import run_design_study

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _cli(argv, capsys):
    """``main(argv)`` in this process, argparse's exit included: ``(status, stdout, stderr lines)``."""
    try:
        status = main(argv)
    except SystemExit as exit_:
        status = exit_.code
    captured = capsys.readouterr()
    return status, captured.out, captured.err.splitlines()


@pytest.fixture
def warnings_logged(caplog, monkeypatch):
    """caplog of the package's loggers, whatever handler and stream an earlier ``main`` left on them."""
    package = logging.getLogger("pbmva_exudyn")
    monkeypatch.setattr(package, "handlers", [])
    monkeypatch.setattr(package, "propagate", True)
    caplog.set_level(logging.WARNING, logger="pbmva_exudyn")
    return caplog


@pytest.fixture
def no_simulation(monkeypatch):
    """Make any simulation fail the test: the checks must come first."""
    def refuse(*args, **kwargs):
        raise AssertionError("simulated before the check")
    monkeypatch.setattr(scenarios, "nominal", refuse)
    monkeypatch.setattr(scenarios, "runup", refuse)


# --- exit statuses and messages


@pytest.mark.parametrize("option", ["--torque", "--speed", "--end-time", "--step"])
@pytest.mark.parametrize("value", ["nan", "inf", "-inf"])
def test_non_finite_numbers_are_input_errors_naming_option_and_value(option, value, capsys, no_simulation):
    # "--torque=-inf": argparse reads a lone "-inf" as an option
    status, _, err = _cli(["simulate", "wind_turbine", f"{option}={value}"], capsys)
    assert status == 2 and len(err) == 1
    assert err[0].startswith(f"pbmva: error: argument {option}: ") and value in err[0]


@pytest.mark.parametrize("argv", [
    ["simulate", "wind_turbine", "--speed", "1e300"],
    ["simulate", "wind_turbine", "--end-time", "1e300"],
    ["simulate", "wind_turbine", "--scenario", "runup", "--end-time", "1e300"],
    ["runup", "wind_turbine", "--ramp-time", "1e300"],
    ["runup", "wind_turbine", "--to", "1e300"],
    ["sweep", "wind_turbine", "--speeds", "1e300", "--workers", "1"],
    ["tmd", "wind_turbine", "--speed", "1e300"],
    ["tmd", "wind_turbine", "--speed", "1e-300"],
    ["simulate", "wind_turbine", "--revolutions", "1" + "0" * 400],
])
def test_huge_values_hit_a_cap_or_a_check_at_once(argv, capsys):
    started = time.monotonic()
    status, _, err = _cli(argv, capsys)
    assert status == 2 and len(err) == 1 and err[0].startswith("pbmva: error: "), err
    assert time.monotonic() - started < 10.0


def test_a_sweep_whose_every_point_fails_exits_1_with_one_line(capsys):
    status, out, err = _cli(["-q", "sweep", "wind_turbine", "--speeds", "1", "--torques", "1e300", "--workers", "1"],
                            capsys)
    assert status == 1 and "failed: solver failed" in out
    assert len(err) == 1 and err[0].startswith("pbmva: solver failure: the only point of the sweep failed; at 1000 rpm")


def test_solver_failures_never_report_a_negative_time():
    assert failure_text(SolverError(2e-5, "x")) == "solver failed at t = 2e-05 s: x"
    assert failure_text(SolverError(-1e-5, "x")) == "solver failed at its start: x"
    assert failure_text(SolverError(float("nan"), "x")) == "solver failed at an unknown time: x"


def test_a_shaft_held_in_place_runs_to_its_table(tmp_path, capsys):
    # a magnetic spring far stronger than the drive traps the fast shaft: no order analysis, which
    # the table met with a crash after the JSON was written (found with a shaft spring between
    # meshed shafts, which the model file now refuses)
    model = tmp_path / "held.toml"
    model.write_text((ROOT / "models" / "wind_turbine.toml").read_text() + '\n[[magnetic_spring]]\nname = "trap"\n'
                     'shaft = "fast"\namplitude_Nm = 1e5\npole_pairs = 25\nphase_rad = 0.0\n')
    status, out, err = _cli(["-q", "simulate", str(model), "--json", str(tmp_path / "s.json")], capsys)
    # the table says there are none, one warning line says why
    assert status == 0 and "order amplitudes" in out and "none (see the warning)" in out
    assert len(err) == 1 and err[0].startswith("pbmva: mesh 'stage': no order analysis on shaft 'fast'"), err
    summary = json.loads((tmp_path / "s.json").read_text())
    assert summary["order_amplitudes_N"] is None and "non-decreasing" in summary["order_analysis_error"]


# --- output paths, before anything runs


@pytest.fixture
def places(tmp_path):
    (tmp_path / "folder").mkdir()
    (tmp_path / "file").write_text("")
    return tmp_path


@pytest.mark.parametrize("option, name, problem", [
    ("--json", "missing/s.json", "the folder '{p}/missing' does not exist"),
    ("--json", "folder", "must end in .json"),
    ("--json", "file/s.json", "'{p}/file' is not a folder"),
    ("--json", "s.txt", "must end in .json"),
    ("--npz", "s", "must end in .npz"),
    ("--npz", "missing/s.npz", "does not exist"),
    ("--plot", "s.pdf", "must end in .png or .svg"),
    ("--plot", "missing/s.png", "does not exist"),
    ("--json", "", "the path is empty"),
])
def test_bad_output_paths_are_refused_before_the_run(option, name, problem, places, capsys, no_simulation):
    path = str(places / name) if name else ""
    status, _, err = _cli(["simulate", "wind_turbine", option, path], capsys)
    assert status == 2 and len(err) == 1 and err[0].startswith(f"pbmva: error: {option}")
    assert problem.format(p=places) in err[0]
    assert sorted(p.name for p in places.iterdir()) == ["file", "folder"]


def test_a_folder_in_place_of_a_file_and_an_unwritable_folder_are_refused(places, capsys, no_simulation):
    (places / "s.json").mkdir()
    status, _, err = _cli(["simulate", "wind_turbine", "--json", str(places / "s.json")], capsys)
    assert status == 2 and err == [f"pbmva: error: --json '{places}/s.json': '{places}/s.json' is a folder"]
    # /proc takes no new files, even from root, whom permission bits do not stop
    status, _, err = _cli(["runup", "wind_turbine", "--waterfall", "/proc/w.png"], capsys)
    assert status == 2 and len(err) == 1 and "cannot write into '/proc'" in err[0]
    status, _, err = _cli(["optimize", "wind_turbine", "--out", str(places / "file")], capsys)
    assert status == 2 and err == [f"pbmva: error: --out '{places}/file': not a folder"]


def test_an_npz_writer_leaves_no_temporary(tmp_path):
    # numpy adds .npz to a path without it: the temporary it was given stays empty beside the real one
    write_atomic(tmp_path / "out", lambda tmp: np.savez(tmp, a=np.ones(3)))
    assert [p.name for p in tmp_path.iterdir()] == ["out"]


@pytest.mark.parametrize("value", ["0", "-1", "1000", "two"])
def test_bad_worker_counts_are_refused_before_any_file(value, tmp_path, capsys):
    status, _, err = _cli(["reproduce", "--out", str(tmp_path / "out"), "--workers", value], capsys)
    assert status == 2 and len(err) == 1 and "workers" in err[0] and err[0].startswith("pbmva: error: ")
    assert not (tmp_path / "out").exists()
    with pytest.raises(ValueError, match="workers"):
        paper.reproduce(tmp_path / "out", workers=0)
    assert not (tmp_path / "out").exists()


# --- the lock of an output folder


def test_folder_lock_names_the_holder_and_goes_at_exit(tmp_path):
    out = tmp_path / "a" / "out"
    with folder_lock(out):
        assert (out / LOCK_NAME).read_text() == f"{os.getpid()}\n"
        with pytest.raises(FolderInUse, match=f"^{out} is in use by process {os.getpid()}: "), folder_lock(out):
            pass
    # the folders made for the run are gone again: it left them empty
    assert not (tmp_path / "a").exists()
    with folder_lock(out):
        (out / "result.json").write_text("{}")
    assert sorted(p.name for p in out.iterdir()) == ["result.json"]


def test_lock_of_a_running_process_is_refused_and_of_a_dead_one_taken_over(tmp_path, warnings_logged):
    other = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        (tmp_path / LOCK_NAME).write_text(f"{other.pid}\n")
        with pytest.raises(FolderInUse, match=f"in use by process {other.pid}"), folder_lock(tmp_path):
            pass
    finally:
        other.kill()
        other.wait()
    with folder_lock(tmp_path):
        assert (tmp_path / LOCK_NAME).read_text() == f"{os.getpid()}\n"
    assert (f"{tmp_path}: took over the stale lock of process {other.pid}, which is no longer running"
            in warnings_logged.text)


def _wait_for(predicate, timeout=60.0):
    started = time.monotonic()
    while not predicate():
        assert time.monotonic() - started < timeout
        time.sleep(0.02)


def test_a_second_study_on_a_folder_in_use_is_refused_and_the_first_unharmed(tmp_path, capsys):
    out = tmp_path / "design"
    log = out / "evaluations.jsonl"
    first = subprocess.Popen([sys.executable, "-m", "pbmva_exudyn", "optimize", "wind_turbine", "--combinations", "25",
                              "--budget", "20", "--workers", "1", "--out", str(out), "--quiet"], cwd=ROOT,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _wait_for(lambda: log.exists() and log.read_text().count("\n") >= 3)
    for extra in ([], ["--resume"], ["--force"]):
        status, stdout, err = _cli(["optimize", "wind_turbine", "--combinations", "25", "--budget", "20", "--workers",
                                    "1", "--out", str(out), *extra], capsys)
        assert status == 2 and stdout == ""
        assert err == [f"pbmva: error: {out} is in use by process {first.pid}: wait for that run to end, or remove "
                       f"{out / LOCK_NAME} if it is no pbmva run"]
    stdout, stderr = first.communicate(timeout=120)
    assert first.returncode == 0 and stderr == "" and "| 25 |" in stdout
    keys = [record_key(json.loads(line)) for line in log.read_text().splitlines()]
    assert len(keys) == len(set(keys)) == json.loads((out / "study.json").read_text())["simulations"]
    assert (out / "table.md").read_text() == stdout
    assert not (out / LOCK_NAME).exists()


def test_optimize_into_a_non_empty_folder_needs_resume_or_force(tmp_path, capsys):
    (tmp_path / "notes.txt").write_text("mine")
    argv = ["optimize", "wind_turbine", "--combinations", "25", "--budget", "2", "--workers", "1", "--out",
            str(tmp_path)]
    status, _, err = _cli(argv, capsys)
    assert status == 2 and err == [f"pbmva: error: {tmp_path} is not empty (notes.txt): resume (--resume) continues "
                                   "the study in it, overwrite (--force) starts afresh over it"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]  # refused before the study began
    with pytest.raises(FileExistsError):
        run_design_study(load_model("wind_turbine"), combinations="25", out_dir=tmp_path, overwrite=False)
    status, _, _ = _cli([*argv, "--force", "-q"], capsys)
    assert status == 0 and (tmp_path / "table.md").exists() and (tmp_path / "notes.txt").read_text() == "mine"


def test_reproduce_into_an_earlier_report_needs_force(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(paper, "SECTIONS", [])
    (tmp_path / "report.md").write_text("# earlier")
    status, _, err = _cli(["reproduce", "--out", str(tmp_path)], capsys)
    assert status == 2 and err == [f"pbmva: error: {tmp_path} holds the report of an earlier run (report.md): "
                                   "overwrite (--force) runs the study again over it"]
    assert (tmp_path / "report.md").read_text() == "# earlier"
    status, _, _ = _cli(["reproduce", "--out", str(tmp_path), "--force", "-q"], capsys)
    assert status == 0 and (tmp_path / "report.md").read_text() != "# earlier"


# --- the evaluation log


def _record(i):
    return {"orders": [25], "amplitudes_Nm": [float(i)], "phases_rad": [0.5], "metrics": {"contact_force_p2p_N": 1e4},
            "error": None}


def test_each_record_is_one_write_of_its_line_then_fsync(tmp_path, monkeypatch):
    calls = []
    write, fsync = os.write, os.fsync
    monkeypatch.setattr(os, "write", lambda fd, data: calls.append(("write", data)) or write(fd, data))
    monkeypatch.setattr(os, "fsync", lambda fd: calls.append(("fsync", fd)) or fsync(fd))
    with EvaluationLog(tmp_path / "log.jsonl", "fp") as log:
        assert fcntl.fcntl(log._file._fd, fcntl.F_GETFL) & os.O_APPEND
        for i in range(3):
            log.append(_record(i))
    assert [kind for kind, _ in calls] == ["write", "fsync"] * 3
    lines = [data for kind, data in calls if kind == "write"]
    assert all(line.endswith(b"\n") and line.count(b"\n") == 1 for line in lines)
    assert b"".join(lines) == (tmp_path / "log.jsonl").read_bytes()


@pytest.mark.parametrize("damage", [
    lambda line: line[: len(line) // 2],  # cut short by a crash
    lambda line: "[1, 2, 3]",  # valid JSON, not an object
    lambda line: '{"orders": [25], "note": "no record"}',  # an object without the record keys
])
def test_a_damaged_last_line_is_set_aside_on_resume(tmp_path, warnings_logged, damage):
    path = tmp_path / "log.jsonl"
    with EvaluationLog(path, "fp") as log:
        for i in range(3):
            log.append(_record(i))
    lines = path.read_text().splitlines()
    path.write_text("\n".join(lines[:2] + [damage(lines[2])]))
    with EvaluationLog(path, "fp", resume=True) as log:
        assert len(log.cache) == 2
        log.append(_record(7))
    assert (tmp_path / "log.jsonl.corrupt").read_text() == damage(lines[2]) + "\n"
    assert f"set 1 damaged line(s) aside into {tmp_path / 'log.jsonl.corrupt'}" in warnings_logged.text
    assert [r["amplitudes_Nm"] for r in read_log(path)] == [[0.0], [1.0], [7.0]]
    assert path.read_text().count("\n") == 3


def test_a_resumed_log_ends_its_last_line_and_skips_blank_ones(tmp_path):
    path = tmp_path / "log.jsonl"
    path.write_text(json.dumps({"a": 1}) + "\n\n" + json.dumps({"a": 2}))
    lines = JsonLines(path, resume=True)
    assert lines.records == [{"a": 1}, {"a": 2}] and lines.set_aside == 0
    lines.append({"a": 3})
    lines.close()
    assert [json.loads(line) for line in path.read_text().splitlines()] == [{"a": 1}, {"a": 2}, {"a": 3}]


def test_the_damaged_record_is_simulated_again_and_nothing_else(tmp_path):
    model = load_model("wind_turbine")
    options = dict(orders=(25,), budget=4, workers=1, progress=False)
    path = tmp_path / "log.jsonl"
    reference = optimize(model, log_path=path, **options)
    keys = [record_key(r) for r in read_log(path)]
    text = path.read_text()
    path.write_text(text[: len(text) - len(text.splitlines()[-1]) // 2 - 1])
    resumed = optimize(model, log_path=path, resume=True, **options)
    assert resumed.simulations == 1
    assert sorted(record_key(r) for r in read_log(path)) == sorted(keys)
    assert resumed.best.cost == reference.best.cost

"""Command-line conventions: results on stdout, messages as ``pbmva: ...`` lines on stderr at the
levels of --quiet / --verbose, every file written reported, one-line argparse errors, help texts
and the design progress bar."""

import io
import json
import logging
import subprocess
import sys
import types

import pytest

from pbmva_exudyn.absorbers.design_problem import COSTS
from pbmva_exudyn.absorbers.evaluation_log import Evaluator
from pbmva_exudyn.absorbers.optimization import _progress_bar
from pbmva_exudyn.cli import COMMANDS, main
from pbmva_exudyn.cli_commands import _progress
from pbmva_exudyn.cli_parser import build_parser
from pbmva_exudyn.drivetrain.results.results import Result
from pbmva_exudyn.drivetrain.description.settings import SolverSettings
from pbmva_exudyn.study.reproduce import paper


def _run(argv, capsys):
    """``main(argv)`` in this process: ``(exit status, stdout, stderr lines)``."""
    status = main(argv)
    captured = capsys.readouterr()
    return status, captured.out, captured.err.splitlines()


def _wrote(err_lines):
    return [line.removeprefix("pbmva: wrote ") for line in err_lines if line.startswith("pbmva: wrote ")]


@pytest.mark.parametrize("where", ["before", "after"])
def test_quiet_keeps_the_table_and_drops_the_info_lines(tmp_path, capsys, where):
    out = tmp_path / "k.json"
    argv = ["stiffness", "reference_gear_pair", "--json", str(out)]
    status, stdout, err = _run(["--quiet", *argv] if where == "before" else [*argv, "-q"], capsys)
    assert status == 0 and out.exists()
    assert "K_ave [N/um]" in stdout
    assert err == []


def test_info_lines_by_default_and_debug_with_verbose(tmp_path, capsys):
    status, stdout, err = _run(["tmd", "wind_turbine", "--json", str(tmp_path / "t.json")], capsys)
    assert status == 0 and "f_TMD [Hz]" in stdout
    assert err == [f"pbmva: wrote {tmp_path / 't.json'}"]
    # one handler however often main runs: each line once
    status, _, err = _run(["-v", "tmd", "wind_turbine", "--json", str(tmp_path / "t.json")], capsys)
    assert status == 0
    assert "pbmva: model wind_turbine from wind_turbine.toml (shipped)" in err
    assert err.count(f"pbmva: wrote {tmp_path / 't.json'}") == 1


def test_an_error_is_one_line_and_verbose_adds_its_traceback(tmp_path, capsys):
    missing = str(tmp_path / "nothing.toml")
    status, _, err = _run(["--quiet", "stiffness", missing], capsys)
    assert status == 2 and len(err) == 1 and err[0].startswith(f"pbmva: error: {missing}")
    status, _, err = _run(["stiffness", missing, "--verbose"], capsys)
    assert status == 2 and err[0].startswith("pbmva: error:")
    assert "Traceback (most recent call last):" in err


@pytest.mark.parametrize("argv, message", [
    (["sideways"], "invalid choice: 'sideways'"),
    ([], "the following arguments are required: COMMAND"),
    (["simulate"], "the following arguments are required: MODEL"),
    (["optimize", "wind_turbine", "--budget", "many"], "argument --budget: invalid int value: 'many'"),
    (["simulate", "wind_turbine", "--torque", "12kNm"], "argument --torque: invalid float value: '12kNm'"),
    (["simulate", "wind_turbine", "--speed", "-3"], "argument --speed: must be > 0"),
    (["simulate", "wind_turbine", "--scenario", "sideways"], "argument --scenario: invalid choice"),
    (["stiffness", "wind_turbine", "--colour", "red"], "unrecognized arguments: --colour red"),
    (["tmd", "wind_turbine", "-q", "-v"], "not allowed with argument"),
])
def test_argparse_errors_are_one_line_with_exit_status_2(argv, message, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(argv)
    captured = capsys.readouterr()
    assert exit_.value.code == 2
    assert captured.out == ""
    assert captured.err.count("\n") == 1 and captured.err.startswith("pbmva: error: ")
    assert message in captured.err and "--help" in captured.err and "usage:" not in captured.err


def test_argparse_error_as_a_separate_program():
    done = subprocess.run([sys.executable, "-m", "pbmva_exudyn", "simulate", "wind_turbine", "--step", "tiny"],
                          capture_output=True, text=True)
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.splitlines() == ["pbmva: error: argument --step: 'tiny' is not a number "
                                        "(see `pbmva simulate --help`)"]


def test_stiffness_reports_its_files(tmp_path, capsys):
    json_path, plot = tmp_path / "k.json", tmp_path / "fig3"
    status, _, err = _run(["stiffness", "reference_gear_pair", "--json", str(json_path), "--plot", str(plot)], capsys)
    # a plot path without a suffix becomes a PNG: the line names the file as written
    assert status == 0 and _wrote(err) == [str(json_path), str(tmp_path / "fig3.png")]
    assert all(tmp_path.joinpath(p).exists() for p in _wrote(err))


def test_simulate_reports_its_files(tmp_path, capsys):
    paths = [tmp_path / "s.json", tmp_path / "s.npz", tmp_path / "s.png"]
    status, stdout, err = _run(["simulate", "wind_turbine", "--json", str(paths[0]), "--npz", str(paths[1]),
                                "--plot", str(paths[2])], capsys)
    assert status == 0 and "contact force p2p [kN]" in stdout
    assert _wrote(err) == [str(p) for p in paths] and all(p.exists() for p in paths)
    # the NPZ is the headered file of Result.save: it loads back to the metrics of the JSON
    summary = json.loads(paths[0].read_text())
    loaded = Result.load(paths[1])
    assert loaded.metrics()["contact_force_p2p_N"] == summary["contact_force_p2p_N"]
    assert loaded.settings["speed_rpm"] == 1000.0 and loaded.scenario == summary["scenario"] == "nominal"


def test_sweep_reports_its_files(tmp_path, capsys):
    json_path = tmp_path / "sweep.json"
    status, stdout, err = _run(["sweep", "wind_turbine", "--speeds", "1.0", "--torques", "1.0", "--workers", "1",
                                "--json", str(json_path), "--plot", str(tmp_path / "p2p")], capsys)
    assert status == 0 and "1000 rpm, 15000 Nm: contact-force p2p [kN]" in stdout
    assert _wrote(err) == [str(json_path), str(tmp_path / "p2p.png"), str(tmp_path / "p2p.svg")]


def test_runup_reports_its_files(tmp_path, capsys):
    json_path = tmp_path / "r.json"
    status, stdout, err = _run(["runup", "wind_turbine", "--to", "800", "--ramp-time", "0.8", "--json",
                                str(json_path), "--waterfall", str(tmp_path / "w.svg")], capsys)
    assert status == 0 and "order 25 peak [kN] at [rpm]" in stdout
    assert _wrote(err) == [str(json_path), str(tmp_path / "w.svg")]
    assert all(tmp_path.joinpath(p).exists() for p in _wrote(err))


def test_optimize_prints_its_table_and_reports_its_files(tmp_path, capsys):
    out = tmp_path / "design"
    status, stdout, err = _run(["optimize", "wind_turbine", "--combinations", "25", "--budget", "3", "--workers", "1",
                                "--out", str(out)], capsys)
    assert status == 0 and stdout.startswith("PBMVA design, wind_turbine") and "| 25 |" in stdout
    names = {p.removeprefix(f"{out}/") for p in _wrote(err)}
    assert names == {"table.md", "table.csv", "table.json", "best_absorber.json", "study.json",
                     "validation_nominal.png", "validation_resonance.png", "evaluations.jsonl"}
    assert all(out.joinpath(name).exists() for name in names)


def test_reproduce_ends_with_the_path_of_report_html(tmp_path, capsys, monkeypatch):
    # the sections have their own tests; without them the run writes the report of its settings alone
    monkeypatch.setattr(paper, "SECTIONS", [])
    status, stdout, err = _run(["reproduce", "--out", str(tmp_path)], capsys)
    assert status == 0 and stdout == ""
    assert err[-2:] == [f"pbmva: wrote {tmp_path / 'report.md'}", f"pbmva: wrote {tmp_path / 'report.html'}"]
    assert (tmp_path / "report.html").exists()


def test_files_written_as_a_separate_program(tmp_path):
    json_path = tmp_path / "k.json"
    program, command = [sys.executable, "-m", "pbmva_exudyn"], ["stiffness", "reference_gear_pair", "--json",
                                                                str(json_path)]
    quiet = subprocess.run([*program, *command, "--quiet"], capture_output=True, text=True)
    assert quiet.returncode == 0 and quiet.stderr == "" and "K_ave [N/um]" in quiet.stdout
    verbose = subprocess.run([*program, "-v", *command], capture_output=True, text=True)
    assert verbose.returncode == 0 and verbose.stdout == quiet.stdout
    assert verbose.stderr.splitlines() == ["pbmva: model reference_gear_pair from reference_gear_pair.toml (shipped)",
                                           f"pbmva: wrote {json_path}"]


def test_help_explains_the_step_rule_the_fractions_and_the_verbosity(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["simulate", "--help"])
    assert exit_.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    s = SolverSettings()
    assert (f"Default: {s.steps_per_period} steps per period of mesh harmonic {s.mesh_harmonics} at the top speed"
            in text)
    assert f"or {s.steps_per_mode_period} per period of the highest natural frequency" in text
    assert f"ramps {s.ramp_steps:g} steps wide" in text
    parser = build_parser(COMMANDS)
    sweep = " ".join(parser._subparsers._group_actions[0].choices["sweep"].format_help().split())
    assert "--speeds FRACTIONS speed fractions of the model's nominal speed, e.g. 0.5,0.75,1.0" in sweep
    assert "--torques FRACTIONS load torque fractions of the model's nominal torque" in sweep
    top = " ".join(parser.format_help().split())
    assert "-q/--quiet and -v/--verbose go before or after COMMAND" in top


@pytest.mark.parametrize("argv, level, bars", [
    (["sweep", "wind_turbine"], logging.INFO, True),
    (["sweep", "wind_turbine", "--no-progress"], logging.INFO, False),
    (["-q", "sweep", "wind_turbine"], logging.WARNING, False),
    (["reproduce", "--quiet"], logging.WARNING, False),
    (["--verbose", "reproduce"], logging.DEBUG, True),
])
def test_quiet_turns_the_progress_bars_off(argv, level, bars):
    args = build_parser(COMMANDS).parse_args(argv)
    assert args.log_level == level
    assert _progress(args) is bars


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_design_bar_ends_at_100_percent_only_when_the_study_does(monkeypatch):
    monkeypatch.setattr(sys, "stderr", _Terminal())
    with _progress_bar(True, 40) as bar:
        bar.update(23)  # the estimate of 40 is not reached: configurations converged early
    assert bar.total == bar.n == 23 and "100%" in sys.stderr.getvalue()
    with pytest.raises(KeyboardInterrupt), _progress_bar(True, 40) as bar:
        bar.update(5)
        raise KeyboardInterrupt
    assert bar.total == 40


class _Bar:
    def set_postfix_str(self, text, refresh=True):
        self.postfix = text

    def update(self, n):
        pass


@pytest.mark.parametrize("cost, metric, value, postfix", [
    ("contact_force_p2p", "contact_force_p2p_N", 13312.7, "best 13.31 kN"),
    ("contact_force_rms", "contact_force_rms_N", 4049.7, "best 4.05 kN"),
    ("transmitted_torque_p2p", "transmitted_torque_p2p_Nm", 7003.2, "best 7.003 kNm"),
])
def test_design_bar_shows_the_best_cost_with_its_unit(cost, metric, value, postfix):
    bar = _Bar()
    # the evaluator asks its problem only which metric a cost minimises
    problem = types.SimpleNamespace(metric=COSTS.__getitem__)
    evaluator = Evaluator(problem, None, progress=bar, cost=cost)
    evaluator._tick({"metrics": {metric: 2 * value}})
    evaluator._tick({"metrics": {metric: value}})
    assert bar.postfix == postfix

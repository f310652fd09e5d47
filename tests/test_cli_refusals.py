"""Inputs that used to get through (issue 22's fuzzing) and the command line's small things (issue 21),
each through the real command line: exit status 2, one line naming the option (or the file and key)
and the value, no traceback, and nothing run.

Covered: an empty result file; orders beyond an absorber file's pole pairs; option lists with empty
items; options that the others given leave without effect (refused naming both); an unknown option
(its command's help, the close option); a mistyped model name (close shipped names, ``pbmva models``);
the keys named for a magnetic coupling that pulls a shaft off its bearings, two planets at one angle
and a ring that misses the profile shifts; the defaults in the help; the dask sweep's wording.
"""

import argparse
import contextlib
import io
import json
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pbmva_exudyn.absorbers.designs import PbmvaDesign, read_absorber, save_absorber
from pbmva_exudyn.absorbers.design_options import OptionError
from pbmva_exudyn.absorbers.optimization import DEFAULT_BUDGET, optimize
from pbmva_exudyn.cli import main
from pbmva_exudyn.cli import COMMANDS
from pbmva_exudyn.cli_parser import build_parser
from pbmva_exudyn.cluster import workers_text
from pbmva_exudyn.drivetrain.files.model_file import load_model
from pbmva_exudyn.drivetrain.files.model_schema import ORDER
from pbmva_exudyn.study.commands import sweep_table
from test_model_file_hardening import PLANETARY

ROOT = Path(__file__).parent.parent
MODELS = ROOT / "models"


def refused(argv, tmp_path):
    """``pbmva ARGV`` in this process (in ``tmp_path``): its one line on stderr, after checking that it
    ended with status 2, no traceback, no stdout, within seconds (nothing was simulated)."""
    out, err = io.StringIO(), io.StringIO()
    started = time.monotonic()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), contextlib.chdir(tmp_path):
        try:
            status = main(argv)
        except SystemExit as exit_:  # argparse's own errors
            status = exit_.code
    assert status == 2, (argv, status, err.getvalue())
    assert "Traceback" not in err.getvalue() and out.getvalue() == ""
    assert time.monotonic() - started < 20.0, argv
    lines = err.getvalue().strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("pbmva: error: "), lines
    return lines[0].removeprefix("pbmva: error: ")


OPTIONS = [
    # --orders: the pole pairs an absorber file may have, no empty item
    (["optimize", "wind_turbine", "--orders", "1000000"], f"--orders '1000000': order 1000000 {ORDER(10 ** 6)}"),
    (["optimize", "wind_turbine", "--orders="], "--orders '': names no value"),
    (["optimize", "wind_turbine", "--orders", "25,,50"], "--orders '25,,50': item 2 is empty"),
    (["optimize", "wind_turbine", "--orders", "25,50,"], "--orders '25,50,': item 3 is empty"),
    (["sweep", "wind_turbine", "--speeds", "1,,1"], "--speeds '1,,1': item 2 is empty"),
    (["sweep", "wind_turbine", "--torques", ",1"], "--torques ',1': item 1 is empty"),
    (["optimize", "wind_turbine", "--objective", "map", "--torques", "0.5,,1"], "--torques '0.5,,1': item 2 is empty"),
    (["optimize", "wind_turbine", "--combinations", "25;;50"], "--combinations '25;;50': item 2 is empty"),
    (["optimize", "wind_turbine", "--combinations", "25+"], "--combinations '25+': item 2 is empty"),
    (["check", "new.npz", "--against", "ref.npz", "--metrics", "a,,b"], "--metrics 'a,,b': item 2 is empty"),
    # options that the others given leave without effect, both named
    (["optimize", "wind_turbine", "--never-worse"], "--never-worse has no effect with --objective point (the default)"),
    (["optimize", "wind_turbine", "--objective", "point", "--never-worse"],
     "--never-worse has no effect with --objective point: a point design"),
    (["optimize", "wind_turbine", "--objective", "point", "--speeds", "0.5,1"],
     "--speeds '0.5,1' has no effect with --objective point:"),
    (["optimize", "wind_turbine", "--torques", "0.5,1"], "--torques '0.5,1' has no effect with --objective point"),
    (["optimize", "wind_turbine", "--weights", "w.json"], "--weights 'w.json' has no effect with --objective point"),
    (["optimize", "wind_turbine", "--objective", "map", "--schedule"],
     "--objective 'map' has no effect with --schedule"),
    (["optimize", "wind_turbine", "--schedule", "--never-worse"], "--never-worse has no effect with --schedule"),
    (["optimize", "wind_turbine", "--schedule", "--resume"], "--resume has no effect with --schedule: a schedule keeps "
                                                             "no evaluation log"),
    (["optimize", "wind_turbine", "--objective", "weighted", "--cost", "contact_force_rms"],
     "--cost 'contact_force_rms' has no effect with --objective weighted"),
    (["optimize", "wind_turbine", "--objective", "minimax", "--speed", "900"],
     "--speed 900.0 has no effect with --objective minimax"),
    (["optimize", "wind_turbine", "--schedule", "--combinations", "25"],
     "--combinations '25' has no effect with --schedule"),
    (["optimize", "wind_turbine", "--objective", "weighted", "--mesh", "stage"],
     "--mesh 'stage' has no effect with --objective weighted"),
    (["optimize", "wind_turbine", "--damping-scales", "0.5,1", "--cost", "contact_force_rms"],
     "--cost 'contact_force_rms' has no effect with --damping-scales"),
    (["stiffness", "wind_turbine", "--cycles", "2"], "--cycles 2.0 has no effect without --plot"),
    (["simulate", "wind_turbine", "--scenario", "runup", "--revolutions", "2"],
     "--revolutions 2 has no effect with --scenario runup"),
    (["simulate", "wind_turbine", "--scenario", "runup", "--order-shaft", "slow"],
     "--order-shaft 'slow' has no effect with --scenario runup"),
    (["sweep", "wind_turbine", "--executor", "dask", "--scheduler", "tcp://127.0.0.1:9", "--workers", "2"],
     "--workers 2 has no effect with --scheduler"),
    (["optimize", "wind_turbine", "--scheduler=tcp://127.0.0.1:9", "--executor=dask", "--workers=3"],
     "--workers 3 has no effect with --scheduler"),
    # an unknown option: its command's help and the close option
    (["simulate", "wind_turbine", "--sped", "3"],
     "unrecognized arguments: --sped 3; did you mean --speed? (see `pbmva simulate --help`)"),
    (["optimize", "wind_turbine", "--budjet=4"], "unrecognized arguments: --budjet=4; did you mean --budget? "
                                                 "(see `pbmva optimize --help`)"),
    (["runup", "wind_turbine", "--frobnicate"], "unrecognized arguments: --frobnicate (see `pbmva runup --help`)"),
    # a mistyped model name
    (["simulate", "wind_turbne"], "wind_turbne: (file): no such file, nor a shipped model of this name; did you mean "
                                  "'wind_turbine'"),
    (["stiffness", "nrel"], "did you mean 'nrel_5mw_gearbox'?"),
]


@pytest.mark.parametrize("argv, words", OPTIONS, ids=[" ".join(a)[:70] for a, _ in OPTIONS])
def test_a_bad_or_idle_option_is_refused_in_one_line_naming_it(tmp_path, argv, words):
    line = refused(argv, tmp_path)
    assert words in line, line
    if "has no effect" in line:
        assert line.endswith(f"; leave it out (see `pbmva {argv[0]} --help`)")
    if "shipped model" in line:
        assert "(`pbmva models` lists the shipped models)" in line


@settings(max_examples=40, deadline=None, database=None)
@given(st.lists(st.integers(1, 99), min_size=1, max_size=5), st.data())
def test_a_list_with_an_empty_item_is_refused_naming_the_item(tmp_path_factory, values, data):
    items = [str(v) for v in values]
    empty = data.draw(st.integers(0, len(items)))
    items.insert(empty, data.draw(st.sampled_from(["", " "])))
    text = ",".join(items)
    option = data.draw(st.sampled_from([("optimize", "--orders"), ("sweep", "--speeds"), ("sweep", "--torques")]))
    line = refused([option[0], "wind_turbine", f"{option[1]}={text}"], tmp_path_factory.mktemp("list"))
    assert line == (f"{option[1]} {text!r}: item {empty + 1} is empty (a value is missing between two ',' or at an "
                    "end)")


@pytest.mark.parametrize("argv", [
    ["optimize", "wind_turbine", "--objective", "weighted", "--never-worse", "--speeds", "0.5,1", "--torques", "1",
     "--weights", "w.json"],
    ["optimize", "wind_turbine", "--schedule", "--speeds", "1.0", "--torques", "0.5,1.0", "--weights", "w.json"],
    ["optimize", "wind_turbine", "--objective", "point", "--schedule"],
    ["optimize", "wind_turbine", "--damping-scales", "0.5,1,2", "--never-worse"],
    ["optimize", "wind_turbine", "--combinations", "25", "--mesh", "stage", "--speed", "900", "--cost",
     "contact_force_rms", "--resume"],
    ["simulate", "wind_turbine", "--scenario", "nominal", "--revolutions", "2", "--order-shaft", "slow"],
    ["stiffness", "wind_turbine", "--cycles", "2", "--plot", "k.png"],
    ["sweep", "wind_turbine", "--executor", "dask", "--scheduler", "tcp://127.0.0.1:9"],
    ["sweep", "wind_turbine", "--workers", "2"],
])
def test_options_that_work_together_are_accepted(argv):
    args = build_parser(COMMANDS).parse_args(argv)
    assert args.unused(args) is None


def test_the_optimizer_refuses_orders_with_the_limit_of_the_absorber_file(tmp_path):
    # the design it would have written, 39 s later, is what simulate --absorber refuses
    design = tmp_path / "design.json"
    save_absorber(PbmvaDesign.from_parameters("fast", [25], [100.0], [0.0]), design)
    data = json.loads(design.read_text())
    data["springs"][0]["pole_pairs"] = 10 ** 6
    design.write_text(json.dumps(data))
    absorber = refused(["simulate", "wind_turbine", "--absorber", str(design)], tmp_path)
    orders = refused(["optimize", "wind_turbine", "--orders", "1000000", "--out", str(tmp_path / "out")], tmp_path)
    limit = re.search(r"must be in \[\d+, \d+\]", absorber).group()
    assert limit == ORDER(10 ** 6) and limit in orders
    assert not (tmp_path / "out").exists()
    # and so does the optimizer of the Python API, before it simulates anything
    with pytest.raises(OptionError, match=re.escape(f"order 1000000 {ORDER(10 ** 6)}")):
        optimize(load_model("wind_turbine"), orders=[25, 10 ** 6], combinations="singles", budget=1, progress=False)
    # the highest order it takes is one that the absorber file takes
    save_absorber(PbmvaDesign.from_parameters("fast", [ORDER.high], [100.0], [0.0]), design)
    assert read_absorber(design).orders == (ORDER.high,)


def test_an_empty_result_file_is_named(tmp_path):
    (tmp_path / "empty.npz").write_bytes(b"")
    (tmp_path / "ref.npz").write_bytes(b"")
    assert refused(["check", "empty.npz", "--against", "ref.npz"], tmp_path) == (
        "empty.npz: not a result file: it is empty (0 bytes)")


def _edited(text, pattern, replacement):
    edited, count = re.subn(pattern, replacement, text, count=1, flags=re.MULTILINE)
    assert count == 1, pattern
    return edited


COUPLING = """
[[magnetic_spring]]
name = "ms"
shaft = "fast"
amplitude_Nm = 100.0
pole_pairs = 25
phase_rad = 0.0
radial_stiffness_N_per_m = {k}
position_m = 0.15
"""
NREL = (MODELS / "nrel_5mw_gearbox.toml").read_text()
BEARINGS = (MODELS / "wind_turbine_bearings.toml").read_text()

MODEL_CASES = [
    # a coupling that pulls the shaft off bearings which hold it alone: its stiffness, not the bearing
    (BEARINGS + COUPLING.format(k="-2e9"), "magnetic_spring[0].radial_stiffness_N_per_m = -2000000000.0: a coupling "
     "stiffness of -2e+09 N/m pulls shaft 'fast' off its bearings"),
    # two planets at one angle: the angles, not the count
    (_edited(PLANETARY, r"^planets = 3$", "planets = 3\nplanet_angles_deg = [0, 0, 240]"),
     "planetary[0].planet_angles_deg = [0, 0, 240]: puts two planets at the same angle"),
    # a ring that misses the profile shifts the file sets for 93 teeth: the ring's teeth, not the planet's shift
    (_edited(NREL, r"^teeth_ring = 93$", "teeth_ring = 92"), "planetary[1].teeth_ring = 92: does not fit the profile "
     "shifts (sun-planet working centre distance 0.583999993 m, ring-planet 0.573462999 m); a ring of 93 teeth does"),
    (_edited(NREL, r"^teeth_ring = 93$", "teeth_ring = 100"), "planetary[1].teeth_ring = 100: does not fit the profile "
     "shifts"),
]


@pytest.mark.parametrize("text, words", MODEL_CASES, ids=[w[:50] for _, w in MODEL_CASES])
def test_a_model_problem_is_named_at_the_key_that_causes_it(tmp_path, text, words):
    (tmp_path / "bad.toml").write_text(text)
    assert refused(["simulate", "bad.toml"], tmp_path).startswith(f"bad.toml: {words}")


def test_the_coupling_of_a_shaft_that_its_bearings_hold_firmly_enough_loads(tmp_path):
    # the same coupling, weaker than the bearings (HS-A, HS-B radial 8.2e8 and 4.65e8 N/m) keeps the shaft held
    from pbmva_exudyn.drivetrain.files.model_file import parse_model

    assert parse_model(BEARINGS + COUPLING.format(k="-2e8")).dofs == 6


@pytest.mark.parametrize("argv, words", [
    (["check", "empty.npz", "--against", "empty.npz"], "empty.npz: not a result file: it is empty"),
    (["simulate", "triangle.toml"], "triangle.toml: mesh["),
    (["optimize", "wind_turbine", "--orders", "1000000"], "--orders '1000000'"),
])
def test_a_refusal_in_a_process_of_its_own_is_one_line_and_exit_2(tmp_path, argv, words):
    from test_loop_senses import TRIANGLE

    (tmp_path / "empty.npz").write_bytes(b"")
    (tmp_path / "triangle.toml").write_text(TRIANGLE)
    done = subprocess.run([sys.executable, "-m", "pbmva_exudyn", *argv], cwd=tmp_path, capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 2 and done.stdout == ""
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"pbmva: error: {words}") and "Traceback" not in done.stderr


def _commands():
    parser = build_parser(COMMANDS)
    return next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices


def test_every_option_with_a_default_states_it_in_its_help():
    formatter = argparse.HelpFormatter("pbmva")
    for name, command in _commands().items():
        for action in command._actions:
            if not action.option_strings or action.help in (None, argparse.SUPPRESS):
                continue
            text = formatter._expand_help(action).lower()
            if action.default not in (None, False, argparse.SUPPRESS):
                assert "default" in text, (name, action.option_strings, text)
    optimize, simulate = _commands()["optimize"], _commands()["simulate"]
    helps = {a.dest: argparse.HelpFormatter("pbmva")._expand_help(a) for a in optimize._actions + simulate._actions}
    # defaults that are not a value of the option: said in words
    assert f"(default {DEFAULT_BUDGET})" in helps["budget"]
    for dest in ("workers", "scheduler", "end_time", "step", "revolutions", "speeds", "torques"):
        assert "default" in helps[dest].lower(), dest


class _Client:
    def scheduler_info(self):
        return {"workers": {"tcp://a": {}, "tcp://b": {}, "tcp://c": {}}}


class _DaskExecutor:
    """What a study sees of distributed's ClientExecutor: its client."""

    _client = _Client()


def test_a_dask_sweep_names_its_cluster_and_worker_count():
    assert workers_text(_DaskExecutor()) == "a dask cluster of 3 worker(s)"
    assert workers_text(2) == "2 worker(s)"
    data = {"model": "m", "settings": {"wall_time_s": 1.0, "workers": workers_text(_DaskExecutor())},
            "original": {"map": {"speed_rpm": [1000.0], "torque_Nm": [15000.0], "points": [[
                {"error": None, "contact_force_p2p_N": 3.0e4, "retried": False}]]}}}
    title, _ = sweep_table(data)
    assert title.endswith("1 points in 1.0 s on a dask cluster of 3 worker(s)")


@pytest.mark.slow
def test_a_sweep_on_a_local_dask_cluster_says_so(tmp_path):
    pytest.importorskip("distributed")
    done = subprocess.run([sys.executable, "-m", "pbmva_exudyn", "-q", "sweep", "wind_turbine", "--executor", "dask",
                           "--workers", "2", "--speeds", "1.0"], cwd=tmp_path, capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr
    assert "on a dask cluster of 2 worker(s)" in done.stdout.splitlines()[0]

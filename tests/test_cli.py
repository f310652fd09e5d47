"""The pbmva command line: stiffness output, help texts, exit statuses."""

import json
import os
import pathlib
import signal
import subprocess
import sys
import time

import pytest

from pbmva_exudyn.absorbers.designs import PbmvaDesign, save_absorber
from pbmva_exudyn.cli import COMMANDS, main
from pbmva_exudyn.cli_parser import build_parser
from pbmva_exudyn.drivetrain.files.model_file import shipped_models

ROOT = pathlib.Path(__file__).resolve().parents[1]

SUBCOMMANDS = ("stiffness", "simulate", "tmd", "optimize", "runup", "sweep", "reproduce", "models", "check")


def test_stiffness_json_and_plot_of_the_reference_pair(tmp_path, capsys):
    out, plot = tmp_path / "k.json", tmp_path / "fig3.png"
    assert main(["stiffness", "reference_gear_pair", "--json", str(out), "--plot", str(plot)]) == 0
    s = json.loads(out.read_text())
    assert s["contact_ratio"] == pytest.approx(1.7547, abs=1e-3)
    assert s["k_ave_N_per_m"] == pytest.approx(4.5147e8, rel=5e-4)
    assert s["mesh_stiffness_N_per_mm_um"] * 20 == pytest.approx(451.47, rel=5e-4)
    # c_gamma_alpha = c' (0.75 eps + 0.25)
    assert s["mesh_stiffness_N_per_mm_um"] == pytest.approx(
        s["single_stiffness_N_per_mm_um"] * (0.75 * s["contact_ratio"] + 0.25), rel=1e-12)
    assert s["k_min_N_per_m"] < s["k_ave_N_per_m"] < s["k_max_N_per_m"]
    assert s["k_mean_N_per_m"] == pytest.approx(s["k_ave_N_per_m"], rel=1e-3)
    assert plot.stat().st_size > 20_000
    printed = capsys.readouterr().out
    assert "451.47" in printed and "1.7547" in printed


def test_stiffness_of_the_wind_turbine_pair(tmp_path):
    out = tmp_path / "k.json"
    assert main(["stiffness", "wind_turbine", "--json", str(out)]) == 0
    assert json.loads(out.read_text())["contact_ratio"] == pytest.approx(1.7415, abs=1e-3)


def test_every_subcommand_explains_its_options():
    parser = build_parser(COMMANDS)
    top = parser.format_help()
    for name in SUBCOMMANDS:
        assert name in top
        sub = parser._subparsers._group_actions[0].choices[name]
        for action in sub._actions:
            if action.option_strings and action.dest != "help":
                assert action.help, f"{name} {action.option_strings} has no help"


def test_console_entry_point_runs_as_module():
    done = subprocess.run([sys.executable, "-m", "pbmva_exudyn", "models"], capture_output=True, text=True)
    assert done.returncode == 0
    assert done.stdout.split() == shipped_models() and "wind_turbine" in shipped_models()


def test_unknown_option_value_exits_2():
    with pytest.raises(SystemExit) as err:
        main(["simulate", "wind_turbine", "--scenario", "sideways"])
    assert err.value.code == 2


def _strict_json(text):
    """JSON as the standard has it: no NaN, Infinity or -Infinity (Python's json module reads them)."""
    def refuse(constant):
        raise ValueError(f"{constant} is not JSON")
    return json.loads(text, parse_constant=refuse)


def test_tmd_json_stays_json_where_no_mass_ratio_fits_the_paper_damping(tmp_path, capsys):
    fast, slow = tmp_path / "1000.json", tmp_path / "50.json"
    assert main(["tmd", "wind_turbine", "--json", str(fast)]) == 0
    assert main(["tmd", "wind_turbine", "--speed", "50", "--json", str(slow)]) == 0
    paper = _strict_json(fast.read_text())["variants"]["paper"]
    assert paper["mu_matching_damping"] == pytest.approx(0.0072, abs=1e-4) and "mu_matching_note" not in paper
    paper = _strict_json(slow.read_text())["variants"]["paper"]
    # zeta = c / (2 J omega_0) grows as 1 / speed: 0.0518 at 1000 rpm is 1.035 at 50 rpm, above sqrt(3/8)
    assert paper["zeta"] == pytest.approx(0.05177 * 1000 / 50, rel=1e-3)
    assert paper["mu_matching_damping"] is None and "no mass ratio gives this damping" in paper["mu_matching_note"]


CLASHING_SPRING = """
[[magnetic_spring]]
name = "pbmva_n25"
shaft = "slow"
amplitude_Nm = 100.0
pole_pairs = 25
phase_rad = 0.0
"""


def test_a_model_without_tmd_and_a_clashing_absorber_name_their_file(tmp_path, capsys):
    assert main(["simulate", "reference_gear_pair", "--tmd"]) == 2
    assert capsys.readouterr().err.splitlines() == [
        "pbmva: error: reference_gear_pair.toml (shipped): tmd: missing table: a TMD needs the model file's [tmd] "
        "(target_order, and inertia_kg_m2 or mass_ratio)"]
    model = tmp_path / "with_spring.toml"
    model.write_text((ROOT / "models" / "wind_turbine.toml").read_text() + CLASHING_SPRING)
    absorber = tmp_path / "a.json"
    save_absorber(PbmvaDesign.from_parameters("slow", [25], [1000.0], [0.0]), absorber)
    assert main(["simulate", str(model), "--absorber", str(absorber)]) == 2
    assert capsys.readouterr().err.splitlines() == [
        f"pbmva: error: --absorber {str(absorber)!r}: 'pbmva_n25' of its design: name = 'pbmva_n25': is used twice "
        f"in drivetrain 'wind_turbine' ({model})"]


def test_a_reader_that_closes_stdout_ends_the_command_quietly():
    # the pipe is closed before the command writes: its first flush meets a broken pipe
    process = subprocess.Popen([sys.executable, "-m", "pbmva_exudyn", "stiffness", "wind_turbine"], cwd=ROOT,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    process.stdout.close()
    err = process.stderr.read()
    assert process.wait(timeout=120) == 141 and err == b""
    # in a shell pipeline: head's line, no traceback, and 141 under pipefail as for any tool SIGPIPE ends
    done = subprocess.run(["bash", "-o", "pipefail", "-c", f"{sys.executable} -m pbmva_exudyn models | head -1"],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.stdout == f"{shipped_models()[0]}\n" and done.stderr == "" and done.returncode in (0, 141)


def test_ctrl_c_while_the_package_is_imported_is_one_line_and_130():
    process = subprocess.Popen([sys.executable, "-m", "pbmva_exudyn", "models"], cwd=ROOT, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    time.sleep(0.2)  # python is up, the command line's imports (numpy, scipy) are under way
    os.kill(process.pid, signal.SIGINT)
    _, err = process.communicate(timeout=60)
    # a process that ends by the signal itself (-2 here) is status 130 in the shell, as one that exits 130
    assert process.returncode in (130, -signal.SIGINT) and err.splitlines() == ["pbmva: interrupted"]


def test_ctrl_c_while_the_command_line_starts_is_one_line_and_130(monkeypatch, capsys):
    # the parser is built (its help texts import the settings) under the command line's own handler
    def interrupted(commands):
        raise KeyboardInterrupt

    monkeypatch.setattr("pbmva_exudyn.cli.build_parser", interrupted)
    assert main(["models"]) == 130
    assert capsys.readouterr().err == "pbmva: interrupted\n"

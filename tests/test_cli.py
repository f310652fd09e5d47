"""The pbmva command line: stiffness output, help texts, exit statuses."""

import json
import subprocess
import sys

import pytest

from pbmva_exudyn.cli import COMMANDS, main
from pbmva_exudyn.cli_parser import build_parser

SUBCOMMANDS = ("stiffness", "simulate", "tmd", "optimize", "runup", "sweep", "reproduce", "models")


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
    assert done.stdout.split() == ["reference_gear_pair", "wind_turbine", "wind_turbine_shaft_damping"]


def test_unknown_option_value_exits_2():
    with pytest.raises(SystemExit) as err:
        main(["simulate", "wind_turbine", "--scenario", "sideways"])
    assert err.value.code == 2

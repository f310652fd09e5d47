"""The lean nominal run keeps its accuracy: the step rule against tight references, the step
check, the periodic start against a long settling, and the caps that refuse a run too large."""

import dataclasses
import runpy
from pathlib import Path

import pytest

import pbmva_exudyn as pv
from pbmva_exudyn.absorbers.designs import PbmvaDesign
from pbmva_exudyn.absorbers.designs import tmd_for_model
from pbmva_exudyn.cli import main
from pbmva_exudyn.drivetrain.solve.scenarios import ScenarioError, check_size, nominal_drivetrain
from pbmva_exudyn.drivetrain.solve.step_check import check_step

ROOT = Path(__file__).resolve().parent.parent
MODEL = pv.load_model("wind_turbine")
OP, CTRL = MODEL.operating_point, MODEL.controller
# the 25+50+75 design of the Table 3 study
SPRINGS = PbmvaDesign.from_model(MODEL, (25, 50, 75), (1013.0, 700.0, 15.0), (-0.918, -0.055, 1.018)).elements()


def _two_stage():
    example = runpy.run_path(str(ROOT / "examples" / "two_stage_gearbox.py"))
    return example["two_stage_gearbox"](), pv.OperatingPoint.from_rpm("motor", 1500.0, "output", 800.0)


def _p2p(plant, op, controller, divide=1, **options):
    base = pv.nominal(plant, op, controller, **options)
    if divide == 1:
        return {p.name: base.metrics(p.name)["contact_force_p2p_N"] for p in base.meshes}
    fine = pv.nominal(plant, op, controller, pv.SolverSettings(step=base.settings["step_s"] / divide), **options)
    return {p.name: fine.metrics(p.name)["contact_force_p2p_N"] for p in fine.meshes}


@pytest.mark.parametrize("case", ["original", "pbmva", "tmd", "two_stage"])
def test_default_step_within_half_a_percent_of_an_eighth_of_it(case):
    """Measured: original -0.07 %, PBMVA +0.01 %, TMD +0.01 %, two-stage stage 1 / 2 +0.11 / -0.03 %."""
    if case == "two_stage":
        plant, op = _two_stage()
        controller, options = pv.ControllerSettings(bandwidth=2.0), {"revolutions": 3}
    else:
        extra = {"original": (), "pbmva": SPRINGS, "tmd": (tmd_for_model(MODEL).element(),)}[case]
        plant, op, controller, options = MODEL.drivetrain.replace(add=extra), OP, CTRL, {}
    default, tight = _p2p(plant, op, controller, **options), _p2p(plant, op, controller, 8, **options)
    for mesh, value in default.items():
        assert value == pytest.approx(tight[mesh], rel=0.005), mesh


def test_step_check_keeps_the_rule_step_and_halves_a_coarse_one():
    check = check_step(MODEL.drivetrain, OP, CTRL)
    assert check.halvings == 0 and check.estimate < 0.005
    assert check.to_json()["step_s"] == check.step
    # 20 steps a mesh-mode period, the coarsest step the scenario accepts: measured halved once
    coarse = check_step(MODEL.drivetrain, OP, CTRL, pv.SolverSettings(step=1.4e-4))
    assert coarse.halvings >= 1 and coarse.estimate < 0.005 and coarse.step == 1.4e-4 / 2**coarse.halvings


def test_periodic_start_settles_in_the_default_time():
    """The default settling (a fall by 30 of the free modes after the periodic start) against
    a long one: measured +0.03 % on the wind turbine with springs (13 ms against 0.3 s), -0.02 %
    on the two-stage example (0.54 s against 1.5 s; its 140 Hz mode has zeta 0.007)."""
    plant = MODEL.drivetrain.replace(add=SPRINGS)
    assert _p2p(plant, OP, CTRL)["stage"] == pytest.approx(_p2p(plant, OP, CTRL, settle_time=0.3)["stage"],
                                                           rel=5e-4)
    two_stage, op = _two_stage()
    controller = pv.ControllerSettings(bandwidth=2.0)
    short = _p2p(two_stage, op, controller, revolutions=3)
    long = _p2p(two_stage, op, controller, revolutions=3, settle_time=1.5)
    for mesh in short:
        assert short[mesh] == pytest.approx(long[mesh], rel=0.001), mesh


def test_a_run_above_the_caps_is_refused_before_it_starts():
    dt, _ = nominal_drivetrain(MODEL.drivetrain, OP, CTRL)
    with pytest.raises(ScenarioError, match="max_steps"):
        check_size(dt, 1e3, 1e-6, 0.0, pv.SolverSettings())
    with pytest.raises(ScenarioError, match="max_memory"):
        check_size(dt, 100.0, 1e-5, 0.0, pv.SolverSettings())
    # a nominal run stores its window only: the same span is accepted when its start is skipped
    assert check_size(dt, 100.0, 1e-5, 99.9, pv.SolverSettings()) == 10_000_000
    small = dataclasses.replace(pv.SolverSettings(), max_memory=1e9)
    assert check_size(dt, 0.1, 1e-5, 0.0, small) == 10_000


@pytest.mark.parametrize("argv, option", [(["--max-memory", "1e-6"], "--max-memory"),
                                          (["--step", "1e-300"], "--max-steps"),
                                          (["--scenario", "runup", "--end-time", "1e6"], "--max-steps")])
def test_cli_refuses_a_run_too_large_in_one_line(argv, option, capsys):
    assert main(["simulate", "wind_turbine", *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("pbmva: error:") and option in err[0]

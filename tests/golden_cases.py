"""The runs behind the golden outputs in tests/reference/: what tests/reference/record.py
records and tests/test_golden.py runs again. Every run is of a shipped model, deterministic
(one process, a fixed seed) and short (about 2 s in all)."""

from pathlib import Path

from pbmva_exudyn.absorbers.optimization import optimize
from pbmva_exudyn.analysis.analysis_files import orders_only, save_runup, save_sweep
from pbmva_exudyn.analysis.runup import runup_analysis
from pbmva_exudyn.analysis.sweeps import sweep_systems
from pbmva_exudyn.drivetrain.files.model_file import load_model
from pbmva_exudyn.drivetrain.solve.scenarios import nominal
from pbmva_exudyn.drivetrain.description.settings import RPM, RunupSettings
from pbmva_exudyn.study.table_files import save_table

REFERENCE = Path(__file__).parent / "reference"

TABLE3_BUDGET = 40
"""Evaluations of the order-25 design [-]: a third of Table 3's, within 0.1 points of its 59.5 %."""

SWEEP_SPEEDS = (0.5, 0.7, 0.9, 1.0)
"""Speed fractions of the sweep slice, at full torque [-]: below, near and at the nominal speed."""

RUNUP = RunupSettings(1000 * RPM, 2.0)
"""The controlled run-up: 0-1000 rpm in 2 s crosses the mesh resonance of orders 75 (279 rpm),
50 (418 rpm) and 25 (836 rpm) in 17 revolutions (about 30 order-map blocks)."""


def nominal_run(name):
    """The original system at its operating point (the model file's controller)."""
    m = load_model(name)
    return nominal(m.drivetrain, m.operating_point, m.controller)


def table3_row():
    """The Table 3 row of order 25 alone: its design, reduction and the original p2p."""
    result = optimize(load_model("wind_turbine"), combinations="25", budget=TABLE3_BUDGET, progress=False)
    conf = result.configurations[0]
    return [{"orders": list(conf.orders), "amplitudes_Nm": list(conf.design.amplitudes),
             "phases_rad": list(conf.design.phases), "reduction_percent": conf.reduction_percent,
             "original_cost": result.original_cost, "evaluations": conf.evaluations}]


def sweep_slice():
    m = load_model("wind_turbine")
    return sweep_systems(m, {"original": m.drivetrain}, SWEEP_SPEEDS, (1.0,), workers=1, progress=False)


def runup_slice():
    """The order slices of the controlled run-up of the original wind turbine."""
    m = load_model("wind_turbine")
    return orders_only(runup_analysis("original", m.drivetrain, m.operating_point, RUNUP, m.controller))


CASES = {
    "nominal_wind_turbine.json": (lambda: nominal_run("wind_turbine"), lambda r, path: r.save(path)),
    "nominal_reference_gear_pair.json": (lambda: nominal_run("reference_gear_pair"), lambda r, path: r.save(path)),
    "table3_order25.json": (table3_row, save_table),
    "sweep_wind_turbine.json": (sweep_slice, save_sweep),
    "runup_wind_turbine.json": (runup_slice, save_runup),
}
"""File in tests/reference/ -> (the run, how to save it)."""

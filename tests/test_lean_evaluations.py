"""Lean design evaluations (issue 18, item 3): one order analysis an evaluation, unchanged numbers, and
process-pool workers forked with the simulation's modules already imported."""

import math
import subprocess
import sys
import textwrap

import pytest

from pbmva_exudyn.absorbers.design_problem import WORKER_MODULES, DesignProblem, simulate
from pbmva_exudyn.drivetrain.files.model_file import load_model
from pbmva_exudyn.drivetrain.results import results
from pbmva_exudyn.drivetrain.solve.scenarios import nominal

DESIGN = ((25, 50), (1000.0, 700.0), (-0.95, 0.05))
"""A two-spring design near the Table 3 optimum of 25 + 50: 1000 Nm and 700 Nm."""


@pytest.fixture(scope="module")
def problem():
    return DesignProblem.from_model(load_model("models/wind_turbine.toml"))


@pytest.fixture(scope="module")
def fresh(problem):
    """The design's nominal run, post-processed the full way: every metric and its own order analysis."""
    plant = problem.plant.replace(add=problem.design(*DESIGN).elements())
    return nominal(plant, problem.operating_point, problem.controller, problem.solver, whole_shafts=(problem.shaft,))


def test_one_order_analysis_per_evaluation(problem, monkeypatch):
    calls = []
    analyse = results.Result.order_amplitudes

    def counted(self, *args, **kwargs):
        calls.append(args[1])
        return analyse(self, *args, **kwargs)

    monkeypatch.setattr(results.Result, "order_amplitudes", counted)
    record = simulate(problem, *DESIGN)
    assert calls == [problem.orders]
    assert len(record["harmonics_N"]) == len(problem.orders)


def test_lean_record_equals_the_full_post_processing(problem, fresh):
    """The metrics without an order analysis are the full metrics' numbers bit for bit, and the harmonics
    are the full analysis' amplitudes (the sine convention: ``[A cos(phi), A sin(phi)]``)."""
    record = simulate(problem, *DESIGN)
    full = fresh.metrics(problem.cost_mesh, orders=problem.orders)
    for key, value in record["metrics"].items():
        assert value == full[key], key
    for order, (s, c) in zip(problem.orders, record["harmonics_N"]):
        assert math.hypot(s, c) == pytest.approx(full["order_amplitudes_N"][f"{order:g}"], rel=1e-12)
    # order 25 carries most of the ripple: 1000 Nm of spring leave a few kN of it (the original has 17.5 kN)
    assert 1e3 < math.hypot(*record["harmonics_N"][0]) < 1e4


def test_metrics_without_orders_skip_the_analysis(problem, fresh):
    lean, full = fresh.metrics(problem.cost_mesh, orders=()), fresh.metrics(problem.cost_mesh)
    assert "order_amplitudes_N" not in lean and "order_amplitudes_N" in full
    assert {k: full[k] for k in lean} == lean


_POOL_SCRIPT = """
import sys
from pbmva_exudyn.parallel import make_executor

if __name__ == "__main__":
    modules = {modules!r}
    pool, _ = make_executor(2, modules if sys.argv[1] == "preload" else ())
    probe = "sorted(set(%r) - set(__import__('sys').modules))" % (modules,)
    print(pool.submit(eval, probe).result())
    pool.shutdown()
"""


@pytest.mark.parametrize("preload", ["preload", "none"])
def test_pool_workers_start_with_the_simulation_imported(tmp_path, preload):
    """A worker of an optimiser's pool is forked from a forkserver that imported the simulation's modules
    once (scipy and exudyn are 2 s of CPU a worker otherwise); without the preload they are missing."""
    script = tmp_path / "pool.py"
    script.write_text(textwrap.dedent(_POOL_SCRIPT.format(modules=WORKER_MODULES)))
    out = subprocess.run([sys.executable, str(script), preload], capture_output=True, text=True, timeout=120,
                         check=True).stdout.strip()
    missing = eval(out)
    if preload == "preload":
        assert missing == []
    else:
        assert {"scipy.signal", "exudyn.itemInterface"} <= set(missing)

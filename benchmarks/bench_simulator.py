"""CPU time of one nominal evaluation, as ratios against baselines run in the same process.

1. The wind-turbine pair's nominal evaluation (``nominal()`` at its defaults: periodic start,
   settling on the free modes, one revolution) against the independent solve_ivp model with
   LSODA at its loosest tolerance within 1 % of a tight reference on the contact-force p2p,
   simulating the span it needs from its static start (the shortest of a few end times within
   1 %) and, for comparison, the same span as the exudyn run.
2. The same exudyn run with a linear constant-stiffness mesh at the same step: the engine's floor.
3. The two-stage example's nominal evaluation against the wind-turbine pair's, and the NREL 5 MW
   gearbox's (its default from the torus start, and time-marching over the settling time).
4. Design throughput: evaluations per CPU second in one process, and the wall-time speed-up of
   two worker processes on one batch.

Every time is CPU time (``time.process_time``) of this process, best of ``--repeat``, except
the two-worker batch (wall time; its workers' CPU is not this process's). Prints tables;
asserts nothing.

Run from the repository root::

    python benchmarks/bench_simulator.py [--repeat 5]
"""

from __future__ import annotations

import argparse
import math
import runpy
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
from scipy_model import simulate_nominal, wind_turbine_params  # noqa: E402

import pbmva_exudyn as pv  # noqa: E402
from pbmva_exudyn.absorbers.design_problem import DesignProblem, simulate  # noqa: E402

MODEL = pv.load_model("wind_turbine")
TIGHT = dict(method="DOP853", rtol=1e-10)
LSODA_TOLERANCES = (1e-2, 3e-3, 1e-3, 3e-4, 1e-4)
LSODA_SPANS = (0.1, 0.15, 0.2, 0.3)
"""End times [s] tried for LSODA from its static start; it keeps the last revolution."""


def _cpu(function, repeat):
    """``(best CPU time [s], last value)`` of ``repeat`` calls."""
    best, value = math.inf, None
    for _ in range(repeat):
        started = time.process_time()
        value = function()
        best = min(best, time.process_time() - started)
    return best, value


def _reference_p2p(end_time, **solver):
    """The scipy model's contact-force p2p over the last fast-shaft revolution before ``end_time``."""
    params = wind_turbine_params(bandwidth_hz=MODEL.controller.bandwidth,
                                 controller_damping=MODEL.controller.damping_ratio)
    revolution = 2 * math.pi / params["omega_ref"]
    times = np.linspace(end_time - revolution, end_time, 20001)
    return float(np.ptp(simulate_nominal(**params, t_end=end_time, t_eval=times, **solver)["force"]))


def wind_turbine(repeat):
    op, ctrl = MODEL.operating_point, MODEL.controller
    exudyn_time, r = _cpu(lambda: pv.nominal(MODEL.drivetrain, op, ctrl), repeat)
    span = r.window[1]
    floor_time, _ = _cpu(lambda: pv.nominal(MODEL.drivetrain, op, ctrl, pv.SolverSettings(formulation="linear")),
                         repeat)
    tight = _reference_p2p(0.6, **TIGHT)
    exudyn_error = r.metrics()["contact_force_p2p_N"] / tight - 1
    rows = [("exudyn nominal (default)", exudyn_time, exudyn_error, f"{span:.4f} s, {r.settings['steps']} steps")]
    lsoda = None
    for end in LSODA_SPANS:
        for rtol in LSODA_TOLERANCES:
            error = _reference_p2p(end, method="LSODA", rtol=rtol) / tight - 1
            if abs(error) < 0.01:
                lsoda = (end, rtol, error)
                break
        if lsoda:
            break
    end, rtol, error = lsoda
    lsoda_time, _ = _cpu(lambda: _reference_p2p(end, method="LSODA", rtol=rtol), repeat)
    same_time, _ = _cpu(lambda: _reference_p2p(span, method="LSODA", rtol=rtol), repeat)
    same_error = _reference_p2p(span, method="LSODA", rtol=rtol) / tight - 1
    rows += [(f"LSODA rtol {rtol:g}, {end:g} s (its 1 % span)", lsoda_time, error, ""),
             (f"LSODA rtol {rtol:g}, the exudyn span", same_time, same_error, f"{span:.4f} s"),
             ("exudyn linear mesh (floor)", floor_time, math.nan, "same step and span")]
    print("\nwind-turbine nominal evaluation, p2p error against DOP853 rtol 1e-10 over 0.6 s")
    print(f"  {'run':45s} {'CPU [ms]':>9s} {'p2p error':>10s}  note")
    for name, t, err, note in rows:
        print(f"  {name:45s} {1e3 * t:9.2f} {100 * err:+9.2f}%  {note}")
    print(f"  LSODA (1 % span) / exudyn: {lsoda_time / exudyn_time:.2f}x   "
          f"LSODA (same span) / exudyn: {same_time / exudyn_time:.2f}x   exudyn / floor: "
          f"{exudyn_time / floor_time:.2f}x")
    return exudyn_time


def two_stage(repeat, wind_turbine_time):
    example = runpy.run_path(str(ROOT / "examples" / "two_stage_gearbox.py"))
    plant = example["two_stage_gearbox"]()
    op = pv.OperatingPoint.from_rpm("motor", 1500.0, "output", 800.0)
    t, r = _cpu(lambda: pv.nominal(plant, op, pv.ControllerSettings(bandwidth=2.0), revolutions=3), repeat)
    s = r.settings
    print(f"\ntwo-stage example nominal evaluation: {1e3 * t:.1f} ms CPU, {s['steps']} steps of {s['step_s']:.3g} s, "
          f"settling {s['settle_time_s']:.3f} s: {t / wind_turbine_time:.1f}x the wind-turbine pair's")


def nrel(wind_turbine_time):
    """The NREL 5 MW gearbox: the default nominal run (2 generator revolutions from its torus start, the long-time
    p2p estimate with its error) against plain time-marching over the same window after the settling time."""
    model = pv.load_model("nrel_5mw_gearbox")
    op, ctrl = model.operating_point, model.controller
    rows = [("default (torus start, long-time estimate)", *_cpu(lambda: pv.nominal(model.drivetrain, op, ctrl), 1)),
            ("time-marching, settling + 2 revolutions", *_cpu(lambda: pv.nominal(model.drivetrain, op, ctrl,
                                                                                 revolutions=2), 1))]
    print("\nNREL 5 MW nominal evaluation (one run each)")
    for name, t, r in rows:
        metrics = r.mesh_metrics()
        errors = [m["contact_force_p2p_error_N"] / m["contact_force_p2p_N"] for m in metrics.values()
                  if "contact_force_p2p_error_N" in m]
        estimate = f"largest error estimate {100 * max(errors):.1f} % of p2p" if errors else "no error estimate"
        print(f"  {name:45s} {t:7.2f} s CPU {r.settings['steps']:8d} steps  {t / wind_turbine_time:7.0f}x the pair's"
              f"  {estimate}")


def _evaluate(args):
    problem, amplitude = args
    return simulate(problem, (25, 50, 75), (amplitude, 700.0, 15.0), (-0.918, -0.055, 1.018))


def throughput(count):
    problem = DesignProblem.from_model(MODEL)
    tasks = [(problem, 1000.0 + i) for i in range(count)]
    _evaluate(tasks[0])
    started = time.process_time()
    for task in tasks:
        _evaluate(task)
    serial_cpu = time.process_time() - started
    started = time.perf_counter()
    for task in tasks:
        _evaluate(task)
    serial_wall = time.perf_counter() - started
    with ProcessPoolExecutor(2) as pool:
        list(pool.map(_evaluate, tasks[:2]))
        started = time.perf_counter()
        list(pool.map(_evaluate, tasks, chunksize=1))
        pool_wall = time.perf_counter() - started
    print(f"\ndesign evaluations (25+50+75 springs, {count} distinct designs): {count / serial_cpu:.1f} per CPU "
          f"second serial ({1e3 * serial_cpu / count:.1f} ms each); two workers {serial_wall / pool_wall:.2f}x "
          f"the serial wall time ({count / pool_wall:.1f} per second)")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--evaluations", type=int, default=60)
    args = parser.parse_args()
    wind_turbine_time = wind_turbine(args.repeat)
    two_stage(max(1, args.repeat // 2), wind_turbine_time)
    nrel(wind_turbine_time)
    throughput(args.evaluations)


if __name__ == "__main__":
    main()

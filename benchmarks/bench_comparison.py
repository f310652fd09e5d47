"""Benchmark of the system comparison on the wind-turbine model (prints numbers, asserts nothing).

1. Wall time of the PI-controlled run-up (0-1250 rpm in the model's 4 s) of each of the
   five systems, with its order analysis, one after the other in this process.
2. Wall time of the steady-state sweep of the five systems over the full study grid
   (11 speeds x 3 torques, 165 runs) with 1 worker (inline), with 2 workers in a fresh
   process pool (its start-up included, as ``pbmva sweep --workers 2`` runs it) and with
   2 workers in a pool started beforehand (the start-up excluded, as the reproduce
   sections share one pool for their run-ups and sweep), and the speed-ups (target >=
   1.7x); the sweeps must give the same numbers. The 1-minute load average is printed
   before each run, and a pure-Python CPU loop on 1 and 2 processes shows how much of a
   second core the machine has to give: other processes on it slow the parallel runs.

The PBMVA is the near-optimum of tests/test_comparison.py.

Run: ``python benchmarks/bench_comparison.py [--ramp-time S]``.
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from pbmva_exudyn.analysis import sweeps
from pbmva_exudyn.absorbers.designs import PbmvaDesign
from pbmva_exudyn.drivetrain.files.model_file import load_model
from pbmva_exudyn.analysis.runup import runup_analysis
from pbmva_exudyn.drivetrain.description.settings import RunupSettings
from pbmva_exudyn.study.comparison_setup import FULL
from pbmva_exudyn.absorbers.systems import named_systems

ORDERS, AMPLITUDES, PHASES = (25, 50, 75), (688.64, 684.08, 0.0), (-1.1345, -0.3104, -2.6706)


def _burn(n):
    total = 0
    for i in range(n):
        total += i * i
    return total


def available_speed_up(n=5_000_000) -> float:
    """Speed-up of a CPU-bound loop on 2 processes over 1, on this machine now [-]."""
    start = time.perf_counter()
    _burn(n)
    _burn(n)
    serial = time.perf_counter() - start
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("forkserver")) as pool:
        list(pool.map(abs, range(2)))
        start = time.perf_counter()
        list(pool.map(_burn, [n, n]))
        return serial / (time.perf_counter() - start)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ramp-time", type=float, default=None, help="run-up ramp time [s] (default the model's)")
    args = parser.parse_args()
    model = load_model("wind_turbine")
    start = time.perf_counter()
    systems = named_systems(model, PbmvaDesign.from_model(model, ORDERS, AMPLITUDES, PHASES).elements())
    print(f"systems (active design: {1 + 2 * len(systems['pbmva_active']['active'].orders)} runs): "
          f"{time.perf_counter() - start:.2f} s")

    runup = model.runup if args.ramp_time is None else RunupSettings(model.runup.end_speed, args.ramp_time)
    print(f"run-up 0-{runup.end_speed * 60 / (2 * np.pi):.0f} rpm in {runup.ramp_time:g} s, PI-controlled:")
    print(f"  {'system':<13} {'wall [s]':>9} {'solve [s]':>10} {'steps':>8} {'start [rpm]':>12}")
    for name, plant in systems.items():
        a = runup_analysis(name, plant, model.operating_point, runup, model.controller)
        s = a.settings
        print(f"  {name:<13} {s['wall_time_s']:9.2f} {s['solve_time_s']:10.2f} {s['steps']:8d} "
              f"{s['start_speed_rpm']:12.1f}")

    speeds, torques = FULL["speed_fractions"], FULL["torque_fractions"]
    runs = len(systems) * len(speeds) * len(torques)

    def sweep(label, workers):
        load = os.getloadavg()[0]
        start = time.perf_counter()
        result = sweeps.sweep_systems(model, systems, speeds, torques, workers=workers, progress=False)
        wall = time.perf_counter() - start
        print(f"sweep, {runs} runs, {label}: {wall:.2f} s ({runs / wall:.1f} runs/s; load before {load:.2f})")
        return result, wall

    print(f"a CPU-bound loop gets {available_speed_up():.2f}x on 2 processes now (the machine's spare core)")
    serial, serial_wall = sweep("1 worker", 1)
    fresh, fresh_wall = sweep("2 workers, fresh pool", 2)
    pool = ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("forkserver"))
    try:
        start = time.perf_counter()
        list(pool.map(abs, range(2)))  # start both workers
        print(f"process pool start-up: {time.perf_counter() - start:.2f} s")
        warm, warm_wall = sweep("2 workers, started pool", pool)
    finally:
        pool.shutdown()
    same = all(np.array_equal(serial.map(n, "contact_force_p2p_N"), other.map(n, "contact_force_p2p_N"),
                              equal_nan=True) for n in systems for other in (fresh, warm))
    print(f"speed-up at 2 workers: {serial_wall / fresh_wall:.2f}x with the pool start-up, "
          f"{serial_wall / warm_wall:.2f}x without (target >= 1.7x); same numbers: {same}")


if __name__ == "__main__":
    main()

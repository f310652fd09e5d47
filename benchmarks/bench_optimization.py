"""Benchmark of the PBMVA optimization on the wind-turbine model (prints numbers, asserts nothing).

1. Evaluations per CPU second: nominal-scenario runs one after the other (with the share of
   exudyn's solve), and on the optimiser's pool of 2 (:func:`~pbmva_exudyn.parallel.make_executor`)
   with and without the forkserver's preload of the simulation's modules: the CPU of the parent
   and both workers, and the CPU a worker spends before its first result.
2. Wall and CPU time of the full seven-configuration Table 3 at the default budget with 1 and 2
   workers (the two runs must give the same designs), reductions beside the paper's; the load
   average beside it (a loaded machine stretches wall time; the 1-worker CPU time is the work).
3. Reduction per backend (Nelder-Mead, differential evolution, NOMAD) at equal budget.

Run: ``python benchmarks/bench_optimization.py [--budget N] [--skip-serial]``.
"""

from __future__ import annotations

import argparse
import multiprocessing.forkserver
import os
import time

import psutil

from pbmva_exudyn.study.design_study import PAPER_TABLE3
from pbmva_exudyn.absorbers.design_problem import WORKER_MODULES, DesignProblem, simulate
from pbmva_exudyn.drivetrain.build import builder
from pbmva_exudyn.drivetrain.files.model_file import load_model
from pbmva_exudyn.absorbers.optimization import DEFAULT_BUDGET, optimize
from pbmva_exudyn.parallel import make_executor

_DESIGNS = [((25,), (600.0 + 10.0 * i,), (-1.8,)) for i in range(24)]


def _cpu(processes) -> float:
    """User + system CPU time of processes so far [s]."""
    return sum(sum(psutil.Process(p.pid).cpu_times()[:2]) for p in processes)


def serial_rate(problem):
    """``(evaluations per CPU second, share of exudyn's SolveSystem)`` one after the other."""
    solving = [0.0]
    run = builder.BuiltSystem._run

    def timed(self, *args):
        started = time.process_time()
        try:
            return run(self, *args)
        finally:
            solving[0] += time.process_time() - started

    simulate(problem, *_DESIGNS[0])
    builder.BuiltSystem._run = timed
    try:
        start = time.process_time()
        for d in _DESIGNS:
            simulate(problem, *d)
        cpu = time.process_time() - start
    finally:
        builder.BuiltSystem._run = run
    return len(_DESIGNS) / cpu, solving[0] / cpu


def pool_rate(problem, preload):
    """``(evaluations per CPU second of parent and workers, wall rate [1/s], CPU of a worker up to its
    first result [s])`` on a fresh forkserver and pool of 2."""
    # a fresh forkserver, or the preload of the last one would stay
    multiprocessing.forkserver._forkserver._stop()
    pool, _ = make_executor(2, preload)
    try:
        list(pool.map(simulate, [problem] * 2, *zip(*_DESIGNS[:2])))
        workers = list(pool._processes.values())
        first = _cpu(workers) / len(workers)
        start, cpu, wall = _cpu(workers), time.process_time(), time.perf_counter()
        list(pool.map(simulate, [problem] * len(_DESIGNS), *zip(*_DESIGNS)))
        cpu = _cpu(workers) - start + time.process_time() - cpu
        wall = time.perf_counter() - wall
    finally:
        pool.shutdown()
    return len(_DESIGNS) / cpu, len(_DESIGNS) / wall, first


def table(result):
    lines = [f"  {'orders':<12} {'ours [%]':>9} {'paper [%]':>10} {'start [%]':>10} {'evals':>6}  amplitudes [Nm]"]
    for c in result.configurations:
        lines.append(f"  {'+'.join(map(str, c.orders)):<12} {c.reduction_percent:9.2f} "
                     f"{PAPER_TABLE3.get(c.orders, float('nan')):10.2f} "
                     f"{c.starts['influence']['reduction_percent']:10.1f} {c.evaluations:6d}  "
                     + ", ".join(f"{a:.0f}" for a in c.design.amplitudes))
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budget", type=int, default=DEFAULT_BUDGET, help="evaluations per configuration")
    parser.add_argument("--skip-serial", action="store_true", help="no one-worker Table 3 run")
    args = parser.parse_args()
    model = load_model("models/wind_turbine.toml")

    problem = DesignProblem.from_model(model)
    serial, solving = serial_rate(problem)
    print(f"evaluations per CPU second: {serial:.1f} serial ({1e3 / serial:.1f} ms each, "
          f"{100 * solving:.0f} % in exudyn's solve)")
    for name, preload in (("without preload", ()), ("preloaded", WORKER_MODULES)):
        rate, wall, first = pool_rate(problem, preload)
        print(f"  2 workers, {name}: {rate:.1f} per CPU second (parent + workers), {wall:.1f} per second wall, "
              f"a worker's CPU up to its first result {first:.2f} s")

    runs = {}
    for workers in (() if args.skip_serial else (1,)) + (2,):
        load, cpu = os.getloadavg()[0], time.process_time()
        result = optimize(model, budget=args.budget, workers=workers, progress=False)
        cpu = time.process_time() - cpu
        runs[workers] = result
        print(f"\nTable 3, Nelder-Mead, budget {args.budget}, {workers} worker(s): {result.wall_time_s:.1f} s wall "
              f"(load average {load:.1f}), {cpu:.1f} s CPU in this process, "
              f"{result.simulations} simulations ({result.simulations / result.wall_time_s:.1f}/s)")
        print(table(result))
    if len(runs) == 2:
        same = [(c.design, c.cost) for c in runs[1].configurations] == [(c.design, c.cost)
                                                                       for c in runs[2].configurations]
        print(f"1 and 2 workers give the same designs: {same}")

    summary = {"scipy": runs[2]}
    for backend in ("scipy-de", "nomad"):
        summary[backend] = optimize(model, budget=args.budget, workers=2, backend=backend, progress=False)
        print(f"\nTable 3, {backend}, budget {args.budget}, 2 workers: {summary[backend].wall_time_s:.1f} s")
        print(table(summary[backend]))
    print(f"\nreduction [%] at budget {args.budget} per configuration:")
    print(f"  {'orders':<12}" + "".join(f"{b:>10}" for b in summary) + f"{'paper':>10}")
    for i, conf in enumerate(runs[2].configurations):
        print(f"  {'+'.join(map(str, conf.orders)):<12}"
              + "".join(f"{r.configurations[i].reduction_percent:10.2f}" for r in summary.values())
              + f"{PAPER_TABLE3.get(conf.orders, float('nan')):10.2f}")
    print("  wall time [s]" + "".join(f"{r.wall_time_s:10.1f}" for r in summary.values()))


if __name__ == "__main__":
    main()

"""Benchmark of the PBMVA optimization on the wind-turbine model (prints numbers, asserts nothing).

1. Evaluations per second: nominal-scenario runs one after the other, and through a
   process pool of 2.
2. Wall time of the full seven-configuration Table 3 at the default budget with 1 and 2
   workers (the two runs must give the same designs), reductions beside the paper's.
3. Reduction per backend (Nelder-Mead, differential evolution, NOMAD) at equal budget.

Run: ``python benchmarks/bench_optimization.py [--budget N] [--skip-serial]``.
"""

from __future__ import annotations

import argparse
import multiprocessing
import time
from concurrent.futures import ProcessPoolExecutor

from pbmva_exudyn.study.design_study import PAPER_TABLE3
from pbmva_exudyn.absorbers.design_problem import DesignProblem, simulate
from pbmva_exudyn.drivetrain.files.model_file import load_model
from pbmva_exudyn.absorbers.optimization import DEFAULT_BUDGET, optimize

_DESIGNS = [((25,), (600.0 + 10.0 * i,), (-1.8,)) for i in range(24)]


def evaluations_per_second(problem):
    start = time.perf_counter()
    for d in _DESIGNS:
        simulate(problem, *d)
    serial = len(_DESIGNS) / (time.perf_counter() - start)
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("forkserver")) as pool:
        list(pool.map(simulate, [problem] * 2, *zip(*_DESIGNS[:2])))  # start the workers
        start = time.perf_counter()
        list(pool.map(simulate, [problem] * len(_DESIGNS), *zip(*_DESIGNS)))
        parallel = len(_DESIGNS) / (time.perf_counter() - start)
    return serial, parallel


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

    serial, parallel = evaluations_per_second(DesignProblem.from_model(model))
    print(f"evaluations per second: {serial:.1f} serial, {parallel:.1f} with 2 workers")

    runs = {}
    for workers in (() if args.skip_serial else (1,)) + (2,):
        result = optimize(model, budget=args.budget, workers=workers, progress=False)
        runs[workers] = result
        print(f"\nTable 3, Nelder-Mead, budget {args.budget}, {workers} worker(s): {result.wall_time_s:.1f} s, "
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

"""Benchmark of studies on a dask LocalCluster against the process pool (prints numbers, asserts nothing).

Wall times (``time.perf_counter``) and CPU times: this process (the pool's manager threads, dask's
scheduler and client) and its child processes (the workers) together, through psutil. The CPU
times hold on a machine busy with other work, where the wall times of 2 workers do not. Every
executor is started and warmed (its workers have imported the package) before it is timed; the
start-up is shown apart.

1. Start-up: a process pool of 2 (forkserver) and a LocalCluster of 2 workers, until both run.
2. Per-task overhead: a trivial task, 400 submitted at once (per task) and 100 one after the
   other (round trip), on the pool and on dask; dask's extra cost per task. Best of ``--repeat``.
3. Evaluations per second: one batch of nominal-scenario runs, in this process (the baseline)
   and on the pool and dask with 1 and 2 workers, as ratios to the baseline. Best of ``--repeat``.
4. A design study (orders 25 and 50, one optimizer thread each) and a map-objective study
   (2 x 2 speed-torque grid, every point a task) with 1 and 2 workers on each: wall time,
   simulations per second, and whether every run gives the same designs.

Run: ``python benchmarks/bench_cluster.py [--budget N] [--batch N] [--repeat N]`` (1-3 minutes).
"""

from __future__ import annotations

import argparse
import contextlib
import multiprocessing
import operator
import os
import time
from concurrent.futures import ProcessPoolExecutor, wait

import psutil

from pbmva_exudyn.absorbers.design_problem import DesignProblem, simulate
from pbmva_exudyn.absorbers.map_design import map_problem
from pbmva_exudyn.absorbers.optimization import optimize
from pbmva_exudyn.cluster import dask_client, dask_executor
from pbmva_exudyn.drivetrain.files.model_file import load_model


@contextlib.contextmanager
def executors(kind, workers, problem):
    """A started pool or dask executor of ``workers``, warmed by one evaluation a worker; its start-up [s]."""
    started = time.perf_counter()
    if kind == "pool":
        with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("forkserver")) as pool:
            wait([pool.submit(simulate, problem, (), (), ()) for _ in range(workers)])
            yield pool, time.perf_counter() - started
        return
    with dask_client(workers) as client:
        pool = dask_executor(client)
        wait([pool.submit(simulate, problem, (), (), ()) for _ in range(workers)])
        yield pool, time.perf_counter() - started


def cpu_seconds() -> tuple:
    """``(all, own)``: CPU time of this process and its children alive now, and of this process alone,
    user and system [s]."""
    own = psutil.Process()
    total = 0.0
    for process in (own, *own.children(recursive=True)):
        with contextlib.suppress(psutil.NoSuchProcess):
            times = process.cpu_times()
            total += times.user + times.system
    times = own.cpu_times()
    return total, times.user + times.system


def best_time(function, repeat=1):
    """``(wall, cpu, own cpu)``: the shortest wall time, CPU time and CPU time of this process of
    ``repeat`` calls of ``function()`` [s]."""
    best = [float("inf")] * 3
    for _ in range(repeat):
        cpu, started = cpu_seconds(), time.perf_counter()
        function()
        wall, after = time.perf_counter() - started, cpu_seconds()
        best = [min(b, t) for b, t in zip(best, (wall, after[0] - cpu[0], after[1] - cpu[1]))]
    return best


def overhead(pool, repeat, batch=400, trips=100):
    """``(wall, cpu, own cpu)`` per task of a trivial task in a batch and per round trip [s]."""
    per_task = best_time(lambda: wait([pool.submit(operator.neg, i) for i in range(batch)]), repeat)
    trip = best_time(lambda: [pool.submit(operator.neg, i).result() for i in range(trips)], repeat)
    return [t / batch for t in per_task], [t / trips for t in trip]


def batch_rate(pool, problem, designs, repeat):
    """Evaluations per wall second and per CPU second of ``designs`` on ``pool`` (None: here) [1/s]."""
    def run():
        if pool is None:
            for d in designs:
                simulate(problem, *d)
        else:
            wait([pool.submit(simulate, problem, *d) for d in designs])

    return [len(designs) / t for t in best_time(run, repeat)[:2]]


def designs_of(result):
    return [(c.orders, c.design.amplitudes, c.design.phases, c.cost) for c in result.configurations]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budget", type=int, default=20, help="evaluations per configuration of the studies")
    parser.add_argument("--batch", type=int, default=24, help="evaluations of the batch of section 3")
    parser.add_argument("--repeat", type=int, default=3, help="best of this many of sections 2 and 3")
    args = parser.parse_args()
    model = load_model("models/wind_turbine.toml")
    problem = DesignProblem.from_model(model)
    designs = [((25,), (600.0 + 10.0 * i,), (-1.8,)) for i in range(args.batch)]
    print(f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f} at the start")

    baseline = batch_rate(None, problem, designs, args.repeat)
    print(f"\nin this process: {baseline[0]:.2f} evaluations per wall second, {baseline[1]:.2f} per CPU second "
          "(the baseline)")
    runs, rates, costs = {}, {}, {}
    for kind in ("pool", "dask"):
        for workers in (1, 2):
            with executors(kind, workers, problem) as (pool, startup):
                rates[kind, workers] = batch_rate(pool, problem, designs, args.repeat)
                if workers == 2:
                    costs[kind] = overhead(pool, args.repeat)
                    print(f"{kind}: start-up of 2 workers {startup:.2f} s")
                out = {}

                def design_study():
                    out["design"] = optimize(model, combinations="25;50", budget=args.budget, workers=pool,
                                             progress=False)

                def map_study():
                    grid = map_problem(model, "0.5,1.0", "0.5,1.0", workers=pool)
                    out["map"] = optimize(model, combinations="25", budget=args.budget // 2, problem=grid,
                                          workers=pool, progress=False)

                times = best_time(design_study), best_time(map_study)
                runs[kind, workers] = (out["design"], out["map"], times)

    print("\ntrivial task, 2 workers: per task in a batch of 400 [us]    per round trip [ms]")
    print(f"  {'':<12} {'wall':>8} {'CPU':>8} {'CPU here':>9}   {'wall':>8} {'CPU':>8} {'CPU here':>9}")
    costs["dask - pool"] = [[d - p for d, p in zip(*pair)] for pair in zip(costs["dask"], costs["pool"])]
    for kind, (batch, trip) in costs.items():
        print(f"  {kind:<12} " + " ".join(f"{t * 1e6:8.0f}" for t in batch[:2]) + f" {batch[2] * 1e6:9.0f}   "
              + " ".join(f"{t * 1e3:8.2f}" for t in trip[:2]) + f" {trip[2] * 1e3:9.2f}")
    print(f"  (CPU here: the manager threads, dask's scheduler and client; its inverse, "
          f"{1 / costs['dask'][0][2]:.0f} tasks/s, bounds what any number of dask workers can take)")

    print(f"\nbatch of {args.batch} evaluations: per wall second, per CPU second [1/s] "
          f"(ratios to the baseline {baseline[0]:.2f}, {baseline[1]:.2f}):")
    for (kind, workers), (wall, cpu) in rates.items():
        print(f"  {kind:<6} {workers} worker(s): {wall:6.2f} ({wall / baseline[0]:.2f}x)   "
              f"{cpu:6.2f} ({cpu / baseline[1]:.2f}x)")

    print(f"\nstudies, budget {args.budget} (design: orders 25 and 50; map: order 25 on 4 points, budget "
          f"{args.budget // 2}; simulations per wall and per CPU second, the map's point runs):")
    for (kind, workers), (study, on_map, ((wall, cpu, _), (map_wall, map_cpu, _))) in runs.items():
        points = on_map.simulations * 4
        print(f"  {kind:<6} {workers} worker(s): design {wall:6.2f} s wall, {study.simulations / wall:5.2f}/s, "
              f"{study.simulations / cpu:5.2f}/CPU s;  map {map_wall:6.2f} s, {points / map_wall:5.2f}/s, "
              f"{points / map_cpu:5.2f}/CPU s")
    reference = runs["pool", 1]
    same = all(designs_of(s) == designs_of(reference[0]) and designs_of(m) == designs_of(reference[1])
               for s, m, _ in runs.values())
    print(f"every run gives the same designs: {same}; load average {os.getloadavg()[0]:.2f} at the end")


if __name__ == "__main__":
    main()

"""The map study: the single-point PBMVA against map designs, the load-scheduled PBMVA and the TMD
over speed x torque, and its ``pbmva reproduce`` section.

:func:`compare_map_designs` designs, on one grid of fractions of the nominal point, the map
PBMVAs (``weighted`` over a load spectrum, ``minimax``, and ``weighted`` under the never-worse
constraint; :mod:`~pbmva_exudyn.absorbers.map_design`) and the scheduled PBMVA (one design
per torque row at nominal speed, :func:`~pbmva_exudyn.absorbers.map_design.design_schedule`),
then simulates every design and the TMD on every point. Each map design starts from the
single-point design and the map designs before it, and each level of the schedule from all of
them: a budget-limited search may stop early, but no design ends worse on its own objective
than a design it could start from. :func:`evaluation_rate` measures what one map evaluation costs.

Example
-------
>>> summary_row({"nominal_reduction_percent": 60.0, "weighted_reduction_percent": 20.0,
...              "worst_change_percent": 5.0, "points_worse": 2}, 64.0)[:3]
['60.0', '94', '4.0']
"""

from __future__ import annotations

import dataclasses
import importlib.resources
import os
import time
from dataclasses import dataclass, field

import numpy as np

from ..absorbers.designs import PbmvaDesign, save_absorber, tmd_for_model
from ..absorbers.design_problem import simulate
from ..absorbers.evaluation_log import EvaluationLog, Evaluator
from ..absorbers.load_spectrum import read_load_spectrum, wind_load_spectrum
from ..absorbers.map_design import design_schedule, map_problem, point_tasks
from ..absorbers.optimization import optimize
from ..analysis.figures import plot_speed_torque_map
from ..analysis.sweeps import Sweep
from ..files import write_json
from ..parallel import make_executor, map_tasks
from . import comparison_setup as setup

LOAD_SPECTRUM = importlib.resources.files("pbmva_exudyn.models") / "wind_turbine_load_spectrum.json"
"""The shipped load spectrum (models/, docs/load_spectrum.md): its grid is :data:`FULL`'s."""

FULL = {"speed_fractions": (0.5, 0.625, 0.75, 0.875, 1.0), "torque_fractions": (0.25, 0.5, 0.75, 1.0),
        "budget": 60, "rate_evaluations": 4}
"""Grid and budgets of the full study: 20 points, 60 evaluations per map design and per torque level."""

QUICK = {"speed_fractions": (0.5, 0.75, 1.0), "torque_fractions": (0.25, 0.5, 1.0), "budget": 16,
         "rate_evaluations": 2}
"""Grid and budgets of ``pbmva reproduce --quick``: 9 points."""

MAP_DESIGNS = {"map_weighted": ("weighted", False), "map_never_worse": ("weighted", True),
               "map_minimax": ("minimax", False)}
"""Name -> (objective, never_worse) of the map designs, in the order they are designed."""

SYSTEMS = ("original", "single_point", *MAP_DESIGNS, "scheduled", "tmd")
"""The systems of the comparison, in report order."""


@dataclass
class MapComparison:
    """Every system of the study simulated on every point of one map.

    Attributes
    ----------
    problem : MapProblem
        Grid, weights (the load spectrum), originals.
    designs : dict
        Name -> design (PbmvaDesign, ScheduledPbmva, TmdDesign; None for the original).
    records : dict
        Name -> the combined record of the design on the map (:meth:`MapProblem.combine`).
    optimizations : dict
        Name -> OptimizationResult of the map designs, and ``"scheduled"`` -> the level results.
    timings : dict
        Wall times [s].
    """

    problem: object
    designs: dict
    records: dict
    optimizations: dict = field(default_factory=dict)
    timings: dict = field(default_factory=dict)

    def ratios(self, name: str) -> np.ndarray:
        """p2p over the original's, torque rows x speed columns [-]."""
        p = self.problem
        return self.problem.ratios(self.records[name]).reshape(len(p.torque_fractions), len(p.speed_fractions))

    def summary(self, name: str) -> dict:
        """``nominal_reduction_percent`` (at the point nearest nominal), ``weighted_reduction_percent``
        (``100 (1 - sum w r)`` over the load spectrum), ``worst_change_percent``, ``points_worse``."""
        r = self.ratios(name).ravel()
        return {"nominal_reduction_percent": float(100.0 * (1.0 - r[self.problem.nominal_index])),
                "weighted_reduction_percent": float(100.0 * (1.0 - np.dot(self.problem.weights, r))),
                "worst_change_percent": float(100.0 * (r.max() - 1.0)), "points_worse": int(np.sum(r > 1.0))}

    def sweep(self) -> Sweep:
        """The maps as a :class:`~pbmva_exudyn.analysis.sweeps.Sweep` (for its figures)."""
        p, op = self.problem, self.problem.points[self.problem.nominal_index].operating_point
        n = len(p.speed_fractions)
        points = {name: [[{"contact_force_p2p_N": rec["points"][i * n + j]["metrics"]["contact_force_p2p_N"]}
                          for j in range(n)] for i in range(len(p.torque_fractions))]
                  for name, rec in self.records.items()}
        speed = op.speed / p.speed_fractions[p.nominal_index % n]
        torque = op.load_torque / p.torque_fractions[p.nominal_index // n]
        return Sweep(p.speed_fractions, p.torque_fractions, speed, torque, points)


def spectrum_weights(speed_fractions, torque_fractions, path=LOAD_SPECTRUM) -> tuple:
    """``(shares [torque][speed], source)``: the file's on its own grid, else derived anew from its derivation."""
    spectrum = read_load_spectrum(path)
    if (tuple(speed_fractions), tuple(torque_fractions)) == (spectrum.speed_fractions, spectrum.torque_fractions):
        return np.asarray(spectrum.shares), spectrum.source
    return (wind_load_spectrum(speed_fractions, torque_fractions, **spectrum.derivation),
            f"{spectrum.source} (derived anew for this grid)")


def compare_map_designs(model, single: PbmvaDesign, speed_fractions, torque_fractions, weights=None, *,
                        budget: int = FULL["budget"], workers=1, progress: bool = False, seed: int = 0,
                        backend: str = "scipy") -> MapComparison:
    """Design the map PBMVAs and the scheduled PBMVA and simulate every system on the map.

    Parameters
    ----------
    model : Model
    single : PbmvaDesign
        The single-point design; its orders are the configuration of every other PBMVA.
    speed_fractions, torque_fractions : sequence of float
        The grid, of the nominal point [-].
    weights : table or LoadSpectrum, optional
        ``[torque][speed]`` shares of the ``weighted`` objective and mean (default uniform).
    budget : int
        Evaluations per map design and per torque level of the schedule [-].
    workers : int or concurrent.futures.Executor
        One pool serves the whole study.
    progress : bool
    seed : int
    backend : str

    Returns
    -------
    MapComparison
    """
    timings = {}
    executor, own = make_executor(workers)
    pool = executor or 1
    try:
        t0 = time.perf_counter()
        base = map_problem(model, speed_fractions, torque_fractions, weights, orders=single.orders,
                           include_rotor_inertia=single.include_rotor_inertia, workers=pool)
        timings["map_setup_s"] = time.perf_counter() - t0
        designs = {"original": None, "single_point": single}
        optimizations = {}
        for name, (objective, never_worse) in MAP_DESIGNS.items():
            t0 = time.perf_counter()
            problem = dataclasses.replace(base, objective=objective, never_worse=never_worse)
            result = optimize(model, combinations=[single.orders], budget=budget, workers=pool, problem=problem,
                              given_starts=tuple(d for d in designs.values() if d is not None), progress=progress,
                              seed=seed, backend=backend)
            designs[name], optimizations[name] = result.best.design, result
            timings[f"{name}_s"] = time.perf_counter() - t0
        t0 = time.perf_counter()
        designs["scheduled"], optimizations["scheduled"] = design_schedule(
            model, base.torque_fractions, single.orders,
            given_starts=tuple(d for d in designs.values() if d is not None), workers=pool, budget=budget,
            progress=progress, seed=seed, backend=backend,
            include_rotor_inertia=single.include_rotor_inertia)
        timings["scheduled_s"] = time.perf_counter() - t0
        designs["tmd"] = tmd_for_model(model)
        t0 = time.perf_counter()
        tasks = {name: point_tasks(base, d) for name, d in designs.items()}
        done = map_tasks(simulate, [t for name in designs for t in tasks[name]], pool, progress, "map")
        records, k = {}, 0
        for name in designs:
            records[name] = base.combine(done[k:k + len(tasks[name])])
            k += len(tasks[name])
        timings["evaluation_s"] = time.perf_counter() - t0
    finally:
        if own:
            executor.shutdown(wait=True, cancel_futures=True)
    return MapComparison(base, designs, records, optimizations, timings)


def evaluation_rate(problem, design: PbmvaDesign, workers, evaluations: int = 4) -> dict:
    """Map evaluations per second, one after the other as Nelder-Mead asks for them.

    Each evaluation simulates ``design`` with a slightly changed first amplitude on every point
    (so none is a cache hit), through the optimizer's :class:`Evaluator`; the pool is started
    and warmed up (every worker imports and builds once) before the clock runs.

    Returns
    -------
    dict
        ``workers``, ``evaluations``, ``points``, ``wall_time_s``, ``evaluations_per_s``,
        ``simulations_per_s`` and ``load_average`` (the machine's 1-minute load average before the
        clock ran: other processes on the cores slow the parallel run most).
    """
    executor, own = make_executor(workers)
    try:
        evaluator = Evaluator(problem, EvaluationLog(None, problem.fingerprint), executor)

        def changed(k):
            return design.orders, (design.amplitudes[0] * (1.0 + 1e-3 * k), *design.amplitudes[1:]), design.phases

        evaluator.evaluate([changed(0)])
        load = os.getloadavg()[0]
        t0 = time.perf_counter()
        for k in range(1, evaluations + 1):
            evaluator.evaluate([changed(k)])
        wall = time.perf_counter() - t0
    finally:
        if own:
            executor.shutdown(wait=True, cancel_futures=True)
    n = len(problem.points)
    return {"workers": workers if isinstance(workers, int) else type(workers).__name__, "evaluations": evaluations,
            "points": n, "wall_time_s": wall, "evaluations_per_s": evaluations / wall,
            "simulations_per_s": evaluations * n / wall, "load_average": load}


def summary_row(summary: dict, single_nominal: float) -> list:
    """Report cells: nominal reduction [%], its share of the single-point design's [%], what it gives
    up against that [percentage points], weighted reduction [%], worst change [%], points above the original."""
    nominal = summary["nominal_reduction_percent"]
    share = 100.0 * nominal / single_nominal if single_nominal else float("nan")
    return [f"{nominal:.1f}", f"{share:.0f}", f"{single_nominal - nominal:.1f}",
            f"{summary['weighted_reduction_percent']:.1f}", f"{summary['worst_change_percent']:+.1f}",
            str(summary["points_worse"])]


def findings(cmp: MapComparison, summaries: dict) -> str:
    """The report's sentences on what each design gains and gives up, from the numbers."""
    p = cmp.problem
    single = summaries["single_point"]
    text = (f"The single-point design is above the original at {single['points_worse']} of {len(p.points)} "
            f"points (worst {single['worst_change_percent']:+.1f} %); over the load spectrum it changes the p2p by "
            f"{-single['weighted_reduction_percent']:+.1f} %.")
    best = max(summaries, key=lambda n: summaries[n]["weighted_reduction_percent"])
    text += (f" Over the load spectrum {best} does best ({summaries[best]['weighted_reduction_percent']:.1f} % "
             "lower on the time-weighted mean).")
    never = summaries["map_never_worse"]
    if never["points_worse"] == 0:
        text += (f" The never-worse design is nowhere above the original and keeps "
                 f"{100 * never['nominal_reduction_percent'] / single['nominal_reduction_percent']:.0f} % of the "
                 "single-point design's reduction at the nominal point.")
    ratios = cmp.ratios("scheduled")
    slowest, fastest = int(np.argmin(p.speed_fractions)), int(np.argmax(p.speed_fractions))
    at_nominal, at_slowest = ratios[:, fastest].max(), ratios[:, slowest].max()
    text += (" The scheduled design, each level optimized at nominal speed, "
             + (f"lowers the p2p at nominal speed by at least {100 * (1 - at_nominal):.1f} % at every torque"
                if at_nominal < 1 else f"changes the p2p at nominal speed by up to {100 * (at_nominal - 1):+.1f} %")
             + f"; at {100 * p.speed_fractions[slowest]:g} % speed its worst change is "
             f"{100 * (at_slowest - 1):+.1f} %" + (": following the load does not follow the speed." if at_slowest > 1
                                                 else "."))
    return text


def _single_design(ctx, model) -> PbmvaDesign:
    springs = setup.pbmva_springs(ctx, model)
    return PbmvaDesign.from_model(model, [s.pole_pairs for s in springs], [s.amplitude for s in springs],
                                  [s.phase for s in springs])


def section_map_design(ctx):
    """Absorber design over the operating map: single-point vs map designs vs scheduled vs TMD."""
    model = ctx.models[setup.MODEL]
    plan = QUICK if ctx.quick else FULL
    speeds, torques = plan["speed_fractions"], plan["torque_fractions"]
    shares, source = spectrum_weights(speeds, torques)
    t0 = time.perf_counter()
    single = _single_design(ctx, model)
    cmp = compare_map_designs(model, single, speeds, torques, shares, budget=plan["budget"],
                              workers=setup.workers(ctx), progress=ctx.progress)
    wall = time.perf_counter() - t0
    rates = [evaluation_rate(cmp.problem, single, w, plan["rate_evaluations"]) for w in (1, 2)]
    summaries = {name: cmp.summary(name) for name in SYSTEMS if name != "original"}
    schedule = cmp.designs["scheduled"]
    for name in ("single_point", *MAP_DESIGNS, "scheduled"):
        save_absorber(cmp.designs[name], ctx.path(f"{name}_absorber.json"), source={"model": model.name,
                      "study": "map design", **summaries[name]})
    plot_speed_torque_map(cmp.sweep(), ctx.path("fig_map_designs"), shaft=model.operating_point.drive_shaft,
                          columns=3)
    write_json(ctx.path("map_design.json"), {
        "model": model.name, "speed_fractions": list(speeds), "torque_fractions": list(torques),
        "weights": np.asarray(shares).tolist(), "weights_source": source, "budget": plan["budget"],
        "summary": summaries, "change_percent": {n: (100.0 * (cmp.ratios(n) - 1.0)).tolist() for n in summaries},
        "schedule": schedule.table(), "timings_s": {**cmp.timings, "section_s": wall}, "evaluation_rates": rates,
        "step_check": cmp.problem.step_check})
    _report(ctx, cmp, summaries, rates, wall, plan, source)


def _report(ctx, cmp, summaries, rates, wall, plan, source):
    p = cmp.problem
    single_nominal = summaries["single_point"]["nominal_reduction_percent"]
    ctx.report.heading("Absorber design over the operating map")
    ctx.report.paragraph(
        f"Grid: {len(p.speed_fractions)} speeds ({', '.join(f'{100 * s:g}' for s in p.speed_fractions)} % of "
        "nominal) x "
        f"{len(p.torque_fractions)} torques ({', '.join(f'{100 * t:g}' for t in p.torque_fractions)} %), every "
        f"point with its step checked. Weights: {source}. Every PBMVA has the single-point design's orders "
        f"({'+'.join(map(str, cmp.designs['single_point'].orders))}) and starts from it and from the map designs "
        f"before it (weighted, never-worse, minimax, then the schedule's levels); budget {plan['budget']} "
        f"evaluations per map design (one evaluation: {len(p.points)} simulations) and per torque level of the "
        f"schedule. Wall time {wall:.0f} s. Nominal reduction: 100 (1 - p2p / p2p_original) at "
        f"{100 * p.speed_fractions[p.nominal_index % len(p.speed_fractions)]:g} % speed and torque; weighted "
        "reduction: 100 (1 - sum of share x p2p / p2p_original); worst change: the largest p2p / p2p_original - 1.")
    header = ["design", "nominal reduction [%]", "of the single-point's [%]", "given up [points]",
              "weighted reduction [%]", "worst change [%]", "points above the original"]
    ctx.report.table(header, [[name, *summary_row(s, single_nominal)] for name, s in summaries.items()])
    ctx.report.paragraph(findings(cmp, summaries))
    schedule = cmp.designs["scheduled"]
    orders = schedule.orders
    ctx.report.paragraph("Load-scheduled PBMVA, A_n(T) [Nm] and phi_n(T) [rad] per torque level (designed at "
                         "nominal speed; linear in between):")
    ctx.report.table(["torque [Nm]", *[f"A_{n} [Nm]" for n in orders], *[f"phi_{n} [rad]" for n in orders]],
                     [[f"{row['torque_Nm']:.0f}", *[f"{a:.0f}" for a in row["amplitudes_Nm"]],
                       *[f"{f:.3f}" for f in row["phases_rad"]]] for row in schedule.table()])
    ctx.report.paragraph(f"Cost of one map evaluation ({len(p.points)} simulations), one evaluation after the "
                         "other as Nelder-Mead asks for them, the pool started and warmed up beforehand:")
    ctx.report.table(["workers", "map evaluations per s", "simulations per s", "load average (1 min)"],
                     [[str(r["workers"]), f"{r['evaluations_per_s']:.2f}", f"{r['simulations_per_s']:.1f}",
                       f"{r['load_average']:.1f}"] for r in rates])
    setup.figure(ctx, "fig_map_designs.png", "Contact-force p2p of the original [kN] and each design's change "
                 "against it [%] over speed and torque, all changes on one colour scale that the bulk of the cells "
                 "sets (far-out cells outlined, at the scale's end colour)")


SECTIONS = [section_map_design]
"""The sections in report order."""

"""``pbmva optimize --objective weighted|minimax``: one PBMVA designed over a speed x torque map,
and ``--schedule``: a load-scheduled PBMVA over the torque levels; their files in ``--out``.

The command composes :func:`~pbmva_exudyn.absorbers.map_design.map_problem` (or
:func:`~pbmva_exudyn.absorbers.map_design.design_schedule`) with the optimizer and writes
``best_absorber.json``, ``map.json`` (every point's p2p change against the original), ``table.md``
and the map figure. The evaluation log ``evaluations.jsonl`` resumes like the single-point
study's.

Example
-------
>>> from pbmva_exudyn.drivetrain.files.model_file import load_model
>>> table = run_map_design(load_model("wind_turbine"), "map-out", "0.75,1.0", "0.5,1.0",
...                        budget=10)  # doctest: +SKIP
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..absorbers.designs import save_absorber
from ..absorbers.design_problem import simulate
from ..absorbers.load_spectrum import check_map_options
from ..absorbers.map_design import design_schedule, map_problem, point_tasks
from ..absorbers.optimization import optimize
from ..analysis.figures import plot_speed_torque_map
from ..files import folder_lock, write_atomic, write_json
from ..parallel import make_executor, map_tasks
from .design_study import LOG_NAME, refuse_earlier_output
from .map_study import MapComparison


def run_map_design(model, out_dir, speeds, torques, weights=None, *, objective: str = "weighted",
                   never_worse: bool = False, schedule: bool = False, orders=None, budget: int | None = None,
                   workers=1, resume: bool = False, overwrite: bool = True, progress: bool = True, seed: int = 0,
                   backend: str = "scipy") -> dict:
    """Design a PBMVA over a map (or a load schedule) and write its files into ``out_dir``.

    Parameters
    ----------
    model : Model
    out_dir : str or Path
        Held by a lock file while the study runs.
    speeds, torques : str or sequence of float
        Fractions of the nominal speed and torque [-] (``--speeds``, ``--torques``).
    weights : str or Path, optional
        A load-spectrum file of this grid (``--weights``); uniform without it.
    objective : {"weighted", "minimax"}
    never_worse : bool
        No point above its original (``--never-worse``).
    schedule : bool
        A load-scheduled PBMVA instead: one design per torque level at nominal speed.
    orders : sequence of int, optional
        The one configuration designed (default: the model's ``[absorber]`` orders).
    budget, workers, resume, overwrite, progress, seed, backend
        As :func:`~pbmva_exudyn.study.design_study.run_design_study`.

    Returns
    -------
    dict
        What ``map.json`` holds: grid, weights, objective and, per system (``original`` and the design),
        the p2p change against the original at every point [%] and the summary of
        :meth:`~pbmva_exudyn.study.map_study.MapComparison.summary`.

    Raises
    ------
    ValueError
        One line naming the option and value (grid, weights, objective), before anything is simulated.
    """
    speeds, torques, shares, source = check_map_options(speeds, torques, weights, objective)
    orders = tuple(model.absorber.orders if orders is None else orders)
    workers = (os.cpu_count() or 1) if workers is None else workers
    out = Path(out_dir)
    with folder_lock(out):
        refuse_earlier_output(out, resume, overwrite)
        executor, own = make_executor(workers)
        pool = executor or 1
        try:
            problem = map_problem(model, speeds, torques, np.reshape(shares, (len(torques), len(speeds))),
                                  objective=objective, never_worse=never_worse, orders=orders, workers=pool)
            options = dict(budget=budget, workers=pool, progress=progress, seed=seed, backend=backend)
            if schedule:
                design, _ = design_schedule(model, torques, orders, **options)
            else:
                design = optimize(model, combinations=[orders], problem=problem, log_path=out / LOG_NAME,
                                  resume=resume, **options).best.design
            designs = {"original": None, "design": design}
            tasks = {name: point_tasks(problem, d) for name, d in designs.items()}
            done = map_tasks(simulate, [t for name in designs for t in tasks[name]], pool, progress, "map")
        finally:
            if own:
                executor.shutdown(wait=True, cancel_futures=True)
        n = len(problem.points)
        records = {name: problem.combine(done[k * n:(k + 1) * n]) for k, name in enumerate(designs)}
        comparison = MapComparison(problem, designs, records)
        summary = comparison.summary("design")
        data = {"model": model.name, "kind": "scheduled" if schedule else f"map {objective}"
                + (" never-worse" if never_worse else ""), "speed_fractions": list(speeds),
                "torque_fractions": list(torques), "weights": np.reshape(shares, (len(torques), len(speeds))).tolist(),
                "weights_source": source, "orders": list(orders), "summary": summary,
                "change_percent": (100.0 * (comparison.ratios("design") - 1.0)).tolist()}
        if schedule:
            data["schedule"] = design.table()
        save_absorber(design, out / "best_absorber.json", source={"model": model.name, **summary})
        write_json(out / "map.json", data)
        plot_speed_torque_map(comparison.sweep(), out / "map.png",
                              shaft=model.operating_point.drive_shaft)
        write_atomic(out / "table.md", lambda tmp: Path(tmp).write_text(table_markdown(data)))
    return data


def table_markdown(data: dict) -> str:
    """The summary and the map of p2p changes as Markdown (``table.md``)."""
    s = data["summary"]
    lines = [f"{data['kind']} PBMVA, {data['model']}, orders {'+'.join(map(str, data['orders']))}, weights "
             f"{data['weights_source']}: nominal reduction {s['nominal_reduction_percent']:.1f} %, weighted "
             f"reduction {s['weighted_reduction_percent']:.1f} %, worst change {s['worst_change_percent']:+.1f} %, "
             f"{s['points_worse']} points above the original.", "",
             "| torque \\ speed | " + " | ".join(f"{100 * v:g} %" for v in data["speed_fractions"]) + " |",
             "|---|" + "---|" * len(data["speed_fractions"])]
    for t, row in zip(data["torque_fractions"], data["change_percent"]):
        lines.append(f"| {100 * t:g} % | " + " | ".join(f"{v:+.1f} %" for v in row) + " |")
    if "schedule" in data:
        lines += ["", "| torque [Nm] | amplitudes [Nm] | phases [rad] |", "|---|---|---|"]
        lines += [f"| {r['torque_Nm']:.0f} | {', '.join(f'{a:.0f}' for a in r['amplitudes_Nm'])} | "
                  f"{', '.join(f'{p:.3f}' for p in r['phases_rad'])} |" for r in data["schedule"]]
    return "\n".join(lines) + "\n"

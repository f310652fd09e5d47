"""PBMVA designs that hold when the mesh damping is uncertain: the sensitivity of a design to the damping
ratio, and designs over several damping scales.

The paper found the damping critical for the optimal design. :func:`damping_sensitivity` redesigns at
each of several scales of every mesh's damping ratio and evaluates the nominal design there: how much
of its reduction survives a damping other than the one it was designed for. :func:`robust_design` makes
one design over the given scales with the map machinery
(:func:`~pbmva_exudyn.absorbers.map_design.map_problem` with ``damping_scales``): the objective
``minimax`` (the worst scale) or ``weighted`` (their mean) over the scales, and over an operating map
too when one is given. It starts from the single-damping design, so its worst case over the scales is
never above that design's.

Example
-------
>>> [round(r["robust_reduction_percent"], 6) for r in scale_rows([0.9, 0.8], [0.95, 0.7], (0.5, 1.0))]
[5.0, 30.0]
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..design_options import model_orders
from ..design_problem import COSTS, simulate
from ..load_spectrum import check_grid
from ..map_design import MapProblem, map_problem, point_tasks
from ..optimization import optimize, reduction
from ...drivetrain.plant.damping_models import damping_ratio, scale_mesh_damping
from ...drivetrain.plant.plant import resolve
from ...parallel import map_tasks

SENSITIVITY_SCALES = (0.25, 0.5, 1.0, 2.0, 4.0)
"""Scales of the mesh damping ratio of a sensitivity study by default [-]."""


def scaled_model(model, scale: float):
    """The model with every mesh's damping ratio times ``scale`` [-]."""
    return dataclasses.replace(model, drivetrain=scale_mesh_damping(model.drivetrain, scale))


def damping_sensitivity(model, scales=SENSITIVITY_SCALES, orders=None, *, budget: int = 40, workers=1,
                        progress: bool = False, seed: int = 0) -> list:
    """The optimal design and its reduction against the mesh damping ratio.

    At every scale of the model's mesh damping ratios the configuration ``orders`` is designed again
    (started from the nominal design, scale 1), and the nominal design is simulated there.

    Parameters
    ----------
    model : Model
    scales : sequence of float
        Factors on every mesh's damping ratio [-]; 1 is added when missing.
    orders : sequence of int, optional
        The configuration (default: the model's candidate orders together).
    budget : int
        Evaluations per design [-].
    workers, progress, seed
        As :func:`~pbmva_exudyn.absorbers.optimization.optimize`.

    Returns
    -------
    list of dict
        One row per scale (ascending): ``damping_scale``, ``damping_ratio`` (of the cost mesh),
        ``original_p2p_N``, ``amplitudes_Nm``, ``phases_rad``, ``magnet_mass_kg`` of the design made
        there, its ``reduction_percent``, and ``nominal_design_reduction_percent``, the nominal
        design's reduction at that damping.
    """
    scales = sorted(set(float(s) for s in scales) | {1.0})
    conf = tuple(model_orders(model) if orders is None else orders)
    options = dict(combinations=[conf], budget=budget, workers=workers, progress=progress, seed=seed)
    nominal = optimize(model, **options).best.design
    rows = []
    for s in scales:
        result = optimize(scaled_model(model, s), given_starts=(nominal,), **options)
        problem, best = result.problem, result.best
        metric = problem.metric("contact_force_p2p")
        at_nominal = problem.combine([simulate(problem, nominal.orders, nominal.amplitudes, nominal.phases)])
        mesh = resolve(problem.plant).mesh(problem.cost_mesh)
        rows.append({"damping_scale": s, "damping_ratio": damping_ratio(mesh),
                     "original_p2p_N": result.original_metrics[COSTS["contact_force_p2p"]],
                     "amplitudes_Nm": list(best.design.amplitudes), "phases_rad": list(best.design.phases),
                     "magnet_mass_kg": best.design.magnet_mass, "reduction_percent": best.reduction_percent,
                     "nominal_design_reduction_percent": reduction(at_nominal["metrics"][metric],
                                                                   result.original_cost)})
    return rows


def plot_sensitivity(rows, path, title: str = ""):
    """Reduction against the damping scale: the design made at each damping and the nominal design."""
    from ...drivetrain.results.plots import _figure, save_figure

    fig, ax = _figure()
    scales = [r["damping_scale"] for r in rows]
    ax.semilogx(scales, [r["reduction_percent"] for r in rows], "o-", label="designed at that damping")
    ax.semilogx(scales, [r["nominal_design_reduction_percent"] for r in rows], "s--",
                label="nominal design (scale 1)")
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_xlabel("mesh damping ratio / the model's [-]")
    ax.set_ylabel("contact-force p2p reduction [%]")
    ax.set_title(title)
    ax.legend()
    return save_figure(fig, path)


@dataclass
class RobustDesign:
    """A design over damping scales beside the single-damping design it started from.

    Attributes
    ----------
    problem : MapProblem
        The points (damping scales x torques x speeds) and the objective.
    single, robust : PbmvaDesign
    single_ratios, robust_ratios : numpy.ndarray
        ``p2p / p2p_original`` at every point of ``problem`` [-].
    """

    problem: MapProblem
    single: object
    robust: object
    single_ratios: np.ndarray
    robust_ratios: np.ndarray

    def per_scale(self, ratios) -> np.ndarray:
        """The objective of ``ratios`` at each damping scale over its map points [-]."""
        p = self.problem
        n = len(p.speed_fractions) * len(p.torque_fractions)
        weights = np.reshape(p.weights, (len(p.damping_scales), n))
        r = np.reshape(ratios, (len(p.damping_scales), n))
        if p.objective == "minimax":
            return r.max(axis=1)
        return (weights * r).sum(axis=1) / weights.sum(axis=1)

    def rows(self) -> list:
        """Per damping scale the single and the robust design's reduction [%] (:func:`scale_rows`)."""
        return scale_rows(self.per_scale(self.single_ratios), self.per_scale(self.robust_ratios),
                          self.problem.damping_scales)


def scale_rows(single, robust, scales) -> list:
    """Rows ``damping_scale``, ``single_reduction_percent``, ``robust_reduction_percent`` [%] from the two
    designs' ratios ``p2p / p2p_original`` at each scale [-]."""
    return [{"damping_scale": float(s), "single_reduction_percent": float(100.0 * (1.0 - a)),
             "robust_reduction_percent": float(100.0 * (1.0 - b))} for s, a, b in zip(scales, single, robust)]


def robust_design(model, damping_scales, orders=None, *, objective: str = "minimax", speeds=(1.0,),
                  torques=(1.0,), weights=None, never_worse: bool = False, budget: int | None = None, workers=1,
                  progress: bool = False, seed: int = 0, backend: str = "scipy", log_path=None,
                  resume: bool = False) -> RobustDesign:
    """One PBMVA configuration designed over damping scales (and an operating map), started from the
    design at the model's damping over the same map.

    Parameters
    ----------
    model : Model
    damping_scales : sequence of float or str
        Factors on every mesh's damping ratio [-], e.g. ``"0.5,1,2"``.
    orders : sequence of int, optional
        The configuration (default: the model's candidate orders together).
    objective : {"minimax", "weighted"}
        Over every point: damping scales x torques x speeds.
    speeds, torques, weights, never_worse
        The operating map (:func:`~pbmva_exudyn.absorbers.map_design.map_problem`); the operating point alone
        by default.
    budget, workers, progress, seed, backend, log_path, resume
        As :func:`~pbmva_exudyn.absorbers.optimization.optimize` (the log is the robust design's).

    Returns
    -------
    RobustDesign
    """
    # bad scales are refused before the single-damping design is simulated
    damping_scales = check_grid("damping_scales", damping_scales)
    conf = tuple(model_orders(model) if orders is None else orders)
    grid = dict(objective=objective, never_worse=never_worse, orders=conf, workers=workers)
    options = dict(combinations=[conf], budget=budget, workers=workers, progress=progress, seed=seed, backend=backend)
    nominal = map_problem(model, speeds, torques, weights, **grid)
    single = optimize(model, problem=nominal, **options).best.design
    problem = map_problem(model, speeds, torques, weights, damping_scales=damping_scales, **grid)
    robust = optimize(model, problem=problem, given_starts=(single,), log_path=log_path, resume=resume,
                      **options).best.design
    tasks = point_tasks(problem, single) + point_tasks(problem, robust)
    records = map_tasks(simulate, tasks, workers, progress, "robust check")
    n = len(problem.points)
    ratios = [problem.ratios(problem.combine(records[k * n:(k + 1) * n])) for k in range(2)]
    return RobustDesign(problem, single, robust, *ratios)


def run_robust_design(model, out_dir, damping_scales, *, objective: str = "minimax", speeds=(1.0,), torques=(1.0,),
                      weights=None, orders=None, resume: bool = False, overwrite: bool = True, **options) -> dict:
    """:func:`robust_design` and its files in ``out_dir`` (``pbmva optimize --damping-scales``).

    Writes ``best_absorber.json`` (the robust design), ``robust.json`` (grid, both designs, per-point
    ratios and per-scale reductions) and ``table.md``; ``evaluations.jsonl`` is the robust design's log.

    Parameters
    ----------
    model : Model
    out_dir : str or Path
        Held by a lock file while the study runs; a folder with earlier files is refused unless
        ``resume`` or ``overwrite``.
    damping_scales, objective, speeds, torques, weights, orders
        As :func:`robust_design`; ``weights`` is a load-spectrum file of the speed x torque grid.
    **options
        ``budget``, ``workers``, ``progress``, ``seed``, ``backend``, ``never_worse``.

    Returns
    -------
    dict
        What ``robust.json`` holds.
    """
    from pathlib import Path

    from ..designs import save_absorber
    from ..load_spectrum import read_load_spectrum
    from ...files import earlier_output, folder_lock, write_atomic, write_json

    out = Path(out_dir)
    spectrum = None if weights is None else read_load_spectrum(weights)
    with folder_lock(out):
        earlier = earlier_output(out)
        if earlier and not (resume or overwrite):
            raise FileExistsError(f"{out} is not empty ({earlier[0]}): resume (--resume) or overwrite (--force)")
        result = robust_design(model, damping_scales, orders, objective=objective, speeds=speeds, torques=torques,
                               weights=spectrum, log_path=out / "evaluations.jsonl", resume=resume, **options)
        p = result.problem
        rows = result.rows()
        data = {"model": model.name, "objective": objective, "damping_scales": list(p.damping_scales),
                "speed_fractions": list(p.speed_fractions), "torque_fractions": list(p.torque_fractions),
                "orders": list(result.robust.orders), "rows": rows,
                "single": result.single.to_dict(), "robust": result.robust.to_dict(),
                "single_ratios": result.single_ratios.tolist(), "robust_ratios": result.robust_ratios.tolist(),
                "worst_single_reduction_percent": min(r["single_reduction_percent"] for r in rows),
                "worst_robust_reduction_percent": min(r["robust_reduction_percent"] for r in rows)}
        save_absorber(result.robust, out / "best_absorber.json",
                      source={"model": model.name, "objective": objective, "damping_scales": list(p.damping_scales)})
        write_json(out / "robust.json", data)
        write_atomic(out / "table.md", lambda tmp: Path(tmp).write_text(robust_markdown(data)))
    return data


def robust_markdown(data: dict) -> str:
    """The table of ``robust.json``: reduction of both designs per damping scale."""
    lines = [f"PBMVA over damping scales, {data['model']}, orders {'+'.join(map(str, data['orders']))}, objective "
             f"{data['objective']} over {len(data['speed_fractions'])} x {len(data['torque_fractions'])} operating "
             "point(s) per scale:", "", "| damping scale | single-damping design [%] | robust design [%] |",
             "|---|---|---|"]
    lines += [f"| {r['damping_scale']:g} | {r['single_reduction_percent']:.2f} | {r['robust_reduction_percent']:.2f} |"
              for r in data["rows"]]
    lines.append(f"| worst | {data['worst_single_reduction_percent']:.2f} | "
                 f"{data['worst_robust_reduction_percent']:.2f} |")
    return "\n".join(lines) + "\n"

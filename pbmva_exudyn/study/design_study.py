"""The PBMVA design study of paper Table 3: every order configuration, its table and files.

:func:`run_design_study` optimizes a PBMVA per configuration
(:func:`~pbmva_exudyn.absorbers.optimization.optimize`) and writes into ``out_dir``:

- ``table.md``, ``table.csv``, ``table.json``: one row per configuration, the paper's
  reduction beside ours (:data:`PAPER_TABLE3`);
- ``best_absorber.json``: the best design, readable by ``pbmva simulate --absorber``;
- ``study.json``: options, original system, influence map, timings, validation metrics;
- ``validation_nominal.png``, ``validation_resonance.png``: contact force and transmitted
  torque of the original system and the best PBMVA at the nominal point and at the mesh
  resonance speed (paper Fig. 8);
- ``evaluations.jsonl``: the evaluation log (``resume=True`` continues from it).

While the study runs, ``out_dir/.pbmva.lock`` holds its pid: a second study on the same
folder is refused (:func:`~pbmva_exudyn.files.folder_lock`).

Example
-------
>>> import pbmva_exudyn as pv
>>> rows = run_design_study(pv.load_model("models/wind_turbine.toml"), combinations="25",
...                         budget=20, out_dir="out", progress=False)  # doctest: +SKIP
>>> rows[0]["reduction_percent"]  # doctest: +SKIP
41.9
"""

from __future__ import annotations

import csv
import dataclasses
import logging
import os
from pathlib import Path

from ..absorbers.designs import save_absorber
from ..absorbers.design_problem import COSTS, simulate
from ..drivetrain.plant.plant import resolve
from ..drivetrain.plant.mode_table import mode_table
from ..absorbers.optimization import DEFAULT_BUDGET, optimize, reduction
from ..drivetrain.description.model import require_model
from ..drivetrain.results.plots import plot_comparison
from ..files import earlier_output, folder_lock, write_atomic, write_json
from ..drivetrain.solve.scenarios import nominal
from ..drivetrain.description.settings import RPM

PAPER_TABLE3 = {(25,): 60.76, (50,): 5.12, (75,): 9.54, (25, 50): 64.09, (50, 75): 9.55, (25, 75): 62.14,
                (25, 50, 75): 64.36}
"""Ripple reduction at the nominal point [%] per configuration, paper Table 3 (DESIGN-NOTES sec. 4).
The paper's amplitude and phase rows are scrambled in the text, so only these are kept."""

LOG_NAME = "evaluations.jsonl"

logger = logging.getLogger(__name__)


def resonance_speed_rpm(drivetrain, drive_shaft: str, mesh: str | None = None) -> float:
    """Drive speed where a mesh's first order meets its mesh mode [rpm].

    The mesh mode is the mode whose strain energy that mesh (default the first) stores most of
    (:func:`~pbmva_exudyn.drivetrain.plant.mode_table.mode_table`): of a single pair its highest mode, of a
    multi-stage gearbox not the stiff coupling modes above it. Its undamped natural frequency is
    used: with the drivetrain-wide reading of the damping (``damping_basis = "shafts"``, zeta 0.707)
    the damped frequency would lie 30 % lower.

    Example
    -------
    >>> from pbmva_exudyn.drivetrain.files.model_file import load_model
    >>> round(resonance_speed_rpm(load_model("models/wind_turbine.toml").drivetrain, "fast"))
    836
    """
    meshes = resolve(drivetrain).meshes
    p = next(m for m in meshes if m.name == (mesh or meshes[0].name))
    first_order = p.cycles_per_revolution(drivetrain.speed_ratios(drive_shaft))
    modes = [m for m in mode_table(drivetrain).modes if m.strain_shares]
    mesh_mode = max(modes, key=lambda m: (m.strain_shares.get(p.name, 0.0), m.natural_frequency))
    return float(mesh_mode.natural_frequency * 60.0 / first_order)


def _row(conf, result, backend, toggled_reduction):
    d = conf.design
    included = result.problem.include_rotor_inertia
    return {
        "orders": list(conf.orders), "amplitudes_Nm": list(d.amplitudes), "phases_rad": list(d.phases),
        "rotor_inertias_kg_m2": list(d.rotor_inertias), "energy_swings_J": [s.energy_swing for s in d.springs],
        "reduction_percent": conf.reduction_percent, "paper_reduction_percent": PAPER_TABLE3.get(conf.orders),
        "hot_start_reduction_percent": conf.starts["influence"]["reduction_percent"],
        "fourier_start_reduction_percent": conf.starts["fourier"]["reduction_percent"],
        "include_rotor_inertia": included,
        "reduction_with_rotor_inertia_percent": conf.reduction_percent if included else toggled_reduction,
        "reduction_without_rotor_inertia_percent": toggled_reduction if included else conf.reduction_percent,
        "springs": [{"pole_pairs": sp.pole_pairs, "rotor_inertia_kg_m2": sp.rotor_inertia, **sp.size.to_dict()}
                    for sp in d.springs],
        "magnet_mass_kg": d.magnet_mass, "axial_length_m": d.axial_length, "outer_radius_m": d.outer_radius,
        "envelope_limit": result.problem.envelope_limit(d),
        "cost_N": conf.metrics["contact_force_p2p_N"], "cost_name": result.cost_name, "cost": conf.cost,
        "original_cost": result.original_cost, "evaluations": conf.evaluations, "simulations": conf.simulations,
        "wall_time_s": conf.wall_time_s, "backend": backend, "message": conf.message,
    }


_MD_COLUMNS = (("Orders", lambda r: ", ".join(map(str, r["orders"]))),
               ("A [Nm]", lambda r: ", ".join(f"{a:.0f}" for a in r["amplitudes_Nm"])),
               ("phi [rad]", lambda r: ", ".join(f"{p:.3f}" for p in r["phases_rad"])),
               ("J rotor [kg m^2]", lambda r: ", ".join(f"{j:.4f}" for j in r["rotor_inertias_kg_m2"])),
               ("r air gap [mm]", lambda r: ", ".join(f"{1e3 * s['air_gap_radius_m']:.1f}" for s in r["springs"])),
               ("L [mm]", lambda r: ", ".join(f"{1e3 * s['axial_length_m']:.1f}" for s in r["springs"])),
               ("Magnets [kg]", lambda r: f"{r['magnet_mass_kg']:.2f}"),
               ("Envelope limit", lambda r: r["envelope_limit"]),
               ("Hot start [%]", lambda r: f"{r['hot_start_reduction_percent']:.1f}"),
               ("Fourier start [%]", lambda r: f"{r['fourier_start_reduction_percent']:.1f}"),
               ("Reduction [%]", lambda r: f"{r['reduction_percent']:.2f}"),
               ("Paper [%]", lambda r: "-" if r["paper_reduction_percent"] is None
                else f"{r['paper_reduction_percent']:.2f}"),
               ("Without rotor J [%]", lambda r: f"{r['reduction_without_rotor_inertia_percent']:.2f}"),
               ("Evaluations", lambda r: str(r["evaluations"])),
               ("Wall time [s]", lambda r: f"{r['wall_time_s']:.1f}"))
_CSV_COLUMNS = ("orders", "amplitudes_Nm", "phases_rad", "rotor_inertias_kg_m2", "magnet_mass_kg", "axial_length_m",
                "outer_radius_m", "envelope_limit", "reduction_percent",
                "paper_reduction_percent", "hot_start_reduction_percent", "fourier_start_reduction_percent",
                "reduction_with_rotor_inertia_percent", "reduction_without_rotor_inertia_percent", "cost_N",
                "cost_name", "cost", "original_cost", "evaluations", "simulations", "wall_time_s", "backend")


def _markdown(rows, result, backend):
    lines = [f"PBMVA design, {result.problem.plant.name}: cost {result.cost_name} (original "
             f"{result.original_cost:.6g}), backend {backend}, reductions 100 (1 - cost / original).", "",
             "| " + " | ".join(name for name, _ in _MD_COLUMNS) + " |",
             "|" + "---|" * len(_MD_COLUMNS)]
    lines += ["| " + " | ".join(cell(r) for _, cell in _MD_COLUMNS) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def _write_text(path, text):
    def write(tmp):
        with open(tmp, "w") as f:
            f.write(text)
    write_atomic(path, write)


def _write_csv(path, rows):
    def write(tmp):
        with open(tmp, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(_CSV_COLUMNS)
            for r in rows:
                w.writerow([" ".join(f"{v:.10g}" if isinstance(v, float) else str(v) for v in r[c])
                            if isinstance(r[c], list) else r[c] for c in _CSV_COLUMNS])
    write_atomic(path, write)


_TITLES = {"nominal": "Nominal point", "resonance": "Mesh resonance"}


def _validation(model, problem, design, out):
    """Original vs best PBMVA at the study's point and at the mesh resonance speed (Fig. 8)."""
    op = problem.operating_point
    points = {"nominal": op.speed_rpm,
              "resonance": resonance_speed_rpm(problem.plant, op.drive_shaft, problem.cost_mesh)}
    summary = {}
    for name, rpm in points.items():
        point = dataclasses.replace(op, speed=rpm * RPM)
        # the study's step was checked at its own speed; another speed takes the step rule's
        solver = problem.solver if name == "nominal" else dataclasses.replace(problem.solver, step=None)
        results = {"original": nominal(problem.plant, point, model.controller, solver, whole_shafts=(problem.shaft,)),
                   "pbmva": nominal(problem.plant.replace(add=design.elements()), point, model.controller,
                                    solver, whole_shafts=(problem.shaft,))}
        p2p = {k: r.metrics(problem.cost_mesh, orders=problem.orders)["contact_force_p2p_N"]
               for k, r in results.items()}
        summary[name] = {"speed_rpm": rpm, "contact_force_p2p_N": p2p,
                         "reduction_percent": reduction(p2p["pbmva"], p2p["original"])}
        plot_comparison(results, out / f"validation_{name}.png",
                        title=f"{_TITLES[name]}, {rpm:.0f} rpm: contact-force p2p {p2p['original'] / 1e3:.1f} -> "
                              f"{p2p['pbmva'] / 1e3:.1f} kN")
    return summary


def refuse_earlier_output(out: Path, resume: bool, overwrite: bool):
    """Raise FileExistsError for a study folder that holds files, unless resumed or overwritten."""
    earlier = earlier_output(out)
    if earlier and not (resume or overwrite):
        shown = ", ".join(earlier[:3]) + (", ..." if len(earlier) > 3 else "")
        raise FileExistsError(f"{out} is not empty ({shown}): resume (--resume) continues the study in it, "
                              "overwrite (--force) starts afresh over it")


def run_design_study(model, orders=None, combinations="all", backend: str = "scipy", budget: int | None = None,
                     workers=None, out_dir="optimize-out", resume: bool = False, seed: int = 0,
                     progress: bool = True, cost: str = "contact_force_p2p", speed_rpm: float | None = None,
                     torque_Nm: float | None = None, tolerance: float = 1e-3,
                     hot_start: str = "influence", overwrite: bool = True, mesh: str | None = None) -> list:
    """Design a PBMVA per order configuration and write the Table 3 files into ``out_dir``.

    Parameters
    ----------
    model : Model
        A loaded model file or a ``pv.Model(drivetrain=..., operating_point=...)``.
    orders : sequence of int, optional
        Candidate orders (default: the model's ``absorber.orders``).
    combinations : str or sequence
        ``"all"``, ``"singles"``, ``"25;25+50"`` or a list of order tuples.
    backend : {"scipy", "scipy-de", "nomad"}
    budget : int, optional
        Evaluations per configuration (default :data:`~pbmva_exudyn.absorbers.optimization.DEFAULT_BUDGET`).
    workers : int or concurrent.futures.Executor, optional
        Worker processes (default: the CPU count), or an executor.
    out_dir : str or Path
        Held by a lock file while the study runs (:func:`~pbmva_exudyn.files.folder_lock`).
    resume : bool
        Continue from ``out_dir/evaluations.jsonl``.
    seed : int
    progress : bool
    cost : {"contact_force_p2p", "transmitted_torque_p2p", "contact_force_rms"}
    speed_rpm, torque_Nm : float, optional
        Operating point other than the model's [rpm], [Nm].
    tolerance : float
    hot_start : {"influence", "fourier"}
    overwrite : bool
        Write over the files of an earlier study in ``out_dir``; False refuses an ``out_dir``
        that is not empty unless ``resume`` (``pbmva optimize`` without ``--force``).
    mesh : str, optional
        The mesh whose ripple the design minimises; by default of a multi-stage model the worst of
        every mesh's metric relative to its original (``DesignProblem.mesh``).

    Returns
    -------
    list of dict
        The rows of ``table.json``: ``orders``, ``amplitudes_Nm``, ``phases_rad``,
        ``rotor_inertias_kg_m2``, ``springs`` (per spring ``magnet_volume_m3``, ``magnet_mass_kg``,
        ``air_gap_radius_m``, ``axial_length_m``, ``magnet_thickness_m``, ``outer_radius_m``,
        ``rotor_inertia_kg_m2``), ``magnet_mass_kg``, ``axial_length_m`` and ``outer_radius_m`` of the
        design, ``envelope_limit`` (the limit it touches: ``"radius"``, ``"length"``, both or
        ``"none"``), ``reduction_percent``, ``paper_reduction_percent``,
        ``hot_start_reduction_percent`` (influence start), ``fourier_start_reduction_percent``,
        ``reduction_with_rotor_inertia_percent`` / ``reduction_without_rotor_inertia_percent``
        (the same design simulated with the other inertia setting), ``cost_N`` (contact-force
        p2p of the design [N], whatever the cost), ``cost`` (the optimized one),
        ``evaluations``, ``simulations``, ``wall_time_s``...

    Raises
    ------
    TypeError
        For a ``model`` that is not a :class:`~pbmva_exudyn.drivetrain.description.model.Model`.
    ValueError
        For a bad option (named in the message), before anything is simulated.
    FolderInUse
        (an OSError) While another study holds ``out_dir``.
    FileExistsError
        For a non-empty ``out_dir`` without ``resume`` or ``overwrite``.
    """
    model = require_model(model, "run_design_study")
    out = Path(out_dir)
    workers = (os.cpu_count() or 1) if workers is None else workers
    with folder_lock(out):
        refuse_earlier_output(out, resume, overwrite)
        result = optimize(model, orders, combinations, backend=backend, budget=budget, seed=seed,
                          tolerance=tolerance, cost=cost, workers=workers, log_path=out / LOG_NAME, resume=resume,
                          progress=progress, hot_start=hot_start, speed_rpm=speed_rpm, torque_Nm=torque_Nm,
                          mesh=mesh)
        return _write_study(model, result, out, backend, cost, budget, seed, tolerance, hot_start, workers)


def _write_study(model, result, out, backend, cost, budget, seed, tolerance, hot_start, workers) -> list:
    """The files of a finished study (see :func:`run_design_study`); its table rows."""
    problem = result.problem
    toggled = dataclasses.replace(problem, include_rotor_inertia=not problem.include_rotor_inertia)
    rows = []
    for conf in result.configurations:
        d = conf.design
        metric = simulate(toggled, d.orders, d.amplitudes, d.phases)["metrics"][COSTS[cost]]
        rows.append(_row(conf, result, backend, reduction(metric, result.original_cost)))
    best = result.best
    write_json(out / "table.json", rows)
    _write_csv(out / "table.csv", rows)
    _write_text(out / "table.md", _markdown(rows, result, backend))
    save_absorber(best.design, out / "best_absorber.json",
                  source={"model": model.name, "orders": list(best.orders), "cost_name": cost, "cost": best.cost,
                          "reduction_percent": best.reduction_percent, "backend": backend,
                          "speed_rpm": problem.operating_point.speed_rpm,
                          "load_torque_Nm": problem.operating_point.load_torque})
    validation = _validation(model, problem, best.design, out)
    influence = result.influence
    write_json(out / "study.json", {
        "model": model.name, "backend": backend, "budget": budget or DEFAULT_BUDGET, "seed": seed,
        "tolerance": tolerance, "cost_name": cost, "hot_start": hot_start,
        "workers": workers if isinstance(workers, int) else type(workers).__name__,
        "speed_rpm": problem.operating_point.speed_rpm, "load_torque_Nm": problem.operating_point.load_torque,
        "include_rotor_inertia": problem.include_rotor_inertia, "aspect_ratio": problem.aspect_ratio,
        "magnet_geometry": problem.geometry.to_dict(),
        "envelope": {"radius_m": problem.envelope.radius, "length_m": problem.envelope.length},
        "original_cost": result.original_cost, "original_metrics": result.original_metrics,
        "influence_map": {"orders": list(influence.orders), "baseline_N": influence.baseline,
                          "matrix_N_per_Nm": influence.matrix, "probe_amplitudes_Nm": list(influence.probe_amplitudes)},
        "simulations": result.simulations, "cache_hits": result.cache_hits, "wall_time_s": result.wall_time_s,
        "step_check": result.step_check,
        "best_orders": list(best.orders), "validation": validation,
        "paper_table3_percent": {"+".join(map(str, k)): v for k, v in PAPER_TABLE3.items()},
    })
    for name in ("table.md", "table.csv", "table.json", "best_absorber.json", "study.json",
                 *(f"validation_{point}.png" for point in validation), LOG_NAME):
        logger.info("wrote %s", out / name)
    return rows


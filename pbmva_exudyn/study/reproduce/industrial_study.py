"""``pbmva reproduce`` section on the paper's open questions for an industrial gearbox: a PBMVA on the NREL 5 MW
gearbox's high-speed shaft inside the space there, its magnet mass, its effect on every mesh, against a TMD, over
the load spectrum's operating map and over uncertain mesh damping (docs/industrial.md).

The paper ends asking for "a more detailed study with industrially relevant data of industrially used gearboxes,
where multiple stages are considered together with space constraints" and for better damping models. This section
answers with numbers of ``models/nrel_5mw_gearbox.toml``: its ``[absorber]`` holds the shaft (HSS), the bore and
the envelope; the design minimises the stage-3 contact-force p2p (the stage the HSS orders reach).

Example
-------
>>> reach_rows(__import__("pbmva_exudyn").load_model(MODEL).drivetrain, ("hss",))[0][:3]
['hss', 'stage3', '24']
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ...absorbers.damping.robust import damping_sensitivity, plot_sensitivity, robust_design, scaled_model
from ...absorbers.design_options import mesh_orders
from ...absorbers.design_problem import simulate
from ...absorbers.designs import TmdDesign
from ...absorbers.load_spectrum import wind_load_spectrum
from ...absorbers.map_design import map_problem, point_tasks
from ...absorbers.optimization import optimize, reduction
from ...absorbers.tmd import den_hartog
from ...drivetrain.description.components import TunedMassDamper
from ...drivetrain.files.model_file import load_model
from ...drivetrain.solve.scenarios import nominal
from ...files import write_json
from ...parallel import map_tasks

MODEL = "nrel_5mw_gearbox"
MESH = "stage3"
SHAFTS = ("hss", "wheel3", "carrier2", "carrier1")
"""The shafts whose orders are listed: HSS, the IMS (stage-3 wheel), the stage carriers."""

TIGHT_RADIUS = 0.25
"""Outer radius of the tighter envelope [m]: a 500 mm ring, where the bore leaves 40 mm of magnet and iron."""


def plan(quick: bool) -> dict:
    """Budgets and grids: quick is minutes on 2 cores, full the converged study."""
    if quick:
        return {"combinations": [(24,)], "budget": 10, "speeds": (0.75, 1.0), "torques": (0.5, 1.0),
                "damping_scales": (0.5, 2.0), "robust_budget": 0, "free": False,
                "sensitivity_scales": (0.5, 2.0), "sensitivity_budget": 8}
    return {"combinations": [(24,), (24, 48), (24, 48, 72)], "budget": 40, "speeds": (0.625, 0.75, 0.875, 1.0),
            "torques": (0.25, 0.5, 0.75, 1.0), "damping_scales": (0.5, 2.0), "robust_budget": 20, "free": True,
            "sensitivity_scales": (0.25, 0.5, 2.0, 4.0), "sensitivity_budget": 30}


def _with_envelope(model, radius, length):
    return dataclasses.replace(model, absorber=dataclasses.replace(model.absorber, envelope_radius=radius,
                                                                  envelope_length=length))


def reach_rows(drivetrain, shafts=SHAFTS) -> list:
    """Per shaft and mesh family: the mesh's first order there, and whether a spring reaches it (a whole order)."""
    rows = []
    for shaft in shafts:
        for name, order in mesh_orders(drivetrain, shaft).items():
            if name == MESH or name.endswith("planet1"):
                whole = abs(order - round(order)) <= 1e-9 * order and round(order) >= 1
                rows.append([shaft, name.replace("planet1", "planet"), f"{order:.4g}", "yes" if whole else "no"])
    return rows


def _mesh_table(problem, design, tmd):
    """Per mesh: the original, the PBMVA's and the TMD's contact-force p2p at the nominal point."""
    runs = {"original": problem.plant, "pbmva": problem.plant.replace(add=design.elements()),
            "tmd": problem.plant.replace(add=tmd.elements())}
    metrics = {k: nominal(plant, problem.operating_point, problem.controller, problem.solver,
                          whole_shafts=(problem.shaft,)).mesh_metrics() for k, plant in runs.items()}
    return {name: {k: metrics[k][name]["contact_force_p2p_N"] for k in runs} for name in metrics["original"]}


def _tmd(problem, inertia: float) -> TmdDesign:
    """A Den Hartog TMD of ``inertia`` [kg m^2] on the absorber shaft, tuned to the stage-3 mesh order."""
    plant = problem.plant.replace(remove_types=(TunedMassDamper,))
    rpm = problem.operating_point.speed_rpm * plant.speed_ratios(problem.operating_point.drive_shaft)[problem.shaft]
    order = mesh_orders(plant, problem.shaft)[MESH]
    t = den_hartog(plant.reflected_inertia(problem.shaft), order * rpm / 60.0, inertia=inertia)
    return TmdDesign(problem.shaft, t.inertia, t.stiffness, t.damping)


def _map(model, design, tmd, speeds, torques, workers, progress) -> dict:
    """Stage-3 p2p over the load spectrum's map: weighted and worst ratio of the PBMVA and the TMD [-]."""
    weights = wind_load_spectrum(speeds, torques)
    problem = map_problem(model, speeds, torques, weights, orders=design.orders, workers=workers)
    tasks = {"pbmva": point_tasks(problem, design), "tmd": point_tasks(problem, tmd)}
    done = map_tasks(simulate, tasks["pbmva"] + tasks["tmd"], workers, progress, "industrial map")
    n = len(problem.points)
    out = {}
    for k, name in enumerate(tasks):
        ratios = problem.ratios(problem.combine(done[k * n:(k + 1) * n]))
        out[name] = {"ratios": ratios.tolist(), "weighted_reduction_percent": 100.0 * (1 - float(np.dot(problem.weights,
                                                                                                          ratios))),
                     "worst_reduction_percent": 100.0 * (1 - float(ratios.max()))}
    out["weights"] = list(problem.weights)
    return out


def section_industrial(ctx):
    """An industrial gearbox under space constraints and uncertain damping (the paper's open questions)."""
    model = load_model(MODEL)
    p = plan(ctx.quick)
    options = dict(budget=p["budget"], mesh=MESH, workers=ctx.workers or 1, progress=ctx.progress)
    inside = optimize(model, combinations=p["combinations"], **options)
    variants = {"inside": inside,
                "tight": optimize(_with_envelope(model, TIGHT_RADIUS, model.absorber.envelope_length),
                                  combinations=p["combinations"], **options)}
    if p["free"]:
        variants["free"] = optimize(_with_envelope(model, None, None), combinations=p["combinations"], **options)
    problem, best = inside.problem, inside.best
    tmd = _tmd(problem, sum(best.design.rotor_inertias))
    meshes = _mesh_table(problem, best.design, tmd)
    op_map = _map(model, best.design, tmd, p["speeds"], p["torques"], ctx.workers or 1, ctx.progress)
    damping = []
    for s in p["damping_scales"]:
        at = dataclasses.replace(problem, plant=scaled_model(model, s).drivetrain)
        original = simulate(at, (), (), ())["metrics"]["contact_force_p2p_N"]
        with_design = simulate(at, best.design.orders, best.design.amplitudes, best.design.phases)
        damping.append({"damping_scale": s, "original_p2p_N": original,
                        "reduction_percent": reduction(with_design["metrics"]["contact_force_p2p_N"], original)})
    robust = None
    if p["robust_budget"]:
        r = robust_design(model, (*p["damping_scales"][:1], 1.0, *p["damping_scales"][1:]), best.orders,
                          budget=p["robust_budget"], workers=ctx.workers or 1, progress=ctx.progress)
        robust = {"rows": r.rows(), "design": r.robust.to_dict()}
    data = {"plan": {k: [list(c) for c in v] if k == "combinations" else v for k, v in p.items()},
            "envelope": {"radius_m": problem.envelope.radius, "length_m": problem.envelope.length,
                         "bore_radius_m": problem.geometry.bore_radius, "aspect_ratio": problem.aspect_ratio},
            "original_p2p_N": inside.original_cost,
            **{name: [_row(c, r.problem) for c in r.configurations] for name, r in variants.items()},
            "meshes": meshes, "tmd": tmd.to_dict(), "map": op_map, "damping": damping, "robust": robust,
            "warnings": inside.warnings}
    wind = load_model("wind_turbine")
    data["sensitivity"] = damping_sensitivity(wind, p["sensitivity_scales"], orders=(25,),
                                              budget=p["sensitivity_budget"], workers=ctx.workers or 1,
                                              progress=ctx.progress)
    plot_sensitivity(data["sensitivity"], ctx.path("damping_sensitivity.png"),
                     title="wind turbine, order 25: reduction against the mesh damping ratio")
    write_json(ctx.path("industrial.json"), data)
    _report(ctx, model, data)
    ctx.results["industrial"] = data


def _row(conf, problem) -> dict:
    d = conf.design
    return {"orders": list(conf.orders), "amplitudes_Nm": list(d.amplitudes),
            "reduction_percent": conf.reduction_percent,
            "magnet_mass_kg": d.magnet_mass, "outer_radius_m": d.outer_radius, "axial_length_m": d.axial_length,
            "rotor_inertia_kg_m2": sum(d.rotor_inertias), "envelope_limit": problem.envelope_limit(d),
            "evaluations": conf.evaluations}


def _design_rows(rows) -> list:
    return [["+".join(map(str, r["orders"])), ", ".join(f"{a / 1e3:.2f}" for a in r["amplitudes_Nm"]),
             f"{r['reduction_percent']:.1f}", f"{r['magnet_mass_kg']:.1f}", f"{1e3 * r['outer_radius_m']:.0f}",
             f"{1e3 * r['axial_length_m']:.0f}", f"{r['rotor_inertia_kg_m2']:.3g}", r["envelope_limit"],
             str(r["evaluations"])] for r in rows]


def _report(ctx, model, data):
    report = ctx.report
    env = data["envelope"]
    report.heading("An industrial gearbox under space constraints and uncertain damping (the paper's open questions)")
    report.paragraph(
        "The NREL 5 MW reference gearbox (two planetary stages and a helical stage, ratio 96.35) with a PBMVA on its "
        f"high-speed shaft: rings around the 333 mm shaft (bore {1e3 * env['bore_radius_m']:.1f} mm), aspect ratio "
        f"{env['aspect_ratio']:g}, at most {1e3 * env['radius_m']:.0f} mm outer radius and {1e3 * env['length_m']:.0f} "
        "mm of shaft length for all springs (docs/industrial.md gives the reasoning). Which mesh a spring on a shaft "
        "can reach: its order must be whole there.")
    rows = reach_rows(model.drivetrain)
    report.table(["shaft", "mesh", "first mesh order there", "a spring reaches it"], rows)
    slower = {c: 1.0 / abs(model.drivetrain.speed_ratios("hss")[c]) for c in ("carrier2", "carrier1")}
    reached = {}
    for shaft, mesh, order, whole in rows:
        if whole == "yes":
            reached.setdefault(mesh, []).append(f"{shaft} (order {order})")
    report.paragraph(
        "A spring reaches " + "; ".join(f"{mesh} from {', '.join(on)}" for mesh, on in reached.items())
        + ". The planet meshes are reached only from their stage's carrier, which turns "
        + " and ".join(f"{v:.1f}" for v in slower.values())
        + " times slower than the HSS (stage 2, stage 1): the HSS holds stage 3 alone. The designs minimise the "
        "stage-3 contact-force p2p (original "
        f"{data['original_p2p_N'] / 1e3:.0f} kN); in the model's envelope, in a tighter one "
        f"({1e3 * TIGHT_RADIUS:.0f} mm outer radius)" + (", and without any:" if "free" in data else ":"))
    header = ["envelope", "orders", "A [kNm]", "reduction [%]", "magnets [kg]", "outer radius [mm]", "length [mm]",
              "rotor J [kg m^2]", "envelope limit", "evaluations"]
    report.table(header, [[name, *row] for name in ("inside", "tight", "free") if name in data
                          for row in _design_rows(data[name])])
    meshes = data["meshes"]
    shown = [m for m in meshes if m == MESH or m.endswith("planet1")]
    report.paragraph(f"Per mesh at the nominal point, the best design inside the envelope and a Den Hartog TMD of "
                     f"the same added inertia ({data['tmd']['inertia_kg_m2']:.3g} kg m^2, tuned to the stage-3 order "
                     "on the HSS) [kN]:")
    report.table(["mesh", "original", "PBMVA", "change [%]", "TMD", "change [%]"],
                 [[m, f"{meshes[m]['original'] / 1e3:.1f}", f"{meshes[m]['pbmva'] / 1e3:.1f}",
                   f"{100 * (meshes[m]['pbmva'] / meshes[m]['original'] - 1):+.1f}", f"{meshes[m]['tmd'] / 1e3:.1f}",
                   f"{100 * (meshes[m]['tmd'] / meshes[m]['original'] - 1):+.1f}"] for m in shown])
    op_map = data["map"]
    report.paragraph(
        f"Over the operating map ({len(data['plan']['speeds'])} speeds x {len(data['plan']['torques'])} torques, "
        "weights of the NREL 5 MW turbine's Weibull load spectrum, docs/load_spectrum.md): the PBMVA reduces the "
        f"stage-3 p2p by {op_map['pbmva']['weighted_reduction_percent']:.1f} % weighted and "
        f"{op_map['pbmva']['worst_reduction_percent']:.1f} % at its worst point; the TMD by "
        f"{op_map['tmd']['weighted_reduction_percent']:.1f} % and {op_map['tmd']['worst_reduction_percent']:.1f} %.")
    report.paragraph(
        "How much survives an uncertain mesh damping (every mesh's ratio scaled; the design made at the model's "
        "0.05): " + ", ".join(f"{r['damping_scale']:g}x: {r['reduction_percent']:.1f} % (original "
                              f"{r['original_p2p_N'] / 1e3:.0f} kN)" for r in data["damping"]) + ".")
    if data["robust"]:
        report.paragraph("A design over the damping scales (minimax): " + ", ".join(
            f"{r['damping_scale']:g}x: {r['robust_reduction_percent']:.1f} % (single-damping "
            f"{r['single_reduction_percent']:.1f} %)" for r in data["robust"]["rows"]) + ".")
    report.paragraph(
        "The damping sensitivity of the paper's case (wind turbine, order 25; every mesh's damping ratio scaled, the "
        "design made again at each, started from the nominal one, and the nominal design simulated there):")
    report.table(["damping scale", "damping ratio", "original p2p [kN]", "A [Nm]", "designed there [%]",
                  "nominal design [%]"],
                 [[f"{r['damping_scale']:g}", f"{r['damping_ratio']:.3g}", f"{r['original_p2p_N'] / 1e3:.1f}",
                   f"{r['amplitudes_Nm'][0]:.0f}", f"{r['reduction_percent']:.1f}",
                   f"{r['nominal_design_reduction_percent']:.1f}"] for r in data["sensitivity"]])
    report.figure(ctx.path("damping_sensitivity.png"), "Reduction against the mesh damping ratio (wind turbine)")
    budget = data["plan"]["budget"]
    report.paragraph(f"Budgets: {budget} evaluations per configuration ({'quick' if ctx.quick else 'full'} run): a "
                     "quick run's reductions are lower bounds of what a converged design reaches (the design is the "
                     "best evaluated point, and A = 0 is always a candidate).")

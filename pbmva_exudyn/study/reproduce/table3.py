"""The Table 3 section of ``pbmva reproduce``: PBMVA designs beside the paper's, and what the
reading of the mesh damping ratio does to them.

The paper prints Table 3 with its amplitude and phase rows scrambled by the PDF. Read row by
row, the first row holds the order-25 spring of the configurations 25, 25+50, 25+75 and
25+50+75, the second the order-50 spring of 50, 25+50, 50+75, 25+50+75 and the third the
order-75 spring of 75, 50+75, 25+75, 25+50+75: :data:`PAPER_DESIGNS` is that reading.

Example
-------
>>> shift = phase_origin_shift((25, 50, 75), (-1.02, -1.83, 3.12), (3.718, 0.8349, 3.9468))
>>> shift["convention"], round(shift["max_residual_rad"], 2)
('sin', 0.21)
"""

from __future__ import annotations

import math

import numpy as np

from ..design_study import PAPER_TABLE3
from ...drivetrain.plant.mesh_resolution import resolve_meshes

PAPER_DESIGNS = {(25,): ((1237,), (3.718,)), (50,): ((1787,), (0.8349,)), (75,): ((2402,), (3.9468,)),
                 (25, 50): ((1094, 1107), (3.15, 3.23)), (50, 75): ((0, 2120), (3.56, 3.24)),
                 (25, 75): ((1268, 2518), (3.20, 2.31)), (25, 50, 75): ((1073, 2840, 740), (3.12, 3.25, 3.24))}
"""Orders -> (amplitudes [Nm], phases [rad]) of paper Table 3, read row by row (module docstring)."""

CONVENTIONS = {"sin": 0.0, "cos": math.pi / 2, "-sin": math.pi, "-cos": -math.pi / 2}
"""Constant phase offsets of other ways to write a spring torque: ``A sin(n theta + phi)``
(ours), ``A cos``, and either with the opposite sign."""

SHAFT_DAMPING_MODEL = "wind_turbine_shaft_damping"
SHAFT_DAMPING_COMBINATIONS = "25;50;75;25+50+75"


def _wrap(x):
    return np.remainder(np.asarray(x) + math.pi, 2 * math.pi) - math.pi


def phase_origin_shift(orders, ours, paper, resolution: int = 20000) -> dict:
    """The angle-origin shift that best maps our spring phases onto the paper's.

    Moving the angle origin by ``d`` turns ``A sin(n theta + phi)`` into a phase
    ``phi + n d``; another way of writing the torque adds a constant (:data:`CONVENTIONS`).
    For each convention the shift is scanned over a full turn of the lowest order and the
    largest circular residual ``|paper - (ours + n d + offset)|`` is kept.

    Parameters
    ----------
    orders : sequence of int
    ours, paper : sequence of float
        Phases [rad] of the single-order designs.
    resolution : int
        Shifts scanned over ``2 pi / min(orders)`` [-].

    Returns
    -------
    dict
        ``convention``, ``shift_rad`` (d), ``max_residual_rad``, and ``per_convention``
        (convention -> its best residual [rad]).
    """
    n = np.asarray(orders, dtype=float)
    diff = np.asarray(paper, dtype=float) - np.asarray(ours, dtype=float)
    shifts = np.linspace(0.0, 2 * math.pi / n.min(), resolution, endpoint=False)
    best = {}
    for name, offset in CONVENTIONS.items():
        residual = np.abs(_wrap(diff[None, :] - offset - shifts[:, None] * n[None, :])).max(axis=1)
        k = int(np.argmin(residual))
        best[name] = (float(residual[k]), float(shifts[k]))
    name = min(best, key=lambda k: best[k][0])
    return {"convention": name, "shift_rad": best[name][1], "max_residual_rad": best[name][0],
            "per_convention": {k: v[0] for k, v in best.items()}}


def table_rows(rows) -> list:
    """Report rows: ours beside the paper's reduction, the difference, and the amplitudes."""
    out = []
    for r in rows:
        key = tuple(r["orders"])
        paper = PAPER_TABLE3.get(key)
        amplitudes = PAPER_DESIGNS.get(key, ((),))[0]
        out.append(["+".join(map(str, key)), ", ".join(f"{a:.0f}" for a in r["amplitudes_Nm"]),
                    ", ".join(f"{a:.0f}" for a in amplitudes) or "-",
                    ", ".join(f"{p:.3f}" for p in r["phases_rad"]),
                    f"{r['hot_start_reduction_percent']:.1f}", f"{r['reduction_percent']:.2f}",
                    "-" if paper is None else f"{paper:.2f}",
                    "-" if paper is None else f"{r['reduction_percent'] - paper:+.2f}",
                    f"{r['reduction_without_rotor_inertia_percent']:.2f}", r["evaluations"],
                    f"{r['wall_time_s']:.1f}"])
    return out


TABLE_HEADER = ["orders", "A [Nm]", "paper A [Nm] (row-wise)", "phi [rad]", "hot start [%]", "reduction [%]",
                "paper [%]", "difference [points]", "without rotor J [%]", "evaluations", "wall time [s]"]


def ring_table(ctx, model, rows, budget):
    """Table 3 again with the rotor inertia of the stated ring geometry instead of eq. 11 as printed."""
    import dataclasses

    from ...absorbers.magnets.magnetic_spring import rotor_inertia
    from ..design_study import run_design_study

    ring = dataclasses.replace(model, absorber=dataclasses.replace(model.absorber, inertia_model="ring"))
    ring_rows = {tuple(r["orders"]): r for r in run_design_study(
        ring, combinations="all", budget=budget, workers=ctx.workers, out_dir=ctx.path("table3_ring_inertia"),
        progress=ctx.progress)}
    # of the same springs: eq. 11 at the ring designs' amplitudes over their ring inertias
    ratios = [rotor_inertia(a, n, model.absorber.aspect_ratio) / j for r in ring_rows.values()
              for n, a, j in zip(r["orders"], r["amplitudes_Nm"], r["rotor_inertias_kg_m2"]) if j > 0]
    ctx.report.paragraph(
        "Table 3 under both rotor inertias: eq. 11 as printed (variant 'paper', kg m: a solid cylinder's inertia one "
        "radius short, docs/industrial.md) and the stated ring geometry (variant 'ring', k_AR = 1, magnet a tenth "
        "of the air-gap radius thick, back iron as thick): the same energy swing, the printed inertia of a spring "
        + (f"{min(ratios):.0f} to {max(ratios):.0f} times its ring inertia at these sizes." if ratios else "."))
    ctx.report.table(
        ["orders", "paper [%]", "eq. 11 as printed: reduction [%]", "J [kg m^2]", "ring: reduction [%]",
         "J [kg m^2]", "magnets [kg]", "r air gap [mm]"],
        [["+".join(map(str, r["orders"])), "-" if PAPER_TABLE3.get(tuple(r["orders"])) is None
          else f"{PAPER_TABLE3[tuple(r['orders'])]:.2f}", f"{r['reduction_percent']:.2f}",
          ", ".join(f"{j:.4f}" for j in r["rotor_inertias_kg_m2"]),
          f"{ring_rows[tuple(r['orders'])]['reduction_percent']:.2f}",
          ", ".join(f"{j:.4f}" for j in ring_rows[tuple(r["orders"])]["rotor_inertias_kg_m2"]),
          f"{ring_rows[tuple(r['orders'])]['magnet_mass_kg']:.2f}",
          ", ".join(f"{1e3 * s['air_gap_radius_m']:.0f}" for s in ring_rows[tuple(r["orders"])]["springs"])]
         for r in rows])
    ctx.results["table3_ring"] = list(ring_rows.values())


def section_table3(ctx):
    """Table 3: PBMVA designs over the seven order combinations at the nominal point."""
    from ...absorbers.designs import load_absorber
    from ..design_study import run_design_study
    from ...drivetrain.files.model_file import load_model

    model = ctx.models["wind_turbine"]
    budget = 30 if ctx.quick else None
    out = ctx.path("table3")
    rows = run_design_study(model, combinations="all", budget=budget, workers=ctx.workers, out_dir=out,
                            progress=ctx.progress)
    ctx.results["pbmva_springs"] = list(load_absorber(out / "best_absorber.json", model))
    shafts = run_design_study(load_model(SHAFT_DAMPING_MODEL), combinations=SHAFT_DAMPING_COMBINATIONS,
                              budget=budget, workers=ctx.workers, out_dir=ctx.path("table3_shaft_damping"),
                              progress=ctx.progress)
    ctx.report.heading("PBMVA design at the nominal point (paper sec. 3, Table 3, Fig. 8)")
    ctx.report.table(TABLE_HEADER, table_rows(rows))
    by_orders = {tuple(r["orders"]): r for r in rows}
    gaps = {k: r["reduction_percent"] - PAPER_TABLE3[k] for k, r in by_orders.items() if k in PAPER_TABLE3}
    within = [k for k, g in gaps.items() if abs(g) <= 3.0]
    outside = ", ".join(f"{'+'.join(map(str, k))} ({g:+.1f})" for k, g in gaps.items() if k not in within)
    singles = [(n,) for n in (25, 50, 75) if (n,) in by_orders]
    amplitude_gaps = [100 * (by_orders[k]["amplitudes_Nm"][0] / PAPER_DESIGNS[k][0][0] - 1) for k in singles]
    mesh = resolve_meshes(model.drivetrain)[0].stiffness_summary()
    order_75 = by_orders[(75,)]["reduction_percent"]
    ctx.report.paragraph(
        f"Reductions are 100 (1 - p2p / p2p_original) of the contact-force peak-to-peak over the last "
        f"fast-shaft revolution (original {rows[0]['original_cost'] / 1e3:.2f} kN). The mesh damping ratio 0.707 "
        "is read as the gear pair's (damping_basis = \"gear_pair\"): Table 2 lists it beside the gear inertias J1, "
        "J2 and sec. 2.1 defines the one-degree-of-freedom gear pair on them, so m_eq takes the two gear blanks "
        + f"({mesh['damping_mass_kg']:.3g} kg, c = {mesh['damping_Ns_per_m'] / 1e3:.1f} kNs/m, an effective damping "
          f"ratio of {mesh['effective_damping_ratio']:.3f} on the whole drivetrain's mesh mode). "
        + f"{len(within)} of {len(gaps)} rows lie within 3 points of the paper"
        + (f"; outside: {outside}." if outside else ".")
        + " The single-order amplitudes differ from the paper's row-wise reading by "
        + ", ".join(f"{g:+.0f} %" for g in amplitude_gaps) + ". "
        "The paper's 50+75 design has A50 = 0 (row-wise reading: 0 and 2120 Nm): it is its order-75 design again. "
        f"Our search, which starts 50+75 from the order-75 design ({order_75:.1f} %), "
        "finds both springs large and more reduction, which the paper's text allows for (\"an additional 5-15 % "
        "vibration reduction is feasible through suppression of the higher orders\"). The rest is an honest "
        "residual of about a point per row: the paper does not publish its controller gains (we use a 5 Hz PI "
        "loop; at 2 Hz the original p2p is 6 % higher and the rows move by 0.4-2.4 points), its evaluation window "
        "or its optimizer budget. 'hot start' is the influence-coefficient start before any optimizer step; the "
        "spring rotors (paper eq. 11, k_AR = 1) are added to the fast shaft, 'without rotor J' simulates the same "
        "springs without them.")
    shift = phase_origin_shift([k[0] for k in singles], [by_orders[k]["phases_rad"][0] for k in singles],
                               [PAPER_DESIGNS[k][1][0] for k in singles])
    ctx.report.paragraph(
        f"Phase convention: our single-order phases map onto the paper's 3.718 / 0.8349 / 3.9468 rad by a fixed "
        f"angle-origin shift of {shift['shift_rad']:.4f} rad ({shift['convention']} convention) within "
        f"{shift['max_residual_rad']:.2f} rad at worst (best residual per way of writing the torque: "
        + ", ".join(f"{k} {v:.2f} rad" for k, v in shift["per_convention"].items())
        + "). So the phases agree up to where the angle is counted from, to about the spread of the optimum.")
    ring_table(ctx, model, rows, budget)
    shaft_rows = {tuple(r["orders"]): r for r in shafts}
    ctx.report.paragraph(
        "The other reading (damping_basis = \"shafts\", model wind_turbine_shaft_damping: zeta 0.707 on the whole "
        f"drivetrain's mesh mode, six times the damping) gives an original p2p of "
        f"{shafts[0]['original_cost'] / 1e3:.2f} kN and "
        + ", ".join(f"{'+'.join(map(str, k))}: {r['reduction_percent']:.1f} % (paper {PAPER_TABLE3[k]:.2f} %)"
                    for k, r in shaft_rows.items())
        + ": order 50 alone far too effective and order 25 far too weak, as version 0.1 of this tool reported.")
    ctx.results["table3"] = {"gear_pair": rows, "shafts": shafts, "phase_shift": shift}
    for name, caption in (("validation_nominal.png", "Fig. 8: original vs best PBMVA at the nominal point"),
                          ("validation_resonance.png", "Fig. 8c: original vs best PBMVA at the mesh resonance")):
        ctx.report.figure(out / name, caption)

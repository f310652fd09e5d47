"""The paper's helical conjecture: does the PBMVA perform better on helical gears?

The paper's conclusion expects the absorber to do better on helical gears, whose mesh stiffness is
smoother. This study takes the wind-turbine pair, cuts it at helix angles 0, 10, 20 and 30 deg with
the same transverse module (8 mm), transverse pressure angle (20 deg) and face width (20 mm), so that
pitch and base radii, inertias and the transverse contact ratio stay those of the spur pair and only
the helix changes: the overlap ratio smooths K_m, and ISO 6336-1 lowers K_ave by cos(beta) and the
virtual tooth numbers. For each angle it designs a PBMVA for order 25 and for 25+50+75 at the nominal
point with the Table 3 optimizer and reports the original ripple and the reduction, relative and
absolute.

Example
-------
>>> model = helical_variant(load_model("models/wind_turbine.toml"), 30.0)
>>> round(model.drivetrain["pinion"].geometry.transverse_module, 6)
0.008
"""

from __future__ import annotations

import dataclasses
import math

from ...drivetrain.description import components as c
from ...drivetrain.plant.mesh_resolution import resolve_meshes
from ...drivetrain.files.model_file import load_model
from ...files import write_json

HELIX_ANGLES_DEG = (0.0, 10.0, 20.0, 30.0)
"""Helix angles of the study [deg]."""

CONFIGURATIONS = ((25,), (25, 50, 75))
"""Order configurations designed at each angle."""


def helical_variant(model, helix_angle_deg: float):
    """The model with every gear cut at ``helix_angle_deg`` [deg], transverse geometry kept.

    The normal module becomes ``m_t cos(beta)``, the normal pressure angle ``atan(tan(alpha_t) cos(beta))``
    and the addendum and dedendum coefficients grow by ``1 / cos(beta)``, so that the transverse module,
    pressure angle and tooth heights (and with them the radii, inertias and transverse contact ratio) do
    not change.
    """
    beta = math.radians(helix_angle_deg)

    def cut(gear: c.Gear) -> c.Gear:
        g = gear.geometry
        geometry = dataclasses.replace(
            g, helix_angle=beta, module=g.transverse_module * math.cos(beta),
            pressure_angle=math.atan(math.tan(g.transverse_pressure_angle) * math.cos(beta)),
            addendum_coefficient=g.addendum_coefficient / math.cos(beta),
            dedendum_coefficient=g.dedendum_coefficient / math.cos(beta))
        return dataclasses.replace(gear, geometry=geometry)

    dt = model.drivetrain
    gears = [cut(g) for g in dt.of_type(c.Gear)]
    name = f"{model.name}_helix{helix_angle_deg:g}"
    drivetrain = dt.replace(add=gears, remove_types=(c.Gear,), name=name)
    return dataclasses.replace(model, name=name, drivetrain=drivetrain)


def helical_study(out, helix_angles=HELIX_ANGLES_DEG, budget: int | None = None, workers=None,
                  progress: bool = True, model=None, configurations=CONFIGURATIONS) -> list:
    """Original ripple and PBMVA reduction of the wind-turbine pair at each helix angle.

    Parameters
    ----------
    out : str or Path
        Folder of the study; each angle's design study goes into ``helix_<angle>/``.
    helix_angles : sequence of float
        [deg]
    budget : int, optional
        Evaluations per configuration (default: the optimizer's).
    workers : int, optional
    progress : bool
    model : Model, optional
        Default: the shipped wind-turbine model.
    configurations : sequence of tuple
        Order configurations designed at each angle (default :data:`CONFIGURATIONS`).

    Returns
    -------
    list of dict
        Per angle and configuration: ``helix_angle_deg``, ``overlap_ratio``, ``k_ave_N_per_m``,
        ``k_ripple_percent`` ((max - min) / mean of K_m), ``orders``, ``original_p2p_N``,
        ``pbmva_p2p_N``, ``reduction_percent``, ``reduction_N``.
    """
    from pathlib import Path

    from ..design_study import run_design_study

    out = Path(out)
    model = load_model("wind_turbine") if model is None else model
    rows = []
    for angle in helix_angles:
        variant = helical_variant(model, angle)
        summary = resolve_meshes(variant.drivetrain)[0].stiffness_summary()
        table = run_design_study(variant, combinations=list(configurations), budget=budget, workers=workers,
                                 out_dir=out / f"helix_{angle:g}", progress=progress)
        for row in table:
            original = row["original_cost"]
            rows.append({
                "helix_angle_deg": float(angle), "overlap_ratio": summary["overlap_ratio"],
                "k_ave_N_per_m": summary["k_ave_N_per_m"],
                "k_ripple_percent": 100 * (summary["k_max_N_per_m"] - summary["k_min_N_per_m"])
                / summary["k_mean_N_per_m"],
                "orders": list(row["orders"]), "original_p2p_N": original, "pbmva_p2p_N": row["cost_N"],
                "reduction_percent": row["reduction_percent"], "reduction_N": original - row["cost_N"]})
    write_json(out / "helical.json", rows)
    return rows


def plot_helical(rows, path):
    """Original p2p, and the PBMVA's p2p reduction as a share of the original [%] and as the force it
    takes off [kN], against the helix angle; one legend for the designs, below the panels."""
    from matplotlib.figure import Figure

    from ...drivetrain.results.plots import save_figure

    fig = Figure(figsize=(12, 4.0), layout="constrained")
    axes = fig.subplots(1, 3)
    originals = {r["helix_angle_deg"]: r["original_p2p_N"] for r in rows}
    axes[0].plot(list(originals), [v / 1e3 for v in originals.values()], "ko-", label="original (no absorber)")
    for orders in sorted({tuple(r["orders"]) for r in rows}):
        mine = [r for r in rows if tuple(r["orders"]) == orders]
        label = "PBMVA orders " + "+".join(map(str, orders))
        angles = [r["helix_angle_deg"] for r in mine]
        axes[1].plot(angles, [r["reduction_percent"] for r in mine], "o-", label=label)
        axes[2].plot(angles, [r["reduction_N"] / 1e3 for r in mine], "o-", label=label)
    axes[0].set(ylabel="contact-force p2p [kN]", title="Original contact-force p2p")
    axes[1].set(ylabel="reduction [% of the original p2p]", title="Relative reduction")
    axes[2].set(ylabel="original minus PBMVA p2p [kN]", title="Absolute reduction")
    for ax in axes:
        ax.set_xlabel("helix angle [deg]")
        ax.grid(True, alpha=0.3)
    handles = [h for ax in (axes[0], axes[1]) for h in ax.get_legend_handles_labels()[0]]
    fig.legend(handles=handles, loc="outside lower center", ncols=len(handles), frameon=False)
    return save_figure(fig, path)


def verdict(rows) -> str:
    """A plain statement of whether the PBMVA does better on helical gears, from the rows: each helix
    angle against the spur pair (0 deg), in relative (points of reduction) and absolute (kN) terms."""
    sentences = []
    for orders in sorted({tuple(r["orders"]) for r in rows}):
        mine = sorted((r for r in rows if tuple(r["orders"]) == orders), key=lambda r: r["helix_angle_deg"])
        spur, helical = mine[0], mine[1:]
        angles = "/".join(f"{r['helix_angle_deg']:g}" for r in helical)

        def compared(key, scale, unit, digits):
            gaps = [r[key] - spur[key] for r in helical]
            better = [f"{r['helix_angle_deg']:g}" for r, g in zip(helical, gaps) if g > 0]
            where = ("at every helix angle" if len(better) == len(helical) else
                     f"at {', '.join(better)} deg only" if better else "at no helix angle")
            values = "/".join(f"{r[key] / scale:.{digits}f}" for r in helical)
            return (f"{spur[key] / scale:.{digits}f} {unit} at 0 deg against {values} {unit} at {angles} deg: "
                    f"more {where}")

        sentences.append(f"PBMVA {'+'.join(map(str, orders))}, relative: {compared('reduction_percent', 1.0, '%', 1)}; "
                         f"absolute: {compared('reduction_N', 1e3, 'kN', 2)}.")
    return " ".join(sentences)


def section_helical(ctx):
    """The helical conjecture: the wind-turbine pair at helix angles 0-30 deg, original vs PBMVA."""
    rows = helical_study(ctx.path("helical"), budget=30 if ctx.quick else None, workers=ctx.workers,
                         progress=ctx.progress, model=ctx.models["wind_turbine"])
    ctx.results["helical"] = rows
    figure = ctx.path("fig_helical.png")
    plot_helical(rows, figure)
    report = ctx.report
    report.heading("The helical conjecture (paper sec. 4)")
    report.paragraph(
        "The paper's conclusion expects the PBMVA to perform better on helical gears, whose stiffness is smoother. "
        "The wind-turbine pair is cut at each helix angle with its transverse module (8 mm), transverse pressure "
        "angle (20 deg) and face width (20 mm) kept, so radii, inertias and the transverse contact ratio are the spur "
        "pair's; K_m over the face width is the limit of thin staggered spur slices (Cai-Hayashi per slice). "
        "Each angle gets its own PBMVA design at the nominal point (same optimizer and budget as Table 3).")
    report.table(["helix [deg]", "overlap ratio [-]", "K_ave [N/um]", "K_m ripple [%]", "orders",
                  "original p2p [kN]", "PBMVA p2p [kN]", "reduction [%]", "reduction [kN]"],
                 [[f"{r['helix_angle_deg']:g}", f"{r['overlap_ratio']:.3f}", f"{r['k_ave_N_per_m'] / 1e6:.1f}",
                   f"{r['k_ripple_percent']:.1f}", "+".join(map(str, r["orders"])), f"{r['original_p2p_N'] / 1e3:.2f}",
                   f"{r['pbmva_p2p_N'] / 1e3:.2f}", f"{r['reduction_percent']:.1f}", f"{r['reduction_N'] / 1e3:.2f}"]
                  for r in rows])
    report.paragraph(verdict(rows))
    report.figure(figure, "Original contact-force p2p and PBMVA reduction against the helix angle")

"""What the validation sections of ``pbmva reproduce`` share: the model, the grids of the full
and the quick study, the figure titles, and the five systems built once per study.

The PBMVA comes from ``ctx.results["pbmva_springs"]`` (a list of
:class:`~pbmva_exudyn.drivetrain.description.components.MagneticSpring`, put there by the design study); without it
the first section that needs it designs one with :func:`~pbmva_exudyn.absorbers.optimization.optimize`
on a short budget. The five systems are built once
(:func:`~pbmva_exudyn.absorbers.systems.named_systems`) and kept in ``ctx.results``, so the sections run
in any order.

Example
-------
>>> fmt(None), speeds([500.0, 750.0])
('-', '500, 750')
"""

from __future__ import annotations

import os

import numpy as np

from ..absorbers.systems import ActiveSettings, named_systems

MODEL = "wind_turbine"

FULL = {"speed_fractions": tuple(np.round(np.linspace(0.5, 1.0, 11), 3)), "torque_fractions": (0.5, 0.75, 1.0),
        "low_speed_fractions": (0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45), "budget": 120, "ramp_time": None}
"""Grids of the full study; ``ramp_time`` None: the model's run-up."""

QUICK = {"speed_fractions": (0.5, 0.6, 0.7, 0.8, 0.9, 1.0), "torque_fractions": (0.5, 1.0),
         "low_speed_fractions": (0.1, 0.2, 0.3, 0.4), "budget": 30, "ramp_time": 1.5}
"""Grids of ``pbmva reproduce --quick``."""

FIGURE_TITLES = {"original": "Fig. 9a: original system", "pbmva": "Fig. 9b: 1-3 mesh-order PBMVA",
                 "pbmva_active": "Fig. 9c: PBMVA with low-speed active torque ripple suppression",
                 "tmd": "Fig. 9d: Den Hartog TMD (consistent tuning)",
                 "tmd_paper": "Second TMD: the paper's printed values (c = 254.22 Nms/rad)"}


def plan(ctx) -> dict:
    return QUICK if ctx.quick else FULL


def workers(ctx) -> int:
    return ctx.workers or os.cpu_count() or 1


def fmt(value, digits=4):
    return "-" if value is None or not np.isfinite(value) else f"{value:.{digits}g}"


def speeds(values) -> str:
    return ", ".join(f"{v:.0f}" for v in values) if len(values) else "none"


def pbmva_springs(ctx, model) -> tuple:
    """The design study's PBMVA, or one designed here on a short budget (recorded in the report)."""
    springs = ctx.results.get("pbmva_springs")
    if springs:
        ctx.results.setdefault("comparison_pbmva_source", "the design-study section of this run")
        return tuple(springs)
    from ..absorbers.optimization import optimize

    orders = tuple(model.absorber.orders)
    budget = plan(ctx)["budget"]
    result = optimize(model, combinations=[orders], budget=budget, workers=workers(ctx), progress=ctx.progress)
    best = result.best
    springs = best.design.elements()
    ctx.results["pbmva_springs"] = list(springs)
    ctx.results["comparison_pbmva_source"] = (
        f"designed by this section (no design-study result): optimize(), orders {'+'.join(map(str, orders))}, "
        f"budget {budget} evaluations, {best.reduction_percent:.1f} % contact-force p2p reduction at the nominal point")
    return tuple(springs)


def systems(ctx) -> dict:
    """The five systems, built once per study."""
    if "comparison_systems" not in ctx.results:
        model = ctx.models[MODEL]
        ctx.results["comparison_systems"] = named_systems(model, pbmva_springs(ctx, model), ActiveSettings())
    return ctx.results["comparison_systems"]


def figure(ctx, path, caption):
    ctx.report.figure(ctx.path(path), caption)

"""``pbmva reproduce`` sections of the validation (paper sec. 4, Figs. 8c, 9).

Each ``section_*`` takes the :class:`~pbmva_exudyn.study.StudyContext`, writes its files into
``ctx.out`` and adds its headings, tables, statements and figures to ``ctx.report``. They
read the PBMVA from ``ctx.results["pbmva_springs"]`` (a list of
:class:`~pbmva_exudyn.components.MagneticSpring`, put there by the design study); without it
the first section that needs it designs one with
:func:`~pbmva_exudyn.optimisation.optimise` on a short budget. The five systems are built
once (:func:`~pbmva_exudyn.systems.named_systems`) and kept in ``ctx.results``, so the
sections run in any order. ``ctx.quick`` shortens the run-up and coarsens the grids.

Files: ``comparison_systems.json``; ``fig8c_validation_resonance.png/.svg``;
``fig9_waterfall_<system>.png/.svg``, ``fig9_order_slices.png/.svg``, ``runups.json``;
``sweep.json``, ``fig_p2p_vs_speed.png/.svg``, ``fig_speed_torque_map.png/.svg``;
``active_low_speed.json``.

Example
-------
>>> from pbmva_exudyn.study import SECTIONS
>>> SECTIONS += study_comparison.SECTIONS  # doctest: +SKIP
"""

from __future__ import annotations

import dataclasses
import os

import numpy as np

from . import comparison as cmp
from . import sweeps
from . import comparison_plots as cplots
from . import scenarios
from .absorbers import DEN_HARTOG, tmd_for_model
from .components import GearMesh, MagneticSpring
from .gear_pair import resolve_meshes
from .design_study import resonance_speed_rpm
from .modal import linear_modes
from .plots import plot_comparison, save_figure
from .results import write_json
from .settings import RPM, RunupSettings
from .systems import PAPER_TMD_VARIANT, ActiveSettings, active_definition, named_systems, tmd_peak_amplification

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


def _plan(ctx) -> dict:
    return QUICK if ctx.quick else FULL


def _workers(ctx) -> int:
    return ctx.workers or os.cpu_count() or 1


def _fmt(value, digits=4):
    return "-" if value is None or not np.isfinite(value) else f"{value:.{digits}g}"


def _speeds(values) -> str:
    return ", ".join(f"{v:.0f}" for v in values) if len(values) else "none"


def _pbmva_springs(ctx, model) -> tuple:
    """The design study's PBMVA, or one designed here on a short budget (recorded in the report)."""
    springs = ctx.results.get("pbmva_springs")
    if springs:
        ctx.results.setdefault("comparison_pbmva_source", "the design-study section of this run")
        return tuple(springs)
    from .optimisation import optimise

    orders = tuple(model.absorber.orders)
    budget = _plan(ctx)["budget"]
    result = optimise(model, combinations=[orders], budget=budget, workers=_workers(ctx), progress=ctx.progress)
    best = result.best
    springs = best.design.elements()
    ctx.results["pbmva_springs"] = list(springs)
    ctx.results["comparison_pbmva_source"] = (
        f"designed by this section (no design-study result): optimise(), orders {'+'.join(map(str, orders))}, "
        f"budget {budget} evaluations, {best.reduction_percent:.1f} % contact-force p2p reduction at the nominal point")
    return tuple(springs)


def _systems(ctx) -> dict:
    """The five systems, built once per study."""
    if "comparison_systems" not in ctx.results:
        model = ctx.models[MODEL]
        ctx.results["comparison_systems"] = named_systems(model, _pbmva_springs(ctx, model), ActiveSettings())
    return ctx.results["comparison_systems"]


def _figure(ctx, path, caption):
    ctx.report.figure(ctx.path(path), caption)


def section_comparison_systems(ctx):
    """The five systems of the comparison: PBMVA, active suppression, TMDs (paper sec. 4)."""
    model = ctx.models[MODEL]
    systems = _systems(ctx)
    springs = systems["pbmva"].of_type(MagneticSpring)
    active = systems["pbmva_active"]["active"]
    settings = ActiveSettings()
    tmds = {name: tmd_for_model(model, variant) for name, variant in (("tmd", DEN_HARTOG),
                                                                      ("tmd_paper", PAPER_TMD_VARIANT))}
    amplification = {name: tmd_peak_amplification(model, d.variant) for name, d in tmds.items()}
    ctx.report.heading("Systems compared (paper sec. 4)")
    ctx.report.paragraph(f"PBMVA: {ctx.results['comparison_pbmva_source']}.")
    rows = [["pbmva", f"magnetic spring n = {s.pole_pairs}",
             f"A = {s.amplitude:.1f} Nm, phi = {s.phase:.4f} rad, J = {s.rotor_inertia:.4g} kg m^2"] for s in springs]
    rows += [["pbmva_active", f"drive torque, order {n}", f"B = {b:.1f} Nm, psi = {p:.4f} rad"]
             for n, b, p in zip(active.orders, active.amplitudes, active.phases)]
    rows.append(["pbmva_active", "crossover, fade start, bandwidth, design speed",
                 f"{active.crossover_speed / RPM:.0f} rpm, {active.fade_start * active.crossover_speed / RPM:.0f} rpm, "
                 f"{active.torque_bandwidth:g} Hz, {settings.design_speed(model) / RPM:.0f} rpm"])
    rows += [[name, f"TMD ({d.variant})", f"J = {d.inertia:g} kg m^2, K = {d.stiffness:.5g} Nm/rad, "
                                          f"c = {d.damping:.5g} Nms/rad"] for name, d in tmds.items()]
    ctx.report.table(["system", "element", "parameters"], rows)
    ctx.report.paragraph("Active low-speed ripple suppression (pbmva_active), as defined in "
                         "pbmva_exudyn.systems: " + active_definition())
    ctx.report.table(["TMD", "c [Nms/rad]", "2-DOF peak amplification max|X1| k1 [-]"],
                     [[name, f"{d.damping:.5g}", f"{amplification[name]:.2f}"] for name, d in tmds.items()])
    ratio = amplification["tmd_paper"] / amplification["tmd"]
    ctx.report.paragraph(
        f"On Den Hartog's own 2-DOF model (primary {model.operating_point.drive_shaft} shaft inertia reflected, tuned "
        f"to order {model.tmd.target_order:g} at {model.operating_point.speed_rpm:g} rpm) the paper's damping "
        f"{tmds['tmd_paper'].damping:g} Nms/rad gives a peak amplification of {amplification['tmd_paper']:.2f}, "
        f"{ratio:.1f} times the {amplification['tmd']:.2f} of the consistent tuning "
        f"(c = {tmds['tmd'].damping:.0f} Nms/rad). Both TMDs are compared below.")
    write_json(ctx.path("comparison_systems.json"), {
        "pbmva_source": ctx.results["comparison_pbmva_source"],
        "pbmva": [dataclasses.asdict(s) for s in springs], "pbmva_active": dataclasses.asdict(active),
        "active_definition": active_definition(),
        "tmd": {name: dict(d.to_dict(), peak_amplification=amplification[name]) for name, d in tmds.items()}})


def section_validation_resonance(ctx):
    """Fig. 8c: original vs PBMVA at the speed where the first mesh order meets the mesh mode."""
    model = ctx.models[MODEL]
    systems = _systems(ctx)
    op = model.operating_point
    speed = resonance_speed_rpm(model.drivetrain, op.drive_shaft)
    point = dataclasses.replace(op, speed=speed * RPM)
    results = {name: scenarios.nominal(systems[name], point, model.controller) for name in ("original", "pbmva")}
    fig = plot_comparison(results, title=f"Fig. 8c: at the mesh resonance, {speed:.0f} rpm, {op.load_torque:g} Nm")
    save_figure(fig, ctx.path("fig8c_validation_resonance"), (".png", ".svg"))

    def p2p(result, kind):
        k = result.in_window()
        if kind == "acceleration":
            return float(np.ptp(np.gradient(result.speeds[result.drive_shaft], result.time)[k]))
        if kind == "speed":
            return float(np.ptp(result.speeds[result.drive_shaft][k]) / RPM)
        return float(np.ptp(getattr(result, kind)[result.mesh.name][k]))

    quantities = (("contact force p2p [kN]", "contact_force", 1e-3),
                  ("transmitted torque p2p [kNm]", "transmitted_torque", 1e-3),
                  (f"{op.drive_shaft} shaft angular acceleration p2p [rad/s^2]", "acceleration", 1.0),
                  (f"{op.drive_shaft} shaft speed p2p [rpm]", "speed", 1.0))
    values = {label: [p2p(results[n], kind) * scale for n in ("original", "pbmva")]
              for label, kind, scale in quantities}
    ctx.report.heading("Validation at the mesh resonance (paper Fig. 8c)")
    ctx.report.table(["quantity", "original", "pbmva", "change [%]"],
                     [[label, _fmt(a), _fmt(b), f"{100 * (b / a - 1):+.1f}"] for label, (a, b) in values.items()])
    force, torque, accel = (values[q[0]] for q in quantities[:3])
    mesh = resolve_meshes(model.drivetrain)[0]
    both = force[1] < force[0] and accel[1] < accel[0]
    ctx.report.paragraph(
        "The first mesh order meets the mesh mode (undamped natural frequency of the linear model) at "
        f"{speed:.0f} rpm. "
        f"There the PBMVA changes the contact-force p2p by {100 * (force[1] / force[0] - 1):+.1f} %, the transmitted "
        f"torque p2p by {100 * (torque[1] / torque[0] - 1):+.1f} % and the drive shaft's angular acceleration p2p by "
        f"{100 * (accel[1] / accel[0] - 1):+.1f} %. The paper reports both the acceleration and the transmitted "
        f"force reduced at resonance: {'so do we' if both else 'we do not find both reduced'}. The mesh damping "
        f"ratio {model.drivetrain.of_type(GearMesh)[0].damping_ratio:g} of the gear pair is "
        f"{mesh.effective_damping_ratio:.3f} of the drivetrain's mesh mode: the resonance is sharp.")
    _figure(ctx, "fig8c_validation_resonance.png",
            f"Fig. 8c: contact force and transmitted torque, original vs PBMVA, {speed:.0f} rpm")


def section_runup_comparison(ctx):
    """Fig. 9: controlled run-ups of all systems, waterfalls on one colour scale, order slices."""
    model = ctx.models[MODEL]
    systems = _systems(ctx)
    plan = _plan(ctx)
    runup = model.runup if plan["ramp_time"] is None else RunupSettings(model.runup.end_speed, plan["ramp_time"])
    analyses = cmp.compare_systems(model, systems, sweep=False, runup=runup, controlled=True,
                                   workers=_workers(ctx), progress=ctx.progress).runups
    ctx.results["comparison_runups"] = analyses
    drawn = cplots.plot_waterfalls(analyses, ctx.out, "fig9_waterfall_", FIGURE_TITLES)
    cplots.plot_slices(analyses, ctx.path("fig9_order_slices"))
    vmin, vmax = cplots.colour_range(analyses)
    write_json(ctx.path("runups.json"), {"colour_range_N": [vmin, vmax],
                                         "systems": {n: a.to_json() for n, a in analyses.items()}})
    first = analyses["original"]
    orders = [f"{o:g}" for o in first.orders]
    nominal_rpm = model.operating_point.speed_rpm
    ctx.report.heading("Validation run-ups (paper Fig. 9)")
    s = first.settings
    ctx.report.paragraph(
        f"Run-up {s['end_speed_rpm']:g} rpm in {s['ramp_time_s']:g} s under {s['load_torque_Nm']:g} Nm, the PI speed "
        f"controller (Kp {s['kp_Nms_per_rad']:.4g} Nms/rad, Ki {s['ki_Nm_per_rad']:.4g} Nm/rad, "
        f"{s['bandwidth_Hz']:g} Hz) "
        "following the ramp: with an ideal speed source the drive shaft, which carries the absorbers, would be held "
        f"and no absorber could act. Waterfalls of the contact force (mean removed), one colour scale for all systems: "
        f"{vmin / 1e3:.3g} to {vmax / 1e3:.3g} kN, logarithmic. Order slices from order maps over blocks of "
        f"{cmp.REVOLUTIONS_PER_BLOCK} revolutions; the order spectra per speed bin are in runups.json.")
    rows = []
    for name, a in analyses.items():
        m = a.metrics
        rows.append([name, f"{a.settings['start_speed_rpm']:.1f}",
                     *[f"{m['order_peaks_N'][o] / 1e3:.2f} @ {m['order_peak_speeds_rpm'][o]:.0f}" for o in orders],
                     f"{a.at_speed(float(orders[0]), nominal_rpm) / 1e3:.2f}",
                     f"{m['contact_force_max_N'] / 1e3:.1f} @ {m['contact_force_max_speed_rpm']:.0f}",
                     f"{a.settings['wall_time_s']:.1f}"])
    ctx.report.table(["system", "start [rpm]", *[f"order {o} peak [kN] @ [rpm]" for o in orders],
                      f"order {orders[0]} near {nominal_rpm:g} rpm [kN]", "max contact force [kN] @ [rpm]",
                      "wall time [s]"], rows)
    late = [n for n, a in analyses.items() if a.settings["start_speed_rpm"] > 0]
    if late:
        ctx.report.paragraph(
            f"{', '.join(late)}: the start from rest failed (the drive shaft starts at angle 0 on a jump of the mesh "
            "stiffness and the drive's cancelling torque leaves it sitting there; the Newton iteration does not "
            f"converge), so this run-up starts from {cmp.START_SPEED_FRACTION:.0%} of the end speed.")
    for name in analyses:
        _figure(ctx, f"fig9_waterfall_{name}.png", f"{FIGURE_TITLES[name]} (colour range "
                f"{drawn[name]['vmin_N'] / 1e3:.3g}-{drawn[name]['vmax_N'] / 1e3:.3g} kN)")
    _figure(ctx, "fig9_order_slices.png", f"Orders {', '.join(orders)} of the contact force against speed, all systems")


def section_sweep_comparison(ctx):
    """Steady-state sweep 50-100 % speed x torque: p2p against speed, speed-torque map, sweep.json."""
    model = ctx.models[MODEL]
    systems = _systems(ctx)
    plan = _plan(ctx)
    sweep = cmp.compare_systems(model, systems, runups=False, speed_fractions=plan["speed_fractions"],
                                torque_fractions=plan["torque_fractions"], workers=_workers(ctx),
                                progress=ctx.progress).sweep
    ctx.results["comparison_sweep"] = sweep
    write_json(ctx.path("sweep.json"), {"model": model.name, **sweep.to_json()})
    cplots.plot_p2p(sweep, ctx.path("fig_p2p_vs_speed"))
    cplots.plot_speed_torque_map(sweep, ctx.path("fig_speed_torque_map"))
    names = list(systems)
    torque = sweep.torque_Nm[sweep.nominal_torque_index]
    original = sweep.metric("original", "contact_force_p2p_N")
    ctx.report.heading("Steady-state sweep over speed and torque")
    ctx.report.paragraph(
        f"Nominal scenario (PI-controlled motor, load, whole revolutions after settling) at "
        f"{len(sweep.speed_fractions)} speeds x {len(sweep.torque_fractions)} torques, "
        f"{len(names) * sweep.speed_rpm.size * sweep.torque_Nm.size} runs in {sweep.wall_time_s:.1f} s on "
        f"{sweep.workers} worker(s). Contact-force p2p [kN] at {torque:.0f} Nm, change against the original in "
        "brackets:")
    rows = []
    for j, rpm in enumerate(sweep.speed_rpm):
        row = [f"{rpm:.0f}"]
        for name in names:
            value = sweep.metric(name, "contact_force_p2p_N")[j]
            change = "" if name == "original" else f" ({100 * (value / original[j] - 1):+.1f} %)"
            row.append(_fmt(value / 1e3) + change)
        rows.append(row)
    ctx.report.table(["speed [rpm]", *names], rows)
    first = sweeps.absorber_verdict(sweep, "tmd")["order"]
    rows = [[f"{rpm:.0f}", *[_fmt(sweep.metric(n, f"order_{first}")[j] / 1e3) for n in names]]
            for j, rpm in enumerate(sweep.speed_rpm)]
    ctx.report.paragraph(f"Order {first} amplitude of the contact force [kN] at {torque:.0f} Nm:")
    ctx.report.table(["speed [rpm]", *names], rows)
    _pbmva_statements(ctx, sweep)
    _tmd_statements(ctx, sweep, model, systems)
    retried = sum(p["retried"] for rows_ in sweep.points.values() for row in rows_ for p in row)
    failed = sum(p["error"] is not None for rows_ in sweep.points.values() for row in rows_ for p in row)
    if retried or failed:
        ctx.report.paragraph(f"{retried} points were run again with twice the steps per period after a Newton "
                             f"failure; {failed} failed twice and are left out (None in sweep.json).")
    _figure(ctx, "fig_p2p_vs_speed.png", f"Contact-force p2p and order {first} against speed, {torque:.0f} Nm")
    _figure(ctx, "fig_speed_torque_map.png", "Speed-torque map: p2p of the original, p2p change of each absorber")


def _pbmva_statements(ctx, sweep):
    verdict = sweeps.absorber_verdict(sweep, "pbmva")
    reduction = np.asarray(verdict["p2p_reduction_percent"])
    torque = sweep.torque_Nm[sweep.nominal_torque_index]
    if not verdict["worse_p2p_speeds_rpm"]:
        text = (f"The PBMVA lowers the contact-force p2p against the original at every speed of the sweep at "
                f"{torque:.0f} Nm: by {np.nanmin(reduction):.1f} % (at {sweep.speed_rpm[np.nanargmin(reduction)]:.0f} "
                f"rpm) to {np.nanmax(reduction):.1f} % (at {sweep.speed_rpm[np.nanargmax(reduction)]:.0f} rpm).")
    else:
        text = (f"The PBMVA does not lower the contact-force p2p at every speed at {torque:.0f} Nm: it is higher than "
                f"the original at {_speeds(verdict['worse_p2p_speeds_rpm'])} rpm.")
    others, any_worse = [], False
    for i, t in enumerate(sweep.torque_Nm):
        if i == sweep.nominal_torque_index:
            continue
        change = 100 * (sweep.metric("pbmva", "contact_force_p2p_N", i)
                        / sweep.metric("original", "contact_force_p2p_N", i) - 1)
        worse = sweep.speed_rpm[change > 0]
        any_worse = any_worse or worse.size > 0
        others.append(f"at {t:.0f} Nm it is higher than the original at {_speeds(worse)} rpm (up to "
                      f"{np.nanmax(change):+.1f} %)" if worse.size else f"at {t:.0f} Nm it is lower at every speed")
    if others:
        text += " Its springs are designed for one load: " + "; ".join(others) + "."
        if any_worse:
            text += " The mesh ripple scales with the load, the springs' torque does not."
    worse_order = verdict.get("worse_order_speeds_rpm", [])
    if worse_order:
        text += (f" Its order-{verdict['order']} line is above the original's at {_speeds(worse_order)} rpm "
                 f"({torque:.0f} Nm): the springs are optimised for the p2p at the nominal point, not for one order.")
    ctx.report.paragraph(text)


def _modes_sentence(name, plant, original) -> str:
    def listed(modes):
        return ", ".join(f"{f:.0f} Hz ({z:.2f})" for f, z in zip(modes.frequencies, modes.damping_ratios) if f > 0)

    return (f"With {name} the linear model's modes (damped frequency, damping ratio) are "
            f"{listed(linear_modes(plant))}, against the original's {listed(linear_modes(original))}.")


def _tmd_statements(ctx, sweep, model, systems):
    verdicts = {name: sweeps.absorber_verdict(sweep, name) for name in ("tmd", "tmd_paper")}
    rows = []
    for name, v in verdicts.items():
        rows.append([name, f"{v['order_reduction_at_nominal_percent']:.1f}", _speeds(v["worse_order_speeds_rpm"]),
                     f"{v['worst_order_speed_rpm']:.0f} ({v['worst_order_ratio']:.2f}x)",
                     _speeds(v["worse_p2p_speeds_rpm"]), f"{tmd_peak_amplification(model, _variant(name)):.2f}"])
    order = verdicts["tmd"]["order"]
    nominal = verdicts["tmd"]["nominal_speed_rpm"]
    ctx.report.table(["TMD", f"order {order} reduction at {nominal:.0f} rpm [%]",
                      f"speeds with order {order} above the original [rpm]",
                      f"worst speed [rpm] (order {order} over the original)",
                      "speeds with p2p above the original [rpm]", "2-DOF peak amplification [-]"], rows)
    sentences = []
    for name, v in verdicts.items():
        s = (f"{name} lowers order {order} at its tuning speed {nominal:.0f} rpm by "
             f"{v['order_reduction_at_nominal_percent']:.1f} %")
        if v["worse_p2p_speeds_rpm"]:
            s += f"; its contact-force p2p is above the original at {_speeds(v['worse_p2p_speeds_rpm'])} rpm"
        else:
            s += "; this sweep found no speed where its contact-force p2p is above the original's"
        if v["worse_order_speeds_rpm"]:
            s += (f"; its order-{order} amplitude is above the original's at "
                  f"{_speeds(v['worse_order_speeds_rpm'])} rpm, up to {v['worst_order_ratio']:.2f} times at "
                  f"{v['worst_order_speed_rpm']:.0f} rpm")
        else:
            s += f"; its order-{order} amplitude is nowhere above the original's"
        sentences.append(s + f". {_modes_sentence(name, systems[name], systems['original'])}")
    paper, consistent = verdicts["tmd_paper"], verdicts["tmd"]
    at_tuning = (paper["order_reduction_at_nominal_percent"], consistent["order_reduction_at_nominal_percent"])
    worst = (paper["worst_order_ratio"], consistent["worst_order_ratio"])
    both = ("with either damping" if min(worst) > 1 else
            "only with the paper's damping" if worst[0] > 1 else "with neither damping")
    sentences.append(
        f"How much of the paper's TMD verdict comes from its low damping: off the tuning speed the order-{order} "
        f"amplitude rises to {worst[0]:.2f}x the original's with the paper's c and to {worst[1]:.2f}x with the "
        f"consistent Den Hartog damping, so the amplification is there {both}"
        + (f" and the low damping makes it {worst[0] / worst[1]:.2f} times larger" if min(worst) > 1 else "")
        + f"; at the tuning speed the paper's TMD removes {at_tuning[0]:.1f} % of order {order}, the consistent one "
        f"{at_tuning[1]:.1f} %.")
    ctx.report.paragraph(" ".join(sentences))


def _span(values, signed=False) -> str:
    low, high = float(np.nanmin(values)), float(np.nanmax(values))
    form = "+.1f" if signed else ".1f"
    return f"{low:{form}}" if abs(high - low) < 0.05 else f"{low:{form}} to {high:{form}}"


def _variant(name):
    return PAPER_TMD_VARIANT if name == "tmd_paper" else DEN_HARTOG


def section_active_low_speed(ctx):
    """Low-speed active ripple suppression against the plain PBMVA, below and above the crossover."""
    model = ctx.models[MODEL]
    systems = _systems(ctx)
    plan = _plan(ctx)
    chosen = {n: systems[n] for n in ("original", "pbmva", "pbmva_active")}
    low = sweeps.sweep_systems(model, chosen, plan["low_speed_fractions"], (1.0,), workers=_workers(ctx),
                            progress=ctx.progress)
    active = systems["pbmva_active"]["active"]
    crossover = active.crossover_speed / RPM
    metrics = {(n, key): low.metric(n, key) for n in chosen for key in ("contact_force_p2p_N", "order_ripple_rms_N")}
    ctx.report.heading("Low-speed active torque ripple suppression")
    ctx.report.paragraph(
        f"Below the crossover ({crossover:.0f} rpm) at {low.torque_Nm[0]:.0f} Nm. Mesh-order ripple: the RMS of the "
        "contact force's orders " + ", ".join(low.orders) + " (sqrt(sum A_n^2 / 2)), of which the drive cancels "
        f"orders {', '.join(map(str, active.orders))}; p2p: the whole contact-force peak-to-peak.")
    rows = [[f"{rpm:.0f}", *[_fmt(metrics[(n, "order_ripple_rms_N")][j] / 1e3) for n in chosen],
             *[_fmt(metrics[(n, "contact_force_p2p_N")][j] / 1e3) for n in chosen]]
            for j, rpm in enumerate(low.speed_rpm)]
    ctx.report.table(["speed [rpm]", *[f"{n} ripple [kN]" for n in chosen], *[f"{n} p2p [kN]" for n in chosen]], rows)
    ripple_lower = metrics[("pbmva_active", "order_ripple_rms_N")] < metrics[("pbmva", "order_ripple_rms_N")]
    ripple = {n: metrics[(n, "order_ripple_rms_N")] for n in chosen}
    p2p = {n: metrics[(n, "contact_force_p2p_N")] for n in chosen}
    ripple_lower = ripple["pbmva_active"] < ripple["pbmva"]
    p2p_lower = p2p["pbmva_active"] < p2p["pbmva"]
    below_original = low.speed_rpm[p2p["pbmva_active"] < p2p["original"]]
    text = (f"The active variant lowers the mesh-order ripple against the plain PBMVA at "
            f"{'every speed tried' if ripple_lower.all() else _speeds(low.speed_rpm[ripple_lower]) + ' rpm'} below "
            f"the crossover ({_speeds(low.speed_rpm)} rpm), by "
            f"{_span(sweeps.reduction_percent(ripple['pbmva_active'], ripple['pbmva']))} %. Its contact-force p2p "
            f"changes by {_span(100 * (p2p['pbmva_active'] / p2p['pbmva'] - 1), signed=True)} % against the plain "
            f"PBMVA's (lower at {_speeds(low.speed_rpm[p2p_lower])} rpm) and is lower than the original's at "
            f"{_speeds(below_original)} rpm.")
    if not p2p_lower.all():
        text += (f" The drive cancels orders {', '.join(map(str, active.orders))} only; the p2p also holds the "
                 "higher harmonics of the stiffness jumps.")
    sweep = ctx.results.get("comparison_sweep")
    if sweep is not None:
        above = sweep.speed_rpm > crossover
        difference = np.abs(sweep.metric("pbmva_active", "contact_force_p2p_N")
                            - sweep.metric("pbmva", "contact_force_p2p_N"))[above]
        text += (f" Above the crossover (gain 0) the two are the same system: the largest p2p difference over the "
                 f"sweep speeds {_speeds(sweep.speed_rpm[above])} rpm is {np.max(difference, initial=0.0):.3g} N.")
    ctx.report.paragraph(text)
    write_json(ctx.path("active_low_speed.json"), {"model": model.name, "crossover_speed_rpm": crossover,
                                                   **low.to_json()})


SECTIONS = [section_comparison_systems, section_validation_resonance, section_runup_comparison,
            section_sweep_comparison, section_active_low_speed]
"""The sections in report order, for ``study.SECTIONS``."""

"""``pbmva reproduce`` sections over the operating range: the steady-state sweep of all systems
over speed and torque (``sweep.json``, ``fig_p2p_vs_speed``, ``fig_speed_torque_map``) with the
statements on where each absorber helps or harms, and the low-speed active ripple suppression
(``active_low_speed.json``).
"""

from __future__ import annotations


import numpy as np

from ...analysis import comparison as cmp
from ...cluster import workers_text
from .. import comparison_setup as setup
from ...analysis import sweeps
from ...analysis import figures as cplots
from ...absorbers.designs import DEN_HARTOG
from ...drivetrain.plant.modal import linear_modes
from ...files import write_json
from ...drivetrain.description.settings import RPM
from ...absorbers.systems import PAPER_TMD_VARIANT, tmd_peak_amplification


def section_sweep_comparison(ctx):
    """Steady-state sweep 50-100 % speed x torque: p2p against speed, speed-torque map, sweep.json."""
    model = ctx.models[setup.MODEL]
    systems = setup.systems(ctx)
    plan = setup.plan(ctx)
    sweep = cmp.compare_systems(model, systems, runups=False, speed_fractions=plan["speed_fractions"],
                                torque_fractions=plan["torque_fractions"], workers=setup.workers(ctx),
                                progress=ctx.progress).sweep
    ctx.results["comparison_sweep"] = sweep
    write_json(ctx.path("sweep.json"), {"model": model.name, **sweep.to_json()})
    shaft = model.operating_point.drive_shaft
    cplots.plot_p2p(sweep, ctx.path("fig_p2p_vs_speed"), shaft=shaft)
    cplots.plot_speed_torque_map(sweep, ctx.path("fig_speed_torque_map"), shaft=shaft)
    names = list(systems)
    torque = sweep.torque_Nm[sweep.nominal_torque_index]
    original = sweep.metric("original", "contact_force_p2p_N")
    ctx.report.heading("Steady-state sweep over speed and torque")
    ctx.report.paragraph(
        f"Nominal scenario (PI-controlled motor, load, whole revolutions after settling) at "
        f"{len(sweep.speed_fractions)} speeds x {len(sweep.torque_fractions)} torques, "
        f"{len(names) * sweep.speed_rpm.size * sweep.torque_Nm.size} runs in {sweep.wall_time_s:.1f} s on "
        f"{workers_text(sweep.workers)}. Contact-force p2p [kN] at {torque:.0f} Nm, change against the original in "
        "brackets:")
    rows = []
    for j, rpm in enumerate(sweep.speed_rpm):
        row = [f"{rpm:.0f}"]
        for name in names:
            value = sweep.metric(name, "contact_force_p2p_N")[j]
            change = "" if name == "original" else f" ({100 * (value / original[j] - 1):+.1f} %)"
            row.append(setup.fmt(value / 1e3) + change)
        rows.append(row)
    ctx.report.table(["speed [rpm]", *names], rows)
    first = sweeps.absorber_verdict(sweep, "tmd")["order"]
    rows = [[f"{rpm:.0f}", *[setup.fmt(sweep.metric(n, f"order_{first}")[j] / 1e3) for n in names]]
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
    setup.figure(ctx, "fig_p2p_vs_speed.png", f"Contact-force p2p and order {first} against speed, {torque:.0f} Nm")
    setup.figure(ctx, "fig_speed_torque_map.png", "Speed-torque map: contact-force p2p of the original [kN] and "
                 "each absorber's change against it [%], all changes on one colour scale symmetric about 0")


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
                f"the original at {setup.speeds(verdict['worse_p2p_speeds_rpm'])} rpm.")
    others, any_worse = [], False
    for i, t in enumerate(sweep.torque_Nm):
        if i == sweep.nominal_torque_index:
            continue
        change = 100 * (sweep.metric("pbmva", "contact_force_p2p_N", i)
                        / sweep.metric("original", "contact_force_p2p_N", i) - 1)
        worse = sweep.speed_rpm[change > 0]
        any_worse = any_worse or worse.size > 0
        others.append(f"at {t:.0f} Nm it is higher than the original at {setup.speeds(worse)} rpm (up to "
                      f"{np.nanmax(change):+.1f} %)" if worse.size else f"at {t:.0f} Nm it is lower at every speed")
    if others:
        text += " Its springs are designed for one load: " + "; ".join(others) + "."
        if any_worse:
            text += " The mesh ripple scales with the load, the springs' torque does not."
    worse_order = verdict.get("worse_order_speeds_rpm", [])
    if worse_order:
        text += (f" Its order-{verdict['order']} line is above the original's at {setup.speeds(worse_order)} rpm "
                 f"({torque:.0f} Nm): the springs are optimized for the p2p at the nominal point, not for one order.")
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
        rows.append([name, f"{v['order_reduction_at_nominal_percent']:.1f}", setup.speeds(v["worse_order_speeds_rpm"]),
                     f"{v['worst_order_speed_rpm']:.0f} ({v['worst_order_ratio']:.2f}x)",
                     setup.speeds(v["worse_p2p_speeds_rpm"]), f"{tmd_peak_amplification(model, _variant(name)):.2f}"])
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
            s += f"; its contact-force p2p is above the original at {setup.speeds(v['worse_p2p_speeds_rpm'])} rpm"
        else:
            s += "; this sweep found no speed where its contact-force p2p is above the original's"
        if v["worse_order_speeds_rpm"]:
            s += (f"; its order-{order} amplitude is above the original's at "
                  f"{setup.speeds(v['worse_order_speeds_rpm'])} rpm, up to {v['worst_order_ratio']:.2f} times at "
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
    model = ctx.models[setup.MODEL]
    systems = setup.systems(ctx)
    plan = setup.plan(ctx)
    chosen = {n: systems[n] for n in ("original", "pbmva", "pbmva_active")}
    low = sweeps.sweep_systems(model, chosen, plan["low_speed_fractions"], (1.0,), workers=setup.workers(ctx),
                            progress=ctx.progress)
    active = systems["pbmva_active"]["active"]
    crossover = active.crossover_speed / RPM
    metrics = {(n, key): low.metric(n, key) for n in chosen for key in ("contact_force_p2p_N", "order_ripple_rms_N")}
    ctx.report.heading("Low-speed active torque ripple suppression")
    ctx.report.paragraph(
        f"Below the crossover ({crossover:.0f} rpm) at {low.torque_Nm[0]:.0f} Nm. Mesh-order ripple: the RMS of the "
        "contact force's orders " + ", ".join(low.orders) + " (sqrt(sum A_n^2 / 2)), of which the drive cancels "
        f"orders {', '.join(map(str, active.orders))}; p2p: the whole contact-force peak-to-peak.")
    rows = [[f"{rpm:.0f}", *[setup.fmt(metrics[(n, "order_ripple_rms_N")][j] / 1e3) for n in chosen],
             *[setup.fmt(metrics[(n, "contact_force_p2p_N")][j] / 1e3) for n in chosen]]
            for j, rpm in enumerate(low.speed_rpm)]
    ctx.report.table(["speed [rpm]", *[f"{n} ripple [kN]" for n in chosen], *[f"{n} p2p [kN]" for n in chosen]], rows)
    ripple = {n: metrics[(n, "order_ripple_rms_N")] for n in chosen}
    p2p = {n: metrics[(n, "contact_force_p2p_N")] for n in chosen}
    ripple_lower = ripple["pbmva_active"] < ripple["pbmva"]
    p2p_lower = p2p["pbmva_active"] < p2p["pbmva"]
    below_original = low.speed_rpm[p2p["pbmva_active"] < p2p["original"]]
    where = "every speed tried" if ripple_lower.all() else setup.speeds(low.speed_rpm[ripple_lower]) + " rpm"
    text = (f"The active variant lowers the mesh-order ripple against the plain PBMVA at {where} below "
            f"the crossover ({setup.speeds(low.speed_rpm)} rpm), by "
            f"{_span(sweeps.reduction_percent(ripple['pbmva_active'], ripple['pbmva']))} %. Its contact-force p2p "
            f"changes by {_span(100 * (p2p['pbmva_active'] / p2p['pbmva'] - 1), signed=True)} % against the plain "
            f"PBMVA's (lower at {setup.speeds(low.speed_rpm[p2p_lower])} rpm) and is lower than the original's at "
            f"{setup.speeds(below_original)} rpm.")
    if not p2p_lower.all():
        text += (f" The drive cancels orders {', '.join(map(str, active.orders))} only; the p2p also holds the "
                 "higher harmonics of the stiffness jumps.")
    sweep = ctx.results.get("comparison_sweep")
    if sweep is not None:
        above = sweep.speed_rpm > crossover
        difference = np.abs(sweep.metric("pbmva_active", "contact_force_p2p_N")
                            - sweep.metric("pbmva", "contact_force_p2p_N"))[above]
        text += (f" Above the crossover (gain 0) the two are the same system: the largest p2p difference over the "
                 f"sweep speeds {setup.speeds(sweep.speed_rpm[above])} rpm is {np.max(difference, initial=0.0):.3g} N.")
    ctx.report.paragraph(text)
    write_json(ctx.path("active_low_speed.json"), {"model": model.name, "crossover_speed_rpm": crossover,
                                                   **low.to_json()})


SECTIONS = [section_sweep_comparison, section_active_low_speed]
"""The sections in report order."""

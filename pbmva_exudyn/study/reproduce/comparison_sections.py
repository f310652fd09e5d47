"""``pbmva reproduce`` sections of the validation (paper sec. 4, Figs. 8c, 9).

Each ``section_*`` takes the :class:`~pbmva_exudyn.study.reproduce.paper.StudyContext`, writes its files into
``ctx.out`` and adds its headings, tables, statements and figures to ``ctx.report``. They
read the PBMVA from ``ctx.results["pbmva_springs"]`` (a list of
:class:`~pbmva_exudyn.drivetrain.description.components.MagneticSpring`, put there by the design study); without it
the first section that needs it designs one with
:func:`~pbmva_exudyn.absorbers.optimization.optimize` on a short budget. The five systems are built
once (:func:`~pbmva_exudyn.absorbers.systems.named_systems`) and kept in ``ctx.results``, so the
sections run in any order. ``ctx.quick`` shortens the run-up and coarsens the grids.

Files: ``comparison_systems.json``; ``fig8c_validation_resonance.png/.svg``;
``fig9_waterfall_<system>.png/.svg``, ``fig9_order_slices.png/.svg``, ``runups.json``;
``sweep.json``, ``fig_p2p_vs_speed.png/.svg``, ``fig_speed_torque_map.png/.svg``;
``active_low_speed.json``.

Example
-------
>>> from pbmva_exudyn.study.reproduce.paper import SECTIONS
>>> SECTIONS += study_comparison.SECTIONS  # doctest: +SKIP
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ...analysis import comparison as cmp
from .. import comparison_setup as setup
from ...analysis import runup as runup_mod
from ...analysis import figures as cplots
from ...drivetrain.solve import scenarios
from ...absorbers.designs import DEN_HARTOG, tmd_for_model
from ...drivetrain.description.components import GearMesh, MagneticSpring
from ...drivetrain.plant.mesh_resolution import resolve_meshes
from ...drivetrain.plant.modal import linear_modes
from ..design_study import resonance_speed_rpm
from ...drivetrain.results.plots import ZOOM_MESH_PERIODS, plot_comparison, save_figure
from ...files import write_json
from ...drivetrain.description.settings import RPM, RunupSettings
from ...absorbers.systems import PAPER_TMD_VARIANT, ActiveSettings, active_definition, tmd_peak_amplification


def section_comparison_systems(ctx):
    """The five systems of the comparison: PBMVA, active suppression, TMDs (paper sec. 4)."""
    model = ctx.models[setup.MODEL]
    systems = setup.systems(ctx)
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
                         "pbmva_exudyn.absorbers.systems: " + active_definition())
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
    model = ctx.models[setup.MODEL]
    systems = setup.systems(ctx)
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
                     [[label, setup.fmt(a), setup.fmt(b), f"{100 * (b / a - 1):+.1f}"]
                      for label, (a, b) in values.items()])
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
    setup.figure(ctx, "fig8c_validation_resonance.png",
                 f"Fig. 8c: contact force and transmitted torque, original vs PBMVA, {speed:.0f} rpm: the evaluation "
                 f"window and a zoom on its first {ZOOM_MESH_PERIODS} mesh periods")


def section_runup_comparison(ctx):
    """Fig. 9: controlled run-ups of all systems, waterfalls on one colour scale, order slices."""
    model = ctx.models[setup.MODEL]
    systems = setup.systems(ctx)
    plan = setup.plan(ctx)
    runup = model.runup if plan["ramp_time"] is None else RunupSettings(model.runup.end_speed, plan["ramp_time"])
    analyses = cmp.compare_systems(model, systems, sweep=False, runup=runup, controlled=True,
                                   workers=setup.workers(ctx), progress=ctx.progress).runups
    ctx.results["comparison_runups"] = analyses
    # the run-up analyses do not carry the modes: the linear model of each system gives them (above 1 Hz: not
    # the rigid-body mode)
    modes = {name: [float(f) for f in linear_modes(systems[name]).natural_frequencies if f > 1.0] for name in analyses}
    drawn = cplots.plot_waterfalls(analyses, ctx.out, "fig9_waterfall_", setup.FIGURE_TITLES, modes)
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
        f"{runup_mod.REVOLUTIONS_PER_BLOCK} revolutions; the order spectra per speed bin are in runups.json.")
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
            f"converge), so this run-up starts from {runup_mod.START_SPEED_FRACTION:.0%} of the end speed.")
    first_order = first.orders[0]
    for name in analyses:
        crossings = ", ".join(f"{f:.0f} Hz (order {first_order:g} at {60 * f / first_order:.0f} rpm)"
                              for f in modes[name])
        setup.figure(ctx, f"fig9_waterfall_{name}.png", f"{setup.FIGURE_TITLES[name]} (colour range "
                     f"{drawn[name]['vmin_N'] / 1e3:.3g}-{drawn[name]['vmax_N'] / 1e3:.3g} kN, logarithmic; "
                     f"dotted: linear modes {crossings})")
    setup.figure(ctx, "fig9_order_slices.png",
                 f"Orders {', '.join(orders)} of the contact force against speed, all systems")


SECTIONS = [section_comparison_systems, section_validation_resonance, section_runup_comparison]
"""The sections in report order."""

"""The 6-DOF study: does the PBMVA still reduce the bearing forces, and how much passes through its own path?

The paper names the reactive forces in the gearbox bearings as a major source of tonalities and
leaves "a fully coupled dynamic model of drivetrain and magnetic spring" to future work. This
study takes the wind-turbine pair on the NREL 5 MW high-speed-stage bearings
(``models/wind_turbine_bearings.toml``), the PBMVA designed on the torsional model (Table 3's
best design when ``reproduce`` has one, else a 25+50+75 design of this study's own budget) with
its rotors overhung on the generator side of the pinion shaft (:data:`ROTOR_POSITION`), and
compares the original and the PBMVA:

- the contact-force p2p at 1 and 6 DOF (nominal point);
- the bearing-force ripple (p2p and mesh-order amplitudes of the radial force of every bearing) at
  the nominal point and over a run-up;
- the share of the housing's force ripple on the absorber shaft that passes through the magnetic
  couplings' own path as their radial stiffness goes from 0 to its default (an eccentric rotor's
  unbalanced magnetic pull, :meth:`~pbmva_exudyn.drivetrain.description.components.MagneticSpring.coupling_stiffness`)
  and beyond.

Example
-------
>>> [round(f, 2) for f in STIFFNESS_FACTORS]
[0.0, 0.25, 0.5, 1.0, 2.0, 5.0, 20.0]
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from ...drivetrain.description import components as c
from ...drivetrain.results.bearing_results import housing_ripple, radial_force
from ...drivetrain.files.model_file import load_model
from ...drivetrain.solve.scenarios import nominal, runup
from ...drivetrain.description.settings import RPM, RunupSettings, SolverSettings
from ...files import write_json

MODEL = "wind_turbine_bearings"
"""The shipped model of the study."""

ROTOR_POSITION = 0.45
"""Axial position of the spring rotors on the pinion shaft [m]: overhung 0.15 m beyond HS-B (at 0.30 m),
on the generator side, where a coupling-sized rotor fits."""

STIFFNESS_FACTORS = (0.0, 0.25, 0.5, 1.0, 2.0, 5.0, 20.0)
"""Multiples of the default coupling stiffness in the transfer-path sweep [-]."""

RUNUP_BIN = 0.05
"""Run-up time bins over which the bearing-force p2p is taken [s] (at least 8 mesh periods above 100 rpm)."""


def pbmva_designs(model, out, springs=None, budget: int | None = None, workers=None, progress: bool = True) -> dict:
    """``{"pbmva_1dof": springs, "pbmva_6dof": springs}`` at :data:`ROTOR_POSITION`.

    The first is the PBMVA of the paper's level: ``springs`` if given, else a 25+50+75 design on the
    torsional model by the Table 3 optimizer (in ``out/design_1dof``); the second the same optimizer's
    25+50+75 design on the 6-DOF model (in ``out/design_6dof``, its rotors at the shaft's origin while it
    designs: the couplings' stiffness moves the contact force by tenths of a percent, see the sweep).
    """
    from ...absorbers.designs import load_absorber
    from ..design_study import run_design_study

    designs = {}
    for name, dofs in (("pbmva_1dof", 1), ("pbmva_6dof", 6)):
        if name == "pbmva_1dof" and springs is not None:
            designs[name] = springs
            continue
        folder = Path(out) / f"design_{dofs}dof"
        run_design_study(dataclasses.replace(model, dofs=dofs), combinations=[(25, 50, 75)], budget=budget,
                         workers=workers, out_dir=folder, progress=progress)
        designs[name] = load_absorber(folder / "best_absorber.json", model)
    return {name: tuple(dataclasses.replace(s, position=ROTOR_POSITION) for s in elements)
            for name, elements in designs.items()}


def _bearing_numbers(result, names) -> dict:
    summary = result.summary()
    return {name: {"radial_p2p_N": summary["bearing_force_p2p_N"][name]["radial"],
                   "radial_mean_N": summary["bearing_force_mean_N"][name]["radial"],
                   "axial_p2p_N": summary["bearing_force_p2p_N"][name]["axial"],
                   "radial_orders_N": summary["bearing_order_amplitudes_N"][name]["radial"]} for name in names}


def nominal_comparison(model, designs: dict) -> dict:
    """Original and each PBMVA at the nominal point: contact-force p2p at 1 and 6 DOF, every bearing's ripple."""
    plant, names = model.drivetrain, [b.name for b in model.drivetrain.of_type(c.Bearing)]
    out = {}
    for system, elements in (("original", ()), *designs.items()):
        dt = plant.replace(add=elements)
        one, six = (nominal(dt, model.operating_point, model.controller, SolverSettings(dofs=d)) for d in (1, 6))
        out[system] = {"contact_force_p2p_1dof_N": one.metrics()["contact_force_p2p_N"],
                       "contact_force_p2p_6dof_N": six.metrics()["contact_force_p2p_N"],
                       "contact_force_mean_6dof_N": six.metrics()["contact_force_mean_N"],
                       "step_6dof_s": six.settings["step_s"], "steps_6dof": six.settings["steps"],
                       "solve_time_6dof_s": six.settings["solve_time_s"],
                       "bearings": _bearing_numbers(six, names)}
    return out


def transfer_path_sweep(model, springs, factors=STIFFNESS_FACTORS) -> list:
    """Per multiple of the default coupling stiffness: the couplings' share of the housing ripple on the
    absorber shaft, that shaft's bearing ripple and the contact-force p2p (6 DOF, nominal point).

    The share is ``p2p |F_couplings| / p2p |F_bearings + F_couplings|`` of the radial force vectors over
    the window: what of the force ripple the housing feels from that shaft comes through the absorber.
    """
    shaft = springs[0].shaft
    bearings = [b.name for b in model.drivetrain.of_type(c.Bearing) if b.shaft == shaft]
    rows = []
    for factor in factors:
        scaled = []
        for s in springs:
            radial, axial = dataclasses.replace(s, radial_stiffness=None, axial_stiffness=None).coupling_stiffness()
            scaled.append(dataclasses.replace(s, radial_stiffness=factor * radial, axial_stiffness=factor * axial))
        result = nominal(model.drivetrain.replace(add=tuple(scaled)), model.operating_point, model.controller,
                         SolverSettings(dofs=6))
        couplings = [s.name for s in scaled]
        total = housing_ripple(result, bearings + couplings)
        rows.append({"factor": float(factor), "radial_stiffness_N_per_m": sum(s.radial_stiffness for s in scaled),
                     "path_share": housing_ripple(result, couplings) / total if total > 0 else 0.0,
                     "housing_ripple_N": total, "bearing_ripple_N": housing_ripple(result, bearings),
                     "contact_force_p2p_N": result.metrics()["contact_force_p2p_N"]})
    return rows


def runup_comparison(model, designs: dict, settings: RunupSettings) -> dict:
    """Bearing-force p2p in :data:`RUNUP_BIN` bins against the drive speed, original and each PBMVA (6 DOF).

    The ramp is the reference of the model's PI-controlled motor, as in the paper's validation run-ups
    (Fig. 9): an ideal speed source would hold the absorber's shaft to the ramp and take the springs' torque.
    """
    solver = SolverSettings(dofs=6, output_every=5)
    out = {}
    for system, elements in (("original", ()), *designs.items()):
        result = runup(model.drivetrain.replace(add=elements), model.operating_point, settings, solver,
                       model.controller)
        t = result.time
        edges = np.arange(t[0], t[-1] + 1e-12, RUNUP_BIN)
        speed = result.speeds[result.drive_shaft]
        rows = {"speed_rpm": [], **{b.name: [] for b in model.drivetrain.of_type(c.Bearing)}}
        for a, b in zip(edges[:-1], edges[1:]):
            k = (t >= a) & (t < b)
            rows["speed_rpm"].append(float(np.mean(speed[k]) / RPM))
            for name in rows:
                if name != "speed_rpm":
                    rows[name].append(float(np.ptp(radial_force(result.bearing_force[name])[k])))
        out[system] = rows
    return out


def sixdof_study(out, model=None, springs=None, budget: int | None = None, workers=None, progress: bool = True,
                 runup_settings: RunupSettings | None = None) -> dict:
    """The whole study into ``out/sixdof.json`` (see the module docstring); returns its numbers.

    Parameters
    ----------
    out : str or Path
    model : Model, optional
        Default: the shipped :data:`MODEL`.
    springs : tuple of MagneticSpring, optional
        The PBMVA designed on the torsional model (default: designed here, see :func:`pbmva_designs`).
    budget, workers, progress
        Of the design, when it is made here.
    runup_settings : RunupSettings, optional
        Default: the model's run-up.
    """
    out = Path(out)
    model = load_model(MODEL) if model is None else model
    designs = pbmva_designs(model, out, springs, budget, workers, progress)
    data = {"model": model.name, "rotor_position_m": ROTOR_POSITION,
            "designs": {name: [{"name": s.name, "pole_pairs": s.pole_pairs, "amplitude_Nm": s.amplitude,
                                "phase_rad": s.phase, "radial_stiffness_N_per_m": s.coupling_stiffness()[0],
                                "axial_stiffness_N_per_m": s.coupling_stiffness()[1]} for s in elements]
                        for name, elements in designs.items()},
            "bearings": [dataclasses.asdict(b) for b in model.drivetrain.of_type(c.Bearing)],
            "nominal": nominal_comparison(model, designs),
            "transfer_path": transfer_path_sweep(model, designs["pbmva_1dof"]),
            "runup": runup_comparison(model, designs, runup_settings or model.runup)}
    write_json(out / "sixdof.json", data)
    return data


LABELS = {"pbmva_1dof": "the PBMVA designed on the torsional model", "pbmva_6dof": "the PBMVA designed at 6 DOF"}


def verdict(data) -> str:
    """Plain sentences: contact force at both levels, whether each PBMVA lowers each bearing's ripple, and
    the transfer path's share at the default coupling stiffness."""
    nominal_ = data["nominal"]
    original = nominal_["original"]
    sentences = []
    for system, label in LABELS.items():
        pbmva = nominal_[system]
        levels = []
        for level in ("1dof", "6dof"):
            a, b = original[f"contact_force_p2p_{level}_N"], pbmva[f"contact_force_p2p_{level}_N"]
            levels.append(f"from {a / 1e3:.2f} to {b / 1e3:.2f} kN ({100 * (1 - b / a):.1f} % less) at {level[0]} DOF")
        sentences.append(f"{label[0].upper() + label[1:]} takes the contact-force p2p {' and '.join(levels)}.")
        changes = {name: 1 - pbmva["bearings"][name]["radial_p2p_N"] / v["radial_p2p_N"]
                   for name, v in original["bearings"].items()}
        lower = [n for n, g in changes.items() if g > 0]
        sentences.append(
            ("It lowers the radial bearing-force ripple of every bearing" if len(lower) == len(changes) else
             f"It lowers the radial bearing-force ripple of {', '.join(lower) or 'no bearing'} only")
            + " (p2p reduction " + ", ".join(f"{n} {100 * g:.1f} %" for n, g in changes.items()) + ").")
    default = next(r for r in data["transfer_path"] if r["factor"] == 1.0)
    sentences.append(f"At the default coupling stiffness ({default['radial_stiffness_N_per_m'] / 1e6:.2f} MN/m "
                     f"radial, all rotors) {100 * default['path_share']:.2f} % of the pinion shaft's housing-force "
                     "ripple passes through the absorber's own path.")
    worst = {system: worst_ripple(rows) for system, rows in data["runup"].items()}
    speeds = np.array(data["runup"]["original"]["speed_rpm"])
    parts = []
    for system in LABELS:
        above = lowering_speed(speeds, worst[system], worst["original"])
        parts.append(f"{system} {np.max(worst[system]) / 1e3:.1f} kN (lower than the original's at every speed "
                     + (f"above {above:.0f} rpm)" if above is not None else "nowhere above the first tenth)"))
    sentences.append(f"Over the run-up (PI-controlled motor) the largest bearing-force p2p of a {RUNUP_BIN:g} s bin is "
                     f"{np.max(worst['original']) / 1e3:.1f} kN without absorber, " + ", ".join(parts)
                     + ": below that speed the springs' torque, sized for the nominal point, excites the low-speed "
                     "resonances, the range the paper leaves to the drive's active cancellation.")
    return " ".join(sentences)


def worst_ripple(rows: dict) -> np.ndarray:
    """The largest radial bearing-force p2p over the bearings in each run-up bin [N]."""
    return np.max([v for k, v in rows.items() if k != "speed_rpm"], axis=0)


def lowering_speed(speeds, ripple, original):
    """The lowest speed [rpm] above which ``ripple`` stays below ``original`` in every bin, or None if
    it is not below the original's in the last bins."""
    below = np.asarray(ripple) < np.asarray(original)
    if not below[-1]:
        return None
    last_above = np.flatnonzero(~below)
    return float(speeds[last_above[-1] + 1] if last_above.size else speeds[0])


def plot_sixdof(data, path):
    """Bearing ripple original vs PBMVA, the run-up's bearing ripple (a PBMVA's peak above the original's
    marked with its speed and ratio), and the transfer path's share; one legend below the panels."""
    from matplotlib.figure import Figure
    from matplotlib.ticker import NullLocator

    from ...drivetrain.results.plots import save_figure

    fig = Figure(figsize=(13, 4.4), layout="constrained")
    axes = fig.subplots(1, 3)
    names = list(data["nominal"]["original"]["bearings"])
    x = np.arange(len(names))
    systems = list(data["nominal"])
    colours = {system: f"C{k}" for k, system in enumerate(systems)}
    for k, system in enumerate(systems):
        values = [data["nominal"][system]["bearings"][n]["radial_p2p_N"] / 1e3 for n in names]
        axes[0].bar(x + 0.8 * (k / len(systems) - 0.5), values, 0.8 / len(systems), label=system, align="edge",
                    color=colours[system])
    axes[0].set(xticks=x, xticklabels=names, ylabel="radial bearing force p2p [kN]", title="nominal point, 6 DOF")
    original = worst_ripple(data["runup"]["original"])
    for system, rows in data["runup"].items():
        ripple = worst_ripple(rows)
        axes[1].plot(rows["speed_rpm"], ripple / 1e3, label=system, color=colours.get(system))
        peak = int(np.argmax(ripple))
        if system != "original" and ripple[peak] > np.max(original):
            # the springs' torque is sized for the nominal point: far below it, it drives the ripple
            axes[1].annotate(f"{system} peak {ripple[peak] / 1e3:.0f} kN at {rows['speed_rpm'][peak]:.0f} rpm,\n"
                             f"{ripple[peak] / original[peak]:.1f}x the original there: springs sized for "
                             "the nominal point (see the text)",
                             (rows["speed_rpm"][peak], ripple[peak] / 1e3), xytext=(0.35, 0.92),
                             textcoords="axes fraction", va="top", fontsize="small",
                             arrowprops={"arrowstyle": "->", "color": colours.get(system)})
    axes[1].set(xlabel="drive speed [rpm]", ylabel="largest radial bearing-force p2p per bin [kN]",
                title="run-up, 6 DOF")
    sweep = data["transfer_path"]
    factors = [r["factor"] for r in sweep]
    axes[2].plot(factors, [100 * r["path_share"] for r in sweep], "ko-")
    # linear up to the smallest non-zero factor, so that 0 and every factor of the sweep has its tick
    axes[2].set_xscale("symlog", linthresh=min((f for f in factors if f > 0), default=1.0))
    axes[2].set_xticks(factors, [f"{f:g}" for f in factors])
    axes[2].xaxis.set_minor_locator(NullLocator())
    axes[2].set(xlabel="coupling stiffness / default [-]", ylabel="share through the absorber [%]",
                title="absorber transfer path")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center", ncols=len(systems), frameon=False)
    return save_figure(fig, path)


def section_sixdof(ctx):
    """The 6-DOF level: the wind-turbine pair on bearings, original vs PBMVA, and the absorber's transfer path."""
    springs = ctx.results.get("pbmva_springs")
    settings = None
    if ctx.quick:
        settings = RunupSettings(end_speed=1250 * RPM, ramp_time=1.0, start_speed=700 * RPM)
    data = sixdof_study(ctx.path("sixdof"), springs=springs, budget=30 if ctx.quick else None, workers=ctx.workers,
                        progress=ctx.progress, runup_settings=settings)
    ctx.results["sixdof"] = data
    figure = ctx.path("fig_sixdof.png")
    plot_sixdof(data, figure)
    report = ctx.report
    report.heading("The coupled 6-DOF drivetrain: bearing forces and the absorber's transfer path (paper sec. 5)")
    report.paragraph(
        "Each shaft carrying a gear is a rigid body on its bearings (a Kahraman-type lumped gear model: the mesh "
        "force acts along the line of action from the gear bodies' relative displacement at the pitch point, with "
        "the torsional model's Cai-Hayashi stiffness, damping and contact loss). The bearings are the NREL 5 MW "
        "reference gearbox's high-speed-stage (HS-A, HS-B) and intermediate-shaft (IMS-A, IMS-B) bearings (Nejad et "
        "al., Wind Energy 19 (2016)), stiffnesses of the size of a wind-turbine high-speed stage. The PBMVA is the "
        "design made on the torsional model; its rotors sit overhung on the generator side of the pinion shaft, "
        "each coupled to its stator by the negative radial stiffness of an eccentric rotor's magnetic pull.")
    nominal_ = data["nominal"]
    report.table(["system", "contact p2p 1 DOF [kN]", "contact p2p 6 DOF [kN]",
                  *[f"{n} radial p2p [kN]" for n in nominal_["original"]["bearings"]]],
                 [[system, f"{v['contact_force_p2p_1dof_N'] / 1e3:.2f}", f"{v['contact_force_p2p_6dof_N'] / 1e3:.2f}",
                   *[f"{b['radial_p2p_N'] / 1e3:.2f}" for b in v["bearings"].values()]]
                  for system, v in nominal_.items()])
    report.table(["coupling stiffness / default", "radial stiffness [MN/m]", "share through the absorber [%]",
                  "pinion-shaft bearing ripple [kN]", "contact p2p [kN]"],
                 [[f"{r['factor']:g}", f"{r['radial_stiffness_N_per_m'] / 1e6:.2f}", f"{100 * r['path_share']:.2f}",
                   f"{r['bearing_ripple_N'] / 1e3:.2f}", f"{r['contact_force_p2p_N'] / 1e3:.2f}"]
                  for r in data["transfer_path"]])
    report.paragraph(verdict(data))
    report.figure(figure, "Bearing-force ripple at 6 DOF, original vs PBMVA, over a run-up, and the share "
                  "of the housing-force ripple through the absorber's own path")

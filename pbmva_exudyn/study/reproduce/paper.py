"""``pbmva reproduce``: the paper study on the shipped models, in one command.

Each section runs its part, writes its files into the output folder and adds its tables
and figures, our numbers beside the paper's, to ``report.md`` and ``report.html``.

Example
-------
>>> reproduce("pbmva-results", quick=True)  # doctest: +SKIP
"""

from __future__ import annotations

import logging
import platform
import time
from dataclasses import dataclass, field
from pathlib import Path

from ...version import __version__
from ...drivetrain.files.model_file import load_model
from .report import Report
from ...analysis.sweeps import check_workers
from ...files import folder_lock, write_atomic, write_json
from .comparison_sections import SECTIONS as COMPARISON_SECTIONS
from ..map_study import SECTIONS as MAP_SECTIONS
from .sweep_sections import SECTIONS as SWEEP_SECTIONS
from .helical_study import section_helical
from .industrial_study import section_industrial
from .nrel_study import section_nrel
from .sixdof_study import section_sixdof
from .table3 import section_table3

logger = logging.getLogger(__name__)

PAPER = {
    "k_ave_N_per_um": 451.47,
    "contact_ratio": {"reference_gear_pair": 1.75, "wind_turbine": 1.74},
    "inertia_kg_m2": {"reference_gear_pair": {"pinion": 7.7e-3, "wheel": 7.7e-3},
                      "wind_turbine": {"wheel": 12.84, "pinion": 24.2e-3}},
}


@dataclass
class StudyContext:
    """What the sections share: output folder, options, the report and its timings."""

    out: Path
    quick: bool
    workers: int | None
    progress: bool
    report: Report
    models: dict = field(default_factory=dict)
    timings: dict = field(default_factory=dict)
    results: dict = field(default_factory=dict)

    def path(self, name: str) -> Path:
        return self.out / name


def _fmt(value, digits=4):
    return f"{value:.{digits}g}"


def section_topology(ctx: StudyContext):
    """The drivetrain graphs of both models."""
    from ...drivetrain.results.topology import plot_topology

    ctx.report.heading("Drivetrains of the models")
    for name in ("reference_gear_pair", "wind_turbine"):
        model = ctx.models[name]
        path = ctx.path(f"topology_{name}.png")
        plot_topology(model.drivetrain, path=path, operating_point=model.operating_point)
        ctx.report.figure(path, f"{name}: the drivetrain graph with the operating point's drive and load")


def section_stiffness(ctx: StudyContext):
    """Fig. 3 and the ISO 6336 numbers of both pairs."""
    from ...drivetrain.description.components import Gear
    from ...drivetrain.plant.mesh_resolution import resolve_meshes
    from ...drivetrain.results.plots import plot_mesh_stiffness

    ctx.report.heading("Gear mesh stiffness (paper eq. 4, Fig. 3, Table 2)")
    rows = []
    for name in ("reference_gear_pair", "wind_turbine"):
        model = ctx.models[name]
        s = resolve_meshes(model.drivetrain)[0].stiffness_summary()
        write_json(ctx.path(f"stiffness_{name}.json"), s)
        plot_mesh_stiffness(model.drivetrain, path=ctx.path(f"fig3_stiffness_{name}.png"))
        ctx.report.figure(ctx.path(f"fig3_stiffness_{name}.png"), f"Fig. 3: K_m and K_ave, {name}")
        rows.append([f"{name}: contact ratio [-]", _fmt(s["contact_ratio"], 5), PAPER["contact_ratio"][name]])
        paper_k = PAPER["k_ave_N_per_um"] if name == "reference_gear_pair" else "-"
        rows.append([f"{name}: K_ave [N/um]", f"{s['k_ave_N_per_m'] / 1e6:.2f}", paper_k])
        rows.append([f"{name}: K_m min / max [N/um]",
                     f"{s['k_min_N_per_m'] / 1e6:.1f} / {s['k_max_N_per_m'] / 1e6:.1f}", "-"])
        for gear in model.drivetrain.of_type(Gear):
            paper_j = PAPER["inertia_kg_m2"][name][gear.name]
            rows.append([f"{name}: {gear.name} (z {gear.geometry.teeth}) inertia [kg m^2]",
                         _fmt(gear.blank_inertia), paper_j])
    ctx.report.table(["quantity", "ours", "paper"], rows)
    ctx.report.paragraph(
        "The paper prints K_ave = 451.47 kN/m; the number is N/um (DESIGN-NOTES sec. 1): it is reproduced "
        "with the contact ratio from geometry and C_B = 1. The paper rounds the contact ratios to two digits.")


def section_fig5_runup(ctx: StudyContext):
    """Fig. 5: contact force of the wind-turbine pair, speed source ramp 0-1250 rpm."""
    from ...drivetrain.solve import scenarios
    from ...drivetrain.plant.modal import linear_modes
    from ...drivetrain.description.settings import RPM, RunupSettings

    model = ctx.models["wind_turbine"]
    runup = model.runup if not ctx.quick else RunupSettings(model.runup.end_speed, ramp_time=1.5)
    result = scenarios.runup(model.drivetrain, model.operating_point, runup)
    ctx.results["fig5_runup"] = result
    result.save_json(ctx.path("fig5_runup.json"))
    result.plot(path=ctx.path("fig5_runup_contact_force.png"))
    force = result.contact_force[result.mesh.name]
    speed = result.speeds[result.drive_shaft] / RPM
    worst = speed[force.argmax()]
    ctx.report.heading("Run-up with an ideal speed source (paper Figs. 4, 5)")
    ctx.report.figure(ctx.path("fig5_runup_contact_force.png"),
                      f"Fig. 5: contact force, speed source 0-{runup.end_speed / RPM:.0f} rpm "
                      f"in {runup.ramp_time:g} s, load {model.operating_point.load_torque:g} Nm")
    ctx.report.table(["quantity", "ours"], [
        ["highest contact force [kN]", _fmt(force.max() / 1e3)],
        ["at drive speed [rpm]", f"{worst:.0f}"],
        ["time with the teeth apart [% of run-up]", f"{100 * (force <= 0).mean():.2f}"],
        ["steps, step [s], solve time [s]", f"{result.settings['steps']}, {result.settings['step_s']:.3g}, "
                                            f"{result.settings['solve_time_s']:.2f}"]])
    # with the drive shaft held by the source, the mesh mode is that of the driven side alone
    mode = linear_modes(result.drivetrain, grounded=(result.drive_shaft,)).natural_frequencies[-1]
    first_order = result.default_orders()[0]
    speeds = ", ".join(f"order {k * first_order:g} at {mode * 60 / (k * first_order):.0f} rpm" for k in (1, 2, 3))
    ctx.report.paragraph(
        f"With the drive shaft held by the speed source the mesh mode is {mode:.0f} Hz (the driven side on the "
        f"mesh stiffness), so the mesh orders cross it at: {speeds}. The force peaks at these speeds. "
        "The paper shows this figure without numbers to compare.")


def section_nominal(ctx: StudyContext):
    """The nominal point (paper Fig. 7 virtual experiment) of the original system."""
    from ...drivetrain.solve import scenarios

    model = ctx.models["wind_turbine"]
    result = scenarios.nominal(model.drivetrain, model.operating_point, model.controller)
    ctx.results["nominal_original"] = result
    result.save_json(ctx.path("nominal_original.json"))
    result.plot(path=ctx.path("nominal_original_contact_force.png"))
    m = result.metrics()
    op = model.operating_point
    expected = op.load_torque / result.mesh.driven_radius
    ctx.report.heading("Nominal point, original system (paper Fig. 7)")
    rows = [["speed [rpm], load [Nm]", f"{op.speed_rpm:g}, {op.load_torque:g}"],
            ["contact force mean [kN] (torque balance T/rb)", f"{m['contact_force_mean_N'] / 1e3:.3f} "
                                                               f"({expected / 1e3:.3f})"],
            ["contact force p2p [kN]", _fmt(m["contact_force_p2p_N"] / 1e3)],
            ["transmitted torque p2p [kNm]", _fmt(m["transmitted_torque_p2p_Nm"] / 1e3)]]
    rows += [[f"order {o} amplitude [kN]", _fmt(a / 1e3)] for o, a in m["order_amplitudes_N"].items()]
    rows.append(["PI gains Kp [Nms/rad], Ki [Nm/rad] (bandwidth [Hz])",
                 f"{result.settings['kp_Nms_per_rad']:.4g}, {result.settings['ki_Nm_per_rad']:.4g} "
                 f"({result.settings['bandwidth_Hz']:g})"])
    rows.append(["settling time [s], window [revolutions]",
                 f"{result.settings['settle_time_s']:.4f}, {result.settings['revolutions']}"])
    ctx.report.table(["quantity", "ours"], rows)
    ctx.report.figure(ctx.path("nominal_original_contact_force.png"), "Contact force at the nominal point")


def section_tmd(ctx: StudyContext):
    """The Den Hartog TMD beside the paper's values."""
    from ...absorbers.designs import tmd_summary

    s = tmd_summary(ctx.models["wind_turbine"])
    write_json(ctx.path("tmd.json"), s)
    paper = s["variants"]["paper"]
    ctx.report.heading("Den Hartog TMD (paper sec. 4)")
    ctx.report.table(["quantity", "ours (consistent)", "paper"], [
        ["J_TMD [kg m^2]", _fmt(s["J_tmd_kg_m2"]), _fmt(paper["inertia_kg_m2"])],
        ["mass ratio mu [-]", _fmt(s["mu"]), _fmt(paper["mu"])],
        ["f_TMD [Hz]", _fmt(s["f_tmd_Hz"]), _fmt(paper["f_tmd_Hz"])],
        ["K_TMD [Nm/rad]", _fmt(s["k_tmd_Nm_per_rad"]), _fmt(paper["k_tmd_Nm_per_rad"])],
        ["c_TMD [Nms/rad]", _fmt(s["c_tmd_Nms_per_rad"]), _fmt(paper["c_tmd_Nms_per_rad"])]])
    ctx.report.paragraph(
        f"K_TMD from J_TMD = {s['J_tmd_kg_m2']:g} kg m^2 matches the paper within "
        f"{100 * abs(s['k_tmd_Nm_per_rad'] / paper['k_tmd_Nm_per_rad'] - 1):.2f} %. The paper's damping "
        f"{paper['c_tmd_Nms_per_rad']:g} Nms/rad matches Den Hartog's optimum only for a mass ratio of "
        f"{paper['mu_matching_damping']:.3f} instead of {s['mu']:.3f}; the study runs both (tmd, tmd_paper). The "
        "tuning uses inertias only, so the reading of the mesh damping does not change it.")


SECTIONS = [section_topology, section_stiffness, section_fig5_runup, section_nominal, section_table3, section_tmd,
            *COMPARISON_SECTIONS, *SWEEP_SECTIONS, *MAP_SECTIONS, section_helical, section_nrel, section_industrial,
            section_sixdof]


def reproduce(out, quick: bool = False, workers: int | None = None, progress: bool = True,
              overwrite: bool = True) -> Path:
    """Run the whole study and write ``report.md`` and ``report.html`` into ``out``.

    Parameters
    ----------
    out : str or Path
        Output folder (created); held by a lock file while the study runs
        (:func:`~pbmva_exudyn.files.folder_lock`).
    quick : bool
        Reduced study: short budgets and coarse grids (a few minutes).
    workers : int, optional
        Worker processes for the optimization and sweeps (default: CPU count).
    progress : bool
        Progress bars on stderr.
    overwrite : bool
        Run again in a folder that holds the report of an earlier run; False refuses it
        (``pbmva reproduce`` without ``--force``).

    Returns
    -------
    Path
        The report.md written.

    Raises
    ------
    ValueError
        For a bad worker count, before anything is written.
    FolderInUse
        (an OSError) While another run holds ``out``.
    FileExistsError
        For an earlier report in ``out`` without ``overwrite``.
    """
    check_workers(workers)
    out = Path(out)
    with folder_lock(out):
        earlier = [name for name in ("report.md", "report.html") if (out / name).exists()]
        if earlier and not overwrite:
            raise FileExistsError(f"{out} holds the report of an earlier run ({earlier[0]}): overwrite (--force) "
                                  "runs the study again over it")
        return _run(out, quick, workers, progress)


def _run(out: Path, quick: bool, workers, progress: bool) -> Path:
    """The sections and the report of :func:`reproduce`."""
    started = time.perf_counter()
    report = Report("pbmva-exudyn: reproduction of the PBMVA paper" + (" (quick)" if quick else ""))
    ctx = StudyContext(out, quick, workers, progress, report,
                       models={n: load_model(n) for n in ("reference_gear_pair", "wind_turbine")})
    for i, section in enumerate(SECTIONS, 1):
        t0 = time.perf_counter()
        logger.info("reproduce %d/%d: %s", i, len(SECTIONS), section.__doc__.splitlines()[0])
        section(ctx)
        name = section.__name__.removeprefix("section_")
        ctx.timings[name] = time.perf_counter() - t0
        logger.debug("section %s took %.1f s", name, ctx.timings[name])
    total = time.perf_counter() - started
    import exudyn
    import numpy
    import scipy

    report.heading("Run")
    report.table(["setting", "value"], [
        ["mode", "quick" if quick else "full"], ["wall time [s]", f"{total:.1f}"],
        *[[f"  {name} [s]", f"{t:.1f}"] for name, t in ctx.timings.items()],
        ["pbmva-exudyn", __version__], ["exudyn", exudyn.__version__], ["numpy", numpy.__version__],
        ["scipy", scipy.__version__], ["python", platform.python_version()], ["machine", platform.platform()]])
    md = out / "report.md"
    write_atomic(md, lambda tmp: Path(tmp).write_text(report.markdown(base=out)))
    write_atomic(out / "report.html", lambda tmp: Path(tmp).write_text(report.html()))
    logger.info("wrote the figures and JSON of every section into %s", out)
    logger.info("wrote %s", md)
    logger.info("wrote %s", out / "report.html")
    return md

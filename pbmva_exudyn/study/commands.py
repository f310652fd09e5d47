"""The ``pbmva runup`` and ``pbmva sweep`` commands: one system's run-up or sweep, its files
(each reported at INFO on this module's logger) and the rows of its table, which the command
line prints.
"""

from __future__ import annotations

import dataclasses
import logging
import math

from ..drivetrain.description import components as c
from ..drivetrain.plant.mesh_resolution import resolve_meshes
from ..analysis.figures import plot_sweep, plot_waterfall
from ..cluster import workers_text
from ..files import check_figure_path, write_json
from ..analysis.runup import REVOLUTIONS_PER_BLOCK, runup_analysis
from ..drivetrain.description.settings import RPM, SolverSettings
from ..analysis.sweeps import sweep_systems
from ..absorbers.systems import system_label

logger = logging.getLogger(__name__)


def _absorbers_on(plant, shaft) -> bool:
    absorbers = plant.of_type(c.MagneticSpring, c.TunedMassDamper, c.ActiveRippleCancellation)
    return any(e.shaft == shaft for e in absorbers)


def _write(data, json_path, figure_path, draw):
    """The JSON and the figure a command was asked for (``draw(path)`` returns the files written), each
    reported at INFO."""
    written = []
    if json_path:
        write_json(json_path, data)
        written.append(json_path)
    if figure_path:
        written += draw(figure_path)
    for path in written:
        logger.info("wrote %s", path)


def runup_study(model, plant, to_rpm=None, ramp_time=None, waterfall=None, json_path=None,
                controlled: bool = False, mesh: str | None = None) -> dict:
    """One system's run-up (``pbmva runup``): waterfall figure and JSON of order slices and metrics.

    Parameters
    ----------
    model : Model
        Operating point (load), controller and default run-up.
    plant : Drivetrain
        The system (the model's plant, with or without an absorber).
    to_rpm : float, optional
        End speed [rpm] (default: the model's).
    ramp_time : float, optional
        Ramp time [s] (default: the model's).
    waterfall : str or Path, optional
        Waterfall figure (.png or .svg; both without a suffix).
    json_path : str or Path, optional
        :meth:`RunupAnalysis.to_json` plus ``model`` and ``note``.
    controlled : bool
        PI-controlled motor following the ramp instead of an ideal speed source.
    mesh : str, optional
        The mesh whose contact force is analysed (default the first).

    Returns
    -------
    dict
        What the JSON holds (:func:`runup_table` makes the table of it); ``note`` says when
        the absorber cannot act.

    Raises
    ------
    ValueError
        For a bad value (end speed, ramp time, figure suffix), before anything is simulated.

    Example
    -------
    >>> from pbmva_exudyn.drivetrain.files.model_file import load_model
    >>> m = load_model("wind_turbine")
    >>> data = runup_study(m, m.drivetrain, ramp_time=0.5)  # doctest: +SKIP
    """
    check_figure_path(waterfall)
    meshes = [p.name for p in resolve_meshes(plant)]
    if mesh is not None and mesh not in meshes:
        raise ValueError(f"--mesh {mesh!r}: not a mesh of {model.name!r} (meshes: {', '.join(meshes)})")
    runup = model.runup
    for key, value, unit in (("to", to_rpm, "rpm"), ("ramp time", ramp_time, "s")):
        if value is not None and not (math.isfinite(value) and value > 0):
            raise ValueError(f"{key} = {value!r}: must be a finite number > 0 [{unit}]")
    if to_rpm is not None:
        runup = dataclasses.replace(runup, end_speed=float(to_rpm) * RPM)
    if ramp_time is not None:
        runup = dataclasses.replace(runup, ramp_time=float(ramp_time))
    revolutions = runup.end_speed * (runup.ramp_time / 2.0 + runup.hold_time) / (2.0 * math.pi)
    if revolutions < 2 * REVOLUTIONS_PER_BLOCK * (1 - 1e-9):
        raise ValueError(f"the run-up to {runup.end_speed / RPM:g} rpm in {runup.ramp_time:g} s turns the drive shaft "
                         f"{revolutions:.2f} times; the order analysis needs at least {2 * REVOLUTIONS_PER_BLOCK} "
                         "revolutions (raise --to or --ramp-time)")
    name = system_label(plant)
    op = model.operating_point
    note = None
    if not controlled and _absorbers_on(plant, op.drive_shaft):
        note = (f"the ideal speed source holds the {op.drive_shaft!r} shaft and takes every absorber torque on it: "
                "the absorber cannot act (use --controlled)")
    analysis = runup_analysis(name, plant, op, runup, model.controller if controlled else None,
                              SolverSettings(dofs=model.dofs, bodies=model.bodies), mesh=mesh)
    data = {"model": model.name, "note": note, **analysis.to_json()}
    modes = waterfall_modes(plant, model.dofs, runup.end_speed, analysis.orders[0])
    data["mode_frequencies_Hz"] = modes
    _write(data, json_path, waterfall, lambda path: plot_waterfall(analysis, path, mode_frequencies_Hz=modes)["paths"])
    return data


def waterfall_modes(plant, dofs: int, end_speed: float, first_order: float) -> list:
    """Natural frequencies a run-up's waterfall marks [Hz]: the system's ringing modes (elastic, not
    overdamped) that its first mesh order meets below 1.5 times the end speed."""
    from ..drivetrain.plant.lateral_model import sixdof_mode_table
    from ..drivetrain.plant.mode_table import mode_table

    table = sixdof_mode_table(plant) if dofs == 6 else mode_table(plant)
    limit = 1.5 * first_order * end_speed / (2.0 * math.pi)
    return [m.natural_frequency for m in table.modes if 0 < m.natural_frequency <= limit and not m.overdamped]


def runup_table(data) -> tuple:
    """Title and ``(quantity, value)`` rows of ``pbmva runup``'s table.

    Parameters
    ----------
    data : dict
        What :func:`runup_study` returns.

    Returns
    -------
    tuple
        ``(title, rows)``: the model, system, speeds and drive; peaks, contact loss, order peaks
        and solver numbers as text.
    """
    s, m = data["settings"], data["metrics"]
    drive = (f"PI-controlled motor (Kp {s['kp_Nms_per_rad']:.4g} Nms/rad, Ki {s['ki_Nm_per_rad']:.4g} Nm/rad)"
             if s["controlled"] else "ideal speed source")
    title = (f"{data['model']} ({data['system']}): run-up {s['start_speed_rpm']:g}-{s['end_speed_rpm']:g} rpm in "
             f"{s['ramp_time_s']:g} s, {drive}, load {s['load_torque_Nm']:g} Nm"
             + (f", mesh {s['mesh']}" if s.get("mesh") else ""))
    rows = [("highest contact force [kN] at [rpm]",
             f"{m['contact_force_max_N'] / 1e3:.2f} at {m['contact_force_max_speed_rpm']:.0f}"),
            ("lowest contact force [kN]", f"{m['contact_force_min_N'] / 1e3:.2f}"),
            ("teeth apart [% of run-up]", f"{100 * m['contact_loss_fraction']:.2f}")]
    rows += [(f"order {o} peak [kN] at [rpm]", f"{a / 1e3:.2f} at {m['order_peak_speeds_rpm'][o]:.0f}")
             for o, a in m["order_peaks_N"].items()]
    rows += [("order analysis from [rpm]", str(round(s['analysis_start_speed_rpm']))),
             ("steps, step [s], solve time [s]", f"{s['steps']}, {s['step_s']:.3g}, {s['solve_time_s']:.2f}")]
    return title, rows


def sweep_study(model, plant, speed_fractions, torque_fractions, workers=None, json_path=None, plot=None,
                progress: bool = True) -> dict:
    """One system's steady-state sweep (``pbmva sweep``): JSON and p2p plot.

    Parameters
    ----------
    model : Model
    plant : Drivetrain
    speed_fractions, torque_fractions : sequence of float
        Of the operating point's speed and load torque [-].
    workers : int or concurrent.futures.Executor, optional
        Worker processes (default: the CPU count).
    json_path : str or Path, optional
        :meth:`Sweep.to_json` (the system under its :func:`~pbmva_exudyn.absorbers.systems.system_label`).
    plot : str or Path, optional
        Contact-force p2p against speed, one line per torque (.png or .svg).
    progress : bool

    Returns
    -------
    dict
        What the JSON holds (:func:`sweep_table` makes the table of it).

    Raises
    ------
    ValueError
        For a bad value, before anything is simulated.

    Example
    -------
    >>> from pbmva_exudyn.drivetrain.files.model_file import load_model
    >>> m = load_model("wind_turbine")
    >>> data = sweep_study(m, m.drivetrain, [0.5, 1.0], [1.0], workers=1)  # doctest: +SKIP
    """
    check_figure_path(plot)
    name = system_label(plant)
    sweep = sweep_systems(model, {name: plant}, speed_fractions, torque_fractions, workers=workers,
                          progress=progress, solver=SolverSettings(dofs=model.dofs, bodies=model.bodies))
    data = {"model": model.name, **sweep.to_json()}
    _write(data, json_path, plot, lambda path: plot_sweep(sweep, path))
    return data


def sweep_table(data) -> tuple:
    """Title and ``(quantity, value)`` rows of ``pbmva sweep``'s table: the contact-force p2p per point.

    Parameters
    ----------
    data : dict
        What :func:`sweep_study` returns (one system).

    Returns
    -------
    tuple
        ``(title, rows)``, the values as text (a failed point gives its error).
    """
    s = data["settings"]
    name, grid = _grid(data)
    title = (f"{data['model']} ({name}): steady-state sweep, {len(grid['speed_rpm']) * len(grid['torque_Nm'])} "
             f"points in {s['wall_time_s']:.1f} s on {workers_text(s['workers'])}")
    rows = []
    for torque, points in zip(grid["torque_Nm"], grid["points"]):
        for speed, p in zip(grid["speed_rpm"], points):
            text = (f"failed: {p['error']}" if p["error"] else
                    f"{p['contact_force_p2p_N'] / 1e3:.2f}" + (" (retried at twice the steps)" if p["retried"] else ""))
            rows.append((f"{speed:.0f} rpm, {torque:.0f} Nm: contact-force p2p [kN]", text))
    return title, rows


def _grid(data) -> tuple:
    """``(system name, its map)`` of a one-system sweep's data."""
    (name,) = data.keys() - {"model", "settings"}
    return name, data[name]["map"]


def sweep_failure(data) -> str | None:
    """The one-line failure of a sweep whose every point failed (``pbmva sweep`` then exits 1), else None.

    Parameters
    ----------
    data : dict
        What :func:`sweep_study` returns (one system).
    """
    _, grid = _grid(data)
    points = [(speed, torque, p) for torque, row in zip(grid["torque_Nm"], grid["points"])
              for speed, p in zip(grid["speed_rpm"], row)]
    if not all(p["error"] for _, _, p in points):
        return None
    speed, torque, first = points[0]
    which = "the only point" if len(points) == 1 else f"all {len(points)} points"
    return f"{which} of the sweep failed; at {speed:.4g} rpm, {torque:.4g} Nm: {first['error']}"

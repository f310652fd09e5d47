"""The ``pbmva runup`` and ``pbmva sweep`` commands: one system's run-up or sweep, its files and
a table on stdout.
"""

from __future__ import annotations

import dataclasses
import math

from ..drivetrain import components as c
from ..analysis.figures import plot_sweep, plot_waterfall
from ..files import check_figure_path, write_json
from ..analysis.runup import REVOLUTIONS_PER_BLOCK, runup_analysis
from ..drivetrain.settings import RPM
from ..analysis.sweeps import sweep_systems
from ..absorbers.systems import system_label


def _absorbers_on(plant, shaft) -> bool:
    absorbers = plant.of_type(c.MagneticSpring, c.TunedMassDamper, c.ActiveRippleCancellation)
    return any(e.shaft == shaft for e in absorbers)


def runup_study(model, plant, to_rpm=None, ramp_time=None, waterfall=None, json_path=None,
                controlled: bool = False) -> dict:
    """One system's run-up (``pbmva runup``): waterfall figure, JSON of order slices and metrics, a table.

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

    Returns
    -------
    dict
        What the JSON holds.

    Raises
    ------
    ValueError
        For a bad value (end speed, ramp time, figure suffix), before anything is simulated.

    Example
    -------
    >>> from pbmva_exudyn.drivetrain.model_file import load_model
    >>> m = load_model("wind_turbine")
    >>> data = runup_study(m, m.drivetrain, ramp_time=0.5)  # doctest: +SKIP
    """
    check_figure_path(waterfall)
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
    analysis = runup_analysis(name, plant, op, runup, model.controller if controlled else None)
    data = {"model": model.name, "note": note, **analysis.to_json()}
    if json_path:
        write_json(json_path, data)
    if waterfall:
        plot_waterfall(analysis, waterfall)
    s, m = analysis.settings, analysis.metrics
    drive = (f"PI-controlled motor (Kp {s['kp_Nms_per_rad']:.4g} Nms/rad, Ki {s['ki_Nm_per_rad']:.4g} Nm/rad)"
             if controlled else "ideal speed source")
    print(f"{model.name} ({name}): run-up {s['start_speed_rpm']:g}-{s['end_speed_rpm']:g} rpm in "
          f"{s['ramp_time_s']:g} s, {drive}, load {s['load_torque_Nm']:g} Nm")
    rows = [("highest contact force [kN] at [rpm]",
             f"{m['contact_force_max_N'] / 1e3:.2f} at {m['contact_force_max_speed_rpm']:.0f}"),
            ("lowest contact force [kN]", f"{m['contact_force_min_N'] / 1e3:.2f}"),
            ("teeth apart [% of run-up]", f"{100 * m['contact_loss_fraction']:.2f}")]
    rows += [(f"order {o} peak [kN] at [rpm]", f"{a / 1e3:.2f} at {m['order_peak_speeds_rpm'][o]:.0f}")
             for o, a in m["order_peaks_N"].items()]
    rows += [("order analysis from [rpm]", str(round(s['analysis_start_speed_rpm']))),
             ("steps, step [s], solve time [s]", f"{s['steps']}, {s['step_s']:.3g}, {s['solve_time_s']:.2f}")]
    print_rows(rows)
    if note:
        print(f"  note: {note}")
    return data


def sweep_study(model, plant, speed_fractions, torque_fractions, workers=None, json_path=None, plot=None,
                progress: bool = True) -> dict:
    """One system's steady-state sweep (``pbmva sweep``): JSON, p2p plot and a table.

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
        What the JSON holds.

    Raises
    ------
    ValueError
        For a bad value, before anything is simulated.

    Example
    -------
    >>> from pbmva_exudyn.drivetrain.model_file import load_model
    >>> m = load_model("wind_turbine")
    >>> data = sweep_study(m, m.drivetrain, [0.5, 1.0], [1.0], workers=1)  # doctest: +SKIP
    """
    check_figure_path(plot)
    name = system_label(plant)
    sweep = sweep_systems(model, {name: plant}, speed_fractions, torque_fractions, workers=workers,
                          progress=progress)
    data = {"model": model.name, **sweep.to_json()}
    if json_path:
        write_json(json_path, data)
    if plot:
        plot_sweep(sweep, plot)
    print(f"{model.name} ({name}): steady-state sweep, {len(sweep.speed_fractions) * len(sweep.torque_fractions)} "
          f"points in {sweep.wall_time_s:.1f} s on {sweep.workers} worker(s)")
    rows = []
    for i, torque in enumerate(sweep.torque_Nm):
        for j, speed in enumerate(sweep.speed_rpm):
            p = sweep.points[name][i][j]
            text = (f"failed: {p['error']}" if p["error"] else
                    f"{p['contact_force_p2p_N'] / 1e3:.2f}" + (" (retried at twice the steps)" if p["retried"] else ""))
            rows.append((f"{speed:.0f} rpm, {torque:.0f} Nm: contact-force p2p [kN]", text))
    print_rows(rows)
    return data


def print_rows(rows):
    width = max(len(k) for k, _ in rows)
    for key, value in rows:
        print(f"  {key:<{width}}  {value}")

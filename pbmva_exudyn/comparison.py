"""Validation runs of the absorbers against the original gearbox (paper sec. 4, Figs. 8, 9).

Two virtual experiments per system (:mod:`pbmva_exudyn.systems` names them):

- a **run-up** under the load torque, from rest to the model's end speed (by default
  0-1250 rpm), either PI speed-controlled (as the validation run-ups of Fig. 9: the
  absorber shaft is free, so an absorber can act) or with an ideal speed source (Fig. 5:
  the source holds the absorber shaft and takes every absorber torque). Its contact force
  is order-analysed in the angle of the order shaft (:func:`~pbmva_exudyn.waterfall.order_map`,
  order spectra per speed bin with :meth:`~pbmva_exudyn.waterfall.OrderMap.binned`) and
  mapped over frequency and speed (:func:`~pbmva_exudyn.waterfall.frequency_map`, the Fig. 9
  waterfall);
- a **steady-state sweep** (:mod:`pbmva_exudyn.sweeps`): the ``nominal`` scenario on a grid
  of speed and torque fractions of the operating point, in parallel.

The active variant ``pbmva_active`` is defined in :mod:`pbmva_exudyn.systems` (module
docstring, quoted by :func:`~pbmva_exudyn.systems.active_definition`).

A run-up whose solve fails at the very start is run again from :data:`START_SPEED_FRACTION`
of the end speed, and the result records the start speed. (Scenario run-ups start half a
two-pair zone away from a stiffness jump, which removed the failures seen when the drive
shaft started on the jump; the guard stays for drivetrains where that is not enough.)

Example
-------
>>> from pbmva_exudyn.model_file import load_model
>>> m = load_model("wind_turbine")
>>> a = runup_analysis("original", m.drivetrain, m.operating_point, RunupSettings(600 * RPM, 0.6))
>>> round(a.settings["end_speed_rpm"])
600
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field

import numpy as np

from . import components as c
from . import scenarios
from .builder import SolverError
from .optimisation import make_executor
from .results import write_json
from .settings import RPM, RunupSettings, SolverSettings
from .systems import system_label
from .comparison_plots import check_figure_path, plot_waterfall
from .sweeps import (SWEEP_SPEED_FRACTIONS, SWEEP_TORQUE_FRACTIONS, Sweep, check_workers, finite_or_none,
                     map_tasks, print_rows, sweep_systems)
from .waterfall import frequency_map, order_map

MAX_ORDER = 100.0
"""Highest order of the run-up order maps [-]; the waterfalls reach its frequency at top speed."""

REVOLUTIONS_PER_BLOCK = 2
"""Order-map block length [revolutions]: 0.5 order resolution, enough to part the mesh
orders; a run-up from rest to 1250 rpm in 4 s turns only about 42 revolutions."""

BLOCK_OVERLAP = 0.75
"""Overlap of the order-map blocks [-]."""

SPEED_BINS = 50
"""Speed bins of the order spectra over the run-up's speed range [-]. Blocks of whole
revolutions lie far apart in speed at low speed, so low bins can be empty (NaN)."""

START_SPEED_FRACTION = 0.01
"""Start speed of a run-up whose solve fails at rest, over the end speed [-]."""

_START_FAILURE = 0.01
"""A run-up solve that fails within this fraction of the ramp time failed at the start."""

def run_runup(plant, op, runup: RunupSettings, controller=None, solver: SolverSettings = SolverSettings()):
    """A run-up of :func:`~pbmva_exudyn.scenarios.runup`, from a small speed when the start from rest fails.

    Returns
    -------
    Result
        ``settings["start_speed_rpm"]`` is 0 for a start from rest.
    """
    try:
        result = scenarios.runup(plant, op, runup, solver, controller)
    except SolverError as err:
        if err.time > _START_FAILURE * runup.ramp_time:
            raise
        result = scenarios.runup(plant, op, dataclasses.replace(runup, start_speed=START_SPEED_FRACTION
                                                                 * runup.end_speed), solver, controller)
    return result


@dataclass
class RunupAnalysis:
    """Order analysis of one system's run-up (the data behind a Fig. 9 panel).

    Attributes
    ----------
    name : str
    orders : tuple of float
        The mesh orders sliced (25, 50, 75 on the wind turbine) [-].
    order_map : OrderMap
        Contact-force order spectra per block of revolutions [N].
    binned : OrderMap
        The same averaged into speed bins (NaN where a bin is empty) [N].
    frequency_map : FrequencyMap
        Contact-force (mean removed) amplitude over frequency and speed [N].
    metrics : dict
        ``contact_force_max_N`` and ``contact_force_max_speed_rpm``, ``contact_force_min_N``,
        ``contact_loss_fraction``, per order ``order_peaks_N`` and ``order_peak_speeds_rpm``.
    settings : dict
        Run-up, drive, step, solve and wall times, ``start_speed_rpm`` and
        ``analysis_start_speed_rpm`` (the order analysis starts after the order shaft last
        turned backwards: a shaft caught in the absorber's potential at low speed has no
        angle domain).
    """

    name: str
    orders: tuple
    order_map: object
    binned: object
    frequency_map: object
    metrics: dict
    settings: dict = field(default_factory=dict)

    def slices(self) -> dict:
        """Amplitude of each order against the block speeds ``order_map.speed_rpm`` [N]."""
        return {f"{o:g}": self.order_map.slice(o) for o in self.orders}

    def at_speed(self, order: float, speed_rpm: float) -> float:
        """Amplitude of an order in the block nearest a speed [N]."""
        return float(self.order_map.slice(order)[np.argmin(np.abs(self.order_map.speed_rpm - speed_rpm))])

    def to_json(self) -> dict:
        """Metrics, settings, order slices (per block) and the order spectra per speed bin (JSON-ready)."""
        return {"system": self.name, "metrics": self.metrics, "settings": self.settings,
                "order_slices": {"speed_rpm": self.order_map.speed_rpm.tolist(),
                                 **{o: v.tolist() for o, v in self.slices().items()}},
                "order_spectra": {"speed_rpm": self.binned.speed_rpm.tolist(), "orders": self.binned.orders.tolist(),
                                  "amplitude_N": [finite_or_none(row) for row in self.binned.amplitude]}}


def analyse_runup(result, name: str) -> RunupAnalysis:
    """Order maps, speed-binned spectra and the frequency waterfall of a run-up's contact force."""
    shaft = result.order_shaft()
    force = result.contact_force[result.mesh.name]
    angle = result.angles[shaft]
    backward = np.flatnonzero(np.diff(angle) < 0)
    k = slice(int(backward[-1]) + 1 if backward.size else 0, None)
    t, f, q, w = result.time[k], force[k], angle[k], result.speeds[shaft][k]
    omap = order_map(t, f, q, REVOLUTIONS_PER_BLOCK, MAX_ORDER, BLOCK_OVERLAP)
    top = float(w.max())
    fmap = frequency_map(t, f - f.mean(), w, max_frequency=MAX_ORDER * top / (2.0 * math.pi))
    binned = omap.binned(np.linspace(0.0, top / RPM, SPEED_BINS + 1))
    orders = tuple(result.default_orders())
    speed = result.speeds[shaft] / RPM
    peaks = {f"{o:g}": omap.slice(o) for o in orders}
    metrics = {"contact_force_max_N": float(force.max()), "contact_force_max_speed_rpm": float(speed[force.argmax()]),
               "contact_force_min_N": float(force.min()), "contact_loss_fraction": float(np.mean(force <= 0.0)),
               "order_peaks_N": {o: float(a.max()) for o, a in peaks.items()},
               "order_peak_speeds_rpm": {o: float(omap.speed_rpm[a.argmax()]) for o, a in peaks.items()}}
    kept = ("end_speed_rpm", "ramp_time_s", "load_torque_Nm", "step_s", "steps", "solve_time_s", "start_speed_rpm")
    settings = {key: result.settings[key] for key in kept}
    settings.update({key: result.settings[key] for key in ("kp_Nms_per_rad", "ki_Nm_per_rad", "bandwidth_Hz")
                     if key in result.settings})
    settings.update(controlled=bool(result.drivetrain.of_type(c.SpeedController)), order_shaft=shaft,
                    analysis_start_speed_rpm=float(w[0] / RPM))
    return RunupAnalysis(name, orders, omap, binned, fmap, metrics, settings)


def runup_analysis(name, plant, op, runup, controller=None, solver: SolverSettings = SolverSettings()):
    """Run-up and its analysis in one call (a worker task: only the maps travel back)."""
    started = time.perf_counter()
    analysis = analyse_runup(run_runup(plant, op, runup, controller, solver), name)
    analysis.settings["wall_time_s"] = time.perf_counter() - started
    return analysis


def runup_systems(model, systems: dict, runup: RunupSettings | None = None, *, controlled: bool = True,
                  workers=None, progress: bool = True, solver: SolverSettings = SolverSettings()) -> dict:
    """Run-ups of several systems under the model's load, in parallel.

    Parameters
    ----------
    model : Model
    systems : dict
        Name -> plant.
    runup : RunupSettings, optional
        Default: the model's (0-1250 rpm in 4 s on the wind turbine).
    controlled : bool
        PI-controlled motor following the ramp (default; an absorber on the drive shaft can
        only act so) instead of an ideal speed source.
    workers, progress, solver
        As :func:`sweep_systems`.

    Returns
    -------
    dict
        Name -> :class:`RunupAnalysis`.
    """
    runup = model.runup if runup is None else runup
    controller = model.controller if controlled else None
    tasks = [(name, plant, model.operating_point, runup, controller, solver) for name, plant in systems.items()]
    return dict(zip(systems, map_tasks(runup_analysis, tasks, check_workers(workers), progress, "run-ups")))


@dataclass
class Comparison:
    """Run-ups and sweep of a set of systems (either may be absent)."""

    runups: dict
    sweep: Sweep | None


def compare_systems(model, systems: dict, *, runups: bool = True, sweep: bool = True,
                    runup: RunupSettings | None = None, controlled: bool = True,
                    speed_fractions=SWEEP_SPEED_FRACTIONS, torque_fractions=SWEEP_TORQUE_FRACTIONS,
                    workers=None, progress: bool = True, solver: SolverSettings = SolverSettings()) -> Comparison:
    """Run-ups and steady-state sweep of several systems on one executor.

    Parameters
    ----------
    model : Model
    systems : dict
        Name -> plant, e.g. :func:`~pbmva_exudyn.systems.named_systems`.
    runups, sweep : bool
        Which experiments to run.
    runup, controlled
        See :func:`runup_systems`.
    speed_fractions, torque_fractions
        See :func:`sweep_systems`.
    workers : int or concurrent.futures.Executor, optional
        Worker processes (default: the CPU count), or an executor.
    progress : bool
    solver : SolverSettings

    Returns
    -------
    Comparison

    Example
    -------
    >>> from pbmva_exudyn.model_file import load_model
    >>> m = load_model("wind_turbine")
    >>> out = compare_systems(m, {"original": m.drivetrain}, runups=False, speed_fractions=(1.0,),
    ...                       torque_fractions=(1.0,), workers=1, progress=False)
    >>> round(float(out.sweep.metric("original", "order_25")[0]) / 1e3, 1)  # kN
    16.4
    """
    workers = check_workers(workers)
    executor, own = make_executor(workers)
    shared = executor or 1
    try:
        analyses = runup_systems(model, systems, runup, controlled=controlled, workers=shared, progress=progress,
                                 solver=solver) if runups else {}
        points = sweep_systems(model, systems, speed_fractions, torque_fractions, workers=shared, progress=progress,
                               solver=solver) if sweep else None
        if points is not None and isinstance(workers, int):
            points.workers = workers
    finally:
        if own:
            executor.shutdown(wait=True, cancel_futures=True)
    return Comparison(analyses, points)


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
    >>> from pbmva_exudyn.model_file import load_model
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


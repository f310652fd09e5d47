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
- a **steady-state sweep**: the ``nominal`` scenario (PI-controlled motor, load, evaluated
  over whole revolutions after settling) on a grid of speed and torque fractions of the
  operating point, in parallel on a ``concurrent.futures`` executor.

The active variant ``pbmva_active`` is defined in :mod:`pbmva_exudyn.systems` (module
docstring, quoted by :func:`~pbmva_exudyn.systems.active_definition`).

Two numerical guards, both recorded in the results: a steady-state point whose Newton
iteration fails (it happens now and then at the stiffness jumps with the coarse default
step of low speeds) is run once more with twice the steps per period; and a run-up whose
solve fails at the very start (the drive shaft starts at angle 0, on a jump of the mesh
stiffness: with the PBMVA torques nearly balanced by the drive's cancellation the shaft
sits on the jump and the Newton iteration cannot converge) starts from
:data:`START_SPEED_FRACTION` of the end speed instead of from rest.

Example
-------
>>> from pbmva_exudyn.model_file import load_model
>>> m = load_model("wind_turbine")
>>> sweep = sweep_systems(m, {"original": m.drivetrain}, (0.5, 1.0), (1.0,), workers=1, progress=False)
>>> sweep.speed_rpm.tolist(), [round(v / 1e3) for v in sweep.metric("original", "contact_force_p2p_N")]
([500.0, 1000.0], [30, 27])
"""

from __future__ import annotations

import dataclasses
import math
import os
import sys
import time
from concurrent.futures import as_completed
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from tqdm import tqdm

from . import components as c
from . import scenarios
from .builder import SolverError
from .optimisation import make_executor
from .plots import COLOURS, save_figure
from .results import write_json
from .settings import RPM, RunupSettings, SolverSettings
from .systems import system_label
from .waterfall import frequency_map, order_map, plot_order_slices

SWEEP_SPEED_FRACTIONS = (0.5, 0.6, 0.7, 0.8, 0.9, 1.0)
"""Default speeds of the sweep over the nominal speed [-] (the paper's 50-100 % range)."""

SWEEP_TORQUE_FRACTIONS = (0.5, 0.75, 1.0)
"""Default load torques of the sweep over the nominal torque [-]."""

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

LINE_STYLES = {"pbmva_active": "--", "tmd_paper": "-."}
"""Line styles that keep overlapping systems apart (pbmva_active equals pbmva above its crossover)."""

COLOUR_RANGE = 1e-3
"""Lowest colour of the waterfalls relative to the highest (60 dB)."""

START_SPEED_FRACTION = 0.01
"""Start speed of a run-up whose solve fails at rest, over the end speed [-]."""

_START_FAILURE = 0.01
"""A run-up solve that fails within this fraction of the ramp time failed at the start."""

_FIGURE_SUFFIXES = ("", ".png", ".svg")
_FORMATS = (".png", ".svg")


_MIN_POOL_RUNS = 24
"""Below this many steady-state runs (about 0.1 s each) a sweep with the default workers runs
inline: starting a process pool costs more (1-2 s)."""


def _check_workers(workers, runs=None):
    if workers is None:
        return 1 if runs is not None and runs < _MIN_POOL_RUNS else os.cpu_count() or 1
    if hasattr(workers, "submit"):
        return workers
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise ValueError(f"workers = {workers!r}: must be an integer >= 1 or a concurrent.futures Executor")
    return int(workers)


def _check_fractions(name, values, allow_zero=False):
    try:
        values = tuple(float(v) for v in values)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {values!r}: must be a list of numbers") from None
    bad = [v for v in values if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero)]
    if not values or bad:
        raise ValueError(f"{name} = {list(values)}: need at least one, each finite and "
                         f"{'>= 0' if allow_zero else '> 0'}")
    return values


def _check_figure_path(path):
    if path is not None and Path(path).suffix.lower() not in _FIGURE_SUFFIXES:
        raise ValueError(f"figure {str(path)!r}: must end in .png or .svg (or have no suffix for both)")


def _progress_bar(enabled, total, desc):
    return tqdm(total=total, unit="run", desc=desc, file=sys.stderr, dynamic_ncols=True,
                disable=not (enabled and sys.stderr.isatty()))


def _finite_or_none(values):
    """A JSON-ready list: NaN (a failed point, an empty speed bin) becomes None."""
    return [None if v is None or not math.isfinite(v) else float(v) for v in np.ravel(values)]


def _map_tasks(function, tasks, workers, progress, desc):
    """``[function(*task) for task in tasks]``, on the executor of ``workers`` with a progress bar."""
    executor, own = make_executor(workers)
    results = [None] * len(tasks)
    with _progress_bar(progress, len(tasks), desc) as bar:
        try:
            if executor is None:
                for i, task in enumerate(tasks):
                    results[i] = function(*task)
                    bar.update(1)
            else:
                futures = {executor.submit(function, *task): i for i, task in enumerate(tasks)}
                for future in as_completed(futures):
                    results[futures[future]] = future.result()
                    bar.update(1)
        finally:
            if own:
                executor.shutdown(wait=True, cancel_futures=True)
    return results


def order_ripple(order_amplitudes) -> float:
    """RMS of the mesh-order content ``sqrt(sum A_n^2 / 2)`` of order amplitudes [same unit].

    Example
    -------
    >>> round(order_ripple({"25": 3.0, "50": 4.0}), 4)
    3.5355
    """
    values = np.asarray(list(order_amplitudes.values()), dtype=float)
    return float(np.sqrt(np.sum(values**2) / 2.0))


# --------------------------------------------------------------------------- steady state

def nominal_point(plant, op, controller, solver: SolverSettings = SolverSettings()) -> dict:
    """One steady-state point: window metrics of the ``nominal`` scenario (a worker task).

    Parameters
    ----------
    plant : Drivetrain
    op : OperatingPoint
    controller : ControllerSettings
    solver : SolverSettings

    Returns
    -------
    dict
        :meth:`~pbmva_exudyn.results.Result.metrics` (``contact_force_p2p_N``,
        ``order_amplitudes_N``, ...) plus ``order_ripple_rms_N`` (:func:`order_ripple`),
        ``drive_acceleration_p2p_rad_s2``, ``speed_rpm``, ``load_torque_Nm``, ``step_s``,
        ``retried`` (the first solve failed and twice the steps per period were used) and
        ``error`` (the message when both failed; the metrics are then NaN).
    """
    point = {"speed_rpm": op.speed_rpm, "load_torque_Nm": op.load_torque, "retried": False, "error": None}
    finer = dataclasses.replace(solver, steps_per_period=2 * solver.steps_per_period,
                                step=None if solver.step is None else solver.step / 2)
    for attempt in (solver, finer):
        try:
            r = scenarios.nominal(plant, op, controller, attempt)
        except SolverError as err:
            point.update(retried=True, error=str(err))
            continue
        k = r.in_window()
        acceleration = np.gradient(r.speeds[r.drive_shaft], r.time)[k]
        m = r.metrics()
        ripple = order_ripple(m["order_amplitudes_N"]) if m["order_amplitudes_N"] else math.nan
        point.update(m, error=None, step_s=r.settings["step_s"], order_ripple_rms_N=ripple,
                     drive_acceleration_p2p_rad_s2=float(np.ptp(acceleration)))
        return point
    point.update(contact_force_p2p_N=math.nan, order_amplitudes_N=None, order_ripple_rms_N=math.nan)
    return point


@dataclass
class Sweep:
    """Steady-state points of several systems on a speed x torque grid.

    Attributes
    ----------
    speed_fractions, torque_fractions : tuple of float
        Of the operating point's speed and load torque [-].
    nominal_speed : float
        [rad/s]
    nominal_torque : float
        [Nm]
    points : dict
        System name -> ``points[name][i][j]``, the :func:`nominal_point` dict of torque
        ``i`` and speed ``j``.
    wall_time_s : float
    workers : int or str
        Worker processes, or the executor's type.
    """

    speed_fractions: tuple
    torque_fractions: tuple
    nominal_speed: float
    nominal_torque: float
    points: dict
    wall_time_s: float = 0.0
    workers: object = 1

    @property
    def speed_rpm(self) -> np.ndarray:
        """Sweep speeds [rpm]."""
        return np.asarray(self.speed_fractions) * self.nominal_speed / RPM

    @property
    def torque_Nm(self) -> np.ndarray:
        """Sweep torques [Nm]."""
        return np.asarray(self.torque_fractions) * self.nominal_torque

    @property
    def orders(self) -> list:
        """Order keys (``"25"``, ...) of the points' order amplitudes; empty if no point has them."""
        return next((list(p["order_amplitudes_N"]) for rows in self.points.values() for row in rows for p in row
                     if p.get("order_amplitudes_N")), [])

    @property
    def nominal_torque_index(self) -> int:
        """Index of the torque fraction nearest 1 (the "at nominal torque" row)."""
        return int(np.argmin(np.abs(np.asarray(self.torque_fractions) - 1.0)))

    def value(self, point: dict, key: str) -> float:
        """A metric of a point; ``key`` ``"order_<n>"`` is the amplitude of order n [N]; NaN if failed."""
        if key.startswith("order_") and key != "order_ripple_rms_N":
            amplitudes = point.get("order_amplitudes_N")
            return math.nan if not amplitudes else float(amplitudes.get(key.removeprefix("order_"), math.nan))
        value = point.get(key)
        return math.nan if value is None else float(value)

    def metric(self, name: str, key: str, torque_index: int | None = None) -> np.ndarray:
        """A metric against speed at one torque (default nominal) [its unit]."""
        row = self.points[name][self.nominal_torque_index if torque_index is None else torque_index]
        return np.array([self.value(p, key) for p in row])

    def map(self, name: str, key: str) -> np.ndarray:
        """A metric over torque (rows) and speed (columns)."""
        return np.array([[self.value(p, key) for p in row] for row in self.points[name]])

    def to_json(self) -> dict:
        """The ``sweep.json`` layout.

        Returns
        -------
        dict
            ``settings`` (grid, nominal point, wall time, workers) and, per system name,
            ``speed_rpm``, ``torque_Nm`` (the nominal row's), ``contact_force_p2p_N``,
            ``order_amplitudes_N`` (per order, against speed) at nominal torque, and ``map``:
            ``speed_rpm``, ``torque_Nm``, ``contact_force_p2p_N`` (rows: torques) and
            ``points`` (every point's metrics). Failed points are None.
        """
        data = {"settings": {"speed_fractions": list(self.speed_fractions),
                             "torque_fractions": list(self.torque_fractions),
                             "nominal_speed_rpm": self.nominal_speed / RPM, "nominal_torque_Nm": self.nominal_torque,
                             "wall_time_s": self.wall_time_s, "workers": self.workers}}
        for name, rows in self.points.items():
            data[name] = {
                "speed_rpm": self.speed_rpm.tolist(), "torque_Nm": float(self.torque_Nm[self.nominal_torque_index]),
                "contact_force_p2p_N": _finite_or_none(self.metric(name, "contact_force_p2p_N")),
                "order_amplitudes_N": {o: _finite_or_none(self.metric(name, f"order_{o}")) for o in self.orders},
                "map": {"speed_rpm": self.speed_rpm.tolist(), "torque_Nm": self.torque_Nm.tolist(),
                        "contact_force_p2p_N": [_finite_or_none(r) for r in self.map(name, "contact_force_p2p_N")],
                        "points": rows}}
        return data


def sweep_systems(model, systems: dict, speed_fractions=SWEEP_SPEED_FRACTIONS,
                  torque_fractions=SWEEP_TORQUE_FRACTIONS, *, workers=None, progress: bool = True,
                  solver: SolverSettings = SolverSettings()) -> Sweep:
    """Steady-state sweep of several systems over speed and torque fractions of the operating point.

    Parameters
    ----------
    model : Model
        Operating point and controller.
    systems : dict
        Name -> plant (Drivetrain without drives or loads).
    speed_fractions, torque_fractions : sequence of float
        Of the operating point's speed and load torque [-].
    workers : int or concurrent.futures.Executor, optional
        Worker processes (default: the CPU count, but inline for fewer than 24 runs; 1 runs
        inline), or an executor.
    progress : bool
        tqdm bar on stderr (when it is a terminal).
    solver : SolverSettings

    Returns
    -------
    Sweep
    """
    speed_fractions = _check_fractions("speed fractions", speed_fractions)
    torque_fractions = _check_fractions("torque fractions", torque_fractions, allow_zero=True)
    workers = _check_workers(workers, len(systems) * len(speed_fractions) * len(torque_fractions))
    op = model.operating_point
    keys = [(name, i, j) for name in systems for i in range(len(torque_fractions)) for j in range(len(speed_fractions))]
    tasks = [(systems[name], op.scaled(speed_fractions[j], torque_fractions[i]), model.controller, solver)
             for name, i, j in keys]
    started = time.perf_counter()
    done = _map_tasks(nominal_point, tasks, workers, progress, "sweep")
    points = {name: [[None] * len(speed_fractions) for _ in torque_fractions] for name in systems}
    for (name, i, j), point in zip(keys, done):
        points[name][i][j] = point
    return Sweep(speed_fractions, torque_fractions, op.speed, op.load_torque, points,
                 time.perf_counter() - started, workers if isinstance(workers, int) else type(workers).__name__)


# --------------------------------------------------------------------------- run-ups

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
                                  "amplitude_N": [_finite_or_none(row) for row in self.binned.amplitude]}}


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
    return dict(zip(systems, _map_tasks(runup_analysis, tasks, _check_workers(workers), progress, "run-ups")))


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
    5.9
    """
    workers = _check_workers(workers)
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


# --------------------------------------------------------------------------- figures

def _new_figure(size):
    from matplotlib.figure import Figure

    return Figure(figsize=size, layout="constrained")


def _kilo(map_):
    """A copy of an order or frequency map in kN (the figures' unit)."""
    return dataclasses.replace(map_, amplitude=map_.amplitude * 1e-3)


def colour_range(analyses: dict) -> tuple:
    """``(vmin, vmax)`` [N] shared by the waterfalls of all systems: the highest amplitude of
    any of them and :data:`COLOUR_RANGE` below it."""
    vmax = max(float(np.nanmax(a.frequency_map.amplitude)) for a in analyses.values())
    return COLOUR_RANGE * vmax, vmax


def plot_waterfall(analysis: RunupAnalysis, path, vmin=None, vmax=None, title: str | None = None) -> dict:
    """The Fig. 9 waterfall of one run-up: contact-force amplitude over speed and frequency.

    Parameters
    ----------
    analysis : RunupAnalysis
    path : str or Path
        File; without a suffix both PNG and SVG are written.
    vmin, vmax : float, optional
        Colour range [N]; give the same to every system (:func:`colour_range`).
    title : str, optional

    Returns
    -------
    dict
        ``paths`` (files written) and ``vmin_N``, ``vmax_N``: the colour range as drawn.
    """
    _check_figure_path(path)
    fig = _new_figure((8, 5))
    mesh = _kilo(analysis.frequency_map).plot(
        ax=fig.subplots(), vmin=None if vmin is None else vmin * 1e-3, vmax=None if vmax is None else vmax * 1e-3,
        order_lines=analysis.orders, amplitude_label="Contact-force amplitude [kN]")
    mesh.axes.set_title(title or f"{analysis.name}: run-up waterfall of the contact force")
    # the same speed axis for every system, whatever speed its order analysis starts at
    mesh.axes.set_xlim(0.0, analysis.settings["end_speed_rpm"])
    drawn = {"vmin_N": float(mesh.norm.vmin) * 1e3, "vmax_N": float(mesh.norm.vmax) * 1e3}
    return {"paths": save_figure(fig, path, _FORMATS), **drawn}


def plot_waterfalls(analyses: dict, directory, prefix: str = "fig9_waterfall_", titles: dict | None = None) -> dict:
    """A waterfall per system on the colour scale of all of them (:func:`colour_range`).

    Returns
    -------
    dict
        Name -> :func:`plot_waterfall` result (files ``<prefix><name>.png`` and ``.svg``).
    """
    vmin, vmax = colour_range(analyses)
    titles = titles or {}
    return {name: plot_waterfall(a, Path(directory) / f"{prefix}{name}", vmin, vmax, titles.get(name))
            for name, a in analyses.items()}


def plot_slices(analyses: dict, path, orders=None) -> list:
    """Order slices (25, 50, 75 on the wind turbine) against speed of all systems, one panel per order,
    at the block speeds of each run-up's order map.

    Returns
    -------
    list of Path
    """
    _check_figure_path(path)
    orders = next(iter(analyses.values())).orders if orders is None else tuple(orders)
    fig = _new_figure((8, 2.6 * len(orders)))
    axes = fig.subplots(len(orders), 1, sharex=True, squeeze=False)[:, 0]
    maps = {name: _kilo(a.order_map) for name, a in analyses.items()}
    for ax, order in zip(axes, orders):
        plot_order_slices(maps, [order], ax=ax, amplitude_label=f"Order {order:g} [kN]")
        for line, name in zip(ax.get_lines(), maps):
            line.set(color=COLOURS.get(name, line.get_color()), linestyle=LINE_STYLES.get(name, "-"), marker=".")
        ax.legend(fontsize="small", ncol=2)
        ax.grid(True, alpha=0.3)
    for ax in axes[:-1]:
        ax.set_xlabel("")
    axes[0].set_title(f"Contact-force order amplitudes over the run-up (blocks of {REVOLUTIONS_PER_BLOCK} revolutions)")
    return save_figure(fig, path, _FORMATS)


def plot_p2p(sweep: Sweep, path, torque_index: int | None = None) -> list:
    """Contact-force p2p and first mesh-order amplitude against speed, all systems, at one torque (default nominal)."""
    _check_figure_path(path)
    i = sweep.nominal_torque_index if torque_index is None else torque_index
    fig = _new_figure((10, 4.2))
    left, right = fig.subplots(1, 2, sharex=True)
    first = (sweep.orders or [None])[0]
    for name in sweep.points:
        style = {"color": COLOURS.get(name), "linestyle": LINE_STYLES.get(name, "-"), "marker": "o", "label": name}
        left.plot(sweep.speed_rpm, sweep.metric(name, "contact_force_p2p_N", i) * 1e-3, **style)
        if first is not None:
            right.plot(sweep.speed_rpm, sweep.metric(name, f"order_{first}", i) * 1e-3, **style)
    left.set_ylabel("Contact-force peak-to-peak [kN]")
    right.set_ylabel(f"Contact force, order {first} [kN]")
    for ax in (left, right):
        ax.set_xlabel("Drive shaft speed [rpm]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="small")
    fig.suptitle(f"Steady state at {sweep.torque_Nm[i]:.0f} Nm load")
    return save_figure(fig, path, _FORMATS)


def plot_speed_torque_map(sweep: Sweep, path, reference: str = "original") -> list:
    """Speed-torque maps: p2p of ``reference`` [kN], and of each other system its p2p change
    against ``reference`` [%] (negative: lower ripple), numbers in the cells."""
    _check_figure_path(path)
    names = list(sweep.points)
    fig = _new_figure((4.2 * len(names), 3.6))
    axes = np.atleast_1d(fig.subplots(1, len(names), sharey=True))
    base = sweep.map(reference, "contact_force_p2p_N")
    for ax, name in zip(axes, names):
        values = sweep.map(name, "contact_force_p2p_N")
        if name == reference:
            shown, label, kw = values * 1e-3, "p2p [kN]", {"cmap": "viridis"}
        else:
            shown, label = 100.0 * (values / base - 1.0), "p2p change [%]"
            limit = float(np.nanmax(np.abs(shown))) or 1.0
            kw = {"cmap": "RdBu_r", "vmin": -limit, "vmax": limit}
        mesh = ax.pcolormesh(sweep.speed_rpm, sweep.torque_Nm * 1e-3, shown, shading="nearest", **kw)
        fig.colorbar(mesh, ax=ax, label=label)
        for (i, j), v in np.ndenumerate(shown):
            ax.annotate(f"{v:.0f}", (sweep.speed_rpm[j], sweep.torque_Nm[i] * 1e-3), ha="center", va="center",
                        fontsize="x-small")
        ax.set_title(name)
        ax.set_xlabel("Drive shaft speed [rpm]")
    axes[0].set_ylabel("Load torque [kNm]")
    return save_figure(fig, path, _FORMATS)


def plot_sweep(sweep: Sweep, path) -> list:
    """Contact-force p2p against speed, one line per system and torque (the ``pbmva sweep`` plot)."""
    _check_figure_path(path)
    fig = _new_figure((8, 4.5))
    ax = fig.subplots()
    styles = ["-", "--", ":", "-."]
    for k, name in enumerate(sweep.points):
        for i, torque in enumerate(sweep.torque_Nm):
            ax.plot(sweep.speed_rpm, sweep.metric(name, "contact_force_p2p_N", i) * 1e-3, marker="o",
                    color=COLOURS.get(name, f"C{k}"), linestyle=styles[i % len(styles)],
                    label=f"{name}, {torque:.0f} Nm")
    ax.set_xlabel("Drive shaft speed [rpm]")
    ax.set_ylabel("Contact-force peak-to-peak [kN]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    return save_figure(fig, path, _FORMATS)


# --------------------------------------------------------------------------- verdicts

def reduction_percent(value, reference) -> np.ndarray:
    """``100 (1 - value / reference)`` [%], elementwise."""
    return 100.0 * (1.0 - np.asarray(value, dtype=float) / np.asarray(reference, dtype=float))


def absorber_verdict(sweep: Sweep, name: str, reference: str = "original", order: str | None = None) -> dict:
    """Where an absorber helps or harms against the reference, at nominal torque.

    Returns
    -------
    dict
        ``p2p_reduction_percent`` per speed, ``worse_p2p_speeds_rpm``; for ``order``
        (default the first mesh order): ``order``, ``order_reduction_percent`` per speed,
        ``worse_order_speeds_rpm``, ``order_reduction_at_nominal_percent`` (at the speed
        fraction nearest 1) and ``worst_order_speed_rpm`` / ``worst_order_ratio`` (highest
        amplitude over the reference's).
    """
    p2p = reduction_percent(sweep.metric(name, "contact_force_p2p_N"), sweep.metric(reference, "contact_force_p2p_N"))
    order = (sweep.orders or [None])[0] if order is None else order
    out = {"p2p_reduction_percent": p2p.tolist(), "worse_p2p_speeds_rpm": sweep.speed_rpm[p2p < 0].tolist()}
    if order is not None:
        ratio = sweep.metric(name, f"order_{order}") / sweep.metric(reference, f"order_{order}")
        nominal = int(np.argmin(np.abs(np.asarray(sweep.speed_fractions) - 1.0)))
        worst = int(np.nanargmax(ratio))
        out.update(order=order, order_reduction_percent=(100.0 * (1.0 - ratio)).tolist(),
                   worse_order_speeds_rpm=sweep.speed_rpm[ratio > 1.0].tolist(),
                   order_reduction_at_nominal_percent=float(100.0 * (1.0 - ratio[nominal])),
                   nominal_speed_rpm=float(sweep.speed_rpm[nominal]),
                   worst_order_speed_rpm=float(sweep.speed_rpm[worst]), worst_order_ratio=float(ratio[worst]))
    return out


# --------------------------------------------------------------------------- CLI studies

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
    _check_figure_path(waterfall)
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
    rows += [("order analysis from [rpm]", f"{s['analysis_start_speed_rpm']:.0f}"),
             ("steps, step [s], solve time [s]", f"{s['steps']}, {s['step_s']:.3g}, {s['solve_time_s']:.2f}")]
    _print_rows(rows)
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
        :meth:`Sweep.to_json` (the system under its :func:`~pbmva_exudyn.systems.system_label`).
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
    >>> from pbmva_exudyn.model_file import load_model
    >>> m = load_model("wind_turbine")
    >>> data = sweep_study(m, m.drivetrain, [0.5, 1.0], [1.0], workers=1)  # doctest: +SKIP
    """
    _check_figure_path(plot)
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
    _print_rows(rows)
    return data


def _print_rows(rows):
    width = max(len(k) for k, _ in rows)
    for key, value in rows:
        print(f"  {key:<{width}}  {value}")

"""Steady-state sweeps: the ``nominal`` scenario of several systems on a grid of speed and
torque fractions of the operating point, in parallel on a ``concurrent.futures`` executor
(the optimizer's, :func:`~pbmva_exudyn.parallel.make_executor`), and the verdicts drawn
from them (where an absorber helps or harms).

A point whose solve fails is run once more with twice the steps per period and recorded
as retried; a second failure gives NaN metrics and the error message, not an exception.

Example
-------
>>> from pbmva_exudyn.drivetrain.files.model_file import load_model
>>> m = load_model("wind_turbine")
>>> sweep = sweep_systems(m, {"original": m.drivetrain}, (0.5, 1.0), (1.0,), workers=1, progress=False)
>>> sweep.speed_rpm.tolist(), [round(v / 1e3) for v in sweep.metric("original", "contact_force_p2p_N")]
([500.0, 1000.0], [37, 36])
"""

from __future__ import annotations

import dataclasses
import math
import os
import time
from dataclasses import dataclass

import numpy as np

from ..drivetrain.solve import scenarios
from ..drivetrain.build.builder import SolverError
from ..drivetrain.description.components import Drivetrain
from ..drivetrain.description.model import require_model
from ..cluster import workers_text
from ..parallel import map_tasks
from ..drivetrain.description.settings import RPM, SolverSettings


SWEEP_SPEED_FRACTIONS = (0.5, 0.6, 0.7, 0.8, 0.9, 1.0)
"""Default speeds of the sweep over the nominal speed [-] (the paper's 50-100 % range)."""


SWEEP_TORQUE_FRACTIONS = (0.5, 0.75, 1.0)
"""Default load torques of the sweep over the nominal torque [-]."""


_MIN_POOL_RUNS = 24
"""Below this many steady-state runs (about 0.1 s each) a sweep with the default workers runs
inline: starting a process pool costs more (1-2 s)."""


def check_workers(workers, runs=None):
    if workers is None:
        return 1 if runs is not None and runs < _MIN_POOL_RUNS else os.cpu_count() or 1
    if hasattr(workers, "submit"):
        return workers
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise ValueError(f"workers = {workers!r}: must be an integer >= 1 or a concurrent.futures Executor")
    return int(workers)


def check_fractions(name, values, allow_zero=False):
    try:
        values = tuple(float(v) for v in values)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {values!r}: must be a list of numbers") from None
    bad = [v for v in values if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero)]
    if not values or bad:
        raise ValueError(f"{name} = {list(values)}: need at least one, each finite and "
                         f"{'>= 0' if allow_zero else '> 0'}")
    return values


def finite_or_none(values):
    """A JSON-ready list: NaN (a failed point, an empty speed bin) becomes None."""
    return [None if v is None or not math.isfinite(v) else float(v) for v in np.ravel(values)]




def failure_text(err: SolverError) -> str:
    """A solver failure in one line, never with a negative time.

    A failure at a time before 0 (one the fuzzing of the command line met) is reported as
    one at the start, a failure at a NaN time as one at an unknown time.

    Example
    -------
    >>> failure_text(SolverError(-0.5, "the Newton iteration did not converge"))
    'solver failed at its start: the Newton iteration did not converge'
    """
    if err.time >= 0:
        return str(err)
    return f"solver failed {'at its start' if err.time < 0 else 'at an unknown time'}: {err.cause}"


def order_ripple(order_amplitudes) -> float:
    """RMS of the mesh-order content ``sqrt(sum A_n^2 / 2)`` of order amplitudes [same unit].

    Example
    -------
    >>> round(order_ripple({"25": 3.0, "50": 4.0}), 4)
    3.5355
    """
    values = np.asarray(list(order_amplitudes.values()), dtype=float)
    return float(np.sqrt(np.sum(values**2) / 2.0))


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
        :meth:`~pbmva_exudyn.drivetrain.results.results.Result.metrics` (``contact_force_p2p_N``,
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
            point.update(retried=True, error=failure_text(err))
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
        Worker processes, or the executor in words (:func:`~pbmva_exudyn.cluster.workers_text`).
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
                "contact_force_p2p_N": finite_or_none(self.metric(name, "contact_force_p2p_N")),
                "order_amplitudes_N": {o: finite_or_none(self.metric(name, f"order_{o}")) for o in self.orders},
                "map": {"speed_rpm": self.speed_rpm.tolist(), "torque_Nm": self.torque_Nm.tolist(),
                        "contact_force_p2p_N": [finite_or_none(r) for r in self.map(name, "contact_force_p2p_N")],
                        "points": rows}}
        return data


def sweep_systems(model, systems: dict, speed_fractions=SWEEP_SPEED_FRACTIONS,
                  torque_fractions=SWEEP_TORQUE_FRACTIONS, *, workers=None, progress: bool = True,
                  solver: SolverSettings = SolverSettings()) -> Sweep:
    """Steady-state sweep of several systems over speed and torque fractions of the operating point.

    Parameters
    ----------
    model : Model
        Operating point and controller: a loaded model file or a
        ``pv.Model(drivetrain=..., operating_point=...)``.
    systems : dict
        Name -> plant (Drivetrain without drives or loads), e.g. ``{"original": model.drivetrain,
        "pbmva": model.drivetrain.replace(add=design.elements())}``.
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

    Raises
    ------
    TypeError
        For a ``model`` that is not a :class:`~pbmva_exudyn.drivetrain.description.model.Model`, or
        ``systems`` that is not a dict of Drivetrains.
    ValueError
        For empty or non-positive fractions, or bad ``workers``.
    """
    require_model(model, "sweep_systems")
    if not isinstance(systems, dict) or not all(isinstance(s, Drivetrain) for s in systems.values()):
        raise TypeError('sweep_systems() needs systems as a dict of name -> pv.Drivetrain, e.g. '
                        f'{{"original": model.drivetrain}}, got {_described(systems)}')
    speed_fractions = check_fractions("speed fractions", speed_fractions)
    torque_fractions = check_fractions("torque fractions", torque_fractions, allow_zero=True)
    workers = check_workers(workers, len(systems) * len(speed_fractions) * len(torque_fractions))
    op = model.operating_point
    keys = [(name, i, j) for name in systems for i in range(len(torque_fractions)) for j in range(len(speed_fractions))]
    tasks = [(systems[name], op.scaled(speed_fractions[j], torque_fractions[i]), model.controller, solver)
             for name, i, j in keys]
    started = time.perf_counter()
    done = map_tasks(nominal_point, tasks, workers, progress, "sweep")
    points = {name: [[None] * len(speed_fractions) for _ in torque_fractions] for name in systems}
    for (name, i, j), point in zip(keys, done):
        points[name][i][j] = point
    return Sweep(speed_fractions, torque_fractions, op.speed, op.load_torque, points,
                 time.perf_counter() - started, workers if isinstance(workers, int) else workers_text(workers))


def _described(systems) -> str:
    if isinstance(systems, dict):
        return "{" + ", ".join(f"{name!r}: {type(s).__name__}" for name, s in systems.items()) + "}"
    return f"a {type(systems).__name__}"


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

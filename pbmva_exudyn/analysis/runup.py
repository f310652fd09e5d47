"""Run-ups and their order analysis: the data behind a Fig. 9 panel.

A run-up under the load torque, from rest to the model's end speed (by default 0-1250 rpm),
either PI speed-controlled (as the validation run-ups of Fig. 9: the absorber shaft is free,
so an absorber can act) or with an ideal speed source (Fig. 5: the source holds the absorber
shaft and takes every absorber torque). Its contact force is order-analysed in the angle of
the order shaft (:func:`~pbmva_exudyn.signals.waterfall.order_map`, order spectra per speed bin with
:meth:`~pbmva_exudyn.signals.waterfall.OrderMap.binned`) and mapped over frequency and speed
(:func:`~pbmva_exudyn.signals.waterfall.frequency_map`, the Fig. 9 waterfall).

A run-up whose solve fails at the very start is run again from :data:`START_SPEED_FRACTION`
of the end speed, and the result records the start speed. (Scenario run-ups start half a
two-pair zone away from a stiffness jump, which removed the failures seen when the drive
shaft started on the jump; the guard stays for drivetrains where that is not enough.)

Example
-------
>>> from pbmva_exudyn.drivetrain.files.model_file import load_model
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

from ..drivetrain.description import components as c
from ..drivetrain.solve import scenarios
from ..drivetrain.build.builder import SolverError
from ..drivetrain.description.settings import RPM, RunupSettings, SolverSettings
from .sweeps import finite_or_none
from ..signals.waterfall import frequency_map, order_map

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
    """A run-up of :func:`~pbmva_exudyn.drivetrain.solve.scenarios.runup`, from a small speed when the start from
    rest fails.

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


def analyse_runup(result, name: str, mesh: str | None = None) -> RunupAnalysis:
    """Order maps, speed-binned spectra and the frequency waterfall of a run-up's contact force
    of ``mesh`` (default the first), orders counted on the drive shaft."""
    mesh = mesh or result.mesh.name
    shaft = result.order_shaft()
    force = result.contact_force[mesh]
    angle = result.angles[shaft]
    backward = np.flatnonzero(np.diff(angle) < 0)
    k = slice(int(backward[-1]) + 1 if backward.size else 0, None)
    t, f, q, w = result.time[k], force[k], angle[k], result.speeds[shaft][k]
    omap = order_map(t, f, q, REVOLUTIONS_PER_BLOCK, MAX_ORDER, BLOCK_OVERLAP)
    top = float(w.max())
    fmap = frequency_map(t, f - f.mean(), w, max_frequency=MAX_ORDER * top / (2.0 * math.pi))
    binned = omap.binned(np.linspace(0.0, top / RPM, SPEED_BINS + 1))
    orders = tuple(result.default_orders(mesh))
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
    settings.update(controlled=bool(result.drivetrain.of_type(c.SpeedController)), order_shaft=shaft, mesh=mesh,
                    analysis_start_speed_rpm=float(w[0] / RPM))
    return RunupAnalysis(name, orders, omap, binned, fmap, metrics, settings)


def runup_analysis(name, plant, op, runup, controller=None, solver: SolverSettings = SolverSettings(),
                   mesh: str | None = None):
    """Run-up and its analysis of ``mesh`` in one call (a worker task: only the maps travel back)."""
    started = time.perf_counter()
    analysis = analyse_runup(run_runup(plant, op, runup, controller, solver), name, mesh)
    analysis.settings["wall_time_s"] = time.perf_counter() - started
    return analysis

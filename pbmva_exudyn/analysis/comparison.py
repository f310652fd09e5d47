"""Validation runs of several absorber systems against the original gearbox (paper sec. 4,
Figs. 8, 9): run-ups (:mod:`pbmva_exudyn.analysis.runup`) and steady-state sweeps
(:mod:`pbmva_exudyn.analysis.sweeps`) of every system, on one executor.

The systems are named by :mod:`pbmva_exudyn.absorbers.systems`; the active variant ``pbmva_active`` is
defined there (module docstring, quoted by :func:`~pbmva_exudyn.absorbers.systems.active_definition`).

Example
-------
>>> from pbmva_exudyn.drivetrain.files.model_file import load_model
>>> from pbmva_exudyn.drivetrain.description.settings import RPM
>>> m = load_model("wind_turbine")
>>> list(runup_systems(m, {"original": m.drivetrain}, RunupSettings(600 * RPM, 0.6), workers=1, progress=False))
['original']
"""

from __future__ import annotations

from dataclasses import dataclass

from ..parallel import make_executor, map_tasks
from .runup import runup_analysis
from ..drivetrain.description.settings import RunupSettings, SolverSettings
from .sweeps import SWEEP_SPEED_FRACTIONS, SWEEP_TORQUE_FRACTIONS, Sweep, check_workers, sweep_systems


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
        Name -> plant, e.g. :func:`~pbmva_exudyn.absorbers.systems.named_systems`.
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
    >>> from pbmva_exudyn.drivetrain.files.model_file import load_model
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

"""The virtual experiments: a run-up (paper Figs. 4, 5, 9) and the nominal point (Fig. 7).

Both take the plant (gears, inertias, absorbers) and add their drive and load, start from
static equilibrium, choose the step from the highest frequency of interest, solve, and
return a :class:`~pbmva_exudyn.drivetrain.results.Result`.

Example
-------
>>> from pbmva_exudyn.drivetrain.model_file import load_model
>>> m = load_model("models/wind_turbine.toml")
>>> r = nominal(m.drivetrain, m.operating_point, m.controller)
>>> round(r.metrics()["contact_force_mean_N"] / 33255.6, 3)
1.0
"""

from __future__ import annotations

import math

import numpy as np

from . import components as c
from .builder import build
from .gear_pair import resolve_meshes
from .modal import linear_modes
from .results import Result
from .settings import RPM, ControllerSettings, OperatingPoint, RunupSettings, SolverSettings
from .statics import static_state

SETTLING_DECAY = math.log(1e3)
"""Transients are taken as decayed after they fell by 1e3 (ln 1000 time constants)."""


class ScenarioError(ValueError):
    """Scenario options that cannot give a meaningful result."""


def _check_operating_point(plant: c.Drivetrain, op: OperatingPoint):
    for key, shaft in (("drive_shaft", op.drive_shaft), ("load_shaft", op.load_shaft)):
        if shaft not in plant.shafts:
            raise ScenarioError(f"{key} {shaft!r} is not a shaft of {plant.name!r} (shafts: {plant.shafts})")
    if not op.speed > 0:
        raise ScenarioError(f"speed must be > 0 rpm, got {op.speed_rpm:g} rpm")
    if op.load_torque < 0:
        raise ScenarioError(f"load torque must be >= 0 Nm, got {op.load_torque:g} Nm")


def nominal_drivetrain(plant: c.Drivetrain, op: OperatingPoint, controller: ControllerSettings = ControllerSettings()):
    """Plant + PI speed-controlled motor on the drive shaft + load torque (paper Fig. 7).

    Returns
    -------
    (Drivetrain, dict)
        The drivetrain and the controller gains used (``kp_Nms_per_rad``, ``ki_Nm_per_rad``,
        ``bandwidth_Hz``).
    """
    _check_operating_point(plant, op)
    motor = c.SpeedController("motor", op.drive_shaft, c.SpeedProfile.constant(op.speed), controller.bandwidth,
                              controller.damping_ratio, controller.kp, controller.ki)
    dt = plant.replace(add=(motor, c.LoadTorque("load", op.load_shaft, op.load_torque)))
    kp, ki = motor.gains(dt.reflected_inertia(op.drive_shaft))
    return dt, {"kp_Nms_per_rad": kp, "ki_Nm_per_rad": ki, "bandwidth_Hz": controller.bandwidth,
                "damping_ratio": controller.damping_ratio}


def runup_drivetrain(plant: c.Drivetrain, op: OperatingPoint, runup: RunupSettings = RunupSettings(),
                     controller: ControllerSettings | None = None):
    """Plant + speed ramp on the drive shaft + constant load (paper Fig. 4).

    With ``controller`` the ramp is the reference of a PI-controlled motor (as the
    validation run-ups of Fig. 9), otherwise an ideal speed source (Fig. 5).
    """
    _check_operating_point(plant, op)
    if not runup.end_speed > 0 or not runup.ramp_time > 0 or not 0 <= runup.start_speed < runup.end_speed:
        raise ScenarioError(f"run-up needs 0 <= start speed < end speed and ramp time > 0, got {runup}")
    profile = c.SpeedProfile.ramp(runup.end_speed, runup.ramp_time, runup.start_speed)
    load = c.LoadTorque("load", op.load_shaft, op.load_torque)
    if controller is None:
        return plant.replace(add=(c.SpeedSource("source", op.drive_shaft, profile), load)), {}
    motor = c.SpeedController("motor", op.drive_shaft, profile, controller.bandwidth, controller.damping_ratio,
                              controller.kp, controller.ki)
    dt = plant.replace(add=(motor, load))
    kp, ki = motor.gains(dt.reflected_inertia(op.drive_shaft))
    return dt, {"kp_Nms_per_rad": kp, "ki_Nm_per_rad": ki, "bandwidth_Hz": controller.bandwidth,
                "damping_ratio": controller.damping_ratio}


def mesh_frequencies(drivetrain: c.Drivetrain, drive_shaft: str, speed: float) -> dict:
    """Mesh name -> its mesh frequency at a drive shaft ``speed`` [rad/s] [Hz]."""
    ratios = drivetrain.speed_ratios(drive_shaft)
    return {p.name: p.driver_teeth * ratios[p.driver_shaft] * speed / (2 * math.pi)
            for p in resolve_meshes(drivetrain)}


def frequencies_of_interest(drivetrain: c.Drivetrain, drive_shaft: str, max_speed: float, mesh_harmonics: int):
    """``(highest natural frequency, highest mesh harmonic)`` at ``max_speed`` [Hz]."""
    modes = linear_modes(drivetrain)
    mesh = max(mesh_frequencies(drivetrain, drive_shaft, max_speed).values(), default=0.0)
    return float(np.max(modes.natural_frequencies, initial=0.0)), mesh_harmonics * mesh


def choose_step(drivetrain: c.Drivetrain, drive_shaft: str, max_speed: float, solver: SolverSettings) -> float:
    """Default step, or check a given one, from the highest frequency of interest [s].

    Raises
    ------
    ScenarioError
        When a given step leaves fewer than ``solver.steps_per_period`` steps per period of
        the highest natural frequency (the mesh mode).
    """
    if solver.steps_per_period < 20 or solver.steps_per_mode_period < 20:
        raise ScenarioError(f"steps per period must be >= 20, got {solver.steps_per_period} "
                            f"and {solver.steps_per_mode_period} per mode period")
    natural, mesh = frequencies_of_interest(drivetrain, drive_shaft, max_speed, solver.mesh_harmonics)
    if solver.step is None:
        return 1.0 / max(solver.steps_per_period * mesh, solver.steps_per_mode_period * natural)
    if not solver.step > 0:
        raise ScenarioError(f"step must be > 0 s, got {solver.step:g}")
    if solver.step * natural * 20 > 1.0:
        raise ScenarioError(f"step {solver.step:g} s is too large for the {natural:.1f} Hz mode: "
                            f"at least 20 steps a period need a step <= {1 / (20 * natural):.3g} s")
    return solver.step


def settling_time(drivetrain: c.Drivetrain, drive_shaft: str) -> float:
    """Time for the vibration modes, with the drive shaft held, to decay by 1e3 [s].

    The drive's own slow mode is not counted: the scenario starts in static equilibrium at
    the operating speed, so it is hardly excited.
    """
    modes = linear_modes(drivetrain, grounded=(drive_shaft,))
    rates = modes.decay_rates[modes.frequencies > 0]
    if rates.size and np.min(rates) <= 0:
        raise ScenarioError(f"drivetrain {drivetrain.name!r} has an undamped mode: it never settles")
    return float(SETTLING_DECAY / np.min(rates)) if rates.size else 0.0


def _solve(dt, drive_shaft, speed, max_speed, end_time, solver, scenario, window, extra, drive_angle=0.0,
           breakpoint=None):
    if solver.formulation == "linear":
        # the linear element has K_ave: statics and results must use the same stiffness
        dt = dt.with_constant_stiffness()
    step = choose_step(dt, drive_shaft, max_speed, solver)
    if breakpoint and solver.step is None:
        # a kink of the speed profile between two steps would leave a velocity transient
        step = breakpoint / math.ceil(breakpoint / step)
    transitions = {name: solver.ramp_steps * step * f
                   for name, f in mesh_frequencies(dt, drive_shaft, max_speed).items()}
    system = build(dt, static_state(dt, drive_shaft, speed, drive_angle=drive_angle), solver.formulation,
                   transitions)
    method = solver.method
    if method != "generalized_alpha" and dt.of_type(c.SpeedSource):
        raise ScenarioError(f"method {method!r} cannot drive a speed source in exudyn (the prescribed angle is "
                            "dropped): use generalized_alpha or a speed-controlled run-up")
    raw = system.solve(end_time, step, solver.spectral_radius, solver.output_every, method)
    return Result.from_raw(raw, system, scenario, drive_shaft, window,
                           dict(extra, step_s=step, formulation=solver.formulation, method=method))


def nominal(plant: c.Drivetrain, op: OperatingPoint, controller: ControllerSettings = ControllerSettings(),
            solver: SolverSettings = SolverSettings(), *, revolutions: int = 2, settle_time: float | None = None,
            end_time: float | None = None) -> Result:
    """Quasi-steady operation at a speed and load (the optimization's virtual experiment).

    Parameters
    ----------
    plant : Drivetrain
        Gears, inertias, absorbers; no drives or loads.
    op : OperatingPoint
    controller : ControllerSettings
    solver : SolverSettings
    revolutions : int
        Whole drive-shaft revolutions in the evaluation window [-].
    settle_time : float, optional
        Time before the window [s]; by default :func:`~pbmva_exudyn.drivetrain.scenarios.settling_time`.
    end_time : float, optional
        Simulated time [s]; by default settle time + window. The window is the last
        ``revolutions`` revolutions before ``end_time``.

    Raises
    ------
    ScenarioError
        For a non-physical operating point, or an end time that leaves no settled window.
    """
    dt, gains = nominal_drivetrain(plant, op, controller)
    if revolutions < 1:
        raise ScenarioError(f"revolutions must be >= 1, got {revolutions}")
    settle = settling_time(dt, op.drive_shaft) if settle_time is None else settle_time
    window = revolutions * 2 * math.pi / op.speed
    needed = settle + window
    if end_time is None:
        end_time = needed
    elif end_time < needed * (1 - 1e-9):
        raise ScenarioError(f"end time {end_time:g} s is shorter than the settling time {settle:.4g} s plus "
                            f"the {revolutions}-revolution window {window:.4g} s (= {needed:.4g} s)")
    extra = dict(gains, speed_rpm=op.speed_rpm, load_torque_Nm=op.load_torque, settle_time_s=settle,
                 revolutions=revolutions)
    return _solve(dt, op.drive_shaft, op.speed, op.speed, end_time, solver, "nominal",
                  (end_time - window, end_time), extra)


def runup(plant: c.Drivetrain, op: OperatingPoint, runup: RunupSettings = RunupSettings(),
          solver: SolverSettings = SolverSettings(), controller: ControllerSettings | None = None) -> Result:
    """Run-up from ``runup.start_speed`` (rest by default) to ``runup.end_speed`` under the load of ``op``.

    Parameters
    ----------
    plant : Drivetrain
    op : OperatingPoint
        Drive and load shafts and the load torque (its speed is not used).
    runup : RunupSettings
    solver : SolverSettings
    controller : ControllerSettings, optional
        Speed-controlled motor following the ramp instead of an ideal speed source.
    """
    dt, gains = runup_drivetrain(plant, op, runup, controller)
    end_time = runup.ramp_time + runup.hold_time
    extra = dict(gains, end_speed_rpm=runup.end_speed / RPM, ramp_time_s=runup.ramp_time,
                 start_speed_rpm=runup.start_speed / RPM, load_torque_Nm=op.load_torque)
    return _solve(dt, op.drive_shaft, runup.start_speed, runup.end_speed, end_time, solver, "runup",
                  (0.0, end_time), extra, drive_angle=_mid_zone_angle(dt, op.drive_shaft), breakpoint=runup.ramp_time)


def _mid_zone_angle(drivetrain: c.Drivetrain, drive_shaft: str) -> float:
    """Drive angle that puts the first mesh on the drive shaft mid-way in its two-pair zone [rad].

    A run-up from rest that starts on a stiffness jump (mesh position 0) sits there while
    the drive torque is small, and the Newton iteration cannot settle between the two
    branches of the jump; half a two-pair zone away the start is smooth.
    """
    for p in resolve_meshes(drivetrain):
        if p.driver_shaft == drive_shaft and not p.constant_stiffness:
            return 0.5 * (p.contact_ratio - 1.0) * 2 * math.pi / p.driver_teeth
    return 0.0

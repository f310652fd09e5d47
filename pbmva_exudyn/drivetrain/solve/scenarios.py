"""The virtual experiments: a run-up (paper Figs. 4, 5, 9) and the nominal point (Fig. 7).

Both take the plant (gears, inertias, absorbers) and add their drive and load, start from
static equilibrium, choose the step from the highest frequency of interest, solve, and
return a :class:`~pbmva_exudyn.drivetrain.results.results.Result`.

Example
-------
>>> from pbmva_exudyn.drivetrain.files.model_file import load_model
>>> m = load_model("models/wind_turbine.toml")
>>> r = nominal(m.drivetrain, m.operating_point, m.controller)
>>> round(r.metrics()["contact_force_mean_N"] / 33255.6, 3)
1.0
"""

from __future__ import annotations

import math
import sys

import numpy as np
from tqdm import tqdm

from ..description import components as c
from ..plant.lateral_model import lateral_model, sixdof_modes
from ..plant.modal import linear_modes
from .order_window import OrderWindowError, nominal_window
from .periodic_start import periodic_start
from .steady_state import SteadyStateError, steady_metrics, torus_steady_state
from ..plant.plant import resolve
from ..results.results import Result
from ..build.rigid_builder import build_level
from ..description.settings import RPM, ControllerSettings, OperatingPoint, RunupSettings, SolverSettings
from ..plant.statics import static_state

SETTLING_DECAY = math.log(30.0)
"""Transients are taken as decayed after they fell by 30 (ln 30 time constants), from the
periodic start. Measured (contact-force p2p against 0.3 s of settling): the wind-turbine pair
and two Table 3 designs within 0.02 % after 13 ms (a fall by 30 of its 348 Hz mesh mode; from
static equilibrium +0.15 % after 27 ms), the two-stage example within 0.0 % after 0.5 s (a
fall by 22 of its 140 Hz mode at zeta 0.007; from static equilibrium +1.5 %)."""

PROGRESS_STEPS = 500_000
"""Runs of more steps show progress (when asked to) in pieces of a tenth each [-]: about a
second of solving on the wind-turbine pair."""

_BYTES_PER_VALUE = 8 * 3
"""A stored value lives in exudyn's sensor buffer, its numpy copy and the result's arrays [B]."""

ORDER_MARGIN = 0.02
"""The order analysis of a nominal run starts this many revolutions before its window [-]: the
drive shaft's angle swings about its mean rotation, so a window of exactly N mean revolutions can
hold a little less than N of the shaft's own, which the analysis needs."""

MODE_CUTOFF = 2.0
"""Modes up to this many times the highest mesh harmonic of interest set the step [-]."""


class ScenarioError(ValueError):
    """Scenario options that cannot give a meaningful result."""


def _check_operating_point(plant: c.Drivetrain, op: OperatingPoint):
    # a script that hands over its pv.Model whole would otherwise fail deep inside with an AttributeError
    hint = " (of a pv.Model m: m.drivetrain, m.operating_point, m.controller)" if hasattr(plant, "drivetrain") else ""
    if not isinstance(plant, c.Drivetrain):
        raise TypeError(f"a scenario runs a pv.Drivetrain at a pv.OperatingPoint, got a {type(plant).__name__}{hint}")
    if not isinstance(op, OperatingPoint):
        raise TypeError(f"a scenario runs at a pv.OperatingPoint, got a {type(op).__name__}")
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
    kp, ki = motor.gains(resolve(dt).reflected_inertia(op.drive_shaft))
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
    kp, ki = motor.gains(resolve(dt).reflected_inertia(op.drive_shaft))
    return dt, {"kp_Nms_per_rad": kp, "ki_Nm_per_rad": ki, "bandwidth_Hz": controller.bandwidth,
                "damping_ratio": controller.damping_ratio}


def mesh_frequencies(drivetrain: c.Drivetrain, drive_shaft: str, speed: float) -> dict:
    """Mesh name -> its mesh frequency at a drive shaft ``speed`` [rad/s] [Hz]."""
    plant = resolve(drivetrain)
    ratios = plant.speed_ratios(drive_shaft)
    return {p.name: p.cycles_per_revolution(ratios) * speed / (2 * math.pi) for p in plant.meshes}


def _modes(drivetrain: c.Drivetrain, dofs: int, all_modes: bool = False):
    """The linear modes of the kinematic level ``dofs`` (at 6 DOF those that ring unless ``all_modes``,
    :func:`~pbmva_exudyn.drivetrain.plant.lateral_model.sixdof_modes`)."""
    return sixdof_modes(drivetrain, all_modes) if dofs == 6 else linear_modes(drivetrain)


def frequencies_of_interest(drivetrain: c.Drivetrain, drive_shaft: str, max_speed: float, mesh_harmonics: int,
                            all_modes: bool = False, dofs: int = 1):
    """``(highest natural frequency of interest, highest mesh harmonic)`` at ``max_speed`` [Hz].

    The modes of interest are those the mesh harmonics can excite: natural frequencies up to
    :data:`MODE_CUTOFF` times the highest harmonic. Generalized-alpha damps the modes far
    above them numerically (spectral radius below 1), so they need not set the step;
    ``all_modes`` counts every mode (an explicit integrator is unstable above its limit); ``dofs``
    is the kinematic level whose modes count.
    """
    natural = _modes(drivetrain, dofs, all_modes).natural_frequencies
    mesh = mesh_harmonics * max(mesh_frequencies(drivetrain, drive_shaft, max_speed).values(), default=0.0)
    if not all_modes:
        natural = natural[natural <= MODE_CUTOFF * mesh]
    return float(np.max(natural, initial=0.0)), mesh


def choose_step(drivetrain: c.Drivetrain, drive_shaft: str, max_speed: float, solver: SolverSettings) -> float:
    """Default step, or check a given one, from the highest frequency of interest [s].

    Raises
    ------
    ScenarioError
        When a given step leaves fewer than 20 steps per period of the highest natural
        frequency of interest.
    """
    if solver.steps_per_period < 20 or solver.steps_per_mode_period < 20:
        raise ScenarioError(f"steps per period must be >= 20, got {solver.steps_per_period} "
                            f"and {solver.steps_per_mode_period} per mode period")
    natural, mesh = frequencies_of_interest(drivetrain, drive_shaft, max_speed, solver.mesh_harmonics,
                                            all_modes=solver.method != "generalized_alpha", dofs=solver.dofs)
    if solver.step is None:
        return 1.0 / max(solver.steps_per_period * mesh, solver.steps_per_mode_period * natural)
    if not solver.step > 0:
        raise ScenarioError(f"step must be > 0 s, got {solver.step:g}")
    if solver.step * natural * 20 > 1.0:
        raise ScenarioError(f"step {solver.step:g} s is too large for the {natural:.1f} Hz mode: "
                            f"at least 20 steps a period need a step <= {1 / (20 * natural):.3g} s")
    return solver.step


def settling_time(drivetrain: c.Drivetrain, drive_shaft: str, dofs: int = 1) -> float:
    """Time for the free drivetrain's vibration modes to decay by :data:`SETTLING_DECAY` [s].

    The nominal scenario starts close to its periodic steady state
    (:func:`~pbmva_exudyn.drivetrain.solve.periodic_start.periodic_start`), so only a second-order
    transient is left to settle, and the drive's controller mode is hardly excited. The modes
    are those of the free drivetrain: holding the drive shaft, as a stiff drive would, adds
    a mode that the 5 Hz controller does not have (on the wind-turbine pair a 153 Hz slow-
    shaft mode decaying at 50 /s, 5x slower than the real mesh mode). ``dofs``: the kinematic level.
    """
    modes = _modes(drivetrain, dofs)
    rates = modes.decay_rates[modes.frequencies > 0]
    if rates.size and np.min(rates) <= 0:
        raise ScenarioError(f"drivetrain {drivetrain.name!r} has an undamped mode: it never settles")
    return float(SETTLING_DECAY / np.min(rates)) if rates.size else 0.0


def check_size(dt: c.Drivetrain, end_time: float, step: float, store_from: float, solver: SolverSettings) -> int:
    """Steps of a run, after checking them and the memory of its stored results against the caps.

    Raises
    ------
    ScenarioError
        Above ``solver.max_steps`` or ``solver.max_memory``, with the numbers and how to
        raise the cap, before anything is built or solved.
    """
    steps = end_time / step
    if not math.isfinite(steps) or steps > solver.max_steps:
        raise ScenarioError(f"{end_time:.4g} s at a step of {step:.3g} s would take {steps:.3g} steps, above the "
                            f"cap of {solver.max_steps:.3g} (SolverSettings.max_steps, --max-steps)")
    values = 1 + 2 * (len(dt.shafts) + len(dt.of_type(c.TunedMassDamper))) + 3 * len(dt.of_type(c.GearMesh)) + 4
    if solver.dofs == 6:
        # the lateral coordinates and their rates
        values += 2 * len(lateral_model(dt).names)
    stored = (end_time - min(store_from, end_time)) / (step * solver.output_every)
    memory = stored * values * _BYTES_PER_VALUE
    if memory > solver.max_memory:
        raise ScenarioError(f"storing {stored:.3g} samples of {values} values would take {memory / 1e9:.3g} GB, above "
                            f"the cap of {solver.max_memory / 1e9:.3g} GB (SolverSettings.max_memory, --max-memory); "
                            "a shorter run, a larger output_every or a coarser step need less")
    return int(round(steps))


def _solve(dt, drive_shaft, speed, max_speed, end_time, solver, scenario, window, extra, initial,
           breakpoint=None, store_from=0.0):
    if solver.formulation == "linear":
        # the linear element has K_ave: statics and results must use the same stiffness
        dt = dt.with_constant_stiffness()
    step = choose_step(dt, drive_shaft, max_speed, solver)
    if breakpoint and solver.step is None:
        # a kink of the speed profile between two steps would leave a velocity transient
        step = breakpoint / math.ceil(breakpoint / step)
    method = solver.method
    if method != "generalized_alpha" and dt.of_type(c.SpeedSource):
        raise ScenarioError(f"method {method!r} cannot drive a speed source in exudyn (the prescribed angle is "
                            "dropped): use generalized_alpha or a speed-controlled run-up")
    steps = check_size(dt, end_time, step, store_from, solver)
    transitions = {name: solver.ramp_steps * step * f
                   for name, f in mesh_frequencies(dt, drive_shaft, max_speed).items()}
    system = build_level(dt, initial(dt), solver.formulation, transitions, solver.dofs, solver.bodies)
    options = dict(store_from=store_from, newton_tolerance=solver.newton_tolerance)
    if solver.progress and steps > PROGRESS_STEPS:
        bar = tqdm(total=steps, unit="step", unit_scale=True, desc=f"{scenario} {dt.name}", file=sys.stderr,
                   disable=not sys.stderr.isatty(), leave=False)
        options.update(chunk_steps=math.ceil(steps / 10), progress=lambda done: bar.update(done - bar.n))
    else:
        bar = None
    try:
        raw = system.solve(end_time, step, solver.spectral_radius, solver.output_every, method, **options)
    finally:
        if bar is not None:
            bar.close()
    return Result.from_raw(raw, system, scenario, drive_shaft, window,
                           dict(extra, step_s=step, formulation=solver.formulation, method=method,
                                **({"dofs": 6} if solver.dofs == 6 else {}),
                                **({"bodies": "rigid"} if solver.dofs == 6 and solver.bodies == "rigid" else {})))


def nominal(plant: c.Drivetrain, op: OperatingPoint, controller: ControllerSettings = ControllerSettings(),
            solver: SolverSettings = SolverSettings(), *, revolutions: int | None = None,
            order_shaft: str | None = None, whole_shafts=(), settle_time: float | None = None,
            end_time: float | None = None, start: str | None = None) -> Result:
    """Quasi-steady operation at a speed and load (the optimization's virtual experiment).

    Parameters
    ----------
    plant : Drivetrain
        Gears, inertias, absorbers; no drives or loads.
    op : OperatingPoint
    controller : ControllerSettings
    solver : SolverSettings
    revolutions : int, optional
        Whole revolutions of ``order_shaft`` in the evaluation window [-]. By default the fewest that hold
        whole cycles of every mesh order and whole revolutions of ``whole_shafts``
        (:func:`~pbmva_exudyn.drivetrain.solve.order_window.nominal_window`: one for a single stage; orders that
        would need more than :data:`~pbmva_exudyn.drivetrain.solve.order_window.MAX_WINDOW_REVOLUTIONS` are left
        unresolved, and their metrics say so). The order analysis starts :data:`ORDER_MARGIN` of a
        revolution earlier. When the default leaves orders unresolved (a quasi-periodic response: stages
        meshing at incommensurate frequencies) the run starts on the torus of
        :mod:`~pbmva_exudyn.drivetrain.solve.steady_state` with no settling, and its metrics give the long-time
        extremes with an error estimate; a given number of revolutions or end time is plain time-marching.
    order_shaft : str, optional
        Shaft whose revolutions count the window and the orders (default the drive shaft).
    whole_shafts : sequence of str
        Shafts that must turn whole revolutions in the window too (an absorber's shaft).
    settle_time : float, optional
        Time before the window [s]; by default :func:`~pbmva_exudyn.drivetrain.solve.scenarios.settling_time`
        (none from the torus start).
    start : str, optional
        ``"torus"`` (:func:`~pbmva_exudyn.drivetrain.solve.steady_state.torus_steady_state`, the default of a
        quasi-periodic run) or ``"linear"`` (:func:`~pbmva_exudyn.drivetrain.solve.periodic_start.periodic_start`,
        the default of a periodic one).
    end_time : float, optional
        Simulated time [s]; by default settle time + window. The window is the last
        ``revolutions`` revolutions before ``end_time``.

    Raises
    ------
    ScenarioError
        For a non-physical operating point, an unknown order shaft, or an end time that leaves no
        settled window.
    """
    dt, gains = nominal_drivetrain(plant, op, controller)
    order_shaft = order_shaft or op.drive_shaft
    for shaft in (order_shaft, *whole_shafts):
        if shaft not in dt.shafts:
            raise ScenarioError(f"order shaft {shaft!r} is not a shaft of {plant.name!r} (shafts: {dt.shafts})")
    unresolved = {}
    if revolutions is None:
        try:
            revolutions, unresolved = nominal_window(resolve(dt), order_shaft, whole_shafts)
        except OrderWindowError as err:
            raise ScenarioError(str(err)) from None
    elif revolutions < 1:
        raise ScenarioError(f"revolutions must be >= 1, got {revolutions}")
    speed = op.speed * abs(resolve(dt).speed_ratios(op.drive_shaft)[order_shaft])
    pi_gains = (gains["kp_Nms_per_rad"], gains["ki_Nm_per_rad"])
    # a quasi-periodic run starts on its torus, in steady state at once, and reports the long-time extremes;
    # a periodic run keeps its start and settling and reads a whole period (the torus start moves the Table 3
    # optimiser's path: its golden amplitude by 4.9 %)
    if start not in (None, "torus", "linear"):
        raise ScenarioError(f"start must be 'torus' or 'linear', got {start!r}")
    # a given end time is plain time-marching too, so that a user can always make a long reference run
    default = unresolved and start is None and end_time is None
    steady = _torus(dt, op, pi_gains, solver) if start == "torus" or default else None
    quasi_periodic = bool(unresolved) and steady is not None
    if settle_time is not None:
        settle = settle_time
    else:
        settle = 0.0 if quasi_periodic else settling_time(dt, op.drive_shaft, solver.dofs)
    window = revolutions * 2 * math.pi / speed
    needed = settle + window
    if end_time is None:
        end_time = needed
    elif end_time < needed * (1 - 1e-9):
        raise ScenarioError(f"end time {end_time:g} s is shorter than the settling time {settle:.4g} s plus "
                            f"the {revolutions}-revolution window {window:.4g} s (= {needed:.4g} s)")
    analysis_start = max(0.0, end_time - window - ORDER_MARGIN * 2 * math.pi / speed)
    extra = dict(gains, speed_rpm=op.speed_rpm, load_torque_Nm=op.load_torque, settle_time_s=settle,
                 revolutions=revolutions, order_shaft=order_shaft, analysis_start_s=analysis_start)
    if unresolved:
        extra["unresolved_orders"] = unresolved

    def start(drivetrain):
        if steady is not None:
            return steady.state()
        return periodic_start(drivetrain, op.drive_shaft, op.speed, pi_gains)
    result = _solve(dt, op.drive_shaft, op.speed, op.speed, end_time, solver, "nominal",
                    (end_time - window, end_time), extra, start, store_from=analysis_start)
    if quasi_periodic:
        result.settings["steady_state"] = steady_metrics(steady, result, _torus(dt, op, pi_gains, solver, 0.5))
        result.settings["torus_frequencies_Hz"] = list(steady.frequencies)
    return result


def _torus(dt: c.Drivetrain, op: OperatingPoint, gains: tuple, solver: SolverSettings, scale: float = 1.0):
    """The nominal run's steady state on its torus (:mod:`~pbmva_exudyn.drivetrain.solve.steady_state`), or
    None where it does not apply: the linear formulation, the 6-DOF level (its start is the torsional
    one of :func:`~pbmva_exudyn.drivetrain.solve.periodic_start.periodic_start`), or no convergence."""
    if solver.formulation == "linear" or solver.dofs != 1:
        return None
    try:
        return torus_steady_state(dt, op.drive_shaft, op.speed, gains, scale=scale)
    except SteadyStateError:
        return None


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
    def start(drivetrain):
        return static_state(drivetrain, op.drive_shaft, runup.start_speed,
                            drive_angle=_mid_zone_angle(drivetrain, op.drive_shaft))
    return _solve(dt, op.drive_shaft, runup.start_speed, runup.end_speed, end_time, solver, "runup",
                  (0.0, end_time), extra, start, breakpoint=runup.ramp_time)


def _mid_zone_angle(drivetrain: c.Drivetrain, drive_shaft: str) -> float:
    """Drive angle that puts the first mesh on the drive shaft mid-way in its two-pair zone [rad].

    A run-up from rest that starts on a stiffness jump (mesh position 0) sits there while
    the drive torque is small, and the Newton iteration cannot settle between the two
    branches of the jump; half a two-pair zone away the start is smooth.
    """
    for p in resolve(drivetrain).meshes:
        if p.driver_shaft == drive_shaft and not p.constant_stiffness:
            return 0.5 * (p.contact_ratio - 1.0) * 2 * math.pi / p.driver_teeth
    return 0.0

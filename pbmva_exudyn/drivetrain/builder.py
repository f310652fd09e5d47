"""Turn a :class:`~pbmva_exudyn.drivetrain.components.Drivetrain` into an exudyn system and solve it.

One ``Node1D`` + ``ObjectRotationalMass1D`` per shaft. The nonlinear parts (gear mesh force,
magnetic spring torques, speed profiles, load tables) are exudyn symbolic user functions:
expression trees evaluated in C++, so no Python runs per time step. The same function
bodies run as plain Python user functions with ``formulation="python"`` (a cross-check),
because they are written against a small operations kit (:class:`_Kit`) that is either
numpy or exudyn symbolic.

Example
-------
>>> from pbmva_exudyn.drivetrain.model_file import load_model
>>> from pbmva_exudyn.drivetrain.scenarios import nominal_drivetrain
>>> from pbmva_exudyn.drivetrain.statics import static_state
>>> model = load_model("models/wind_turbine.toml")
>>> dt, gains = nominal_drivetrain(model.drivetrain, model.operating_point, model.controller)
>>> system = build(dt, static_state(dt, "fast", model.operating_point.speed))
>>> raw = system.solve(end_time=0.01, step=1e-5)
>>> raw.time.shape
(1001,)
"""

from __future__ import annotations

import dataclasses
import math
import time as _time
from dataclasses import dataclass, field

import numpy as np

from . import components as c
from .gear_pair import MeshParameters, resolve_meshes
from ..gears.mesh_stiffness import Ops, symbolic_ops

FORMULATIONS = ("symbolic", "python", "linear")
METHODS = ("generalized_alpha", "explicit_midpoint", "rk4")
"""Time integrators of :meth:`BuiltSystem.solve` and ``SolverSettings.method``."""


class SolverError(RuntimeError):
    """The time integration failed; ``time`` is where it stopped [s]."""

    def __init__(self, time, cause):
        self.time, self.cause = time, cause
        super().__init__(f"solver failed at t = {time:.6g} s: {cause}")


@dataclass
class InitialState:
    """Angles [rad], speeds [rad/s] of every shaft and the static torque of each drive [Nm]."""

    angles: dict
    speeds: dict
    drive_torques: dict = field(default_factory=dict)


@dataclass
class RawSolution:
    """Time histories straight from the solver (numpy arrays, SI units).

    ``angles``/``speeds`` map shaft names, TMD names and ``"<controller>.reference"`` to
    arrays; ``source_torques`` maps speed-source names to the torque they apply [Nm].
    """

    time: np.ndarray
    angles: dict
    speeds: dict
    source_torques: dict
    steps: int
    solve_time: float


class _Kit:
    """Operations the user functions need, as numpy (Python path) or exudyn symbolic."""

    def __init__(self, symbolic: bool):
        if symbolic:
            import exudyn

            esym = exudyn.symbolic
            self.mesh_ops = symbolic_ops()
            self.sin, self.max = esym.sin, esym.max
            self.where = self.mesh_ops.where
            self.real = lambda v: v if isinstance(v, esym.Real) else esym.Real(float(v))
            # one vector node: the expression tree evaluates the scalar once, not per component
            self.scaled = lambda value, factors: value * esym.Vector([float(f) for f in factors])
        else:
            self.mesh_ops = Ops(mod=lambda x, y: x % y, where=lambda cond, a, b: a if cond else b,
                                clip01=lambda x: min(1.0, max(0.0, x)))
            self.sin, self.max, self.where = math.sin, max, self.mesh_ops.where
            self.real = float
            self.scaled = lambda value, factors: [value * f for f in factors]


def _piecewise(kit, t, times, values, integral=False):
    """Piecewise-linear ``values(times)`` held after the end, or its integral from 0.

    Built from clamped segments so that the same code gives a float or an expression.
    """
    total = kit.real(0.0) if integral else kit.real(values[0])
    for (t0, t1), (v0, v1) in zip(zip(times[:-1], times[1:]), zip(values[:-1], values[1:])):
        slope = (v1 - v0) / (t1 - t0)
        tau = kit.where(t < t0, kit.real(0.0), kit.where(t > t1, kit.real(t1 - t0), t - t0))
        total = total + (v0 * tau + 0.5 * slope * tau * tau if integral else slope * tau)
    if integral:
        # after the last point the last value holds
        total = total + values[-1] * kit.max(kit.real(0.0), t - times[-1])
    return total


def _mesh_force(kit, p: MeshParameters):
    """Mesh user function ``(mbs, t, itemNumber, q, q_t) -> [torque_a, torque_b]``."""
    def mesh_force(mbs, t, itemNumber, q, q_t):
        force = p.contact_force(q[0], q[1], q_t[0], q_t[1], kit)
        return kit.scaled(force, (-p.driver_radius, p.driven_radius))
    return mesh_force


def _spring_torque(kit, spring: c.MagneticSpring):
    """Coordinate spring user function; the connector applies minus its force to the shaft."""
    def spring_torque(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
        return -spring.amplitude * kit.sin(spring.pole_pairs * displacement + spring.phase)
    return spring_torque


def _active_torque(kit, active: c.ActiveRippleCancellation):
    """Coordinate spring user function of the drive's cancelling torque (angle and speed)."""
    def active_torque(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
        return -active.torque(displacement, velocity, kit.sin, kit.mesh_ops.clip01)
    return active_torque


def _symbolic(mbs, function, name, item_type, vector_size=None):
    """Record ``function`` as an exudyn symbolic user function.

    exudyn's ``CreateSymbolicUserFunction`` cannot size vector arguments (it makes them
    empty), so the recording dictionary is built here for both cases.
    """
    import exudyn

    esym = exudyn.symbolic
    from exudyn.itemInterface import userFunctionArgsDict

    types, names, (return_type, *_) = userFunctionArgsDict[f"{item_type},{name}"][:3]
    args = []
    for arg_type, arg_name in zip(types, names):
        if arg_type == "MainSystem":
            args.append(mbs)
        elif arg_type == "StdVector":
            args.append(esym.Vector(arg_name, [0.0] * vector_size))
        else:
            args.append(esym.Real(arg_name, 0.0))
    recording = esym.GetRecording()
    esym.SetRecording(True)
    try:
        value = function(*args)
    finally:
        esym.SetRecording(recording)
    value = esym.Vector(value) if isinstance(value, list) else value
    recorded = {"functionName": function.__name__, "argList": args, "argTypeList": list(types),
                "returnValue": value, "returnType": return_type}
    user_function = esym.UserFunction()
    user_function.SetUserFunctionFromDict(mbs, recorded, name, None, item_type)
    # the expression tree must outlive the system: keep its pieces with the function
    return user_function, args, value


class BuiltSystem:
    """An exudyn system made from a drivetrain, ready to :meth:`solve`.

    Parameters
    ----------
    drivetrain : Drivetrain
        Must carry its drives (speed sources/controllers) and loads.
    initial : InitialState
    formulation : {"symbolic", "python", "linear"}
    transitions : dict, optional
        Mesh name -> width of its stiffness ramps [mesh cycles] (default: the resolved mesh's).
    """

    def __init__(self, drivetrain: c.Drivetrain, initial: InitialState, formulation: str = "symbolic",
                 transitions=None):
        import exudyn
        from exudyn import itemInterface as ei

        if formulation not in FORMULATIONS:
            raise ValueError(f"formulation must be one of {FORMULATIONS}, got {formulation!r}")
        self.exu, self.ei = exudyn, ei
        self.drivetrain, self.initial, self.formulation = drivetrain, initial, formulation
        transitions = transitions or {}
        self.meshes = [dataclasses.replace(p, transition=transitions.get(p.name, p.transition))
                       for p in resolve_meshes(drivetrain)]
        self.container = exudyn.SystemContainer()
        self.mbs = self.container.AddSystem()
        self._keep = []
        self._kit = _Kit(formulation != "python")
        self._sensors = {}
        self._source_sensors = {}
        mbs = self.mbs
        self.ground = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=mbs.AddNode(ei.NodePointGround()), coordinate=0))
        self.nodes, self.markers = {}, {}
        for shaft in drivetrain.shafts:
            self._add_rotor(shaft, drivetrain.shaft_inertia(shaft), initial.angles[shaft], initial.speeds[shaft])
        for p in self.meshes:
            self._add_mesh(p)
        for element in drivetrain.elements:
            adder = getattr(self, f"_add_{type(element).__name__}", None)
            if adder:
                adder(element)
        mbs.Assemble()

    def _user_function(self, function, name, item_type, vector_size=None):
        if self.formulation == "python":
            return function
        user_function, *keep = _symbolic(self.mbs, function, name, item_type, vector_size)
        self._keep.append((user_function, keep))
        return user_function

    def _add_rotor(self, name, inertia, angle, speed):
        ei, mbs = self.ei, self.mbs
        node = mbs.AddNode(ei.Node1D(referenceCoordinates=[0.0], initialCoordinates=[angle], initialVelocities=[speed]))
        mbs.AddObject(ei.ObjectRotationalMass1D(nodeNumber=node, inertia=inertia))
        self.nodes[name] = node
        self.markers[name] = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=node, coordinate=0))
        output = self.exu.OutputVariableType
        self._sensors[name] = tuple(
            mbs.AddSensor(ei.SensorNode(nodeNumber=node, outputVariableType=kind, storeInternal=True))
            for kind in (output.Coordinates, output.Coordinates_t))

    def _add_mesh(self, p: MeshParameters):
        ei = self.ei
        nodes = [self.nodes[p.driver_shaft], self.nodes[p.driven_shaft]]
        zeros = np.zeros((2, 2))
        if self.formulation == "linear":
            if p.backlash:
                raise ValueError(f"mesh {p.name!r}: the linear formulation has no backlash")
            v = np.array([p.driver_radius, -p.driven_radius])
            self.mbs.AddObject(ei.ObjectGenericODE2(nodeNumbers=nodes, massMatrix=zeros,
                                                    stiffnessMatrix=p.k_ave * np.outer(v, v),
                                                    dampingMatrix=p.damping * np.outer(v, v)))
            return
        force = self._user_function(_mesh_force(self._kit, p), "forceUserFunction", "ObjectGenericODE2", 2)
        self.mbs.AddObject(ei.ObjectGenericODE2(nodeNumbers=nodes, massMatrix=zeros, stiffnessMatrix=zeros,
                                                forceUserFunction=force))

    def _add_ShaftSpring(self, s: c.ShaftSpring):
        self.mbs.AddObject(self.ei.CoordinateSpringDamper(
            markerNumbers=[self.markers[s.shaft_a], self.markers[s.shaft_b]], stiffness=s.stiffness, damping=s.damping))

    def _add_SpeedSource(self, s: c.SpeedSource):
        kit, angle0 = self._kit, self.initial.angles[s.shaft]
        times, speeds = s.profile.times, s.profile.speeds

        def source_angle(mbs, t, itemNumber, lOffset):
            return angle0 + _piecewise(kit, t, times, speeds, integral=True)

        offset = self._user_function(source_angle, "offsetUserFunction", "ObjectConnectorCoordinate")
        constraint = self.mbs.AddObject(self.ei.CoordinateConstraint(
            markerNumbers=[self.ground, self.markers[s.shaft]], offset=angle0, offsetUserFunction=offset))
        self._source_sensors[s.name] = self.mbs.AddSensor(self.ei.SensorObject(
            objectNumber=constraint, outputVariableType=self.exu.OutputVariableType.Force, storeInternal=True))

    def _add_SpeedController(self, s: c.SpeedController):
        # a spring-damper to ground whose force is the PI law: no reference node, no constraint
        kit, times, speeds = self._kit, s.profile.times, s.profile.speeds
        gains = s.gains(self.drivetrain.reflected_inertia(s.shaft))
        preload, angle0 = self.initial.drive_torques.get(s.name, 0.0), self.initial.angles[s.shaft]
        reference = (lambda t: _piecewise(kit, t, times, speeds, integral=True),
                     lambda t: _piecewise(kit, t, times, speeds))

        def motor_torque(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
            return -s.torque(t, displacement, velocity, gains, preload, angle0, reference)

        torque = self._user_function(motor_torque, "springForceUserFunction", "ObjectConnectorCoordinateSpringDamper")
        self.mbs.AddObject(self.ei.CoordinateSpringDamper(
            markerNumbers=[self.ground, self.markers[s.shaft]], stiffness=0.0, damping=0.0,
            springForceUserFunction=torque))

    def _add_LoadTorque(self, load: c.LoadTorque):
        options = {"load": -load.torque}
        if load.times:
            kit, times, torques = self._kit, load.times, load.torques

            def load_torque(mbs, t, load_value):
                return -_piecewise(kit, t, times, torques)
            options["loadUserFunction"] = self._user_function(load_torque, "loadUserFunction", "LoadCoordinate")
        self.mbs.AddLoad(self.ei.LoadCoordinate(markerNumber=self.markers[load.shaft], **options))

    def _add_MagneticSpring(self, spring: c.MagneticSpring):
        torque = self._user_function(_spring_torque(self._kit, spring), "springForceUserFunction",
                                     "ObjectConnectorCoordinateSpringDamper")
        self.mbs.AddObject(self.ei.CoordinateSpringDamper(
            markerNumbers=[self.ground, self.markers[spring.shaft]], stiffness=0.0, damping=0.0,
            springForceUserFunction=torque))

    def _add_ActiveRippleCancellation(self, active: c.ActiveRippleCancellation):
        torque = self._user_function(_active_torque(self._kit, active), "springForceUserFunction",
                                     "ObjectConnectorCoordinateSpringDamper")
        self.mbs.AddObject(self.ei.CoordinateSpringDamper(
            markerNumbers=[self.ground, self.markers[active.shaft]], stiffness=0.0, damping=0.0,
            springForceUserFunction=torque))

    def _add_TunedMassDamper(self, tmd: c.TunedMassDamper):
        self._add_rotor(tmd.name, tmd.inertia, self.initial.angles[tmd.shaft], self.initial.speeds[tmd.shaft])
        self.mbs.AddObject(self.ei.CoordinateSpringDamper(
            markerNumbers=[self.markers[tmd.shaft], self.markers[tmd.name]], stiffness=tmd.stiffness,
            damping=tmd.damping))

    def solve(self, end_time: float, step: float, spectral_radius: float = 0.9, output_every: int = 1,
              method: str = "generalized_alpha") -> RawSolution:
        """Integrate at a fixed step with generalized-alpha or an explicit Runge-Kutta method.

        Raises
        ------
        SolverError
            With the time reached and the cause (Newton failure, NaN).
        """
        exu = self.exu
        if method not in METHODS:
            raise ValueError(f"method must be one of {METHODS}, got {method!r}")
        steps = int(round(end_time / step))
        settings = exu.SimulationSettings()
        ti = settings.timeIntegration
        ti.numberOfSteps = steps
        ti.endTime = steps * step
        ti.verboseMode = 0
        ti.generalizedAlpha.spectralRadius = spectral_radius
        ti.newton.useModifiedNewton = True
        # a shrinking step would hide a step that is too large for the model
        ti.adaptiveStep = False
        ti.automaticStepSize = False
        ti.explicit.computeEndOfStepAccelerations = False
        settings.solution.file.write = False
        settings.solution.sensors.writePeriod = step * output_every * (1 - 1e-9)
        printing = exu.config.printToConsole
        exu.config.printToConsole = False
        if method == "generalized_alpha":
            solver = exu.MainSolverImplicitSecondOrder()
        else:
            ti.solverType = {"explicit_midpoint": exu.DynamicSolverType.ExplicitMidpoint,
                             "rk4": exu.DynamicSolverType.RK44}[method]
            solver = exu.MainSolverExplicit()
        started = _time.perf_counter()
        try:
            ok = solver.SolveSystem(self.mbs, settings)
            cause = _failure_cause(solver)
        except Exception as err:  # exudyn raises plain RuntimeErrors from C++
            ok, cause = False, " ".join(str(err).split()) or type(err).__name__
        finally:
            exu.config.printToConsole = printing
        elapsed = _time.perf_counter() - started
        reached = self.mbs.systemData.GetTime()
        if not ok:
            raise SolverError(reached, cause)
        data = {name: tuple(self.mbs.GetSensorStoredData(s) for s in pair) for name, pair in self._sensors.items()}
        t = next(iter(data.values()))[0][:, 0]
        angles = {name: pos[:, 1] for name, (pos, _) in data.items()}
        speeds = {name: vel[:, 1] for name, (_, vel) in data.items()}
        for name, values in angles.items():
            bad = ~np.isfinite(values)
            if bad.any():
                raise SolverError(float(t[np.argmax(bad)]), f"the angle of {name!r} became NaN or infinite")
        sources = {name: -self.mbs.GetSensorStoredData(s)[:, 1] for name, s in self._source_sensors.items()}
        return RawSolution(t, angles, speeds, sources, steps, elapsed)


def _failure_cause(solver) -> str:
    """Why the integration stopped, from generalized-alpha's convergence flags."""
    if not hasattr(solver, "conv"):
        return solver.GetErrorString().strip() or "the explicit integration stopped"
    conv = solver.conv
    if conv.massMatrixNotInvertible:
        return "the mass matrix is not invertible (a shaft without inertia?)"
    if conv.linearSolverFailed:
        return "the Jacobian is singular"
    if conv.newtonSolutionDiverged:
        return f"the Newton iteration diverged (residual {conv.lastResidual:.3g}): the motion grows without bound"
    if not conv.newtonConverged:
        return f"the Newton iteration did not converge (residual {conv.lastResidual:.3g})"
    return solver.GetErrorString().strip() or "unknown"


def build(drivetrain: c.Drivetrain, initial: InitialState, formulation: str = "symbolic",
          transitions=None) -> BuiltSystem:
    """Make the exudyn system of a drivetrain; see :class:`BuiltSystem`."""
    return BuiltSystem(drivetrain, initial, formulation, transitions)

"""Turn a :class:`~pbmva_exudyn.drivetrain.description.components.Drivetrain` into an exudyn system and solve it.

One ``Node1D`` + ``ObjectRotationalMass1D`` per shaft. The nonlinear parts (gear mesh force,
magnetic spring torques, speed profiles, load tables) are exudyn symbolic user functions:
expression trees evaluated in C++, so no Python runs per time step. Every item comes from the
plugin :mod:`pbmva_exudyn.exudyn_items`, the same functions an exudyn user adds to their own system. The same function
bodies run as plain Python user functions with ``formulation="python"`` (a cross-check),
because they are written against a small operations kit (:class:`Kit`) that is either
numpy or exudyn symbolic.

Example
-------
>>> from pbmva_exudyn.drivetrain.files.model_file import load_model
>>> from pbmva_exudyn.drivetrain.solve.scenarios import nominal_drivetrain
>>> from pbmva_exudyn.drivetrain.plant.statics import static_state
>>> model = load_model("models/wind_turbine.toml")
>>> dt, gains = nominal_drivetrain(model.drivetrain, model.operating_point, model.controller)
>>> system = build(dt, static_state(dt, "fast", model.operating_point.speed))
>>> raw = system.solve(end_time=0.01, step=1e-5)
>>> raw.time.shape
(1001,)
"""

from __future__ import annotations

import dataclasses
import time as _time
from dataclasses import dataclass

import numpy as np

from ..description import components as c
from ..plant.gear_pair import MeshParameters
from ..plant.plant import resolve
from ..plant.statics import InitialState
from ...exudyn_items import checks, drives
from ...exudyn_items.magnetic_spring import add_magnetic_spring
from ...exudyn_items.mesh import add_gear_mesh
from ...exudyn_items.tmd import add_torsional_tmd
from ...exudyn_items.user_functions import Kit, active_torque

FORMULATIONS = ("symbolic", "python", "linear")
METHODS = ("generalized_alpha", "explicit_midpoint", "rk4")
"""Time integrators of :meth:`BuiltSystem.solve` and ``SolverSettings.method``."""


class SolverError(RuntimeError):
    """The time integration failed; ``time`` is where it stopped [s]."""

    def __init__(self, time, cause):
        self.time, self.cause = time, cause
        super().__init__(f"solver failed at t = {time:.6g} s: {cause}")

    def __reduce__(self):
        # a worker's failure crosses the process pool: Exception's pickling would pass the message alone
        return type(self), (self.time, self.cause)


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
        self.plant = resolve(drivetrain)
        self.meshes = [dataclasses.replace(p, transition=transitions.get(p.name, p.transition))
                       for p in self.plant.meshes]
        self.container = exudyn.SystemContainer()
        self.mbs = self.container.AddSystem()
        self._symbolic = formulation != "python"
        self._kit = Kit(self._symbolic)
        self._sensors = {}
        self._source_sensors = {}
        mbs = self.mbs
        self.ground = checks.ground_coordinate_marker(mbs)
        self.nodes, self.markers = {}, {}
        for shaft in drivetrain.shafts:
            self._add_rotor(shaft, self.plant.inertias[shaft], initial.angles[shaft], initial.speeds[shaft])
        self._add_structure()
        for p in self.meshes:
            self._add_mesh(p)
        for element in drivetrain.elements:
            adder = getattr(self, f"_add_{type(element).__name__}", None)
            if adder:
                adder(element)
        mbs.Assemble()

    def _add_structure(self):
        """Coordinates beyond the spins, before the meshes that span them (none at the torsional level)."""

    def bearing_forces(self, raw) -> dict:
        """Bearing name -> its force histories (none at the torsional level; see the 6-DOF level)."""
        return {}

    def _user_function(self, function, name, item_type, vector_size=None):
        return checks.user_function(self.mbs, function, name, item_type, self._symbolic, vector_size)

    def _add_rotor(self, name, inertia, angle, speed):
        """A coordinate with its sensors, and its inertia unless None (a coordinate of a larger element)."""
        ei, mbs = self.ei, self.mbs
        node = mbs.AddNode(ei.Node1D(referenceCoordinates=[0.0], initialCoordinates=[angle], initialVelocities=[speed]))
        if inertia is not None:
            mbs.AddObject(ei.ObjectRotationalMass1D(nodeNumber=node, inertia=inertia))
        self._register(name, node, mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=node, coordinate=0)))

    def _register(self, name, node, marker):
        """A coordinate's node, marker and its angle and speed sensors under ``name``."""
        ei, mbs = self.ei, self.mbs
        self.nodes[name], self.markers[name] = node, marker
        output = self.exu.OutputVariableType
        self._sensors[name] = tuple(
            mbs.AddSensor(ei.SensorNode(nodeNumber=node, outputVariableType=kind, storeInternal=True))
            for kind in (output.Coordinates, output.Coordinates_t))

    def _add_mesh(self, p: MeshParameters):
        # one item over the 2 or 3 coordinates of the mesh (the plugin's mesh on 1-DOF spins)
        if self.formulation == "linear" and p.backlash:
            raise ValueError(f"mesh {p.name!r}: the linear formulation has no backlash")
        add_gear_mesh(self.mbs, [self.nodes[s] for s in p.shafts], p, symbolic=self._symbolic,
                      linear=self.formulation == "linear")

    def _add_ShaftSpring(self, s: c.ShaftSpring):
        self.mbs.AddObject(self.ei.CoordinateSpringDamper(
            markerNumbers=[self.markers[s.shaft_a], self.markers[s.shaft_b]], stiffness=s.stiffness, damping=s.damping))

    def _add_SpeedSource(self, s: c.SpeedSource):
        items = drives.add_speed_source(self.mbs, self.markers[s.shaft], s.profile.times, s.profile.speeds,
                                        self.initial.angles[s.shaft], self._symbolic)
        self._source_sensors[s.name] = items.sensor

    def _add_SpeedController(self, s: c.SpeedController):
        # a spring-damper to ground whose force is the PI law: no reference node, no constraint
        kp, ki = s.gains(self.plant.reflected_inertia(s.shaft))
        drives.add_pi_speed_motor(self.mbs, self.markers[s.shaft], kp, ki, s.profile.times, s.profile.speeds,
                                  self.initial.drive_torques.get(s.name, 0.0), self.initial.angles[s.shaft],
                                  self._symbolic)

    def _add_LoadTorque(self, load: c.LoadTorque):
        drives.add_load_torque(self.mbs, self.markers[load.shaft], load.torque, load.times, load.torques,
                               self._symbolic)

    def _add_MagneticSpring(self, spring: c.MagneticSpring):
        add_magnetic_spring(self.mbs, self.markers[spring.shaft], spring.amplitude, spring.pole_pairs, spring.phase,
                            symbolic=self._symbolic)

    def _add_ActiveRippleCancellation(self, active: c.ActiveRippleCancellation):
        torque = self._user_function(active_torque(self._kit, active), "springForceUserFunction",
                                     "ObjectConnectorCoordinateSpringDamper")
        self.mbs.AddObject(self.ei.CoordinateSpringDamper(
            markerNumbers=[self.ground, self.markers[active.shaft]], stiffness=0.0, damping=0.0,
            springForceUserFunction=torque))

    def _add_TunedMassDamper(self, tmd: c.TunedMassDamper):
        items = add_torsional_tmd(self.mbs, self.markers[tmd.shaft], tmd.inertia, tmd.stiffness, tmd.damping,
                                  self.initial.angles[tmd.shaft], self.initial.speeds[tmd.shaft])
        self._register(tmd.name, items.node, items.marker)

    def solve(self, end_time: float, step: float, spectral_radius: float = 0.9, output_every: int = 1,
              method: str = "generalized_alpha", *, store_from: float = 0.0, newton_tolerance: float = 1e-4,
              chunk_steps: int | None = None, progress=None) -> RawSolution:
        """Integrate at a fixed step with generalized-alpha or an explicit Runge-Kutta method.

        Parameters
        ----------
        end_time, step : float
            [s]
        spectral_radius : float
            Generalized-alpha's numerical damping at infinite frequency [-].
        output_every : int
            Store every n-th step [-].
        method : str
            One of :data:`METHODS`.
        store_from : float
            Nothing before this time is stored [s] (a nominal run keeps its window only).
        newton_tolerance : float
            Relative tolerance of generalized-alpha's Newton iteration [-].
        chunk_steps : int, optional
            Solve in pieces of this many steps, each continuing from the state the last one
            ended in (for progress); by default one piece before ``store_from`` and one after.
        progress : callable, optional
            ``progress(steps_done)`` after each piece.

        Raises
        ------
        SolverError
            With the time reached and the cause (Newton failure, NaN).
        """
        if method not in METHODS:
            raise ValueError(f"method must be one of {METHODS}, got {method!r}")
        steps = int(round(end_time / step))
        skipped = min(max(int(store_from / step) - 1, 0), steps)
        pieces = _pieces(0, skipped, chunk_steps) + _pieces(skipped, steps, chunk_steps)
        stored, started = [], _time.perf_counter()
        for first, last in pieces:
            keep = first >= skipped
            settings = self._settings(first, last, step, spectral_radius, output_every if keep else None,
                                      newton_tolerance, method)
            if first > 0:
                # continue from where the last piece ended
                data = self.mbs.systemData
                data.SetSystemState(data.GetSystemState(), configuration=self.exu.ConfigurationType.Initial)
            self._run(settings, method)
            if keep:
                stored.append(self._read_sensors(skip_first=bool(stored)))
            if progress is not None:
                progress(last)
        elapsed = _time.perf_counter() - started
        t = np.concatenate([piece[0] for piece in stored])
        angles, speeds, sources = ({name: np.concatenate([piece[k][name] for piece in stored]) for name in stored[0][k]}
                                   for k in (1, 2, 3))
        for name, values in angles.items():
            bad = ~np.isfinite(values)
            if bad.any():
                raise SolverError(float(t[np.argmax(bad)]), f"the angle of {name!r} became NaN or infinite")
        return RawSolution(t, angles, speeds, sources, steps, elapsed)

    def _settings(self, first, last, step, spectral_radius, output_every, newton_tolerance, method):
        exu = self.exu
        settings = exu.SimulationSettings()
        ti = settings.timeIntegration
        ti.startTime = first * step
        ti.numberOfSteps = last - first
        ti.endTime = last * step
        ti.verboseMode = 0
        ti.generalizedAlpha.spectralRadius = spectral_radius
        ti.newton.useModifiedNewton = True
        # measured: one Newton iteration a step instead of two, the p2p unchanged to 1e-4
        ti.newton.relativeTolerance = newton_tolerance
        # a shrinking step would hide a step that is too large for the model
        ti.adaptiveStep = False
        ti.automaticStepSize = False
        ti.explicit.computeEndOfStepAccelerations = False
        if method != "generalized_alpha":
            ti.solverType = {"explicit_midpoint": exu.DynamicSolverType.ExplicitMidpoint,
                             "rk4": exu.DynamicSolverType.RK44}[method]
        settings.solution.file.write = False
        # a piece that is not kept stores its first sample only
        period = (last - first + 1) * step if output_every is None else step * output_every
        settings.solution.sensors.writePeriod = period * (1 - 1e-9)
        return settings

    def _run(self, settings, method):
        exu = self.exu
        solver = exu.MainSolverImplicitSecondOrder() if method == "generalized_alpha" else exu.MainSolverExplicit()
        printing = exu.config.printToConsole
        exu.config.printToConsole = False
        try:
            ok = solver.SolveSystem(self.mbs, settings)
            cause = _failure_cause(solver)
        except Exception as err:  # exudyn raises plain RuntimeErrors from C++
            ok, cause = False, " ".join(str(err).split()) or type(err).__name__
        finally:
            exu.config.printToConsole = printing
        if not ok:
            raise SolverError(self.mbs.systemData.GetTime(), cause)

    def _read_sensors(self, skip_first: bool):
        """``(time, angles, speeds, source torques)`` stored by the last piece; a continuing piece
        repeats the sample the last one ended with."""
        k = slice(1 if skip_first else 0, None)
        data = {name: tuple(self.mbs.GetSensorStoredData(s)[k] for s in pair) for name, pair in self._sensors.items()}
        t = next(iter(data.values()))[0][:, 0]
        # a coordinate's column; a rigid body's sensors keep all its coordinates
        columns = getattr(self, "_columns", {})
        angles = {name: pos[:, columns.get(name, 1)] for name, (pos, _) in data.items()}
        speeds = {name: vel[:, columns.get(name, 1)] for name, (_, vel) in data.items()}
        sources = {name: -self.mbs.GetSensorStoredData(s)[k, 1] for name, s in self._source_sensors.items()}
        return t, angles, speeds, sources


def _pieces(first: int, last: int, size: int | None) -> list:
    """``[(first, last), ...]`` step ranges of at most ``size`` steps covering ``first..last``."""
    if last <= first:
        return []
    size = size or last - first
    return [(a, min(a + size, last)) for a in range(first, last, size)]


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

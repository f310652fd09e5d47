"""The 6-DOF exudyn system: every meshing shaft a rigid body on bearings, the mesh a 3D force.

:class:`SixDofSystem` is the torsional :class:`~pbmva_exudyn.drivetrain.build.builder.BuiltSystem` (a
``Node1D`` spin per shaft, drives, loads, magnetic-spring torques and TMDs unchanged) plus the
lateral coordinates of :mod:`~pbmva_exudyn.drivetrain.plant.lateral_model`: one ``Node1D`` per
coordinate ``eta`` and one linear ``ObjectGenericODE2`` with the shafts' mass, bearing and
magnetic-coupling matrices over all of them (no user function). Each mesh is the torsional
level's symbolic ``ObjectGenericODE2`` over three coordinates, its two spins and its lateral
approach, so its contact force is the same expression with the lateral motion in the
deflection: no Python per step, and no symbolic vector beyond 3 components. Gyroscopic terms are
left out (see :mod:`~pbmva_exudyn.drivetrain.plant.lateral_model` for the model and its sources).

A TMD at 6 DOF is a ring on its shaft's spin as at the torsional level; its mass and the
magnetic-spring rotors' masses are not in the shaft bodies (their elements carry inertias only).

Example
-------
>>> from pbmva_exudyn.drivetrain.files.model_file import load_model
>>> from pbmva_exudyn.drivetrain.solve.scenarios import nominal_drivetrain
>>> from pbmva_exudyn.drivetrain.plant.statics import static_state
>>> model = load_model("models/wind_turbine_bearings.toml")
>>> dt, _ = nominal_drivetrain(model.drivetrain, model.operating_point, model.controller)
>>> system = SixDofSystem(dt, static_state(dt, "fast", model.operating_point.speed))
>>> raw = system.solve(end_time=0.002, step=1e-5)
>>> sorted(system.bearing_forces(raw))
['HS-A', 'HS-B', 'IMS-A', 'IMS-B']
"""

from __future__ import annotations

import numpy as np

from ..description import components as c
from .builder import BuiltSystem, build
from ..plant.lateral_model import lateral_mesh, lateral_model
from ..plant.plant import resolve
from ..plant.statics import InitialState

DOFS = (1, 6)
"""Kinematic levels: 1, a spin per shaft (:class:`~pbmva_exudyn.drivetrain.build.builder.BuiltSystem`); 6,
shafts as rigid bodies on bearings (:class:`SixDofSystem`)."""

FORCE_PARTS = ("radial_x", "radial_y", "axial", "moment_x", "moment_y")
"""The histories of :meth:`SixDofSystem.bearing_forces` per bearing, in the housing frame [N, Nm]."""


def lateral_start(drivetrain: c.Drivetrain, initial: InitialState) -> InitialState:
    """A torsional start with the lateral coordinates at rest in equilibrium under its static mesh forces.

    The lateral approach ``eta_m`` of each mesh under the force ``K_m delta_m`` of the torsional
    start would unload it, so the spins away from the drive shaft turn on by what keeps every
    mesh's deflection, and with it every torque: the torsional start's balance holds unchanged.
    """
    lateral = lateral_model(drivetrain)
    plant = resolve(drivetrain)
    force = np.zeros(len(lateral.names))
    for i, p in enumerate(plant.meshes):
        stiffness = float(p.stiffness_at(p.mesh_position(initial.angles)))
        force[i] = -stiffness * max(float(p.deflection(initial.angles)), 0.0)
    eta = np.linalg.solve(lateral.in_eta(lateral.stiffness), force)
    approach = {p.name: eta[i] for i, p in enumerate(plant.meshes)}
    drives = drivetrain.of_type(c.SpeedController, c.SpeedSource)
    turn = {(drives[0].shaft if drives else drivetrain.shafts[0]): 0.0}
    links = [(p.shafts[0], p.shafts[1], p.levers[0], -p.levers[1], approach[p.name]) for p in plant.meshes]
    links += [(s.shaft_a, s.shaft_b, 1.0, 1.0, 0.0) for s in drivetrain.of_type(c.ShaftSpring)]
    while len(turn) < len(drivetrain.shafts):
        grown = len(turn)
        for a, b, rb_a, rb_b, eta_m in links:
            # rb_a turn_a - rb_b turn_b + eta_m = 0 keeps the deflection
            if a in turn and b not in turn:
                turn[b] = (rb_a * turn[a] + eta_m) / rb_b
            elif b in turn and a not in turn:
                turn[a] = (rb_b * turn[b] - eta_m) / rb_a
        if len(turn) == grown:
            break
    angles = {name: value + turn.get(name, 0.0) for name, value in initial.angles.items()}
    for tmd in drivetrain.of_type(c.TunedMassDamper):
        angles[tmd.name] += turn.get(tmd.shaft, 0.0)
    angles.update(zip(lateral.names, eta))
    speeds = dict(initial.speeds, **{name: 0.0 for name in lateral.names})
    return InitialState(angles, speeds, dict(initial.drive_torques))


class SixDofSystem(BuiltSystem):
    """A drivetrain's exudyn system at 6 DOF, ready to :meth:`solve`.

    Parameters as :class:`~pbmva_exudyn.drivetrain.build.builder.BuiltSystem`; ``initial`` is a torsional
    start (its lateral coordinates are set by :func:`lateral_start`).

    Raises
    ------
    DrivetrainError
        For a drivetrain the 6-DOF level cannot build
        (:func:`~pbmva_exudyn.drivetrain.plant.lateral_model.check_sixdof`).
    """

    def __init__(self, drivetrain: c.Drivetrain, initial: InitialState, formulation: str = "symbolic",
                 transitions=None):
        self.lateral = lateral_model(drivetrain)
        super().__init__(drivetrain, lateral_start(drivetrain, initial), formulation, transitions)

    def _add_structure(self):
        lateral, ei = self.lateral, self.ei
        for name in lateral.names:
            self._add_rotor(name, None, self.initial.angles[name], self.initial.speeds[name])
        self.mbs.AddObject(ei.ObjectGenericODE2(
            nodeNumbers=[self.nodes[name] for name in lateral.names], massMatrix=lateral.in_eta(lateral.mass),
            stiffnessMatrix=lateral.in_eta(lateral.stiffness), dampingMatrix=lateral.in_eta(lateral.damping)))
        self.meshes = [lateral_mesh(p) for p in self.meshes]

    def physical(self, raw) -> tuple:
        """``(Q, Q_t)``: the physical lateral coordinates and their rates, arrays ``(5 N, samples)``."""
        inverse = self.lateral.inverse
        eta = np.array([raw.angles[name] for name in self.lateral.names])
        eta_t = np.array([raw.speeds[name] for name in self.lateral.names])
        return inverse @ eta, inverse @ eta_t

    def bearing_forces(self, raw) -> dict:
        """Bearing or magnetic spring name -> :data:`FORCE_PARTS` -> what the shaft puts on the housing there [N, Nm].

        A magnetic spring's entry is its coupling's force on the stator (the absorber's own transfer
        path); its torque reaction is not among them.
        """
        q, q_t = self.physical(raw)
        out = {}
        for b in self.drivetrain.of_type(c.Bearing):
            part = self.lateral.shaft_slice(b.shaft)
            out[b.name] = dict(zip(FORCE_PARTS, b.forces(q[part], q_t[part], self.lateral.origins[b.shaft])))
        for s in self.drivetrain.of_type(c.MagneticSpring):
            if s.shaft in self.lateral.shafts:
                radial, axial = s.coupling_stiffness()
                coupling = c.Bearing(s.name, s.shaft, radial, position=s.position, axial_stiffness=axial)
                part = self.lateral.shaft_slice(s.shaft)
                out[s.name] = dict(zip(FORCE_PARTS, coupling.forces(q[part], np.zeros_like(q[part]),
                                                                    self.lateral.origins[s.shaft])))
        return out

    def energy(self, raw) -> np.ndarray:
        """Kinetic plus elastic energy of the shafts, TMDs, meshes (at ``K_ave``), shaft springs and
        lateral bodies at each sample [J] (the conserved quantity without damping, drives or ripple)."""
        q, w = raw.angles, raw.speeds
        plant = self.plant
        total = sum(0.5 * plant.inertias[s] * w[s] ** 2 for s in self.drivetrain.shafts)
        for t in self.drivetrain.of_type(c.TunedMassDamper):
            total = total + 0.5 * t.inertia * w[t.name] ** 2 + 0.5 * t.stiffness * (q[t.name] - q[t.shaft]) ** 2
        for s in self.drivetrain.of_type(c.ShaftSpring):
            total = total + 0.5 * s.stiffness * (q[s.shaft_a] - q[s.shaft_b]) ** 2
        for p in self.meshes:
            total = total + 0.5 * p.k_ave * p.deflection(q) ** 2
        lateral, (x, x_t) = self.lateral, self.physical(raw)
        total = total + 0.5 * np.einsum("is,ij,js->s", x_t, lateral.mass, x_t)
        return total + 0.5 * np.einsum("is,ij,js->s", x, lateral.stiffness, x)


def build_level(drivetrain: c.Drivetrain, initial: InitialState, formulation: str = "symbolic", transitions=None,
                dofs: int = 1) -> BuiltSystem:
    """The exudyn system of a drivetrain at the kinematic level ``dofs`` (:data:`DOFS`).

    Raises
    ------
    ValueError
        For a level not in :data:`DOFS`.
    """
    if dofs not in DOFS:
        raise ValueError(f"dofs must be one of {DOFS}, got {dofs!r}")
    if dofs == 6:
        return SixDofSystem(drivetrain, initial, formulation, transitions)
    return build(drivetrain, initial, formulation, transitions)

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

import dataclasses

import numpy as np

from ..description import components as c
from ...exudyn_items.bearings import add_shaft_bearings
from ...exudyn_items.magnetic_spring import add_magnetic_spring
from ...exudyn_items.mesh import add_rigid_body_gear_mesh
from ...gears import geometry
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

    def _torsional_elements_energy(self, raw) -> np.ndarray:
        """Energy of the TMDs (their ring's motion and spring), shaft springs and meshes (at ``K_ave``) at
        each sample [J]: the part both levels' :meth:`energy` share."""
        q, w = raw.angles, raw.speeds
        total = 0.0
        for t in self.drivetrain.of_type(c.TunedMassDamper):
            total = total + 0.5 * t.inertia * w[t.name] ** 2 + 0.5 * t.stiffness * (q[t.name] - q[t.shaft]) ** 2
        for s in self.drivetrain.of_type(c.ShaftSpring):
            total = total + 0.5 * s.stiffness * (q[s.shaft_a] - q[s.shaft_b]) ** 2
        for p in self.meshes:
            total = total + 0.5 * p.k_ave * p.deflection(q) ** 2
        return total

    def energy(self, raw) -> np.ndarray:
        """Kinetic plus elastic energy of the shafts, TMDs, meshes (at ``K_ave``), shaft springs and
        lateral bodies at each sample [J] (the conserved quantity without damping, drives or ripple)."""
        w = raw.speeds
        total = sum(0.5 * self.plant.inertias[s] * w[s] ** 2 for s in self.drivetrain.shafts)
        total = total + self._torsional_elements_energy(raw)
        lateral, (x, x_t) = self.lateral, self.physical(raw)
        total = total + 0.5 * np.einsum("is,ij,js->s", x_t, lateral.mass, x_t)
        return total + 0.5 * np.einsum("is,ij,js->s", x, lateral.stiffness, x)


BODIES = ("linear", "rigid")
"""How the 6-DOF level moves its shafts: ``"linear"``, the lateral model's coordinates in one linear element
(:class:`SixDofSystem`, the faster equivalent: no gyroscopic terms, shafts about fixed axes); ``"rigid"``,
exudyn rigid bodies (:class:`RigidBodySystem`: gyroscopic effects and large rotations)."""


def _axes(drivetrain: c.Drivetrain, lateral) -> dict:
    """Shaft -> ``(x, axial offset)``: where its axis lies in the housing and the global z of its axial 0,
    so that meshing gears meet at one pitch point (each driven gear on the +x side of its driver)."""
    axes = {lateral.shafts[0]: (0.0, 0.0)}
    meshes = [(drivetrain[m.driver], drivetrain[m.driven]) for m in drivetrain.of_type(c.GearMesh)]
    while len(axes) < len(lateral.shafts):
        grown = len(axes)
        for a, b in meshes:
            alpha = geometry.working_pressure_angle(a.geometry, b.geometry)
            r_a, r_b = a.geometry.base_radius / np.cos(alpha), b.geometry.base_radius / np.cos(alpha)
            if a.shaft in axes and b.shaft not in axes:
                x, z = axes[a.shaft]
                axes[b.shaft] = (x + r_a + r_b, z + a.position - b.position)
            elif b.shaft in axes and a.shaft not in axes:
                x, z = axes[b.shaft]
                axes[a.shaft] = (x - r_a - r_b, z + b.position - a.position)
        if len(axes) == grown:
            axes.update({s: (0.0, 0.0) for s in lateral.shafts if s not in axes})
    return axes


class RigidBodySystem(SixDofSystem):
    """A drivetrain's exudyn system at 6 DOF with every gear-carrying shaft an exudyn rigid body.

    Each shaft of :attr:`lateral` is an ``ObjectRigidBody`` on a ``NodeRigidBodyRxyz`` at the centre of mass
    of its gear blanks (their mass, diametral and polar inertia), its body z axis the shaft axis turned
    to the shaft's direction of rotation (a shaft turning about -z is the body turned half a turn about
    x), so the node's third angle is the torsional spin; the rest of the shaft's inertia (generator,
    rotor, magnet rotors) is an axisymmetric spin inertia on that angle (no gyroscopic share). Its
    ``[[bearing]]``s are :func:`~pbmva_exudyn.exudyn_items.bearings.add_bearing` connectors, its magnetic
    springs' couplings point springs at their rotors, and each mesh is the plugin's
    :func:`~pbmva_exudyn.exudyn_items.mesh.add_rigid_body_gear_mesh` between the two bodies, with the
    same line of action, pitch point and helical axial part as the linear lateral model
    (:mod:`~pbmva_exudyn.drivetrain.plant.lateral_model`). Gyroscopic effects and large rotations come
    from the bodies. Drives, loads, magnetic-spring torques and TMDs act on the spins as at the
    torsional level; shafts without a gear keep a ``Node1D`` spin.

    :meth:`solve` returns the lateral coordinates ``eta`` of :class:`SixDofSystem` as well, computed from
    the bodies' translations and tilts, so :meth:`bearing_forces`, the results and the files are the same.

    Parameters as :class:`SixDofSystem`, and ``gyroscopic``: False puts all spin inertia on the spin alone
    (bodies without polar inertia, no gyroscopic terms: the linear lateral model's physics, a cross-check).
    """

    def __init__(self, drivetrain: c.Drivetrain, initial: InitialState, formulation: str = "symbolic",
                 transitions=None, gyroscopic: bool = True):
        self.gyroscopic = gyroscopic
        self.lateral = lateral_model(drivetrain)
        self._axes = _axes(drivetrain, self.lateral)
        self._columns, self.bodies, self.body_markers = {}, {}, {}
        start = lateral_start(drivetrain, initial)
        self._q0 = self.lateral.inverse @ np.array([start.angles[name] for name in self.lateral.names])
        BuiltSystem.__init__(self, drivetrain, start, formulation, transitions)

    def _frame(self, shaft: str) -> tuple:
        """``(reference coordinates, G)`` of a shaft body's node."""
        from exudyn.rigidBodyUtilities import RotXYZ2G

        x, offset = self._axes[shaft]
        sign = self.lateral.spin_signs[shaft]
        reference = np.array([x, 0.0, offset + self.lateral.origins[shaft], 0.0 if sign > 0 else np.pi, 0.0, 0.0])
        return reference, np.asarray(RotXYZ2G(reference[3:]))

    def _add_rotor(self, name, inertia, angle, speed):
        if name not in self.lateral.shafts or inertia is None:
            return super()._add_rotor(name, inertia, angle, speed)
        ei, mbs = self.ei, self.mbs
        reference, g = self._frame(name)
        q = self._q0[self.lateral.shaft_slice(name)]
        # the tilts (global rotation vector) in the node's first two angles
        tilts = np.linalg.solve(g[:2, :2], q[3:5])
        mass_matrix = self._shaft_mass(name)
        mass, transverse = mass_matrix[0, 0], mass_matrix[3, 3]
        polar = self._polar(name)
        node = mbs.AddNode(ei.NodeRigidBodyRxyz(referenceCoordinates=list(reference),
                                                initialCoordinates=[*q[:3], *tilts, angle],
                                                initialVelocities=[0.0] * 5 + [speed]))
        body = mbs.AddObject(ei.ObjectRigidBody(nodeNumber=node, mass=mass,
                                                inertia=[transverse, transverse, polar, 0.0, 0.0, 0.0],
                                                visualization=ei.VObjectRigidBody(show=False)))
        if inertia > polar:
            # the rest of the shaft's spin inertia, on the spin alone
            extra = np.zeros((6, 6))
            extra[5, 5] = inertia - polar
            mbs.AddObject(ei.ObjectGenericODE2(nodeNumbers=[node], massMatrix=extra, stiffnessMatrix=np.zeros((6, 6))))
        self.bodies[name] = body
        self.body_markers[name] = mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=body))
        self._register(name, node, mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=node, coordinate=5)))
        self._columns[name] = slice(1, 7)

    def _polar(self, shaft: str) -> float:
        """The body's polar inertia, its gear blanks' (0 without ``gyroscopic``: all spin inertia on the spin alone)."""
        blanks = sum(g.geometry.blank_inertia() for g in self.drivetrain.of_type(c.Gear) if g.shaft == shaft)
        return min(blanks, self.plant.inertias[shaft]) if self.gyroscopic else 0.0

    def _shaft_mass(self, shaft: str) -> np.ndarray:
        part = self.lateral.shaft_slice(shaft)
        return self.lateral.mass[part, part]

    def _add_structure(self):
        # all bearings of a shaft as the fewest point spring-dampers with their summed stiffness and damping
        # (two on the wind-turbine shafts instead of four a bearing: each costs about 1.3 us a step)
        for shaft, body in self.body_markers.items():
            sign = self.lateral.spin_signs[shaft]
            bearings = [(sign * (b.position - self.lateral.origins[shaft]), b.radial_stiffness, b.axial_stiffness,
                         b.tilting_stiffness, b.radial_damping, b.axial_damping, b.tilting_damping)
                        for b in self.drivetrain.of_type(c.Bearing) if b.shaft == shaft]
            if bearings:
                add_shaft_bearings(self.mbs, body, bearings)
        self.meshes = [lateral_mesh(p) for p in self.meshes]

    def _add_mesh(self, p):
        dt = self.drivetrain
        mesh = dt[p.name]
        a, b = dt[mesh.driver], dt[mesh.driven]
        if a.shaft not in self.bodies or b.shaft not in self.bodies:
            return super()._add_mesh(p)
        if self.formulation == "linear" and p.backlash:
            raise ValueError(f"mesh {p.name!r}: the linear formulation has no backlash")
        alpha = geometry.working_pressure_angle(a.geometry, b.geometry)
        sign = self.lateral.spin_signs[a.shaft]
        w = np.array([np.sin(alpha), sign * np.cos(alpha), sign * np.tan(a.geometry.base_helix_angle)])
        x, offset = self._axes[a.shaft]
        point = [x + a.geometry.base_radius / np.cos(alpha), 0.0, offset + a.position]
        torsional = dataclasses.replace(p, shafts=p.shafts[:2], levers=p.levers[:2])
        add_rigid_body_gear_mesh(self.mbs, self.body_markers[a.shaft], self.body_markers[b.shaft], torsional, point, w,
                                 symbolic=self._symbolic, linear=self.formulation == "linear")

    def _add_MagneticSpring(self, spring: c.MagneticSpring):
        if spring.shaft not in self.bodies:
            return super()._add_MagneticSpring(spring)
        sign = self.lateral.spin_signs[spring.shaft]
        rotor = self.mbs.AddMarker(self.ei.MarkerBodyPosition(
            bodyNumber=self.bodies[spring.shaft],
            localPosition=[0.0, 0.0, sign * (spring.position - self.lateral.origins[spring.shaft])]))
        radial, axial = spring.coupling_stiffness()
        add_magnetic_spring(self.mbs, self.markers[spring.shaft], spring.amplitude, spring.pole_pairs, spring.phase,
                            position_marker=rotor, radial_stiffness=radial, axial_stiffness=axial,
                            symbolic=self._symbolic)

    def lateral_of(self, coordinates) -> np.ndarray:
        """The physical lateral coordinates ``Q`` (``(5 N, samples)``) of the bodies' node coordinates
        (shaft -> ``(samples, 6)``) or their rates: translations, and tilts as global small rotations."""
        rows = []
        for shaft in self.lateral.shafts:
            _, g = self._frame(shaft)
            q = np.asarray(coordinates[shaft])
            rows += [q[:, 0], q[:, 1], q[:, 2], *(g[:2, :2] @ q[:, 3:5].T)]
        return np.array(rows)

    def solve(self, *args, **kwargs):
        raw = super().solve(*args, **kwargs)
        raw.bodies = {s: (raw.angles[s], raw.speeds[s]) for s in self.bodies}
        eta = self.lateral.transform @ self.lateral_of({s: q for s, (q, _) in raw.bodies.items()})
        eta_t = self.lateral.transform @ self.lateral_of({s: w for s, (_, w) in raw.bodies.items()})
        for s, (q, w) in raw.bodies.items():
            raw.angles[s], raw.speeds[s] = q[:, 5], w[:, 5]
        for name, values, rates in zip(self.lateral.names, eta, eta_t):
            raw.angles[name], raw.speeds[name] = values, rates
        return raw

    def energy(self, raw) -> np.ndarray:
        """Kinetic energy of the rigid bodies (exact, with their spin-tilt coupling) and their spin inertias,
        plus the elastic energy of the meshes (at ``K_ave``), bearings and couplings, shaft springs and TMDs
        at each sample [J]: conserved without damping, drives or ripple."""
        total = 0.0
        for shaft, (q, w) in raw.bodies.items():
            mass = self._shaft_mass(shaft)
            polar = self._polar(shaft)
            b = q[:, 4]
            da, db, dc = w[:, 3], w[:, 4], w[:, 5]
            total = total + 0.5 * mass[0, 0] * np.sum(w[:, :3] ** 2, axis=1)
            total = total + 0.5 * polar * (dc + da * np.sin(b)) ** 2
            total = total + 0.5 * mass[3, 3] * ((da * np.cos(b)) ** 2 + db**2)
            total = total + 0.5 * (self.plant.inertias[shaft] - polar) * dc**2
        for s in self.drivetrain.shafts:
            if s not in raw.bodies:
                total = total + 0.5 * self.plant.inertias[s] * raw.speeds[s] ** 2
        total = total + self._torsional_elements_energy(raw)
        x, _ = self.physical(raw)
        return total + 0.5 * np.einsum("is,ij,js->s", x, self.lateral.stiffness, x)


def build_level(drivetrain: c.Drivetrain, initial: InitialState, formulation: str = "symbolic", transitions=None,
                dofs: int = 1, bodies: str = "linear") -> BuiltSystem:
    """The exudyn system of a drivetrain at the kinematic level ``dofs`` (:data:`DOFS`).

    At 6 DOF ``bodies`` (:data:`BODIES`) chooses the linear lateral model (:class:`SixDofSystem`, the
    default: the faster equivalent where speeds leave gyroscopic terms small) or exudyn rigid bodies
    (:class:`RigidBodySystem`).

    Raises
    ------
    ValueError
        For a level not in :data:`DOFS`, bodies not in :data:`BODIES`, or rigid bodies at 1 DOF.
    """
    if dofs not in DOFS:
        raise ValueError(f"dofs must be one of {DOFS}, got {dofs!r}")
    if bodies not in BODIES:
        raise ValueError(f"bodies must be one of {BODIES}, got {bodies!r}")
    if bodies == "rigid" and dofs != 6:
        raise ValueError("bodies = 'rigid' is the 6-DOF level's: it needs dofs = 6")
    if dofs == 6:
        return (RigidBodySystem if bodies == "rigid" else SixDofSystem)(drivetrain, initial, formulation, transitions)
    return build(drivetrain, initial, formulation, transitions)

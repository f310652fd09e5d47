"""The 6-DOF level's lateral coordinates: shaft bodies on bearings, the 3D mesh and its linear model.

The lumped-parameter gear model is Kahraman's three-dimensional helical pair (A. Kahraman,
"Effect of axial vibrations on the dynamics of a helical gear pair", J. Vib. Acoust. 115
(1993) 33-39; and "Dynamic analysis of a multi-mesh helical gear train", J. Mech. Des. 116
(1994) 706-712): every gear body moves in three translations and three rotations, the bearings
are linear springs and dampers to the housing, and one mesh spring-damper acts along the normal
of the tooth flank, its deflection the relative displacement of the two gear bodies at the mesh
projected on that normal. Departures:

- a shaft is one rigid body carrying every gear, inertia and rotor on it (Kahraman lumps each gear
  with its own bearings; Lin and Parker's planetary model does the same), its axis point at axial
  position 0 the reference, so a gear at a position on the shaft tilts the shaft;
- the mesh force keeps the torsional level's definition
  (:class:`~pbmva_exudyn.drivetrain.plant.gear_pair.MeshParameters`: the transverse line-of-action force
  F with Cai-Hayashi or sliced helical K_m, the damping c and contact loss), acting at the working
  pitch point; the normal force's axial
  part F tan(beta_b) enters the deflection through the axial displacements and the tilts, and so
  gives the tilting moments F tan(beta_b) r_w;
- the spin is the torsional level's coordinate and the shafts turn about fixed axes: no
  centrifugal terms, no tooth friction, no gravity; the lines of centres all lie along the
  housing's x axis (a straight gearbox), each driven gear on the +x side of its driver; the gear
  bodies' gyroscopic moments are :func:`gyroscopic_matrix` (the Campbell diagram's), the time
  domain here has none;
- a planetary stage is Lin and Parker's planar model (:func:`planar_coordinates`,
  docs/planetary_6dof.md) for the modes and statics; the time domain takes none.

Coordinates. Each shaft carrying a gear has five lateral coordinates
(:data:`~pbmva_exudyn.drivetrain.description.bearings.LATERAL`) at the centre of mass of its gear blanks, so
that its mass matrix is diagonal and each mode's kinetic energy splits into translation and tilt
without cross terms. Their 5 N physical values ``Q`` are the
linear image ``Q = T^-1 eta`` of coordinates ``eta`` whose first ones are the meshes' lateral
approaches (the row ``r_m Q`` of each mesh's deflection): a mesh then spans its two spins and one
coordinate, ``delta = rb_a theta_a - rb_b theta_b + eta_m``, well within the 7 components of an
exudyn 1.13.6 symbolic vector, whatever the number of shafts. The shafts' mass, bearing and
magnetic-coupling matrices are constant, so all lateral coordinates form one linear element.

Example
-------
>>> from pbmva_exudyn.drivetrain.files.model_file import load_model
>>> lateral = lateral_model(load_model("models/wind_turbine_bearings.toml").drivetrain)
>>> lateral.names[:1], lateral.shafts
(('stage.lateral',), ('fast', 'slow'))
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ..description import components as c
from . import mode_table
from ..description.bearings import LATERAL, disc_mass, point_matrix
from ..description.planetary import MEMBERS, PLANAR_BODIES
from .gear_pair import MeshParameters
from .modal import LinearModel, eigen_modes, linear_model, state_eigen
from .plant import resolve
from ...gears import geometry, internal

KINDS = {"x": "lateral", "y": "lateral", "z": "axial", "tilt_x": "tilting", "tilt_y": "tilting", "spin": "torsional"}
"""What motion each lateral coordinate is, for naming modes (spins are ``"torsional"``)."""

PLANAR = ("x", "y")
"""The in-plane coordinates of a planetary stage's body (:func:`planar_coordinates`)."""


@dataclass(frozen=True)
class PlanarSupport:
    """A planetary stage's bearing, or the torsional support of its fixed member, at 6 DOF.

    Attributes
    ----------
    name : str
        ``"<stage>.<member>_bearing"``, ``"<stage>.planet<n>_bearing"`` or ``"<stage>.<member>_support"``.
    rows : ndarray
        Its deflection over ``Q``: ``(2, n)`` in the housing's x and y [m], or ``(1, n)`` [rad].
    stiffness : float
        [N/m] or [Nm/rad].
    """

    name: str
    rows: np.ndarray
    stiffness: float

    def forces(self, q) -> np.ndarray:
        """What the body puts on the housing (a planet on its carrier pin) [N] or [Nm] at ``Q`` (rows first)."""
        return self.stiffness * (self.rows @ q)


@dataclass(frozen=True)
class LateralModel:
    """The lateral coordinates of a drivetrain at 6 DOF.

    Attributes
    ----------
    shafts : tuple of str
        Shafts with lateral coordinates (those carrying a meshing gear), in model order.
    physical : tuple of str
        ``"<shaft>.<coordinate>"`` of ``Q``, five per shaft.
    names : tuple of str
        The simulated coordinates ``eta``: ``"<mesh>.lateral"`` of each mesh, then ``"lateral.<k>"``.
    mass, stiffness, damping : ndarray
        Of the shaft bodies, bearings and magnetic couplings over ``Q`` [kg, N/m, Ns/m and the rotational units].
    rows : dict
        Mesh name -> its deflection's lateral row over ``Q`` [-, m].
    transform : ndarray
        ``T``, ``eta = T Q``.
    meshes : tuple of MeshParameters
        The resolved meshes spanning their spins and their lateral approach (levers ``rb_a, -rb_b, 1``).
    spin_signs : dict
        Shaft -> +1 or -1, its direction of rotation about the housing's z axis.
    origins : dict
        Shaft -> axial position of its coordinates' origin, the centre of mass of its gear blanks [m].
    spin_mass : dict
        Spin coordinate -> its mass coupling to ``Q`` (a carrier's spin moves its planets) [kg m].
    supports : tuple of PlanarSupport
        The planetary stages' bearings and torsional supports.
    """

    shafts: tuple
    physical: tuple
    names: tuple
    mass: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    rows: dict
    transform: np.ndarray
    meshes: tuple
    spin_signs: dict
    origins: dict
    spin_mass: dict = dataclasses.field(default_factory=dict)
    supports: tuple = ()

    @property
    def inverse(self) -> np.ndarray:
        """``T^-1``, ``Q = T^-1 eta``."""
        return np.linalg.inv(self.transform)

    def in_eta(self, matrix: np.ndarray) -> np.ndarray:
        """A matrix over ``Q`` in the coordinates ``eta``: ``T^-T A T^-1``."""
        inverse = self.inverse
        return inverse.T @ matrix @ inverse

    def shaft_slice(self, shaft: str) -> slice:
        """The five rows of ``shaft`` in ``Q``."""
        i = self.shafts.index(shaft)
        return slice(5 * i, 5 * i + 5)


def mesh_rows(drivetrain: c.Drivetrain, mesh: c.GearMesh, sign: float, origins: dict) -> tuple:
    """``(row of the driver's shaft, row of the driven's)`` of a mesh's deflection over their lateral coordinates.

    The deflection is ``w . (d_a - d_b)`` at the working pitch point, ``d`` a body's displacement
    there and ``w = t + tan(beta_b) e_z`` (``t`` the transverse line of action), so that the force
    ``F w`` on the driven gear is the transverse force F with its axial part F tan(beta_b); ``sign``
    is the driver's direction of rotation, ``origins`` each shaft's origin (:class:`LateralModel`).
    """
    a, b = drivetrain[mesh.driver], drivetrain[mesh.driven]
    alpha = geometry.working_pressure_angle(a.geometry, b.geometry)
    w = np.array([math.sin(alpha), sign * math.cos(alpha), sign * math.tan(a.geometry.base_helix_angle)])
    rows = []
    for gear, side in ((a, 1.0), (b, -1.0)):
        pitch = np.array([side * gear.geometry.base_radius / math.cos(alpha), 0.0, gear.position - origins[gear.shaft]])
        rows.append(side * np.concatenate([w, np.cross(pitch, w)[:2]]))
    return tuple(rows)


def lateral_mesh(p: MeshParameters) -> MeshParameters:
    """A resolved mesh that also spans its lateral approach ``"<mesh>.lateral"`` (lever 1)."""
    return dataclasses.replace(p, shafts=p.shafts + (f"{p.name}.lateral",), levers=p.levers + (1.0,))


def _blanks(drivetrain: c.Drivetrain, shaft: str) -> list:
    """``(mass [kg], pitch radius [m], face width [m], position [m])`` of the gear blanks on a shaft."""
    return [(g.geometry.density * math.pi * g.geometry.face_width * g.geometry.pitch_radius**2,
             g.geometry.pitch_radius, g.geometry.face_width, g.position)
            for g in drivetrain.of_type(c.Gear) if g.shaft == shaft]


def shaft_origin(drivetrain: c.Drivetrain, shaft: str) -> float:
    """Axial position of the centre of mass of a shaft's gear blanks [m]."""
    blanks = _blanks(drivetrain, shaft)
    return sum(m * s for m, _, _, s in blanks) / sum(m for m, *_ in blanks)


def _shaft_body(drivetrain: c.Drivetrain, shaft: str) -> tuple:
    """``(mass, stiffness, damping)`` of a shaft's lateral coordinates at its origin (:func:`shaft_origin`):
    gear blanks, bearings, magnetic couplings."""
    origin = shaft_origin(drivetrain, shaft)
    mass, stiffness, damping = np.zeros((5, 5)), np.zeros((5, 5)), np.zeros((5, 5))
    for m, r, width, position in _blanks(drivetrain, shaft):
        mass += disc_mass(m, r, width, position - origin)
    for b in drivetrain.of_type(c.Bearing):
        if b.shaft == shaft:
            stiffness += b.stiffness_matrix(origin)
            damping += b.damping_matrix(origin)
    for s in drivetrain.of_type(c.MagneticSpring):
        if s.shaft == shaft:
            stiffness += point_matrix(s.position - origin, *s.coupling_stiffness(), 0.0)
    return mass, stiffness, damping


def planar_coordinates(stage: c.PlanetaryStage) -> tuple:
    """The coordinates a planetary stage adds to ``Q`` at 6 DOF: ``"<body>.x"``, ``"<body>.y"`` of each body with a
    bearing (:meth:`~pbmva_exudyn.drivetrain.description.planetary.PlanetaryStage.body_name`; a planet's relative to
    its carrier pin), then ``"<body>.spin"`` of a fixed member on a torsional support."""
    names = []
    for body in PLANAR_BODIES:
        if getattr(stage, f"{body}_bearing_stiffness") is not None:
            count = stage.planets if body == "planet" else 1
            names += [f"{stage.body_name(body, n)}.{q}" for n in range(count) for q in PLANAR]
    if stage.support_stiffness is not None:
        names.append(f"{stage.body_name(stage.fixed)}.spin")
    return tuple(names)


def _tangent(angle: float) -> np.ndarray:
    """The unit vector at right angles to the radius at ``angle``, in its positive sense."""
    return np.array([-math.sin(angle), math.cos(angle)])


def _planar_stage(stage: c.PlanetaryStage, index: dict, sense: float) -> tuple:
    """``(mass, stiffness, spin_mass, rows, supports)`` of a stage's in-plane bodies over ``Q`` (``index``: name ->
    row), ``sense`` the stage's positive sense about the housing's z axis.

    The planar model of Lin and Parker (1999, see :mod:`~pbmva_exudyn.drivetrain.description.planetary`) in the
    stage's own frame (x, y of the housing, y mirrored when ``sense`` is -1): planet n at ``psi_n`` on the carrier
    radius a moves by ``d_n = c + a theta_c t_n + r_n`` (``c`` the carrier's translation, ``t_n`` the tangent at
    ``psi_n``, ``r_n`` its own coordinates, the deflection of its bearing), so its bearing spring is ``k_p |r_n|^2``
    and its kinetic energy ``m_p |c' + a theta_c' t_n + r_n'|^2 / 2``: the ``a^2 theta_c'^2`` part is the torsional
    level's ``N m_p a^2`` on the carrier, the rest couples the carrier's spin to ``Q``. A mesh's deflection is the
    torsional level's (planet angles absolute) plus the flank's sign times ``n . (d_member - c - r_n)``, ``n`` the
    line of action ``t(psi_n - alpha_s)`` of a sun mesh and ``t(psi_n + alpha_r)`` of a ring mesh (mirrored for
    the other flank, ``alpha`` the working pressure angles); the ``a theta_c t_n`` part of ``d_n`` gives the
    carrier's torsional lever ``-(rb_s + rb_p)``, ``-(rb_r - rb_p)``.
    """
    n = len(index)
    frame = np.diag([1.0, sense])

    def translation(body: str) -> np.ndarray:
        """``(2, n)``: the stage-frame displacement of a body's centre (0 for one held on the axis)."""
        out = np.zeros((2, n))
        if f"{body}.x" in index:
            out[:, [index[f"{body}.x"], index[f"{body}.y"]]] = frame
        return out

    def spin(member: str) -> np.ndarray:
        """``(n,)``: a fixed member's angle on its support over ``Q`` (0 where it is held rigidly or is free)."""
        out = np.zeros(n)
        if f"{stage.body_name(member)}.spin" in index:
            out[index[f"{stage.body_name(member)}.spin"]] = 1.0
        return out

    mass, stiffness, supports = np.zeros((n, n)), np.zeros((n, n)), []
    moves = {m: translation(stage.body_name(m)) for m in MEMBERS}
    for member in MEMBERS:
        k = getattr(stage, f"{member}_bearing_stiffness")
        if k is not None:
            mass += stage.body_mass(member) * moves[member].T @ moves[member]
            stiffness += k * moves[member].T @ moves[member]
            supports.append(PlanarSupport(f"{stage.name}.{member}_bearing", frame @ moves[member], k))
    fixed = spin(stage.fixed)
    if stage.support_stiffness is not None:
        mass += stage.body_inertia(stage.fixed) * np.outer(fixed, fixed)
        stiffness += stage.support_stiffness * np.outer(fixed, fixed)
        supports.append(PlanarSupport(f"{stage.name}.{stage.fixed}_support", fixed[None, :], stage.support_stiffness))
    a, m_p = stage.centre_distance, stage.planet_body_mass
    carrier = moves["carrier"]
    carrier_spin = spin("carrier")
    spin_mass = np.zeros(n)
    rb_s, rb_p, rb_r = (g.base_radius for g in (stage.sun, stage.planet, stage.ring))
    alpha_s = geometry.working_pressure_angle(stage.sun, stage.planet)
    alpha_r = internal.working_pressure_angle(stage.planet, stage.ring)
    flank, rows = stage.flank, {}
    for i, (planet, psi) in enumerate(zip(stage.planet_shafts, stage.angles)):
        own = translation(planet)
        # the planet centre's motion but for the carrier's turn a theta_c t_n, and its part along t_n
        centre = carrier + own
        along = _tangent(psi) @ centre
        mass += m_p * centre.T @ centre
        # the carrier's a^2 m_p theta_c'^2 is in its spin inertia (body_inertia), on Q where it is fixed
        mass += m_p * a * (np.outer(carrier_spin, along) + np.outer(along, carrier_spin))
        spin_mass += m_p * a * along
        if stage.planet_bearing_stiffness is not None:
            stiffness += stage.planet_bearing_stiffness * own.T @ own
            supports.append(PlanarSupport(f"{planet}_bearing", frame @ own, stage.planet_bearing_stiffness))
        for kind, line, lever, planet_lever in (("sun", psi - flank * alpha_s, rb_s, rb_p),
                                                ("ring", psi + flank * alpha_r, rb_r, -rb_p)):
            row = _tangent(line) @ (moves[kind] - centre)
            row += lever * spin(kind) - (lever + planet_lever) * carrier_spin
            rows[f"{stage.name}.{kind}-planet{i + 1}"] = flank * row
    spin_shaft = stage.member_shaft("carrier")
    return mass, stiffness, ({spin_shaft: spin_mass} if spin_shaft else {}), rows, supports


def check_sixdof(drivetrain: c.Drivetrain, time_domain: bool = True):
    """Raise :class:`~pbmva_exudyn.drivetrain.description.components.DrivetrainError` where the 6-DOF level cannot be
    built.

    Every shaft carrying a meshing gear must be held by its bearings in all five lateral directions
    (radial stiffness at two positions or tilting stiffness, and axial stiffness). A planetary stage
    joins the level as a planar stage (its modes and statics); a member of it may not sit on a shaft
    with a gear of a parallel mesh. The time domain (``time_domain``) takes no planetary stage: the
    planets' masses couple the carrier's spin to the lateral coordinates, which the builder's
    separate spin and lateral elements cannot carry.
    """
    lateral = set(_lateral_shafts(drivetrain))
    for i, e in enumerate(drivetrain.elements):
        if isinstance(e, c.PlanetaryStage) and time_domain:
            raise c.DrivetrainError(i, e, "name", "the 6-DOF time domain takes no planetary stage (its planets' "
                                    "mass couples the carrier spin to the lateral coordinates): simulate it with "
                                    "dofs = 1; its 6-DOF modes are in pbmva modes")
        if isinstance(e, c.PlanetaryStage):
            for member in e.free_members:
                if e.member_shaft(member) in lateral:
                    raise c.DrivetrainError(i, e, f"{member}_shaft", "also carries a gear of a parallel mesh: at "
                                            "6 DOF a stage's members have shafts of their own (join them by a "
                                            "shaft_spring)")
    for shaft in _lateral_shafts(drivetrain):
        _, stiffness, _ = _shaft_body(drivetrain, shaft)
        if not _held(stiffness):
            coupling = _pulling_coupling(drivetrain, shaft)
            if coupling is not None:
                raise c.DrivetrainError(*coupling)
            free = [LATERAL[k] for k in range(5) if stiffness[k, k] <= 0] or ["tilt_x", "tilt_y"]
            bearings = [(i, e) for i, e in enumerate(drivetrain.elements) if isinstance(e, c.Bearing)
                        and e.shaft == shaft]
            gear = next((i, e) for i, e in enumerate(drivetrain.elements) if isinstance(e, c.Gear) and e.shaft == shaft)
            index, element = (bearings or [gear])[0]
            raise c.DrivetrainError(index, element, "shaft", f"its bearings do not hold shaft {shaft!r} in "
                                    f"{', '.join(free)}: at 6 DOF a shaft with a gear needs bearings with radial "
                                    "stiffness at two positions (or tilting stiffness) and one with axial stiffness")


def _held(stiffness) -> bool:
    """A shaft's lateral stiffness matrix holds it in all five directions."""
    # rotations in rad against translations in m: a bearing span of a millimetre still counts
    eigen = np.linalg.eigvalsh(stiffness)
    return np.min(eigen) > 1e-12 * max(np.max(eigen), 1e-300)


def _pulling_coupling(drivetrain: c.Drivetrain, shaft: str):
    """``(index, magnetic spring, field, problem)`` of the first magnetic coupling whose negative stiffness
    pulls a shaft that its bearings alone hold off them, or None."""
    origin = shaft_origin(drivetrain, shaft)
    stiffness = sum((b.stiffness_matrix(origin) for b in drivetrain.of_type(c.Bearing) if b.shaft == shaft),
                    np.zeros((5, 5)))
    if not _held(stiffness):
        return None
    for i, s in enumerate(drivetrain.elements):
        if isinstance(s, c.MagneticSpring) and s.shaft == shaft:
            radial, axial = s.coupling_stiffness()
            stiffness = stiffness + point_matrix(s.position - origin, radial, axial, 0.0)
            if not _held(stiffness):
                field, value = ("radial_stiffness", radial) if radial < 0 else ("axial_stiffness", axial)
                return (i, s, field, f"a coupling stiffness of {value:.6g} N/m pulls shaft {shaft!r} off its bearings, "
                        "which hold it alone: the magnetic pull must stay below the bearings' stiffness")
    return None


def _lateral_shafts(drivetrain: c.Drivetrain) -> list:
    meshed = {drivetrain[g].shaft for m in drivetrain.of_type(c.GearMesh) for g in (m.driver, m.driven)}
    return [s for s in drivetrain.shafts if s in meshed]


@functools.lru_cache(maxsize=256)
def lateral_model(drivetrain: c.Drivetrain, time_domain: bool = True) -> LateralModel:
    """The :class:`LateralModel` of a drivetrain (after :func:`check_sixdof` with ``time_domain``).

    With ``time_domain`` False (the modes and statics) planetary stages join as planar stages, the
    coordinates ``eta`` are ``Q`` itself and ``meshes`` the torsional level's (no builder reads them).
    """
    check_sixdof(drivetrain, time_domain)
    shafts = tuple(_lateral_shafts(drivetrain))
    stages = drivetrain.of_type(c.PlanetaryStage)
    physical = tuple(f"{s}.{q}" for s in shafts for q in LATERAL)
    physical += tuple(name for stage in stages for name in planar_coordinates(stage))
    n = len(physical)
    mass, stiffness, damping = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
    for i, shaft in enumerate(shafts):
        block = slice(5 * i, 5 * i + 5)
        mass[block, block], stiffness[block, block], damping[block, block] = _shaft_body(drivetrain, shaft)
    signs = drivetrain.senses()
    origins = {s: shaft_origin(drivetrain, s) for s in shafts}
    rows, spin_mass, supports = {}, {}, []
    for mesh in drivetrain.of_type(c.GearMesh):
        row = np.zeros(n)
        parts = mesh_rows(drivetrain, mesh, signs[drivetrain[mesh.driver].shaft], origins)
        for gear, part in zip((mesh.driver, mesh.driven), parts):
            i = shafts.index(drivetrain[gear].shaft)
            row[5 * i: 5 * i + 5] = part
        rows[mesh.name] = row
    index = {name: i for i, name in enumerate(physical)}
    for stage in stages:
        stage_mass, stage_stiffness, coupling, stage_rows, stage_supports = _planar_stage(
            stage, index, signs[stage.coordinates[0]])
        mass, stiffness = mass + stage_mass, stiffness + stage_stiffness
        spin_mass.update(coupling)
        rows.update(stage_rows)
        supports += stage_supports
    torsional = resolve(drivetrain).meshes
    rows = {p.name: rows[p.name] for p in torsional}
    if not time_domain:
        return LateralModel(shafts, physical, physical, mass, stiffness, damping, rows, np.eye(n), tuple(torsional),
                            signs, origins, spin_mass, tuple(supports))
    meshes = tuple(lateral_mesh(p) for p in torsional)
    approach = np.array(list(rows.values())).reshape(len(rows), n)
    rest = scipy.linalg.null_space(approach)
    if rest.shape[1] != n - len(rows):
        raise ValueError(f"drivetrain {drivetrain.name!r}: the meshes' lateral rows are dependent (more meshes on "
                         "one shaft than its five lateral coordinates can carry apart)")
    names = tuple(f"{m}.lateral" for m in rows) + tuple(f"lateral.{k}" for k in range(rest.shape[1]))
    return LateralModel(shafts, physical, names, mass, stiffness, damping, rows, np.vstack([approach, rest.T]),
                        meshes, signs, origins)


def sixdof_linear_model(drivetrain: c.Drivetrain, grounded=(), include_absorbers: bool = True) -> LinearModel:
    """``M q'' + D q' + K q = f`` over the torsional coordinates then the physical lateral ones ``Q``.

    Meshes at K_ave couple the spins and ``Q`` through their full deflection rows, a carrier's planets
    its spin and ``Q`` through the mass (:attr:`LateralModel.spin_mass`).
    """
    torsional = linear_model(drivetrain, grounded, include_absorbers)
    lateral = lateral_model(drivetrain, time_domain=False)
    nt, n = len(torsional.names), len(torsional.names) + len(lateral.physical)
    names = list(torsional.names) + list(lateral.physical)
    index = {s: i for i, s in enumerate(torsional.names)}
    matrices = []
    for full, part, block in ((torsional.mass, None, lateral.mass), (torsional.damping, "damping", lateral.damping),
                              (torsional.stiffness, "k_ave", lateral.stiffness)):
        m = np.zeros((n, n))
        m[:nt, :nt], m[nt:, nt:] = full, block
        if part:
            for p in lateral.meshes:
                spin = np.concatenate([p.lever_vector(index, nt), np.zeros(n - nt)])
                whole = spin + np.concatenate([np.zeros(nt), lateral.rows[p.name]])
                m += getattr(p, part) * (np.outer(whole, whole) - np.outer(spin, spin))
        matrices.append(m)
    for shaft, row in lateral.spin_mass.items():
        if shaft in index:
            matrices[0][index[shaft], nt:] += row
            matrices[0][nt:, index[shaft]] += row
    return LinearModel(names, *matrices)


def polar_inertia(drivetrain: c.Drivetrain, shaft: str) -> float:
    """Polar inertia of a shaft body's gear blanks, solid discs ``m r^2 / 2`` of the pitch radius [kg m^2] (the
    discs of its lateral mass, :func:`~pbmva_exudyn.drivetrain.description.bearings.disc_mass`)."""
    return sum(m * r**2 / 2 for m, r, _, _ in _blanks(drivetrain, shaft))


def gyroscopic_matrix(drivetrain: c.Drivetrain, reference: str) -> np.ndarray:
    """``G`` per unit speed of ``reference`` [kg m^2]: ``M q'' + (D + w G) q' + K q = f`` over the coordinates of
    :func:`sixdof_linear_model` with ``reference`` turning at ``w`` [rad/s].

    A shaft body spinning at ``W`` about the housing's z axis (its speed from the ratios times its
    sense, :meth:`~pbmva_exudyn.drivetrain.description.components.Drivetrain.senses`) with polar
    inertia ``J_p`` (:func:`polar_inertia`) has the angular momentum ``J_p W (tilt_y, -tilt_x, 1)`` plus
    its tilting rates' ``J_d (tilt_x', tilt_y', 0)``, so its tilting equations gain ``J_p W tilt_y'``
    and ``-J_p W tilt_x'``: ``G = J_p W [[0, 1], [-1, 0]]`` on ``(tilt_x, tilt_y)``, skew, no work done.
    Planetary stages' planar coordinates have no tilts and no speed terms (the carrier frame's Coriolis
    and centripetal terms are left out).
    """
    names = sixdof_linear_model(drivetrain).names
    lateral = lateral_model(drivetrain, time_domain=False)
    ratios = resolve(drivetrain).speed_ratios(reference)
    g = np.zeros((len(names), len(names)))
    start = len(names) - len(lateral.physical)
    for shaft in lateral.shafts:
        spin = lateral.spin_signs[shaft] * ratios[shaft] * polar_inertia(drivetrain, shaft)
        tilt_x = start + lateral.shaft_slice(shaft).start + LATERAL.index("tilt_x")
        g[tilt_x, tilt_x + 1], g[tilt_x + 1, tilt_x] = spin, -spin
    return g


def static_support_forces(drivetrain: c.Drivetrain, held: str, torques: dict) -> dict:
    """What each planetary stage's bearing and support takes at 6 DOF in static equilibrium under ``torques``
    (shaft -> torque on it [Nm]) with the shaft ``held`` at angle 0 (meshes at K_ave).

    Returns
    -------
    dict
        :class:`PlanarSupport` name -> the force its body puts on the housing (a planet on its pin), x and y
        of the housing [N], or the support's torque (one entry) [Nm].

    Raises
    ------
    ValueError
        When a coordinate is held by nothing stiff.
    """
    model = sixdof_linear_model(drivetrain, (held,))
    lateral = lateral_model(drivetrain, time_domain=False)
    load = np.zeros(len(model.names))
    for shaft, torque in torques.items():
        load[model.names.index(shaft)] += torque
    eigen = np.abs(np.linalg.eigvalsh(model.stiffness))
    # a loose coordinate leaves an eigenvalue at rounding level (1e-19 of the largest); the NREL gearbox's
    # smallest is 7e-7 of its largest
    if np.min(eigen) < 1e-13 * np.max(eigen):
        raise ValueError(f"drivetrain {drivetrain.name!r}: with {held!r} held a coordinate is held by no "
                         "stiffness (a floating member on too few meshes?), so it has no static equilibrium")
    q = np.linalg.solve(model.stiffness, load)[len(model.names) - len(lateral.physical):]
    return {support.name: support.forces(q) for support in lateral.supports}


EXCITED = 1e-9
"""A mode is excited when its shape moves a mesh's deflection or a spin by at least this share of its size [-]."""


@functools.lru_cache(maxsize=256)
def sixdof_modes(drivetrain: c.Drivetrain, all_modes: bool = False):
    """The modes of :func:`sixdof_linear_model` that ring (see :func:`~pbmva_exudyn.drivetrain.plant.modal.modes`).

    Every force of a run acts on a spin or through a mesh's deflection; a mode whose shape moves
    neither (a spur pair's axial modes, lateral motion at right angles to every line of action on
    undamped bearings) never rings, and an overdamped one (the pinion shaft's lateral modes under the
    mesh damping) does not oscillate: neither sets the step or the settling time. Measured on the
    wind-turbine pair on its bearings: a step resolving its overdamped 2306 Hz mode (4.3e-6 s) and
    one of 2.1e-5 s give contact-force p2p within 0.005 % and bearing-force p2p within 0.05 % of a
    step of 4e-7 s. ``all_modes`` keeps every mode (an explicit integrator is unstable above its limit
    whether a mode rings or not).
    """
    model = sixdof_linear_model(drivetrain)
    eig, vectors = state_eigen(model, vectors=True)
    if all_modes:
        return eigen_modes(eig)
    lateral = lateral_model(drivetrain, time_domain=False)
    n, nt = len(model.names), len(model.names) - len(lateral.physical)
    index = {s: i for i, s in enumerate(model.names[:nt])}
    paths = [np.concatenate([p.lever_vector(index, nt), lateral.rows[p.name]]) for p in lateral.meshes]
    paths += list(np.eye(n)[:nt])
    paths = np.array([v / np.linalg.norm(v) for v in paths])
    shapes = vectors[:n] / np.maximum(np.linalg.norm(vectors[:n], axis=0), 1e-300)
    excited = np.max(np.abs(paths @ shapes), axis=0) > EXCITED
    scale = max(1.0, float(np.max(np.abs(eig))))
    ringing = (np.abs(eig.imag) > 1e-9 * scale) | (np.abs(eig) < 1e-6 * scale)
    return eigen_modes(eig[excited & ringing])


def coordinate_kind(name: str) -> str:
    """``"torsional"``, ``"lateral"``, ``"axial"`` or ``"tilting"`` of a coordinate of :func:`sixdof_linear_model`."""
    return KINDS.get(name.rsplit(".", 1)[-1], "torsional") if "." in name else "torsional"


def _element_stiffnesses(drivetrain: c.Drivetrain, model: LinearModel) -> dict:
    """Element name -> its stiffness matrix over the coordinates of :func:`sixdof_linear_model`: meshes at
    K_ave with their lateral rows, shaft and TMD springs, bearings, magnetic couplings, planetary supports."""
    lateral = lateral_model(drivetrain, time_domain=False)
    n, nt = len(model.names), len(model.names) - len(lateral.physical)
    torsional = mode_table.element_stiffnesses(drivetrain, model.names[:nt])
    index = {s: i for i, s in enumerate(model.names[:nt])}
    out = {}
    for name, k in torsional.items():
        out[name] = np.zeros((n, n))
        out[name][:nt, :nt] = k
    for p in lateral.meshes:
        whole = np.concatenate([p.lever_vector(index, nt), lateral.rows[p.name]])
        out[p.name] = p.k_ave * np.outer(whole, whole)
    for e in drivetrain.of_type(c.Bearing, c.MagneticSpring):
        if e.shaft in lateral.shafts:
            k = np.zeros((n, n))
            part = slice(nt + lateral.shaft_slice(e.shaft).start, nt + lateral.shaft_slice(e.shaft).stop)
            origin = lateral.origins[e.shaft]
            k[part, part] = (e.stiffness_matrix(origin) if isinstance(e, c.Bearing)
                             else point_matrix(e.position - origin, *e.coupling_stiffness(), 0.0))
            out[e.name] = k
    for support in lateral.supports:
        out[support.name] = np.zeros((n, n))
        out[support.name][nt:, nt:] = support.stiffness * support.rows.T @ support.rows
    return out


def sixdof_mode_table(drivetrain: c.Drivetrain, grounded=()) -> mode_table.ModeTable:
    """The modes of the 6-DOF linear model with their energy shares (see
    :func:`~pbmva_exudyn.drivetrain.plant.mode_table.mode_table`); :func:`motion_shares` names each."""
    model = sixdof_linear_model(drivetrain, tuple(grounded))
    return mode_table.table_of(drivetrain.name, tuple(grounded), model, _element_stiffnesses(drivetrain, model))


def motion_shares(mode: mode_table.Mode) -> dict:
    """``{"torsional", "lateral", "axial", "tilting"}`` -> share of a mode's kinetic energy [-]."""
    shares = dict.fromkeys(("torsional", "lateral", "axial", "tilting"), 0.0)
    for name, share in mode.kinetic_shares.items():
        shares[coordinate_kind(name)] += share
    return shares


def describe(mode: mode_table.Mode, share: float = mode_table.DOMINANT_SHARE) -> str:
    """``"lateral 71 %, torsional 25 %"``: the kinds of motion with at least ``share`` of the kinetic energy."""
    kinds = sorted(motion_shares(mode).items(), key=lambda kv: -kv[1])
    return ", ".join(f"{kind} {100 * s:.0f} %" for kind, s in kinds if s >= share)


def format_table(table: mode_table.ModeTable) -> str:
    """:meth:`~pbmva_exudyn.drivetrain.plant.mode_table.ModeTable.format` with each mode's motion (:func:`describe`)."""
    header, *lines = table.format().splitlines()
    return "\n".join([header + " (motion)"] + [f"{line} ({describe(m)})" for line, m in zip(lines, table.modes)])


def table_json(table: mode_table.ModeTable) -> dict:
    """:meth:`~pbmva_exudyn.drivetrain.plant.mode_table.ModeTable.to_json` with each mode's :func:`motion_shares`
    and :func:`describe`."""
    data = table.to_json()
    for entry, mode in zip(data["modes"], table.modes):
        entry.update(motion_shares=motion_shares(mode), motion=describe(mode))
    return data

"""A planetary stage: sun, N planets on a carrier, and a ring gear, one member fixed.

The stage is the purely torsional planetary model of Lin and Parker ("Analytical characterization
of the unique properties of planetary gear free vibration", ASME J. Vib. Acoust. 121 (1999)
316-321) with rigid planet bearings: the planet spin is measured relative to the carrier there and
is transformed here to absolute planet angles, one coordinate each, which leaves the mass matrix
diagonal and the modes and forces the same. The coordinates are the sun, ring and carrier shafts
(the fixed member's dropped, its angle 0) and one shaft ``"<stage>.planet<n>"`` per planet; all
angles are positive in one common sense of the stage axis. The sun-planet deflection is
``rb_s (theta_s - theta_c) + rb_p (theta_p - theta_c)`` and the ring-planet deflection
``rb_r (theta_r - theta_c) - rb_p (theta_p - theta_c)``, each multiplied by the sign of the
loaded flank (see :class:`PlanetaryStage`), so the carrier's lever is ``-(rb_s + rb_p)`` and
``-(rb_r - rb_p)``.

Mesh phasing follows Parker and Lin, "Mesh phasing relationships in planetary and epicyclic
gears", ASME J. Mech. Des. 126 (2004) 365-370: with both mesh positions counted in the sense
of the planet's spin relative to the carrier, the sun-planet mesh of planet n leads planet 1's
by ``z_s psi_n / 2 pi`` cycles and the ring-planet mesh by ``-z_r psi_n / 2 pi`` (mod 1); the
ring mesh of planet 1 leads its sun mesh by ``gamma_rs`` (:func:`sun_ring_phase`).

Example
-------
>>> from pbmva_exudyn.gears.geometry import GearGeometry
>>> stage = PlanetaryStage("stage", GearGeometry(21, 0.01, 0.1), GearGeometry(18, 0.01, 0.1),
...                        GearGeometry(57, 0.01, 0.1), planets=3, fixed="ring", driving="carrier",
...                        sun_shaft="sun", carrier_shaft="carrier", carrier_inertia=10.0)
>>> stage.speed_ratios()["sun"]  # over the carrier: 1 + z_r / z_s
3.7142857142857144
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from fractions import Fraction

from ...gears import geometry, internal
from ...gears.geometry import GearGeometry

MEMBERS = ("sun", "ring", "carrier")
"""The coaxial members of a stage."""

PLANAR_BODIES = MEMBERS + ("planet",)
"""The bodies of a stage that may have bearings and move in its plane at 6 DOF."""

CENTRE_DISTANCE_TOLERANCE = 1e-6
"""Relative difference allowed between the sun-planet and ring-planet working centre distances [-]."""


def sun_ring_phase(sun: GearGeometry, planet: GearGeometry, ring: GearGeometry) -> float:
    """Parker and Lin's ``gamma_rs``: how far the ring-planet mesh of one planet leads its
    sun-planet mesh [mesh cycles, 0 to 1].

    Both meshes are counted from the passage of a loaded planet flank through their pitch
    point, in the sense of the planet's spin, and each mesh's stiffness cycle is taken to start
    at that pitch-point passage. This is a simplification: a mesh's stiffness cycle starts where
    its teeth enter contact, at a distance before the pitch point that differs between the sun
    and the ring mesh, so it shifts only this sun-to-ring phase (the planets' phasing among
    themselves is exact). The two pitch points lie half a turn apart on the
    planet, and the sun loads one flank of a planet tooth, the ring the other, so the ring mesh
    leads by half a turn of the planet plus the planet's transverse tooth thickness at the two
    working pitch circles, in planet pitches (tooth geometry of ISO 21771):
    ``gamma_rs = z_p / 2 + 1 / 2 + 2 x_p tan(alpha_n) / pi``
    ``+ z_p (2 inv(alpha_t) - inv(alpha_ws) - inv(alpha_wr)) / (2 pi)``
    (mod 1). For unshifted gears at their standard centre distances it is 0 for an odd and
    1/2 for an even planet tooth number.

    >>> g = lambda z: GearGeometry(z, 0.01, 0.1)
    >>> sun_ring_phase(g(21), g(18), g(57)), sun_ring_phase(g(21), g(19), g(59))
    (0.5, 0.0)
    """
    inv = geometry._involute
    alpha_t = planet.transverse_pressure_angle
    alpha_ws, alpha_wr = geometry.working_pressure_angle(sun, planet), internal.working_pressure_angle(planet, ring)
    z = planet.teeth
    gamma = (z / 2 + 0.5 + 2 * planet.profile_shift * math.tan(planet.pressure_angle) / math.pi
             + z * (2 * inv(alpha_t) - inv(alpha_ws) - inv(alpha_wr)) / (2 * math.pi))
    gamma %= 1.0
    # a phase a rounding error below 1 is 0
    return 0.0 if math.isclose(gamma, 1.0, abs_tol=1e-12) or abs(gamma) < 1e-12 else gamma


@dataclass(frozen=True)
class PlanetaryStage:
    """A planetary stage with one fixed member (see the module text for the model).

    Parameters
    ----------
    name : str
    sun, planet, ring : GearGeometry
        The ring is an internal gear (:mod:`pbmva_exudyn.gears.internal`).
    planets : int
        Number of planets N [-].
    fixed : str
        The member held at angle 0: ``"sun"``, ``"ring"`` or ``"carrier"``. Exactly one: with
        none the stage is a differential of two degrees of freedom, which this model rejects.
    driving : str
        The member through which power enters (not the fixed one), turning in the positive
        sense. It sets the loaded flanks: those on which the sun and ring torques are
        positive, unless the carrier drives.
    sun_shaft, ring_shaft, carrier_shaft : str, optional
        Shafts of the members; the fixed member needs none.
    carrier_inertia : float
        Inertia of the carrier body [kg m^2]; ``N m_p a^2`` of the planets is added.
    planet_inertia, planet_mass : float, optional
        Of one planet [kg m^2], [kg]; by default a solid disc of the pitch radius.
    sun_inertia : float, optional
        Sun gear blank [kg m^2], by default a solid disc of the pitch radius.
    ring_inertia : float
        Ring gear [kg m^2] (more inertia on a shaft comes from :class:`Inertia` elements).
    planet_angles : tuple of float, optional
        Angular positions psi_n of the planets from planet 1, in the positive sense [rad];
        default equal spacing ``2 pi (n - 1) / N``.
    damping_ratio : float
        Mesh damping ratio of the sun-planet meshes [-], read on the two gear bodies as for
        :class:`~pbmva_exudyn.drivetrain.description.components.GearMesh`'s ``"gear_pair"`` basis.
    ring_damping_ratio : float, optional
        Of the ring-planet meshes [-]; default ``damping_ratio``.
    theoretical_factor, blank_factor : float
        ISO 6336 C_M and C_R [-].
    constant_stiffness : bool
        K_ave in every mesh.
    mesh_stiffness, ring_mesh_stiffness : float, optional
        K_ave of the sun-planet and of the ring-planet meshes [N/m] in place of ISO 6336's (a
        published example's numbers); the ring's defaults to ``mesh_stiffness``.
    sun_mass, ring_mass, carrier_mass : float, optional
        Of the member bodies in their plane [kg] (the 6-DOF level); the sun's by default a solid
        disc of its pitch radius, the ring's and carrier's must be given where they have bearings.
    sun_bearing_stiffness, ring_bearing_stiffness, carrier_bearing_stiffness : float, optional
        Radial stiffness of each member's bearing to the housing [N/m], the same in every radial
        direction (the 6-DOF level). A member without one is held on the stage axis.
    planet_bearing_stiffness : float, optional
        Radial stiffness of each planet's bearing on its carrier pin [N/m]; without one the planets
        move with the carrier.
    support_stiffness : float, optional
        Torsional stiffness of the fixed member's support to the housing [Nm/rad] (the 6-DOF
        level); without one it is held at angle 0, as the torsional level always holds it.
    """

    name: str
    sun: GearGeometry
    planet: GearGeometry
    ring: GearGeometry
    planets: int
    fixed: str
    driving: str
    sun_shaft: str | None = None
    ring_shaft: str | None = None
    carrier_shaft: str | None = None
    carrier_inertia: float = 0.0
    planet_inertia: float | None = None
    planet_mass: float | None = None
    sun_inertia: float | None = None
    ring_inertia: float = 0.0
    planet_angles: tuple | None = None
    damping_ratio: float = 0.0
    ring_damping_ratio: float | None = None
    theoretical_factor: float = 0.8
    blank_factor: float = 1.0
    constant_stiffness: bool = False
    mesh_stiffness: float | None = None
    ring_mesh_stiffness: float | None = None
    sun_mass: float | None = None
    ring_mass: float | None = None
    carrier_mass: float | None = None
    sun_bearing_stiffness: float | None = None
    ring_bearing_stiffness: float | None = None
    carrier_bearing_stiffness: float | None = None
    planet_bearing_stiffness: float | None = None
    support_stiffness: float | None = None

    def problems(self):
        """``(field, problem)`` of the first thing wrong with the stage, or None."""
        fixed = (self.fixed,) if isinstance(self.fixed, str) else tuple(self.fixed or ())
        if len(fixed) != 1 or fixed[0] not in MEMBERS:
            how = ("none is fixed: a stage with three free members is a differential of two degrees of "
                   "freedom, which this model does not take" if not fixed else
                   f"fix exactly one of {MEMBERS}")
            return "fixed", how
        if self.driving not in MEMBERS or self.driving == self.fixed:
            return "driving", f"must be one of the free members {self.free_members}"
        for member in self.free_members:
            if not getattr(self, f"{member}_shaft"):
                return f"{member}_shaft", f"the free {member} needs a shaft"
        shafts = [getattr(self, f"{m}_shaft") for m in self.free_members]
        if len(set(shafts)) < len(shafts):
            return f"{self.free_members[-1]}_shaft", "two members of a stage share a shaft (the stage would lock)"
        for member, shaft in zip(self.free_members, shafts):
            if shaft in self.planet_shafts:
                return f"{member}_shaft", "is the name of one of the stage's planet shafts"
        if isinstance(self.planets, bool) or not isinstance(self.planets, int) or self.planets < 1:
            return "planets", "must be a whole number >= 1"
        return self._geometry_problems() or self._planar_problems()

    def _planar_problems(self):
        for name in ("mesh_stiffness", "ring_mesh_stiffness", "support_stiffness"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value > 0):
                return name, "must be finite and > 0 (leave it out for the default)"
        for body in PLANAR_BODIES:
            stiffness = getattr(self, f"{body}_bearing_stiffness")
            if stiffness is not None and not (math.isfinite(stiffness) and stiffness >= 0):
                return f"{body}_bearing_stiffness", "must be finite and >= 0"
            if stiffness is not None and not (self.body_mass(body) or 0.0) > 0:
                return f"{body}_mass", (f"the {body} has a bearing, so it moves in its plane at 6 DOF: give "
                                        f"{body}_mass > 0")
        return None

    def _geometry_problems(self):
        z_s, z_p, z_r = self.sun.teeth, self.planet.teeth, self.ring.teeth
        unshifted = not any(g.profile_shift for g in (self.sun, self.planet, self.ring))
        if unshifted and z_r != z_s + 2 * z_p:
            return "ring", (f"teeth_ring = {z_r} but unshifted gears need z_r = z_s + 2 z_p = {z_s + 2 * z_p} "
                            "(or profile shifts that bring both centre distances together)")
        try:
            a_sun, a_ring = geometry.centre_distance(self.sun, self.planet), internal.centre_distance(self.planet,
                                                                                                   self.ring)
        except ValueError as err:
            return "ring", str(err)
        if not math.isclose(a_sun, a_ring, rel_tol=CENTRE_DISTANCE_TOLERANCE):
            distances = f"sun-planet working centre distance {a_sun:.9g} m, ring-planet {a_ring:.9g} m"
            fitting = self._fitting_ring_teeth(a_sun, a_ring)
            if fitting is not None:
                # the profile shifts fit another ring: its tooth count is what is off
                return "ring", f"does not fit the profile shifts ({distances}); a ring of {fitting} teeth does"
            return "planet", f"does not fit: {distances}"
        if self.planet_angles is not None and len(self.planet_angles) != self.planets:
            return "planet_angles", f"gives {len(self.planet_angles)} angles for {self.planets} planets"
        for psi in self.angles:
            teeth = (z_s + z_r) * psi / (2 * math.pi)
            if not math.isclose(teeth, round(teeth), abs_tol=1e-9):
                what = ("(z_s + z_r) / N = " f"{(z_s + z_r) / self.planets:g} is not a whole number"
                        if self.planet_angles is None else
                        f"(z_s + z_r) psi / 2 pi = {teeth:.6g} is not a whole number at psi = {psi!r} rad")
                field = "planets" if self.planet_angles is None else "planet_angles"
                return field, f"the teeth do not assemble: {what}"
        ordered = sorted(a % (2 * math.pi) for a in self.angles)
        gaps = [b - a for a, b in zip(ordered, ordered[1:] + [ordered[0] + 2 * math.pi])]
        if self.planets > 1 and 2 * a_sun * math.sin(min(gaps) / 2) <= 2 * self.planet.tip_radius:
            # the positions are the planets' count's unless the angles are given
            field = "planets" if self.planet_angles is None else "planet_angles"
            if math.isclose(min(gaps), 0.0, abs_tol=1e-9):
                return field, "puts two planets at the same angle"
            return field, (f"adjacent planets' tip circles overlap: 2 a sin(gap / 2) = "
                           f"{2 * a_sun * math.sin(min(gaps) / 2):.6g} m <= d_a,planet = "
                           f"{2 * self.planet.tip_radius:.6g} m")
        return None

    def _fitting_ring_teeth(self, a_sun, a_ring):
        """The ring tooth count nearest the given one whose working centre distance with the planet, at
        the given profile shifts, is the sun-planet's ``a_sun`` [m], or None if none does."""
        # a ring tooth moves the centre distance by about half a transverse module
        estimate = self.ring.teeth + 2 * (a_sun - a_ring) / self.ring.transverse_module
        for teeth in sorted({math.floor(estimate), math.ceil(estimate)}, key=lambda z: abs(z - estimate)):
            try:
                ring = dataclasses.replace(self.ring, teeth=teeth)
                if math.isclose(internal.centre_distance(self.planet, ring), a_sun, rel_tol=CENTRE_DISTANCE_TOLERANCE):
                    return teeth
            except ValueError:  # no internal pair with this planet
                continue
        return None

    @property
    def free_members(self) -> tuple:
        """The members that turn, in the order sun, ring, carrier."""
        return tuple(m for m in MEMBERS if m != self.fixed)

    @property
    def angles(self) -> tuple:
        """Planet positions psi_n [rad]."""
        if self.planet_angles is not None:
            return tuple(float(a) for a in self.planet_angles)
        return tuple(2 * math.pi * n / self.planets for n in range(self.planets))

    @property
    def planet_shafts(self) -> tuple:
        """``"<stage>.planet1"`` ... the planets' coordinates."""
        return tuple(f"{self.name}.planet{n + 1}" for n in range(self.planets))

    def member_shaft(self, member: str) -> str | None:
        """The shaft of a member, None for the fixed one."""
        return None if member == self.fixed else getattr(self, f"{member}_shaft")

    @property
    def coordinates(self) -> tuple:
        """The free members' shafts, then the planets'."""
        return tuple(self.member_shaft(m) for m in self.free_members) + self.planet_shafts

    @property
    def flank(self) -> float:
        """+1 when the loaded flanks carry positive sun and ring torques, -1 when the carrier drives."""
        return -1.0 if self.driving == "carrier" else 1.0

    @property
    def centre_distance(self) -> float:
        """Working centre distance of the planets, the carrier radius a [m]."""
        return geometry.centre_distance(self.sun, self.planet)

    @property
    def planet_body_inertia(self) -> float:
        """[kg m^2]"""
        return self.planet.blank_inertia() if self.planet_inertia is None else self.planet_inertia

    @property
    def planet_body_mass(self) -> float:
        """[kg]; by default rho pi b r^2 of the pitch radius."""
        p = self.planet
        return p.density * math.pi * p.face_width * p.pitch_radius**2 if self.planet_mass is None else self.planet_mass

    def body_mass(self, body: str) -> float | None:
        """In-plane mass of a member or of one planet (:data:`PLANAR_BODIES`) [kg], None if not known."""
        if body == "planet":
            return self.planet_body_mass
        mass = getattr(self, f"{body}_mass")
        if mass is None and body == "sun":
            return self.sun.density * math.pi * self.sun.face_width * self.sun.pitch_radius**2
        return mass

    def body_name(self, body: str, planet: int = 0) -> str:
        """The coordinate prefix of a body: a free member's shaft, ``"<stage>.<member>"`` of the fixed one,
        ``"<stage>.planet<n>"`` of planet ``planet`` (from 0)."""
        if body == "planet":
            return self.planet_shafts[planet]
        return self.member_shaft(body) or f"{self.name}.{body}"

    def body_inertia(self, member: str) -> float:
        """Inertia of a member's own body [kg m^2]; the carrier's with the planets' ``N m_p a^2``."""
        if member == "sun":
            return self.sun.blank_inertia() if self.sun_inertia is None else self.sun_inertia
        if member == "ring":
            return self.ring_inertia
        return self.carrier_inertia + self.planets * self.planet_body_mass * self.centre_distance**2

    def inertia_problem(self, shaft_inertia):
        """``(field, problem)`` for a free member or planet without inertia, or None.

        A coordinate without inertia leaves the mass matrix singular, so the solver could only
        say "mass matrix not invertible". ``shaft_inertia``: shaft -> all inertia joined to it
        [kg m^2] (``Drivetrain.shaft_inertia``), since other elements may sit on a member's shaft.
        """
        if not self.planet_body_inertia > 0:
            return "planet_inertia", "the planets have no inertia: give planet_inertia > 0"
        for member in self.free_members:
            shaft = self.member_shaft(member)
            if not shaft_inertia(shaft) > 0:
                return f"{member}_inertia", (f"the free {member}'s shaft {shaft!r} carries no inertia: give "
                                             f"{member}_inertia > 0 or put an Inertia on it")
        return None

    def inertia_on(self, shaft: str) -> float:
        """Inertia the stage puts on a shaft [kg m^2]."""
        if shaft in self.planet_shafts:
            return self.planet_body_inertia
        return sum(self.body_inertia(m) for m in self.free_members if self.member_shaft(m) == shaft)

    def speed_ratios(self) -> dict:
        """Speed of every coordinate over the first free member's of carrier, sun, ring [-].

        Exact in the tooth numbers: Willis' ``z_s (w_s - w_c) + z_r (w_r - w_c) = 0`` with the
        fixed member at 0, and ``w_p = w_c - (z_s / z_p) (w_s - w_c)`` for each planet.
        """
        z_s, z_p, z_r = self.sun.teeth, self.planet.teeth, self.ring.teeth
        coefficient = {"sun": Fraction(z_s), "ring": Fraction(z_r), "carrier": -Fraction(z_s + z_r)}
        reference = next(m for m in ("carrier", "sun", "ring") if m != self.fixed)
        other = next(m for m in self.free_members if m != reference)
        speed = {self.fixed: Fraction(0), reference: Fraction(1)}
        speed[other] = -coefficient[reference] / coefficient[other]
        planet = speed["carrier"] - Fraction(z_s, z_p) * (speed["sun"] - speed["carrier"])
        ratios = {self.member_shaft(m): float(speed[m]) for m in self.free_members}
        ratios.update({p: float(planet) for p in self.planet_shafts})
        return ratios

    def mesh_layouts(self) -> list:
        """The 2N meshes as plain numbers: for each a dict of ``name``, ``kind`` (``"sun"`` or
        ``"ring"``), ``shafts``, ``levers`` [m], ``reference_shaft``, ``frame_shaft``, ``teeth``,
        ``phase`` [cycles] and the loaded pair ``driver_shaft``/``driven_shaft`` (planet, member)."""
        rb_s, rb_p, rb_r = (g.base_radius for g in (self.sun, self.planet, self.ring))
        z_s, z_r = self.sun.teeth, self.ring.teeth
        gamma = sun_ring_phase(self.sun, self.planet, self.ring)
        carrier = self.member_shaft("carrier")
        layouts = []
        for n, (planet, psi) in enumerate(zip(self.planet_shafts, self.angles), start=1):
            for kind, member_lever, planet_lever, teeth, phase in (
                    ("sun", rb_s, rb_p, -z_s, z_s * psi / (2 * math.pi)),
                    ("ring", rb_r, -rb_p, z_r, gamma - z_r * psi / (2 * math.pi))):
                member = self.member_shaft(kind)
                terms = [(member, member_lever), (planet, planet_lever), (carrier, -(member_lever + planet_lever))]
                terms = [(s, self.flank * lever) for s, lever in terms if s is not None]
                layouts.append({"name": f"{self.name}.{kind}-planet{n}", "kind": kind,
                                "shafts": tuple(s for s, _ in terms), "levers": tuple(v for _, v in terms),
                                "reference_shaft": member, "frame_shaft": carrier, "teeth": teeth,
                                "phase": _cycle_fraction(phase), "driver_shaft": planet,
                                "driven_shaft": member or f"{self.name}.{kind}"})
        return layouts


def _cycle_fraction(phase: float) -> float:
    """A phase in [0, 1) [cycles]; a whole number of cycles (to rounding) is 0."""
    fraction = phase % 1.0
    return 0.0 if min(fraction, 1.0 - fraction) < 1e-9 else fraction

"""Drivetrain elements and the :class:`Drivetrain` graph that holds them.

The drives and loads (:mod:`pbmva_exudyn.drivetrain.description.drives`) and the absorber elements
(:mod:`pbmva_exudyn.drivetrain.description.absorber_elements`) live in modules of their own and are named here too,
so that every element of a description is ``components.X``.

Everything here is a plain, frozen dataclass in SI units: no exudyn inside. A shaft is a
name; every element that names the same shaft is joined rigidly to it, so a shaft is one
rotational degree of freedom. A flexible shaft is two shafts joined by a
:class:`ShaftSpring`. Angles are positive in each shaft's own direction of rotation.

Example
-------
>>> from pbmva_exudyn.gears.geometry import GearGeometry
>>> pinion = Gear("pinion", "fast", GearGeometry(teeth=25, module=0.008, face_width=0.02))
>>> wheel = Gear("wheel", "slow", GearGeometry(teeth=120, module=0.008, face_width=0.02))
>>> dt = Drivetrain("pair", (pinion, wheel, GearMesh("mesh", "pinion", "wheel", 0.707),
...                          Inertia("generator", "fast", 1.0), Inertia("rotor", "slow", 85.0)))
>>> round(dt.shaft_inertia("slow"), 2)
97.84
"""

from __future__ import annotations

__all__ = ["Inertia", "Gear", "ShaftSpring", "GearMesh", "DAMPING_BASES", "SpeedProfile", "SpeedSource",
           "SpeedController", "LoadTorque", "MagneticSpring", "ActiveRippleCancellation", "TunedMassDamper",
           "PlanetaryStage", "Bearing", "Element", "Drivetrain", "DrivetrainError", "RATIO_TOLERANCE"]

import dataclasses
import functools
import math
from dataclasses import dataclass, field

from .absorber_elements import ActiveRippleCancellation, MagneticSpring, TunedMassDamper
from .bearings import Bearing
from .drives import LoadTorque, SpeedController, SpeedProfile, SpeedSource
from .planetary import PlanetaryStage
from ...gears.geometry import GearGeometry


@dataclass(frozen=True)
class Inertia:
    """A rigid rotating inertia on a shaft (generator rotor, hub, coupling...).

    Parameters
    ----------
    name : str
    shaft : str
    inertia : float
        Polar moment of inertia [kg m^2].
    """

    name: str
    shaft: str
    inertia: float


@dataclass(frozen=True)
class Gear:
    """A spur or helical gear on a shaft.

    Parameters
    ----------
    name, shaft : str
    geometry : GearGeometry
    inertia : float, optional
        Blank inertia [kg m^2]; by default from the geometry (solid disc of pitch radius).
    position : float
        Axial position of the gear's mid-plane on its shaft [m] (the 6-DOF level; the axis of
        :class:`~pbmva_exudyn.drivetrain.description.bearings.Bearing` positions).
    """

    name: str
    shaft: str
    geometry: GearGeometry
    inertia: float | None = None
    position: float = 0.0

    @property
    def blank_inertia(self) -> float:
        """Inertia used in the model [kg m^2]."""
        return self.geometry.blank_inertia() if self.inertia is None else self.inertia


@dataclass(frozen=True)
class ShaftSpring:
    """Torsional spring-damper between two shafts (a flexible shaft section).

    Parameters
    ----------
    name, shaft_a, shaft_b : str
    stiffness : float
        [Nm/rad]
    damping : float
        [Nms/rad]
    """

    name: str
    shaft_a: str
    shaft_b: str
    stiffness: float
    damping: float = 0.0


@dataclass(frozen=True)
class GearMesh:
    """Contact between two gears with Cai-Hayashi time-varying stiffness.

    The contact force along the line of action is
    ``F = max(0, K_m(theta) delta + c d(delta)/dt)`` with
    ``delta = rb_driver theta_driver - rb_driven theta_driven - backlash``.

    Parameters
    ----------
    name : str
    driver, driven : str
        Gear names; the driver's mesh phase ``z theta`` sets the stiffness.
    damping_ratio : float
        Mesh damping ratio zeta [-]; ``c = 2 zeta sqrt(K_ave m_eq)``.
    damping_basis : {"gear_pair", "shafts"}
        Which inertias form the ``m_eq`` of the damping. ``"gear_pair"`` (default, the
        paper's reading): the two gear blanks alone, so ``zeta`` is the damping ratio of the
        one-degree-of-freedom gear pair and ``c`` does not change when shaft, generator or
        absorber inertias are added. ``"shafts"``: all inertia rigidly joined to each gear,
        so ``zeta`` is the ratio of the mesh mode of the whole drivetrain.
    contact_ratio : float, optional
        Overrides the contact ratio from geometry [-].
    basic_rack_factor : float, optional
        ISO 6336 C_B; by default from the gears' dedendum and pressure angle.
    theoretical_factor : float
        ISO 6336 C_M [-].
    blank_factor : float
        ISO 6336 C_R [-] (1 for solid blanks).
    backlash : float
        Gap along the line of action before the flanks touch [m].
    constant_stiffness : bool
        Use K_ave instead of K_m(theta) (analytic checks, ripple-free reference).
    """

    name: str
    driver: str
    driven: str
    damping_ratio: float
    contact_ratio: float | None = None
    basic_rack_factor: float | None = None
    theoretical_factor: float = 0.8
    blank_factor: float = 1.0
    backlash: float = 0.0
    constant_stiffness: bool = False
    damping_basis: str = "gear_pair"

    def __post_init__(self):
        if self.damping_basis not in DAMPING_BASES:
            raise ValueError(f"mesh {self.name!r}: damping_basis must be one of {DAMPING_BASES}, "
                             f"got {self.damping_basis!r}")


DAMPING_BASES = ("gear_pair", "shafts")
"""Readings of the mesh damping ratio, see :class:`GearMesh`."""


Element = (Inertia | Gear | ShaftSpring | GearMesh | SpeedSource | SpeedController | LoadTorque
           | MagneticSpring | ActiveRippleCancellation | TunedMassDamper | PlanetaryStage | Bearing)
_ELEMENTS_ON_SHAFT = (Inertia, Gear, SpeedSource, SpeedController, LoadTorque, MagneticSpring,
                      ActiveRippleCancellation, TunedMassDamper, Bearing)


def _shaft_fields(element) -> tuple:
    """The fields of an element that name shafts."""
    if isinstance(element, ShaftSpring):
        return ("shaft_a", "shaft_b")
    return ("shaft",) if isinstance(element, _ELEMENTS_ON_SHAFT) else ()


def _loop_field(element) -> str:
    """The field of a mesh, spring or stage that a locked loop is reported at."""
    if isinstance(element, PlanetaryStage):
        return "fixed"
    return "driven" if isinstance(element, GearMesh) else "shaft_b"


RATIO_TOLERANCE = 1e-9
"""Relative tolerance on the speed ratios around a loop of meshes and shaft springs [-]: the
paths of a loop must agree to rounding (ratios of tooth numbers), anything more locks the loop."""


_SENSE_WORDS = {True: "the same way as", False: "against"}
"""Whether a shaft turns as another (True) or against it, in words."""


class DrivetrainError(ValueError):
    """A drivetrain graph that cannot be simulated, at one field of one element.

    Attributes
    ----------
    index : int
        Position of the element at fault in ``Drivetrain.elements``.
    element
        That element.
    field : str
        Its field at fault (``"name"``, ``"shaft"``, ``"driven"``, ``"shaft_b"`` ...).
    value
        That field's value.
    problem : str
        What is wrong with it.
    """

    def __init__(self, index, element, field, problem):
        self.index, self.element, self.field, self.problem = index, element, field, problem
        self.value = getattr(element, field)
        super().__init__(f"{type(element).__name__} {element.name!r}: {field} = {self.value!r}: {problem}")

    def __reduce__(self):
        # rebuilt from its parts: Exception's own pickling would call __init__ with the message alone
        return type(self), (self.index, self.element, self.field, self.problem)


@dataclass(frozen=True)
class Drivetrain:
    """A graph of shafts (rigid inertia groups) and the elements between them.

    Parameters
    ----------
    name : str
    elements : tuple
        Any of the element classes of this module, each with a unique name.
    description : str

    Raises
    ------
    DrivetrainError
        For a name used twice, a mesh of anything but two gears on two shafts, a second mesh
        of the same two gears, an element on a shaft that carries no inertia, a shaft spring
        from a shaft to itself, or a loop of meshes and shaft springs whose speed ratios
        disagree (a shaft spring has ratio 1): such a loop locks, or winds its springs up
        without end. Its senses of rotation must agree too (an external mesh reverses the
        sense): the product of the signed ratios round every loop is 1.
    """

    name: str
    elements: tuple = ()
    description: str = ""
    _by_name: dict = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        by_name = {}
        for i, element in enumerate(self.elements):
            if element.name in by_name:
                raise DrivetrainError(i, element, "name", f"is used twice in drivetrain {self.name!r}")
            by_name[element.name] = element
        object.__setattr__(self, "_by_name", by_name)
        self._check_meshes()
        self._check_stages()
        shafts = set(self.shafts)
        for i, e in enumerate(self.elements):
            for name in _shaft_fields(e):
                if getattr(e, name) not in shafts:
                    raise DrivetrainError(i, e, name, "carries no inertia (no gear or inertia sits on it)")
            if isinstance(e, ShaftSpring) and e.shaft_a == e.shaft_b:
                raise DrivetrainError(i, e, "shaft_b", "a shaft spring joins two shafts, not a shaft to itself")
            if isinstance(e, Bearing) and e.problems():
                raise DrivetrainError(i, e, *e.problems())
        self.senses()  # walks every loop of meshes, springs and stages, and refuses one that cannot turn

    def _check_meshes(self):
        """Each mesh joins two gears on two shafts, and no two meshes the same two gears."""
        pairs = {}
        for i, mesh in enumerate(self.elements):
            if not isinstance(mesh, GearMesh):
                continue
            for name in ("driver", "driven"):
                if not isinstance(self._by_name.get(getattr(mesh, name)), Gear):
                    raise DrivetrainError(i, mesh, name, "is not a gear of the drivetrain")
            driver, driven = self[mesh.driver], self[mesh.driven]
            if driver is driven:
                raise DrivetrainError(i, mesh, "driven", "a gear cannot mesh with itself")
            if driver.shaft == driven.shaft:
                raise DrivetrainError(i, mesh, "driven", f"sits on the driver's shaft {driver.shaft!r}: "
                                      "a mesh joins two shafts")
            pair = frozenset((mesh.driver, mesh.driven))
            if pair in pairs:
                raise DrivetrainError(i, mesh, "driven", f"a second mesh of these two gears "
                                      f"(the first is {pairs[pair]!r})")
            pairs[pair] = mesh.name

    def _check_stages(self):
        """Each planetary stage is sound, and its planet shafts belong to it alone."""
        planets = {}
        for i, stage in enumerate(self.elements):
            if isinstance(stage, PlanetaryStage):
                problem = stage.problems() or stage.inertia_problem(self.shaft_inertia)
                if problem:
                    raise DrivetrainError(i, stage, *problem)
                planets.update((shaft, stage.name) for shaft in stage.planet_shafts)
        for i, e in enumerate(self.elements):
            fields = (tuple(f"{m}_shaft" for m in e.free_members) if isinstance(e, PlanetaryStage)
                      else _shaft_fields(e))
            for name in fields:
                if getattr(e, name) in planets:
                    raise DrivetrainError(i, e, name, f"is a planet shaft of stage {planets[getattr(e, name)]!r}")

    def _links(self) -> dict:
        """Shaft -> ``(other shaft, its speed over this shaft's, its sense over this shaft's, element index)``
        of every mesh, spring and stage.

        The speed ratio is of the coordinates, each positive in its own shaft's direction of rotation;
        the sense (+1 or -1) says whether the two turn the same way seen along their parallel axes.
        Every [[mesh]] is an external pair and reverses the sense; a shaft spring keeps it; a planetary
        stage's coordinates share one sense, their signed speeds (Willis) carrying its internal ring
        mesh, which keeps the sense, and its external sun mesh, which reverses it.
        """
        links = {s: [] for s in self.shafts}
        for i, e in enumerate(self.elements):
            if isinstance(e, GearMesh):
                a, b = self[e.driver], self[e.driven]
                ends, ratio, sense = (a.shaft, b.shaft), a.geometry.base_radius / b.geometry.base_radius, -1
            elif isinstance(e, ShaftSpring):
                ends, ratio, sense = (e.shaft_a, e.shaft_b), 1.0, 1
            elif isinstance(e, PlanetaryStage):
                # the stage has one degree of freedom: every coordinate linked to its reference member
                (reference, base), *others = e.speed_ratios().items()
                for other, speed in others:
                    links[reference].append((other, speed / base, 1, i))
                    links[other].append((reference, base / speed, 1, i))
                continue
            else:
                continue
            links[ends[0]].append((ends[1], ratio, sense, i))
            links[ends[1]].append((ends[0], 1.0 / ratio, sense, i))
        return links

    def senses(self) -> dict[str, int]:
        """Shaft -> its sense of rotation (+1 or -1) seen along the common direction of the parallel
        axes, the first shaft of each connected part turning +1: a [[mesh]] (an external pair) reverses
        it, a shaft spring keeps it, a planetary stage's coordinates share one (the sense of the stage axis).

        Example
        -------
        >>> from pbmva_exudyn.drivetrain.files.model_file import load_model
        >>> load_model("models/wind_turbine.toml").drivetrain.senses()
        {'fast': 1, 'slow': -1}
        """
        links, senses = self._links(), {}
        for shaft in self.shafts:
            if shaft not in senses:
                senses.update(self._ratios_from(shaft, links)[1])
        return senses

    def _ratios_from(self, reference: str, links: dict) -> tuple[dict, dict]:
        """Speed over ``reference``'s, and sense of rotation, of every shaft connected to it, each link
        checked against the others.

        A loop closes only if the product of its signed ratios is 1: the sizes of the speed ratios
        agree one way round and the other, and so do the senses of rotation (three external gears in
        a triangle have ratios that agree and cannot turn). A loop that turns is refused too where a
        stage's member turning against its sun (a star stage's ring) closes it through meshes: the
        mesh law and the stage count that shaft's angle in opposite senses.
        """
        close = functools.partial(math.isclose, rel_tol=RATIO_TOLERANCE)
        ratios, senses, todo = {reference: 1.0}, {reference: 1}, [reference]
        while todo:
            shaft = todo.pop()
            for other, ratio, sense, i in links[shaft]:
                speed, turn = ratios[shaft] * ratio, senses[shaft] * sense
                if other not in ratios:
                    ratios[other], senses[other] = speed, turn
                    todo.append(other)
                    continue
                known = ratios[other]
                if close(known, speed) and senses[other] == turn:
                    continue
                element = self.elements[i]
                field = _loop_field(element)
                if not close(abs(known), abs(speed)):
                    raise DrivetrainError(
                        i, element, field,
                        f"closes a loop of meshes and shaft springs whose speed ratios disagree: shaft {other!r} "
                        f"turns at {known:.6g} times the speed of {reference!r} one way round and at "
                        f"{speed:.6g} the other (its meshes lock, its springs wind up)")
                # the speeds as they turn, each coordinate's ratio in the sense it counts
                physical, new = senses[other] * known, turn * speed
                if close(physical, new):
                    raise DrivetrainError(
                        i, element, field,
                        f"closes a loop that turns, but not in this model: shaft {other!r} turns at {physical:.6g} "
                        f"times the speed of {reference!r} either way round, yet a planetary stage counts its angle in "
                        "the sense of the stage axis and the meshes in the opposite one (a mesh takes the angles of "
                        "its two gears in opposite senses, a stage all its angles in one)")
                raise DrivetrainError(
                    i, element, field,
                    f"closes a loop of meshes and shaft springs whose senses of rotation disagree: shaft {other!r} "
                    f"turns {_SENSE_WORDS[physical > 0]} {reference!r} one way round and {_SENSE_WORDS[new > 0]} it "
                    "the other (the product of the signed speed ratios round the loop is -1: its gears cannot turn)")
        return ratios, senses

    def __getitem__(self, name: str):
        return self._by_name[name]

    def of_type(self, *types) -> list:
        """Elements of the given classes, in model order."""
        return [e for e in self.elements if isinstance(e, types)]

    @property
    def shafts(self) -> list[str]:
        """Shaft names in order of first appearance (a planetary stage's members, then its planets)."""
        names = []
        for e in self.elements:
            if isinstance(e, (Inertia, Gear)):
                names.append(e.shaft)
            elif isinstance(e, PlanetaryStage):
                names.extend(e.coordinates)
        return list(dict.fromkeys(names))

    def shaft_inertia(self, shaft: str, include_absorbers: bool = True) -> float:
        """Inertia rigidly joined to a shaft [kg m^2] (gear blanks, inertias, spring rotors)."""
        total = sum(e.inertia for e in self.of_type(Inertia) if e.shaft == shaft)
        total += sum(g.blank_inertia for g in self.of_type(Gear) if g.shaft == shaft)
        total += sum(stage.inertia_on(shaft) for stage in self.of_type(PlanetaryStage))
        if include_absorbers:
            total += sum(s.rotor_inertia for s in self.of_type(MagneticSpring) if s.shaft == shaft)
        return total

    def speed_ratios(self, reference: str) -> dict[str, float]:
        """Speed of every shaft over the speed of ``reference`` [-], from the gear graph.

        Raises
        ------
        ValueError
            If a shaft is not connected to ``reference`` by meshes or shaft springs.
        """
        ratios, _ = self._ratios_from(reference, self._links())
        missing = [s for s in self.shafts if s not in ratios]
        if missing:
            raise ValueError(f"drivetrain {self.name!r}: shafts {missing} are not connected to {reference!r}")
        return ratios

    def reflected_inertia(self, reference: str, include_absorbers: bool = True) -> float:
        """Total inertia seen at ``reference`` through the speed ratios [kg m^2]."""
        ratios = self.speed_ratios(reference)
        total = sum(self.shaft_inertia(s, include_absorbers) * r**2 for s, r in ratios.items())
        total += sum(t.inertia * ratios[t.shaft] ** 2 for t in self.of_type(TunedMassDamper))
        return total

    def with_constant_stiffness(self) -> Drivetrain:
        """A copy whose meshes and planetary stages all use K_ave (no ripple)."""
        return dataclasses.replace(self, elements=tuple(
            dataclasses.replace(e, constant_stiffness=True) if isinstance(e, (GearMesh, PlanetaryStage)) else e
            for e in self.elements))

    def replace(self, *, add=(), remove_types=(), **changes) -> Drivetrain:
        """A copy with elements added, elements of some classes removed, or fields changed."""
        kept = tuple(e for e in self.elements if not isinstance(e, tuple(remove_types)))
        return dataclasses.replace(self, elements=kept + tuple(add), **changes)

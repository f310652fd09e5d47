"""Drivetrain elements and the :class:`Drivetrain` graph that holds them.

Everything here is a plain, frozen dataclass in SI units: no exudyn inside. A shaft is a
name; every element that names the same shaft is joined rigidly to it, so a shaft is one
rotational degree of freedom. A flexible shaft is two shafts joined by a
:class:`ShaftSpring`. Angles are positive in each shaft's own direction of rotation.

Example
-------
>>> from pbmva_exudyn.geometry import GearGeometry
>>> pinion = Gear("pinion", "fast", GearGeometry(teeth=25, module=0.008, face_width=0.02))
>>> wheel = Gear("wheel", "slow", GearGeometry(teeth=120, module=0.008, face_width=0.02))
>>> dt = Drivetrain("pair", (pinion, wheel, GearMesh("mesh", "pinion", "wheel", 0.707),
...                          Inertia("generator", "fast", 1.0), Inertia("rotor", "slow", 85.0)))
>>> round(dt.shaft_inertia("slow"), 2)
97.84
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from .geometry import GearGeometry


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
    """

    name: str
    shaft: str
    geometry: GearGeometry
    inertia: float | None = None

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


@dataclass(frozen=True)
class SpeedProfile:
    """Piecewise-linear speed against time, held constant after the last point.

    Parameters
    ----------
    times : tuple of float
        Increasing times [s], starting at 0.
    speeds : tuple of float
        Speeds at those times [rad/s].
    """

    times: tuple[float, ...]
    speeds: tuple[float, ...]

    def __post_init__(self):
        if len(self.times) != len(self.speeds) or len(self.times) < 1:
            raise ValueError("speed profile needs as many speeds as times, at least one")
        if self.times[0] != 0.0 or np.any(np.diff(self.times) <= 0):
            raise ValueError(f"speed profile times must start at 0 and increase, got {self.times}")

    @classmethod
    def constant(cls, speed: float) -> SpeedProfile:
        """A constant speed [rad/s]."""
        return cls((0.0,), (float(speed),))

    @classmethod
    def ramp(cls, end_speed: float, ramp_time: float, start_speed: float = 0.0) -> SpeedProfile:
        """A linear ramp from ``start_speed`` to ``end_speed`` [rad/s] in ``ramp_time`` [s]."""
        return cls((0.0, float(ramp_time)), (float(start_speed), float(end_speed)))

    def speed(self, t):
        """Speed at time ``t`` [rad/s]."""
        return np.interp(t, self.times, self.speeds)

    def angle(self, t):
        """Angle turned since t = 0 [rad] (exact integral of the piecewise-linear speed)."""
        t = np.asarray(t, dtype=float)
        times = np.asarray(self.times + (math.inf,))
        speeds = np.asarray(self.speeds + (self.speeds[-1],))
        total = np.zeros_like(t)
        for i in range(len(self.times)):
            t0, t1 = times[i], times[i + 1]
            tau = np.clip(t, t0, t1) - t0
            slope = 0.0 if math.isinf(t1) else (speeds[i + 1] - speeds[i]) / (t1 - t0)
            total = total + speeds[i] * tau + 0.5 * slope * tau**2
        return total

    @property
    def max_speed(self) -> float:
        """Highest speed of the profile [rad/s]."""
        return float(max(self.speeds))


@dataclass(frozen=True)
class SpeedSource:
    """Ideal speed source: the shaft angle follows the profile exactly (paper Fig. 4)."""

    name: str
    shaft: str
    profile: SpeedProfile


@dataclass(frozen=True)
class SpeedController:
    """PI speed-controlled motor-generator on a shaft (paper Fig. 7).

    Torque ``T = T0 + K_p (w_ref - w) + K_i int (w_ref - w) dt``. The gains come from a
    target closed-loop bandwidth on the inertia reflected to the shaft unless given:
    ``K_i = J w_c^2``, ``K_p = 2 zeta_c J w_c``. The drive has no torque limit in this model,
    so the integrator cannot wind up and no anti-windup is needed.

    Parameters
    ----------
    name, shaft : str
    profile : SpeedProfile
        Reference speed [rad/s].
    bandwidth : float
        Closed-loop bandwidth f_c [Hz]; keep it far below the mesh frequency (a stiff
        controller acts as a damper and hides the ripple).
    damping_ratio : float
        Closed-loop damping ratio [-].
    kp, ki : float, optional
        Explicit gains [Nms/rad], [Nm/rad]; override the bandwidth.
    """

    name: str
    shaft: str
    profile: SpeedProfile
    bandwidth: float = 2.0
    damping_ratio: float = 1.0
    kp: float | None = None
    ki: float | None = None

    def gains(self, reflected_inertia: float) -> tuple[float, float]:
        """``(K_p, K_i)`` for the inertia reflected to the shaft [kg m^2]."""
        w_c = 2.0 * math.pi * self.bandwidth
        kp = 2.0 * self.damping_ratio * reflected_inertia * w_c if self.kp is None else self.kp
        ki = reflected_inertia * w_c**2 if self.ki is None else self.ki
        return kp, ki

    def torque(self, t, theta, omega, gains, preload=0.0, angle0=0.0, reference=None):
        """Motor torque [Nm] at time ``t``, shaft angle ``theta`` [rad] and speed ``omega`` [rad/s].

        The integral of the speed error is the reference angle ``angle0 + int w_ref dt``
        minus the shaft angle, so the controller needs no state of its own. ``reference``
        is ``(angle(t), speed(t))`` of the profile; by default the profile's numpy methods
        (the builder passes symbolic ones).
        """
        angle, speed = reference or (self.profile.angle, self.profile.speed)
        kp, ki = gains
        return preload + ki * (angle0 + angle(t) - theta) + kp * (speed(t) - omega)


@dataclass(frozen=True)
class LoadTorque:
    """Load (reaction) torque opposing the rotation of a shaft.

    Parameters
    ----------
    name, shaft : str
    torque : float
        Constant torque [Nm], positive when it brakes the shaft.
    times, torques : tuple of float, optional
        A piecewise-linear torque against time [s], [Nm] that replaces the constant.
    """

    name: str
    shaft: str
    torque: float
    times: tuple[float, ...] = ()
    torques: tuple[float, ...] = ()

    def at(self, t):
        """Torque at time ``t`` [Nm]."""
        if not self.times:
            return np.full_like(np.asarray(t, dtype=float), self.torque)
        return np.interp(t, self.times, self.torques)


@dataclass(frozen=True)
class MagneticSpring:
    """One magnetic spring of a PBMVA: torque ``A sin(n theta + phi)`` on its shaft.

    Parameters
    ----------
    name, shaft : str
    amplitude : float
        A [Nm].
    pole_pairs : int
        n, the order it acts on per revolution of its shaft [-].
    phase : float
        phi [rad].
    rotor_inertia : float
        Inertia its rotor adds to the shaft [kg m^2] (paper eq. 11 sizes it).
    """

    name: str
    shaft: str
    amplitude: float
    pole_pairs: int
    phase: float
    rotor_inertia: float = 0.0

    def torque(self, theta):
        """Torque at the shaft angle ``theta`` [Nm]."""
        return self.amplitude * np.sin(self.pole_pairs * np.asarray(theta) + self.phase)


@dataclass(frozen=True)
class ActiveRippleCancellation:
    """Low-speed active torque ripple suppression by a motor-generator (paper Fig. 9c).

    The drive adds ``g(w) sum_n h_n(w) B_n sin(n theta + psi_n)`` to its torque. ``g`` is 1 up
    to ``fade_start`` times the crossover speed and falls linearly to 0 at the crossover:
    above it the passive PBMVA acts alone. ``h_n`` is 1 while the order's frequency
    ``n w / 2 pi`` is below the drive's torque bandwidth and falls linearly to 0 at 1.1
    times it (a hard cut-off would switch the torque on and off at one speed and chatter).

    Parameters
    ----------
    name, shaft : str
    orders : tuple of int
    amplitudes : tuple of float
        B_n [Nm].
    phases : tuple of float
        psi_n [rad].
    crossover_speed : float
        Shaft speed above which the drive stops cancelling [rad/s].
    torque_bandwidth : float
        Highest torque frequency the drive produces in full [Hz].
    fade_start : float
        Start of the fade as a fraction of the crossover speed [-].
    """

    name: str
    shaft: str
    orders: tuple
    amplitudes: tuple
    phases: tuple
    crossover_speed: float
    torque_bandwidth: float = 500.0
    fade_start: float = 0.8

    def gain(self, speed, clip=None):
        """g(w) [-]; ``clip`` limits to [0, 1] (numpy by default, the builder passes a symbolic one)."""
        clip = clip or _clip01
        w0, w1 = self.fade_start * self.crossover_speed, self.crossover_speed
        return clip((w1 - speed) / (w1 - w0))

    def torque(self, theta, speed, sin=np.sin, clip=None):
        """Torque the drive adds at angle ``theta`` [rad] and speed ``speed`` [rad/s] [Nm]."""
        clip = clip or _clip01
        total = 0.0
        for n, b, psi in zip(self.orders, self.amplitudes, self.phases):
            limit = 2 * math.pi * self.torque_bandwidth / n
            within = clip((1.1 * limit - speed) / (0.1 * limit))
            total = total + within * b * sin(n * theta + psi)
        return self.gain(speed, clip) * total


def _clip01(x):
    return np.clip(x, 0.0, 1.0)


@dataclass(frozen=True)
class TunedMassDamper:
    """Torsional TMD: an inertia tied to a shaft by a spring and a damper."""

    name: str
    shaft: str
    inertia: float
    stiffness: float
    damping: float


Element = (Inertia | Gear | ShaftSpring | GearMesh | SpeedSource | SpeedController | LoadTorque
           | MagneticSpring | ActiveRippleCancellation | TunedMassDamper)
_ELEMENTS_ON_SHAFT = (Inertia, Gear, SpeedSource, SpeedController, LoadTorque, MagneticSpring,
                      ActiveRippleCancellation, TunedMassDamper)


@dataclass(frozen=True)
class Drivetrain:
    """A graph of shafts (rigid inertia groups) and the elements between them.

    Parameters
    ----------
    name : str
    elements : tuple
        Any of the element classes of this module, each with a unique name.
    description : str
    """

    name: str
    elements: tuple = ()
    description: str = ""
    _by_name: dict = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        by_name = {}
        for element in self.elements:
            if element.name in by_name:
                raise ValueError(f"drivetrain {self.name!r}: element name {element.name!r} is used twice")
            by_name[element.name] = element
        object.__setattr__(self, "_by_name", by_name)
        for mesh in self.of_type(GearMesh):
            for gear in (mesh.driver, mesh.driven):
                if not isinstance(by_name.get(gear), Gear):
                    raise ValueError(f"mesh {mesh.name!r}: {gear!r} is not a gear of the drivetrain")
        shafts = set(self.shafts)
        for e in self.of_type(*_ELEMENTS_ON_SHAFT):
            if e.shaft not in shafts:
                raise ValueError(f"{type(e).__name__} {e.name!r}: shaft {e.shaft!r} carries no inertia")
        for spring in self.of_type(ShaftSpring):
            for shaft in (spring.shaft_a, spring.shaft_b):
                if shaft not in shafts:
                    raise ValueError(f"shaft spring {spring.name!r}: shaft {shaft!r} carries no inertia")

    def __getitem__(self, name: str):
        return self._by_name[name]

    def of_type(self, *types) -> list:
        """Elements of the given classes, in model order."""
        return [e for e in self.elements if isinstance(e, types)]

    @property
    def shafts(self) -> list[str]:
        """Shaft names in order of first appearance."""
        names = [e.shaft for e in self.elements if isinstance(e, (Inertia, Gear))]
        return list(dict.fromkeys(names))

    def shaft_inertia(self, shaft: str, include_absorbers: bool = True) -> float:
        """Inertia rigidly joined to a shaft [kg m^2] (gear blanks, inertias, spring rotors)."""
        total = sum(e.inertia for e in self.of_type(Inertia) if e.shaft == shaft)
        total += sum(g.blank_inertia for g in self.of_type(Gear) if g.shaft == shaft)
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
        links = {s: [] for s in self.shafts}
        for mesh in self.of_type(GearMesh):
            a, b = self[mesh.driver], self[mesh.driven]
            ratio = a.geometry.base_radius / b.geometry.base_radius
            links[a.shaft].append((b.shaft, ratio))
            links[b.shaft].append((a.shaft, 1.0 / ratio))
        for spring in self.of_type(ShaftSpring):
            links[spring.shaft_a].append((spring.shaft_b, 1.0))
            links[spring.shaft_b].append((spring.shaft_a, 1.0))
        ratios, todo = {reference: 1.0}, [reference]
        while todo:
            shaft = todo.pop()
            for other, ratio in links[shaft]:
                if other not in ratios:
                    ratios[other] = ratios[shaft] * ratio
                    todo.append(other)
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
        """A copy whose meshes all use K_ave (no ripple)."""
        meshes = [dataclasses.replace(m, constant_stiffness=True) for m in self.of_type(GearMesh)]
        return self.replace(add=meshes, remove_types=(GearMesh,))

    def replace(self, *, add=(), remove_types=(), **changes) -> Drivetrain:
        """A copy with elements added, elements of some classes removed, or fields changed."""
        kept = tuple(e for e in self.elements if not isinstance(e, tuple(remove_types)))
        return dataclasses.replace(self, elements=kept + tuple(add), **changes)

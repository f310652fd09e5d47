"""A 1D sizing model of a magnetic spring that is dimensionally sound, and the space it must fit.

The paper sizes a spring by the energy it swings: ``V = 2 A_n / (n E_max)`` of NdFeB, shared
equally between rotor and stator (paper sec. 3, below eq. 10). Eq. 11 as printed,
``J = rho V^(4/3) / (2.93 k_AR^(1/3))``, has the units kg m, not kg m^2. Its constant is
``2.93 = 2 pi^(1/3)``: it is ``rho V r_c / 2`` with ``r_c = (V / (pi k_AR))^(1/3)`` the radius of a
solid cylinder of the whole volume and length ``k_AR r_c``, i.e. that cylinder's inertia
``m r_c^2 / 2`` one radius short. The printed form is kept as the variant ``"paper"``
(:func:`~pbmva_exudyn.absorbers.magnets.magnetic_spring.rotor_inertia`), used to reproduce Table 3.

The geometry assumed here (variant ``"ring"``, the default), a radial-flux surface-magnet spring
as magnetic couplings and gears are built (inner rotor, outer stator, one air gap):

- air-gap radius ``r``, axial length ``L = k_AR r`` (the paper's aspect ratio);
- rotor magnets: an annulus from ``r - t_m`` to ``r``, radial thickness ``t_m = k_t r``;
- stator magnets: the annulus from ``r`` to ``r_s`` of the same volume, ``V / 2`` each, so
  ``r_s = r sqrt(1 + k_t (2 - k_t))``; the mechanical air gap is left out (1D model);
- back-iron rings of steel, thickness ``t_b = k_b t_m``, under the rotor magnets and over the
  stator magnets (the flux return a surface-magnet ring needs);
- from ``V / 2 = pi k_AR r^3 k_t (2 - k_t)``: ``r = (V / (2 pi k_AR k_t (2 - k_t)))^(1/3)``;
- outer radius ``r_s + t_b``; the rotor inertia is that of the rotor magnet annulus and its
  back iron, ``pi L / 2 (rho_m (r^4 - r_i^4) + rho_fe (r_i^4 - (r_i - t_b)^4))``, ``r_i = r - t_m``
  (the hub that carries them is the shaft's own inertia);
- on a shaft of radius ``r_bore`` (``bore_radius``) the rotor iron must clear it:
  ``r >= r_bore / (1 - k_t (1 + k_b))``. A spring whose free radius is smaller keeps that radius
  and ``L = k_AR r``, and takes thinner magnets, ``t_m = r - sqrt(r^2 - V / (2 pi L))``: an
  industrial high-speed shaft (333 mm on the NREL 5 MW gearbox) makes a large thin ring.

``k_t = 0.1`` and ``k_b = 1`` are this project's choice (the paper gives no cross-section): a
magnet a tenth of the air-gap radius thick is in the range of published surface-magnet couplings
and gears, and a back iron as thick as the magnet carries the flux of a pole pitch
``pi r / n`` below ``t_m`` for ``n >= 32``; fewer poles need more iron, more inertia.

Example
-------
>>> size = size_spring(1237.0, 25)
>>> round(size.air_gap_radius * 1e3, 2), round(size.magnet_mass, 3), round(size.rotor_inertia, 5)
(58.99, 1.85, 0.00509)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

NDFEB_DENSITY = 7550.0
"""Density of NdFeB magnets [kg/m^3] (paper, below eq. 11)."""

MAX_ENERGY_DENSITY = 403.8e3
"""Maximum realistic energy density of a magnetic spring, ``E_max`` [J/m^3] (paper eq. 11)."""

STEEL_DENSITY = 7850.0
"""Density of the electrical-steel back iron [kg/m^3]."""

DEFAULT_ASPECT_RATIO = 1.0
"""Axial length over air-gap radius, ``k_AR`` [-].

The paper uses a fixed aspect ratio in eq. 11 but does not print its value; 1.0 is this
project's choice. The printed ``J_n`` scales as ``k_AR^(-1/3)``, the ring's as ``k_AR^(-2/3)``.
"""

INERTIA_MODELS = ("ring", "paper")
"""Rotor-inertia variants: the stated ring geometry, or eq. 11 as printed (module docstring)."""


def check_amplitude(amplitude):
    amplitude = np.asarray(amplitude, dtype=float)
    if not np.all(np.isfinite(amplitude)) or np.any(amplitude < 0):
        raise ValueError(f"amplitude must be finite and >= 0 [Nm], got {amplitude!r}")
    return amplitude


def check_pole_pairs(pole_pairs):
    # Integral floats are accepted because optimizers hand over floats.
    pole_pairs = np.asarray(pole_pairs, dtype=float)
    if (
        not np.all(np.isfinite(pole_pairs))
        or np.any(pole_pairs < 1)
        or np.any(pole_pairs != np.round(pole_pairs))
    ):
        raise ValueError(f"pole_pairs must be a positive integer, got {pole_pairs!r}")
    return pole_pairs


def check_positive(name, value):
    value = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(value)) or np.any(value <= 0):
        raise ValueError(f"{name} must be finite and > 0, got {value!r}")
    return value


def magnet_volume(amplitude, pole_pairs, energy_density=MAX_ENERGY_DENSITY):
    """Magnet volume of a spring, rotor and stator together: ``V = 2 A_n / (n E_max)`` [m^3].

    Example
    -------
    >>> round(magnet_volume(1237.0, 25) * 1e6, 2)
    245.07
    """
    amplitude, pole_pairs = check_amplitude(amplitude), check_pole_pairs(pole_pairs)
    volume = 2.0 * amplitude / (pole_pairs * check_positive("energy_density", energy_density))
    return float(volume) if np.ndim(volume) == 0 else volume


@dataclass(frozen=True)
class MagnetGeometry:
    """The cross-section of a spring (module docstring) and its materials.

    Parameters
    ----------
    inertia_model : {"ring", "paper"}
        The rotor inertia of the ring geometry, or of eq. 11 as printed.
    thickness_ratio : float
        ``k_t = t_m / r``, radial magnet thickness over air-gap radius [-], in (0, 1).
    back_iron_ratio : float
        ``k_b = t_b / t_m`` [-], >= 0, with ``k_t (1 + k_b) < 1`` (the rotor iron ends above the axis).
    density, energy_density, iron_density : float
        ``rho`` [kg/m^3], ``E_max`` [J/m^3] and ``rho_fe`` [kg/m^3].
    bore_radius : float
        Radius of the shaft the rotor sits on [m], >= 0 (0: no bore).
    """

    inertia_model: str = "ring"
    thickness_ratio: float = 0.1
    back_iron_ratio: float = 1.0
    density: float = NDFEB_DENSITY
    energy_density: float = MAX_ENERGY_DENSITY
    iron_density: float = STEEL_DENSITY
    bore_radius: float = 0.0

    def __post_init__(self):
        if self.inertia_model not in INERTIA_MODELS:
            raise ValueError(f"inertia_model must be one of {INERTIA_MODELS}, got {self.inertia_model!r}")
        for name in ("thickness_ratio", "density", "energy_density", "iron_density"):
            check_positive(name, getattr(self, name))
        if not (math.isfinite(self.bore_radius) and self.bore_radius >= 0):
            raise ValueError(f"bore_radius must be finite and >= 0 [m], got {self.bore_radius!r}")
        if not (math.isfinite(self.back_iron_ratio) and self.back_iron_ratio >= 0):
            raise ValueError(f"back_iron_ratio must be finite and >= 0, got {self.back_iron_ratio!r}")
        if self.thickness_ratio * (1.0 + self.back_iron_ratio) >= 1.0:
            raise ValueError(f"thickness_ratio * (1 + back_iron_ratio) = "
                             f"{self.thickness_ratio * (1 + self.back_iron_ratio):g} must be < 1: the rotor's "
                             "magnet and back iron would reach past the axis")

    @property
    def stator_radius_ratio(self) -> float:
        """``r_s / r`` of the stator magnet ring of volume ``V / 2`` [-]."""
        k = self.thickness_ratio
        return math.sqrt(1.0 + k * (2.0 - k))

    @property
    def outer_radius_ratio(self) -> float:
        """Outer radius over air-gap radius, ``r_s / r + k_b k_t`` [-]."""
        return self.stator_radius_ratio + self.back_iron_ratio * self.thickness_ratio

    def air_gap_radius(self, volume, aspect_ratio=DEFAULT_ASPECT_RATIO) -> float:
        """Air-gap radius ``r`` of a spring of magnet volume ``V`` [m^3] [m]: the free one, or the
        smallest that clears the bore (0 for no magnet)."""
        k = self.thickness_ratio
        free = float(np.cbrt(volume / (2.0 * math.pi * aspect_ratio * k * (2.0 - k))))
        return max(free, self.bore_radius / (1.0 - k * (1.0 + self.back_iron_ratio))) if volume > 0 else 0.0

    def volume_of_radius(self, radius, aspect_ratio=DEFAULT_ASPECT_RATIO) -> float:
        """Magnet volume of the spring of air-gap radius ``radius`` [m] [m^3] (the inverse)."""
        k = self.thickness_ratio
        return 2.0 * math.pi * aspect_ratio * k * (2.0 - k) * radius**3

    def to_dict(self) -> dict:
        """The JSON form."""
        return {"inertia_model": self.inertia_model, "thickness_ratio": self.thickness_ratio,
                "back_iron_ratio": self.back_iron_ratio, "magnet_density_kg_m3": self.density,
                "energy_density_J_m3": self.energy_density, "iron_density_kg_m3": self.iron_density,
                "bore_radius_m": self.bore_radius}

    @classmethod
    def from_dict(cls, data: dict) -> MagnetGeometry:
        """The inverse of :meth:`to_dict` (missing keys take the defaults)."""
        keys = {"inertia_model": "inertia_model", "thickness_ratio": "thickness_ratio",
                "back_iron_ratio": "back_iron_ratio", "magnet_density_kg_m3": "density",
                "energy_density_J_m3": "energy_density", "iron_density_kg_m3": "iron_density",
                "bore_radius_m": "bore_radius"}
        return cls(**{field: data[key] for key, field in keys.items() if key in data})


PAPER_GEOMETRY = MagnetGeometry("paper")
"""The sizes of the ring geometry with the rotor inertia of eq. 11 as printed."""


@dataclass(frozen=True)
class SpringSize:
    """The sizes of one spring (module docstring); lengths [m], volume [m^3], masses [kg], inertia [kg m^2].

    ``rotor_inertia`` is the ring geometry's, whatever the variant a design simulates.
    """

    magnet_volume: float
    magnet_mass: float
    air_gap_radius: float
    axial_length: float
    magnet_thickness: float
    outer_radius: float
    rotor_inertia: float

    def to_dict(self) -> dict:
        return {"magnet_volume_m3": self.magnet_volume, "magnet_mass_kg": self.magnet_mass,
                "air_gap_radius_m": self.air_gap_radius, "axial_length_m": self.axial_length,
                "magnet_thickness_m": self.magnet_thickness, "outer_radius_m": self.outer_radius,
                "ring_rotor_inertia_kg_m2": self.rotor_inertia}


def size_spring(amplitude, pole_pairs, aspect_ratio=DEFAULT_ASPECT_RATIO,
                geometry: MagnetGeometry = MagnetGeometry()) -> SpringSize:
    """The sizes of a spring of amplitude ``A_n`` [Nm] and ``n`` pole pairs (module docstring).

    Example
    -------
    >>> s = size_spring(1237.0, 25, aspect_ratio=2.0)
    >>> round(s.axial_length / s.air_gap_radius, 12)
    2.0
    """
    check_positive("aspect_ratio", aspect_ratio)
    volume = magnet_volume(amplitude, pole_pairs, geometry.energy_density)
    r = geometry.air_gap_radius(volume, aspect_ratio)
    length = aspect_ratio * r
    # each ring holds V / 2: at the free radius t_m = k_t r, on a bore a thinner magnet
    half = volume / (2.0 * math.pi * length) if length > 0 else 0.0
    t_m = r - math.sqrt(max(r**2 - half, 0.0))
    r_i = r - t_m
    t_b = geometry.back_iron_ratio * t_m
    r_b = r_i - t_b
    inertia = math.pi * length / 2.0 * (geometry.density * (r**4 - r_i**4) + geometry.iron_density * (r_i**4 - r_b**4))
    return SpringSize(volume, geometry.density * volume, r, length, t_m, math.sqrt(r**2 + half) + t_b, inertia)


@dataclass(frozen=True)
class Envelope:
    """The space on the absorber shaft: a largest outer radius, and an axial length for all springs.

    Parameters
    ----------
    radius : float, optional
        Largest outer radius of a spring [m]; None: no limit.
    length : float, optional
        Axial length available for every spring of a design together [m]; None: no limit.
    """

    radius: float | None = None
    length: float | None = None

    def fits(self, orders, amplitudes, aspect_ratio=DEFAULT_ASPECT_RATIO,
             geometry: MagnetGeometry = MagnetGeometry(), rel: float = 1e-9) -> bool:
        """Whether springs of these amplitudes [Nm] fit: every outer radius and their total length."""
        sizes = [size_spring(a, n, aspect_ratio, geometry) for n, a in zip(orders, amplitudes) if a > 0]
        radius_ok = self.radius is None or all(s.outer_radius <= self.radius * (1 + rel) for s in sizes)
        return radius_ok and (self.length is None or sum(s.axial_length for s in sizes) <= self.length * (1 + rel))

    def _largest(self, fits, high: float) -> float:
        """The largest ``x`` in ``[0, high]`` with ``fits(x)``, for a ``fits`` true below a bound (bisection)."""
        if fits(high):
            return high
        low = 0.0
        for _ in range(80):  # to 1e-24 of high: below any tolerance the amplitudes need
            mid = 0.5 * (low + high)
            low, high = (mid, high) if fits(mid) else (low, mid)
        return low

    def max_amplitude(self, pole_pairs, aspect_ratio=DEFAULT_ASPECT_RATIO,
                      geometry: MagnetGeometry = MagnetGeometry()) -> float:
        """Largest amplitude of one spring of ``n`` pole pairs that fits alone [Nm] (inf without limits;
        0 when no spring fits, e.g. a bore that needs more length than there is).

        The energy a spring can swing grows with its volume, so the envelope sets ``A_max = n E_max
        V_max / 2``: at the free radius ``V ~ r^3``, and higher orders fit more torque in the same space.

        Example
        -------
        >>> e = Envelope(radius=0.1)
        >>> round(e.max_amplitude(50) / e.max_amplitude(25), 9)
        2.0
        """
        if self.radius is None and self.length is None:
            return math.inf
        # no spring is larger than the envelope's largest dimension in every direction
        largest = max(d for d in (self.radius, self.length) if d is not None)
        bound = float(pole_pairs) * geometry.energy_density * 4.0 * largest**3
        return self._largest(lambda a: self.fits((pole_pairs,), (a,), aspect_ratio, geometry), bound)

    def fit(self, orders, amplitudes, aspect_ratio=DEFAULT_ASPECT_RATIO,
            geometry: MagnetGeometry = MagnetGeometry()) -> tuple:
        """The amplitudes [Nm] moved inside the envelope: each cut to its own limit, then all scaled by
        one factor until their lengths share the length.

        Example
        -------
        >>> e = Envelope(length=0.1)
        >>> fitted = e.fit((25, 50), (2000.0, 2000.0))
        >>> round(sum(size_spring(a, n).axial_length for n, a in zip((25, 50), fitted)), 9)
        0.1
        """
        cut = [min(float(a), self.max_amplitude(n, aspect_ratio, geometry)) for n, a in zip(orders, amplitudes)]
        if self.length is None or self.fits(orders, cut, aspect_ratio, geometry):
            return tuple(cut)
        factor = self._largest(lambda f: self.fits(orders, [f * a for a in cut], aspect_ratio, geometry), 1.0)
        return tuple(factor * a for a in cut)

    def active(self, orders, amplitudes, aspect_ratio=DEFAULT_ASPECT_RATIO,
               geometry: MagnetGeometry = MagnetGeometry(), rel: float = 1e-6) -> str:
        """Which limit a design touches: ``"radius"``, ``"length"``, ``"radius+length"`` or ``"none"``."""
        sizes = [size_spring(a, n, aspect_ratio, geometry) for n, a in zip(orders, amplitudes)]
        limits = []
        if self.radius is not None and any(s.outer_radius >= self.radius * (1 - rel) for s in sizes):
            limits.append("radius")
        if self.length is not None and sum(s.axial_length for s in sizes) >= self.length * (1 - rel):
            limits.append("length")
        return "+".join(limits) or "none"


def geometry_of(settings) -> MagnetGeometry:
    """The magnet geometry of a model file's ``[absorber]`` (an ``AbsorberSettings``)."""
    return MagnetGeometry(settings.inertia_model, settings.thickness_ratio, settings.back_iron_ratio,
                          bore_radius=settings.bore_radius)


def envelope_of(settings) -> Envelope:
    """The envelope of a model file's ``[absorber]`` (an ``AbsorberSettings``)."""
    return Envelope(settings.envelope_radius, settings.envelope_length)

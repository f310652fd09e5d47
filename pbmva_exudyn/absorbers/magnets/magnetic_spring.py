"""Magnetic springs of a phase bound magnetic vibration absorber (PBMVA).

One spring with ``n`` pole pairs puts the torque ``T = A sin(n theta + phi)`` on its
shaft (paper eq. 9, one term). Its size follows from the energy it must swing
(:mod:`~pbmva_exudyn.absorbers.magnets.geometry`), and its rotor inertia from that geometry
(variant ``"ring"``) or from the paper's eq. 11 as printed (variant ``"paper"``,
:func:`rotor_inertia`).
"""

from dataclasses import dataclass

import numpy as np

from .geometry import (DEFAULT_ASPECT_RATIO, MAX_ENERGY_DENSITY, NDFEB_DENSITY, MagnetGeometry, SpringSize,
                       check_amplitude as _check_amplitude, check_pole_pairs as _check_pole_pairs,
                       check_positive as _check_positive, size_spring)

__all__ = ["DEFAULT_ASPECT_RATIO", "MAX_ENERGY_DENSITY", "NDFEB_DENSITY", "MagneticSpringDesign", "energy_swing",
           "rotor_inertia", "spring_stiffness"]


def _scalar_or_array(value):
    return float(value) if np.ndim(value) == 0 else value


def energy_swing(amplitude, pole_pairs):
    """Energy a spring stores between its two extreme angles.

    The potential of ``A sin(n theta + phi)`` is ``(A / n) cos(n theta + phi)``, so the swing
    is ``2 A / n``; the paper sizes a magnetic spring by this energy.

    Parameters
    ----------
    amplitude : float or array_like
        Torque amplitude ``A_n`` [Nm], >= 0.
    pole_pairs : int or array_like
        Number of pole pairs ``n`` [-], a positive integer (the torque order per revolution).

    Returns
    -------
    float or numpy.ndarray
        Energy swing ``2 A_n / n`` [J].

    Examples
    --------
    >>> energy_swing(1237.0, 25)
    98.96
    """
    amplitude = _check_amplitude(amplitude)
    pole_pairs = _check_pole_pairs(pole_pairs)
    return _scalar_or_array(2.0 * amplitude / pole_pairs)


def spring_stiffness(amplitude, pole_pairs):
    """Peak torsional stiffness of a spring, ``max |dT/dtheta| = n A_n``.

    Parameters
    ----------
    amplitude : float or array_like
        Torque amplitude ``A_n`` [Nm], >= 0.
    pole_pairs : int or array_like
        Number of pole pairs ``n`` [-], a positive integer.

    Returns
    -------
    float or numpy.ndarray
        Peak stiffness [Nm/rad]; tiny next to a tuned mass damper's, which is why the
        spring cancels a phase-locked torque instead of resonating.

    Examples
    --------
    >>> spring_stiffness(1237.0, 25)
    30925.0
    """
    amplitude = _check_amplitude(amplitude)
    pole_pairs = _check_pole_pairs(pole_pairs)
    return _scalar_or_array(pole_pairs * amplitude)


def rotor_inertia(
    amplitude,
    pole_pairs,
    aspect_ratio=DEFAULT_ASPECT_RATIO,
    density=NDFEB_DENSITY,
    energy_density=MAX_ENERGY_DENSITY,
):
    """Rotor inertia of a magnetic spring from its energy swing, paper eq. 11 as printed (variant ``"paper"``).

    ``J_n = rho / (2.93 k_AR^(1/3)) * (2 A_n / (n E_max))^(4/3)``, with the magnet volume
    shared equally by rotor and stator. The inertia adds to the shaft it sits on. As printed
    the formula has the units kg m (:mod:`~pbmva_exudyn.absorbers.magnets.geometry` says why and
    gives the ring geometry's inertia); it is kept to reproduce the paper's Table 3.

    Parameters
    ----------
    amplitude : float or array_like
        Torque amplitude ``A_n`` [Nm], >= 0.
    pole_pairs : int or array_like
        Number of pole pairs ``n`` [-], a positive integer.
    aspect_ratio : float or array_like, optional
        ``k_AR``, axial length over air-gap radius [-], > 0.
    density : float, optional
        Magnet density ``rho`` [kg/m^3], > 0.
    energy_density : float, optional
        Maximum energy density ``E_max`` [J/m^3], > 0.

    Returns
    -------
    float or numpy.ndarray
        Rotor inertia ``J_n`` [kg m^2]; arrays broadcast.

    Examples
    --------
    >>> round(rotor_inertia(1237.0, 25), 6)
    0.039519
    """
    amplitude = _check_amplitude(amplitude)
    pole_pairs = _check_pole_pairs(pole_pairs)
    aspect_ratio = _check_positive("aspect_ratio", aspect_ratio)
    density = _check_positive("density", density)
    energy_density = _check_positive("energy_density", energy_density)
    inertia = (
        density
        / (2.93 * np.cbrt(aspect_ratio))
        * (2.0 * amplitude / (pole_pairs * energy_density)) ** (4.0 / 3.0)
    )
    return _scalar_or_array(inertia)


@dataclass(frozen=True)
class MagneticSpringDesign:
    """One magnetic spring, ``T(theta) = amplitude * sin(pole_pairs * theta + phase)``.

    Build it with :meth:`from_torque` so that the derived sizes are consistent.

    Attributes
    ----------
    amplitude : float
        Torque amplitude ``A_n`` [Nm].
    pole_pairs : int
        Number of pole pairs ``n`` [-].
    phase : float
        Stator orientation ``phi_n`` [rad].
    energy_swing : float
        ``2 A_n / n`` [J].
    stiffness : float
        Peak torsional stiffness ``n A_n`` [Nm/rad].
    rotor_inertia : float
        Rotor inertia of the geometry's variant [kg m^2]: the ring's, or eq. 11 as printed.
    size : SpringSize
        Magnet volume and mass, air-gap radius, axial length, magnet thickness, outer radius.

    Examples
    --------
    >>> spring = MagneticSpringDesign.from_torque(1237.0, 25, 3.718)
    >>> round(spring.rotor_inertia, 5), round(spring.size.air_gap_radius, 4)
    (0.00509, 0.059)
    >>> round(MagneticSpringDesign.from_torque(1237.0, 25, 3.718, geometry=MagnetGeometry("paper")).rotor_inertia, 4)
    0.0395
    """

    amplitude: float
    pole_pairs: int
    phase: float
    energy_swing: float
    stiffness: float
    rotor_inertia: float
    size: SpringSize | None = None

    @classmethod
    def from_torque(cls, amplitude, pole_pairs, phase, aspect_ratio=DEFAULT_ASPECT_RATIO,
                    geometry: MagnetGeometry = MagnetGeometry()):
        """Size a spring from the torque it must produce.

        Parameters
        ----------
        amplitude : float
            Torque amplitude ``A_n`` [Nm], >= 0.
        pole_pairs : int
            Number of pole pairs ``n`` [-], a positive integer.
        phase : float
            Phase ``phi_n`` [rad], finite.
        aspect_ratio : float, optional
            ``k_AR``, axial length over air-gap radius [-], > 0.
        geometry : MagnetGeometry, optional
            Cross-section, materials and the rotor-inertia variant.

        Returns
        -------
        MagneticSpringDesign

        Examples
        --------
        >>> MagneticSpringDesign.from_torque(1094.0, 50, 3.15).stiffness
        54700.0
        """
        if np.ndim(amplitude) or np.ndim(pole_pairs) or np.ndim(phase):
            raise ValueError(
                "amplitude, pole_pairs and phase must be scalars for one spring, got "
                f"amplitude={amplitude!r}, pole_pairs={pole_pairs!r}, phase={phase!r}"
            )
        if not np.isfinite(phase):
            raise ValueError(f"phase must be finite [rad], got {phase!r}")
        size = size_spring(amplitude, pole_pairs, aspect_ratio, geometry)
        inertia = (rotor_inertia(amplitude, pole_pairs, aspect_ratio, geometry.density, geometry.energy_density)
                   if geometry.inertia_model == "paper" else size.rotor_inertia)
        return cls(
            amplitude=float(amplitude),
            pole_pairs=int(_check_pole_pairs(pole_pairs)),
            phase=float(phase),
            energy_swing=energy_swing(amplitude, pole_pairs),
            stiffness=spring_stiffness(amplitude, pole_pairs),
            rotor_inertia=float(inertia),
            size=size,
        )

    def torque(self, angle):
        """Spring torque on the shaft at a shaft angle.

        Parameters
        ----------
        angle : float or array_like
            Absolute shaft angle ``theta`` [rad].

        Returns
        -------
        float or numpy.ndarray
            ``A_n sin(n theta + phi_n)`` [Nm].

        Examples
        --------
        >>> MagneticSpringDesign.from_torque(100.0, 2, 0.0).torque(np.pi / 4)
        100.0
        """
        return _scalar_or_array(
            self.amplitude * np.sin(self.pole_pairs * np.asarray(angle) + self.phase)
        )

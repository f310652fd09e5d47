"""Magnetic springs of a phase bound magnetic vibration absorber (PBMVA).

One spring with ``n`` pole pairs puts the torque ``T = A sin(n theta + phi)`` on its
shaft (paper eq. 9, one term). Its size follows from the energy it must swing, and its
rotor inertia from the 1D energy-density scaling of the paper (eq. 11).
"""

from dataclasses import dataclass

import numpy as np

NDFEB_DENSITY = 7550.0
"""Density of NdFeB magnets [kg/m^3] (paper, below eq. 11)."""

MAX_ENERGY_DENSITY = 403.8e3
"""Maximum realistic energy density of a magnetic spring, ``E_max`` [J/m^3] (paper eq. 11)."""

DEFAULT_ASPECT_RATIO = 1.0
"""Axial length over air-gap radius, ``k_AR`` [-].

The paper uses a fixed aspect ratio in eq. 11 but does not print its value; 1.0 is this
project's choice. ``J_n`` scales only as ``k_AR^(-1/3)``, so a factor of 2 in ``k_AR``
changes the inertia by 21 %.
"""


def _check_amplitude(amplitude):
    amplitude = np.asarray(amplitude, dtype=float)
    if not np.all(np.isfinite(amplitude)) or np.any(amplitude < 0):
        raise ValueError(f"amplitude must be finite and >= 0 [Nm], got {amplitude!r}")
    return amplitude


def _check_pole_pairs(pole_pairs):
    # Integral floats are accepted because optimizers hand over floats.
    pole_pairs = np.asarray(pole_pairs, dtype=float)
    if (
        not np.all(np.isfinite(pole_pairs))
        or np.any(pole_pairs < 1)
        or np.any(pole_pairs != np.round(pole_pairs))
    ):
        raise ValueError(f"pole_pairs must be a positive integer, got {pole_pairs!r}")
    return pole_pairs


def _check_positive(name, value):
    value = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(value)) or np.any(value <= 0):
        raise ValueError(f"{name} must be finite and > 0, got {value!r}")
    return value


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
    """Rotor inertia of a magnetic spring from its energy swing (paper eq. 11).

    ``J_n = rho / (2.93 k_AR^(1/3)) * (2 A_n / (n E_max))^(4/3)``, with the magnet volume
    shared equally by rotor and stator. The inertia adds to the shaft it sits on.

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
        Rotor inertia from eq. 11 [kg m^2].

    Examples
    --------
    >>> spring = MagneticSpringDesign.from_torque(1237.0, 25, 3.718)
    >>> round(spring.rotor_inertia, 4)
    0.0395
    """

    amplitude: float
    pole_pairs: int
    phase: float
    energy_swing: float
    stiffness: float
    rotor_inertia: float

    @classmethod
    def from_torque(
        cls,
        amplitude,
        pole_pairs,
        phase,
        aspect_ratio=DEFAULT_ASPECT_RATIO,
        density=NDFEB_DENSITY,
        energy_density=MAX_ENERGY_DENSITY,
    ):
        """Size a spring from the torque it must produce.

        Parameters
        ----------
        amplitude : float
            Torque amplitude ``A_n`` [Nm], >= 0.
        pole_pairs : int
            Number of pole pairs ``n`` [-], a positive integer.
        phase : float
            Phase ``phi_n`` [rad], finite.
        aspect_ratio, density, energy_density : float, optional
            As in :func:`rotor_inertia`.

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
        return cls(
            amplitude=float(amplitude),
            pole_pairs=int(_check_pole_pairs(pole_pairs)),
            phase=float(phase),
            energy_swing=energy_swing(amplitude, pole_pairs),
            stiffness=spring_stiffness(amplitude, pole_pairs),
            rotor_inertia=rotor_inertia(
                amplitude, pole_pairs, aspect_ratio, density, energy_density
            ),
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

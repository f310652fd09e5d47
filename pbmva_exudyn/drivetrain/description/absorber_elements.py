"""Absorber elements of a drivetrain: magnetic springs (the PBMVA's), active ripple cancellation
by the drive, and the torsional tuned mass damper. Plain frozen dataclasses in SI units.

Example
-------
>>> spring = MagneticSpring("n25", "fast", amplitude=1218.0, pole_pairs=25, phase=-1.021)
>>> round(float(spring.torque(0.0)), 1)  # A sin(phi) [Nm]
-1038.5
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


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
    radial_stiffness : float, optional
        Stiffness of the rotor-stator coupling in each radial direction [N/m] (the 6-DOF level):
        negative, an eccentric rotor is pulled further out. By default :meth:`coupling_stiffness`.
    axial_stiffness : float, optional
        Axial stiffness of the coupling [N/m]; by default ``-2 radial_stiffness``.
    position : float
        Axial position of the rotor on its shaft [m] (the 6-DOF level).
    """

    name: str
    shaft: str
    amplitude: float
    pole_pairs: int
    phase: float
    rotor_inertia: float = 0.0
    radial_stiffness: float | None = None
    axial_stiffness: float | None = None
    position: float = 0.0

    def torque(self, theta):
        """Torque at the shaft angle ``theta`` [Nm]."""
        return self.amplitude * np.sin(self.pole_pairs * np.asarray(theta) + self.phase)

    def coupling_stiffness(self) -> tuple:
        """``(radial, axial)`` stiffness of the rotor in its stator [N/m], the absorber's own transfer path.

        Unless set, the radial stiffness is the unbalanced magnetic pull of a radial-flux rotor of
        radius R and length L in an air gap g: a rotor off centre by e sees the gap g - e cos(a)
        and the magnetic pressure B^2 / (2 mu_0) around it, which sums to a pull
        ``pi R L B^2 e / (mu_0 g)`` towards the narrow side, so ``k_r = -2 pi R L E / g`` with
        ``E = B^2 / (2 mu_0)``. ``E`` is the paper's realistic energy density (eq. 11, 403.8 kJ/m^3,
        B = 1.0 T), R = L from the volume ``2 A / (n E)`` that sizes the spring (aspect ratio 1),
        and g :data:`MAGNET_GAP`. The axial stiffness follows from Earnshaw's theorem for an
        axisymmetric passive magnet arrangement, ``k_z = -2 k_r`` (J.-P. Yonnet, "Permanent
        magnet bearings and couplings", IEEE Trans. Magn. 17 (1981) 1169-1173): the rotor is
        centred axially.

        >>> k_r, k_a = MagneticSpring("n25", "fast", 1218.0, 25, 0.0).coupling_stiffness()
        >>> round(k_r / 1e6, 3), round(k_a / 1e6, 3)  # [MN/m]
        (-2.292, 4.585)
        """
        radial = self.radial_stiffness
        if radial is None:
            radius = (2.0 * self.amplitude / (self.pole_pairs * MAGNET_ENERGY_DENSITY) / math.pi) ** (1.0 / 3.0)
            radial = -2.0 * math.pi * radius**2 * MAGNET_ENERGY_DENSITY / MAGNET_GAP
        axial = -2.0 * radial if self.axial_stiffness is None else self.axial_stiffness
        return radial, axial


MAGNET_ENERGY_DENSITY = 403.8e3
"""The paper's realistic energy density of a magnetic spring (eq. 11) [J/m^3], as
``absorbers.magnetic_spring.MAX_ENERGY_DENSITY`` (a test keeps the two equal)."""

MAGNET_GAP = 2e-3
"""Magnetic air gap of the default coupling stiffness [m]: a 1 mm mechanical gap of a machine of
this size plus a sleeve or magnet-surface allowance of about 1 mm."""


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

"""Bearings of the 6-DOF level: a shaft's support to the housing, and the point matrices of a shaft body.

Plain description code (numpy, no exudyn). A shaft's lateral coordinates are
``(x, y, z, tilt_x, tilt_y)`` of its axis at an axial origin (:data:`LATERAL`), small
displacements [m] and rotations [rad] in the housing frame whose z axis is the shaft axis. A
point of the axis at ``s`` from the origin moves by ``(x + s tilt_y, y - s tilt_x, z)``: every
element at a position (a bearing, a gear blank, a magnetic-spring rotor) enters the shaft's
matrices through :func:`point_matrix` of that position.

Example
-------
>>> b = Bearing("A", "fast", position=0.1, radial_stiffness=1e9)
>>> k = b.stiffness_matrix()
>>> float(k[0, 0]), round(float(k[0, 4]), 6), round(float(k[4, 4]), 6)  # x, x-tilt_y, tilt_y [N/m, N, Nm]
(1000000000.0, 100000000.0, 10000000.0)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

LATERAL = ("x", "y", "z", "tilt_x", "tilt_y")
"""A shaft's lateral coordinates, in the order of every 5x5 matrix here."""


def point_transform(position: float) -> np.ndarray:
    """``B`` with ``(ux, uy, uz, tilt_x, tilt_y) = B q`` at axial ``position`` [m] of a shaft's ``q``."""
    b = np.eye(5)
    b[0, 4], b[1, 3] = position, -position
    return b


def point_matrix(position: float, translation: float, axial: float, tilting: float) -> np.ndarray:
    """``B^T diag(translation, translation, axial, tilting, tilting) B`` at ``position`` [m].

    A stiffness [N/m, N/m, Nm/rad], damping or mass [kg, kg, kg m^2] of a point element in
    the shaft's lateral coordinates.
    """
    b = point_transform(position)
    return b.T @ np.diag([translation, translation, axial, tilting, tilting]) @ b


@dataclass(frozen=True)
class Bearing:
    """A bearing from a shaft to the housing (the 6-DOF level only; the torsional level ignores it).

    Linear spring-dampers, as the lumped bearing models of gear dynamics (a rolling bearing
    linearised at its operating load, as in the NREL 5 MW reference gearbox's tables).

    Parameters
    ----------
    name, shaft : str
    position : float
        Axial position on the shaft [m] (the same axis as ``Gear.position``).
    radial_stiffness : float
        In each radial direction [N/m].
    axial_stiffness : float
        [N/m]; 0 for a floating bearing that takes no axial load.
    tilting_stiffness : float
        About each radial axis [Nm/rad]; 0 for a self-aligning (or short) bearing.
    radial_damping, axial_damping : float
        [Ns/m]
    tilting_damping : float
        [Nms/rad]
    """

    name: str
    shaft: str
    radial_stiffness: float
    position: float = 0.0
    axial_stiffness: float = 0.0
    tilting_stiffness: float = 0.0
    radial_damping: float = 0.0
    axial_damping: float = 0.0
    tilting_damping: float = 0.0

    def problems(self):
        """``(field, problem)`` of the first value that is not finite or is negative, else None."""
        for name in ("position", "radial_stiffness", "axial_stiffness", "tilting_stiffness", "radial_damping",
                     "axial_damping", "tilting_damping"):
            value = getattr(self, name)
            if not math.isfinite(value):
                return name, "must be finite"
            if name != "position" and value < 0:
                return name, "must be >= 0"
        return None

    def stiffness_matrix(self, origin: float = 0.0) -> np.ndarray:
        """Its stiffness in the shaft's lateral coordinates at axial ``origin`` [m] (see :func:`point_matrix`)."""
        return point_matrix(self.position - origin, self.radial_stiffness, self.axial_stiffness, self.tilting_stiffness)

    def damping_matrix(self, origin: float = 0.0) -> np.ndarray:
        """Its damping in the shaft's lateral coordinates at ``origin`` [m]."""
        return point_matrix(self.position - origin, self.radial_damping, self.axial_damping, self.tilting_damping)

    def forces(self, q, q_t, origin: float = 0.0) -> np.ndarray:
        """Force and moment the shaft puts on the bearing, ``(Fx, Fy, Fz, Mx, My)`` [N, Nm].

        ``q``, ``q_t``: the shaft's lateral coordinates at ``origin`` [m] and their rates, arrays of
        shape ``(5, ...)``.
        """
        b = point_transform(self.position - origin)
        stiffness = np.array([self.radial_stiffness] * 2 + [self.axial_stiffness] + [self.tilting_stiffness] * 2)
        damping = np.array([self.radial_damping] * 2 + [self.axial_damping] + [self.tilting_damping] * 2)
        shape = (5,) + (1,) * (np.ndim(q) - 1)
        return (stiffness.reshape(shape) * np.tensordot(b, q, axes=1)
                + damping.reshape(shape) * np.tensordot(b, q_t, axes=1))


def disc_mass(mass: float, radius: float, width: float, position: float) -> np.ndarray:
    """Mass matrix of a solid disc (a gear blank) at axial ``position`` [m] in a shaft's lateral coordinates.

    Its diametral inertia is that of a solid cylinder, ``m (3 r^2 + b^2) / 12`` [kg m^2].

    >>> m = disc_mass(12.0, 0.1, 0.02, 0.0)
    >>> float(m[0, 0]), round(float(m[3, 3]), 6)
    (12.0, 0.0304)
    """
    return point_matrix(position, mass, mass, mass * (3 * radius**2 + width**2) / 12.0)

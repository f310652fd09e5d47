"""A torsional tuned mass damper as items of a user's exudyn system: an inertia ring on its own
``Node1D`` tied to the shaft's coordinate by a spring and a damper.

Example
-------
>>> import exudyn
>>> from exudyn import itemInterface as ei
>>> mbs = exudyn.SystemContainer().AddSystem()
>>> node = mbs.AddNode(ei.Node1D(referenceCoordinates=[0.0]))
>>> shaft = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=node, coordinate=0))
>>> tmd = add_torsional_tmd(mbs, shaft, inertia=0.9378, stiffness=4.638e6, damping=990.0)
>>> int(tmd.node), int(tmd.marker)
(1, 1)
"""

from __future__ import annotations

from dataclasses import dataclass

from . import checks


@dataclass(frozen=True)
class TmdItems:
    """What :func:`add_torsional_tmd` added: the ring's node, its ``ObjectRotationalMass1D``, its coordinate
    marker and the ``CoordinateSpringDamper`` to the shaft."""

    node: int
    mass: int
    marker: int
    spring: int


def add_torsional_tmd(mbs, marker, inertia: float, stiffness: float, damping: float, angle: float = 0.0,
                      speed: float = 0.0) -> TmdItems:
    """Add a torsional TMD on a shaft.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    marker : int
        The shaft's coordinate marker.
    inertia : float
        J_TMD [kg m^2]
    stiffness, damping : float
        [Nm/rad], [Nms/rad]
    angle, speed : float
        The ring's initial angle [rad] and speed [rad/s] (those of the shaft for a start at rest relative to it).

    Returns
    -------
    TmdItems
    """
    from exudyn import itemInterface as ei

    checks.marker(mbs, marker, "TMD", ("NodeCoordinate",))
    if not inertia > 0:
        raise ValueError(f"TMD: inertia must be > 0, got {inertia!r}")
    node = mbs.AddNode(ei.Node1D(referenceCoordinates=[0.0], initialCoordinates=[angle], initialVelocities=[speed]))
    mass = mbs.AddObject(ei.ObjectRotationalMass1D(nodeNumber=node, inertia=inertia))
    ring = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=node, coordinate=0))
    spring = mbs.AddObject(ei.CoordinateSpringDamper(markerNumbers=[int(marker), ring], stiffness=stiffness,
                                                     damping=damping))
    return TmdItems(int(node), int(mass), int(ring), int(spring))

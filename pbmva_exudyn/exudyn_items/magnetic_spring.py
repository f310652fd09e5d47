"""A magnetic spring (one PBMVA term) as items of a user's exudyn system.

The torque ``T(theta) = A sin(n theta + phi)`` on a shaft (paper eq. 9, one spring of n pole pairs) is
a ground ``CoordinateSpringDamper`` on the shaft's coordinate marker whose spring force is an exudyn
symbolic user function of the absolute angle. On a rigid shaft body the coupling between rotor and
stator also pulls radially and axially (negative radial stiffness, Earnshaw): give a position marker
on the body and the stiffnesses, and a ``CartesianSpringDamper`` to the housing carries them.

Example
-------
>>> import exudyn
>>> from exudyn import itemInterface as ei
>>> mbs = exudyn.SystemContainer().AddSystem()
>>> node = mbs.AddNode(ei.Node1D(referenceCoordinates=[0.0]))
>>> shaft = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=node, coordinate=0))
>>> spring = add_magnetic_spring(mbs, shaft, amplitude=1218.0, pole_pairs=25, phase=0.0)
>>> spring.coupling is None
True
"""

from __future__ import annotations

from dataclasses import dataclass

from . import checks
from .bearings import add_point_spring
from .user_functions import Kit, spring_torque


@dataclass(frozen=True)
class MagneticSpringItems:
    """What :func:`add_magnetic_spring` added: the torque's connector, and the coupling's
    ``CartesianSpringDamper`` (None without a position marker)."""

    torque: int
    coupling: int | None = None


def add_magnetic_spring(mbs, marker, amplitude: float, pole_pairs: int, phase: float, position_marker=None,
                        radial_stiffness: float = 0.0, axial_stiffness: float = 0.0,
                        symbolic: bool = True) -> MagneticSpringItems:
    """Add a magnetic spring's torque ``A sin(n theta + phi)`` on a shaft, and on a rigid body its coupling.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    marker : int
        The shaft's coordinate marker (a ``Node1D`` spin, or the third angle of a ``NodeRigidBodyRxyz``).
    amplitude : float
        A [Nm]
    pole_pairs : int
        n [-]
    phase : float
        phi [rad]
    position_marker : int, optional
        A position marker on the shaft body at the rotor (``MarkerBodyPosition``/``MarkerNodePosition``):
        adds the coupling's radial and axial stiffness there, the shaft axis along global z.
    radial_stiffness, axial_stiffness : float
        [N/m], negative for a magnet that pulls an eccentric rotor out.
    symbolic : bool

    Returns
    -------
    MagneticSpringItems
    """
    from exudyn import itemInterface as ei

    checks.marker(mbs, marker, "magnetic spring", ("NodeCoordinate",))
    torque = checks.user_function(mbs, spring_torque(Kit(symbolic), amplitude, pole_pairs, phase),
                                  "springForceUserFunction", "ObjectConnectorCoordinateSpringDamper", symbolic)
    connector = mbs.AddObject(ei.CoordinateSpringDamper(
        markerNumbers=[checks.ground_coordinate_marker(mbs), int(marker)], stiffness=0.0, damping=0.0,
        springForceUserFunction=torque))
    coupling = None
    if position_marker is not None:
        coupling = add_point_spring(mbs, position_marker, [radial_stiffness, radial_stiffness, axial_stiffness],
                                    [0.0, 0.0, 0.0], "magnetic spring")
    return MagneticSpringItems(int(connector), coupling)

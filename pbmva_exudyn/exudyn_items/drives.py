"""Drives and loads as items of a user's exudyn system: the PI speed-controlled motor, an ideal speed
source and a load torque, each on a shaft's coordinate marker (a ``MarkerNodeCoordinate`` of a
``Node1D`` spin, or of the third angle of a ``NodeRigidBodyRxyz``).

The reference speed and a load table are piecewise linear in time, held after their last point; they
are exudyn symbolic user functions (no Python per step) unless ``symbolic=False``.

Example
-------
>>> import exudyn
>>> from exudyn import itemInterface as ei
>>> mbs = exudyn.SystemContainer().AddSystem()
>>> node = mbs.AddNode(ei.Node1D(referenceCoordinates=[0.0], initialVelocities=[104.72]))
>>> _ = mbs.AddObject(ei.ObjectRotationalMass1D(nodeNumber=node, inertia=5.27))
>>> shaft = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=node, coordinate=0))
>>> motor = add_pi_speed_motor(mbs, shaft, kp=331.0, ki=5201.0, times=(0.0,), speeds=(104.72,))
>>> load = add_load_torque(mbs, shaft, 3125.0)
>>> add_load_torque(mbs, 9, 3125.0)
Traceback (most recent call last):
...
ValueError: load torque: marker 9 does not exist (the system has 2 markers)
"""

from __future__ import annotations

from dataclasses import dataclass

from . import checks
from .user_functions import Kit, load_table, pi_motor_torque, source_angle

COORDINATE_MARKERS = ("NodeCoordinate",)


@dataclass(frozen=True)
class SpeedSourceItems:
    """What :func:`add_speed_source` added: the ``CoordinateConstraint`` and the sensor of its force
    (minus the torque the source applies to the shaft [Nm])."""

    constraint: int
    sensor: int


def _profile(times, speeds, role):
    times, speeds = tuple(float(t) for t in times), tuple(float(w) for w in speeds)
    if not times or len(times) != len(speeds) or times[0] != 0.0 or any(b <= a for a, b in zip(times, times[1:])):
        raise ValueError(f"{role}: times must start at 0 and increase, one speed each, got {times} and {speeds}")
    return times, speeds


def add_pi_speed_motor(mbs, marker, kp: float, ki: float, times, speeds, preload: float = 0.0,
                       angle0: float = 0.0, symbolic: bool = True) -> int:
    """Add a PI speed-controlled motor: ``T = T0 + K_i (angle0 + int w_ref dt - theta) + K_p (w_ref - w)``.

    One ground ``CoordinateSpringDamper`` whose spring force is the PI law: no reference node and no
    constraint (the integral of the speed error is the reference angle less the shaft angle).

    Parameters
    ----------
    mbs : exudyn.MainSystem
    marker : int
        The shaft's coordinate marker.
    kp, ki : float
        [Nms/rad], [Nm/rad]
    times, speeds : sequence of float
        The reference speed, piecewise linear [s], [rad/s].
    preload : float
        T0 [Nm], the torque at zero error (the static load it carries).
    angle0 : float
        The shaft's angle at t = 0 [rad].
    symbolic : bool

    Returns
    -------
    int
        The connector.
    """
    from exudyn import itemInterface as ei

    checks.marker(mbs, marker, "PI speed motor", COORDINATE_MARKERS)
    times, speeds = _profile(times, speeds, "PI speed motor")
    torque = checks.user_function(mbs, pi_motor_torque(Kit(symbolic), kp, ki, times, speeds, preload, angle0),
                                  "springForceUserFunction", "ObjectConnectorCoordinateSpringDamper", symbolic)
    return int(mbs.AddObject(ei.CoordinateSpringDamper(
        markerNumbers=[checks.ground_coordinate_marker(mbs), int(marker)], stiffness=0.0, damping=0.0,
        springForceUserFunction=torque)))


def add_speed_source(mbs, marker, times, speeds, angle0: float = 0.0, symbolic: bool = True) -> SpeedSourceItems:
    """Add an ideal speed source: the shaft's angle follows ``angle0 + int w(t) dt`` exactly.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    marker : int
        The shaft's coordinate marker.
    times, speeds : sequence of float
        [s], [rad/s]
    angle0 : float
        [rad]
    symbolic : bool

    Returns
    -------
    SpeedSourceItems
    """
    import exudyn
    from exudyn import itemInterface as ei

    checks.marker(mbs, marker, "speed source", COORDINATE_MARKERS)
    times, speeds = _profile(times, speeds, "speed source")
    offset = checks.user_function(mbs, source_angle(Kit(symbolic), times, speeds, angle0), "offsetUserFunction",
                                  "ObjectConnectorCoordinate", symbolic)
    constraint = mbs.AddObject(ei.CoordinateConstraint(
        markerNumbers=[checks.ground_coordinate_marker(mbs), int(marker)], offset=angle0, offsetUserFunction=offset))
    sensor = mbs.AddSensor(ei.SensorObject(objectNumber=constraint, outputVariableType=exudyn.OutputVariableType.Force,
                                           storeInternal=True))
    return SpeedSourceItems(int(constraint), int(sensor))


def add_load_torque(mbs, marker, torque: float, times=(), torques=(), symbolic: bool = True) -> int:
    """Add a load torque that brakes the shaft: constant ``torque`` or piecewise linear ``torques(times)`` [Nm].

    Returns
    -------
    int
        The ``LoadCoordinate``.
    """
    from exudyn import itemInterface as ei

    checks.marker(mbs, marker, "load torque", COORDINATE_MARKERS)
    options = {"load": -torque}
    if len(times):
        if len(times) != len(torques):
            raise ValueError(f"load torque: {len(times)} times and {len(torques)} torques")
        options["loadUserFunction"] = checks.user_function(
            mbs, load_table(Kit(symbolic), tuple(times), tuple(torques)), "loadUserFunction", "LoadCoordinate",
            symbolic)
    return int(mbs.AddLoad(ei.LoadCoordinate(markerNumber=int(marker), **options)))

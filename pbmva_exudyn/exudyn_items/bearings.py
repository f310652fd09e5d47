"""A bearing of a rigid shaft body to the housing, as exudyn connectors of a user's system.

A bearing is linear springs and dampers (a rolling bearing linearised at its load): radial in both
directions and axial at a point of the shaft axis, ``ObjectConnectorCartesianSpringDamper`` from the
ground to a ``MarkerBodyPosition`` there, so the body's spin moves nothing; a tilting stiffness
``k_t`` splits the radial spring into two halves at ``+-sqrt(k_t / k_r)`` along the axis, which is
exactly ``k_t`` about both radial axes for small tilts (the same for the damping). Shaft axes lie
along the global z axis.

Example
-------
>>> import exudyn
>>> from exudyn import itemInterface as ei
>>> from exudyn.utilities import InertiaCylinder
>>> mbs = exudyn.SystemContainer().AddSystem()
>>> shaft = mbs.CreateRigidBody(referencePosition=[0.0, 0.0, 0.15], nodeType=exudyn.NodeType.RotationRxyz,
...                             inertia=InertiaCylinder(7700.0, 0.02, 0.1, 2))
>>> body = mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=shaft))
>>> bearing = add_bearing(mbs, body, -0.15, radial_stiffness=8.2e8, axial_stiffness=1.3e8,
...                       tilting_stiffness=1.7e5)
>>> len(bearing.connectors)  # the stiffness halves at +-15 mm, the damping at the bearing
3
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import checks


@dataclass(frozen=True)
class BearingItems:
    """What :func:`add_bearing` added: its ``CartesianSpringDamper`` connectors and their body markers."""

    connectors: tuple
    markers: tuple


def rigid_body(mbs, body_marker, role: str) -> tuple:
    """``(body, node)`` of a rigid-body marker (``MarkerBodyRigid`` or ``MarkerNodeRigid``).

    Raises
    ------
    ValueError, TypeError
        For a marker that does not exist, of another kind, or on a node no rigid body uses.
    """
    data = checks.marker(mbs, body_marker, role, ("BodyRigid", "NodeRigid"))
    if "bodyNumber" in data:
        body = int(data["bodyNumber"])
        node = mbs.GetObject(body).get("nodeNumber")
        if node is None:
            raise TypeError(f"{role}: marker {int(body_marker)} is on object {body}, which is not a rigid body")
        return body, int(node)
    node = int(data["nodeNumber"])
    for k in range(mbs.systemData.NumberOfObjects()):
        item = mbs.GetObject(k)
        if item["objectType"] == "RigidBody" and int(item["nodeNumber"]) == node:
            return k, node
    raise ValueError(f"{role}: marker {int(body_marker)} is on node {node}, which no ObjectRigidBody uses")


def body_frame(mbs, node) -> tuple:
    """``(position, rotation matrix)`` of a rigid-body node at its reference configuration [m, -]."""
    from exudyn.rigidBodyUtilities import RotXYZ2RotationMatrix

    reference = np.asarray(mbs.GetNode(int(node))["referenceCoordinates"], dtype=float)
    if len(reference) != 6:
        raise TypeError(f"node {int(node)} is a {mbs.GetNode(int(node))['nodeType']} node; a NodeRigidBodyRxyz "
                        "is needed")
    return reference[:3], np.asarray(RotXYZ2RotationMatrix(reference[3:]))


def add_point_spring(mbs, position_marker, stiffness, damping, role: str) -> int:
    """A ``CartesianSpringDamper`` from the housing to a ``MarkerBodyPosition`` on a rigid body, the housing
    point where the marker is at the reference configuration; ``stiffness``, ``damping`` along global x, y, z."""
    from exudyn import itemInterface as ei

    data = checks.marker(mbs, position_marker, role, ("BodyPosition",))
    node = mbs.GetObject(data["bodyNumber"]).get("nodeNumber")
    origin, rotation = body_frame(mbs, node)
    point = origin + rotation @ np.asarray(data["localPosition"], dtype=float)
    ground = checks.ground_point_marker(mbs, point)
    return int(mbs.AddObject(ei.ObjectConnectorCartesianSpringDamper(
        markerNumbers=[ground, int(position_marker)], stiffness=[float(k) for k in stiffness],
        damping=[float(c) for c in damping], visualization=ei.VObjectConnectorCartesianSpringDamper(show=False))))


def support_points(bearings) -> list:
    """The fewest point spring-dampers ``(axial offset, stiffness xyz, damping xyz)`` with the 5x5 stiffness and
    damping of ``bearings`` in a shaft's lateral coordinates (``(x, y, z, tilt_x, tilt_y)``, small tilts).

    ``bearings``: ``(axial position, radial k, axial k, tilting k, radial c, axial c, tilting c)`` each. Per
    plane the bearings sum to ``K = sum k``, ``C = sum k s``, ``T = sum (k s^2 + k_t)`` (and the same for the
    damping); two springs ``k_1, k_2`` at ``s_1, s_2`` reproduce them when ``k_1 + k_2 = K``, ``k_1 s_1 + k_2 s_2
    = C``, ``k_1 s_1^2 + k_2 s_2^2 = T``. Two points that carry both stiffness and damping exist when the six
    equations have a positive solution; otherwise a stiffness pair and a damping pair (four points).

    >>> points = support_points([(0.0, 8.2e8, 1.3e8, 1.7e5, 4.2e4, 453.0, 34.3),
    ...                          (0.3, 4.65e8, 6.7e7, 1.7e5, 4.2e4, 453.0, 34.3)])
    >>> len(points)
    2
    """
    rows = [tuple(float(v) for v in b) for b in bearings]
    totals = {}
    for key, (radial, tilting) in {"k": (1, 3), "c": (4, 6)}.items():
        whole = sum(b[radial] for b in rows)
        first = sum(b[radial] * b[0] for b in rows)
        second = sum(b[radial] * b[0] ** 2 + b[tilting] for b in rows)
        totals[key] = (whole, first, second)
    axial_k, axial_c = sum(b[2] for b in rows), sum(b[5] for b in rows)
    (k, k1, k2), (c, c1, c2) = totals["k"], totals["c"]
    for whole, second, what in ((k, k2, "stiffness"), (c, c2, "damping")):
        if whole <= 0 and second > 0:
            raise ValueError(f"bearing: a tilting {what} needs a radial {what} > 0")

    def pair(whole, first, second):
        """``[(offset, share)]``: one point at the centroid, or two symmetric about it."""
        if whole <= 0:
            return []
        mean = first / whole
        spread = max(second / whole - mean**2, 0.0)
        if spread <= 1e-18 * max(1.0, mean**2):
            return [(mean, whole)]
        d = math.sqrt(spread)
        return [(mean - d, whole / 2), (mean + d, whole / 2)]

    if k > 0 and c > 0:
        mu, nu = k1 / k, c1 / c
        if abs(mu - nu) > 1e-12 * max(1.0, abs(mu)):
            total = (k2 / k - c2 / c) / (mu - nu)
            product = mu * total - k2 / k
            disc = total**2 - 4 * product
            if disc > 0:
                s1, s2 = (total - math.sqrt(disc)) / 2, (total + math.sqrt(disc)) / 2
                shares_k = (k * (s2 - mu) / (s2 - s1), k * (mu - s1) / (s2 - s1))
                shares_c = (c * (s2 - nu) / (s2 - s1), c * (nu - s1) / (s2 - s1))
                if min(shares_k + shares_c) >= 0:
                    return [(s, [sk, sk, axial_k / 2], [sc, sc, axial_c / 2])
                            for s, sk, sc in zip((s1, s2), shares_k, shares_c)]
        else:
            stiff, damp = pair(k, k1, k2), pair(c, c1, c2)
            if len(stiff) == len(damp) and all(abs(a[0] - b[0]) <= 1e-12 * max(1.0, abs(a[0]))
                                               for a, b in zip(stiff, damp)):
                n = len(stiff)
                return [(s, [sk, sk, axial_k / n], [sc, sc, axial_c / n]) for (s, sk), (_, sc) in zip(stiff, damp)]
    stiff, damp = pair(k, k1, k2), pair(c, c1, c2)
    points = [(s, [sk, sk, axial_k / len(stiff)], [0.0, 0.0, axial_c / len(stiff)]) for s, sk in stiff]
    if not stiff and (axial_k or axial_c):
        points.append((0.0, [0.0, 0.0, axial_k], [0.0, 0.0, axial_c]))
    points += [(s, [0.0, 0.0, 0.0], [sc, sc, 0.0]) for s, sc in damp]
    return points


def add_shaft_bearings(mbs, body_marker, bearings) -> BearingItems:
    """Add all bearings of a rigid shaft body at once, with the fewest connectors (:func:`support_points`):
    the same stiffness and damping as one :func:`add_bearing` each, for small tilts.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    body_marker : int
        As :func:`add_bearing`.
    bearings : sequence of tuple
        ``(axial position along the body z axis [m], radial k [N/m], axial k [N/m], tilting k [Nm/rad],
        radial c [Ns/m], axial c [Ns/m], tilting c [Nms/rad])`` of each bearing.

    Returns
    -------
    BearingItems
    """
    from exudyn import itemInterface as ei

    role = "bearing"
    body, node = rigid_body(mbs, body_marker, role)
    _, rotation = body_frame(mbs, node)
    if abs(abs(rotation[2, 2]) - 1.0) > 1e-9:
        raise ValueError(f"{role}: the body z axis of node {node} is not along the global z axis")
    connectors, markers = [], []
    for offset, stiffness, damping in support_points(bearings):
        marker = int(mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=body, localPosition=[0.0, 0.0, offset])))
        markers.append(marker)
        connectors.append(add_point_spring(mbs, marker, stiffness, damping, role))
    return BearingItems(tuple(connectors), tuple(markers))


def add_bearing(mbs, body_marker, axial_position: float, radial_stiffness: float, axial_stiffness: float = 0.0,
                tilting_stiffness: float = 0.0, radial_damping: float = 0.0, axial_damping: float = 0.0,
                tilting_damping: float = 0.0) -> BearingItems:
    """Add a bearing from a rigid shaft body to the housing.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    body_marker : int
        A ``MarkerBodyRigid`` or ``MarkerNodeRigid`` of the shaft's ``ObjectRigidBody`` (on a
        ``NodeRigidBodyRxyz`` whose body z axis is the shaft axis, along global +-z).
    axial_position : float
        Of the bearing along the body z axis from the body's reference point [m].
    radial_stiffness, axial_stiffness : float
        [N/m]
    tilting_stiffness : float
        About both radial axes [Nm/rad] (needs a radial stiffness).
    radial_damping, axial_damping, tilting_damping : float
        [Ns/m, Ns/m, Nms/rad]

    Returns
    -------
    BearingItems

    Raises
    ------
    ValueError
        For a marker that does not exist, a shaft axis off global z, a tilting stiffness or damping
        without its radial one.
    """
    from exudyn import itemInterface as ei

    role = "bearing"
    body, node = rigid_body(mbs, body_marker, role)
    _, rotation = body_frame(mbs, node)
    if abs(abs(rotation[2, 2]) - 1.0) > 1e-9:
        raise ValueError(f"{role}: the body z axis of node {node} is not along the global z axis")
    for tilt, radial, what in ((tilting_stiffness, radial_stiffness, "stiffness"),
                               (tilting_damping, radial_damping, "damping")):
        if tilt and not radial > 0:
            raise ValueError(f"{role}: a tilting {what} needs a radial {what} > 0")
    d_k = math.sqrt(tilting_stiffness / radial_stiffness) if tilting_stiffness else 0.0
    d_c = math.sqrt(tilting_damping / radial_damping) if tilting_damping else 0.0
    radial_k, radial_c = [radial_stiffness] * 2 + [axial_stiffness], [radial_damping] * 2 + [axial_damping]
    if d_k == d_c:
        split = [(d_k, radial_k, radial_c)]
    else:
        split = [(d_k, radial_k, [0.0] * 3), (d_c, [0.0] * 3, radial_c)]
    parts = []  # (axial offset, stiffness, damping): halves at +-d, or the whole at the bearing
    for d, stiffness, damping in split:
        if d:
            parts += [(s * d, [k / 2 for k in stiffness], [c / 2 for c in damping]) for s in (-1.0, 1.0)]
        else:
            parts.append((0.0, stiffness, damping))
    connectors, markers = [], []
    for offset, stiffness, damping in parts:
        marker = int(mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=body,
                                                         localPosition=[0.0, 0.0, axial_position + offset])))
        markers.append(marker)
        connectors.append(add_point_spring(mbs, marker, stiffness, damping, role))
    return BearingItems(tuple(connectors), tuple(markers))

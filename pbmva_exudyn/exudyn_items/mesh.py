"""The gear mesh as items of a user's exudyn system: on 1-DOF spins, or between two rigid bodies.

:func:`add_gear_mesh` adds the mesh force of a resolved mesh
(:class:`~pbmva_exudyn.drivetrain.plant.gear_pair.MeshParameters`: time-varying Cai-Hayashi or sliced
helical stiffness K_m, damping c, contact loss and backlash, ``F = max(0, K_m delta + c d(delta)/dt)``)
as one ``ObjectGenericODE2`` over the nodes of its 2 or 3 coordinates, the force an exudyn symbolic
user function (no Python per step). :func:`add_rigid_body_gear_mesh` puts the same force between two
rigid bodies (``NodeRigidBodyRxyz`` + ``ObjectRigidBody``): along the line of action at the working
pitch point, with the helical axial component, so the bodies feel the 3D force and its moments.
:func:`pair_mesh` makes the parameters of a fixed-axis pair from two
:class:`~pbmva_exudyn.gears.geometry.GearGeometry` (ISO 6336 K_ave, contact and overlap ratios).

Example
-------
>>> import exudyn
>>> from exudyn import itemInterface as ei
>>> from pbmva_exudyn.gears.geometry import GearGeometry
>>> mesh = pair_mesh("stage", GearGeometry(25, 0.008, 0.02), GearGeometry(120, 0.008, 0.02), damping=48.5e3)
>>> round(mesh.k_ave / 1e6, 1), round(mesh.contact_ratio, 4)  # [N/um], [-]
(447.8, 1.7415)
>>> mbs = exudyn.SystemContainer().AddSystem()
>>> spins = [mbs.AddNode(ei.Node1D(referenceCoordinates=[0.0])) for _ in range(2)]
>>> for node, inertia in zip(spins, (1.02, 97.8)):
...     _ = mbs.AddObject(ei.ObjectRotationalMass1D(nodeNumber=node, inertia=inertia))
>>> items = add_gear_mesh(mbs, spins, mesh)
>>> int(items.object), items.nodes
(2, (0, 1))
>>> add_gear_mesh(mbs, [spins[0], spins[0]], mesh)
Traceback (most recent call last):
...
ValueError: gear mesh 'stage': spans node 0 twice (a mesh joins two different bodies)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..drivetrain.plant.gear_pair import STIFFNESS_TRANSITION, MeshParameters
from ..drivetrain.plant.lateral_model import lateral_mesh
from ..gears import geometry, iso6336
from . import checks
from .user_functions import Kit, mesh_force

RIGID_NODE = "RigidBodyRxyz"
"""The node type :func:`add_rigid_body_gear_mesh` needs: its third Tait-Bryan angle (about the body's z
axis, rotated last) is the spin, an unbounded coordinate whose value sets the mesh position."""


@dataclass(frozen=True)
class GearMeshItems:
    """What :func:`add_gear_mesh` and :func:`add_rigid_body_gear_mesh` added.

    Attributes
    ----------
    object : int
        The mesh's ``ObjectGenericODE2`` (its force user function or, linear, its K_ave matrix).
    nodes : tuple of int
        The nodes whose coordinates the mesh force acts on, in the order of ``mesh.shafts``.
    mesh : MeshParameters
        The parameters of the force as added (for a rigid-body mesh it spans a third coordinate,
        the lateral approach ``w . (u_a - u_b)`` at the pitch point, lever 1).
    coordinates_node : int or None
        Rigid bodies: the ``NodeGenericODE2`` of the mesh's three coordinates (the two spins and the approach).
    constraint : int or None
        Rigid bodies: the ``ObjectConnectorCoordinateVector`` that ties them to the bodies.
    bodies_object : int or None
        Rigid bodies: the coefficient-free ``ObjectGenericODE2`` over both bodies' nodes whose coordinate
        marker the constraint uses.
    rows : ndarray or None
        Rigid bodies: ``(3, 12)``, the mesh coordinates as linear functions of the two nodes' coordinates.
    """

    object: int
    nodes: tuple
    mesh: MeshParameters
    coordinates_node: int | None = None
    constraint: int | None = None
    bodies_object: int | None = None
    rows: np.ndarray | None = None


def pair_mesh(name: str, driver: geometry.GearGeometry, driven: geometry.GearGeometry, *, damping: float | None = None,
              damping_ratio: float | None = None, inertias=None, backlash: float = 0.0,
              constant_stiffness: bool = False, contact_ratio: float | None = None, c_m: float = 0.8,
              c_r: float = 1.0, c_b: float | None = 1.0, phase: float = 0.0,
              transition: float = STIFFNESS_TRANSITION) -> MeshParameters:
    """The mesh parameters of a fixed-axis gear pair from its geometry.

    Parameters
    ----------
    name : str
    driver, driven : GearGeometry
        The driving (loaded flank) and driven gears.
    damping : float, optional
        Mesh damping c [Ns/m]; or give ``damping_ratio``.
    damping_ratio : float, optional
        zeta [-] of ``c = 2 zeta sqrt(K_ave m_eq)`` with m_eq of the two gear blanks.
    inertias : (float, float), optional
        All inertia on each gear's shaft [kg m^2] (the informational ``equivalent_mass``; default the blanks).
    backlash : float
        [m]
    constant_stiffness : bool
        K_m = K_ave (no mesh-stiffness variation).
    contact_ratio : float, optional
        Overrides the one from geometry [-].
    c_m, c_r, c_b : float
        ISO 6336 factors (``c_b=None``: from the basic rack) [-].
    phase : float
        Mesh phase offset [mesh cycles].
    transition : float
        Width of the stiffness ramps at the jumps [mesh cycles]: about two steps of a simulation
        (``2 step f_mesh``) keeps Newton converging at every jump.

    Raises
    ------
    ValueError
        Without exactly one of ``damping`` and ``damping_ratio``.
    """
    if (damping is None) == (damping_ratio is None):
        raise ValueError(f"gear mesh {name!r}: give damping [Ns/m] or damping_ratio, one of them")
    eps = geometry.contact_ratio(driver, driven) if contact_ratio is None else contact_ratio
    iso = iso6336.iso_mesh_stiffness(driver, driven, contact_ratio=eps, c_m=c_m, c_r=c_r, c_b=c_b)
    rb_a, rb_b = driver.base_radius, driven.base_radius
    blanks = 1.0 / (rb_a**2 / driver.blank_inertia() + rb_b**2 / driven.blank_inertia())
    j_a, j_b = inertias or (driver.blank_inertia(), driven.blank_inertia())
    m_eq = 1.0 / (rb_a**2 / j_a + rb_b**2 / j_b)
    if damping is None:
        damping = 2.0 * damping_ratio * math.sqrt(iso.k_ave * blanks)
    return MeshParameters(
        name=name, driver_shaft=f"{name}.driver", driven_shaft=f"{name}.driven", driver_radius=rb_a,
        driven_radius=rb_b, driver_teeth=driver.teeth, shafts=(f"{name}.driver", f"{name}.driven"),
        levers=(rb_a, -rb_b), teeth=driver.teeth, reference_shaft=f"{name}.driver", frame_shaft=None,
        contact_ratio=eps, overlap_ratio=geometry.overlap_ratio(driver, driven),
        base_helix_angle=driver.base_helix_angle, k_ave=iso.k_ave, damping=float(damping), equivalent_mass=m_eq,
        damping_basis="gear_pair", damping_mass=blanks, backlash=backlash, constant_stiffness=constant_stiffness,
        iso=iso, phase=phase, transition=transition)


def _mesh_object(mbs, nodes, mesh: MeshParameters, symbolic: bool, linear: bool):
    from exudyn import itemInterface as ei

    size = len(mesh.shafts)
    zeros = np.zeros((size, size))
    if linear:
        if mesh.backlash:
            raise ValueError(f"gear mesh {mesh.name!r}: the linear mesh has no backlash")
        v = np.array(mesh.levers)
        return mbs.AddObject(ei.ObjectGenericODE2(nodeNumbers=list(nodes), massMatrix=zeros,
                                                  stiffnessMatrix=mesh.k_ave * np.outer(v, v),
                                                  dampingMatrix=mesh.damping * np.outer(v, v)))
    # one item over the mesh's 2 or 3 coordinates: its symbolic vectors stay within the 7 components
    # exudyn 1.13.6 records safely
    force = checks.user_function(mbs, mesh_force(Kit(symbolic), mesh), "forceUserFunction", "ObjectGenericODE2",
                                 symbolic, size)
    return mbs.AddObject(ei.ObjectGenericODE2(nodeNumbers=list(nodes), massMatrix=zeros, stiffnessMatrix=zeros,
                                              forceUserFunction=force))


def add_gear_mesh(mbs, nodes, mesh: MeshParameters, symbolic: bool = True, linear: bool = False) -> GearMeshItems:
    """Add a gear mesh force between the nodes of its coordinates (``Node1D`` spins, as a rotor's).

    The force ``F`` acts as generalized forces ``-F levers`` on the coordinates ``mesh.shafts`` (each
    angle positive in its own direction of rotation, so a pair's driven spin turns the other way about
    a common axis); its deflection ``delta = sum levers_i q_i - backlash`` [m].

    Parameters
    ----------
    mbs : exudyn.MainSystem
    nodes : sequence of int
        One ``Node1D`` (or one-coordinate node) per coordinate of ``mesh.shafts``, in that order.
    mesh : MeshParameters
        E.g. from :func:`pair_mesh`.
    symbolic : bool
        Record the force as an exudyn symbolic user function (C++, the default), or pass it as a
        plain Python user function (several us a call; a cross-check).
    linear : bool
        ``K_ave`` and ``c`` as constant matrices instead (no variation, no contact loss).

    Returns
    -------
    GearMeshItems

    Raises
    ------
    ValueError
        For a node that does not exist, one node twice, or coordinates that do not match the mesh's.
    """
    nodes = tuple(int(n) if not isinstance(n, (bool, float, str)) else n for n in nodes)
    for node in nodes:
        checks.node_type(mbs, node, f"gear mesh {mesh.name!r}")
    for i, node in enumerate(nodes):
        if node in nodes[:i]:
            raise ValueError(f"gear mesh {mesh.name!r}: spans node {node} twice (a mesh joins two different bodies)")
    count = sum(checks.coordinate_count(mbs, n, f"gear mesh {mesh.name!r}") for n in nodes)
    if count != len(mesh.shafts):
        raise ValueError(f"gear mesh {mesh.name!r}: its nodes have {count} coordinates, the mesh spans "
                         f"{len(mesh.shafts)} ({', '.join(mesh.shafts)})")
    return GearMeshItems(int(_mesh_object(mbs, nodes, mesh, symbolic, linear)), nodes, mesh)


def rigid_node(mbs, body_marker, role: str) -> int:
    """The ``NodeRigidBodyRxyz`` of a rigid-body marker (``MarkerNodeRigid`` or ``MarkerBodyRigid``).

    Raises
    ------
    ValueError, TypeError
        For a marker that does not exist, is of another kind, or sits on another node type.
    """
    data = checks.marker(mbs, body_marker, role, ("NodeRigid", "BodyRigid"))
    node = data["nodeNumber"] if "nodeNumber" in data else mbs.GetObject(data["bodyNumber"]).get("nodeNumber")
    if node is None:
        raise TypeError(f"{role}: marker {int(body_marker)} is on body {data['bodyNumber']}, "
                        "which has no rigid-body node")
    kind = checks.node_type(mbs, node, role)
    if kind != RIGID_NODE:
        raise TypeError(f"{role}: marker {int(body_marker)} is on a {kind} node; the mesh needs a NodeRigidBodyRxyz "
                        "(its third angle the spin about the body's z axis)")
    return int(node)


def spin_frame(mbs, node) -> tuple:
    """``(position, G)`` of a ``NodeRigidBodyRxyz`` at its reference: position [m] and ``G`` with the
    global small rotation ``phi = G d(angles)`` (its third column the spin axis)."""
    from exudyn.rigidBodyUtilities import RotXYZ2G

    reference = np.asarray(mbs.GetNode(int(node))["referenceCoordinates"], dtype=float)
    return reference[:3], np.asarray(RotXYZ2G(reference[3:]))


def mesh_rows(mbs, driver_node, driven_node, mesh: MeshParameters, pitch_point, direction) -> np.ndarray:
    """``(3, 12)``: the spins and the lateral approach of a rigid-body mesh over the two nodes' coordinates.

    The approach is ``w . (u_a - u_b)`` at the pitch point, ``u`` each body's displacement there from its
    translation and tilts (the spin is the mesh's own coordinate, so the position stays exact at any
    angle); ``w`` = ``direction``.

    Raises
    ------
    ValueError
        When ``w`` and the pitch point do not give each gear its base radius as the lever of its spin
        (the mesh's ``levers``), to 0.1 %.
    """
    w = np.asarray(direction, dtype=float)
    point = np.asarray(pitch_point, dtype=float)
    rows = np.zeros((3, 12))
    for k, (node, sign) in enumerate(((driver_node, 1.0), (driven_node, -1.0))):
        origin, g = spin_frame(mbs, node)
        arm = np.cross(point - origin, w)
        lever = sign * float(arm @ g[:, 2])
        if not math.isclose(lever, mesh.levers[k], rel_tol=1e-3):
            raise ValueError(f"gear mesh {mesh.name!r}: the direction and pitch point give the "
                             f"{('driver', 'driven')[k]} a spin lever of {lever:.6g} m, the mesh's is "
                             f"{mesh.levers[k]:.6g} m (w . (e_spin x r) must be +rb_driver and +rb_driven)")
        part = slice(6 * k, 6 * k + 6)
        rows[k, 6 * k + 5] = 1.0
        rows[2, part] = sign * np.concatenate([w, arm @ g[:, :2], [0.0]])
    return rows


def add_rigid_body_gear_mesh(mbs, driver_marker, driven_marker, mesh: MeshParameters, pitch_point, direction,
                             symbolic: bool = True, linear: bool = False) -> GearMeshItems:
    """Add a gear mesh between two rigid bodies: the 3D force ``F w`` at the working pitch point.

    Each body is an ``ObjectRigidBody`` on a ``NodeRigidBodyRxyz`` whose body z axis is its shaft axis,
    pointing so that its third angle turns in the gear's direction of rotation (a driven gear of an
    external pair: a body turned half a turn about x). The mesh adds a ``NodeGenericODE2`` of three
    coordinates, the two spins and the lateral approach ``w . (u_a - u_b)``, tied to the bodies by
    one linear ``ObjectConnectorCoordinateVector``, and the mesh force of :func:`add_gear_mesh` on it,
    so the deflection is ``rb_a theta_a - rb_b theta_b + w . (u_a - u_b)``: the driven body feels
    ``F w`` at the pitch point and the driver ``-F w``, with their moments and the torques
    ``-F rb``. Gyroscopic effects and large rotations come from the bodies; the approach is linear in
    their translations and tilts (small lateral motion).

    Parameters
    ----------
    mbs : exudyn.MainSystem
    driver_marker, driven_marker : int
        ``MarkerNodeRigid`` or ``MarkerBodyRigid`` markers on the two bodies.
    mesh : MeshParameters
        A fixed-axis pair's (:func:`pair_mesh`): two coordinates with levers ``(rb_a, -rb_b)``.
    pitch_point : array_like
        The working pitch point in global coordinates at the reference configuration [m].
    direction : array_like
        ``w = t + tan(beta_b) e``: the transverse line of action ``t`` (a unit vector along which the
        driver pushes the driven gear) plus the axial part of the normal force [-].
    symbolic, linear : bool
        As :func:`add_gear_mesh`.

    Returns
    -------
    GearMeshItems

    Raises
    ------
    ValueError, TypeError
        For a marker that does not exist or is not on a ``NodeRigidBodyRxyz``, two markers of one body,
        a mesh that is not a pair, or a direction and pitch point that do not fit its base radii.
    """
    from exudyn import itemInterface as ei

    role = f"gear mesh {mesh.name!r}"
    if len(mesh.shafts) != 2:
        raise ValueError(f"{role}: a rigid-body mesh joins a pair of gears, this mesh spans {len(mesh.shafts)} "
                         "coordinates")
    node_a, node_b = rigid_node(mbs, driver_marker, role), rigid_node(mbs, driven_marker, role)
    if node_a == node_b:
        raise ValueError(f"{role}: markers {int(driver_marker)} and {int(driven_marker)} are on one body "
                         f"(node {node_a}); a mesh joins two different bodies")
    rows = mesh_rows(mbs, node_a, node_b, mesh, pitch_point, direction)
    q0 = np.concatenate([mbs.GetNode(n)["initialCoordinates"] for n in (node_a, node_b)])
    v0 = np.concatenate([mbs.GetNode(n)["initialVelocities"] for n in (node_a, node_b)])
    coordinates = mbs.AddNode(ei.NodeGenericODE2(numberOfODE2Coordinates=3, referenceCoordinates=[0.0] * 3,
                                                 initialCoordinates=list(rows @ q0),
                                                 initialCoordinates_t=list(rows @ v0)))
    zeros = np.zeros((12, 12))
    bodies = mbs.AddObject(ei.ObjectGenericODE2(nodeNumbers=[node_a, node_b], massMatrix=zeros,
                                                stiffnessMatrix=zeros))
    markers = [mbs.AddMarker(ei.MarkerObjectODE2Coordinates(objectNumber=bodies)),
               mbs.AddMarker(ei.MarkerNodeCoordinates(nodeNumber=coordinates))]
    # measured in exudyn 1.13.6: the constraint holds q_1 = scalingMarker0 q_0 + offset for scalingMarker1 = I,
    # the markers giving the nodes' reference plus displacement coordinates
    reference = np.concatenate([mbs.GetNode(n)["referenceCoordinates"] for n in (node_a, node_b)])
    constraint = mbs.AddObject(ei.ObjectConnectorCoordinateVector(
        markerNumbers=markers, scalingMarker0=rows, scalingMarker1=np.eye(3), offset=list(-rows @ reference)))
    spanning = lateral_mesh(mesh)
    return GearMeshItems(int(_mesh_object(mbs, [coordinates], spanning, symbolic, linear)), (int(coordinates),),
                         spanning, int(coordinates), int(constraint), int(bodies), rows)

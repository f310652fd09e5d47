"""What every plugin item needs: checked item numbers, the ground, user functions kept alive.

Bad input to a plugin function (a node, marker or object number the system does not have, a
marker of the wrong kind, a mesh whose two ends are one body) raises a ``ValueError`` or
``TypeError`` whose one line names the item and what is wrong with it, before anything is added.

Example
-------
>>> import exudyn
>>> from exudyn import itemInterface as ei
>>> mbs = exudyn.SystemContainer().AddSystem()
>>> node = mbs.AddNode(ei.Node1D(referenceCoordinates=[0.0]))
>>> node_type(mbs, node, "shaft")
'1D'
>>> node_type(mbs, 7, "shaft")
Traceback (most recent call last):
...
ValueError: shaft: node 7 does not exist (the system has 1 node)
"""

from __future__ import annotations

from .user_functions import record_symbolic

KEEP = "pbmva_exudyn.exudyn_items"
"""Key in ``mbs.sys`` of the list that keeps the items' symbolic user functions alive as long as the system."""


def _count(n: int, what: str) -> str:
    return f"{n} {what}" + ("" if n == 1 else "s")


def _index(value, what: str, role: str) -> int:
    if isinstance(value, (bool, float, str, bytes)):
        raise TypeError(f"{role}: a {what} number must be an integer, got {value!r}")
    try:
        return int(value)
    except (TypeError, ValueError):
        raise TypeError(f"{role}: a {what} number must be an integer, got {value!r}") from None


def node_type(mbs, node, role: str) -> str:
    """The exudyn ``nodeType`` of ``node`` (``"1D"``, ``"RigidBodyRxyz"``, ...).

    Raises
    ------
    ValueError
        ``"<role>: node N does not exist (the system has M nodes)"``.
    """
    number = _index(node, "node", role)
    count = mbs.systemData.NumberOfNodes()
    if not 0 <= number < count:
        raise ValueError(f"{role}: node {number} does not exist (the system has {_count(count, 'node')})")
    return mbs.GetNode(number)["nodeType"]


def marker(mbs, marker_number, role: str, kinds=None) -> dict:
    """The exudyn dictionary of a marker, checked to exist and, if ``kinds`` is given, to be of one of them.

    Raises
    ------
    ValueError
        For a marker the system does not have.
    TypeError
        For a marker of another type than ``kinds`` (exudyn ``markerType`` names).
    """
    number = _index(marker_number, "marker", role)
    count = mbs.systemData.NumberOfMarkers()
    if not 0 <= number < count:
        raise ValueError(f"{role}: marker {number} does not exist (the system has {_count(count, 'marker')})")
    data = mbs.GetMarker(number)
    if kinds and data["markerType"] not in kinds:
        raise TypeError(f"{role}: marker {number} is a {data['markerType']} marker, expected "
                        f"{' or '.join(kinds)}")
    return data


def coordinate_count(mbs, node, role: str) -> int:
    """Number of coordinates of an existing node (from its reference coordinates; before ``Assemble``)."""
    node_type(mbs, node, role)
    data = mbs.GetNode(int(node))
    return int(data.get("numberOfODE2Coordinates") or len(data["referenceCoordinates"]))


def ground_coordinate_marker(mbs) -> int:
    """A ``MarkerNodeCoordinate`` on a ``NodePointGround`` of the system: the one the items share.

    Made on the first call and kept in ``mbs.sys``, so every item references the same ground.
    """
    from exudyn import itemInterface as ei

    store = mbs.sys.setdefault(KEEP, {"keep": []})
    if "ground" not in store:
        ground = mbs.AddNode(ei.NodePointGround())
        store["ground"] = int(mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=ground, coordinate=0)))
    return store["ground"]


def ground_point_marker(mbs, position) -> int:
    """A ``MarkerBodyPosition`` on an ``ObjectGround`` at a global position [m] (the housing side of a bearing)."""
    from exudyn import itemInterface as ei

    store = mbs.sys.setdefault(KEEP, {"keep": []})
    if "ground_object" not in store:
        store["ground_object"] = int(mbs.AddObject(ei.ObjectGround()))
    return int(mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=store["ground_object"],
                                                   localPosition=[float(x) for x in position])))


def user_function(mbs, function, name: str, item_type: str, symbolic: bool, vector_size=None):
    """``function`` as a Python user function, or recorded as an exudyn symbolic one (kept alive in ``mbs.sys``).

    Parameters
    ----------
    function : callable
        Written against a :class:`~pbmva_exudyn.exudyn_items.user_functions.Kit` of the same ``symbolic``.
    name : str
        The exudyn user-function field (``"forceUserFunction"``, ``"springForceUserFunction"``, ...).
    item_type : str
        The exudyn item type (``"ObjectGenericODE2"``, ``"ObjectConnectorCoordinateSpringDamper"``, ...).
    symbolic : bool
    vector_size : int, optional
        Size of the vector arguments (a GenericODE2's coordinates).
    """
    if not symbolic:
        return function
    recorded, *keep = record_symbolic(mbs, function, name, item_type, vector_size)
    mbs.sys.setdefault(KEEP, {"keep": []})["keep"].append((recorded, keep))
    return recorded

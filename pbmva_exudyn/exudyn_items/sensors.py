"""Sensors of a plugin mesh: its contact force and its deflection, as exudyn ``SensorUserFunction`` items.

A sensor reads the coordinates of the mesh's nodes and evaluates the mesh's own numpy definition
(:meth:`~pbmva_exudyn.drivetrain.plant.gear_pair.MeshParameters.contact_force`, ``deflection``): a Python
call per stored sample, not per step or Newton iteration (set the sensors' write period). The force
at the stiffness jumps between samples is in :func:`mesh_force_history` (``switch=True``).

Example
-------
>>> import exudyn
>>> from exudyn import itemInterface as ei
>>> from pbmva_exudyn.gears.geometry import GearGeometry
>>> from pbmva_exudyn.exudyn_items.mesh import add_gear_mesh, pair_mesh
>>> mesh = pair_mesh("stage", GearGeometry(25, 0.008, 0.02), GearGeometry(120, 0.008, 0.02), damping=48.5e3)
>>> mbs = exudyn.SystemContainer().AddSystem()
>>> spins = [mbs.AddNode(ei.Node1D(referenceCoordinates=[0.0], initialCoordinates=[q])) for q in (1e-4, 0.0)]
>>> for node in spins:
...     _ = mbs.AddObject(ei.ObjectRotationalMass1D(nodeNumber=node, inertia=1.0))
>>> items = add_gear_mesh(mbs, spins, mesh)
>>> force = add_mesh_force_sensor(mbs, items)
>>> mbs.Assemble()
>>> round(mbs.GetSensorValues(force) / 1e3, 1)  # K_m rb_a 1e-4 rad [kN]
4.4
"""

from __future__ import annotations

import numpy as np

from . import checks
from .mesh import GearMeshItems


def _state(mbs, items: GearMeshItems, configuration):
    import exudyn

    output = exudyn.OutputVariableType
    q = np.concatenate([np.atleast_1d(mbs.GetNodeOutput(n, output.Coordinates, configuration)) for n in items.nodes])
    q_t = np.concatenate([np.atleast_1d(mbs.GetNodeOutput(n, output.Coordinates_t, configuration))
                          for n in items.nodes])
    return list(q), list(q_t)


def _sensor(mbs, items: GearMeshItems, value, store: bool, name: str) -> int:
    from exudyn import itemInterface as ei

    if not isinstance(items, GearMeshItems):
        raise TypeError(f"{name} sensor: needs the GearMeshItems of add_gear_mesh, got {type(items).__name__}")
    for node in items.nodes:
        checks.node_type(mbs, node, f"{name} sensor of gear mesh {items.mesh.name!r}")

    def sensor(mbs, t, sensorNumbers, factors, configuration):
        return [float(value(*_state(mbs, items, configuration)))]
    mbs.sys.setdefault(checks.KEEP, {"keep": []})["keep"].append(sensor)
    return int(mbs.AddSensor(ei.SensorUserFunction(sensorNumbers=[], factors=[], sensorUserFunction=sensor,
                                                   storeInternal=store, writeToFile=False)))


def add_mesh_force_sensor(mbs, items: GearMeshItems, store: bool = True) -> int:
    """Add a sensor of a mesh's contact force ``F`` [N] (``mbs.GetSensorStoredData`` with ``store``)."""
    mesh = items.mesh
    return _sensor(mbs, items, lambda q, q_t: mesh.contact_force(q, q_t), store, "mesh force")


def add_mesh_deflection_sensor(mbs, items: GearMeshItems, store: bool = True) -> int:
    """Add a sensor of a mesh's deflection along the line of action less backlash, ``delta`` [m]."""
    mesh = items.mesh
    return _sensor(mbs, items, lambda q, q_t: mesh.deflection(q), store, "mesh deflection")


def mesh_force_history(items: GearMeshItems, time, coordinates, velocities, switch: bool = True) -> np.ndarray:
    """The contact force at stored samples [N], and with ``switch`` also on both sides of every stiffness jump
    between them (where the force's extremes sit, see
    :meth:`~pbmva_exudyn.drivetrain.plant.gear_pair.MeshParameters.switch_forces`).

    Parameters
    ----------
    items : GearMeshItems
    time : array
        [s]
    coordinates, velocities : sequence of arrays
        Each coordinate of ``items.mesh.shafts`` over time (its node sensors), and its rate.
    """
    mesh = items.mesh
    force = np.asarray(mesh.contact_force(list(coordinates), list(velocities)), dtype=float)
    if not switch:
        return force
    return np.concatenate([force, mesh.switch_forces(time, *coordinates, *velocities)])

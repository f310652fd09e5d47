"""The plugin: this project's drivetrain items added to a user's own exudyn system.

Exudyn's idiom is ``mbs.Create...``: helpers that add nodes, objects, markers and loads to the user's
``MainSystem`` and return their numbers. These functions do the same for what this project models,
between nodes or rigid-body markers the user made:

- :mod:`.mesh`: the gear mesh (time-varying stiffness, damping, contact loss, backlash) on 1-DOF spins
  or between rigid bodies (the 3D force at the working pitch point, with the helical axial part);
- :mod:`.magnetic_spring`: a magnetic spring (the PBMVA's torque ``A sin(n theta + phi)``, and at 6 DOF
  its coupling's radial and axial stiffness);
- :mod:`.tmd`: a torsional tuned mass damper;
- :mod:`.drives`: the PI speed-controlled motor, an ideal speed source and a load torque;
- :mod:`.bearings`: a bearing of a rigid shaft body to the housing;
- :mod:`.sensors`: the mesh force and deflection.

Each returns the item numbers (a small dataclass where there are several). The nonlinear parts are
exudyn symbolic user functions, expression trees evaluated in C++ with no Python per step
(``symbolic=False`` gives the same functions as plain Python ones, the cross-check). The project's own
builders (:mod:`pbmva_exudyn.drivetrain.build`) make their systems with these same functions.

Example
-------
>>> import exudyn
>>> from exudyn import itemInterface as ei
>>> from pbmva_exudyn import exudyn_items as items
>>> mbs = exudyn.SystemContainer().AddSystem()
>>> node = mbs.AddNode(ei.Node1D(referenceCoordinates=[0.0], initialVelocities=[104.7]))
>>> _ = mbs.AddObject(ei.ObjectRotationalMass1D(nodeNumber=node, inertia=1.0))
>>> shaft = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=node, coordinate=0))
>>> spring = items.add_magnetic_spring(mbs, shaft, amplitude=1200.0, pole_pairs=25, phase=0.3)
>>> type(spring).__name__
'MagneticSpringItems'
"""

from .bearings import BearingItems, add_bearing, add_shaft_bearings
from .drives import add_load_torque, add_pi_speed_motor, add_speed_source
from .magnetic_spring import MagneticSpringItems, add_magnetic_spring
from .mesh import GearMeshItems, add_gear_mesh, add_rigid_body_gear_mesh, pair_mesh
from .sensors import add_mesh_deflection_sensor, add_mesh_force_sensor, mesh_force_history
from .tmd import TmdItems, add_torsional_tmd

__all__ = ["BearingItems", "GearMeshItems", "MagneticSpringItems", "TmdItems", "add_bearing", "add_gear_mesh",
           "add_shaft_bearings",
           "add_load_torque", "add_magnetic_spring", "add_mesh_deflection_sensor", "add_mesh_force_sensor",
           "add_pi_speed_motor", "add_rigid_body_gear_mesh", "add_speed_source", "add_torsional_tmd",
           "mesh_force_history", "pair_mesh"]

"""The plugin for exudyn users (pbmva_exudyn.exudyn_items): a plain exudyn script with the project's items
gives the CLI's answer, and bad input gives one clear line."""

import ast
import json
import math
import pathlib
import subprocess
import sys

import exudyn
import exudyn.utilities
import numpy as np
import pytest
from exudyn import itemInterface as ei

from pbmva_exudyn import exudyn_items as items
from pbmva_exudyn.gears.geometry import GearGeometry

ROOT = pathlib.Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "exudyn_plugin_pair.py"


def _mesh():
    return items.pair_mesh("stage", GearGeometry(25, 0.008, 0.02), GearGeometry(120, 0.008, 0.02), damping=48.5e3)


def _spins(mbs, count=2):
    nodes = [mbs.AddNode(ei.Node1D(referenceCoordinates=[0.0])) for _ in range(count)]
    for node in nodes:
        mbs.AddObject(ei.ObjectRotationalMass1D(nodeNumber=node, inertia=1.0))
    return nodes, [mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=n, coordinate=0)) for n in nodes]


def _rigid_body(mbs, z, flip=False):
    body = mbs.CreateRigidBody(referencePosition=[0.0, 0.0, z], nodeType=exudyn.NodeType.RotationRxyz,
                               referenceRotationMatrix=np.diag([1.0, -1.0, -1.0]) if flip else np.eye(3),
                               inertia=exudyn.utilities.InertiaCylinder(7700.0, 0.02, 0.1, 2))
    return body, mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=body))


def test_the_plugin_example_equals_the_cli(tmp_path):
    """examples/exudyn_plugin_pair.py (its own SystemContainer, nodes and solve; no builder, no scenarios)
    against ``pbmva simulate wind_turbine``: the contact-force p2p within 0.5 %."""
    source = EXAMPLE.read_text()
    imported = {n.module if isinstance(n, ast.ImportFrom) else a.name for n in ast.walk(ast.parse(source))
                if isinstance(n, (ast.Import, ast.ImportFrom)) for a in n.names}
    assert not [m for m in imported if m.startswith("pbmva_exudyn.drivetrain") or "scenario" in m], imported
    assert "SolveDynamic" in source and "SystemContainer()" in source
    subprocess.run([sys.executable, str(EXAMPLE), "--json", str(tmp_path / "plugin.json")], check=True,
                   capture_output=True, cwd=tmp_path)
    subprocess.run([sys.executable, "-m", "pbmva_exudyn", "simulate", "wind_turbine", "--json",
                    str(tmp_path / "cli.json")], check=True, capture_output=True, cwd=ROOT)
    plugin = json.loads((tmp_path / "plugin.json").read_text())["contact_force_p2p_N"]
    cli = json.loads((tmp_path / "cli.json").read_text())["contact_force_p2p_N"]
    assert plugin == pytest.approx(cli, rel=0.005)


def test_symbolic_and_python_mesh_give_the_same_run():
    """The plugin mesh's two paths, the recorded expression tree and the plain Python function, integrate alike."""
    finals = []
    for symbolic in (True, False):
        mbs = exudyn.SystemContainer().AddSystem()
        nodes = [mbs.AddNode(ei.Node1D(referenceCoordinates=[0.0], initialCoordinates=[q], initialVelocities=[w]))
                 for q, w in ((1e-4, 104.7), (0.0, 21.8))]
        for node, inertia in zip(nodes, (1.02, 97.8)):
            mbs.AddObject(ei.ObjectRotationalMass1D(nodeNumber=node, inertia=inertia))
        items.add_gear_mesh(mbs, nodes, _mesh(), symbolic=symbolic)
        mbs.Assemble()
        settings = exudyn.SimulationSettings()
        settings.timeIntegration.numberOfSteps, settings.timeIntegration.endTime = 200, 2e-3
        settings.timeIntegration.verboseMode = 0
        settings.solution.file.write = False
        mbs.SolveDynamic(settings)
        finals.append(np.array(mbs.systemData.GetODE2Coordinates()))
    assert finals[0] == pytest.approx(finals[1], rel=1e-9, abs=1e-12)
    assert finals[0][0] > 0.2


def test_mesh_force_sensor_reads_the_force():
    mbs = exudyn.SystemContainer().AddSystem()
    nodes = [mbs.AddNode(ei.Node1D(referenceCoordinates=[0.0], initialCoordinates=[q])) for q in (1e-4, 2e-5)]
    for node in nodes:
        mbs.AddObject(ei.ObjectRotationalMass1D(nodeNumber=node, inertia=1.0))
    mesh = _mesh()
    mesh_items = items.add_gear_mesh(mbs, nodes, mesh)
    force = items.add_mesh_force_sensor(mbs, mesh_items)
    deflection = items.add_mesh_deflection_sensor(mbs, mesh_items)
    mbs.Assemble()
    assert float(mbs.GetSensorValues(deflection)) == pytest.approx(mesh.deflection(1e-4, 2e-5), rel=1e-12)
    assert float(mbs.GetSensorValues(force)) == pytest.approx(float(mesh.contact_force([1e-4, 2e-5], [0, 0])),
                                                              rel=1e-12)


def test_a_tmd_and_drives_add_their_items():
    mbs = exudyn.SystemContainer().AddSystem()
    nodes, markers = _spins(mbs)
    tmd = items.add_torsional_tmd(mbs, markers[0], 0.9, 4.6e6, 990.0)
    source = items.add_speed_source(mbs, markers[1], (0.0, 1.0), (0.0, 10.0))
    assert [int(m) for m in mbs.GetObject(tmd.spring)["markerNumbers"]] == [int(markers[0]), tmd.marker]
    assert mbs.GetObject(source.constraint)["objectType"] == "ConnectorCoordinate"


@pytest.mark.parametrize("case, message", [
    ("missing node", "gear mesh 'stage': node 9 does not exist (the system has 3 nodes)"),
    ("one node twice", "gear mesh 'stage': spans node 0 twice (a mesh joins two different bodies)"),
    ("missing marker", "load torque: marker 5 does not exist (the system has 3 markers)"),
    ("float marker", "magnetic spring: a marker number must be an integer, got 1.0"),
    ("wrong marker kind", "gear mesh 'stage': marker 0 is a NodeCoordinate marker, expected NodeRigid or BodyRigid"),
    ("one body twice",
     "gear mesh 'stage': markers 2 and 3 are on one body (node 2); a mesh joins two different bodies"),
    ("missing body marker", "bearing: marker 17 does not exist (the system has 3 markers)"),
])
def test_bad_input_gives_one_clear_line(case, message):
    mbs = exudyn.SystemContainer().AddSystem()
    nodes, markers = _spins(mbs)
    mesh = _mesh()
    body, body_marker = _rigid_body(mbs, 0.0)
    calls = {
        "missing node": lambda: items.add_gear_mesh(mbs, [nodes[0], 9], mesh),
        "one node twice": lambda: items.add_gear_mesh(mbs, [nodes[0], nodes[0]], mesh),
        "missing marker": lambda: items.add_load_torque(mbs, 5, 100.0),
        "float marker": lambda: items.add_magnetic_spring(mbs, 1.0, 100.0, 25, 0.0),
        "wrong marker kind": lambda: items.add_rigid_body_gear_mesh(mbs, markers[0], markers[1], mesh,
                                                                    [0.1, 0, 0], [0, 1, 0]),
        "one body twice": lambda: items.add_rigid_body_gear_mesh(
            mbs, body_marker, mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=body)), mesh, [0.1, 0, 0], [0, 1, 0]),
        "missing body marker": lambda: items.add_bearing(mbs, 17, 0.0, 1e9),
    }
    with pytest.raises((ValueError, TypeError)) as err:
        calls[case]()
    assert str(err.value) == message
    assert "\n" not in str(err.value)


def test_a_rigid_mesh_whose_geometry_misses_the_base_radius_says_so():
    mbs = exudyn.SystemContainer().AddSystem()
    mesh = _mesh()
    _, a = _rigid_body(mbs, 0.0)
    _, b = _rigid_body(mbs, 0.0, flip=True)
    with pytest.raises(ValueError, match=r"gear mesh 'stage': the direction and pitch point give the driver a spin "
                                         r"lever of 0\.05 m, the mesh's is 0\.0939\d* m"):
        items.add_rigid_body_gear_mesh(mbs, a, b, mesh, [0.05, 0.0, 0.0], [0.0, 1.0, 0.0])
    assert math.isfinite(mesh.k_ave)


@pytest.mark.parametrize("bearings", [
    [(0.0, 8.2e8, 1.3e8, 1.7e5, 4.2e4, 453.0, 34.3), (0.3, 4.65e8, 6.7e7, 1.7e5, 4.2e4, 453.0, 34.3)],
    [(0.1, 5e8, 1e8, 2e5, 4e4, 400.0, 30.0)],
    [(-0.2, 5e8, 0.0, 0.0, 0.0, 0.0, 0.0), (0.2, 5e8, 1e8, 0.0, 0.0, 0.0, 0.0)],
])
def test_shaft_bearings_keep_the_summed_stiffness_and_damping(bearings):
    """The fewest connectors of add_shaft_bearings have the bearings' 5x5 stiffness and damping exactly."""
    from pbmva_exudyn.drivetrain.description.bearings import point_matrix
    from pbmva_exudyn.exudyn_items.bearings import support_points

    points = support_points(bearings)
    for columns, part in (((1, 2, 3), 1), ((4, 5, 6), 2)):
        wanted = sum(point_matrix(b[0], *(b[i] for i in columns)) for b in bearings)
        got = sum(point_matrix(p[0], p[part][0], p[part][2], 0.0) for p in points)
        assert np.allclose(got, wanted, rtol=1e-12, atol=1e-9 * np.max(np.abs(wanted)) + 1e-12)
    assert len(points) <= 4

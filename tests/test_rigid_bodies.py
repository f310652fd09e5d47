"""The 6-DOF level on exudyn rigid bodies (RigidBodySystem, bodies = "rigid"): against the linear lateral
model at zero speed, the whirl closed form of a spinning disc, energy conservation, and the nominal run."""

import dataclasses
import math

import exudyn
import exudyn.utilities
import numpy as np
import pytest
import scipy.linalg
from exudyn import itemInterface as ei

from pbmva_exudyn import exudyn_items as items
from pbmva_exudyn.drivetrain.build.rigid_builder import RigidBodySystem, build_level
from pbmva_exudyn.drivetrain.description import components as c
from pbmva_exudyn.drivetrain.files.model_file import load_model
from pbmva_exudyn.drivetrain.plant.lateral_model import gyroscopic_matrix, sixdof_linear_model
from pbmva_exudyn.drivetrain.plant.statics import InitialState, static_state
from pbmva_exudyn.drivetrain.solve.scenarios import nominal_drivetrain
from pbmva_exudyn.gears.geometry import GearGeometry

MODEL = "models/wind_turbine_bearings.toml"


@pytest.fixture(scope="module")
def model():
    return load_model(MODEL)


def _frequencies(mass, stiffness):
    values = np.sort(np.abs(scipy.linalg.eigvals(stiffness, mass).real))
    return np.sqrt(values) / (2 * math.pi)


def _helical(drivetrain, degrees):
    """The drivetrain with both gears of its pair at a helix angle."""
    out = []
    for e in drivetrain.elements:
        if isinstance(e, c.Gear):
            e = dataclasses.replace(e, geometry=dataclasses.replace(e.geometry, helix_angle=math.radians(degrees)))
        out.append(e)
    return c.Drivetrain(drivetrain.name, tuple(out))


@pytest.mark.parametrize("helix_deg", [0.0, 15.0])
def test_rigid_bodies_at_rest_have_the_linear_lateral_models_modes(model, helix_deg):
    """Linearised by exudyn at zero speed (projected on the mesh constraints), the rigid-body system's
    undamped modes are those of the linear lateral model within 0.1 % (spur and 15 deg helical)."""
    dt = _helical(model.drivetrain, helix_deg).with_constant_stiffness() if helix_deg else \
        model.drivetrain.with_constant_stiffness()
    zeros = {s: 0.0 for s in dt.shafts}
    system = RigidBodySystem(dt, InitialState(dict(zeros), dict(zeros)), "linear")
    m, k, _ = system.mbs.ComputeLinearizedSystem(exudyn.SimulationSettings(), projectIntoConstraintNullspace=True)[:3]
    linear = sixdof_linear_model(dt)
    rigid, reference = _frequencies(m, k), _frequencies(linear.mass, linear.stiffness)
    assert len(rigid) == len(reference) == 12
    assert rigid[0] < 1e-3 and reference[0] < 1e-3  # the free spin of the pair
    assert rigid[1:] == pytest.approx(reference[1:], rel=1e-3)


def test_rigid_bodies_carry_the_absorbers_like_the_linear_level(model):
    """A magnetic spring (rotor inertia, its coupling's negative radial and axial stiffness at its rotor) and a
    TMD on the pinion shaft: the rigid-body system at rest has the linear lateral model's modes within 0.1 %."""
    # phase pi/2: no torsional stiffness n A cos(phi) at the rest angle (the linear model leaves the torque out)
    spring = c.MagneticSpring("n25", "fast", 1237.0, 25, math.pi / 2, rotor_inertia=0.04, position=0.25)
    tmd = c.TunedMassDamper("tmd", "fast", 0.9, 4.6e6, 0.0)
    dt = model.drivetrain.replace(add=(spring, tmd)).with_constant_stiffness()
    zeros = {s: 0.0 for s in dt.shafts}
    system = RigidBodySystem(dt, InitialState(dict(zeros, tmd=0.0), dict(zeros, tmd=0.0)), "linear")
    m, k, _ = system.mbs.ComputeLinearizedSystem(exudyn.SimulationSettings(), projectIntoConstraintNullspace=True)[:3]
    linear = sixdof_linear_model(dt)
    rigid, reference = _frequencies(m, k), _frequencies(linear.mass, linear.stiffness)
    assert len(rigid) == len(reference) == 13
    assert rigid[1:] == pytest.approx(reference[1:], rel=1e-3)


@pytest.mark.parametrize("rpm", [0.0, 6000.0, 30000.0])
def test_a_spinning_disc_whirls_as_the_closed_form(rpm):
    """A rigid disc on two bearings (the plugin's add_bearing): its tilting modes split into forward and
    backward whirl, ``J_t w^2 -+ J_p W w - k_t = 0`` with ``k_t = 2 k L^2``; the translations stay at
    ``sqrt(2 k / m)``."""
    rho, radius, width, span, k = 7700.0, 0.15, 0.04, 0.1, 1e8
    inertia = exudyn.utilities.InertiaCylinder(rho, width, radius, 2)
    mass, transverse, polar = inertia.Mass(), inertia.Inertia()[0, 0], inertia.Inertia()[2, 2]
    spin = rpm * math.pi / 30
    mbs = exudyn.SystemContainer().AddSystem()
    body = mbs.CreateRigidBody(referencePosition=[0.0, 0.0, 0.0], nodeType=exudyn.NodeType.RotationRxyz,
                               inertia=inertia, initialAngularVelocity=[0.0, 0.0, spin])
    marker = mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=body))
    for z in (-span, span):
        items.add_bearing(mbs, marker, z, k, axial_stiffness=2.5e7)
    mbs.Assemble()
    m, kk, d = mbs.ComputeLinearizedSystem(exudyn.SimulationSettings())[:3]
    n = len(m)
    state = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(m, kk), -np.linalg.solve(m, d)]])
    eig = np.linalg.eigvals(state)
    frequencies = np.sort(eig.imag[eig.imag > 1e-6]) / (2 * math.pi)
    tilt = 2 * k * span**2
    root = math.sqrt((polar * spin) ** 2 + 4 * transverse * tilt)
    forward, backward = ((polar * spin + root) / (2 * transverse), (-polar * spin + root) / (2 * transverse))
    lateral = math.sqrt(2 * k / mass)
    expected = sorted([forward, backward, lateral, lateral, math.sqrt(2.5e7 * 2 / mass)])
    assert frequencies == pytest.approx(np.array(expected) / (2 * math.pi), rel=1e-6)
    if rpm:
        assert forward > backward


@pytest.mark.parametrize("rpm", [1000.0, 20000.0])
def test_spinning_rigid_bodies_have_the_campbell_models_modes(model, rpm):
    """Linearised by exudyn while spinning, the undamped rigid-body system's modes (gyroscopic terms from the
    bodies) are those of the linear lateral model with ``w G`` (lateral_model.gyroscopic_matrix, the Campbell
    diagram's model) to 1e-9: at 20 000 rpm the tilting pair splits 2923/7811 -> 7494/8145 Hz."""
    dt = _undamped(model.drivetrain)
    speed = rpm * math.pi / 30
    start = InitialState({"fast": 0.0, "slow": 0.0}, {"fast": speed, "slow": speed * 25 / 120})
    system = RigidBodySystem(dt, start, "linear")
    m, k, d = system.mbs.ComputeLinearizedSystem(exudyn.SimulationSettings(), projectIntoConstraintNullspace=True)[:3]
    linear = sixdof_linear_model(dt)
    rigid = _damped_frequencies(m, k, d)
    gyroscopic = speed * gyroscopic_matrix(dt, "fast")
    reference = _damped_frequencies(linear.mass, linear.stiffness, linear.damping + gyroscopic)
    assert len(rigid) == len(reference) == 11
    assert rigid == pytest.approx(reference, rel=1e-9)


def _damped_frequencies(mass, stiffness, damping):
    n = len(mass)
    state = np.block([[np.zeros((n, n)), np.eye(n)],
                      [-np.linalg.solve(mass, stiffness), -np.linalg.solve(mass, damping)]])
    eig = np.linalg.eigvals(state)
    return np.sort(eig.imag[eig.imag > 1e-3]) / (2 * math.pi)


def _undamped(drivetrain):
    out = []
    for e in drivetrain.elements:
        if isinstance(e, c.GearMesh):
            e = dataclasses.replace(e, damping_ratio=0.0)
        elif isinstance(e, c.Bearing):
            e = dataclasses.replace(e, radial_damping=0.0, axial_damping=0.0, tilting_damping=0.0)
        out.append(e)
    return c.Drivetrain(drivetrain.name, tuple(out)).with_constant_stiffness()


def test_an_undamped_rigid_body_run_conserves_energy(model):
    """Spinning at 1000 rpm with a mesh deflection and no damping, drives or ripple: the rigid bodies' exact
    kinetic energy (spin-tilt coupling included) plus the elastic energy stays within 1e-4 of its start
    under generalized-alpha without numerical damping."""
    dt = _undamped(model.drivetrain)
    speed = 1000 * math.pi / 30
    ratio = 25 / 120
    initial = InitialState({"fast": 2e-4, "slow": 0.0}, {"fast": speed, "slow": speed * ratio})
    system = RigidBodySystem(dt, initial, "linear")
    raw = system.solve(end_time=0.02, step=2e-6, spectral_radius=1.0, newton_tolerance=1e-10)
    energy = system.energy(raw)
    swing = np.ptp(energy) / energy[0]
    assert swing < 1e-4
    # the run did move: the mesh and the bearings exchanged energy with the spins
    assert np.ptp(raw.angles["stage.lateral"]) > 1e-7


def test_the_nominal_rigid_body_run_is_the_linear_lateral_run_but_for_the_gyroscopic_terms(model):
    """At 1000 rpm: without polar inertia in the bodies the rigid-body run is the linear lateral run (contact
    and bearing forces within 0.1 %); with it the wheel's gyroscopic coupling (blank J_p 12.8 kg m^2 at 21.8
    rad/s against J_d 6.4 kg m^2) moves the intermediate-shaft bearing forces by about 2 %, the pinion's
    bearings and the contact force by less than 0.1 %."""
    dt, _ = nominal_drivetrain(model.drivetrain, model.operating_point, model.controller)
    start = static_state(dt, "fast", model.operating_point.speed)
    runs = {}
    for name, system in (("linear", build_level(dt, start, dofs=6, bodies="linear")),
                         ("rigid", build_level(dt, start, dofs=6, bodies="rigid")),
                         ("no gyroscopic", RigidBodySystem(dt, start, gyroscopic=False))):
        raw = system.solve(end_time=0.02, step=1e-5)
        force = system.meshes[0].contact_force(raw.angles, raw.speeds)
        runs[name] = (force[500:], {b: {k: v[500:] for k, v in parts.items()}
                                    for b, parts in system.bearing_forces(raw).items()})
    assert isinstance(build_level(dt, start, dofs=6, bodies="rigid"), RigidBodySystem)
    f_lin, b_lin = runs["linear"]
    for name, (force, bearings) in runs.items():
        assert np.ptp(force) == pytest.approx(np.ptp(f_lin), rel=1e-3), name
        assert sorted(bearings) == sorted(b_lin) == ["HS-A", "HS-B", "IMS-A", "IMS-B"]
    for b in b_lin:
        for part in ("radial_x", "radial_y"):
            reference = np.ptp(b_lin[b][part])
            assert np.ptp(runs["no gyroscopic"][1][b][part]) == pytest.approx(reference, rel=1e-3), (b, part)
            moved = abs(np.ptp(runs["rigid"][1][b][part]) / reference - 1)
            assert moved < (0.03 if b.startswith("IMS") else 1e-3), (b, part, moved)
    assert abs(np.ptp(runs["rigid"][1]["IMS-A"]["radial_x"]) / np.ptp(b_lin["IMS-A"]["radial_x"]) - 1) > 0.005


def test_bodies_must_be_linear_or_rigid(model):
    dt, _ = nominal_drivetrain(model.drivetrain, model.operating_point, model.controller)
    with pytest.raises(ValueError, match=r"^bodies must be one of \('linear', 'rigid'\), got 'flexible'$"):
        build_level(dt, static_state(dt, "fast", 100.0), dofs=6, bodies="flexible")


def test_a_rigid_mesh_between_two_bodies_of_the_users_own_system():
    """The plugin's rigid-body mesh in a system made by hand: two discs on bearings; the static mesh force
    under a torque equals torque / base radius."""
    pinion, wheel = GearGeometry(25, 0.008, 0.02), GearGeometry(120, 0.008, 0.02)
    mesh = items.pair_mesh("stage", pinion, wheel, damping_ratio=0.1, constant_stiffness=True)  # K_m = K_ave
    alpha = math.radians(20.0)
    mbs = exudyn.SystemContainer().AddSystem()
    markers, nodes = [], []
    for x, flip, gear in ((0.0, False, pinion), (pinion.pitch_radius + wheel.pitch_radius, True, wheel)):
        inertia = exudyn.utilities.InertiaCylinder(7700.0, 0.02, gear.pitch_radius, 2)
        body = mbs.CreateRigidBody(referencePosition=[x, 0.0, 0.0], nodeType=exudyn.NodeType.RotationRxyz,
                                   referenceRotationMatrix=np.diag([1.0, -1.0, -1.0]) if flip else np.eye(3),
                                   inertia=inertia)
        markers.append(mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=body)))
        nodes.append(mbs.GetObject(body)["nodeNumber"])
        for z in (-0.1, 0.1):
            items.add_bearing(mbs, markers[-1], z, 5e8, axial_stiffness=1e8)
    mesh_items = items.add_rigid_body_gear_mesh(mbs, markers[0], markers[1], mesh, [pinion.pitch_radius, 0.0, 0.0],
                                                [math.sin(alpha), math.cos(alpha), 0.0], linear=True)
    force = items.add_mesh_force_sensor(mbs, mesh_items)
    driven = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=nodes[1], coordinate=5))
    items.add_load_torque(mbs, driven, 1000.0)
    held = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=nodes[0], coordinate=5))
    items.add_speed_source(mbs, held, (0.0,), (0.0,))
    mbs.Assemble()
    settings = exudyn.SimulationSettings()
    settings.solution.file.write = False  # else exudyn writes solution/ into the working folder
    mbs.SolveStatic(settings)
    assert float(mbs.GetSensorValues(force)) == pytest.approx(1000.0 / mesh.driven_radius, rel=1e-6)


def test_rigid_bodies_need_six_dof(model):
    dt, _ = nominal_drivetrain(model.drivetrain, model.operating_point, model.controller)
    with pytest.raises(ValueError, match=r"^bodies = 'rigid' is the 6-DOF level's: it needs dofs = 6$"):
        build_level(dt, static_state(dt, "fast", 100.0), dofs=1, bodies="rigid")


def test_the_cli_simulates_on_rigid_bodies(tmp_path):
    """``pbmva simulate MODEL --bodies rigid`` at the model's dofs = 6 records the bodies and gives the linear
    level's contact-force p2p within 0.1 %; at 1 DOF it is refused in one line (exit 2)."""
    import json
    import subprocess
    import sys

    runs = {}
    for bodies in ("linear", "rigid"):
        out = tmp_path / f"{bodies}.json"
        subprocess.run([sys.executable, "-m", "pbmva_exudyn", "simulate", MODEL, "--bodies", bodies, "--json",
                        str(out)], check=True, capture_output=True)
        runs[bodies] = json.loads(out.read_text())
    assert runs["rigid"]["bodies"] == "rigid" and "bodies" not in runs["linear"]
    assert runs["rigid"]["contact_force_p2p_N"] == pytest.approx(runs["linear"]["contact_force_p2p_N"], rel=1e-3)
    done = subprocess.run([sys.executable, "-m", "pbmva_exudyn", "simulate", "wind_turbine", "--bodies", "rigid"],
                          capture_output=True, text=True)
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        "pbmva: error: --bodies rigid: rigid bodies are the 6-DOF level's; add --dofs 6 (or [model] dofs = 6)"]


def test_model_files_choose_the_bodies(tmp_path):
    from pbmva_exudyn.drivetrain.files.model_file import ModelFileError

    text = open(MODEL).read()
    assert 'dofs = 6\n' in text
    rigid = tmp_path / "rigid.toml"
    rigid.write_text(text.replace('dofs = 6\n', 'dofs = 6\nbodies = "rigid"\n', 1))
    assert load_model(rigid).bodies == "rigid" and load_model(MODEL).bodies == "linear"
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace('dofs = 6\n', 'dofs = 6\nbodies = "flexible"\n', 1))
    with pytest.raises(ModelFileError) as err:
        load_model(bad)
    assert "model.bodies = 'flexible': must be 'linear' (the linear lateral model) or 'rigid'" in str(err.value)
    assert "\n" not in str(err.value)


def test_a_two_stage_gearbox_on_rigid_bodies_has_the_linear_models_modes():
    """The two-stage example on bearings (a shaft with two meshes, spins alternating, the motor shaft without a
    gear on its coupling): placed one after the other along x with their gears' pitch points met, the rigid
    bodies at rest have the linear lateral model's 19 modes within 1e-9."""
    import os
    import sys

    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from test_sixdof import _stiff_two_stage

    dt = _stiff_two_stage()
    soft = tuple(dataclasses.replace(b, radial_stiffness=1e-4 * b.radial_stiffness,
                                     axial_stiffness=1e-4 * b.axial_stiffness,
                                     tilting_stiffness=1e-4 * b.tilting_stiffness) for b in dt.of_type(c.Bearing))
    dt = dt.replace(remove_types=(c.Bearing,), add=soft).with_constant_stiffness()
    zeros = {s: 0.0 for s in dt.shafts}
    system = RigidBodySystem(dt, InitialState(dict(zeros), dict(zeros)), "linear")
    m, k, _ = system.mbs.ComputeLinearizedSystem(exudyn.SimulationSettings(), projectIntoConstraintNullspace=True)[:3]
    linear = sixdof_linear_model(dt)
    rigid, reference = _frequencies(m, k), _frequencies(linear.mass, linear.stiffness)
    assert len(rigid) == len(reference) == 19
    assert rigid[1:] == pytest.approx(reference[1:], rel=1e-9)

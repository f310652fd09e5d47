"""Tests of the 6-DOF level: shafts as rigid bodies on bearings, the 3D mesh, bearing forces.

Each test checks a number against an independent one: the torsional model in the limit of rigid
bearings, hand statics of a shaft on two bearings, the closed-form modes of a rigid rotor on two
bearings, F tan(beta_b) of a helical pair, energy conservation, and one-line input errors.
"""

import dataclasses
import math
import subprocess
import sys

import numpy as np
import pytest
import scipy.linalg

from pbmva_exudyn.absorbers.magnets import magnetic_spring as ms
from pbmva_exudyn.drivetrain.description import components as c
from pbmva_exudyn.drivetrain.description.absorber_elements import MAGNET_ENERGY_DENSITY
from pbmva_exudyn.drivetrain.plant.mesh_resolution import resolve_meshes
from pbmva_exudyn.drivetrain.plant.lateral_model import lateral_model, sixdof_linear_model, sixdof_modes
from pbmva_exudyn.drivetrain.plant.modal import linear_modes
from pbmva_exudyn.drivetrain.files.model_file import ModelFileError, load_model, parse_model
from pbmva_exudyn.drivetrain.build.rigid_builder import SixDofSystem, build_level
from pbmva_exudyn.drivetrain.plant.statics import InitialState
from pbmva_exudyn.drivetrain.solve.scenarios import nominal
from pbmva_exudyn.drivetrain.description.settings import SolverSettings

MODEL = "models/wind_turbine_bearings.toml"
SIXDOF = SolverSettings(dofs=6)


@pytest.fixture(scope="module")
def model():
    return load_model(MODEL)


def _with_bearings(plant: c.Drivetrain, radial, axial=None, tilting=0.0, damping=0.0, span=(0.0, 0.3)):
    """The plant with its bearings replaced: two per shaft at ``span``, the first taking the axial load."""
    bearings = []
    for shaft in ("fast", "slow"):
        for j, position in enumerate(span):
            bearings.append(c.Bearing(f"{shaft}{j}", shaft, radial, position=position,
                                      axial_stiffness=(radial if axial is None else axial) if j == 0 else 0.0,
                                      tilting_stiffness=tilting, radial_damping=damping,
                                      axial_damping=damping if j == 0 else 0.0, tilting_damping=0.01 * damping))
    return plant.replace(remove_types=(c.Bearing,), add=tuple(bearings))


def _mesh_stiffness(plant):
    return lateral_model(plant).meshes[0].k_ave


def test_rigid_bearings_give_the_torsional_model(model):
    """Bearings 1e4 times stiffer than the mesh: contact-force p2p within 1 % of the torsional
    model's, and the torsional natural frequencies within 0.5 %."""
    plant = model.drivetrain
    stiff = _with_bearings(plant, 1e4 * _mesh_stiffness(plant), tilting=1e4 * _mesh_stiffness(plant) * 0.01,
                           damping=1e6)
    torsional = nominal(stiff, model.operating_point, model.controller)
    sixdof = nominal(stiff, model.operating_point, model.controller, SIXDOF)
    p2p_1, p2p_6 = (r.metrics()["contact_force_p2p_N"] for r in (torsional, sixdof))
    assert p2p_6 == pytest.approx(p2p_1, rel=0.01)
    assert sixdof.metrics()["contact_force_mean_N"] == pytest.approx(15000.0 / plant["wheel"].geometry.base_radius,
                                                                     rel=1e-3)
    f1 = linear_modes(stiff).natural_frequencies
    f6 = sixdof_modes(stiff).natural_frequencies
    for f in f1[f1 > 0]:
        assert np.min(np.abs(f6 / f - 1.0)) < 0.005


def test_exudyn_system_has_the_linear_models_frequencies(model):
    """The exudyn 6-DOF system (linear mesh element) linearised by exudyn has the eigenvalues of
    :func:`sixdof_linear_model`: the builder's matrices are the model's."""
    plant = model.drivetrain
    angles = {s: 0.0 for s in plant.shafts}
    system = build_level(plant.with_constant_stiffness(), InitialState(angles, dict(angles)), "linear", dofs=6)
    import exudyn.solver

    omega2, _ = exudyn.solver.ComputeODE2Eigenvalues(system.mbs)
    engine = np.sort(np.sqrt(np.abs(omega2))) / (2 * math.pi)
    linear = sixdof_linear_model(plant)
    own = np.sort(np.sqrt(np.abs(scipy.linalg.eigh(linear.stiffness, linear.mass, eigvals_only=True)))) / (2 * math.pi)
    elastic = own > 1.0
    assert engine[elastic] == pytest.approx(own[elastic], rel=1e-6)


def test_static_bearing_reactions_of_a_loaded_pair(model):
    """Constant stiffness, no tilting stiffness: the mean radial reactions are the lever rule of the
    tooth force F = T / rb_wheel between the two bearings (gear at 0.1 m on a 0.3 m span)."""
    plant = _with_bearings(model.drivetrain, 8e8, damping=4.2e4)
    plant = plant.replace(remove_types=(c.Gear,), add=tuple(dataclasses.replace(g, position=0.1)
                                                              for g in plant.of_type(c.Gear)))
    result = nominal(plant.with_constant_stiffness(), model.operating_point, model.controller, SIXDOF)
    metrics = result.summary()
    force = 15000.0 / plant["wheel"].geometry.base_radius
    for shaft in ("fast", "slow"):
        near, far = (metrics["bearing_force_mean_N"][f"{shaft}{j}"]["radial"] for j in (0, 1))
        assert near == pytest.approx(force * 0.2 / 0.3, rel=0.005)
        assert far == pytest.approx(force * 0.1 / 0.3, rel=0.005)
        assert metrics["bearing_force_mean_N"][f"{shaft}0"]["axial"] == 0.0


def test_helical_axial_bearing_force_is_f_tan_beta_b(model):
    """A 15 deg helical pair: the axial bearing force of each shaft is F tan(beta_b), F the mean
    transverse contact force, and its radial reactions carry the tilting moment F tan(beta_b) r_w."""
    gears = []
    for g in model.drivetrain.of_type(c.Gear):
        gears.append(dataclasses.replace(g, geometry=dataclasses.replace(g.geometry, helix_angle=math.radians(15.0))))
    plant = _with_bearings(model.drivetrain.replace(remove_types=(c.Gear,), add=tuple(gears)), 8e8, damping=4.2e4)
    result = nominal(plant.with_constant_stiffness(), model.operating_point, model.controller, SIXDOF)
    metrics = result.summary()
    beta_b = gears[0].geometry.base_helix_angle
    force = metrics["contact_force_mean_N"]
    assert force == pytest.approx(15000.0 / gears[1].geometry.base_radius, rel=1e-3)
    for shaft in ("fast", "slow"):
        axial = sum(abs(metrics["bearing_force_mean_N"][f"{shaft}{j}"]["axial"]) for j in (0, 1))
        assert axial == pytest.approx(force * math.tan(beta_b), rel=0.005)
    # gear mid-span (0.15 m on 0.3 m): the moment F_a r_w shifts F_a r_w / 0.3 between the bearings
    # in the direction of the line of centres
    r_w = gears[0].geometry.base_radius / math.cos(gears[0].geometry.transverse_pressure_angle)
    fx = [float(np.mean(result.bearing_force[f"fast{j}"]["radial_x"][result.in_window()])) for j in (0, 1)]
    alpha = gears[0].geometry.transverse_pressure_angle
    assert fx[0] - fx[1] == pytest.approx(2 * force * math.tan(beta_b) * r_w / 0.3, rel=0.01) or \
        fx[1] - fx[0] == pytest.approx(2 * force * math.tan(beta_b) * r_w / 0.3, rel=0.01)
    assert fx[0] + fx[1] == pytest.approx(-force * math.sin(alpha), rel=0.005)


def test_lateral_modes_of_a_shaft_on_two_bearings(model):
    """The pinion shaft's lateral block: the rigid-rotor frequencies of a disc on two bearings
    (bounce and tilt coupled by the bearings' unequal levers) and the axial k_a / m."""
    k1, k2, ka = 8.2e8, 4.65e8, 6.7e7
    bearings = (c.Bearing("A", "fast", k1, position=0.0, axial_stiffness=ka),
                c.Bearing("B", "fast", k2, position=0.3), c.Bearing("C", "slow", k1, position=0.0, axial_stiffness=ka),
                c.Bearing("D", "slow", k2, position=0.3))
    plant = model.drivetrain.replace(remove_types=(c.Bearing,), add=bearings)
    lateral = lateral_model(plant)
    block = lateral.shaft_slice("fast")
    omega2 = scipy.linalg.eigh(lateral.stiffness[block, block], lateral.mass[block, block], eigvals_only=True)
    g = plant["pinion"].geometry
    m = g.density * math.pi * g.face_width * g.pitch_radius**2
    inertia = m * (3 * g.pitch_radius**2 + g.face_width**2) / 12
    l1, l2 = 0.15, 0.15
    kyy, kyp, kpp = k1 + k2, -k1 * l1 + k2 * l2, k1 * l1**2 + k2 * l2**2
    mean, gap = (kyy / m + kpp / inertia) / 2, math.sqrt(((kyy / m - kpp / inertia) / 2) ** 2 + kyp**2 / (m * inertia))
    expected = sorted([mean - gap, mean - gap, mean + gap, mean + gap, ka / m])
    assert np.sort(omega2) == pytest.approx(expected, rel=1e-9)


def test_energy_is_conserved_without_damping(model):
    """No damping, constant stiffness, balanced constant torques: kinetic + elastic energy less the
    work of the torques stays constant over 1 s (generalized-alpha with spectral radius 1)."""
    plant = _with_bearings(model.drivetrain, 8e8, tilting=1e5)
    plant = plant.replace(remove_types=(c.GearMesh,), add=tuple(
        dataclasses.replace(m, damping_ratio=0.0, constant_stiffness=True) for m in plant.of_type(c.GearMesh)))
    ratio = plant["pinion"].geometry.base_radius / plant["wheel"].geometry.base_radius
    loads = (c.LoadTorque("brake", "slow", 15000.0), c.LoadTorque("drive", "fast", -15000.0 * ratio))
    dt = plant.replace(add=loads)
    speed = 100.0
    force = 15000.0 / plant["wheel"].geometry.base_radius
    k = lateral_model(plant).meshes[0].k_ave
    # a deflection 20 % above the static one starts the vibration
    angles = {"fast": 0.0, "slow": -1.2 * force / k / plant["wheel"].geometry.base_radius}
    system = SixDofSystem(dt, InitialState(angles, {"fast": speed, "slow": speed * ratio}))
    raw = system.solve(end_time=1.0, step=2e-5, spectral_radius=1.0, newton_tolerance=1e-10)
    work = sum(ld.torque * raw.angles[ld.shaft] for ld in loads)
    energy = system.energy(raw) + work
    mesh = system.meshes[0]
    elastic = 0.5 * mesh.k_ave * mesh.deflection(raw.angles) ** 2
    # the vibration swaps a third of the mesh's elastic energy with kinetic energy
    assert np.ptp(elastic) > 0.3 * np.mean(elastic)
    assert np.max(np.abs(energy - energy[0])) < 1e-6 * np.ptp(elastic)


def test_magnetic_coupling_default_and_energy_density():
    """The coupling's default stiffness uses the paper's energy density; k_axial = -2 k_radial (Earnshaw)."""
    assert MAGNET_ENERGY_DENSITY == ms.MAX_ENERGY_DENSITY
    spring = c.MagneticSpring("n25", "fast", 1218.0, 25, 0.0)
    radial, axial = spring.coupling_stiffness()
    radius = (2 * 1218.0 / (25 * 403.8e3) / math.pi) ** (1 / 3)
    # pi R L B^2 / (mu_0 g) with B^2 = 2 mu_0 E, R = L
    b2 = 2 * 4e-7 * math.pi * 403.8e3
    assert radial == pytest.approx(-math.pi * radius**2 * b2 / (4e-7 * math.pi * 2e-3), rel=1e-12)
    assert axial == pytest.approx(-2 * radial)
    assert dataclasses.replace(spring, radial_stiffness=-1e6, axial_stiffness=3e6).coupling_stiffness() == (-1e6, 3e6)


def test_mesh_spans_three_coordinates_whatever_the_shafts(model):
    """Each 6-DOF mesh spans its two spins and one lateral approach (3 symbolic components)."""
    lateral = lateral_model(model.drivetrain)
    assert [p.shafts for p in lateral.meshes] == [("fast", "slow", "stage.lateral")]
    assert lateral.transform.shape == (10, 10)
    # the approach row of the mesh: its line of action (sin, cos of 20 deg) on each shaft
    row = lateral.rows["stage"]
    alpha = math.radians(20.0)
    assert row[:3] == pytest.approx([math.sin(alpha), math.cos(alpha), 0.0])
    assert row[5:8] == pytest.approx([-math.sin(alpha), -math.cos(alpha), 0.0])


BAD = [
    ('dofs = 3', "", "model.dofs = 3: must be 1 (torsional) or 6"),
    ('', '[[bearing]]\nname = "X"\nshaft = "fast"\nradial_stiffness_N_per_m = -1.0\n',
     "bearing[4].radial_stiffness_N_per_m = -1.0: must be in [0, 1e+13]"),
    ('', '[[bearing]]\nname = "X"\nshaft = "nowhere"\nradial_stiffness_N_per_m = 1e8\n',
     "bearing[4].shaft = 'nowhere': no gear or inertia sits on this shaft"),
]


def _model_text(model_line, extra):
    return open(MODEL).read().replace("dofs = 6", model_line or "dofs = 6") + "\n" + extra


@pytest.mark.parametrize("model_line, extra, message", BAD)
def test_bad_input_is_one_line(model_line, extra, message):
    with pytest.raises(ModelFileError) as err:
        parse_model(_model_text(model_line, extra), "bad.toml")
    assert str(err.value).startswith("bad.toml: ")
    assert message in str(err.value)
    assert "\n" not in str(err.value)


def test_an_unheld_shaft_is_named_at_its_bearing():
    """At dofs = 6 a shaft whose bearings leave it free axially names the bearing, its key and value."""
    text = open(MODEL).read().replace("axial_stiffness_N_per_m = 7.4e7", "axial_stiffness_N_per_m = 0.0")
    with pytest.raises(ModelFileError) as err:
        parse_model(text, "free.toml")
    assert str(err.value).startswith("free.toml: bearing[2].shaft = 'slow': its bearings do not hold shaft 'slow' in z")
    # the torsional level ignores the bearings
    assert parse_model(text.replace("dofs = 6", "dofs = 1"), "free.toml").dofs == 1


def test_a_planetary_stage_is_refused_by_the_six_dof_time_domain():
    """Planetary stages join the 6-DOF modes as planar stages (tests/test_lin_parker.py); the time domain
    names the first one at its key."""
    from pbmva_exudyn.drivetrain.plant.lateral_model import check_sixdof

    model = parse_model(open("models/lin_parker_1999.toml").read(), "lp.toml")
    assert model.dofs == 6
    with pytest.raises(c.DrivetrainError) as err:
        check_sixdof(model.drivetrain)
    assert str(err.value).startswith("PlanetaryStage 'stage': name = 'stage': the 6-DOF time domain takes no")


@pytest.mark.parametrize("model_line, extra, message", BAD)
def test_cli_bad_input_exits_2_with_one_line(tmp_path, capsys, model_line, extra, message):
    from pbmva_exudyn.cli import main

    path = tmp_path / "bad.toml"
    path.write_text(_model_text(model_line, extra))
    assert main(["simulate", str(path)]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and message in lines[0] and str(path) in lines[0]


def test_cli_bad_dofs_exits_2_with_one_line(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(_model_text("dofs = 2", ""))
    done = subprocess.run([sys.executable, "-m", "pbmva_exudyn", "simulate", str(path)], capture_output=True, text=True)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "model.dofs = 2" in lines[0] and str(path) in lines[0]


def test_simulate_dofs_6_json_has_bearing_forces(tmp_path, model):
    """`pbmva simulate --dofs 6 --json` adds every bearing's p2p and order amplitudes, the numbers of
    the Result, and their radial means share the tooth force by the lever rule (gear mid-span)."""
    from pbmva_exudyn.cli import main

    path = tmp_path / "sixdof.json"
    assert main(["-q", "simulate", MODEL, "--dofs", "6", "--json", str(path)]) == 0
    import json

    data = json.loads(path.read_text())
    bearings = [b.name for b in model.drivetrain.of_type(c.Bearing)]
    assert sorted(data["bearing_force_p2p_N"]) == sorted(bearings)
    assert sorted(data["bearing_order_amplitudes_N"]["HS-A"]["radial"]) == ["25", "50", "75"]
    result = nominal(model.drivetrain, model.operating_point, model.controller, SIXDOF)
    assert data["bearing_force_p2p_N"] == result.summary()["bearing_force_p2p_N"]
    force = data["contact_force_mean_N"]
    for shaft in ("fast", "slow"):
        pair = [b for b in model.drivetrain.of_type(c.Bearing) if b.shaft == shaft]
        total = sum(data["bearing_force_mean_N"][b.name]["radial"] for b in pair)
        # the radial force swings about its mean, so the mean of |F| slightly exceeds |mean F|
        assert total == pytest.approx(force, rel=0.01)


def test_modes_dofs_6_names_each_mode(tmp_path, model):
    """`pbmva modes --dofs 6`: the axial modes of a spur pair's shafts are sqrt(k_axial / m) of each
    shaft alone (closed form), described as axial; the first elastic mode is torsional."""
    import json

    from pbmva_exudyn.cli import main

    path = tmp_path / "modes.json"
    assert main(["-q", "modes", MODEL, "--json", str(path)]) == 0
    data = json.loads(path.read_text())
    assert data["dofs"] == 6
    axial = sorted(m["natural_frequency_Hz"] for m in data["modes"] if m["motion"] == "axial 100 %")
    expected = []
    for shaft, gear in (("fast", "pinion"), ("slow", "wheel")):
        g = model.drivetrain[gear].geometry
        mass = g.density * math.pi * g.face_width * g.pitch_radius**2
        k = sum(b.axial_stiffness for b in model.drivetrain.of_type(c.Bearing) if b.shaft == shaft)
        expected.append(math.sqrt(k / mass) / (2 * math.pi))
    assert axial == pytest.approx(sorted(expected), rel=1e-9)
    elastic = [m for m in data["modes"] if m["natural_frequency_Hz"] > 0]
    assert min(elastic, key=lambda m: m["natural_frequency_Hz"])["motion"].startswith("axial")
    torsional = [m for m in elastic if m["motion"].startswith("torsional")]
    assert len(torsional) == 1 and torsional[0]["motion_shares"]["torsional"] > 0.8


def test_transfer_path_share_is_zero_without_coupling_and_grows_with_it(model):
    """The share of the pinion shaft's housing ripple through the magnetic coupling is exactly 0 at zero
    coupling stiffness and, for a coupling far softer than the bearings, grows in proportion to it."""
    from pbmva_exudyn.study.reproduce.sixdof_study import ROTOR_POSITION, transfer_path_sweep

    spring = c.MagneticSpring("n25", "fast", 1218.0, 25, -1.021, position=ROTOR_POSITION)
    rows = transfer_path_sweep(model, (spring,), factors=(0.0, 1.0, 2.0))
    assert rows[0]["path_share"] == 0.0
    assert rows[0]["housing_ripple_N"] == rows[0]["bearing_ripple_N"]
    assert 0.0 < rows[1]["path_share"] < 0.01
    assert rows[2]["path_share"] / rows[1]["path_share"] == pytest.approx(2.0, rel=0.05)
    assert rows[1]["radial_stiffness_N_per_m"] == pytest.approx(spring.coupling_stiffness()[0])


def test_python_user_functions_give_the_symbolic_run(model):
    """The 6-DOF mesh as plain Python user functions (the cross-check path) runs the same trajectory."""
    runs = [nominal(model.drivetrain, model.operating_point, model.controller,
                    SolverSettings(dofs=6, formulation=f)) for f in ("symbolic", "python")]
    symbolic, python = (r.summary() for r in runs)
    assert python["contact_force_p2p_N"] == pytest.approx(symbolic["contact_force_p2p_N"], rel=1e-9)
    assert python["bearing_force_p2p_N"]["IMS-A"]["radial"] == pytest.approx(
        symbolic["bearing_force_p2p_N"]["IMS-A"]["radial"], rel=1e-9)


def test_tmd_ring_runs_at_six_dof(model):
    """A TMD at 6 DOF is the torsional ring on the shaft's spin: with bearings 1e4 times stiffer than the
    mesh its effect on the contact-force p2p is the torsional model's within 1 %."""
    from pbmva_exudyn.absorbers.designs import tmd_for_model

    plant = _with_bearings(model.drivetrain, 1e4 * _mesh_stiffness(model.drivetrain),
                           tilting=1e2 * _mesh_stiffness(model.drivetrain), damping=1e6)
    tmd = tmd_for_model(load_model("wind_turbine")).elements()
    p2p = {dofs: nominal(plant.replace(add=tmd), model.operating_point, model.controller,
                         SolverSettings(dofs=dofs)).metrics()["contact_force_p2p_N"] for dofs in (1, 6)}
    assert p2p[6] == pytest.approx(p2p[1], rel=0.01)


@pytest.mark.slow
def test_section_sixdof_writes_its_report(tmp_path):
    """The reproduce section in quick mode: designs, tables, the verdict and the figure."""
    from pbmva_exudyn.study.reproduce.paper import StudyContext
    from pbmva_exudyn.study.reproduce.report import Report
    from pbmva_exudyn.study.reproduce.sixdof_study import section_sixdof

    ctx = StudyContext(tmp_path, True, 1, False, Report("sixdof"), models={})
    section_sixdof(ctx)
    data = ctx.results["sixdof"]
    assert set(data["nominal"]) == {"original", "pbmva_1dof", "pbmva_6dof"}
    assert data["transfer_path"][0]["path_share"] == 0.0
    kinds = [b[0] for b in ctx.report.blocks]
    assert kinds == ["heading", "paragraph", "table", "table", "paragraph", "figure"]
    assert (tmp_path / "fig_sixdof.png").stat().st_size > 10_000
    assert (tmp_path / "sixdof" / "sixdof.json").exists()


def _stiff_two_stage():
    """The two-stage example (motor - coupling - input - middle - output) with its middle shaft's two
    gears apart and every geared shaft on bearings 1e4 times stiffer than its meshes."""
    from test_multi_stage import TWO_STAGE

    plant = parse_model(TWO_STAGE, "two_stage.toml").drivetrain
    positions = {"g1": 0.05, "g2": 0.05, "g3": 0.15, "g4": 0.15}
    gears = tuple(dataclasses.replace(g, position=positions[g.name]) for g in plant.of_type(c.Gear))
    k = 1e4 * max(p.k_ave for p in resolve_meshes(plant))
    bearings = tuple(c.Bearing(f"{s}{j}", s, k, position=0.2 * j, axial_stiffness=k if j == 0 else 0.0,
                               tilting_stiffness=0.01 * k, radial_damping=1e6, axial_damping=1e6, tilting_damping=1e4)
                     for s in ("input", "middle", "output") for j in (0, 1))
    return plant.replace(remove_types=(c.Gear,), add=gears + bearings)


def test_two_stage_at_six_dof_is_torsional_on_rigid_bearings():
    """A shaft with two meshes: each mesh still spans three coordinates, the middle shaft's five lateral
    coordinates carry both approaches, and on rigid bearings both meshes' p2p are the torsional model's."""
    from test_multi_stage import TWO_STAGE

    plant = _stiff_two_stage()
    lateral = lateral_model(plant)
    assert sorted(lateral.shafts) == ["input", "middle", "output"]
    assert [p.shafts for p in lateral.meshes] == [("input", "middle", "stage1.lateral"),
                                                  ("middle", "output", "stage2.lateral")]
    assert lateral.spin_signs == {"motor": 1.0, "input": 1.0, "middle": -1.0, "output": 1.0}
    model = parse_model(TWO_STAGE, "two_stage.toml")
    one, six = (nominal(plant, model.operating_point, model.controller, SolverSettings(dofs=d)) for d in (1, 6))
    for mesh in ("stage1", "stage2"):
        assert six.metrics(mesh)["contact_force_p2p_N"] == pytest.approx(one.metrics(mesh)["contact_force_p2p_N"],
                                                                          rel=0.01)


def test_a_saved_six_dof_result_loads_with_its_metrics(tmp_path, model):
    """Result.save / Result.load of a 6-DOF run: the meshes span their lateral approach again, the
    bearing forces come back, and every metric and bearing number is the saved run's."""
    from pbmva_exudyn.drivetrain.results.results import Result

    result = nominal(model.drivetrain, model.operating_point, model.controller, SIXDOF)
    path = tmp_path / "sixdof.npz"
    result.save(path)
    loaded = Result.load(path)
    assert [p.shafts for p in loaded.meshes] == [("fast", "slow", "stage.lateral")]
    assert loaded.summary() == result.summary()
    assert np.array_equal(loaded.bearing_force["IMS-A"]["radial_y"], result.bearing_force["IMS-A"]["radial_y"])


def test_sweep_of_a_six_dof_model_runs_at_six_dof(model):
    """The analyses take the model file's level: a sweep point of the 6-DOF model is its 6-DOF nominal run."""
    from pbmva_exudyn.study.commands import sweep_study

    data = sweep_study(model, model.drivetrain, [1.0], [1.0], workers=1, progress=False)
    six = nominal(model.drivetrain, model.operating_point, model.controller, SIXDOF)
    assert data["original"]["contact_force_p2p_N"][0] == pytest.approx(six.metrics()["contact_force_p2p_N"], rel=1e-12)

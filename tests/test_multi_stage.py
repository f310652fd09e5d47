"""Multi-stage results: every mesh by name, windows that resolve every mesh order, modes with the shafts
they move, absorbers on any shaft, helical meshes in simulation."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from pbmva_exudyn.drivetrain.description import components as c
from pbmva_exudyn.drivetrain.plant.mode_table import mode_table
from pbmva_exudyn.drivetrain.files.model_file import load_model
from pbmva_exudyn.drivetrain.plant.plant import resolve
from pbmva_exudyn.drivetrain.solve.scenarios import nominal
from pbmva_exudyn.drivetrain.description.settings import SolverSettings
from pbmva_exudyn.study.reproduce.helical_study import helical_variant

TWO_STAGE = """
[model]
name = "two_stage"

[[inertia]]
name = "e_machine"
shaft = "motor"
inertia_kg_m2 = 0.5

[[shaft_spring]]
name = "coupling"
shaft_a = "motor"
shaft_b = "input"
stiffness_Nm_per_rad = 2.0e5
damping_Nms_per_rad = 5.0

[[gear]]
name = "g1"
shaft = "input"
teeth = 21
module_m = 0.004
face_width_m = 0.03

[[gear]]
name = "g2"
shaft = "middle"
teeth = 63
module_m = 0.004
face_width_m = 0.03

[[gear]]
name = "g3"
shaft = "middle"
teeth = 19
module_m = 0.006
face_width_m = 0.03

[[gear]]
name = "g4"
shaft = "output"
teeth = 76
module_m = 0.006
face_width_m = 0.03

[[inertia]]
name = "hub"
shaft = "output"
inertia_kg_m2 = 20.0

[[mesh]]
name = "stage1"
driver = "g1"
driven = "g2"
damping_ratio = 0.1

[[mesh]]
name = "stage2"
driver = "g3"
driven = "g4"
damping_ratio = 0.1

[operating_point]
drive_shaft = "motor"
speed_rpm = 1500.0
load_shaft = "output"
load_torque_Nm = 800.0

[controller]
bandwidth_Hz = 2.0

[absorber]
shaft = "middle"
orders = [19]
max_amplitude_Nm = 200.0
"""


@pytest.fixture(scope="module")
def model_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("two_stage") / "two_stage.toml"
    path.write_text(TWO_STAGE)
    return path


@pytest.fixture(scope="module")
def result(model_file):
    m = load_model(model_file)
    return nominal(m.drivetrain, m.operating_point, m.controller)


def least_squares_amplitudes(signal, angle, orders):
    """Amplitudes of ``orders`` by a least-squares fit of the signal in time samples to the mean and the sine
    and cosine of every order in ``orders`` (independent of the order analysis, which resamples the angle)."""
    basis = np.column_stack([np.ones_like(angle)] + [f(o * angle) for o in orders for f in (np.sin, np.cos)])
    coefficients, *_ = np.linalg.lstsq(basis, signal, rcond=None)
    return dict(zip(orders, np.hypot(coefficients[1::2], coefficients[2::2])))


def test_the_window_holds_whole_cycles_of_both_stages(result):
    # stage 2 meshes 19 times a middle-shaft revolution = 19/3 per motor revolution: 3 motor revolutions
    assert result.settings["revolutions"] == 3
    assert result.settings["order_shaft"] == "motor"
    summary = result.summary()
    assert set(summary["meshes"]) == {"stage1", "stage2"}
    stage2 = summary["meshes"]["stage2"]
    assert list(stage2["order_amplitudes_N"]) == ["6.33333", "12.6667", "19"]
    k = result._analysis_samples()
    angle = result.angles["motor"][k]
    # every harmonic of the window's period, a third of an order, up to order 70
    for name, orders in (("stage1", (21.0, 42.0)), ("stage2", (19 / 3, 38 / 3))):
        amplitudes = list(summary["meshes"][name]["order_amplitudes_N"].values())
        fit = least_squares_amplitudes(result.contact_force[name][k], angle, [n / 3 for n in range(1, 211)])
        for order, amplitude in zip(orders, amplitudes):
            assert amplitude == pytest.approx(fit[round(3 * order) / 3], rel=0.02)


def test_mean_forces_of_every_mesh_balance_the_load(result):
    p = {m.name: m for m in result.meshes}
    load = 800.0
    # the middle shaft passes the output's torque on, scaled by the base radii of its two gears
    stage2 = load / p["stage2"].driven_radius
    stage1 = stage2 * p["stage2"].driver_radius / p["stage1"].driven_radius
    means = {name: m["contact_force_mean_N"] for name, m in result.mesh_metrics().items()}
    assert means["stage2"] == pytest.approx(stage2, rel=0.005)
    assert means["stage1"] == pytest.approx(stage1, rel=0.005)


def test_an_order_the_window_cannot_resolve_says_so(model_file):
    m = load_model(model_file)
    short = nominal(m.drivetrain, m.operating_point, m.controller, revolutions=1)
    stage2 = short.metrics("stage2")
    assert stage2["order_amplitudes_N"] is None
    assert "mesh 'stage2'" in stage2["order_analysis_error"] and "whole cycles" in stage2["order_analysis_error"]
    # counted on the middle shaft its orders are 19, 38, 57: one middle revolution resolves them
    middle = nominal(m.drivetrain, m.operating_point, m.controller, order_shaft="middle")
    assert middle.settings["revolutions"] == 1
    assert list(middle.metrics("stage2")["order_amplitudes_N"]) == ["19", "38", "57"]


def test_simulate_json_has_every_mesh(model_file, tmp_path):
    out = tmp_path / "two_stage.json"
    done = subprocess.run([sys.executable, "-m", "pbmva_exudyn", "simulate", str(model_file), "--json", str(out)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    data = json.loads(out.read_text())
    assert set(data["meshes"]) == {"stage1", "stage2"} and data["revolutions"] == 3
    assert "mesh stage1" in done.stdout and "mesh stage2" in done.stdout


def test_modes_of_a_gear_pair_have_the_analytic_energy_shares():
    dt = load_model("wind_turbine").drivetrain
    plant = resolve(dt)
    p = plant.meshes[0]
    j1, j2 = plant.inertias["fast"], plant.inertias["slow"]
    table = mode_table(dt)
    rigid, mesh = table.modes
    assert rigid.natural_frequency == 0.0 and rigid.strain_shares == {}
    # the elastic mode's shape is M^-1 v, v = (rb1, -rb2): kinetic shares rb1^2/J1 : rb2^2/J2
    a, b = p.driver_radius**2 / j1, p.driven_radius**2 / j2
    assert mesh.kinetic_shares["fast"] == pytest.approx(a / (a + b), rel=1e-9)
    assert mesh.natural_frequency == pytest.approx(math.sqrt(p.k_ave * (a + b)) / (2 * math.pi), rel=1e-9)
    assert mesh.strain_shares == {"stage": pytest.approx(1.0)}
    assert mesh.dominant_shafts() == ["fast"]


def test_two_stage_modes_name_their_stage(model_file):
    table = mode_table(load_model(model_file).drivetrain)
    assert [m.dominant_elements()[0] for m in table.modes[1:]] == ["coupling", "stage2", "stage1"]
    assert table.modes[3].dominant_shafts() == ["input"]
    shares = [sum(m.kinetic_shares.values()) for m in table.modes]
    assert shares == pytest.approx([1.0] * 4)


def test_modes_command(model_file, tmp_path):
    from pbmva_exudyn.cli import main

    out = tmp_path / "modes.json"
    assert main(["modes", str(model_file), "--json", str(out)]) == 0
    modes = json.loads(out.read_text())["modes"]
    assert [round(m["natural_frequency_Hz"], 1) for m in modes] == [0.0, 140.4, 903.2, 5237.1]
    assert main(["modes", str(model_file), "--grounded", "nowhere"]) == 2


def test_a_design_on_the_middle_shaft_minimises_the_worst_mesh(model_file, tmp_path):
    from pbmva_exudyn.absorbers.evaluation_log import read_log
    from pbmva_exudyn.study.design_study import run_design_study

    rows = run_design_study(load_model(model_file), combinations="19", budget=3, workers=1, out_dir=tmp_path / "out",
                            progress=False)
    records = read_log(tmp_path / "out" / "evaluations.jsonl")
    original = next(r for r in records if not r["orders"])
    first = original["mesh_metrics"]["stage1"]["contact_force_p2p_N"]
    for r in records:
        ratios = [m["contact_force_p2p_N"] / original["mesh_metrics"][name]["contact_force_p2p_N"]
                  for name, m in r["mesh_metrics"].items()]
        assert r["metrics"]["worst_contact_force_p2p_N"] == pytest.approx(max(ratios) * first, rel=1e-12)
    best = min(r["metrics"]["worst_contact_force_p2p_N"] for r in records)
    assert rows[0]["reduction_percent"] == pytest.approx(100 * (1 - best / first), abs=1e-9)


def test_a_helical_pair_simulates_smoothly_at_any_output_rate():
    m = load_model("wind_turbine")
    spur = nominal(m.drivetrain, m.operating_point, m.controller)
    v = helical_variant(m, 30.0)
    helical = nominal(v.drivetrain, v.operating_point, v.controller)
    sparse = nominal(v.drivetrain, v.operating_point, v.controller, SolverSettings(output_every=5))
    assert helical.meshes[0].overlap_ratio == pytest.approx(0.4594, abs=1e-4)
    assert helical.switch_forces().size == 0
    p2p = helical.metrics()["contact_force_p2p_N"]
    assert p2p < 0.8 * spur.metrics()["contact_force_p2p_N"]
    assert sparse.metrics()["contact_force_p2p_N"] == pytest.approx(p2p, rel=0.02)


def test_the_helical_variant_keeps_the_transverse_geometry():
    m = load_model("wind_turbine")
    spur, helical = resolve(m.drivetrain).meshes[0], resolve(helical_variant(m, 20.0).drivetrain).meshes[0]
    assert helical.driver_radius == pytest.approx(spur.driver_radius, rel=1e-12)
    assert helical.contact_ratio == pytest.approx(spur.contact_ratio, rel=1e-12)
    gear = helical_variant(m, 20.0).drivetrain.of_type(c.Gear)[0]
    assert gear.geometry.helix_angle == pytest.approx(math.radians(20))


def test_the_helical_study_reports_each_angle_and_its_verdict(tmp_path):
    from pbmva_exudyn.study.reproduce.helical_study import helical_study, verdict

    rows = helical_study(tmp_path, helix_angles=(0.0, 30.0), budget=4, workers=1, progress=False,
                         configurations=((25,),))
    assert [r["helix_angle_deg"] for r in rows] == [0.0, 30.0]
    spur, helical = rows
    # the slices smooth K_m: its ripple and the original contact-force ripple fall with the helix
    assert helical["k_ripple_percent"] < 0.7 * spur["k_ripple_percent"]
    assert helical["original_p2p_N"] < 0.7 * spur["original_p2p_N"]
    assert helical["reduction_N"] == pytest.approx(helical["original_p2p_N"] - helical["pbmva_p2p_N"])
    text = verdict(rows)
    assert text.startswith("PBMVA 25, relative: ") and f"{spur['reduction_percent']:.1f} % at 0 deg" in text
    assert json.loads((tmp_path / "helical.json").read_text()) == rows


def test_damped_partners_follow_the_mode_shapes_not_the_frequency_order():
    # a stiffness-proportional damping of 0.01 s on the shafts overdamps the NREL gearbox's shaft modes
    # above about 30 Hz (zeta = 0.01 omega / 2): they must come out overdamped, not borrow a planet mode's
    table = mode_table(load_model("nrel_5mw_gearbox").drivetrain)
    first = table.modes[1]
    assert first.damping_ratio == pytest.approx(0.01 * 2 * math.pi * first.natural_frequency / 2, rel=0.05)
    assert first.frequency == pytest.approx(first.natural_frequency * math.sqrt(1 - first.damping_ratio**2), rel=1e-3)
    carrier = next(m for m in table.modes if m.dominant_shafts()[0] == "carrier1")
    assert carrier.overdamped and carrier.damping_ratio == pytest.approx(1.0)
    planets = [m for m in table.modes if m.dominant_shafts()[0].startswith("stage1.planet")]
    # the N - 1 = 2 planet modes of stage 1: equal frequencies, lightly damped
    assert len(planets) == 2 and planets[0].natural_frequency == pytest.approx(planets[1].natural_frequency)
    assert all(0 < m.damping_ratio < 0.2 for m in planets)


def test_a_waterfall_marks_the_modes_its_first_order_meets(model_file):
    from pbmva_exudyn.drivetrain.description.settings import RPM
    from pbmva_exudyn.study.commands import waterfall_modes

    pair = load_model("wind_turbine").drivetrain
    assert waterfall_modes(pair, 1, 1250 * RPM, 25.0) == [pytest.approx(348.40, abs=0.01)]
    # the two-stage gearbox: order 21 reaches 656 Hz at 1.5 x 1250 rpm, so its 903 and 5237 Hz modes stay off
    two_stage = load_model(model_file).drivetrain
    assert waterfall_modes(two_stage, 1, 1250 * RPM, 21.0) == [pytest.approx(140.4, abs=0.05)]

"""The exudyn simulator against analytic limits, torque and power balance, and its own
plain-Python path."""

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pbmva_exudyn.drivetrain.description import components as c
from pbmva_exudyn.drivetrain.build.builder import SolverError, build
from pbmva_exudyn.drivetrain.plant.statics import InitialState
from pbmva_exudyn.cli import main
from pbmva_exudyn.drivetrain.plant.mesh_resolution import resolve_meshes
from pbmva_exudyn.gears.geometry import GearGeometry
from pbmva_exudyn.drivetrain.plant.modal import linear_modes
from pbmva_exudyn.drivetrain.files.model_file import load_model
from pbmva_exudyn.drivetrain.solve.scenarios import ScenarioError, nominal, runup
from pbmva_exudyn.drivetrain.description.settings import RPM, OperatingPoint, RunupSettings, SolverSettings

MODEL = load_model(Path(__file__).parent.parent / "models" / "wind_turbine.toml")
PLANT, OP, CTRL = MODEL.drivetrain, MODEL.operating_point, MODEL.controller
MESH = resolve_meshes(PLANT)[0]
F0 = OP.load_torque / MESH.driven_radius


def _zero_crossing_frequency(t, x):
    x = x - x.mean()
    idx = np.where((x[:-1] < 0) & (x[1:] >= 0))[0]
    # linear interpolation of each upward crossing
    tc = t[idx] - x[idx] * (t[idx + 1] - t[idx]) / (x[idx + 1] - x[idx])
    return (len(tc) - 1) / (tc[-1] - tc[0])


@pytest.mark.parametrize("formulation", ["symbolic", "linear"])
def test_free_mesh_vibration_has_frequency_sqrt_k_over_m_eq(formulation):
    """Constant stiffness, no damping, balanced torques: delta oscillates at sqrt(K/m_eq)."""
    meshes = [m.__class__(**{**m.__dict__, "damping_ratio": 0.0, "constant_stiffness": True})
              for m in PLANT.of_type(c.GearMesh)]
    drive_torque = F0 * MESH.driver_radius
    dt = PLANT.replace(add=meshes + [c.LoadTorque("load", "slow", OP.load_torque),
                                     c.LoadTorque("drive", "fast", -drive_torque)], remove_types=(c.GearMesh,))
    delta0 = F0 / MESH.k_ave
    # 30 % extra deflection: the teeth stay in contact, so the clipped force is linear
    state = InitialState({"fast": 1.3 * delta0 / MESH.driver_radius, "slow": 0.0}, {"fast": 0.0, "slow": 0.0})
    raw = build(dt, state, formulation).solve(end_time=0.03, step=2e-6)
    delta = MESH.driver_radius * raw.angles["fast"] - MESH.driven_radius * raw.angles["slow"]
    analytic = math.sqrt(MESH.k_ave / MESH.equivalent_mass) / (2 * math.pi)
    assert _zero_crossing_frequency(raw.time, delta) == pytest.approx(analytic, rel=0.01)
    assert delta.mean() == pytest.approx(delta0, rel=0.01)
    assert linear_modes(dt).frequencies[-1] == pytest.approx(analytic, rel=1e-9)


def test_static_deflection_is_force_over_stiffness():
    dt = PLANT.with_constant_stiffness()
    r = nominal(dt, OP, CTRL)
    k = r.in_window()
    te = r.transmission_error[MESH.name][k]
    assert -te.mean() == pytest.approx(F0 / MESH.k_ave, rel=1e-4)
    assert r.metrics()["contact_force_p2p_N"] < 1e-3 * F0


def test_nominal_mean_contact_force_is_load_torque_over_base_radius():
    m = nominal(PLANT, OP, CTRL).metrics()
    assert m["contact_force_mean_N"] == pytest.approx(F0, rel=0.005)
    assert m["contact_loss_fraction"] == 0.0
    # a tenth of the default step gives 35.91 kN (the default step is within 0.3 %)
    assert m["contact_force_p2p_N"] == pytest.approx(35.91e3, rel=0.005)


@pytest.mark.parametrize("fraction", [0.5, 0.8, 1.0])
def test_mean_force_follows_the_operating_point(fraction):
    op = OP.scaled(speed_fraction=fraction, torque_fraction=fraction)
    m = nominal(PLANT, op, CTRL).metrics()
    assert m["contact_force_mean_N"] == pytest.approx(fraction * F0, rel=0.005)


def _absorbed_plant():
    # the active part is fading at 1000 rpm (gain 0.45) and only order 25 is within its bandwidth
    active = c.ActiveRippleCancellation("active", "fast", (25, 50), (300.0, 200.0), (0.5, 1.0),
                                        crossover_speed=1100 * RPM, torque_bandwidth=500.0)
    return PLANT.replace(add=[c.MagneticSpring("n25", "fast", 1500.0, 25, 3.6, rotor_inertia=0.05),
                              c.TunedMassDamper("tmd", "fast", 0.5, 2.0e6, 500.0), active])


def test_symbolic_and_python_user_functions_agree():
    plant = _absorbed_plant()
    runs = {f: nominal(plant, OP, CTRL, SolverSettings(formulation=f), revolutions=1) for f in ("symbolic", "python")}
    a, b = runs["symbolic"], runs["python"]
    np.testing.assert_allclose(a.contact_force["stage"], b.contact_force["stage"], rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(a.absorber_torque["fast"], b.absorber_torque["fast"], rtol=1e-9, atol=1e-6)
    assert a.settings["solve_time_s"] < b.settings["solve_time_s"]
    active = a.drivetrain["active"]
    assert active.gain(OP.speed) == pytest.approx(0.4545, abs=1e-3)
    k = a.in_window()
    expected = active.gain(a.speeds["fast"]) * 300.0 * np.sin(25 * a.angles["fast"] + 0.5)
    np.testing.assert_allclose(a.drive_torque["active"][k], expected[k], rtol=1e-9, atol=1e-9)


def test_power_balance_over_the_window():
    residuals = []
    for steps in (140, 280):
        r = nominal(_absorbed_plant(), OP, CTRL, SolverSettings(steps_per_mode_period=steps))
        p = r.power_balance()
        # the balance: motor power = load power + dissipation, within 1 %
        assert p["drive_in_W"] == pytest.approx(p["load_out_W"] + p["dissipated_W"], rel=0.01)
        residuals.append(p["drive_in_W"] + p["parametric_W"] - p["load_out_W"] - p["dissipated_W"] - p["stored_W"])
        assert p["dissipated_W"] > 50.0
    # the strict one closes to the integrator's energy error, first order in the step: 1.2 %
    # of the dissipated power at the default step, 0.6 % at half of it
    assert abs(residuals[1]) < 0.01 * p["dissipated_W"]
    assert abs(residuals[1]) == pytest.approx(abs(residuals[0]) / 2, rel=0.15)


def test_tooth_separation_near_resonance_of_the_lightly_damped_pair():
    """The reference pair (zeta 0.08) loses contact just below its mesh resonance; the
    wind-turbine pair (zeta 0.707) keeps contact at its nominal point."""
    ref = load_model(Path(__file__).parent.parent / "models" / "reference_gear_pair.toml")
    resonance = linear_modes(ref.drivetrain).natural_frequencies[-1] * 60 / 50 * RPM
    op = OperatingPoint("input", 0.9 * resonance, "output", 100.0)
    r = nominal(ref.drivetrain, op, ref.controller)
    loss = r.contact_loss_fraction()
    assert 0.05 < loss < 0.9
    f = r.contact_force["mesh"][r.in_window()]
    assert f.min() == 0.0 and np.mean(f == 0.0) == pytest.approx(loss)
    assert r.metrics()["contact_loss_fraction"] == loss
    # torque balance still holds on average with the teeth bouncing
    assert f.mean() == pytest.approx(100.0 / r.mesh.driven_radius, rel=0.01)
    assert nominal(PLANT, OP, CTRL).contact_loss_fraction() == 0.0


def test_speed_source_follows_its_ramp_and_reacts_the_load():
    settings = RunupSettings(end_speed=600 * RPM, ramp_time=0.5, hold_time=0.3)
    r = runup(PLANT, OP, settings)
    expected = np.minimum(r.time / 0.5, 1.0) * 600 * RPM
    np.testing.assert_allclose(r.speeds["fast"], expected, atol=1e-6 * 600 * RPM)
    hold = r.time > 0.6
    # steady speed: the source carries the load through the ratio (plus the slow shaft's dynamics)
    ratio = MESH.driver_radius / MESH.driven_radius
    assert r.drive_torque["source"][hold].mean() == pytest.approx(OP.load_torque * ratio, rel=0.01)


def test_multi_stage_gearbox_torque_balance():
    """Three shafts, two meshes and a flexible input shaft: the builder is not tied to a pair."""
    def gear(name, shaft, z, m):
        return c.Gear(name, shaft, GearGeometry(teeth=z, module=m, face_width=0.03))
    dt = c.Drivetrain("two_stage", (
        c.Inertia("e_machine", "motor", 0.5), c.ShaftSpring("coupling", "motor", "input", 2.0e5, 5.0),
        gear("g1", "input", 21, 0.004), gear("g2", "middle", 63, 0.004),
        gear("g3", "middle", 19, 0.006), gear("g4", "output", 76, 0.006),
        c.Inertia("hub", "output", 20.0),
        c.GearMesh("stage1", "g1", "g2", 0.1), c.GearMesh("stage2", "g3", "g4", 0.1)))
    op = OperatingPoint("motor", 1500 * RPM, "output", 800.0)
    # the window must hold whole periods of the lightly damped forced response: 3 motor
    # revolutions are 1 of the middle shaft, 19 stage-2 mesh cycles (2 revolutions leave 0.8 %)
    r = nominal(dt, op, CTRL, revolutions=3)
    stage1, stage2 = resolve_meshes(dt)
    f2 = 800.0 / stage2.driven_radius
    f1 = f2 * stage2.driver_radius / stage1.driven_radius
    m1, m2 = r.metrics("stage1"), r.metrics("stage2")
    assert m2["contact_force_mean_N"] == pytest.approx(f2, rel=0.005)
    assert m1["contact_force_mean_N"] == pytest.approx(f1, rel=0.005)
    assert m1["contact_force_p2p_N"] > 0.05 * f1
    assert r.drive_torque["motor"][r.in_window()].mean() == pytest.approx(800 * (21 / 63) * (19 / 76), rel=0.005)
    assert dt.speed_ratios("motor")["output"] == pytest.approx((21 / 63) * (19 / 76))


def test_shaft_spring_mode_matches_two_inertia_formula():
    dt = c.Drivetrain("two_inertias", (c.Inertia("a", "a", 2.0), c.Inertia("b", "b", 3.0),
                                       c.ShaftSpring("s", "a", "b", 6.0e4)))
    analytic = math.sqrt(6.0e4 * (1 / 2.0 + 1 / 3.0)) / (2 * math.pi)
    assert linear_modes(dt).frequencies[-1] == pytest.approx(analytic, rel=1e-9)


def test_bad_scenario_options_raise_clear_errors():
    with pytest.raises(ScenarioError, match="speed must be > 0"):
        nominal(PLANT, OperatingPoint("fast", -10.0, "slow", 15e3), CTRL)
    with pytest.raises(ScenarioError, match="shorter than the settling time"):
        nominal(PLANT, OP, CTRL, end_time=0.05)
    with pytest.raises(ScenarioError, match="too large for the .* Hz mode"):
        nominal(PLANT, OP, CTRL, SolverSettings(step=5e-4))
    with pytest.raises(ScenarioError, match="not a shaft"):
        nominal(PLANT, OperatingPoint("fast", 100.0, "medium", 15e3), CTRL)
    with pytest.raises(ScenarioError, match="cannot drive a speed source"):
        runup(PLANT, OP, RunupSettings(ramp_time=0.2), SolverSettings(method="rk4"))


@pytest.mark.parametrize("method, cause", [("generalized_alpha", "Newton"), ("explicit_midpoint", "NaN")])
def test_solver_failure_reports_time_and_cause(capsys, monkeypatch, method, cause):
    # a negative TMD stiffness makes the system unstable: the motion grows until Newton
    # fails (implicit) or the numbers overflow (explicit)
    unstable = PLANT.replace(add=[c.TunedMassDamper("bad", "fast", 0.1, -1e7, 0.0)])
    with pytest.raises(SolverError) as err:
        nominal(unstable, OP, CTRL, SolverSettings(method=method))
    assert 0.001 < err.value.time < 0.143
    assert cause in err.value.cause
    def failing(*args, **kwargs):
        raise err.value
    import pbmva_exudyn.drivetrain.solve.scenarios

    monkeypatch.setattr(pbmva_exudyn.drivetrain.solve.scenarios, "nominal", failing)
    assert main(["simulate", "wind_turbine"]) == 1
    captured = capsys.readouterr()
    assert "solver failure" in captured.err and "t =" in captured.err
    assert "Traceback" not in captured.err


def test_cli_simulate_writes_json_npz_and_plot(tmp_path, capsys):
    args = ["simulate", "wind_turbine", "--scenario", "nominal", "--speed", "900", "--torque", "12000",
            "--json", str(tmp_path / "s.json"), "--npz", str(tmp_path / "s.npz"), "--plot", str(tmp_path / "s.png")]
    assert main(args) == 0
    import json

    s = json.loads((tmp_path / "s.json").read_text())
    for key in ("contact_force_mean_N", "contact_force_p2p_N", "transmitted_torque_p2p_Nm", "order_amplitudes_N",
                "steps", "solve_time_s", "kp_Nms_per_rad", "ki_Nm_per_rad"):
        assert key in s
    assert s["contact_force_mean_N"] == pytest.approx(12000 / MESH.driven_radius, rel=0.005)
    assert set(s["order_amplitudes_N"]) == {"25", "50", "75"}
    data = np.load(tmp_path / "s.npz")
    assert data["contact_force/stage"].shape == data["time"].shape
    assert (tmp_path / "s.png").stat().st_size > 10_000
    with pytest.raises(SystemExit) as exit_:
        main(["simulate", "wind_turbine", "--speed", "-3"])
    assert exit_.value.code == 2
    assert main(["simulate", "wind_turbine", "--end-time", "0.01"]) == 2
    assert "shorter than the settling time" in capsys.readouterr().err


@settings(max_examples=8, deadline=None)
@given(teeth=st.tuples(st.integers(18, 40), st.integers(40, 130)), module=st.sampled_from([0.004, 0.006, 0.008]),
       inertias=st.tuples(st.floats(0.5, 5.0), st.floats(20.0, 200.0)), rpm=st.floats(400.0, 1500.0),
       torque=st.floats(2e3, 20e3), zeta=st.floats(0.1, 0.8))
def test_random_pairs_balance_torque_and_power(teeth, module, inertias, rpm, torque, zeta):
    """Any valid pair: mean contact force from torque balance, and the power balance closes
    to the integrator's energy error (1e-5 of the power through the mesh) plus 2 % of the
    dissipation."""
    def gear(name, shaft, z):
        return c.Gear(name, shaft, GearGeometry(teeth=z, module=module, face_width=0.02))
    plant = c.Drivetrain("random", (gear("g1", "a", teeth[0]), gear("g2", "b", teeth[1]),
                                    c.Inertia("ja", "a", inertias[0]), c.Inertia("jb", "b", inertias[1]),
                                    c.GearMesh("m", "g1", "g2", zeta)))
    r = nominal(plant, OperatingPoint("a", rpm * RPM, "b", torque), CTRL)
    m = r.metrics()
    assert m["contact_force_mean_N"] == pytest.approx(torque / r.mesh.driven_radius, rel=0.005)
    p = r.power_balance()
    residual = p["drive_in_W"] + p["parametric_W"] - p["load_out_W"] - p["dissipated_W"] - p["stored_W"]
    assert abs(residual) < 0.02 * p["dissipated_W"] + 1e-5 * p["load_out_W"]

"""Physics checks that a real error in the model would fail: hand values, balances and invariants.

Each test pins one place where mutation testing found that no test noticed a wrong number or sign
(issue 22): the planet meshes' damping, the bearings' force-moment coupling, the phase of the
periodic start and the default width of the stiffness ramps; and the mode table's pairing of damped
and undamped modes (issue 21). Every expected value is worked out here from the physics (DESIGN-NOTES
sec. 1-2, statics, the definition of a periodic state), not read back from the package's constants.
"""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from pbmva_exudyn.drivetrain.description import components as c
from pbmva_exudyn.drivetrain.description.settings import RPM, ControllerSettings, OperatingPoint, SolverSettings
from pbmva_exudyn.drivetrain.files.model_file import load_model
from pbmva_exudyn.drivetrain.plant.mesh_resolution import resolve_meshes
from pbmva_exudyn.drivetrain.plant.mode_table import mode_table
from pbmva_exudyn.drivetrain.plant.modal import linear_model, state_eigen
from pbmva_exudyn.drivetrain.plant.plant import resolve
from pbmva_exudyn.drivetrain.solve.scenarios import nominal
from pbmva_exudyn.gears.geometry import GearGeometry

MODELS = Path(__file__).resolve().parents[1] / "models"


# ---- planet-mesh damping: c = 2 zeta sqrt(K_ave m_eq) of the gear bodies (DESIGN-NOTES sec. 2) -------------

def test_planet_mesh_damping_is_that_of_the_two_gear_bodies():
    """NREL stage 1 (ring fixed): a sun-planet mesh's m_eq is 1 / (rb_p^2 / J_p + rb_s^2 / J_s) of the
    sun's and planet's own inertias (KISSsoft's, in the model file), a ring-planet mesh's J_p / rb_p^2 (the
    fixed ring is rigid); base radii m z cos(alpha) / 2 of the spur gears, zeta 0.05."""
    meshes = {p.name: p for p in resolve_meshes(load_model(MODELS / "nrel_5mw_gearbox.toml").drivetrain)}
    module, alpha, zeta = 0.045, math.radians(20.0), 0.05
    rb_sun, rb_planet = (module * z * math.cos(alpha) / 2 for z in (19, 17))
    j_sun, j_planet = 214.70593, 156.02820
    m_sun = 1.0 / (rb_planet**2 / j_planet + rb_sun**2 / j_sun)
    m_ring = j_planet / rb_planet**2
    for n in (1, 2, 3):
        for kind, m_eq in (("sun", m_sun), ("ring", m_ring)):
            p = meshes[f"stage1.{kind}-planet{n}"]
            assert p.driver_radius == pytest.approx(rb_planet, rel=1e-12)
            assert p.damping == pytest.approx(2 * zeta * math.sqrt(p.k_ave * m_eq), rel=1e-9), p.name


# ---- bearing reactions: force and moment balance of each shaft (6-DOF level) -------------------------------

def test_bearing_reactions_balance_the_helical_mesh_load():
    """The shipped pair on its unequal bearings (HS-A/HS-B, IMS-A/IMS-B: different radial and tilting
    stiffnesses), 15 deg helical, gears at 0.1 m of the 0.3 m span. In the settled mean each shaft is in
    equilibrium, so its bearings carry the mesh load: forces F (sin alpha_w, cos alpha_w) across and
    F tan(beta_b) along the axis, and about the gear centre the moments of the mesh force at the pitch point
    (x_p = +r_w on the driver's side of the line of centres, -r_w on the driven's): none about x (the pitch
    point lies on the x axis), -x_p F_z about y, the tilting moment F tan(beta_b) r_w."""
    model = load_model(MODELS / "wind_turbine_bearings.toml")
    gears = tuple(dataclasses.replace(g, position=0.1, geometry=dataclasses.replace(
        g.geometry, helix_angle=math.radians(15.0))) for g in model.drivetrain.of_type(c.Gear))
    plant = model.drivetrain.replace(remove_types=(c.Gear,), add=gears)
    result = nominal(plant.with_constant_stiffness(), model.operating_point, model.controller, SolverSettings(dofs=6))
    window = result.in_window()
    force = result.metrics()["contact_force_mean_N"]
    for gear, side in ((plant["pinion"], 1.0), (plant["wheel"], -1.0)):
        geo = gear.geometry
        alpha, beta_b = geo.transverse_pressure_angle, geo.base_helix_angle
        r_w = geo.base_radius / math.cos(alpha)
        total, moment = np.zeros(3), np.zeros(2)
        bearings = [b for b in plant.of_type(c.Bearing) if b.shaft == gear.shaft]
        assert len({(b.radial_stiffness, b.tilting_stiffness) for b in bearings}) == 2
        for b in bearings:
            f = {k: float(np.mean(v[window])) for k, v in result.bearing_force[b.name].items()}
            s = b.position - gear.position
            total += [f["radial_x"], f["radial_y"], f["axial"]]
            # moment about the gear centre of the force at (0, 0, s) plus the bearing's own moment
            moment += [-s * f["radial_y"] + f["moment_x"], s * f["radial_x"] + f["moment_y"]]
        scale = force * 0.3
        assert abs(total[0]) == pytest.approx(force * math.sin(alpha), rel=2e-3), gear.shaft
        assert abs(total[1]) == pytest.approx(force * math.cos(alpha), rel=2e-3), gear.shaft
        assert abs(total[2]) == pytest.approx(force * math.tan(beta_b), rel=2e-3), gear.shaft
        assert moment[0] == pytest.approx(0.0, abs=1e-4 * scale), gear.shaft
        assert moment[1] == pytest.approx(-side * r_w * total[2], abs=1e-4 * scale), gear.shaft
        assert abs(moment[1]) == pytest.approx(force * math.tan(beta_b) * r_w, rel=2e-3), gear.shaft


# ---- the periodic start is periodic -------------------------------------------------------------------------

def _phased_helical_stage():
    """A carrier-driven planetary stage of 20/19/58 teeth, 3 sequentially phased planets (mesh phases 0,
    2/3 and 1/3 of a cycle, so the start's harmonic phases matter), helical 20 deg: the overlap ratio 0.82
    keeps the stiffness ripple, and so the second-order part the linear start leaves out, small."""
    def gear(z):
        return GearGeometry(teeth=z, module=0.004, face_width=0.03, helix_angle=math.radians(20.0))

    stage = c.PlanetaryStage("st", gear(20), gear(19), gear(58), planets=3, fixed="ring", driving="carrier",
                             sun_shaft="sun", carrier_shaft="carrier", carrier_inertia=0.5, ring_inertia=0.8,
                             damping_ratio=0.05)
    return c.Drivetrain("planetary", (stage, c.Inertia("on_sun", "sun", 0.05), c.Inertia("on_carrier", "carrier", 2.0)))


PERIODIC_TOLERANCE = 0.15
"""Largest change over one mesh period of a coordinate started at :func:`periodic_start`, over its swing
in that period [-]. Measured on :func:`_phased_helical_stage`: 0.090 (planet1's speed) with the start as
it is, 0.258 (planet3's speed; 0.24 planet3's angle) with the sign of its harmonic phase flipped."""


def test_the_periodic_start_returns_after_one_mesh_period():
    """One mesh period (58 mesh cycles a carrier turn) from the start: every angle relative to the rigid
    rotation, every speed and the controller's drive torque come back to their start values to
    :data:`PERIODIC_TOLERANCE` of their swing. The in-phase planet 1 does not see the sign of the phase;
    planets 2 and 3 (phases 2/3, 1/3) do."""
    plant = _phased_helical_stage()
    assert sorted(round(p.phase % 1.0, 3) for p in resolve(plant).meshes) == [0.0, 0.0, 0.333, 0.333, 0.667, 0.667]
    op = OperatingPoint("carrier", 500 * RPM, "sun", 50.0)
    period = 2 * math.pi / (58 * op.speed)
    samples = 100
    result = nominal(plant, op, ControllerSettings(bandwidth=2.0), SolverSettings(step=period / samples),
                     settle_time=0.0, revolutions=1)
    assert result.time[samples] == pytest.approx(period, rel=1e-9)
    ratios = resolve(result.drivetrain).speed_ratios("carrier")
    signals = {}
    for shaft, angle in result.angles.items():
        signals[f"{shaft} angle"] = angle - ratios[shaft] * op.speed * result.time
        signals[f"{shaft} speed"] = result.speeds[shaft]
    for name, torque in result.drive_torque.items():
        signals[f"{name} torque"] = torque
    change = {name: abs(x[samples] - x[0]) / np.ptp(x[: samples + 1]) for name, x in signals.items()}
    assert max(change.values()) < PERIODIC_TOLERANCE, change


@pytest.mark.xfail(strict=False, reason="issue 18: the first-order start leaves the second-order transient; "
                   "measured 6.5 % above the settled p2p on the wind-turbine pair (the first mesh cycle peaks "
                   "at 51.4 kN against 49.7 kN settled)")
def test_the_first_revolution_from_the_start_is_already_settled():
    """Issue 18: the contact-force p2p of the first drive revolution from the start within 1 % of the
    settled window's, on the wind-turbine pair."""
    model = load_model(MODELS / "wind_turbine.toml")
    first = nominal(model.drivetrain, model.operating_point, model.controller, settle_time=0.0, revolutions=1)
    settled = nominal(model.drivetrain, model.operating_point, model.controller)
    assert first.metrics()["contact_force_p2p_N"] == pytest.approx(settled.metrics()["contact_force_p2p_N"],
                                                                   rel=0.01)


# ---- the stiffness jump: the exact Cai-Hayashi value just after it (DESIGN-NOTES sec. 1) --------------------

def _single_pair(u, eps):
    """Cai-Hayashi: k1(u) = (-1.8 u^2 + 1.8 u + 0.55) / (0.85 eps), u along the pair's contact [-]."""
    return (-1.8 * u * u + 1.8 * u + 0.55) / (0.85 * eps)


def test_stiffness_just_after_a_jump_is_the_exact_two_pair_value():
    """The wind-turbine pair's mesh as resolved (default ramp width): 1e-4 of a mesh cycle (0.24 us at
    1000 rpm) after a pair enters, and the same before the trailing pair leaves, K_m is K_ave times the two
    pairs' k1(s / eps) + k1((s + 1) / eps); just after it leaves, one pair's. A ramp that is to be "the
    paper's jump for every practical purpose" must have ended there."""
    p = resolve_meshes(load_model(MODELS / "wind_turbine.toml").drivetrain)[0]
    eps, delta = p.contact_ratio, 1e-4
    for cycle in (0, 7):
        leaving = eps - 1
        cases = ((delta, _single_pair(delta / eps, eps) + _single_pair((1 + delta) / eps, eps)),
                 (leaving - delta, _single_pair((leaving - delta) / eps, eps) + _single_pair(1 - delta / eps, eps)),
                 (leaving + delta, _single_pair((leaving + delta) / eps, eps)))
        for s, expected in cases:
            assert float(p.stiffness_at(cycle + s)) == pytest.approx(p.k_ave * expected, rel=1e-9), (cycle, s)


# ---- mode tables: a damped frequency never above its row's undamped one (issue 21) --------------------------

@pytest.mark.parametrize("grounded", [(), ("generator",)])
def test_nrel_mode_rows_are_physical(grounded):
    """Every row of the torsional model, free or with the generator held: f_d <= f_n with 0 < zeta < 1,
    or overdamped (f_d 0, zeta 1). Each oscillating damped eigenvalue appears once, and the overdamped
    rows are the modes left without one."""
    dt = load_model(MODELS / "nrel_5mw_gearbox.toml").drivetrain
    table = mode_table(dt, grounded=grounded)
    elastic = [m for m in table.modes if m.natural_frequency > 0]
    for i, m in enumerate(table.modes, 1):
        assert m.frequency <= m.natural_frequency * (1 + 1e-9), (i, m.natural_frequency, m.frequency)
        if m.overdamped:
            assert m.damping_ratio == pytest.approx(1.0)
        elif m.natural_frequency > 0:
            assert 0 < m.damping_ratio < 1
    eig = state_eigen(linear_model(dt, tuple(grounded)))
    oscillating = np.sort(eig.imag[eig.imag > 1e-6 * np.max(np.abs(eig))]) / (2 * np.pi)
    shown = np.sort([m.frequency for m in elastic if not m.overdamped])
    assert shown == pytest.approx(oscillating, rel=1e-9)
    assert sum(m.overdamped for m in elastic) == len(elastic) - len(oscillating)


def test_nrel_six_dof_rows_exceed_f_n_only_by_the_damping_coupling():
    """At 6 DOF (44 modes) no pairing keeps every row at f_d <= f_n: damping that is not proportional
    lifts the double planet mode from 454.9 to 455.5 Hz. The pairing keeps every excess below 0.5 %
    (shapes alone paired a 48.5 Hz mode with that 455.5 Hz eigenvalue)."""
    from pbmva_exudyn.drivetrain.plant.lateral_model import sixdof_mode_table

    table = sixdof_mode_table(load_model(MODELS / "nrel_5mw_gearbox.toml").drivetrain)
    assert len(table.modes) == 44
    for i, m in enumerate(table.modes, 1):
        assert m.frequency <= 1.005 * m.natural_frequency, (i, m.natural_frequency, m.frequency)


def test_modes_command_rows_and_str_of_a_table(capsys):
    """`pbmva modes nrel_5mw_gearbox`: f_d <= f_n on every printed row; print(mode_table(...)) is the table."""
    from pbmva_exudyn.cli import main

    assert main(["modes", "nrel_5mw_gearbox"]) == 0
    rows = [line.split() for line in capsys.readouterr().out.splitlines()[2:]]
    assert len(rows) == 14
    for row in rows:
        f_n, f_d = float(row[1]), float(row[2])
        assert f_d <= f_n, row
    table = mode_table(load_model(MODELS / "wind_turbine.toml").drivetrain)
    assert str(table) == table.format() and str(table).splitlines()[0].startswith("mode")

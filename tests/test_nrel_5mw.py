"""The NREL 5 MW reference gearbox (models/nrel_5mw_gearbox.toml) against its sources.

Reference numbers: the KISSsoft reports stage_01/02/03.rtf and the code NREL_5MW.m of
github.com/gfsReboucas/Drivetrain at 4a88df3 (c', c_gamma_alpha, eps_alpha, eps_beta as printed, in
N/(mm um)); the natural frequencies the source quotes from Jonkman et al. 2009 (Table 9-1) and
Anaya-Lara et al. 2019 (p. 45), and the source's own 2-DOF model (Dynamic_Formulation.m, whose test
asserts 2.27549207 Hz). docs/nrel_5mw.md tabulates the comparisons.
"""

import math
from fractions import Fraction

import numpy as np
import pytest

from pbmva_exudyn.drivetrain.description import components as c
from pbmva_exudyn.drivetrain.plant.mode_table import mode_table
from pbmva_exudyn.drivetrain.files.model_file import load_model
from pbmva_exudyn.drivetrain.plant.plant import resolve
from pbmva_exudyn.drivetrain.solve.scenarios import nominal, nominal_drivetrain
from pbmva_exudyn.drivetrain.plant.statics import static_state
from pbmva_exudyn.gears.internal import ring_tip_radius
from pbmva_exudyn.study.reproduce.nrel_study import KISSSOFT  # mesh -> c', c_gamma_alpha [N/(mm um)], eps_alpha

MODEL = load_model("models/nrel_5mw_gearbox.toml")
DT = MODEL.drivetrain
PLANT = resolve(DT)
RATIO = Fraction(75, 19) * Fraction(111, 18) * Fraction(95, 24)  # (1 + 56/19)(1 + 93/18)(95/24)

PRINTED = 5e-4  # half a unit of the printed third decimal of the contact ratios


def _mesh(name):
    """The resolved mesh (planet 1's for a stage's family)."""
    return PLANT.mesh(name if name == "stage3" else f"{name}1")


def test_total_ratio_is_the_tooth_number_product_exactly():
    ratio = DT.speed_ratios("rotor")["generator"]
    assert RATIO == Fraction(4625, 48)
    assert ratio == pytest.approx(float(RATIO), rel=1e-15)
    assert Fraction(ratio).limit_denominator(10_000) == RATIO
    # stage by stage: the carrier -> sun ratios 1 + z_r / z_s and the parallel stage's 95 / 24
    ratios = DT.speed_ratios("carrier1")
    assert ratios["sun1"] == pytest.approx(1 + 56 / 19, rel=1e-15)
    assert ratios["sun2"] / ratios["carrier2"] == pytest.approx(1 + 93 / 18, rel=1e-15)
    assert ratios["hss"] / ratios["wheel3"] == pytest.approx(95 / 24, rel=1e-15)


@pytest.mark.parametrize("name", KISSSOFT)
def test_iso_6336_stiffness_matches_kisssoft(name):
    c_single, c_gamma_alpha, eps_alpha = KISSSOFT[name]
    mesh = _mesh(name)
    # ours lie within 0.05 % of KISSsoft; 0.3 % is the tolerance the project asks of the comparison
    assert mesh.iso.single_stiffness == pytest.approx(c_single, rel=3e-3)
    assert mesh.iso.mesh_stiffness == pytest.approx(c_gamma_alpha, rel=3e-3)
    assert mesh.contact_ratio == pytest.approx(eps_alpha, abs=PRINTED)
    assert mesh.iso.c_b == pytest.approx(0.975, rel=1e-12)


def test_stage3_overlap_ratio_and_virtual_teeth():
    mesh = _mesh("stage3")
    assert mesh.overlap_ratio == pytest.approx(1.421, abs=PRINTED)
    assert mesh.overlap_ratio == pytest.approx(0.360 * math.sin(math.radians(10)) / (math.pi * 0.014), rel=1e-12)
    # K_ave = c_gamma_alpha b: ISO's mean mesh stiffness, not the source's (c_gamma_alpha + c_gamma_beta) b
    assert mesh.k_ave == pytest.approx(18.632 * 360 * 1e6, rel=3e-3)


def test_tip_diameters_reproduce_kisssoft():
    s1, s2 = DT["stage1"], DT["stage2"]
    tips = {"stage1 sun": (2 * s1.sun.tip_radius, 0.978808), "stage1 planet": (2 * s1.planet.tip_radius, 0.905470),
            "stage1 ring": (2 * ring_tip_radius(s1.ring), 2.475118),
            "stage2 sun": (2 * s2.sun.tip_radius, 0.432838), "stage2 planet": (2 * s2.planet.tip_radius, 0.815663),
            "stage2 ring": (2 * ring_tip_radius(s2.ring), 1.906081),
            "stage3 pinion": (2 * DT["pinion3"].geometry.tip_radius, 0.380747),
            "stage3 wheel": (2 * DT["wheel3"].geometry.tip_radius, 1.395376)}
    for name, (ours, kisssoft) in tips.items():
        assert ours == pytest.approx(kisssoft, abs=2e-6), name  # 2 um: the printed digits and the 6-digit shifts


def _natural_frequencies(grounded=()):
    """Undamped natural frequencies [Hz]: the shaft damping D = 0.01 K overdamps the modes above about
    30 Hz, whose damped eigenvalues are then two real ones and no frequency."""
    return np.array([m.natural_frequency for m in mode_table(DT, grounded=grounded).modes])


def _first_elastic(frequencies):
    return float(frequencies[frequencies > 1e-6][0])


def test_source_2dof_model_from_the_model_data():
    # Dynamic_Formulation.m: J_R and J_G U^2 on the main shaft and the reflected HSS in series, gears rigid
    k_main, k_hss = DT["main_shaft"].stiffness, DT["hss_shaft"].stiffness
    u = float(RATIO)
    k = k_main * k_hss * u**2 / (k_main + k_hss * u**2)
    f = math.sqrt(k * (1 / DT["rotor"].inertia + 1 / (DT["generator"].inertia * u**2))) / (2 * math.pi)
    assert f == pytest.approx(2.27549207, rel=1e-6)


def test_first_torsional_mode_against_the_published_and_derived_values():
    free = _first_elastic(_natural_frequencies())
    # the source's 2-DOF model (rigid gearbox without inertia, ISS and HS-IS rigid) is 9 % stiffer
    # and lighter; Anaya-Lara's free-free 2.18 Hz (rigid gearbox) lies 5 % above
    assert 0.88 * 2.27549207 < free < 0.92 * 2.27549207
    assert free == pytest.approx(2.18, rel=0.06)
    # the same two masses with all four shafts and this model's gearbox inertia, gears rigid: the
    # meshes' compliance can only lower it, and lowers it by 1.6 %
    ratios = PLANT.speed_ratios("rotor")
    j_rotor = PLANT.inertias["rotor"]
    j_rest = sum(PLANT.inertias[s] * ratios[s] ** 2 for s in PLANT.shafts if s != "rotor")
    k_series = 1 / sum(1 / (s.stiffness * ratios[s.shaft_b] ** 2) for s in DT.of_type(c.ShaftSpring))
    rigid_gears = math.sqrt(k_series * (1 / j_rotor + 1 / j_rest)) / (2 * math.pi)
    assert 0.97 * rigid_gears < free < rigid_gears


def test_generator_held_mode_against_jonkman():
    held = _first_elastic(_natural_frequencies(grounded=("generator",)))
    # Jonkman et al. 2009 Table 9-1: 0.6205 Hz (FAST), 0.6094 Hz (ADAMS), k_eq 867.637e6 Nm/rad
    assert 0.6094 < held < 0.6205
    assert held == pytest.approx(math.sqrt(867.637e6 / 57231535.0) / (2 * math.pi), rel=0.015)


def test_planet_modes_have_multiplicity_n_minus_1():
    # Lin and Parker: with 3 equally spaced planets each stage has one planet mode of multiplicity 2,
    # the only repeated frequencies of the purely torsional model
    f = _natural_frequencies()
    repeated = [f[i] for i in range(len(f) - 1) if f[i] > 0 and math.isclose(f[i], f[i + 1], rel_tol=1e-9)]
    assert len(repeated) == 2
    assert len(f) == len(DT.shafts)


def _torque_balance():
    """Mean mesh force of every mesh from the load on the rotor [N]."""
    torque = MODEL.operating_point.load_torque
    sun1 = torque / (1 + 56 / 19)
    sun2 = sun1 / (1 + 93 / 18)
    forces = {}
    for stage, sun_torque in (("stage1", sun1), ("stage2", sun2)):
        per_planet = sun_torque / (3 * DT[stage].sun.base_radius)
        forces.update({f"{stage}.{kind}-planet{n}": per_planet for kind in ("sun", "ring") for n in (1, 2, 3)})
    forces["stage3"] = sun2 / DT["wheel3"].geometry.base_radius
    return forces


def _static_forces(drivetrain):
    dt, _ = nominal_drivetrain(drivetrain, MODEL.operating_point, MODEL.controller)
    state = static_state(dt, MODEL.operating_point.drive_shaft, MODEL.operating_point.speed)
    forces = {p.name: float(p.contact_force(state.angles, state.speeds)) for p in resolve(dt).meshes}
    return forces, state


def test_static_forces_are_positive_and_balance_the_load():
    expected = _torque_balance()
    # with K_ave the three planets share alike and every mesh carries the torque balance
    even, state = _static_forces(DT.with_constant_stiffness())
    assert sorted(even) == sorted(expected)
    for name, force in even.items():
        assert force == pytest.approx(expected[name], rel=1e-9), name
    assert state.drive_torques["motor"] == pytest.approx(MODEL.operating_point.load_torque / float(RATIO), rel=1e-9)
    # KISSsoft's sun torque of stage 1 over 3 r_b,sun (d_b 803.437 mm)
    assert expected["stage1.sun-planet1"] == pytest.approx(999650.9 / (3 * 0.4017185), rel=1e-6)
    # with K_m at the static angles every loaded flank (driving = "sun", pinion3 the driver) pushes
    varying, _ = _static_forces(DT)
    assert min(varying.values()) > 0.5 * min(expected.values())
    assert varying["stage3"] == pytest.approx(expected["stage3"], rel=1e-9)


@pytest.mark.slow
def test_nominal_mean_mesh_forces_balance_the_load():
    # 12 generator revolutions hold 6.97 stage-1 mesh cycles (0.581 a revolution), 34.9 of stage 2, 288 of
    # stage 3; about 30 s on two cores, most of it settling
    result = nominal(DT, MODEL.operating_point, MODEL.controller, revolutions=12)
    for name, force in _torque_balance().items():
        assert result.metrics(name)["contact_force_mean_N"] == pytest.approx(force, rel=0.005), name
    assert np.all(np.isfinite(result.contact_force["stage3"]))

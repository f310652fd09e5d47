"""Planetary stage: kinematics, torque balance, Lin-Parker modes, planet mesh phasing, bad stages."""

import math

import numpy as np
import pytest
import scipy.linalg

from pbmva_exudyn.drivetrain.description import components as c
from pbmva_exudyn.drivetrain.plant.modal import linear_modes
from pbmva_exudyn.drivetrain.plant.plant import resolve
from pbmva_exudyn.drivetrain.description.planetary import sun_ring_phase
from pbmva_exudyn.drivetrain.solve.scenarios import nominal
from pbmva_exudyn.drivetrain.description.settings import RPM, ControllerSettings, OperatingPoint
from pbmva_exudyn.drivetrain.plant.statics import static_state
from pbmva_exudyn.gears import internal
from pbmva_exudyn.gears.geometry import GearGeometry

MODULE, WIDTH = 0.004, 0.03


def gear(teeth, shift=0.0):
    return GearGeometry(teeth=teeth, module=MODULE, face_width=WIDTH, profile_shift=shift)


def stage(z_s=21, z_p=18, z_r=57, planets=3, fixed="ring", driving="sun", **kw):
    shafts = {f"{m}_shaft": m for m in ("sun", "ring", "carrier") if m != fixed}
    return c.PlanetaryStage("st", gear(z_s), gear(z_p), gear(z_r), planets=planets, fixed=fixed, driving=driving,
                            **{"carrier_inertia": 0.5, "ring_inertia": 0.8, "damping_ratio": 0.05, **shafts, **kw})


def drivetrain(st, **inertias):
    extra = tuple(c.Inertia(f"on_{s}", s, j) for s, j in inertias.items())
    return c.Drivetrain("planetary", (st,) + extra)


@pytest.mark.parametrize("fixed, over, of, expected", [
    ("ring", "sun", "carrier", 1 + 57 / 21),  # carrier -> sun
    ("carrier", "sun", "ring", -57 / 21),  # ring -> sun
    ("sun", "ring", "carrier", 1 + 21 / 57),  # carrier -> ring
])
def test_speed_ratio_is_exact(fixed, over, of, expected):
    ratio = drivetrain(stage(fixed=fixed, driving=of)).speed_ratios(of)[over]
    assert ratio == pytest.approx(expected, rel=1e-15)


def test_planet_spin_follows_the_carrier_frame():
    # w_p = w_c - (z_s / z_p) (w_s - w_c) with the ring fixed: 1 - 57 / 18 of the carrier's
    assert drivetrain(stage()).speed_ratios("carrier")["st.planet2"] == pytest.approx(1 - 57 / 18, rel=1e-15)


def test_mean_mesh_forces_balance_the_sun_torque():
    st = stage()
    dt = drivetrain(st, sun=0.05, carrier=2.0)
    result = nominal(dt, OperatingPoint("sun", 1500 * RPM, "carrier", 300.0), ControllerSettings(bandwidth=2.0),
                     revolutions=3)
    sun_torque = 300.0 / (1 + 57 / 21)
    expected = sun_torque / (3 * st.sun.base_radius)
    for n in (1, 2, 3):
        sun_mean = result.metrics(f"st.sun-planet{n}")["contact_force_mean_N"]
        ring_mean = result.metrics(f"st.ring-planet{n}")["contact_force_mean_N"]
        assert sun_mean == pytest.approx(expected, rel=0.005)
        # the planet's spin balance: equal forces at its two meshes
        assert ring_mean == pytest.approx(expected, rel=0.005)


def _lin_parker_frequencies(st, j_sun):
    """Natural frequencies of Lin and Parker's purely torsional model with a fixed ring [Hz].

    Coordinates u_s = rb_s theta_s, u_c = a theta_c, u_n = rb_p theta_n (translations along the
    lines of action), deflections delta_sn = u_s + u_n - u_c cos(alpha_s), delta_rn = -u_n - u_c
    cos(alpha_r) (u_r = 0), masses I_j / r_j^2; written from the paper, not from the package.
    """
    z_s, z_p, n = st.sun.teeth, st.planet.teeth, st.planets
    alpha = math.radians(20)
    rb_s, rb_p = z_s * MODULE * math.cos(alpha) / 2, z_p * MODULE * math.cos(alpha) / 2
    a = (z_s + z_p) * MODULE / 2
    r_p = z_p * MODULE / 2
    m_p = 7700 * math.pi * WIDTH * r_p**2
    j_p = m_p * r_p**2 / 2
    j_c = st.carrier_inertia + n * m_p * a**2 + 2.0
    plant = resolve(drivetrain(st, sun=j_sun, carrier=2.0))
    k_sp, k_rp = plant.mesh("st.sun-planet1").k_ave, plant.mesh("st.ring-planet1").k_ave
    size = 2 + n  # u_s, u_c, u_1 .. u_N
    k = np.zeros((size, size))
    for p in range(n):
        sun_mesh = np.zeros(size)
        sun_mesh[[0, 1, 2 + p]] = 1.0, -math.cos(alpha), 1.0
        ring_mesh = np.zeros(size)
        ring_mesh[[1, 2 + p]] = -math.cos(alpha), -1.0
        k += k_sp * np.outer(sun_mesh, sun_mesh) + k_rp * np.outer(ring_mesh, ring_mesh)
    sun_blank = 7700 * math.pi * WIDTH * (z_s * MODULE / 2) ** 4 / 2
    m = np.diag([(sun_blank + j_sun) / rb_s**2, j_c / a**2] + [j_p / rb_p**2] * n)
    eig = scipy.linalg.eigh(k, m, eigvals_only=True)
    return np.sqrt(np.clip(eig, 0.0, None)) / (2 * math.pi)


def test_linear_modes_match_lin_parker_with_their_multiplicities():
    st = stage(planets=4, z_s=20, z_p=18, z_r=56, damping_ratio=0.0)
    expected = _lin_parker_frequencies(st, j_sun=0.05)
    modes = linear_modes(drivetrain(st, sun=0.05, carrier=2.0))
    assert modes.natural_frequencies == pytest.approx(expected, rel=1e-9, abs=1e-6)
    # the rigid-body mode, two rotational modes and one planet mode of multiplicity N - 1 = 3
    distinct, counts = np.unique(np.round(expected, 6), return_counts=True)
    assert sorted(counts.tolist()) == [1, 1, 1, 3]
    assert distinct[counts == 3][0] > 0


def _phased_sun_stiffness(st, cycles=4, samples=3 * 4096):
    """K_m of each sun-planet mesh along a rigid turn of the stage: ``(one mesh, sum over planets)`` [N/m];
    a third of a mesh cycle is a whole number of samples, so the sampled curves cancel as the continuous ones."""
    plant = resolve(drivetrain(st, sun=0.05, carrier=2.0))
    ratios = plant.speed_ratios("carrier")
    meshes = [p for p in plant.meshes if ".sun-" in p.name]
    first = meshes[0]
    turn = cycles / first.cycles_per_revolution(ratios) * 2 * math.pi
    theta = np.arange(samples) / samples * turn
    curves = [np.asarray(p.stiffness_at(p.mesh_position({s: theta * ratios[s] for s in p.shafts})))
              for p in meshes]
    return first.cycles_per_revolution(ratios) * turn / (2 * math.pi), curves[0], sum(curves)


def _harmonic(signal, cycles, order):
    spectrum = np.fft.rfft(signal) / signal.size
    return 2 * abs(spectrum[int(round(order * cycles))])


def test_in_phase_planets_add_their_mesh_harmonics():
    st = stage()  # z_s / N = 7: every sun mesh in phase
    cycles, one, total = _phased_sun_stiffness(st)
    for order in (1, 2, 3):
        assert _harmonic(total, cycles, order) == pytest.approx(3 * _harmonic(one, cycles, order), rel=1e-9)


def test_sequential_phasing_cancels_where_l_zs_over_n_is_fractional():
    st = stage(z_s=20, z_p=19, z_r=58)  # (z_s + z_r) / 3 = 26, z_s / 3 fractional
    cycles, one, total = _phased_sun_stiffness(st)
    for order in (1, 2, 4, 5):
        assert _harmonic(one, cycles, order) > 1e6
        assert _harmonic(total, cycles, order) < 1e-9 * _harmonic(one, cycles, order)
    # l = 3: l z_s / N = 20, the planets add up
    assert _harmonic(total, cycles, 3) == pytest.approx(3 * _harmonic(one, cycles, 3), rel=1e-9)


def test_simulated_sun_torque_of_sequential_planets_cancels_at_the_first_mesh_order():
    st = stage(z_s=20, z_p=19, z_r=58, driving="carrier")
    dt = drivetrain(st, sun=0.05, carrier=2.0)
    result = nominal(dt, OperatingPoint("carrier", 500 * RPM, "sun", 50.0), ControllerSettings(bandwidth=2.0),
                     revolutions=1)
    # sun mesh cycles per carrier revolution: z_s (w_s - w_c) / w_c = z_r; the sun's torque is
    # rb_s times the sum of the sun-planet forces
    first_order = 58
    sun_sum = sum(result.contact_force[f"st.sun-planet{n}"] for n in (1, 2, 3))
    one = result.order_amplitudes(result.contact_force["st.sun-planet1"], [first_order, 3 * first_order], "carrier")
    total = result.order_amplitudes(sun_sum, [first_order, 3 * first_order], "carrier")
    assert one.amplitude[0] > 10.0
    assert total.amplitude[0] < 0.02 * one.amplitude[0]
    assert total.amplitude[1] == pytest.approx(3 * one.amplitude[1], rel=0.05)


def test_sun_ring_phase_of_unshifted_gears():
    assert sun_ring_phase(gear(21), gear(18), gear(57)) == 0.5
    assert sun_ring_phase(gear(21), gear(19), gear(59)) == 0.0


def test_internal_pair_by_hand():
    planet, ring = gear(18), gear(57)
    alpha = math.radians(20)
    rb_p, rb_r = 18 * MODULE * math.cos(alpha) / 2, 57 * MODULE * math.cos(alpha) / 2
    path = (math.sqrt((18 * MODULE / 2 + MODULE) ** 2 - rb_p**2) - math.sqrt((57 * MODULE / 2 - MODULE) ** 2 - rb_r**2)
            + (57 - 18) * MODULE / 2 * math.sin(alpha))
    assert internal.transverse_contact_ratio(planet, ring) == pytest.approx(path / (math.pi * MODULE * math.cos(alpha)),
                                                                          rel=1e-12)
    # ISO 6336-1: zn2 = infinity for the internal gear, q' = C1 + C2 / zn1 (unshifted)
    assert internal.iso_mesh_stiffness(planet, ring).c_th == pytest.approx(1 / (0.04723 + 0.15551 / 18), rel=1e-12)
    shifted_ring = gear(57, 0.3)
    q = 0.04723 + 0.15551 / 18 - 0.00193 * 0.3 + 0.00182 * 0.09
    assert internal.iso_mesh_stiffness(planet, shifted_ring, contact_ratio=1.5).c_th == pytest.approx(1 / q, rel=1e-12)


@pytest.mark.parametrize("changes, field, words", [
    ({"planets": 4}, "planets", "do not assemble"),  # (21 + 57) / 4
    ({"z_r": 58}, "ring", "z_s + 2 z_p"),
    ({"planets": 7, "z_s": 21, "z_p": 21, "z_r": 63}, "planets", "tip circles overlap"),
    ({"fixed": ()}, "fixed", "differential"),
    ({"fixed": ("ring", "carrier")}, "fixed", "exactly one"),
    ({"driving": "ring"}, "driving", "free members"),
    ({"sun_shaft": "st.planet1"}, "sun_shaft", "planet shafts"),
])
def test_bad_stages_name_field_and_value(changes, field, words):
    with pytest.raises(c.DrivetrainError) as err:
        drivetrain(stage(**changes))
    assert err.value.field == field and words in str(err.value)
    assert len(str(err.value).splitlines()) == 1


def test_a_planet_that_does_not_fit():
    # shifted planet: the sun-planet pair spreads, the ring-planet pair closes in
    st = c.PlanetaryStage("st", gear(21), gear(18, 0.4), gear(57), planets=3, fixed="ring", driving="sun",
                          sun_shaft="sun", carrier_shaft="carrier")
    with pytest.raises(c.DrivetrainError, match="does not fit"):
        drivetrain(st)


def test_a_negative_static_force_names_the_setting():
    dt = drivetrain(stage(driving="carrier"), sun=0.05, carrier=2.0).replace(
        add=(c.LoadTorque("load", "carrier", 300.0),))
    with pytest.raises(ValueError, match="driving = 'carrier'.*set driving = 'sun'"):
        static_state(dt, "sun", 100.0)


def test_a_free_member_without_inertia_is_refused_by_the_drivetrain():
    st = stage(sun_inertia=0.0)
    with pytest.raises(c.DrivetrainError, match="sun_inertia.*the free sun's shaft 'sun' carries no inertia"):
        c.Drivetrain("no carrier", (st,))

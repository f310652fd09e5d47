import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from pbmva_exudyn.absorbers.magnets.geometry import PAPER_GEOMETRY
from pbmva_exudyn.absorbers.magnets.magnetic_spring import (
    DEFAULT_ASPECT_RATIO,
    MAX_ENERGY_DENSITY,
    NDFEB_DENSITY,
    MagneticSpringDesign,
    energy_swing,
    rotor_inertia,
    spring_stiffness,
)

# Paper Table 3, single-spring columns: (A [Nm], n). The rows are scrambled in the text;
# these are the first-row amplitudes of the single-order designs.
TABLE3_SINGLE = [(1237.0, 25), (1094.0, 50), (1268.0, 75)]

amplitudes = st.floats(1e-3, 1e6, allow_nan=False)
pole_pair_numbers = st.integers(1, 500)
aspect_ratios = st.floats(1e-2, 1e2, allow_nan=False)
factors = st.floats(0.1, 10.0, allow_nan=False)


def test_constants_match_paper():
    assert NDFEB_DENSITY == 7550.0
    assert MAX_ENERGY_DENSITY == 403.8e3
    assert DEFAULT_ASPECT_RATIO == 1.0


def test_eq11_against_hand_arithmetic():
    # 2 A / (n E_max) = 2474 / 10095000 = 2.450718e-4; to the 4/3 via exp/log by hand.
    base = 2 * 1237 / (25 * 403800)
    by_hand = 7550 / 2.93 * 2.718281828459045 ** (4 / 3 * np.log(base))
    print(f"J_25(A=1237 Nm, k_AR=1) = {by_hand:.6e} kg m^2")
    assert rotor_inertia(1237.0, 25, aspect_ratio=1.0) == pytest.approx(by_hand, rel=1e-12)
    assert rotor_inertia(1237.0, 25) == pytest.approx(0.0395188, rel=1e-5)


def test_eq11_aspect_ratio_and_materials():
    ref = rotor_inertia(1237.0, 25)
    assert rotor_inertia(1237.0, 25, aspect_ratio=8.0) == pytest.approx(ref / 2, rel=1e-12)
    assert rotor_inertia(1237.0, 25, density=2 * NDFEB_DENSITY) == pytest.approx(2 * ref)
    # Twice the energy density is the same as half the amplitude.
    assert rotor_inertia(
        1237.0, 25, energy_density=2 * MAX_ENERGY_DENSITY
    ) == pytest.approx(rotor_inertia(618.5, 25), rel=1e-12)


def test_table3_springs_are_small_next_to_the_shaft():
    for amplitude, n in TABLE3_SINGLE:
        inertia = rotor_inertia(amplitude, n)
        print(f"A = {amplitude:.0f} Nm, n = {n}: J_n = {inertia:.4e} kg m^2")
        # Fast shaft carries 1.0242 kg m^2; a magnetic spring rotor is a few percent of it.
        assert 0 < inertia < 0.05


def test_eq11_ratio_laws():
    assert rotor_inertia(2000.0, 25) / rotor_inertia(1000.0, 25) == pytest.approx(
        2 ** (4 / 3), rel=1e-12
    )
    assert rotor_inertia(1000.0, 50) / rotor_inertia(1000.0, 25) == pytest.approx(
        2 ** (-4 / 3), rel=1e-12
    )


def test_eq11_vectorised():
    a = np.array([1237.0, 1094.0, 1268.0])
    n = np.array([25, 50, 75])
    got = rotor_inertia(a, n)
    assert isinstance(got, np.ndarray) and got.shape == (3,)
    np.testing.assert_allclose(got, [rotor_inertia(x, y) for x, y in zip(a, n)], rtol=1e-14)


@given(amplitudes, pole_pair_numbers, aspect_ratios, factors)
def test_eq11_scaling_laws_hold(amplitude, n, k_ar, factor):
    ref = rotor_inertia(amplitude, n, aspect_ratio=k_ar)
    assert rotor_inertia(factor * amplitude, n, aspect_ratio=k_ar) / ref == pytest.approx(
        factor ** (4 / 3), rel=1e-12
    )
    assert rotor_inertia(amplitude, 3 * n, aspect_ratio=k_ar) / ref == pytest.approx(
        3 ** (-4 / 3), rel=1e-12
    )
    assert rotor_inertia(amplitude, n, aspect_ratio=factor * k_ar) / ref == pytest.approx(
        factor ** (-1 / 3), rel=1e-12
    )


def test_zero_amplitude_is_no_spring():
    # Table 3 lists a 0 Nm spring: it must be accepted and weigh nothing.
    assert rotor_inertia(0.0, 75) == 0.0
    assert energy_swing(0.0, 75) == 0.0


def test_energy_swing_and_stiffness_from_the_torque_curve():
    spring = MagneticSpringDesign.from_torque(1237.0, 25, 3.718, geometry=PAPER_GEOMETRY)
    theta = np.linspace(0.0, 2 * np.pi, 200001)
    torque = spring.torque(theta)
    # Potential V = -int T dtheta; its swing is the stored energy, -dT/dtheta the stiffness.
    steps = 0.5 * (torque[1:] + torque[:-1]) * np.diff(theta)
    potential = -np.concatenate(([0.0], np.cumsum(steps)))
    assert np.ptp(potential) == pytest.approx(spring.energy_swing, rel=1e-6)
    assert np.max(np.abs(np.gradient(torque, theta))) == pytest.approx(spring.stiffness, rel=1e-6)
    assert spring.energy_swing == pytest.approx(2 * 1237 / 25)
    assert spring.stiffness == pytest.approx(25 * 1237)
    assert spring.rotor_inertia == rotor_inertia(1237.0, 25)


def test_design_is_frozen_and_plain():
    spring = MagneticSpringDesign.from_torque(1094.0, 50.0, 3.15, aspect_ratio=2.0, geometry=PAPER_GEOMETRY)
    assert isinstance(spring.pole_pairs, int) and spring.pole_pairs == 50
    assert spring.rotor_inertia == rotor_inertia(1094.0, 50, aspect_ratio=2.0)
    with pytest.raises(AttributeError):
        spring.amplitude = 1.0


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: rotor_inertia(-1.0, 25), "amplitude"),
        (lambda: rotor_inertia(np.nan, 25), "amplitude"),
        (lambda: rotor_inertia(1.0, 0), "pole_pairs"),
        (lambda: rotor_inertia(1.0, 2.5), "pole_pairs"),
        (lambda: rotor_inertia(1.0, [25, -50]), "pole_pairs"),
        (lambda: rotor_inertia(1.0, 25, aspect_ratio=0.0), "aspect_ratio"),
        (lambda: rotor_inertia(1.0, 25, aspect_ratio=-1.0), "aspect_ratio"),
        (lambda: rotor_inertia(1.0, 25, density=0.0), "density"),
        (lambda: rotor_inertia(1.0, 25, energy_density=-5.0), "energy_density"),
        (lambda: energy_swing(-1.0, 25), "amplitude"),
        (lambda: spring_stiffness(1.0, -3), "pole_pairs"),
        (lambda: MagneticSpringDesign.from_torque(1.0, 25, np.inf), "phase"),
        (lambda: MagneticSpringDesign.from_torque(-1.0, 25, 0.0), "amplitude"),
        (lambda: MagneticSpringDesign.from_torque([1.0, 2.0], 25, 0.0), "amplitude"),
    ],
)
def test_bad_input_names_the_parameter(call, name):
    with pytest.raises(ValueError, match=name):
        call()

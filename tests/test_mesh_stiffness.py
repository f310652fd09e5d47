import doctest
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pbmva_exudyn.gears import mesh_stiffness as ms
from pbmva_exudyn.gears.geometry import GearGeometry
from pbmva_exudyn.gears.iso6336 import iso_mesh_stiffness
from pbmva_exudyn.gears.mesh_stiffness import (
    CONTACT_RATIO_RANGE,
    mesh_stiffness,
    normalised_stiffness,
    pairs_in_contact,
    single_pair_stiffness,
    symbolic_ops,
)

N_SAMPLES = 20000  # midpoint rule over one period; the two jumps cost < 1e-4 relative


@st.composite
def meshes(draw):
    """A random valid gear pair, the contact ratio to use, and the ISO K_ave."""
    module = draw(st.floats(1e-3, 12e-3))
    alpha = math.radians(draw(st.floats(15.0, 25.0)))
    width = draw(st.floats(5e-3, 100e-3))
    g1, g2 = (
        GearGeometry(draw(st.integers(12, 150)), module, width, pressure_angle=alpha)
        for _ in range(2)
    )
    eps = draw(st.floats(1.05, 1.95))
    return g1, g2, eps, iso_mesh_stiffness(g1, g2, contact_ratio=eps).k_ave


def test_contact_ratio_range():
    assert CONTACT_RATIO_RANGE == (1.0, 2.0)
    for eps in (0.99, 2.0, float("nan")):
        with pytest.raises(ValueError, match="contact_ratio"):
            normalised_stiffness(0.3, eps)


def test_single_pair_stiffness_shape():
    eps = 1.6
    assert single_pair_stiffness(0.0, eps) == pytest.approx(0.55 / (0.85 * eps))
    assert single_pair_stiffness(1.0, eps) == pytest.approx(0.55 / (0.85 * eps))
    assert single_pair_stiffness(0.5, eps) == pytest.approx(1.0 / (0.85 * eps))
    u = (np.arange(N_SAMPLES) + 0.5) / N_SAMPLES
    assert single_pair_stiffness(u, eps).mean() == pytest.approx(1 / eps, rel=1e-8)


def test_reference_values_by_hand():
    # eps 1.75, s = 0.1: two pairs, u = 0.1/1.75 and 1.1/1.75
    u1, u2 = 0.1 / 1.75, 1.1 / 1.75
    hand = (-1.8 * (u1**2 + u2**2) + 1.8 * (u1 + u2) + 1.1) / (0.85 * 1.75)
    assert normalised_stiffness(0.1, 1.75) == pytest.approx(hand, rel=1e-14)
    assert normalised_stiffness(-0.9, 1.75) == pytest.approx(hand, rel=1e-12)
    # s = 0.9: one pair
    one_pair = single_pair_stiffness(0.9 / 1.75, 1.75)
    assert normalised_stiffness(7.9, 1.75) == pytest.approx(one_pair, rel=1e-12)


@settings(max_examples=150, deadline=None)
@given(meshes(), st.floats(-100.0, 100.0), st.booleans())
def test_mean_periodic_positive(mesh, theta0, use_wheel):
    g1, g2, eps, k_ave = mesh
    teeth = (g2 if use_wheel else g1).teeth
    period = 2 * math.pi / teeth
    theta = theta0 + period * (np.arange(N_SAMPLES) + 0.5) / N_SAMPLES
    km = mesh_stiffness(theta, teeth, eps, k_ave)
    assert km.mean() == pytest.approx(k_ave, rel=1e-3)
    assert np.all(km > 0)
    # away from the two jumps (s = 0 and s = eps - 1) a shift by one period changes nothing
    s = np.mod(teeth * theta / (2 * math.pi), 1.0)
    smooth = (np.abs(s - (eps - 1)) > 1e-6) & (s > 1e-6) & (s < 1 - 1e-6)
    shifted = mesh_stiffness(theta + period, teeth, eps, k_ave)
    np.testing.assert_allclose(shifted[smooth], km[smooth], rtol=1e-9)


@settings(max_examples=150, deadline=None)
@given(st.floats(1.05, 1.95), st.integers(-1000, 1000))
def test_switch_from_two_to_one_pair(eps, cycle):
    delta = 1e-9
    switch = cycle + eps - 1
    positions = np.array([cycle + delta, switch - delta, switch + delta, cycle + 1 - delta])
    assert pairs_in_contact(positions, eps).tolist() == [2, 2, 1, 1]
    before, after = normalised_stiffness(positions[1:3], eps)
    # the leaving pair drops out at its contact end u = 1, where k1 = 0.55 / (0.85 eps)
    assert before - after == pytest.approx(0.55 / (0.85 * eps), rel=1e-6)


def test_pairs_in_contact_dtype():
    assert pairs_in_contact(np.linspace(0, 3, 7), 1.5).dtype.kind == "i"


def test_symbolic_expression_matches_numpy():
    import exudyn

    esym = exudyn.symbolic
    esym.SetRecording(True)
    rng = np.random.default_rng(1)
    for eps in (1.05, 1.5475, 1.7547, 1.95):
        position = esym.Real("mesh_position", 0.0)
        expr = normalised_stiffness(position, eps, symbolic_ops())
        near_switch = [n + eps - 1 + d for n in (3, -4) for d in (-1e-9, 1e-9)]
        values = np.concatenate([rng.uniform(-50.0, 50.0, 200), [0.0, 1.0, -1.0], near_switch])
        symbolic = []
        for value in values:
            position.SetValue(float(value))
            symbolic.append(expr.Evaluate())
        np.testing.assert_allclose(symbolic, normalised_stiffness(values, eps), rtol=1e-12)


def test_docstring_examples():
    assert doctest.testmod(ms).failed == 0

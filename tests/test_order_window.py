"""The window of whole revolutions that an order analysis of a multi-stage gearbox needs."""

from fractions import Fraction

import pytest
from hypothesis import given, strategies as st

from pbmva_exudyn.drivetrain.solve.order_window import OrderWindowError, as_ratio, whole_revolutions


def test_two_stage_orders_need_three_input_revolutions():
    # 21/63 then 19/76: stage 2 meshes 19 times per middle-shaft revolution, a third of the input's
    stage2 = 19 * 21 / 63
    assert whole_revolutions({"stage1": 21.0, "stage2": stage2}) == 3
    # whole revolutions of the output shaft (a twelfth of the input's speed) as well
    assert whole_revolutions({"stage1": 21.0, "stage2": stage2, "output": 21 / 63 * 19 / 76}) == 12


def test_single_stage_needs_one_revolution():
    assert whole_revolutions({"mesh": 25.0, "2nd harmonic": 50.0}) == 1


@given(st.lists(st.tuples(st.integers(5, 150), st.integers(5, 150)), min_size=1, max_size=3))
def test_the_window_is_the_least_common_multiple_of_the_denominators(pairs):
    orders = {f"o{i}": a / b for i, (a, b) in enumerate(pairs)}
    n = whole_revolutions(orders)
    assert all((n * Fraction(a, b)).denominator == 1 for a, b in pairs)
    # no smaller window holds whole cycles of them all: every window that does is a multiple of n, so
    # it is enough that n over any of its prime factors does not
    assert all(any(((n // q) * Fraction(a, b)).denominator != 1 for a, b in pairs) for q in _prime_factors(n))


def _prime_factors(n):
    """By trial division up to sqrt(n): the window runs to millions of revolutions, a sieve to n took 0.3 s."""
    factors, q = set(), 2
    while q * q <= n:
        while n % q == 0:
            factors.add(q)
            n //= q
        q += 1
    return factors | ({n} if n > 1 else set())


def test_an_irrational_order_and_a_limit_are_refused_by_name():
    with pytest.raises(OrderWindowError, match="stage X: order 3.14159"):
        as_ratio(3.141592653589793, "stage X")
    with pytest.raises(OrderWindowError, match="needs a window of 12 revolutions.*limit of 5"):
        whole_revolutions({"a": 21.0, "b": 19 / 3, "c": 1 / 12}, limit=5)

"""How long an evaluation window must be for an order analysis to resolve every order of interest.

An order analysis in a shaft's angle domain (a Fourier series over whole revolutions) resolves an
order ``o`` exactly when the window holds a whole number of its cycles, ``n o`` for ``n`` whole
revolutions. In a multi-stage gearbox the mesh orders counted on one shaft are ratios of tooth numbers
(stage 2 of a 21/63 + 19/76 gearbox is order 19/3 of the input shaft), so one revolution is not
enough: the window needs the least ``n`` that makes every ``n o`` whole, the least common multiple of
their denominators. With whole revolutions of every other shaft an analysis reads (an absorber's shaft)
counted in too, that is the window's length in revolutions of the order shaft.

A window of whole cycles of every order can be far too long (the planetary stages of a wind-turbine
gearbox counted on its generator shaft need thousands of revolutions): :func:`nominal_window` then
resolves the orders it can within :data:`MAX_WINDOW_REVOLUTIONS`, covers at least one whole cycle of
every mesh (so that the peak-to-peak of each mesh's force sees its whole stiffness cycle), and names
the meshes whose orders it leaves unresolved.

Example
-------
>>> whole_revolutions({"stage 1": 21.0, "stage 2": 19 / 3, "middle shaft": 1 / 3})
3
"""

from __future__ import annotations

import math
from fractions import Fraction

MAX_WINDOW_REVOLUTIONS = 100
"""Longest default window [revolutions of the order shaft]: beyond it the orders are left unresolved (and
named) rather than the run made longer; a window the user asks for is not limited."""

MAX_DENOMINATOR = 100_000
"""Largest denominator of an order taken as a ratio of tooth numbers [-]: products of three stages' teeth
(up to about 150 each) stay below it only partly, so a larger one is refused with its name, not rounded."""


class OrderWindowError(ValueError):
    """Orders that no window of whole revolutions resolves (within the limit asked)."""


def as_ratio(value: float, name: str) -> Fraction:
    """``value`` as the ratio of whole numbers it is (tooth-number products), exactly to rounding."""
    ratio = Fraction(value).limit_denominator(MAX_DENOMINATOR)
    if not math.isclose(float(ratio), value, rel_tol=1e-12, abs_tol=1e-15):
        raise OrderWindowError(f"{name}: order {value!r} is not a ratio of whole numbers with a denominator up to "
                               f"{MAX_DENOMINATOR}: no window of whole revolutions resolves it; choose another order "
                               "shaft or the orders")
    return ratio


def whole_revolutions(orders: dict, limit: int | None = None) -> int:
    """Least number of revolutions holding whole cycles of every order.

    Parameters
    ----------
    orders : dict
        Name -> order [cycles per revolution of the order shaft]; a shaft's speed ratio to the order
        shaft counts as its order (its whole revolutions).
    limit : int, optional
        Largest window [revolutions] the caller accepts.

    Raises
    ------
    OrderWindowError
        Naming the order, when no window (or none within ``limit``) resolves it.
    """
    revolutions = 1
    for name, value in orders.items():
        needed = as_ratio(abs(value), name).denominator
        revolutions = revolutions * needed // math.gcd(revolutions, needed)
        if limit is not None and revolutions > limit:
            raise OrderWindowError(f"{name}: order {abs(value):.10g} needs a window of {revolutions} revolutions "
                                   f"with the others, above the limit of {limit}; choose another order shaft, "
                                   "the orders, or a longer window")
    return revolutions


def nominal_window(plant, order_shaft: str, whole_shafts=(), limit: int = MAX_WINDOW_REVOLUTIONS) -> tuple:
    """The default window of a nominal run, in revolutions of ``order_shaft``, and what it leaves unresolved.

    Parameters
    ----------
    plant : Plant
        The resolved drivetrain (:func:`~pbmva_exudyn.drivetrain.plant.plant.resolve`).
    order_shaft : str
        Shaft whose revolutions count the orders.
    whole_shafts : sequence of str
        Shafts that must turn whole revolutions too (an absorber's, whose orders count on it).
    limit : int
        :data:`MAX_WINDOW_REVOLUTIONS`.

    Returns
    -------
    (int, dict)
        The revolutions, and mesh name -> the revolutions its orders would need, for the meshes whose
        orders the window does not resolve (empty when it resolves them all).
    """
    ratios = plant.speed_ratios(order_shaft)
    revolutions = whole_revolutions({f"shaft {s!r}": ratios[s] for s in whole_shafts}, limit)
    # the peak-to-peak of a mesh's force needs one whole stiffness cycle of it in the window
    cycles = {p.name: p.cycles_per_revolution(ratios) for p in plant.meshes}
    cover = max((math.ceil(1.0 / c - 1e-9) for c in cycles.values() if c > 0), default=1)
    unresolved = {}
    for name, c in cycles.items():
        try:
            needed = whole_revolutions({name: c})
        except OrderWindowError:
            needed = math.inf
        joint = revolutions * needed // math.gcd(revolutions, needed) if needed < math.inf else math.inf
        if joint <= limit:
            revolutions = joint
        else:
            unresolved[name] = needed
    # whole multiples keep the resolved orders resolved
    return revolutions * math.ceil(cover / revolutions), unresolved

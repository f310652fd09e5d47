"""Options of a PBMVA design study, checked before anything is simulated: candidate orders,
order configurations, backend, budget, cost and the rest of :func:`~pbmva_exudyn.absorbers.optimization.optimize`.

Example
-------
>>> configurations([25, 50, 75])
[(25,), (50,), (75,), (25, 50), (25, 75), (50, 75), (25, 50, 75)]
>>> check_orders([25, 25])
Traceback (most recent call last):
...
pbmva_exudyn.absorbers.design_options.OptionError: orders = [25, 25]: an order is given twice
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from . import backends
from .design_problem import COSTS
from .hot_start import METHODS
from ..drivetrain.files.model_schema import ORDER
from ..drivetrain.plant.plant import resolve

HARMONICS = 3
"""Harmonics of a mesh order a default set of candidate orders holds (the paper's 25, 50, 75)."""

_WHOLE = 1e-9
"""Relative tolerance of a whole order [-]: speed ratios are products of tooth ratios."""


class OptionError(ValueError):
    """A bad optimization option; the message names the option and its value."""

    def __init__(self, option, value, problem):
        self.option, self.value = option, value
        super().__init__(f"{option} = {value!r}: {problem}")


def configurations(orders, combinations="all") -> list:
    """Order configurations to design.

    Parameters
    ----------
    orders : sequence of int
        Candidate orders.
    combinations : str or sequence
        ``"all"`` (every non-empty subset, singles first), ``"singles"``, a list of order
        tuples, or the CLI text form ``"25;25+50"``. Each configuration is sorted and
        given once.

    Example
    -------
    >>> configurations([25, 50, 75])
    [(25,), (50,), (75,), (25, 50), (25, 75), (50, 75), (25, 50, 75)]
    >>> configurations([25, 50], "25;25+50")
    [(25,), (25, 50)]
    """
    orders = check_orders(orders)
    if combinations == "all":
        return [s for k in range(1, len(orders) + 1) for s in itertools.combinations(orders, k)]
    if combinations == "singles":
        return [(n,) for n in orders]
    if isinstance(combinations, str):
        try:
            combinations = [[int(v) for v in part.split("+")] for part in combinations.split(";") if part.strip()]
        except ValueError:
            raise OptionError("combinations", combinations, "must be 'all', 'singles' or a list like "
                              "'25;25+50'") from None
    if not combinations:
        raise OptionError("combinations", combinations, "no configuration given")
    result = []
    for conf in combinations:
        conf = tuple(sorted(check_orders(conf, "combinations")))
        missing = [n for n in conf if n not in orders]
        if missing:
            raise OptionError("combinations", list(conf), f"orders {missing} are not candidate orders {list(orders)}")
        result.append(conf)
    return list(dict.fromkeys(result))


def check_orders(orders, option="orders") -> tuple:
    """Orders as a tuple of distinct integers >= 1, or :class:`OptionError`."""
    try:
        values = tuple(orders)
    except TypeError:
        raise OptionError(option, orders, "must be a list of integers >= 1") from None
    if not values or not all(isinstance(n, (int, np.integer)) and not isinstance(n, bool) and n >= 1
                             for n in values):
        raise OptionError(option, list(values), "must be a non-empty list of integers >= 1")
    if len(set(values)) != len(values):
        raise OptionError(option, list(values), "an order is given twice")
    beyond = next((n for n in values if ORDER(n)), None)
    if beyond is not None:
        # a design's file must keep its pole pairs in this range, or simulate --absorber refuses it
        raise OptionError(option, list(values), f"order {beyond} {ORDER(beyond)} (the pole pairs of a magnetic spring)")
    return tuple(int(n) for n in values)


def check_options(backend, budget, seed, cost, tolerance, workers, max_amplitude, hot_start, speed_rpm,
                   torque_Nm):
    def number(value, low, strict):
        return (isinstance(value, (int, float, np.number)) and not isinstance(value, bool) and math.isfinite(value)
                and (value > low if strict else value >= low))

    if backend not in backends.BACKENDS:
        raise OptionError("backend", backend, f"unknown backend (known: {', '.join(backends.BACKENDS)})")
    if not isinstance(budget, (int, np.integer)) or isinstance(budget, bool) or budget < 1:
        raise OptionError("budget", budget, "must be an integer >= 1 (evaluations per configuration)")
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
        raise OptionError("seed", seed, "must be an integer >= 0")
    if cost not in COSTS:
        raise OptionError("cost", cost, f"unknown cost (known: {', '.join(COSTS)})")
    if not number(tolerance, 0.0, True):
        raise OptionError("tolerance", tolerance, "must be a finite number > 0")
    if not hasattr(workers, "submit") and (not isinstance(workers, (int, np.integer)) or workers < 1):
        raise OptionError("workers", workers, "must be an integer >= 1 or a concurrent.futures Executor")
    if not number(max_amplitude, 0.0, True):
        raise OptionError("max_amplitude", max_amplitude, "the amplitude bound must be a finite number > 0 [Nm]")
    if hot_start not in METHODS:
        raise OptionError("hot_start", hot_start, f"unknown method (known: {', '.join(METHODS)})")
    if speed_rpm is not None and not number(speed_rpm, 0.0, True):
        raise OptionError("speed_rpm", speed_rpm, "must be a finite speed > 0 [rpm]")
    if torque_Nm is not None and not number(torque_Nm, 0.0, False):
        raise OptionError("torque_Nm", torque_Nm, "must be a finite load torque >= 0 [Nm]")


def _whole(value) -> bool:
    return round(value) >= 1 and abs(value - round(value)) <= _WHOLE * value


def mesh_orders(plant, shaft: str) -> dict:
    """Mesh name -> its first order counted per revolution of ``shaft`` [-].

    Example
    -------
    >>> from pbmva_exudyn.drivetrain.files.model_file import load_model
    >>> orders = mesh_orders(load_model("models/two_stage_gearbox.toml").drivetrain, "motor")
    >>> {k: round(v, 3) for k, v in orders.items()}
    {'stage1': 21.0, 'stage2': 6.333}
    """
    ratios = plant.speed_ratios(shaft)
    return {p.name: p.cycles_per_revolution(ratios) for p in resolve(plant).meshes}


def default_orders(plant, shaft: str, mesh: str | None = None, harmonics: int = HARMONICS) -> tuple:
    """The candidate orders of a mesh on the absorber shaft: its first order and harmonics.

    ``mesh`` by default is the first mesh whose order is whole on ``shaft`` (a spring has a whole
    number of pole pairs).

    Raises
    ------
    OptionError
        When that order is not whole on ``shaft``; the message names the shafts where it is.

    Example
    -------
    >>> from pbmva_exudyn.drivetrain.files.model_file import load_model
    >>> default_orders(load_model("models/two_stage_gearbox.toml").drivetrain, "middle", "stage2")
    (19, 38, 57)
    """
    orders = mesh_orders(plant, shaft)
    chosen = mesh or next((name for name, o in orders.items() if _whole(o)), None)
    if chosen is None or not _whole(orders[chosen]):
        names = [chosen] if chosen else list(orders)
        where = []
        for name in names:
            on = [f"{s} ({round(o)})" for s in plant.shafts if _whole(o := mesh_orders(plant, s)[name])]
            where.append(f"{name}: {orders[name]:.4g} here, whole on " + (", ".join(on) or "no shaft"))
        raise OptionError("orders", "(default)", f"no mesh order is whole on the absorber shaft {shaft!r}, so no "
                          f"spring reaches it ({'; '.join(where)}): give [absorber] orders or move the absorber")
    first = round(orders[chosen])
    return tuple(k * first for k in range(1, harmonics + 1))


def model_orders(model, mesh: str | None = None) -> tuple:
    """A model's candidate orders: its ``[absorber] orders``, or :func:`default_orders` without them."""
    ab = model.absorber
    return tuple(ab.orders) or default_orders(model.drivetrain, ab.shaft, mesh)


def order_warnings(plant, shaft: str, orders) -> list:
    """One line per requested order that reaches no mesh: no whole multiple of a mesh order on ``shaft``.

    A spring at such an order puts a torque on the shaft that no mesh's ripple has, so it can only
    add vibration.

    Example
    -------
    >>> from pbmva_exudyn.drivetrain.files.model_file import load_model
    >>> print(*order_warnings(load_model("models/two_stage_gearbox.toml").drivetrain, "middle", [17, 19]))
    ... # doctest: +NORMALIZE_WHITESPACE
    order 17 reaches no mesh of 'two_stage_gearbox' on shaft 'middle' (mesh orders there: stage1 63, stage2 19):
    its spring can only add vibration
    """
    first = mesh_orders(plant, shaft)
    shown = ", ".join(f"{name} {o:.4g}" for name, o in first.items())
    return [f"order {n} reaches no mesh of {plant.name!r} on shaft {shaft!r} (mesh orders there: {shown}): its spring "
            "can only add vibration" for n in orders if not any(_whole(n / o) for o in first.values() if o > 0)]

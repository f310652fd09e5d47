"""First amplitudes and phases of the springs (paper sec. 3, "hot start").

Both starts use the Fourier coefficients of the original system's contact force in the
angle of the absorber shaft at the candidate orders, written per order as
``[a, b] = [A cos(phi), A sin(phi)]`` of ``A sin(n theta + phi)``; a spring
``A_n sin(n theta + phi_n)`` is written the same way.

- ``"influence"`` (default): as in rotor balancing, two probe runs per order (a spring
  ``p sin(n theta)`` and ``p cos(n theta)``) give the linear map ``G`` from every spring's
  ``[a, b]`` to the contact-force harmonics; the start solves ``y0 + G x = 0`` for the
  springs of a configuration (least squares). The absorber torque reaches the mesh
  through the shaft dynamics, which ``G`` contains.
- ``"fourier"``: the naive sign flip, a spring of amplitude ``lever arm * |F_n|`` in
  antiphase with the contact-force harmonic. It ignores the shaft dynamics.

Example
-------
>>> from pbmva_exudyn.drivetrain.files.model_file import load_model
>>> from pbmva_exudyn.absorbers.design_problem import DesignProblem
>>> problem = DesignProblem.from_model(load_model("models/wind_turbine.toml"), orders=(25,))
>>> design = hot_start(problem, (25,), max_amplitude=6000.0)
>>> 1300 < design.amplitudes[0] < 1500, round(design.phases[0], 1)  # [Nm], [rad]
(True, -1.1)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .design_problem import DesignProblem, simulate

METHODS = ("influence", "fourier")

_MIN_PROBE = 0.01
"""Smallest probe amplitude, as a fraction of the amplitude bound, for an order the original hardly shows."""


def harmonics(record) -> np.ndarray:
    """``[a_1, b_1, a_2, b_2, ...]`` of a record's contact force at the problem's orders [N]."""
    if record["harmonics_N"] is None:
        raise ValueError(f"the simulation of {record['orders']} failed: {record['error']}")
    return np.asarray(record["harmonics_N"], dtype=float).ravel()


def _spring(u):
    """``(amplitude, phase)`` of a spring's ``[a, b]``."""
    return float(math.hypot(u[0], u[1])), float(math.atan2(u[1], u[0]))


@dataclass(frozen=True)
class InfluenceMap:
    """Linear map from spring coefficients to contact-force harmonics.

    Attributes
    ----------
    orders : tuple of int
        Candidate orders, the rows and columns in pairs ``(a, b)``.
    baseline : numpy.ndarray
        ``y0``, harmonics of the original system, shape ``(2N,)`` [N].
    matrix : numpy.ndarray
        ``G``, shape ``(2N, 2N)`` [N/Nm]: column ``2j`` (``2j + 1``) is the change of the
        harmonics per Nm of ``sin`` (``cos``) torque of order ``orders[j]``.
    probe_amplitudes : tuple of float
        Probe amplitude per order [Nm].
    """

    orders: tuple
    baseline: np.ndarray
    matrix: np.ndarray
    probe_amplitudes: tuple

    def start(self, orders, max_amplitude: float) -> tuple:
        """``(amplitudes [Nm], phases [rad])`` of the springs of ``orders`` that cancel their harmonics.

        Amplitudes above ``max_amplitude`` [Nm] are cut to it.
        """
        index = [2 * self.orders.index(n) + k for n in orders for k in (0, 1)]
        x = np.linalg.lstsq(self.matrix[np.ix_(index, index)], -self.baseline[index], rcond=None)[0]
        springs = [_spring(x[2 * i:2 * i + 2]) for i in range(len(orders))]
        return tuple(min(a, max_amplitude) for a, _ in springs), tuple(p for _, p in springs)


def probe_designs(problem: DesignProblem, original: dict, max_amplitude: float) -> list:
    """The ``2N`` probe designs ``(orders, amplitudes, phases)``: a sine and a cosine spring per order.

    Each probe is as strong as the naive estimate of its order (so the map is measured
    where the start will land), at least 1 % of ``max_amplitude``.
    """
    y0 = harmonics(original)
    designs = []
    for j, n in enumerate(problem.orders):
        naive = problem.lever_arm * math.hypot(y0[2 * j], y0[2 * j + 1])
        p = min(max(naive, _MIN_PROBE * max_amplitude), max_amplitude)
        designs += [((n,), (p,), (0.0,)), ((n,), (p,), (math.pi / 2.0,))]
    return designs


def influence_map(problem: DesignProblem, original: dict, probes: list) -> InfluenceMap:
    """:class:`InfluenceMap` from the original record and the probe records (as :func:`probe_designs`)."""
    y0 = harmonics(original)
    columns = [(harmonics(r) - y0) / r["amplitudes_Nm"][0] for r in probes]
    return InfluenceMap(tuple(problem.orders), y0, np.column_stack(columns),
                        tuple(r["amplitudes_Nm"][0] for r in probes[::2]))


def fourier_start(problem: DesignProblem, original: dict, orders, max_amplitude: float) -> tuple:
    """``(amplitudes [Nm], phases [rad])`` of the naive start: antiphase with the force harmonic."""
    y0 = harmonics(original)
    amplitudes, phases = [], []
    for n in orders:
        j = problem.orders.index(n)
        a, phi = _spring(y0[2 * j:2 * j + 2])
        amplitudes.append(min(problem.lever_arm * a, max_amplitude))
        phases.append(math.remainder(phi + math.pi, 2.0 * math.pi))
    return tuple(amplitudes), tuple(phases)


def hot_start(problem: DesignProblem, orders, method: str = "influence", max_amplitude: float = math.inf,
              evaluate=None):
    """The start design of one configuration, simulating what it needs.

    Parameters
    ----------
    problem : DesignProblem
        Its ``orders`` must contain ``orders``.
    orders : sequence of int
        Orders of the springs.
    method : {"influence", "fourier"}
    max_amplitude : float
        Amplitude bound [Nm].
    evaluate : callable, optional
        ``evaluate(designs) -> records`` (an :meth:`Evaluator.evaluate`); by default the
        designs are simulated one after the other.

    Returns
    -------
    PbmvaDesign
    """
    if method not in METHODS:
        raise ValueError(f"hot_start = {method!r}: unknown method (known: {', '.join(METHODS)})")
    if evaluate is None:
        def evaluate(designs):
            return [simulate(problem, *d) for d in designs]
    original = evaluate([((), (), ())])[0]
    if method == "fourier":
        start = fourier_start(problem, original, orders, max_amplitude)
    else:
        probes = evaluate(probe_designs(problem, original, max_amplitude))
        start = influence_map(problem, original, probes).start(orders, max_amplitude)
    return problem.design(orders, *start)

"""Start designs of a PBMVA configuration: the hot start, turned, sub-configurations and a scan.

Example
-------
>>> starts = start_designs((75,), ((1300.0,), (-0.38,)), 6000.0, designed={})
>>> len(starts), round(starts["hot_start_turned"][1][0], 2)  # 2 starts and 8 phases x 2 amplitudes
(18, 2.76)
"""

from __future__ import annotations

import math


SCAN_PHASES = 8
"""Phases of the coarse scan per order, a full turn [-]."""

SCAN_AMPLITUDES = (1.0, 2.0)
"""Amplitudes of the coarse scan, times the hot start's [-]: on the wind-turbine case the p2p
optima of the single orders 25, 50 and 75 lie at 0.86, 1.11 and 2.03 times the
harmonic-cancelling amplitude of the influence start."""

_SCAN_FLOOR = 0.05
"""Smallest scan amplitude, as a fraction of the amplitude bound: an order whose hot start is
near zero is still scanned at a useful size."""


def start_designs(conf, analytic, max_amplitude, designed) -> dict:
    """Named start designs ``(amplitudes [Nm], phases [rad])`` of one configuration.

    The p2p cost is not smooth and its optimum need not lie near the harmonic-cancelling
    hot start: for order 75 alone on the wind-turbine case the influence start makes the
    ripple worse, its phase is about pi off the optimum, and a single Nelder-Mead run from
    it stops at A = 0. So every configuration starts from the best of:

    - ``"hot_start"``: the analytic start, and ``"hot_start_turned"``: its phases turned by pi;
    - ``"sub:ORDERS"``: the best design of every sub-configuration already designed in the
      study, with zero amplitude on the orders it lacks (a configuration can then never end
      above its sub-configurations), and ``"singles"``, the singles' bests together;
    - ``"scan:N:K"``: where no sub-configuration carries order N, a coarse scan of its
      phase (:data:`SCAN_PHASES` values) at :data:`SCAN_AMPLITUDES` times its start
      amplitude, the other orders at their start.

    Parameters
    ----------
    conf : tuple of int
    analytic : tuple
        ``(amplitudes, phases)`` of the hot start.
    max_amplitude : float
        [Nm]
    designed : dict
        Order tuple -> best ``(amplitudes, phases)`` of configurations designed before.
    """
    amplitudes, phases = (list(v) for v in analytic)
    starts = {"hot_start": (tuple(amplitudes), tuple(phases)),
              "hot_start_turned": (tuple(amplitudes), tuple(math.remainder(p + math.pi, 2 * math.pi)
                                                            for p in phases))}
    covered = set()
    for sub, (sub_amplitudes, sub_phases) in designed.items():
        if len(sub) < len(conf) and set(sub) <= set(conf):
            values = dict(zip(sub, zip(sub_amplitudes, sub_phases)))
            starts["sub:" + "+".join(map(str, sub))] = (
                tuple(values[n][0] if n in values else 0.0 for n in conf),
                tuple(values[n][1] if n in values else p for n, p in zip(conf, phases)))
            covered |= {n for n in sub if values[n][0] > 0.0}
    if len(conf) > 1 and all((n,) in designed for n in conf):
        starts["singles"] = (tuple(designed[(n,)][0][0] for n in conf), tuple(designed[(n,)][1][0] for n in conf))
    for i, n in enumerate(conf):
        if n in covered:
            continue
        size = max(amplitudes[i], _SCAN_FLOOR * max_amplitude)
        for k in range(SCAN_PHASES):
            for factor in SCAN_AMPLITUDES:
                a, p = list(amplitudes), list(phases)
                a[i] = min(factor * size, max_amplitude)
                p[i] = math.remainder(phases[i] + 2 * math.pi * k / SCAN_PHASES, 2 * math.pi)
                starts[f"scan:{n}:{k}:{factor:g}"] = (tuple(a), tuple(p))
    return {name: (tuple(min(a, max_amplitude) for a in amp), ph) for name, (amp, ph) in starts.items()}

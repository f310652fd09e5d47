"""The :func:`scipy.integrate.solve_ivp` call and its per-state absolute tolerances."""

from __future__ import annotations

import time
from typing import Sequence

import numpy as np
from scipy.integrate import solve_ivp


def deflection_scale(force: float, k_ave: float) -> float:
    """Natural scale of the deflection [m]: the static one, ``|F0| / K_ave``, at least 1e-7 m.

    Without load (``F0 = 0``) 1e-6 m stands in, so that ``atol`` stays meaningful.
    """
    return max(abs(force) / k_ave if force != 0.0 else 1e-6, 1e-7)


def atol_vector(atol, rtol: float, scales: Sequence[float]) -> np.ndarray | float:
    """``atol`` for solve_ivp: ``rtol`` times each state's scale when ``atol`` is None.

    A user ``atol`` may be a scalar or one value per state (in the scenario's state order).
    """
    if atol is None:
        return rtol * np.asarray(scales, dtype=float)
    a = np.asarray(atol, dtype=float)
    if a.ndim == 0:
        return float(a)
    if a.shape != (len(scales),):
        raise ValueError(f"atol must be a scalar or have {len(scales)} entries (state order), got {a.shape}")
    return a


def solve(fun, t_span, y0, t_eval, method, rtol, atol, max_step):
    """``(solution, wall time of the solve_ivp call [s])``; raises when the solver fails."""
    kw = {} if max_step is None else {"max_step": max_step}
    t0 = time.perf_counter()
    sol = solve_ivp(fun, t_span, y0, method=method, t_eval=t_eval, rtol=rtol, atol=atol, **kw)
    dt = time.perf_counter() - t0
    if not sol.success:
        raise RuntimeError(f"solve_ivp failed: {sol.message}")
    return sol, dt

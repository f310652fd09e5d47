"""Optimizer backends behind one interface: scipy Nelder-Mead, differential evolution, NOMAD 4.

A backend minimises an objective over a box ``[lower, upper]`` (the optimization works
in scaled variables of order 1) from a start ``x0``. The objective is called as
``objective(x) -> float`` and, for batches that may run in parallel,
``objective.map(xs) -> list of float``. It keeps the best point itself, counts the
evaluation budget and may raise to end the run (budget spent, study stopped); so a
backend returns only a message about how it ended. Every backend is deterministic for a
given seed.

Example
-------
>>> import numpy as np
>>> class Quadratic:
...     def __call__(self, x):
...         return float(np.sum((np.asarray(x) - 0.3) ** 2))
...     def map(self, xs):
...         return [self(x) for x in xs]
>>> run("scipy", Quadratic(), [0.5, 0.5], [0.0, 0.0], [1.0, 1.0], BackendOptions())[:9]
'converged'
"""

from __future__ import annotations

import contextlib
import math
import signal
import threading
from dataclasses import dataclass

import numpy as np
import scipy.optimize

BACKENDS = ("scipy", "scipy-de", "nomad")
"""``scipy``: Nelder-Mead with restarts; ``scipy-de``: differential evolution; ``nomad``: NOMAD 4."""

# Nelder-Mead starting simplex, in scaled units: an amplitude moves by half of its own
# value (the p2p optima lie at 0.9-2 times the hot-start amplitude), at least _MIN_STEP;
# a phase by 0.05 of pi (0.16 rad: the best start is within about 0.1 rad).
_AMPLITUDE_STEP = 0.5
_MIN_STEP = 0.02
_PHASE_STEP = 0.05

_NOMAD_LOCK = threading.Lock()
"""NOMAD keeps global state (random generator, cache): one run at a time per process."""


@dataclass(frozen=True)
class BackendOptions:
    """Settings shared by the backends.

    Parameters
    ----------
    seed : int
        Random seed (DE population, NOMAD directions) [-].
    tolerance : float
        Convergence tolerance on the scaled variables and on the cost relative to the
        original system's [-].
    batch_size : int
        NOMAD block size (points evaluated in parallel); fixed rather than tied to the
        worker count so the search path does not depend on the machine [-].
    population : int
        DE population per decision variable (scipy's ``popsize``) [-].
    amplitude_mask : tuple of bool
        Which variables are amplitudes (sized steps of the Nelder-Mead simplex).
    """

    seed: int = 0
    tolerance: float = 1e-3
    batch_size: int = 4
    population: int = 8
    amplitude_mask: tuple = ()


def _simplex(x0, lower, upper, options):
    x0 = np.asarray(x0, dtype=float)
    amplitude = np.zeros(x0.size, bool)
    amplitude[:len(options.amplitude_mask)] = options.amplitude_mask
    steps = np.where(amplitude, np.maximum(_AMPLITUDE_STEP * np.abs(x0), _MIN_STEP), _PHASE_STEP)
    vertices = [x0]
    for i, step in enumerate(steps):
        v = x0.copy()
        v[i] = x0[i] + step if x0[i] + step <= upper[i] else x0[i] - step
        vertices.append(v)
    return np.array(vertices)


def nelder_mead(objective, x0, lower, upper, options: BackendOptions) -> str:
    """Nelder-Mead, restarted from its best point with a fresh simplex until a restart gains
    less than the tolerance (a collapsed simplex is its usual failure on a p2p cost)."""
    x, best = np.asarray(x0, dtype=float), math.inf
    bounds = scipy.optimize.Bounds(lower, upper)
    for restart in range(10_000):
        result = scipy.optimize.minimize(
            objective, x, method="Nelder-Mead", bounds=bounds,
            options={"initial_simplex": _simplex(x, lower, upper, options), "xatol": options.tolerance,
                     "fatol": options.tolerance, "maxfev": 10**9, "maxiter": 10**9})
        if not result.fun < best - options.tolerance:
            return f"converged after {restart} restarts"
        x, best = result.x, result.fun
    return "restart limit"


def differential_evolution(objective, x0, lower, upper, options: BackendOptions) -> str:
    """scipy's differential evolution, the hot start in its first population, each
    generation one parallel batch (``updating='deferred'``)."""
    result = scipy.optimize.differential_evolution(
        objective, list(zip(lower, upper)), x0=x0, rng=options.seed, popsize=options.population,
        tol=options.tolerance, polish=False, updating="deferred", maxiter=10**6,
        # the batch goes through the objective's cache and log, not scipy's wrapper of it
        workers=lambda _, xs: objective.map(list(xs)))
    return str(result.message)


@contextlib.contextmanager
def python_sigint():
    """Give SIGINT back to Python afterwards (NOMAD installs its own handler and keeps it).

    Only the main thread can set handlers; a NOMAD run in another thread leaves the
    restore to the caller's own ``python_sigint`` in the main thread.
    """
    main = threading.current_thread() is threading.main_thread()
    handler = signal.getsignal(signal.SIGINT) if main else None
    try:
        yield
    finally:
        if handler is not None:
            signal.signal(signal.SIGINT, handler)


def nomad(objective, x0, lower, upper, options: BackendOptions) -> str:
    """NOMAD 4 (PyNomadBBO) mesh adaptive direct search with block evaluation.

    An exception raised inside a PyNomad callback crashes the interpreter, so the block
    function catches everything, reports the block as failed (NOMAD then ends quickly)
    and the exception is raised again once NOMAD has returned. NOMAD also takes over
    SIGINT: a Ctrl-C ends its run with the stop reason "Ctrl-C", raised here as
    ``KeyboardInterrupt``.
    """
    import PyNomad

    raised = []

    def block(points):
        try:
            if raised:
                return [False] * points.size()
            xs = [[points.get_x(k).get_coord(i) for i in range(len(x0))] for k in range(points.size())]
            costs = objective.map(xs)
            for k, f in enumerate(costs):
                if math.isfinite(f):
                    points.get_x(k).setBBO(repr(float(f)).encode())
            return [math.isfinite(f) for f in costs]
        except BaseException as err:  # noqa: BLE001 - re-raised after NOMAD returns
            raised.append(err)
            return [False] * points.size()

    params = ["BB_OUTPUT_TYPE OBJ", f"MAX_BB_EVAL {10**9}", f"BB_MAX_BLOCK_SIZE {options.batch_size}",
              "DISPLAY_DEGREE 0", f"SEED {options.seed}", f"MIN_MESH_SIZE * {options.tolerance}"]
    with _NOMAD_LOCK, python_sigint():
        PyNomad.setSeed(options.seed)
        result = PyNomad.optimize(block, [float(v) for v in x0], list(lower), list(upper), params)
    if raised:
        raise raised[0]
    if "Ctrl-C" in result["stop_reason"]:
        raise KeyboardInterrupt
    best = result["x_best_feas"][0] if result["x_best_feas"] else result["x_single_best"]
    return f"{result['stop_reason']}; best {best}"


_RUNNERS = {"scipy": nelder_mead, "scipy-de": differential_evolution, "nomad": nomad}


def run(backend: str, objective, x0, lower, upper, options: BackendOptions) -> str:
    """Minimise with a named backend (one of :data:`BACKENDS`); returns how it ended."""
    if backend not in _RUNNERS:
        raise ValueError(f"backend = {backend!r}: unknown (known: {', '.join(BACKENDS)})")
    return _RUNNERS[backend](objective, np.asarray(x0, dtype=float), np.asarray(lower, dtype=float),
                             np.asarray(upper, dtype=float), options)

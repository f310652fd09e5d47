"""PBMVA design by optimization over order configurations (paper sec. 3, Fig. 6, Table 3).

For each configuration (a set of spring orders) the amplitudes and phases minimise a
cost of the ``nominal`` scenario, by default the contact-force peak-to-peak, from the hot
start (:mod:`~pbmva_exudyn.absorbers.hot_start`). The decision variables are scaled: amplitude
``A / max_amplitude`` in [0, 1] and phase ``(phi - phi_start) / pi`` in [-1, 1], a full
turn centred on the start, so every backend sees a box and the phase needs no wrap.

Independent evaluations run in parallel: the configurations (one optimizer thread each,
simulations on the executor), DE generations and NOMAD blocks. The optimizers are
deterministic for a seed and every evaluation is logged as it finishes, so a resumed
run replays the logged path and simulates only new points.

Example
-------
>>> import pbmva_exudyn as pv
>>> result = optimize(pv.load_model("models/wind_turbine.toml"), combinations=[(25,)], budget=30,
...                   progress=False)  # doctest: +SKIP
>>> result.configurations[0].reduction_percent  # doctest: +SKIP
44.2
"""

from __future__ import annotations

import contextlib
import dataclasses
import logging
import math
import sys
import time
from concurrent.futures import ThreadPoolExecutor, wait
from dataclasses import dataclass, field

import numpy as np
from tqdm import tqdm

from . import backends
from .designs import PbmvaDesign
from ..drivetrain.build.builder import SolverError
from ..drivetrain.description.model import require_model
from .design_problem import WORKER_MODULES, DesignProblem, with_originals
from .evaluation_log import EvaluationLog, Evaluator, design_key, record_key
from ..drivetrain.solve.step_check import check_step
from .design_options import OptionError, check_options, check_orders, configurations, model_orders, order_warnings
from .hot_start import InfluenceMap, fourier_start, influence_map, probe_designs
from ..parallel import check_main_guard, completed, make_executor
from .starts import start_designs

logger = logging.getLogger(__name__)

DEFAULT_BUDGET = 120
"""Evaluations per configuration by default [-]."""


_KEY_DECIMALS = 12
"""Scaled variables are rounded to this many decimals (6e-9 Nm, 3e-12 rad) before evaluation."""


class BudgetExhausted(Exception):
    """The configuration has used its evaluation budget."""


@dataclass
class ConfigurationResult:
    """The optimized PBMVA of one configuration.

    Attributes
    ----------
    orders : tuple of int
    design : PbmvaDesign
    cost : float
        Cost of the design [N or Nm].
    original_cost : float
        Cost of the original system [N or Nm].
    metrics : dict
        Window metrics of the design (contact force p2p [N], ...).
    starts : dict
        The analytic hot starts ``"influence"`` / ``"fourier"`` ->
        ``{"design", "cost", "reduction_percent"}``.
    evaluations : int
        Distinct designs the optimizer asked for (the budget counts these) [-].
    simulations : int
        Of those, the ones simulated in this run (the rest came from the log) [-].
    wall_time_s : float
        Of this configuration alone [s].
    message : str
        Which start the backend began from and how it ended.
    start_count : int
        Start designs evaluated before the backend (:func:`start_designs`) [-].
    """

    orders: tuple
    design: PbmvaDesign
    cost: float
    original_cost: float
    metrics: dict
    starts: dict
    evaluations: int
    simulations: int
    wall_time_s: float
    message: str
    start_count: int = 0

    @property
    def reduction_percent(self) -> float:
        """``100 (1 - cost / original_cost)`` [%]."""
        return reduction(self.cost, self.original_cost)


@dataclass
class OptimizationResult:
    """All configurations of one study, with the original system and the influence map.

    ``simulations`` counts the runs simulated by this call, ``cache_hits`` the evaluations
    answered from the log (a resumed run) or repeated within the run. ``step_check`` is the
    step every evaluation used and its step-doubling error estimate
    (:func:`~pbmva_exudyn.drivetrain.solve.step_check.check_step`, on the original system).
    ``warnings`` names the candidate orders that reach no mesh
    (:func:`~pbmva_exudyn.absorbers.design_options.order_warnings`).
    """

    problem: DesignProblem
    cost_name: str
    original_cost: float
    original_metrics: dict
    influence: InfluenceMap
    configurations: list = field(default_factory=list)
    simulations: int = 0
    cache_hits: int = 0
    wall_time_s: float = 0.0
    step_check: dict = field(default_factory=dict)
    warnings: list = field(default_factory=list)

    @property
    def best(self) -> ConfigurationResult:
        """The configuration with the lowest cost."""
        return min(self.configurations, key=lambda r: r.cost)


def reduction(cost, original_cost) -> float:
    """Ripple reduction ``100 (1 - cost / original)`` [%]."""
    return 100.0 * (1.0 - cost / original_cost)


class _Objective:
    """Scaled variables -> cost / original cost for one configuration; keeps the best and the budget."""

    def __init__(self, evaluator, orders, start_phases, max_amplitude, original_cost, budget, fit):
        self.evaluator, self.orders, self.start_phases, self.fit = evaluator, orders, start_phases, fit
        self.max_amplitude, self.original_cost, self.budget = max_amplitude, original_cost, budget
        self.seen = set()
        self.best_cost, self.best_record = math.inf, None

    def physical(self, x):
        """``(orders, amplitudes [Nm], phases [rad])`` of scaled ``x``, moved inside the envelope."""
        # scipy's DE hands x0 back through its own scaling, an ulp off: rounding keeps the cache key
        x = np.round(np.asarray(x, dtype=float), _KEY_DECIMALS)
        amplitudes = self.fit(self.orders, [float(np.clip(a, 0.0, 1.0)) * self.max_amplitude for a in x[0::2]])
        phases = tuple(math.remainder(p0 + math.pi * float(u), 2.0 * math.pi)
                       for p0, u in zip(self.start_phases, x[1::2]))
        return self.orders, amplitudes, phases

    def scaled(self, amplitudes, phases=None):
        """Scaled vector of amplitudes [Nm] and phases [rad] (default: the start phases)."""
        phases = self.start_phases if phases is None else phases
        return np.ravel([[a / self.max_amplitude, math.remainder(p - p0, 2.0 * math.pi) / math.pi]
                         for a, p, p0 in zip(amplitudes, phases, self.start_phases)])

    def map(self, xs):
        designs = [self.physical(x) for x in xs]
        keys = [design_key(*d) for d in designs]
        new = [k for k in dict.fromkeys(keys) if k not in self.seen]
        allowed = self.seen | set(new[:self.budget - len(self.seen)])
        designs = [d for d, k in zip(designs, keys) if k in allowed]
        records = self.evaluator.evaluate(designs)
        self.seen = allowed
        for r in records:
            cost = self.evaluator.cost(r)
            if self.best_record is None or cost < self.best_cost:
                self.best_cost, self.best_record = cost, r
        if len(designs) < len(keys):
            raise BudgetExhausted
        return [self.evaluator.cost(r) / self.original_cost for r in records]

    def __call__(self, x):
        return self.map([x])[0]


@contextlib.contextmanager
def _progress_bar(enabled, total):
    """tqdm bar of the evaluations on stderr (a terminal only) that ends at 100 % when the study does.

    ``total`` is an estimate: a configuration that converges early stops short of its budget,
    and a design asked for twice counts twice. A study that fails or is interrupted keeps its
    bar where it stopped.
    """
    with tqdm(total=total, unit="eval", desc="PBMVA design", file=sys.stderr, dynamic_ncols=True,
              disable=not (enabled and sys.stderr.isatty())) as bar:
        yield bar
        bar.total = bar.n


def optimize(model, orders=None, combinations="all", *, backend: str = "scipy", budget: int | None = None,
             seed: int = 0, tolerance: float = 1e-3, cost: str = "contact_force_p2p", workers=1,
             log_path=None, resume: bool = False, progress: bool = True, hot_start: str = "influence",
             max_amplitude: float | None = None, include_rotor_inertia: bool | None = None,
             speed_rpm: float | None = None, torque_Nm: float | None = None,
             on_evaluation=None, problem=None, given_starts=(), mesh: str | None = None) -> OptimizationResult:
    """Optimize a PBMVA for every configuration of candidate orders.

    Parameters
    ----------
    model : Model
        A loaded model file or a ``pv.Model(drivetrain=..., operating_point=...)``; its
        ``absorber`` (a model file's ``[absorber]``) gives shaft, orders, k_AR, amplitude bound
        and the rotor-inertia switch.
    orders : sequence of int, optional
        Candidate orders [-] (default: the model's).
    combinations : str or sequence
        See :func:`~pbmva_exudyn.absorbers.design_options.configurations`.
    backend : {"scipy", "scipy-de", "nomad"}
        Nelder-Mead with restarts, differential evolution, or NOMAD 4.
    budget : int, optional
        Distinct evaluations per configuration [-] (default
        :data:`~pbmva_exudyn.absorbers.optimization.DEFAULT_BUDGET`).
    seed : int
    tolerance : float
        Convergence tolerance, scaled variables and relative cost [-].
    cost : {"contact_force_p2p", "transmitted_torque_p2p", "contact_force_rms"}
    workers : int or concurrent.futures.Executor
        1: everything in this process; N > 1: a process pool of N (from a script, call it under
        ``if __name__ == "__main__":``, :func:`~pbmva_exudyn.parallel.check_main_guard`); or any
        executor (e.g. dask's ``client.get_executor()``).
    log_path : str or Path, optional
        JSON-lines evaluation log.
    resume : bool
        Continue from the records in ``log_path`` instead of starting it afresh.
    progress : bool
        tqdm bar on stderr (only when stderr is a terminal).
    hot_start : {"influence", "fourier"}
        Start of the optimizers; both starts are evaluated and reported.
    max_amplitude : float, optional
        Amplitude bound [Nm] (default: the model's).
    include_rotor_inertia : bool, optional
        Simulate the eq. 11 rotor inertias (default: the model's).
    speed_rpm, torque_Nm : float, optional
        Operating point other than the model's [rpm], [Nm].
    on_evaluation : callable, optional
        ``on_evaluation(record)`` after each new simulation is logged; raising stops the run.
    mesh : str, optional
        The mesh whose ripple the designs minimise (``DesignProblem.mesh``; default of a multi-stage
        model: the worst of every mesh's cost relative to its original).
    problem : MapProblem, optional
        An operating map built beforehand (:func:`~pbmva_exudyn.absorbers.map_design.map_problem`)
        instead of the model's single point, its steps fixed already; ``orders``, ``speed_rpm``,
        ``torque_Nm`` and ``include_rotor_inertia`` must then be None.
    given_starts : sequence of PbmvaDesign
        More start designs (a neighbour's best, a design to beat), each evaluated first as a
        start of the configuration with its orders; such a configuration skips the coarse
        phase scan of :func:`~pbmva_exudyn.absorbers.starts.start_designs`.

    Returns
    -------
    OptimizationResult

    Raises
    ------
    TypeError
        For a ``model`` that is not a :class:`~pbmva_exudyn.drivetrain.description.model.Model`.
    OptionError
        (a ValueError) for a bad option, before anything is simulated.
    MainGuardMissing
        (a SystemExit) For worker processes asked for from a script's top level outside its main
        guard, before anything is simulated.
    KeyboardInterrupt
        When interrupted; the log keeps every finished evaluation.
    """
    start_time = time.perf_counter()
    model = require_model(model, "optimize")
    budget = DEFAULT_BUDGET if budget is None else budget
    max_amplitude = model.absorber.max_amplitude if max_amplitude is None else max_amplitude
    check_options(backend, budget, seed, cost, tolerance, workers, max_amplitude, hot_start, speed_rpm, torque_Nm)
    # the pool starts after the step check and the original's runs: a script that cannot start it learns so now
    check_main_guard(workers)
    if problem is None:
        orders = check_orders(model_orders(model, mesh) if orders is None else orders)
        problem = DesignProblem.from_model(model, orders, speed_rpm=speed_rpm, torque_Nm=torque_Nm,
                                           include_rotor_inertia=include_rotor_inertia, mesh=mesh)
        # the step is checked once, on the original system, and fixed for every design
        step = check_step(problem.plant, problem.operating_point, problem.controller, problem.solver)
        problem = with_originals(dataclasses.replace(problem, solver=step.solver(problem.solver)))
        step_check = step.to_json()
    else:
        given = {"orders": orders, "speed_rpm": speed_rpm, "torque_Nm": torque_Nm,
                 "include_rotor_inertia": include_rotor_inertia}
        for name, value in given.items():
            if value is not None:
                raise OptionError(name, value, "the given problem fixes it")
        orders, step_check = problem.orders, problem.step_check
    confs = configurations(orders, combinations)
    notes = order_warnings(problem.points[0].plant, problem.shaft, orders)
    for note in notes:
        logger.warning("%s", note)
    # the box holds no amplitude that the envelope would cut at every order
    max_amplitude = problem.max_amplitude(orders, max_amplitude)
    options = backends.BackendOptions(seed=int(seed), tolerance=float(tolerance))
    executor, own_pool = make_executor(workers, WORKER_MODULES)
    # original, 2 probes per order, and per configuration its two analytic starts and its budget
    total = 1 + 2 * len(orders) + len(confs) * (2 + budget)
    with EvaluationLog(log_path, problem.fingerprint, resume) as log, _progress_bar(progress, total) as bar, \
            backends.python_sigint():
        evaluator = Evaluator(problem, log, executor, bar, on_evaluation, cost, own_executor=own_pool)
        try:
            result = _study(evaluator, problem, confs, backend, budget, max_amplitude, hot_start, options,
                            given_starts)
        except BaseException:
            # an own pool is stopped at once, not after every running simulation has finished
            evaluator.stop()
            raise
        finally:
            if own_pool:
                executor.shutdown(wait=True, cancel_futures=True)
    result.simulations, result.cache_hits = evaluator.simulations, evaluator.cache_hits
    result.step_check, result.warnings = step_check, notes
    result.wall_time_s = time.perf_counter() - start_time
    return result


def _levels(confs):
    """Configurations grouped by size, smallest first: a level may start from the ones below."""
    sizes = sorted({len(conf) for conf in confs})
    return [[conf for conf in confs if len(conf) == size] for size in sizes]


def _study(evaluator, problem, confs, backend, budget, max_amplitude, hot_start, options, given_starts=()):
    original = evaluator.evaluate([((), (), ())])[0]
    original_cost = evaluator.cost(original)
    if not math.isfinite(original_cost):
        raise SolverError(original["error_time_s"], f"the original system: {original['error']}")
    influence = influence_map(problem, original, evaluator.evaluate(probe_designs(problem, original, max_amplitude)))
    result = OptimizationResult(problem, evaluator.cost_name, original_cost, original["metrics"], influence)
    designed = {}

    def one(conf):
        t0 = time.perf_counter()
        analytic = {name: (problem.fit(conf, start[0]), start[1]) for name, start in
                    (("influence", influence.start(conf, max_amplitude)),
                     ("fourier", fourier_start(problem, original, conf, max_amplitude)))}
        references = dict(zip(analytic, evaluator.evaluate([(conf, *s) for s in analytic.values()])))
        given = {f"given:{i}": (tuple(min(a, max_amplitude) for a in d.amplitudes), d.phases)
                 for i, d in enumerate(given_starts) if d.orders == conf}
        starts = start_designs(conf, analytic[hot_start], max_amplitude, designed)
        if given:
            # a given design already lies in a good basin: the coarse scan, there to find one, is left out
            starts = {name: start for name, start in starts.items() if not name.startswith("scan:")}
        starts = {**given, **starts}
        objective = _Objective(evaluator, conf, starts["hot_start"][1], max_amplitude, original_cost, budget,
                               problem.fit)
        names = list(starts)
        try:
            costs = objective.map([objective.scaled(*starts[name]) for name in names])
        except BudgetExhausted:
            message, chosen = "budget spent on the starts", None
        else:
            chosen = names[int(np.argmin(costs))]
            # centred on the chosen start as it was evaluated, so the phase box is a full turn
            # around it and the backend's first call is a cache hit
            _, amplitudes, objective.start_phases = objective.physical(objective.scaled(*starts[chosen]))
            x0 = objective.scaled(amplitudes)
            options_conf = dataclasses.replace(options, amplitude_mask=(True, False) * len(conf))
            try:
                message = backends.run(backend, objective, x0, [0.0, -1.0] * len(conf), [1.0, 1.0] * len(conf),
                                       options_conf)
            except BudgetExhausted:
                message = "budget spent"
        # the best of every evaluation of this configuration, never the optimizer's last point; springs of
        # A = 0 are the original system, so no configuration reports a design worse than none
        none = {**original, "orders": list(conf), "amplitudes_Nm": [0.0] * len(conf),
                "phases_rad": [0.0] * len(conf)}
        best = min([r for r in (objective.best_record, *references.values()) if r is not None] + [none],
                   key=lambda r: (evaluator.cost(r), r is none, record_key(r)))
        if best is none:
            message = f"{message}; no design beat the original, A = 0 reported"
        designed[conf] = (tuple(best["amplitudes_Nm"]), tuple(best["phases_rad"]))
        keys = objective.seen | {record_key(r) for r in references.values()}
        return ConfigurationResult(
            conf, _design(problem, best), evaluator.cost(best), original_cost, best["metrics"],
            {k: {"design": _design(problem, r), "cost": evaluator.cost(r),
                 "reduction_percent": reduction(evaluator.cost(r), original_cost)} for k, r in references.items()},
            len(objective.seen), len(keys - evaluator.log.loaded), time.perf_counter() - t0,
            f"from {chosen}: {message}" if chosen else message, len(starts))

    for level in _levels(confs):
        if evaluator.executor is None or len(level) == 1:
            done = [one(conf) for conf in level]
        else:
            done = _in_threads(one, level, evaluator)
        result.configurations += done
    order = {conf: i for i, conf in enumerate(confs)}
    result.configurations.sort(key=lambda r: order[r.orders])
    return result


def _design(problem, record):
    return problem.design(record["orders"], record["amplitudes_Nm"], record["phases_rad"])


def _in_threads(function, items, evaluator):
    """``[function(item) for item in items]``, one thread each; the first failure stops them all.

    The first failure is the one raised: the others follow from the stop (``Stopped``, a
    cancelled simulation, a pool shut down under a thread).
    """
    with ThreadPoolExecutor(len(items), thread_name_prefix="pbmva-configuration") as threads:
        futures = []
        try:
            # a Ctrl-C while the threads start must stop them too, or the pool's exit waits for
            # every configuration's whole budget
            futures += [threads.submit(function, item) for item in items]
            # polling: the kernel may hand a Ctrl-C to any thread, and the main thread, blocked in a
            # plain wait, would raise it only once every configuration had finished
            failed = next((f for f in completed(futures) if f.exception() is not None), None)
        except BaseException:  # interrupted while waiting
            evaluator.stop()
            raise
        if failed is not None:
            evaluator.stop()
            wait(futures)
            raise failed.exception()
        return [f.result() for f in futures]

"""PBMVA design over the operating map: one evaluation is a design simulated at every point of a
speed x torque grid, and its cost is a map objective of the ratios ``p2p / p2p_original``.

A :class:`MapProblem` stands in for the single-point
:class:`~pbmva_exudyn.absorbers.design_problem.DesignProblem` in the same optimizer, hot start
and evaluation log (:func:`~pbmva_exudyn.absorbers.optimization.optimize` with ``problem=``):
the evaluator runs its points in parallel and :meth:`MapProblem.combine` turns their records
into one record that keeps every point's metrics. The objectives (:data:`OBJECTIVES`):

- ``"weighted"``: the time-weighted mean of the ratios, weights of a load spectrum
  (:func:`~pbmva_exudyn.absorbers.load_spectrum.read_load_spectrum`; uniform by default);
- ``"minimax"``: the worst ratio of the map;

and the constraint ``never_worse``: no point above its original. It is a barrier in the sense
of Deb's feasibility rule (K. Deb, Comput. Methods Appl. Mech. Engrg. 186 (2000) 311-338): an
infeasible design costs ``1 + sum of its excess ratios``. Every feasible design costs at most 1
(its ratios are all at most 1, and so are their mean and maximum) and the original costs 1, so
an infeasible design never ranks before a feasible one, the reported best is feasible whenever
one was evaluated, and the excess still grades the infeasible designs, so that a direct search
started outside walks back in. A penalty ``objective + mu excess`` ranks a slightly infeasible
design first whenever the trade-off beats ``mu``.

Grids are fractions of the model's operating point (the paper's case: 1000 rpm, 15 kNm);
:mod:`~pbmva_exudyn.absorbers.load_spectrum` checks them and the weights.

Example
-------
>>> map_cost([0.9, 1.2], (0.5, 0.5), "weighted"), map_cost([0.9, 1.2], (0.5, 0.5), "weighted", True)
(1.05, 1.2)
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
from dataclasses import dataclass, field

import numpy as np

from .designs import PbmvaDesign
from .design_problem import COSTS, DesignProblem, simulate
from .design_options import model_orders
from .load_spectrum import LoadSpectrum, check_grid, check_objective, check_weights
from .optimization import optimize
from .scheduled import ScheduledPbmva
from ..drivetrain.plant.damping_models import scale_mesh_damping
from ..drivetrain.solve.step_check import check_step
from ..parallel import make_executor, map_tasks


def map_cost(ratios, weights, objective: str, never_worse: bool = False) -> float:
    """The map objective of per-point ratios ``p2p / p2p_original`` [-] (module docstring).

    A point that failed (an infinite or NaN ratio) makes the cost infinite, whatever its weight.
    """
    r = np.asarray(ratios, dtype=float)
    if not np.all(np.isfinite(r)):
        return math.inf
    excess = float(np.sum(np.maximum(r - 1.0, 0.0)))
    if never_worse and excess > 0.0:
        return 1.0 + excess
    return float(np.dot(weights, r)) if objective == "weighted" else float(np.max(r))


@dataclass(frozen=True)
class MapProblem:
    """A design problem over a speed x torque grid (build it with :func:`map_problem`).

    Parameters
    ----------
    points : tuple of DesignProblem
        One per grid point, damping-scale-major, then torque-major: point
        ``(k * len(torques) + i) * len(speeds) + j`` is damping scale ``k``, torque ``i``, speed ``j``;
        each with its checked step.
    speed_fractions, torque_fractions : tuple of float
        Of the model's operating point [-].
    weights : tuple of float
        Shares of the points, summing to 1 [-] (the damping scales share each point's equally).
    original : tuple of dict
        Per point, the original system's metrics of :data:`~pbmva_exudyn.absorbers.design_problem.COSTS`.
    objective : {"weighted", "minimax"}
    never_worse : bool
        The constraint that no point is above its original.
    step_check : dict
        The step check of every point (not part of the fingerprint: the steps are in the points).
    damping_scales : tuple of float
        Factors on every mesh's damping ratio [-]
        (:func:`~pbmva_exudyn.drivetrain.plant.damping_models.scale_mesh_damping`): a design robust to an
        uncertain damping, with the objective over them as over the map.
    """

    points: tuple
    speed_fractions: tuple
    torque_fractions: tuple
    weights: tuple
    original: tuple
    objective: str = "weighted"
    never_worse: bool = False
    step_check: dict = field(default_factory=dict, compare=False, repr=False)
    damping_scales: tuple = (1.0,)

    @property
    def orders(self) -> tuple:
        return self.points[0].orders

    @property
    def shaft(self) -> str:
        return self.points[0].shaft

    @property
    def include_rotor_inertia(self) -> bool:
        return self.points[0].include_rotor_inertia

    @property
    def lever_arm(self) -> float:
        """As :attr:`DesignProblem.lever_arm` [m] (one plant on every point)."""
        return self.points[0].lever_arm

    @property
    def nominal_index(self) -> int:
        """The point nearest the nominal speed, torque and damping."""
        j = int(np.argmin(np.abs(np.asarray(self.speed_fractions) - 1.0)))
        i = int(np.argmin(np.abs(np.asarray(self.torque_fractions) - 1.0)))
        k = int(np.argmin(np.abs(np.asarray(self.damping_scales) - 1.0)))
        return (k * len(self.torque_fractions) + i) * len(self.speed_fractions) + j

    @property
    def fingerprint(self) -> str:
        """Hash of the points' fingerprints, the weights, originals and objective."""
        text = repr((self.speed_fractions, self.torque_fractions, self.weights, self.original, self.objective,
                     self.never_worse, self.damping_scales)) + "".join(p.fingerprint for p in self.points)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def design(self, orders, amplitudes, phases):
        return self.points[0].design(orders, amplitudes, phases)

    @property
    def geometry(self):
        return self.points[0].geometry

    @property
    def envelope(self):
        return self.points[0].envelope

    @property
    def aspect_ratio(self) -> float:
        return self.points[0].aspect_ratio

    def fit(self, orders, amplitudes) -> tuple:
        return self.points[0].fit(orders, amplitudes)

    def envelope_limit(self, design) -> str:
        return self.points[0].envelope_limit(design)

    def max_amplitude(self, orders, bound: float) -> float:
        return self.points[0].max_amplitude(orders, bound)

    def metric(self, cost: str) -> str:
        """The record metric of a cost of :data:`COSTS`: ``map_<cost>``, the map objective of its ratios."""
        return f"map_{cost}"

    def ratios(self, record, cost: str = "contact_force_p2p") -> np.ndarray:
        """Per point ``metric / original metric`` of a combined record [-], in :attr:`points` order."""
        metric = COSTS[cost]
        return np.array([p["metrics"][metric] / o[metric] for p, o in zip(record["points"], self.original)])

    def combine(self, records) -> dict:
        """One evaluation record from the points' records (:attr:`points` order).

        The design and the first error come from the points; ``metrics`` holds ``map_<cost>``
        for every cost; ``points`` every point's ``metrics``, ``harmonics_N`` and ``error``.
        ``harmonics_N``, which the hot start cancels, is the weighted mean of the points'
        contact-force harmonics, each over its original p2p, times the weighted mean original
        p2p [N]: linear in the harmonics, so the influence map of these records is the weighted
        map of the points.
        """
        first = records[0]
        record = {"orders": first["orders"], "amplitudes_Nm": first["amplitudes_Nm"],
                  "phases_rad": first["phases_rad"],
                  "error": next((r["error"] for r in records if r["error"]), None),
                  "points": [{k: r[k] for k in ("metrics", "harmonics_N", "error")} for r in records],
                  "simulation_time_s": sum(r["simulation_time_s"] for r in records)}
        record["metrics"] = {f"map_{cost}": map_cost(self.ratios(record, cost), self.weights, self.objective,
                                                     self.never_worse) for cost in COSTS}
        record["harmonics_N"] = None
        if all(r["harmonics_N"] is not None for r in records):
            p2p = np.array([o["contact_force_p2p_N"] for o in self.original])
            w = np.asarray(self.weights)
            scaled = sum(wk / pk * np.asarray(r["harmonics_N"]) for wk, pk, r in zip(w, p2p, records))
            record["harmonics_N"] = (float(np.dot(w, p2p)) * scaled).tolist()
        return record


def _point_setup(point: DesignProblem):
    """A grid point with its step checked and fixed, and its original metrics (a worker task)."""
    step = check_step(point.plant, point.operating_point, point.controller, point.solver)
    fixed = dataclasses.replace(point, solver=step.solver(point.solver))
    original = simulate(fixed, (), (), ())
    if original["error"] is not None:
        op = point.operating_point
        raise ValueError(f"the original system at {op.speed_rpm:.0f} rpm, {op.load_torque:.0f} Nm failed: "
                         f"{original['error']}")
    return fixed, step.to_json(), {m: original["metrics"][m] for m in COSTS.values()}


def map_problem(model, speed_fractions, torque_fractions, weights=None, *, objective: str = "weighted",
                never_worse: bool = False, orders=None, include_rotor_inertia=None, workers=1,
                damping_scales=(1.0,)) -> MapProblem:
    """The map problem of a model: check every point's step and simulate its original, in parallel.

    Parameters
    ----------
    model : Model
    speed_fractions, torque_fractions : sequence of float or str
        Of the operating point [-], e.g. ``"0.5,0.75,1.0"``.
    weights : table or LoadSpectrum, optional
        ``[torque][speed]`` shares (:func:`~pbmva_exudyn.absorbers.load_spectrum.check_weights`) or a
        load spectrum of this grid.
    objective : {"weighted", "minimax"}
    never_worse : bool
    orders : sequence of int, optional
        Candidate orders (default: the model's).
    include_rotor_inertia : bool, optional
    workers : int or concurrent.futures.Executor
    damping_scales : sequence of float or str
        Factors on every mesh's damping ratio [-], e.g. ``"0.5,1,2"``: the grid repeats at each.

    Raises
    ------
    OptionError
        (a ValueError, one line) for a bad grid, weights or objective, before anything is simulated.
    """
    speeds, torques = check_grid("speeds", speed_fractions), check_grid("torques", torque_fractions)
    check_objective(objective)
    scales = check_grid("damping_scales", damping_scales)
    shares = (weights.weights_for(speeds, torques) if isinstance(weights, LoadSpectrum)
              else check_weights(weights, speeds, torques))
    shares = tuple(w / len(scales) for _ in scales for w in shares)
    base = DesignProblem.from_model(model, model_orders(model) if orders is None else orders,
                                    include_rotor_inertia=include_rotor_inertia)
    grid = [dataclasses.replace(base, plant=scale_mesh_damping(base.plant, d),
                                operating_point=base.operating_point.scaled(s, t))
            for d in scales for t in torques for s in speeds]
    setups = map_tasks(_point_setup, [(p,) for p in grid], workers, False, "map points")
    points, steps, original = zip(*setups)
    return MapProblem(tuple(points), speeds, torques, shares, tuple(original), objective, bool(never_worse),
                      {"points": list(steps)}, scales)


def point_tasks(problem: MapProblem, design=None) -> list:
    """The simulations ``(point problem, orders, amplitudes, phases)`` of a design on every point.

    ``design`` is a PbmvaDesign (the same at every point), a :class:`ScheduledPbmva` (its
    design at each point's load torque), any other absorber with ``elements()`` (a TMD, added
    to each point's plant) or None (the original system). Run them with ``simulate(*task)``
    and join the records with :meth:`MapProblem.combine`.
    """
    if design is None:
        return [(p, (), (), ()) for p in problem.points]
    if isinstance(design, PbmvaDesign):
        return [(p, design.orders, design.amplitudes, design.phases) for p in problem.points]
    if isinstance(design, ScheduledPbmva):
        return [(p, *design.parameters(p.operating_point.load_torque)) for p in problem.points]
    return [(dataclasses.replace(p, plant=p.plant.replace(add=design.elements())), (), (), ()) for p in problem.points]


def design_schedule(model, torque_fractions, orders, *, given_starts=(), speed_fraction: float = 1.0,
                    workers=1, **options) -> tuple:
    """A load-scheduled PBMVA: one single-point design per torque level, at one speed.

    The levels are designed from the highest torque down, each started (beside the usual
    starts of :func:`~pbmva_exudyn.absorbers.optimization.optimize`) from the best design of
    the level above and from ``given_starts``. A fixed design among them is so never better
    at a level's own point than that level's design.

    Parameters
    ----------
    model : Model
    torque_fractions : sequence of float or str
        Of the nominal torque [-].
    orders : sequence of int
        The one configuration of every level.
    given_starts : sequence of PbmvaDesign
        Designs to start every level from (e.g. the single-point design).
    speed_fraction : float
        Of the nominal speed, where every level is designed [-].
    workers : int or concurrent.futures.Executor
        One pool serves every level.
    **options
        Further options of :func:`~pbmva_exudyn.absorbers.optimization.optimize` (budget,
        backend, seed, progress...).

    Returns
    -------
    (ScheduledPbmva, list of OptimizationResult)
        The schedule and the level results, both by increasing torque.
    """
    torques = sorted(check_grid("torques", torque_fractions))
    speed = check_grid("speed_fraction", [speed_fraction])[0]
    op = model.operating_point
    executor, own = make_executor(workers)
    results, neighbour = {}, ()
    try:
        for t in reversed(torques):
            result = optimize(model, combinations=[tuple(orders)], workers=executor or 1,
                              speed_rpm=speed * op.speed_rpm, torque_Nm=t * op.load_torque,
                              given_starts=(*neighbour, *given_starts), **options)
            results[t] = result
            neighbour = (result.best.design,)
    finally:
        if own:
            executor.shutdown(wait=True, cancel_futures=True)
    levels = [results[t] for t in torques]
    return ScheduledPbmva(tuple(t * op.load_torque for t in torques), tuple(r.best.design for r in levels)), levels

"""A PBMVA design problem and one evaluation of it: :class:`DesignProblem` and :func:`simulate`.

A problem is what an evaluation simulates (plant, operating point, controller, the shaft and
orders of the springs, the mesh whose ripple counts); :func:`simulate` runs one design of it
through the ``nominal`` scenario and returns a JSON-ready record. The log and the batches of
evaluations are in :mod:`~pbmva_exudyn.absorbers.evaluation_log`.

Example
-------
>>> from pbmva_exudyn.drivetrain.files.model_file import load_model
>>> problem = DesignProblem.from_model(load_model("models/wind_turbine.toml"))
>>> original = simulate(problem, (), (), ())
>>> record = simulate(problem, (25,), (600.0,), (-1.8,))  # 600 Nm, -1.8 rad
>>> record["metrics"]["contact_force_p2p_N"] < 0.9 * original["metrics"]["contact_force_p2p_N"]
True
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import inspect
import math
import signal
import threading
import time
from dataclasses import dataclass

from ..drivetrain.description import components as c
from .designs import PbmvaDesign
from .magnets.geometry import Envelope, MagnetGeometry, envelope_of, geometry_of
from ..drivetrain.build.builder import SolverError
from ..drivetrain.plant.plant import resolve
from ..drivetrain.solve.scenarios import nominal
from ..drivetrain.description.settings import RPM, ControllerSettings, OperatingPoint, SolverSettings

COSTS = {"contact_force_p2p": "contact_force_p2p_N", "transmitted_torque_p2p": "transmitted_torque_p2p_Nm",
         "contact_force_rms": "contact_force_rms_N"}
"""Cost names -> the window metric of the first mesh they minimise."""

_KEPT_METRICS = (*COSTS.values(), "contact_force_mean_N", "contact_loss_fraction")

WORKER_MODULES = (__name__, "pbmva_exudyn.signals.order_analysis", "exudyn.itemInterface", "scipy.interpolate",
                  "scipy.signal")
"""What :func:`simulate` imports, at the top or on its first call: a process pool's forkserver imports them
once for all its workers (:func:`~pbmva_exudyn.parallel.make_executor`)."""


@dataclass(frozen=True)
class DesignProblem:
    """What an evaluation simulates: plant, operating point and how springs are sized.

    Parameters
    ----------
    plant : Drivetrain
        Gears and inertias without drives, loads or the absorber being designed.
    operating_point : OperatingPoint
    controller : ControllerSettings
    shaft : str
        Shaft carrying the springs.
    orders : tuple of int
        Candidate orders; every evaluation records the contact-force harmonics at them.
    aspect_ratio : float
        k_AR, axial length over air-gap radius [-].
    include_rotor_inertia : bool
        Simulate the springs' rotor inertias.
    solver : SolverSettings
    mesh : str, optional
        The mesh whose contact force the design minimises. None: the first mesh of a single stage;
        of a multi-stage plant, every mesh's metric relative to its original, the worst counts
        (``worst_<metric>``: that ratio times the first mesh's original, so that a reduction reads
        as for one mesh).
    original : tuple, optional
        ``(mesh, metrics)`` pairs of the original system, which the worst ratio needs
        (:func:`with_originals` sets them).
    geometry : MagnetGeometry
        Cross-section and rotor-inertia variant of the springs.
    envelope : Envelope
        The space the springs must fit (:meth:`fit` moves every design inside it).
    """

    plant: c.Drivetrain
    operating_point: OperatingPoint
    controller: ControllerSettings
    shaft: str
    orders: tuple
    aspect_ratio: float
    include_rotor_inertia: bool
    solver: SolverSettings = SolverSettings()
    mesh: str | None = None
    original: tuple = ()
    geometry: MagnetGeometry = MagnetGeometry()
    envelope: Envelope = Envelope()

    @classmethod
    def from_model(cls, model, orders=None, *, speed_rpm=None, torque_Nm=None,
                   include_rotor_inertia=None, mesh=None) -> DesignProblem:
        """The problem of a model file's ``[absorber]``, optionally at another speed [rpm] or load [Nm], simulated
        at the model's kinematic level (``[model] dofs``)."""
        op = model.operating_point
        if speed_rpm is not None:
            op = dataclasses.replace(op, speed=float(speed_rpm) * RPM)
        if torque_Nm is not None:
            op = dataclasses.replace(op, load_torque=float(torque_Nm))
        ab = model.absorber
        inertia = ab.include_rotor_inertia if include_rotor_inertia is None else bool(include_rotor_inertia)
        names = [p.name for p in resolve(model.drivetrain).meshes]
        if mesh is not None and mesh not in names:
            raise ValueError(f"--mesh {mesh!r}: not a mesh of {model.name!r} (meshes: {', '.join(names)})")
        return cls(model.drivetrain, op, model.controller, ab.shaft,
                   tuple(ab.orders if orders is None else orders), ab.aspect_ratio, inertia,
                   SolverSettings(dofs=model.dofs, bodies=model.bodies), mesh=mesh, geometry=geometry_of(ab),
                   envelope=envelope_of(ab))

    @property
    def worst_of_meshes(self) -> bool:
        """Whether the cost is the worst of several meshes' ratios to their originals."""
        return self.mesh is None and len(resolve(self.plant).meshes) > 1

    @property
    def cost_mesh(self) -> str:
        """The mesh whose force the metrics of a record and the hot start's harmonics describe."""
        return self.mesh or resolve(self.plant).meshes[0].name

    @property
    def points(self) -> tuple:
        """The single-point problems one evaluation simulates: this one (a map problem has its grid's)."""
        return (self,)

    def combine(self, records) -> dict:
        """The evaluation's record from its points' records (:attr:`points` order): the one record,
        with the worst ratio of its meshes (``worst_<metric>``) when the problem asks for it."""
        record = records[0]
        if self.worst_of_meshes and self.original:
            original = dict(self.original)
            first = original[resolve(self.plant).meshes[0].name]
            for metric in COSTS.values():
                worst = max(m[metric] / original[name][metric] for name, m in record["mesh_metrics"].items())
                record["metrics"][f"worst_{metric}"] = worst * first[metric]
        return record

    def metric(self, cost: str) -> str:
        """The record metric a cost name of :data:`COSTS` minimises."""
        return f"worst_{COSTS[cost]}" if self.worst_of_meshes else COSTS[cost]

    def design(self, orders, amplitudes, phases) -> PbmvaDesign:
        """The PBMVA of given orders [-], amplitudes [Nm] and phases [rad]."""
        return PbmvaDesign.from_parameters(self.shaft, orders, amplitudes, phases, self.aspect_ratio,
                                           self.include_rotor_inertia, self.geometry)

    def fit(self, orders, amplitudes) -> tuple:
        """Amplitudes [Nm] moved inside the envelope (:meth:`Envelope.fit`)."""
        return self.envelope.fit(orders, amplitudes, self.aspect_ratio, self.geometry)

    def envelope_limit(self, design: PbmvaDesign) -> str:
        """The envelope limit a design touches (:meth:`Envelope.active`)."""
        return self.envelope.active(design.orders, design.amplitudes, self.aspect_ratio, self.geometry)

    def max_amplitude(self, orders, bound: float) -> float:
        """The amplitude box of a study [Nm]: ``bound``, or less where the envelope fits no more
        torque at any of the orders.

        Raises
        ------
        ValueError
            When the envelope holds no spring at any order (a bore whose smallest rotor is too long).
        """
        largest = max(self.envelope.max_amplitude(n, self.aspect_ratio, self.geometry) for n in orders)
        if largest <= 0:
            g = self.geometry
            smallest = g.bore_radius / (1.0 - g.thickness_ratio * (1.0 + g.back_iron_ratio))
            raise ValueError(f"envelope_length_m = {self.envelope.length!r}: no spring fits on shaft {self.shaft!r}: "
                             f"its bore of {g.bore_radius:g} m takes an air-gap radius of at least {smallest:.4g} m "
                             f"and a length of {self.aspect_ratio:g} times that (lower aspect_ratio or give more "
                             "length)")
        return min(bound, largest)

    @property
    def lever_arm(self) -> float:
        """Torque on the absorber shaft per newton of contact force of :attr:`cost_mesh` [m].

        A gear's base radius, reflected through its speed ratio (power balance); of a planet
        mesh the sun's or ring's side, whichever turns (the other may be held).
        """
        p = resolve(self.plant).mesh(self.cost_mesh)
        ratios = self.plant.speed_ratios(self.shaft)
        return max(abs(p.driver_radius * ratios.get(p.driver_shaft, 0.0)),
                   abs(p.driven_radius * ratios.get(p.driven_shaft, 0.0)))

    @property
    def fingerprint(self) -> str:
        """Hash of everything that changes a simulation: logged records of another problem never match."""
        return hashlib.sha256((repr(self) + _code_fingerprint()).encode()).hexdigest()[:16]


@functools.cache
def _code_fingerprint() -> str:
    """Hash of the simulator's source: a resumed log never replays numbers of older code."""
    from ..drivetrain.build import builder
    from ..drivetrain.description import components, settings
    from ..drivetrain.plant import gear_pair, mesh_resolution, modal, statics
    from ..drivetrain.results import results
    from ..drivetrain.solve import scenarios
    from ..gears import mesh_stiffness

    sources = (inspect.getsource(m) for m in (builder, components, gear_pair, mesh_resolution, mesh_stiffness, modal,
                                              results, scenarios, settings, statics))
    return hashlib.sha256("".join(sources).encode()).hexdigest()


class _InterruptWatch:
    """Notes a SIGINT during a simulation (in the main thread with a Python handler; else a no-op).

    A Ctrl-C inside exudyn's solve comes back as a failed solve (a ``SolverError``), which
    must not be logged as a failed design: :func:`simulate` raises ``KeyboardInterrupt``
    instead when this saw the signal.
    """

    def __init__(self):
        self.interrupted = False
        self._previous = None

    def _handler(self, signum, frame):
        self.interrupted = True
        self._previous(signum, frame)

    def __enter__(self):
        # an ignored or default SIGINT (not a Python handler) is left alone
        if threading.current_thread() is threading.main_thread() and callable(signal.getsignal(signal.SIGINT)):
            self._previous = signal.signal(signal.SIGINT, self._handler)
        return self

    def __exit__(self, *exc):
        if self._previous is not None:
            signal.signal(signal.SIGINT, self._previous)


def simulate(problem: DesignProblem, orders, amplitudes, phases) -> dict:
    """One nominal-scenario run with the given springs (runs in a worker process).

    Returns
    -------
    dict
        JSON-ready record: ``orders``, ``amplitudes_Nm``, ``phases_rad``, ``metrics`` (the
        window metrics of :data:`COSTS` and the mean force [N]), ``harmonics_N`` (per
        candidate order ``[A cos(phi), A sin(phi)]`` of the contact force, i.e. its
        ``sin(n theta)`` and ``cos(n theta)`` coefficients in the absorber shaft's angle),
        ``simulation_time_s`` and ``error`` (the cause of a failed solve, whose metrics are
        infinite and which adds ``error_time_s``, or of a failed order analysis, whose
        harmonics are None).
    """
    start = time.perf_counter()
    record = {"orders": [int(n) for n in orders], "amplitudes_Nm": [float(a) for a in amplitudes],
              "phases_rad": [float(p) for p in phases], "error": None}
    plant = problem.plant
    if record["orders"]:
        plant = plant.replace(add=problem.design(orders, amplitudes, phases).elements())
    try:
        with _InterruptWatch() as watch:
            r = nominal(plant, problem.operating_point, problem.controller, problem.solver,
                        whole_shafts=(problem.shaft,))
    except SolverError as err:
        if watch.interrupted:
            raise KeyboardInterrupt from err
        record.update(metrics={k: math.inf for k in _KEPT_METRICS}, harmonics_N=None, error=err.cause,
                      error_time_s=err.time)
    else:
        # orders=(): the one order analysis of an evaluation is the harmonics' below
        metrics = r.metrics(problem.cost_mesh, orders=())
        record.update(metrics={k: metrics[k] for k in _KEPT_METRICS}, harmonics_N=None)
        if problem.worst_of_meshes:
            record["mesh_metrics"] = {p.name: {k: m[k] for k in _KEPT_METRICS}
                                      for p in r.meshes for m in (r.metrics(p.name, orders=()),)}
        try:
            spectrum = r.order_amplitudes(r.contact_force[problem.cost_mesh], problem.orders, problem.shaft)
        except ValueError as err:  # the shaft did not turn whole revolutions (held by a spring)
            record["error"] = f"no order analysis: {err}"
        else:
            record["harmonics_N"] = [[a * math.cos(p), a * math.sin(p)]
                                     for a, p in zip(spectrum.amplitude.tolist(), spectrum.phase.tolist())]
    record["simulation_time_s"] = time.perf_counter() - start
    return record


def with_originals(problem: DesignProblem) -> DesignProblem:
    """``problem`` with the original system's metrics of every mesh, which a worst-of-meshes cost needs
    (unchanged when it does not need them).

    Raises
    ------
    SolverError
        When the original system fails.
    """
    if not problem.worst_of_meshes or problem.original:
        return problem
    record = simulate(problem, (), (), ())
    if record["error"] and record.get("error_time_s") is not None:
        raise SolverError(record["error_time_s"], f"the original system: {record['error']}")
    return dataclasses.replace(problem, original=tuple(sorted(record["mesh_metrics"].items())))

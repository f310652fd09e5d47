"""The five systems of the comparison (paper sec. 4, Figs. 8, 9), built from a model.

``original``
    The model's plant (gears, inertias), no absorber.
``pbmva``
    The plant with the optimized 1-3 mesh-order PBMVA (magnetic springs on the absorber
    shaft, rotor inertias as the design says).
``pbmva_active``
    ``pbmva`` plus low-speed active torque ripple suppression by the motor-generator
    (definition below).
``tmd``
    The plant with the model's Den Hartog TMD, consistent tuning
    (``c = 2 J_TMD w_TMD sqrt(3 mu / (8 (1 + mu)))``, about 990 Nms/rad on the wind turbine).
``tmd_paper``
    The plant with the model's TMD variant ``"paper"`` (the paper's printed values,
    c = 254.22 Nms/rad).

Active low-speed ripple suppression
-----------------------------------
At low speed the PBMVA's phase-bound torque reaches the mesh almost statically, so it puts
more mesh-order ripple into the contact force than the original gearbox has. The
motor-generator on the drive shaft cancels it by adding ``g(w) sum_n B_n sin(n theta + psi_n)``
to its torque (:class:`~pbmva_exudyn.drivetrain.description.components.ActiveRippleCancellation`). The orders ``n``
are the PBMVA spring orders whose frequency ``n w_c / 2 pi`` at the crossover speed ``w_c``
lies within the drive's torque bandwidth (default 500 Hz), so that no order switches off
inside the active speed range. The crossover speed is by default 50 % of the nominal speed;
``g`` is 1 up to 80 % of it and falls linearly to 0 at it, and above it the PBMVA acts alone.
``B_n`` and ``psi_n`` come from the influence-coefficient solve of the hot start
(:func:`~pbmva_exudyn.absorbers.hot_start.hot_start`, method ``"influence"``) on the PBMVA system at a
design speed below the crossover (by default 60 % of it): two probe runs per order give the
linear map from the drive torque's ``[B cos psi, B sin psi]`` to the contact-force
harmonics, and ``B_n, psi_n`` cancel the PBMVA system's residual harmonics at those orders
there. The drive torque is not optimized further.

Example
-------
>>> from pbmva_exudyn.drivetrain.files.model_file import load_model
>>> from pbmva_exudyn.absorbers.designs import PbmvaDesign
>>> m = load_model("wind_turbine")
>>> springs = PbmvaDesign.from_model(m, (25,), (800.0,), (-1.2,)).elements()
>>> sorted(named_systems(m, springs))  # doctest: +SKIP
['original', 'pbmva', 'pbmva_active', 'tmd', 'tmd_paper']
"""

from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass

from ..drivetrain.description import components as c
from .designs import DEN_HARTOG, tmd_for_model, tmd_tuning
from .design_problem import DesignProblem
from .evaluation_log import EvaluationLog, Evaluator
from .hot_start import hot_start
from ..drivetrain.description.settings import RPM, SolverSettings
from .tmd import peak_amplification

SYSTEM_NAMES = ("original", "pbmva", "pbmva_active", "tmd", "tmd_paper")
"""The systems of the comparison, in the order of the report and the figures."""

PAPER_TMD_VARIANT = "paper"
"""Name of the model's TMD variant with the paper's printed values."""

_PASSIVE_PREFIX = "passive_"
"""The PBMVA springs get this prefix inside the active design problem: the hot start's
probe springs are named like the design's (``pbmva_n25``), and names must be unique."""


@dataclass(frozen=True)
class ActiveSettings:
    """Low-speed active torque ripple suppression (module docstring).

    Parameters
    ----------
    crossover_fraction : float
        Crossover speed over the nominal speed [-].
    torque_bandwidth : float
        Highest torque frequency the drive can produce [Hz].
    design_fraction : float
        Speed of the influence-coefficient solve over the crossover speed [-], below the
        start of the fade.
    fade_start : float
        Start of the fade over the crossover speed [-].
    steps_per_period : int
        Steps per period of the design runs [-]. At low speed the default step is set by
        the mesh harmonics and sits near the limit of the Newton iteration at the stiffness
        jumps; twice the default steps keeps the probe runs converging.
    """

    crossover_fraction: float = 0.5
    torque_bandwidth: float = 500.0
    design_fraction: float = 0.6
    fade_start: float = 0.8
    steps_per_period: int = 40

    def __post_init__(self):
        for name in ("crossover_fraction", "torque_bandwidth", "design_fraction", "fade_start"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"active {name} = {value!r}: must be a finite number > 0")
        if not self.design_fraction < self.fade_start < 1.0:
            raise ValueError(f"active design_fraction = {self.design_fraction} and fade_start = {self.fade_start}: "
                             "need design_fraction < fade_start < 1 (full gain at the design speed)")

    def crossover_speed(self, model) -> float:
        """Crossover speed of the drive shaft [rad/s]."""
        return self.crossover_fraction * model.operating_point.speed

    def design_speed(self, model) -> float:
        """Speed of the influence-coefficient solve [rad/s]."""
        return self.design_fraction * self.crossover_speed(model)


def active_definition() -> str:
    """The definition paragraph of the active variant from the module docstring, as plain text."""
    text = __doc__.split("Active low-speed ripple suppression\n" + "-" * 35 + "\n", 1)[1]
    text = " ".join(text.split("\n\nExample", 1)[0].split())
    text = re.sub(r":\w+:`~?(?:[\w.]+\.)?(\w+)`", r"\1", text)
    return text.replace("``", "")


def active_orders(springs, settings: ActiveSettings, model) -> tuple:
    """PBMVA spring orders whose frequency at the crossover speed is within the torque bandwidth."""
    w_c = settings.crossover_speed(model)
    return tuple(sorted(s.pole_pairs for s in springs
                        if s.pole_pairs * w_c / (2.0 * math.pi) <= settings.torque_bandwidth))


def design_active(model, springs, settings: ActiveSettings = ActiveSettings(), executor=None):
    """Active ripple cancellation of the drive for a PBMVA (module docstring).

    Parameters
    ----------
    model : Model
    springs : sequence of MagneticSpring
        The PBMVA.
    settings : ActiveSettings
    executor : concurrent.futures.Executor, optional
        Where the probe runs go (inline without one).

    Returns
    -------
    ActiveRippleCancellation
        Named ``active``, on the drive shaft.

    Raises
    ------
    ValueError
        When no spring order is within the torque bandwidth at the crossover speed.
    """
    orders = active_orders(springs, settings, model)
    if not orders:
        raise ValueError(f"no PBMVA order {[s.pole_pairs for s in springs]} is within the torque bandwidth "
                         f"{settings.torque_bandwidth:g} Hz at the crossover speed "
                         f"{settings.crossover_speed(model) / RPM:.0f} rpm")
    passive = [dataclasses.replace(s, name=_PASSIVE_PREFIX + s.name) for s in springs]
    shaft = model.operating_point.drive_shaft
    # the drive's torque has no rotor of its own: the probes are bare torques on the drive shaft
    problem = dataclasses.replace(
        DesignProblem.from_model(model, orders, speed_rpm=settings.design_speed(model) / RPM,
                                 include_rotor_inertia=False),
        plant=model.drivetrain.replace(add=passive), shaft=shaft,
        solver=SolverSettings(steps_per_period=settings.steps_per_period))
    evaluate = None if executor is None else Evaluator(problem, EvaluationLog(), executor).evaluate
    start = hot_start(problem, orders, "influence", model.absorber.max_amplitude, evaluate)
    return c.ActiveRippleCancellation("active", shaft, orders, start.amplitudes, start.phases,
                                      settings.crossover_speed(model), settings.torque_bandwidth,
                                      settings.fade_start)


def named_systems(model, springs, active: ActiveSettings | c.ActiveRippleCancellation = ActiveSettings(),
                  executor=None) -> dict:
    """The five systems of :data:`SYSTEM_NAMES` as drivetrains (plants without drives or loads).

    Parameters
    ----------
    model : Model
        With ``[absorber]`` and ``[tmd]`` (including the variant ``"paper"``).
    springs : sequence of MagneticSpring
        The PBMVA.
    active : ActiveSettings or ActiveRippleCancellation
        How to design the drive's cancellation, or a ready one.
    executor : concurrent.futures.Executor, optional
        For the active design's probe runs.

    Returns
    -------
    dict
        Name -> :class:`~pbmva_exudyn.drivetrain.description.components.Drivetrain`.
    """
    plant = model.drivetrain
    springs = tuple(springs)
    if isinstance(active, ActiveSettings):
        active = design_active(model, springs, active, executor)
    pbmva = plant.replace(add=springs)
    return {"original": plant, "pbmva": pbmva, "pbmva_active": pbmva.replace(add=(active,)),
            "tmd": plant.replace(add=tmd_for_model(model).elements()),
            "tmd_paper": plant.replace(add=tmd_for_model(model, PAPER_TMD_VARIANT).elements())}


def tmd_peak_amplification(model, variant: str = DEN_HARTOG) -> float:
    """Peak amplification ``max_f |X1(f)| k1`` of the 2-DOF model the TMD is tuned on [-].

    The primary is the inertia reflected to the TMD shaft on a stiffness that puts its
    natural frequency at the tuning frequency ``f0`` (Den Hartog's model); the TMD is the
    model's, consistent tuning or a named variant.

    Example
    -------
    >>> from pbmva_exudyn.drivetrain.files.model_file import load_model
    >>> m = load_model("wind_turbine")
    >>> round(tmd_peak_amplification(m), 1), round(tmd_peak_amplification(m, "paper"), 1)
    (3.5, 9.5)
    """
    tuning = tmd_tuning(model)
    primary_stiffness = tuning.primary_inertia * (2.0 * math.pi * tuning.target_frequency) ** 2
    d = tmd_for_model(model, variant)
    return peak_amplification(tuning.primary_inertia, primary_stiffness, d.inertia, d.stiffness, d.damping)


def system_label(plant: c.Drivetrain) -> str:
    """A short name for a plant from its absorbers: original, pbmva, pbmva_active or tmd."""
    if plant.of_type(c.TunedMassDamper):
        return "tmd"
    if plant.of_type(c.ActiveRippleCancellation):
        return "pbmva_active"
    return "pbmva" if plant.of_type(c.MagneticSpring) else "original"

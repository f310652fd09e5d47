"""An error estimate that guards the step of a nominal run: step doubling on the p2p.

The step rule (:func:`~pbmva_exudyn.drivetrain.solve.scenarios.choose_step`) comes from the
frequencies of interest and measured margins; :func:`check_step` tests it on the run at hand.
It runs the nominal scenario at the step and at half of it, takes the change of every mesh's
contact-force p2p as the estimate of the error (the p2p converges to the first order at worst,
so the change bounds the coarser run's error), and halves the step until the estimate is below
the tolerance. A design study checks its original system once and uses the step it found for
every design.

Example
-------
>>> from pbmva_exudyn.drivetrain.files.model_file import load_model
>>> m = load_model("models/wind_turbine.toml")
>>> check = check_step(m.drivetrain, m.operating_point, m.controller)
>>> check.halvings, check.estimate < 0.005
(0, True)
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from ..description import components as c
from .scenarios import ScenarioError, nominal
from ..description.settings import ControllerSettings, OperatingPoint, SolverSettings

TOLERANCE = 0.005
"""Largest estimated relative p2p error of the accepted step [-]."""

MAX_HALVINGS = 4
"""A step that needs more halvings is reported as a failure [-]."""


@dataclass(frozen=True)
class StepCheck:
    """The outcome of :func:`check_step`.

    Attributes
    ----------
    step : float
        The accepted step [s].
    estimate : float
        Largest relative change of a mesh's contact-force p2p between the accepted step and
        its half [-].
    halvings : int
        Times the rule's step was halved [-].
    p2p : dict
        Mesh name -> contact-force p2p at the accepted step [N].
    """

    step: float
    estimate: float
    halvings: int
    p2p: dict

    def solver(self, solver: SolverSettings) -> SolverSettings:
        """``solver`` with the accepted step fixed."""
        return dataclasses.replace(solver, step=self.step)

    def to_json(self) -> dict:
        return {"step_s": self.step, "step_error_estimate": self.estimate, "step_halvings": self.halvings}


def _p2p(plant, op, controller, solver) -> tuple:
    r = nominal(plant, op, controller, solver)
    return r.settings["step_s"], {p.name: r.metrics(p.name)["contact_force_p2p_N"] for p in r.meshes}


def check_step(plant: c.Drivetrain, op: OperatingPoint, controller: ControllerSettings = ControllerSettings(),
               solver: SolverSettings = SolverSettings(), tolerance: float = TOLERANCE) -> StepCheck:
    """The rule's step, halved until step doubling estimates the p2p error below ``tolerance``.

    Raises
    ------
    ScenarioError
        When :data:`MAX_HALVINGS` halvings do not bring the estimate below the tolerance.
    """
    step, coarse = _p2p(plant, op, controller, solver)
    for halvings in range(MAX_HALVINGS + 1):
        _, fine = _p2p(plant, op, controller, dataclasses.replace(solver, step=step / 2))
        estimate = max(abs(coarse[name] / fine[name] - 1.0) for name in coarse)
        if estimate <= tolerance:
            return StepCheck(step, estimate, halvings, coarse)
        step, coarse = step / 2, fine
    raise ScenarioError(f"drivetrain {plant.name!r}: the contact-force p2p still changes by {100 * estimate:.2g} % "
                        f"between steps of {2 * step:.3g} and {step:.3g} s after {MAX_HALVINGS} halvings")

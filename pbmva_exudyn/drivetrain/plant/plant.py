"""A drivetrain description resolved once into the numbers the solvers need.

The builder, the statics, the linear model, the periodic start and the scenarios all need the
shaft inertias, the resolved meshes (base radii, ISO 6336 stiffness, damping), the speed ratios
and the inertia reflected to a shaft. :func:`resolve` computes them once per description and
keeps them (descriptions are frozen, so equal descriptions share one :class:`Plant`); every
consumer reads the plant instead of asking the description again.

Example
-------
>>> from pbmva_exudyn.drivetrain.files.model_file import load_model
>>> plant = resolve(load_model("models/wind_turbine.toml").drivetrain)
>>> round(plant.inertias["slow"], 2), round(plant.reflected_inertia("fast"), 3)  # [kg m^2]
(97.84, 5.271)
>>> resolve(load_model("models/wind_turbine.toml").drivetrain) is plant
True
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

from ..description import components as c
from .gear_pair import MeshParameters
from .mesh_resolution import resolve_meshes


@dataclass(frozen=True)
class Plant:
    """The resolved numbers of a drivetrain.

    Attributes
    ----------
    drivetrain : Drivetrain
    shafts : tuple of str
    inertias : dict
        Shaft -> inertia rigidly joined to it [kg m^2] (with the spring rotors when
        ``include_absorbers``).
    meshes : tuple of MeshParameters
    ratios : dict
        Shaft -> its speed over the first shaft's [-].
    """

    drivetrain: c.Drivetrain
    shafts: tuple
    inertias: dict
    meshes: tuple
    ratios: dict

    def speed_ratios(self, reference: str) -> dict:
        """Speed of every shaft over the speed of ``reference`` [-]."""
        base = self.ratios[reference]
        return {shaft: ratio / base for shaft, ratio in self.ratios.items()}

    def reflected_inertia(self, reference: str) -> float:
        """Total inertia seen at ``reference`` through the speed ratios, TMDs included [kg m^2]."""
        ratios = self.speed_ratios(reference)
        total = sum(self.inertias[s] * r**2 for s, r in ratios.items())
        return total + sum(t.inertia * ratios[t.shaft] ** 2 for t in self.drivetrain.of_type(c.TunedMassDamper))

    def mesh(self, name: str) -> MeshParameters:
        """The resolved mesh of that name."""
        return next(p for p in self.meshes if p.name == name)


@functools.lru_cache(maxsize=512)
def resolve(drivetrain: c.Drivetrain, include_absorbers: bool = True) -> Plant:
    """The :class:`Plant` of a description, computed once and kept.

    Raises
    ------
    ValueError
        If a shaft is not connected to the others by meshes or shaft springs.
    """
    shafts = tuple(drivetrain.shafts)
    ratios = drivetrain.speed_ratios(shafts[0]) if shafts else {}
    return Plant(drivetrain, shafts, {s: drivetrain.shaft_inertia(s, include_absorbers) for s in shafts},
                 tuple(resolve_meshes(drivetrain, include_absorbers)), ratios)

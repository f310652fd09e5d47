"""Drivetrain damping models beside the per-mesh damping ratio, mapped onto the elements the builder has.

The paper names damping the critical parameter of a PBMVA design and asks for better models. A
model file's ``[damping]`` chooses one (:data:`DAMPING_MODELS`); each sets the damping of every
mesh (through its damping ratio, ``c = 2 zeta sqrt(K_ave m_eq)``) and every shaft spring:

- ``"mesh"`` (default): each mesh's own ``damping_ratio``, shaft springs as given;
- ``"rayleigh"``: stiffness-proportional damping ``C = beta K``: a mesh gets ``c = beta K_ave``, a
  shaft spring ``c = beta k``, so mode ``m`` has ``zeta_m = beta omega_m / 2``. The mass-proportional
  term ``alpha M`` of Rayleigh damping is left out on purpose: on a spinning drivetrain it acts
  on the absolute speeds, a drag torque ``alpha J Omega`` on the mean speed of every inertia,
  not a damping of its vibration;
- ``"modal"``: one damping ratio ``zeta`` for every elastic mode, as near as damping on the elements
  can make it. With a stiffness-proportional damper ``c_e = beta_e k_e`` on each element, mode ``m``
  has ``zeta_m = omega_m / 2 sum_e beta_e s_em`` (``s_em`` the element's share of the mode's strain
  energy): linear in the ``beta_e``, which a non-negative least-squares fit over the modes gives
  (one ``beta`` per mesh, per planetary stage's sun-planet and ring-planet meshes, per shaft spring).
  With as many modes as elements it is exact where the system is solvable; the fit's worst modal
  ratio is in :func:`modal_fit`.

:func:`scale_mesh_damping` scales every mesh's damping ratio (the sensitivity, the robust design
and the identification of ``absorbers/damping`` vary it).

Example
-------
>>> from pbmva_exudyn.drivetrain.files.model_file import load_model
>>> dt = load_model("models/wind_turbine.toml").drivetrain
>>> [e.damping_ratio for e in scale_mesh_damping(dt, 0.5).elements if isinstance(e, c.GearMesh)]
[0.3535]
"""

from __future__ import annotations

import dataclasses
import math

from ..description import components as c
from ..description.planetary import PlanetaryStage
from .mode_table import mode_table
from .plant import resolve

DAMPING_MODELS = ("mesh", "rayleigh", "modal")
"""The damping models of a model file's ``[damping] model``."""


def scale_mesh_damping(drivetrain: c.Drivetrain, factor: float) -> c.Drivetrain:
    """The drivetrain with every mesh's damping ratio (planetary stages' too) times ``factor`` [-]."""
    if not (math.isfinite(factor) and factor >= 0):
        raise ValueError(f"damping scale = {factor!r}: must be a finite number >= 0")

    def scaled(e):
        if isinstance(e, c.GearMesh):
            return dataclasses.replace(e, damping_ratio=e.damping_ratio * factor)
        if isinstance(e, PlanetaryStage):
            ring = None if e.ring_damping_ratio is None else e.ring_damping_ratio * factor
            return dataclasses.replace(e, damping_ratio=e.damping_ratio * factor, ring_damping_ratio=ring)
        return e

    return dataclasses.replace(drivetrain, elements=tuple(scaled(e) for e in drivetrain.elements))


def _mesh_ratio(p, coefficient: float) -> float:
    """The damping ratio of a resolved mesh ``p`` that gives it the damping coefficient [Ns/m]."""
    return coefficient / (2.0 * math.sqrt(p.k_ave * p.damping_mass))


def damping_ratio(p) -> float:
    """The damping ratio of a resolved mesh (``MeshParameters``) on its damping basis [-]."""
    return _mesh_ratio(p, p.damping)


def _group(p) -> str:
    """The damping group of a resolved mesh: its own name, or of a planet mesh its stage's sun or ring meshes."""
    if p.stage is None:
        return p.name
    return f"{p.stage}.{'ring' if '.ring-' in p.name else 'sun'}-planets"


def modal_fit(drivetrain: c.Drivetrain, modal_ratio: float) -> dict:
    """The element factors ``beta_e`` [s] that give every elastic mode the damping ratio ``modal_ratio``
    as nearly as they can (module docstring).

    Returns
    -------
    dict
        ``beta_s`` (group -> beta [s]: a mesh, ``<stage>.sun-planets``, ``<stage>.ring-planets``, a shaft
        spring), ``frequencies_Hz`` and ``damping_ratios`` (of the fitted modes).

    Example
    -------
    >>> from pbmva_exudyn.drivetrain.files.model_file import load_model
    >>> fit = modal_fit(load_model("models/wind_turbine.toml").drivetrain, 0.05)
    >>> [round(z, 6) for z in fit["damping_ratios"]]
    [0.05]
    """
    from scipy.optimize import nnls

    if modal_ratio is None or not (math.isfinite(modal_ratio) and modal_ratio >= 0):
        raise ValueError(f"modal damping needs modal_damping_ratio >= 0, got {modal_ratio!r}")
    groups = {p.name: _group(p) for p in resolve(drivetrain).meshes}
    groups.update({e.name: e.name for e in drivetrain.of_type(c.ShaftSpring)})
    names = sorted(set(groups.values()))
    modes = [m for m in mode_table(drivetrain).modes if m.natural_frequency > 0 and m.strain_shares]
    a = [[0.0] * len(names) for _ in modes]
    for row, m in zip(a, modes):
        for element, share in m.strain_shares.items():
            if element in groups:
                row[names.index(groups[element])] += math.pi * m.natural_frequency * share
    beta, _ = nnls(a, [modal_ratio] * len(modes))
    return {"beta_s": dict(zip(names, beta.tolist())), "frequencies_Hz": [m.natural_frequency for m in modes],
            "damping_ratios": [float(sum(x * b for x, b in zip(row, beta))) for row in a]}


def apply_damping_model(drivetrain: c.Drivetrain, model: str = "mesh", beta: float | None = None,
                        modal_ratio: float | None = None) -> c.Drivetrain:
    """The drivetrain with the damping of a damping model (module docstring).

    Parameters
    ----------
    drivetrain : Drivetrain
    model : {"mesh", "rayleigh", "modal"}
    beta : float, optional
        ``"rayleigh"``: the stiffness factor [s].
    modal_ratio : float, optional
        ``"modal"``: the damping ratio of every mode [-].

    Returns
    -------
    Drivetrain

    Example
    -------
    >>> from pbmva_exudyn.drivetrain.files.model_file import load_model
    >>> dt = load_model("models/wind_turbine.toml").drivetrain
    >>> p = resolve(apply_damping_model(dt, "rayleigh", beta=1e-5)).meshes[0]
    >>> round(p.damping / p.k_ave, 12)
    1e-05
    """
    if model not in DAMPING_MODELS:
        raise ValueError(f"damping model = {model!r}: must be one of {', '.join(DAMPING_MODELS)}")
    if model == "mesh":
        return drivetrain
    meshes = {p.name: p for p in resolve(drivetrain).meshes}
    springs = {e.name: e.stiffness for e in drivetrain.of_type(c.ShaftSpring)}
    if model == "rayleigh":
        if beta is None or not (math.isfinite(beta) and beta >= 0):
            raise ValueError(f"rayleigh damping needs beta_s >= 0 [s], got {beta!r}")
        mesh_c = {name: beta * p.k_ave for name, p in meshes.items()}
        spring_c = {name: beta * k for name, k in springs.items()}
    else:
        beta_of = modal_fit(drivetrain, modal_ratio)["beta_s"]
        mesh_c = {name: beta_of[p.stage and _group(p)] * p.k_ave if p.stage else beta_of[name] * p.k_ave
                  for name, p in meshes.items()}
        spring_c = {name: beta_of[name] * k for name, k in springs.items()}

    def damped(e):
        if isinstance(e, c.GearMesh):
            return dataclasses.replace(e, damping_ratio=_mesh_ratio(meshes[e.name], mesh_c[e.name]))
        if isinstance(e, PlanetaryStage):
            # the stage's planets share their meshes' numbers: planet 1 stands for them
            sun, ring = f"{e.name}.sun-planet1", f"{e.name}.ring-planet1"
            return dataclasses.replace(e, damping_ratio=_mesh_ratio(meshes[sun], mesh_c[sun]),
                                       ring_damping_ratio=_mesh_ratio(meshes[ring], mesh_c[ring]))
        if isinstance(e, c.ShaftSpring):
            return dataclasses.replace(e, damping=spring_c[e.name])
        return e

    return dataclasses.replace(drivetrain, elements=tuple(damped(e) for e in drivetrain.elements))

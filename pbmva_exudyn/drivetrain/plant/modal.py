"""Linear torsional model of a drivetrain: mass, damping and stiffness matrices and modes.

Meshes enter with their average stiffness K_ave (no ripple, always in contact). Used to
choose time steps and settling times and to check the simulator against analytic limits.

Example
-------
>>> from pbmva_exudyn.drivetrain.files.model_file import load_model
>>> dt = load_model("models/wind_turbine.toml").drivetrain
>>> modes = linear_modes(dt)
>>> round(modes.natural_frequencies[-1]), round(modes.frequencies[-1])  # mesh mode: undamped, damped [Hz]
(348, 346)
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ..description import components as c
from .plant import resolve


@dataclass(frozen=True)
class LinearModel:
    """``M q'' + D q' + K q = f`` over the coordinates ``names`` (shafts, then TMDs)."""

    names: list
    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray


@dataclass(frozen=True)
class Modes:
    """Modes sorted by natural frequency: ``frequencies`` damped [Hz], ``natural_frequencies``
    undamped |lambda|/2 pi [Hz], ``damping_ratios`` [-], ``decay_rates`` (-Re lambda) [1/s];
    rigid-body modes have frequency 0."""

    frequencies: np.ndarray
    damping_ratios: np.ndarray
    decay_rates: np.ndarray
    natural_frequencies: np.ndarray


def linear_model(drivetrain: c.Drivetrain, grounded=(), include_absorbers: bool = True) -> LinearModel:
    """Matrices of the linearised drivetrain; shafts in ``grounded`` are held at zero."""
    names = [s for s in drivetrain.shafts if s not in grounded]
    names += [t.name for t in drivetrain.of_type(c.TunedMassDamper)]
    index = {s: i for i, s in enumerate(names)}
    n = len(names)
    plant = resolve(drivetrain, include_absorbers)
    mass, damping, stiffness = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))

    def couple(a, b, k, d, ra=1.0, rb=1.0):
        v = np.zeros(n)
        if a in index:
            v[index[a]] = ra
        if b in index:
            v[index[b]] = -rb
        stiffness[:] += k * np.outer(v, v)
        damping[:] += d * np.outer(v, v)

    for shaft in names[: len(names) - len(drivetrain.of_type(c.TunedMassDamper))]:
        mass[index[shaft], index[shaft]] = plant.inertias[shaft]
    for p in plant.meshes:
        v = p.lever_vector(index, n)
        stiffness[:] += p.k_ave * np.outer(v, v)
        damping[:] += p.damping * np.outer(v, v)
    for s in drivetrain.of_type(c.ShaftSpring):
        couple(s.shaft_a, s.shaft_b, s.stiffness, s.damping)
    for t in drivetrain.of_type(c.TunedMassDamper):
        mass[index[t.name], index[t.name]] = t.inertia
        couple(t.shaft, t.name, t.stiffness, t.damping)
    return LinearModel(names, mass, damping, stiffness)


def state_eigen(model: LinearModel, vectors: bool = False):
    """Eigenvalues [1/s] of the first-order form of ``M q'' + D q' + K q = 0`` (and, with ``vectors``,
    the eigenvectors, displacements in their first ``n`` rows)."""
    n = len(model.names)
    minv = np.linalg.inv(model.mass)
    state = np.block([[np.zeros((n, n)), np.eye(n)], [-minv @ model.stiffness, -minv @ model.damping]])
    return scipy.linalg.eig(state) if vectors else scipy.linalg.eigvals(state)


def modes(model: LinearModel) -> Modes:
    """Damped modes of a linear model (state-space eigenvalues, one per conjugate pair)."""
    return eigen_modes(state_eigen(model))


def eigen_modes(eig) -> Modes:
    """:class:`Modes` of state-space eigenvalues [1/s] (one of each conjugate pair kept)."""
    scale = max(1.0, float(np.max(np.abs(eig))))
    eig = eig[eig.imag >= -1e-9 * scale]
    rigid = np.abs(eig) < 1e-6 * scale
    # a rigid-body mode gives a double zero eigenvalue: keep one of each pair
    eig = np.concatenate([eig[~rigid], np.zeros(int(np.ceil(rigid.sum() / 2)))])
    eig = eig[np.argsort(np.abs(eig))]
    omega = np.abs(eig)
    with np.errstate(invalid="ignore", divide="ignore"):
        zeta = np.where(omega > 0, -eig.real / np.where(omega > 0, omega, 1.0), 0.0)
    return Modes(eig.imag / (2 * np.pi), zeta, -eig.real, omega / (2 * np.pi))


@functools.lru_cache(maxsize=256)
def linear_modes(drivetrain: c.Drivetrain, grounded=(), include_absorbers: bool = True) -> Modes:
    """:func:`~pbmva_exudyn.drivetrain.plant.modal.modes` of :func:`~pbmva_exudyn.drivetrain.plant.modal.linear_model`,
    in one call."""
    return modes(linear_model(drivetrain, grounded, include_absorbers))

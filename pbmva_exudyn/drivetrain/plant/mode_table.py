"""The linear modes of a drivetrain as a table: frequencies, damping and the shafts each mode moves.

:func:`~pbmva_exudyn.drivetrain.plant.modal.linear_modes` gives the damped eigenvalues; an engineer
also wants to know what each mode *is*. The undamped mode shapes of ``K phi = omega^2 M phi``
give each coordinate's share of the mode's kinetic energy (``J_i phi_i^2``, summing to 1) and
each mesh's and shaft spring's share of its strain energy; a mode is named by the shafts that
carry most of its kinetic energy and the element that stores most of its strain energy.

Example
-------
>>> from pbmva_exudyn.drivetrain.files.model_file import load_model
>>> table = mode_table(load_model("models/wind_turbine.toml").drivetrain)
>>> [round(m.natural_frequency) for m in table.modes]  # rigid-body mode, mesh mode [Hz]
[0, 348]
>>> table.modes[1].dominant_shafts()
['fast']
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
from scipy.optimize import linear_sum_assignment

from ..description import components as c
from .modal import linear_model, state_eigen
from .plant import resolve

DOMINANT_SHARE = 0.2
"""A coordinate (or element) dominates a mode with at least this share of its energy [-]."""

EXCESS_COST = 1000.0
"""Cost of pairing an undamped mode with a damped frequency above its own, per relative excess
``f_d / f_n - 1``, against at most 1 of modal assurance criterion the pairing by shape gains [-].
Shapes alone paired the NREL gearbox's 406.7 Hz mode with a 552.3 Hz damped one (its shaft dampers,
D = 0.01 K, mix its sun and planet modes): physically impossible. Damping that is not proportional
can still lift a damped frequency a little above its undamped one (order zeta^2: the two-stage
example's 140.4 Hz mode by 1e-6, the 6-DOF NREL gearbox's double planet mode from 454.9 to 455.5 Hz
at zeta 0.05), which costs little enough to be kept where nothing else fits."""


@dataclass(frozen=True)
class Mode:
    """One mode of the linear drivetrain.

    Attributes
    ----------
    natural_frequency : float
        Undamped natural frequency [Hz].
    frequency : float
        Damped frequency [Hz] (0 for an overdamped or rigid-body mode).
    damping_ratio : float
        Of the damped eigenvalue paired with this mode by its shape, its ``frequency`` not above
        ``natural_frequency`` unless no pairing avoids it (:data:`EXCESS_COST`) [-]; 1 for an
        overdamped mode.
    kinetic_shares : dict
        Coordinate (shaft or TMD) -> its share of the mode's kinetic energy [-].
    strain_shares : dict
        Mesh or shaft spring -> its share of the mode's strain energy [-] (empty for a rigid-body mode).
    """

    natural_frequency: float
    frequency: float
    damping_ratio: float
    kinetic_shares: dict
    strain_shares: dict

    @property
    def overdamped(self) -> bool:
        """An elastic mode whose damped partner does not oscillate (damping ratio 1 or more)."""
        return self.natural_frequency > 0 and self.frequency == 0

    def dominant_shafts(self, share: float = DOMINANT_SHARE) -> list:
        """Coordinates with at least ``share`` of the kinetic energy, largest first."""
        return _dominant(self.kinetic_shares, share)

    def dominant_elements(self, share: float = DOMINANT_SHARE) -> list:
        """Meshes and shaft springs with at least ``share`` of the strain energy, largest first."""
        return _dominant(self.strain_shares, share)

    def to_json(self) -> dict:
        return {"natural_frequency_Hz": self.natural_frequency, "frequency_Hz": self.frequency,
                "damping_ratio": self.damping_ratio, "overdamped": self.overdamped,
                "dominant_shafts": self.dominant_shafts(), "dominant_elements": self.dominant_elements(),
                "kinetic_energy_shares": self.kinetic_shares, "strain_energy_shares": self.strain_shares}


def _dominant(shares: dict, share: float) -> list:
    return [name for name, s in sorted(shares.items(), key=lambda kv: -kv[1]) if s >= share]


@dataclass(frozen=True)
class ModeTable:
    """The modes of a drivetrain, lowest first."""

    drivetrain: str
    grounded: tuple
    modes: tuple

    def to_json(self) -> dict:
        return {"drivetrain": self.drivetrain, "grounded": list(self.grounded),
                "modes": [m.to_json() for m in self.modes]}

    def __str__(self) -> str:
        return self.format()

    def format(self) -> str:
        """A text table: one line per mode."""
        header = f"{'mode':>4}  {'f_n [Hz]':>10}  {'f_d [Hz]':>10}  {'zeta [-]':>8}"
        lines = [header + "  dominant shafts / strained elements"]
        for i, m in enumerate(self.modes, 1):
            shafts = ", ".join(f"{s} {100 * m.kinetic_shares[s]:.0f} %" for s in m.dominant_shafts())
            # a mode whose strain is spread thin still names its largest element: only a mode that strains
            # nothing (no strain shares) is a rigid-body mode
            strained = m.dominant_elements() or m.dominant_elements(0.0)[:1]
            elements = ", ".join(f"{e} {100 * m.strain_shares[e]:.0f} %" for e in strained)
            what = shafts + (f" / {elements}" if m.strain_shares else " (rigid-body mode)")
            zeta = ">= 1" if m.overdamped else f"{m.damping_ratio:.4f}"
            lines.append(f"{i:>4}  {m.natural_frequency:>10.4g}  {m.frequency:>10.4g}  {zeta:>8}  {what}")
        return "\n".join(lines)


def element_stiffnesses(drivetrain: c.Drivetrain, names: list) -> dict:
    """Element name -> its stiffness matrix over ``names`` (meshes at K_ave, shaft springs, TMD springs)."""
    index = {s: i for i, s in enumerate(names)}
    out = {}
    for p in resolve(drivetrain).meshes:
        v = p.lever_vector(index, len(names))
        out[p.name] = p.k_ave * np.outer(v, v)
    for name, a, b, k in ([(s.name, s.shaft_a, s.shaft_b, s.stiffness) for s in drivetrain.of_type(c.ShaftSpring)]
                          + [(t.name, t.shaft, t.name, t.stiffness) for t in drivetrain.of_type(c.TunedMassDamper)]):
        v = np.zeros(len(names))
        if a in index:
            v[index[a]] = 1.0
        if b in index:
            v[index[b]] = -1.0
        out[name] = k * np.outer(v, v)
    return out


def _damped_partners(model, shapes, natural) -> list:
    """For each undamped mode, its damped eigenvalue: the one whose displacement shape is most like it
    (largest modal assurance criterion, one eigenvalue per mode), with ``f_d <= f_n`` wherever possible.

    With damping that is not proportional the damped frequencies do not keep the undamped order, so the
    shapes pair them; but a damped frequency above the undamped one of its row is not that mode's
    (``f_d = f_n sqrt(1 - zeta^2) <= f_n`` with proportional damping), so such a pair costs
    :data:`EXCESS_COST` per relative excess: a row has ``f_d > f_n`` only where no pairing avoids
    it, and then the least excess. Each overdamped mode gives two real eigenvalues and no
    oscillating one: the modes no oscillating eigenvalue is left for, ``elastic modes - oscillating
    eigenvalues`` of them, are the overdamped ones (a real eigenvalue, ``frequency`` 0 and damping
    ratio 1), chosen by the same criterion against the real eigenvectors.
    """
    eig, vectors = state_eigen(model, vectors=True)
    scale = max(1.0, float(np.max(np.abs(eig))))
    keep = (eig.imag >= -1e-9 * scale) & (np.abs(eig) > 1e-6 * scale)
    eig, displacements = eig[keep], vectors[: len(model.names), keep]
    elastic = np.flatnonzero(natural > 0)
    partners = [0j] * len(natural)
    if not (elastic.size and eig.size):
        return partners
    overlap = np.abs(shapes[:, elastic].T @ displacements) ** 2
    mac = overlap / np.outer(np.sum(shapes[:, elastic] ** 2, axis=0), np.sum(np.abs(displacements) ** 2, axis=0))
    oscillating = np.flatnonzero(eig.imag > 1e-9 * scale)
    real = np.flatnonzero(eig.imag <= 1e-9 * scale)
    overdamped = max(0, elastic.size - oscillating.size) if real.size else 0
    # columns: the oscillating eigenvalues, then one "overdamped" column per overdamped mode, whose
    # likeness to a mode is that of the most alike real eigenvector
    score = mac[:, oscillating]
    if overdamped:
        best = real[np.argmax(mac[:, real], axis=1)]
        score = np.hstack([score, np.repeat(mac[np.arange(elastic.size), best][:, None], overdamped, axis=1)])
    # a damped frequency above its row's undamped one costs EXCESS_COST per relative excess
    excess = np.maximum(0.0, eig.imag[oscillating][None, :] / (2 * np.pi) / natural[elastic][:, None] - 1.0)
    cost = -score
    cost[:, : oscillating.size] += EXCESS_COST * excess
    rows, columns = linear_sum_assignment(cost)
    for i, j in zip(rows, columns):
        partners[elastic[i]] = eig[oscillating[j]] if j < oscillating.size else complex(eig[best[i]].real, 0.0)
    return partners


def mode_table(drivetrain: c.Drivetrain, grounded=(), include_absorbers: bool = True) -> ModeTable:
    """The modes of the linear drivetrain with their energy shares.

    Parameters
    ----------
    drivetrain : Drivetrain
    grounded : tuple of str
        Shafts held at zero (a stiff drive or brake).
    include_absorbers : bool
        Count the spring rotors' inertia.

    Returns
    -------
    ModeTable
    """
    model = linear_model(drivetrain, tuple(grounded), include_absorbers)
    return table_of(drivetrain.name, tuple(grounded), model, element_stiffnesses(drivetrain, model.names))


def table_of(name: str, grounded: tuple, model, elements: dict) -> ModeTable:
    """The :class:`ModeTable` of a linear model whose strain energy is shared among ``elements``
    (element name -> its stiffness matrix over ``model.names``)."""
    omega2, shapes = scipy.linalg.eigh(model.stiffness, model.mass)
    scale = max(1.0, float(np.max(np.abs(omega2))))
    omega2 = np.where(np.abs(omega2) < 1e-9 * scale, 0.0, omega2)
    natural = np.sqrt(np.maximum(omega2, 0.0)) / (2 * np.pi)
    partners = _damped_partners(model, shapes, natural)
    table = []
    for i in np.argsort(natural):
        phi = shapes[:, i]
        kinetic = np.diag(model.mass) * phi**2
        strain = {name: float(phi @ k @ phi) for name, k in elements.items()}
        total = sum(strain.values())
        lam = partners[i]
        zeta = -lam.real / abs(lam) if lam else 0.0
        table.append(Mode(float(natural[i]), float(lam.imag / (2 * np.pi)), float(zeta),
                          {n: float(e / kinetic.sum()) for n, e in zip(model.names, kinetic)},
                          {n: e / total for n, e in strain.items()} if natural[i] > 0 and total > 0 else {}))
    return ModeTable(name, grounded, tuple(table))

"""The Campbell diagram at 6 DOF: the modes over speed, their whirl, and where the mesh orders meet them.

The speed enters through the gear bodies' gyroscopic moments
(:func:`~pbmva_exudyn.drivetrain.plant.lateral_model.gyroscopic_matrix`): with the reference shaft at
``w`` the modes are those of the undamped ``M q'' + w G q' + K q = 0`` of
:func:`~pbmva_exudyn.drivetrain.plant.lateral_model.sixdof_linear_model` (meshes at K_ave), so at
zero speed they are the natural frequencies of ``pbmva modes --dofs 6``. The damping is left out
as ROSS and most rotordynamics codes draw it: a Campbell diagram reads where a forcing order meets
a natural frequency.

Whirl. A shaft body in a mode moves its centre and its axis on ellipses; the signed area of each
ellipse against the shaft's own sense of rotation, weighted by mass and diametral inertia, over
their kinetic energy, is +1 for a circular orbit in the sense of the spin (forward whirl), -1
against it (backward) and 0 for a straight line (a torsional, axial or planar mode). A mode is
named ``"forward"`` or ``"backward"`` when that measure is beyond :data:`WHIRL_SHARE` either way
and its shafts' lateral motion carries at least :data:`LATERAL_SHARE` of its kinetic energy, else
``"none"``; at zero speed every mode is ``"none"`` (no spin, no sense: a pair of equal
frequencies may be combined into either orbit).

Mesh orders. The mesh frequency of each mesh is its cycles per revolution of the reference shaft
(``z`` times its shaft's speed over the reference's, a planet mesh's relative to its carrier)
times the reference speed; its harmonics :data:`HARMONICS` are the lines drawn, and a crossing is
where a line meets a mode (the k-th lowest at each speed) between two speeds of the grid, by
linear interpolation.

Example
-------
>>> from pbmva_exudyn.drivetrain.files.model_file import load_model
>>> model = load_model("models/wind_turbine_bearings.toml")
>>> diagram = campbell(model.drivetrain, "fast", (0.0, 1000.0))
>>> [m.whirl for m in diagram.points[1].modes if m.whirl != "none"][:2]
['backward', 'forward']
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ..description import components as c
from ..description.settings import RPM
from .lateral_model import coordinate_kind, gyroscopic_matrix, lateral_model, sixdof_linear_model
from .plant import resolve

HARMONICS = (1, 2, 3)
"""Harmonics of each mesh frequency drawn as order lines [-]."""

WHIRL_SHARE = 0.1
"""A mode whirls when its shafts' orbits' signed area over their kinetic energy is at least this either way [-]."""

LATERAL_SHARE = 0.01
"""... and when its shafts' lateral motion has at least this share of its kinetic energy [-]."""

KINDS = ("torsional", "lateral", "axial", "tilting")
"""The kinds of motion of a mode's kinetic energy
(:func:`~pbmva_exudyn.drivetrain.plant.lateral_model.coordinate_kind`)."""


@dataclass(frozen=True)
class CampbellMode:
    """One mode at one speed: ``natural_frequency`` [Hz], ``whirl`` (``"forward"``, ``"backward"`` or
    ``"none"``), ``whirl_measure`` (+1 circular forward ... -1 circular backward) [-] and
    ``motion_shares`` (kind -> share of its kinetic energy) [-]."""

    natural_frequency: float
    whirl: str
    whirl_measure: float
    motion_shares: dict

    def to_json(self) -> dict:
        return {"natural_frequency_Hz": self.natural_frequency, "whirl": self.whirl,
                "whirl_measure": self.whirl_measure, "motion_shares": self.motion_shares}


@dataclass(frozen=True)
class CampbellPoint:
    """The modes at one reference speed [rpm], lowest first."""

    speed_rpm: float
    modes: tuple

    def to_json(self) -> dict:
        return {"speed_rpm": self.speed_rpm, "modes": [m.to_json() for m in self.modes]}


@dataclass(frozen=True)
class OrderLine:
    """A mesh-order line: ``harmonic`` times the mesh frequency of ``mesh`` (a mesh, or a planetary stage's
    meshes), ``cycles_per_revolution`` of the reference shaft per harmonic 1 [-]."""

    mesh: str
    harmonic: int
    cycles_per_revolution: float

    def frequency(self, speed_rpm):
        """[Hz] at a reference speed [rpm]."""
        return self.harmonic * self.cycles_per_revolution * np.asarray(speed_rpm) / 60.0

    def to_json(self) -> dict:
        return {"mesh": self.mesh, "harmonic": self.harmonic, "order": self.harmonic * self.cycles_per_revolution}


@dataclass(frozen=True)
class Campbell:
    """A Campbell diagram: its ``points`` over speed, the mesh-order ``lines`` and their ``crossings``
    (dicts of ``mesh``, ``harmonic``, ``mode`` (its rank, from 1), ``speed_rpm``, ``frequency_Hz``, ``whirl``)."""

    drivetrain: str
    reference: str
    points: tuple
    lines: tuple
    crossings: tuple

    def frequencies(self) -> np.ndarray:
        """``(speeds, modes)``: every mode's natural frequency at every speed [Hz]."""
        return np.array([[m.natural_frequency for m in p.modes] for p in self.points])

    def to_json(self) -> dict:
        return {"drivetrain": self.drivetrain, "reference_shaft": self.reference, "dofs": 6,
                "points": [p.to_json() for p in self.points], "lines": [line.to_json() for line in self.lines],
                "crossings": [dict(x) for x in self.crossings]}

    def format(self) -> str:
        """A text table: each mode's frequency at each speed with its whirl (F, B or blank), then the crossings."""
        speeds = "".join(f"{p.speed_rpm:>12.6g}" for p in self.points)
        lines = [f"{'mode':>4}{speeds}   [Hz] at [rpm] of {self.reference}; F forward, B backward whirl"]
        mark = {"forward": "F", "backward": "B", "none": " "}
        for k in range(len(self.points[0].modes)):
            row = "".join(f"{p.modes[k].natural_frequency:>11.5g}{mark[p.modes[k].whirl]}" for p in self.points)
            lines.append(f"{k + 1:>4}{row}")
        lines.append(f"{len(self.crossings)} crossing{'' if len(self.crossings) == 1 else 's'} of mesh orders "
                     f"{', '.join(f'{h}x' for h in HARMONICS)} with the modes")
        lines += [f"  {x['mesh']} {x['harmonic']}x meets mode {x['mode']} ({x['whirl']}) at {x['speed_rpm']:.6g} rpm, "
                  f"{x['frequency_Hz']:.6g} Hz" for x in self.crossings]
        return "\n".join(lines)


def _whirl(vector: np.ndarray, mass: np.ndarray, lateral, senses: dict, nt: int) -> tuple:
    """``(measure, lateral share)`` of a complex mode shape (see the module text)."""
    energy = float(np.real(np.conj(vector) @ mass @ vector))
    area = norm = 0.0
    for shaft in lateral.shafts:
        if not senses[shaft]:
            continue
        block = nt + lateral.shaft_slice(shaft).start
        q = vector[block: block + 5]
        m, j = mass[block, block], mass[block + 3, block + 3]
        # the centre (x, y) and the axis' tip (tilt_y, -tilt_x); -2 Im(conj(u) v) is the orbit's signed area
        for weight, u, v in ((m, q[0], q[1]), (j, q[4], -q[3])):
            area += senses[shaft] * weight * -2.0 * float(np.imag(np.conj(u) * v))
            norm += weight * float(abs(u) ** 2 + abs(v) ** 2)
    return (area / norm if norm > 0 else 0.0), (norm / energy if energy > 0 else 0.0)


def campbell_modes(drivetrain: c.Drivetrain, reference: str, speed_rpm: float) -> CampbellPoint:
    """The modes of the 6-DOF linear model with ``reference`` at ``speed_rpm`` [rpm] (see the module text)."""
    model = sixdof_linear_model(drivetrain)
    lateral = lateral_model(drivetrain, time_domain=False)
    n, nt = len(model.names), len(model.names) - len(lateral.physical)
    omega = speed_rpm * RPM
    ratios = resolve(drivetrain).speed_ratios(reference)
    senses = {s: math.copysign(1.0, lateral.spin_signs[s] * ratios[s]) if omega and ratios[s] else 0.0
              for s in lateral.shafts}
    minv = np.linalg.inv(model.mass)
    state = np.block([[np.zeros((n, n)), np.eye(n)],
                      [-minv @ model.stiffness, -minv @ (omega * gyroscopic_matrix(drivetrain, reference))]])
    eig, vectors = scipy.linalg.eig(state)
    scale = max(1.0, float(np.max(np.abs(eig))))
    oscillating = np.flatnonzero((eig.imag > 0) & (np.abs(eig) >= 1e-6 * scale))
    # the rest are rigid-body modes: a double zero eigenvalue each (as modal.eigen_modes counts them)
    found = [(float(eig[i].imag) / (2 * math.pi), vectors[:n, i]) for i in oscillating]
    found += [(0.0, None)] * (n - len(found))
    modes = []
    for frequency, vector in sorted(found, key=lambda fv: fv[0]):
        shares = dict.fromkeys(KINDS, 0.0)
        if vector is None:
            modes.append(CampbellMode(0.0, "none", 0.0, {**shares, "torsional": 1.0}))
            continue
        kinetic = np.real(np.conj(vector) * (model.mass @ vector))
        for name, e in zip(model.names, kinetic):
            shares[coordinate_kind(name)] += float(e / kinetic.sum())
        measure, share = _whirl(vector, model.mass, lateral, senses, nt)
        whirl = ("forward" if measure >= WHIRL_SHARE else "backward" if measure <= -WHIRL_SHARE else "none")
        modes.append(CampbellMode(frequency, whirl if share >= LATERAL_SHARE else "none", measure, shares))
    return CampbellPoint(float(speed_rpm), tuple(modes))


def order_lines(drivetrain: c.Drivetrain, reference: str) -> tuple:
    """Every mesh's :data:`HARMONICS` as :class:`OrderLine`; a planetary stage's meshes, which share one mesh
    frequency, as one line named by the stage."""
    plant = resolve(drivetrain)
    ratios = plant.speed_ratios(reference)
    meshes = {(p.stage or p.name): p.cycles_per_revolution(ratios) for p in plant.meshes}
    return tuple(OrderLine(name, h, order) for name, order in meshes.items() for h in HARMONICS)


def crossings(points, lines) -> tuple:
    """Where each order line meets each mode between two speeds of ``points`` (see the module text)."""
    speeds = np.array([p.speed_rpm for p in points])
    out = []
    for line in lines:
        for k in range(len(points[0].modes)):
            mode = np.array([p.modes[k].natural_frequency for p in points])
            gap = mode - line.frequency(speeds)
            for i in np.flatnonzero((gap[:-1] > 0) & (gap[1:] <= 0) | (gap[:-1] < 0) & (gap[1:] >= 0)):
                if mode[i] == 0 and mode[i + 1] == 0:
                    continue
                t = gap[i] / (gap[i] - gap[i + 1])
                speed = float(speeds[i] + t * (speeds[i + 1] - speeds[i]))
                nearer = points[i if t < 0.5 else i + 1].modes[k]
                out.append({"mesh": line.mesh, "harmonic": line.harmonic, "mode": k + 1, "speed_rpm": speed,
                            "frequency_Hz": float(line.frequency(speed)), "whirl": nearer.whirl})
    return tuple(sorted(out, key=lambda x: (x["speed_rpm"], x["frequency_Hz"])))


def campbell(drivetrain: c.Drivetrain, reference: str, speeds_rpm) -> Campbell:
    """The :class:`Campbell` diagram of a drivetrain at the 6-DOF level over ``speeds_rpm`` of ``reference`` [rpm].

    Raises
    ------
    DrivetrainError
        Where the 6-DOF level cannot be built
        (:func:`~pbmva_exudyn.drivetrain.plant.lateral_model.check_sixdof` without the time domain).
    ValueError
        For fewer than one speed, a negative or unsorted one.
    """
    speeds = [float(s) for s in speeds_rpm]
    if not speeds or any(not math.isfinite(s) or s < 0 for s in speeds) or speeds != sorted(set(speeds)):
        raise ValueError(f"speeds must be finite, >= 0 and rising, got {speeds_rpm!r}")
    points = tuple(campbell_modes(drivetrain, reference, s) for s in speeds)
    lines = order_lines(drivetrain, reference)
    return Campbell(drivetrain.name, reference, points, lines, crossings(points, lines))


def plot_campbell(diagram: Campbell, path) -> None:
    """The diagram as a figure: the modes over speed (forward whirl up-triangles, backward down, none dots), the
    mesh-order lines and their crossings (circles)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    speeds = np.array([p.speed_rpm for p in diagram.points])
    frequencies = diagram.frequencies()
    fig, ax = plt.subplots(figsize=(8, 6))
    # up to the highest order line at the top speed: the modes above it meet no mesh order
    highest = max((float(line.frequency(speeds[-1])) for line in diagram.lines), default=0.0)
    top = 1.1 * (highest or float(np.max(frequencies)) or 1.0)
    styles = {"forward": ("^", "tab:red"), "backward": ("v", "tab:blue"), "none": (".", "0.3")}
    for k in range(frequencies.shape[1]):
        ax.plot(speeds, frequencies[:, k], color="0.75", lw=0.8, zorder=1)
    for whirl, (marker, colour) in styles.items():
        at = [(p.speed_rpm, m.natural_frequency) for p in diagram.points for m in p.modes if m.whirl == whirl]
        if at:
            ax.scatter(*zip(*at), marker=marker, color=colour, s=18, label=f"{whirl} whirl" if whirl != "none"
                       else "no whirl", zorder=3)
    for line in diagram.lines:
        ax.plot(speeds, line.frequency(speeds), "--", lw=0.8, zorder=2)
        ax.annotate(f"{line.mesh} {line.harmonic}x", (speeds[-1], float(line.frequency(speeds[-1]))), fontsize=6)
    if diagram.crossings:
        ax.scatter([x["speed_rpm"] for x in diagram.crossings], [x["frequency_Hz"] for x in diagram.crossings],
                   facecolors="none", edgecolors="k", s=60, label="crossings", zorder=4)
    ax.set(xlabel=f"speed of {diagram.reference} [rpm]", ylabel="natural frequency [Hz]", ylim=(0, top),
           title=f"{diagram.drivetrain}: Campbell diagram (6 DOF)")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)

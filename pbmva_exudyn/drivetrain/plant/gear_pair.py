"""A gear mesh resolved into the numbers its equations need: :class:`MeshParameters`.

Its :meth:`MeshParameters.contact_force` is the one numpy definition of the mesh force that
results and tests use; the builder records the same expression for exudyn.
:mod:`~pbmva_exudyn.drivetrain.plant.mesh_resolution` makes the parameters of a drivetrain's meshes.

Example
-------
>>> from pbmva_exudyn.drivetrain.plant.mesh_resolution import resolve_meshes
>>> from pbmva_exudyn.drivetrain.files.model_file import load_model
>>> p = resolve_meshes(load_model("models/wind_turbine.toml").drivetrain)[0]
>>> round(p.contact_ratio, 4), round(float(p.stiffness_at(0.1)) / p.k_ave, 4)
(1.7415, 1.0918)
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from ...gears import helical, iso6336, mesh_stiffness

STIFFNESS_TRANSITION = 1e-5
"""Width of the stiffness ramps of a mesh resolved outside a simulation [mesh cycles]: 24 ns at
1000 rpm on the wind-turbine pair, the paper's jump for every practical purpose. With an exact
jump the implicit step now and then has no solution (1 of 25 nominal points from 100 to 1300
rpm failed Newton on the wind turbine with a PBMVA); with a ramp none did."""


@dataclass(frozen=True)
class MeshParameters:
    """Resolved gear mesh over 2 or 3 coordinates.

    The deflection along the line of action is ``delta = sum_i levers[i] theta_i - backlash``
    over the coordinates ``shafts``, and the mesh position that sets K_m is
    ``teeth (theta_reference - theta_frame) / (2 pi) + phase`` in mesh cycles. A fixed-axis pair
    spans its two shafts with levers ``(rb_driver, -rb_driven)`` and no frame; a planet mesh
    spans the sun or ring, the planet and the carrier (a fixed member's coordinate dropped), its
    position measured in the carrier frame.

    Attributes
    ----------
    name : str
    driver_shaft, driven_shaft : str
        The gear pair whose flank is loaded (for a planet mesh the planet and the sun or ring
        member, whose shaft may be fixed and then no coordinate).
    driver_radius, driven_radius : float
        Base radii rb of that pair [m]; ``driven_radius F`` is the transmitted torque [Nm].
    driver_teeth : int
    shafts : tuple of str
        The coordinates the mesh spans.
    levers : tuple of float
        ``d(delta) / d(theta_i)`` of each coordinate [m].
    teeth : float
        Mesh cycles per turn of the reference relative to the frame [-], signed.
    reference_shaft, frame_shaft : str or None
        The coordinates of the mesh position; None for a fixed one (angle 0).
    phase : float
        Mesh phase offset [mesh cycles].
    contact_ratio : float
    overlap_ratio : float
        eps_beta of the pair [-] (0 for spur gears).
    base_helix_angle : float
        beta_b [rad] (0 for spur gears): the axial force is ``F tan(beta_b)``.
    k_ave : float
        Average mesh stiffness [N/m].
    damping : float
        Mesh damping c [Ns/m].
    equivalent_mass : float
        m_eq along the line of action of all inertia on the coordinates [kg] (the mesh mode).
    damping_basis : str
        ``"gear_pair"`` or ``"shafts"``: whose m_eq formed ``damping``.
    damping_mass : float
        That m_eq [kg]: of the two gear blanks, or ``equivalent_mass``.
    backlash : float
        [m]
    constant_stiffness : bool
    iso : IsoMeshStiffness
    stage : str or None
        The planetary stage the mesh belongs to.
    transition : float
        Width of the stiffness ramps centred on the jumps [mesh cycles]; a simulation sets
        it from its step (``SolverSettings.ramp_steps``).
    """

    name: str
    driver_shaft: str
    driven_shaft: str
    driver_radius: float
    driven_radius: float
    driver_teeth: int
    shafts: tuple
    levers: tuple
    teeth: float
    reference_shaft: str | None
    frame_shaft: str | None
    contact_ratio: float
    k_ave: float
    damping: float
    equivalent_mass: float
    damping_basis: str
    damping_mass: float
    backlash: float
    constant_stiffness: bool
    iso: iso6336.IsoMeshStiffness
    phase: float = 0.0
    overlap_ratio: float = 0.0
    base_helix_angle: float = 0.0
    stage: str | None = None
    transition: float = STIFFNESS_TRANSITION

    def __post_init__(self):
        if len(self.shafts) not in (2, 3) or len(self.levers) != len(self.shafts):
            raise ValueError(f"mesh {self.name!r}: spans 2 or 3 coordinates with one lever each, "
                             f"got shafts {self.shafts!r} and levers {self.levers!r}")
        for shaft in (self.reference_shaft, self.frame_shaft):
            if shaft is not None and shaft not in self.shafts:
                raise ValueError(f"mesh {self.name!r}: position coordinate {shaft!r} is not among {self.shafts!r}")

    @property
    def natural_frequency(self) -> float:
        """Mesh mode ``sqrt(K_ave / m_eq) / 2 pi`` of the mesh's coordinates alone [Hz]."""
        return math.sqrt(self.k_ave / self.equivalent_mass) / (2.0 * math.pi)

    @property
    def effective_damping_ratio(self) -> float:
        """``c / (2 sqrt(K_ave m_eq))`` of the mesh mode of its coordinates [-]."""
        return self.damping / (2.0 * math.sqrt(self.k_ave * self.equivalent_mass))

    def _aligned(self, values) -> list:
        """One value per coordinate, in ``shafts`` order, from a mapping (shaft -> value) or a sequence."""
        if isinstance(values, Mapping):
            return [values[s] for s in self.shafts]
        if len(values) != len(self.shafts):
            raise ValueError(f"mesh {self.name!r}: {len(values)} values for the coordinates {self.shafts!r}")
        return list(values)

    def _values(self, args) -> list:
        """``f(state)`` or ``f(value_1, ..., value_n)`` call forms as one value per coordinate."""
        return self._aligned(args[0] if len(args) == 1 else args)

    def line_of_action(self, *values):
        """``sum_i levers[i] values_i``: displacement [m] of angles, or speed [m/s] of speeds.

        ``values``: a mapping shaft -> value, a sequence in ``shafts`` order, or the values
        themselves as arguments.
        """
        terms = [lever * v for lever, v in zip(self.levers, self._values(values))]
        total = terms[0]
        for term in terms[1:]:
            total = total + term
        return total

    def deflection(self, *angles):
        """Line-of-action deflection less backlash [m] (``angles`` as for :meth:`line_of_action`)."""
        delta = self.line_of_action(*angles)
        return delta - self.backlash if self.backlash else delta

    def deflection_rate(self, *speeds):
        """``d(delta)/dt`` [m/s] (``speeds`` as for :meth:`line_of_action`)."""
        return self.line_of_action(*speeds)

    def mesh_position(self, *angles):
        """``teeth (theta_reference - theta_frame) / (2 pi) + phase`` [mesh cycles]."""
        q = dict(zip(self.shafts, self._values(angles)))
        turn = q[self.reference_shaft] if self.reference_shaft else None
        if self.frame_shaft:
            turn = -q[self.frame_shaft] if turn is None else turn - q[self.frame_shaft]
        position = turn * (self.teeth / (2.0 * math.pi))
        return position + self.phase if self.phase else position

    def cycles_per_revolution(self, ratios: Mapping, signed: bool = False) -> float:
        """Mesh cycles per revolution of the shaft whose speed ``ratios`` are relative to [-].

        ``ratios``: shaft -> speed over that shaft's (``Plant.speed_ratios``); a coordinate
        missing from it is fixed. Unsigned unless ``signed`` (then negative when the mesh
        position runs backwards).
        """
        turn = ratios.get(self.reference_shaft, 0.0) - ratios.get(self.frame_shaft, 0.0)
        cycles = self.teeth * turn
        return cycles if signed else abs(cycles)

    def lever_vector(self, index: Mapping, size: int) -> np.ndarray:
        """The levers placed at ``index[shaft]`` in a vector of ``size``; coordinates not in
        ``index`` (held at zero) are left out [m]."""
        v = np.zeros(size)
        for shaft, lever in zip(self.shafts, self.levers):
            if shaft in index:
                v[index[shaft]] += lever
        return v

    def generalized_forces(self, force, kit=None):
        """Generalized forces ``-F levers`` of a contact force ``F`` on the coordinates [Nm]."""
        kit = kit or NUMPY_KIT
        return kit.scaled(force, [-lever for lever in self.levers])

    def stiffness_at(self, position, ops=mesh_stiffness.NUMPY_OPS):
        """K_m at a mesh position [mesh cycles] [N/m]; with symbolic ``ops`` an exudyn expression."""
        if self.constant_stiffness:
            return self.k_ave
        return self.k_ave * mesh_stiffness.normalised_stiffness(position, self.contact_ratio, ops, self.transition,
                                                                self.sliced_overlap)

    def axial_force(self, force):
        """Axial component of the contact force, ``F tan(beta_b)`` [N] (see
        :func:`pbmva_exudyn.gears.helical.line_of_action_components`): not in the torsional model's
        equations, but what loads the bearings of a helical pair."""
        return helical.line_of_action_components(force, 0.0, self.base_helix_angle).axial

    @property
    def sliced_overlap(self) -> float:
        """The overlap ratio the stiffness slices the face with [-]: 0 (the spur curve and its ramps) when it
        is narrower than the ramps, whose width then smooths the jumps more than the helix does."""
        return self.overlap_ratio if self.overlap_ratio > self.transition else 0.0

    @property
    def has_jumps(self) -> bool:
        """Whether K_m jumps (spur, or a helix narrower than the ramps) or is continuous (helical)."""
        return not self.constant_stiffness and not self.sliced_overlap

    def stiffness_summary(self, samples: int = 4000) -> dict:
        """ISO 6336 and Cai-Hayashi numbers of the mesh (JSON-ready, unit-suffixed keys)."""
        position = np.linspace(0.0, 1.0, samples, endpoint=False)
        k_m = np.broadcast_to(self.stiffness_at(position), position.shape)
        iso = self.iso
        return {"mesh": self.name, "contact_ratio": self.contact_ratio, "transverse_contact_ratio": self.contact_ratio,
                "overlap_ratio": self.overlap_ratio, "total_contact_ratio": self.contact_ratio + self.overlap_ratio,
                "base_helix_angle_deg": math.degrees(self.base_helix_angle),
                "k_ave_N_per_m": self.k_ave,
                "k_min_N_per_m": float(k_m.min()), "k_max_N_per_m": float(k_m.max()),
                "k_mean_N_per_m": float(k_m.mean()),
                "single_stiffness_N_per_mm_um": iso.single_stiffness, "mesh_stiffness_N_per_mm_um": iso.mesh_stiffness,
                "theoretical_single_stiffness_N_per_mm_um": iso.c_th, "c_m": iso.c_m, "c_r": iso.c_r, "c_b": iso.c_b,
                "cos_beta": iso.cos_beta, "face_width_m": iso.face_width,
                "base_radius_driver_m": self.driver_radius, "base_radius_driven_m": self.driven_radius,
                "equivalent_mass_kg": self.equivalent_mass, "damping_Ns_per_m": self.damping,
                "damping_basis": self.damping_basis, "damping_mass_kg": self.damping_mass,
                "effective_damping_ratio": self.effective_damping_ratio,
                "natural_frequency_Hz": self.natural_frequency}

    def contact_force(self, angles, speeds, kit=None):
        """``F = max(0, K_m delta + c d(delta)/dt)`` [N]; zero while the gap is open.

        ``angles``, ``speeds``: mappings shaft -> value or sequences in ``shafts`` order.
        ``kit`` gives the operations (``max``, ``where``, ``real``, ``mesh_ops``): numpy by
        default; the builder passes exudyn symbolic ones, so this is the one definition of
        the force that both the simulation and the results use.
        """
        kit = kit or NUMPY_KIT
        delta = self.deflection(angles)
        rate = self.deflection_rate(speeds)
        stiffness = self.stiffness_at(self.mesh_position(angles), kit.mesh_ops)
        force = kit.max(kit.real(0.0), stiffness * delta + self.damping * rate)
        return kit.where(delta > 0.0, force, kit.real(0.0)) if self.backlash else force

    def switch_forces(self, time, *states) -> np.ndarray:
        """Contact force on both sides of every stiffness jump between the samples [N].

        ``states``: ``(angles, speeds)`` as two mappings shaft -> array, or the angle arrays
        then the speed arrays of the coordinates in ``shafts`` order.

        K_m jumps where one and two tooth pairs alternate, so the force jumps there and its
        extremes sit at the jumps, between time steps. The force of the paper's exact jump
        is evaluated just before and just after each jump instant, at the states there. The
        simulation ramps the stiffness over ``transition`` around the jump, which keeps the
        states after it right to the second order but not the speeds inside it (they bend
        with the ramped acceleration, a first-order error of ``c d(delta)/dt`` that was 1.4 %
        of the p2p with the drivetrain-wide damping): so the states at the jump come from
        the last three samples before the ramp, the speed extrapolated as a parabola and the
        angle as its integral (a linear speed left 0.6 % on a design with a 4.5 kNm order-75
        spring, whose torque bends the speed within a step). The p2p then converges with the
        integration error instead of with where samples fall.
        """
        if not self.has_jumps:
            return np.empty(0)
        n = len(self.shafts)
        angle_states, speed_states = (states if len(states) == 2 else (states[:n], states[n:]))
        exact = dataclasses.replace(self, transition=0.0)
        time = np.asarray(time, dtype=float)
        angles = [np.asarray(x, dtype=float) for x in self._aligned(angle_states)]
        speeds = [np.asarray(x, dtype=float) for x in self._aligned(speed_states)]
        position = np.asarray(self.mesh_position(angles), dtype=float)
        # u runs forwards; K_m(s) jumps at s = eps - 1 and s = 1 (mod 1), s = direction u
        direction = 1.0 if position[-1] >= position[0] else -1.0
        u = direction * position
        ends = (self.contact_ratio - 1.0, 1.0) if direction > 0 else (2.0 - self.contact_ratio, 1.0)
        mover = self.shafts.index(self.reference_shaft or self.frame_shaft)
        weight = (1.0 if self.reference_shaft else -1.0) * self.teeth / (2.0 * math.pi)
        # the coordinate outside the mesh position keeps the deflection while the mover steps to the jump
        keeper = next(i for i, s in enumerate(self.shafts) if s not in (self.reference_shaft, self.frame_shaft))
        forces = []
        for end in ends:
            cycle = np.floor(u - end)
            i = np.nonzero(cycle[1:] != cycle[:-1])[0]
            jump = cycle[i + 1] + end
            at = time[i] + (jump - u[i]) / (u[i + 1] - u[i]) * (time[i + 1] - time[i])
            # the last sample before the ramp starts, and two before it
            j = np.minimum(np.searchsorted(u, jump - 0.5 * self.transition, side="right") - 1, i)
            keep = j >= 2
            j, jump, at = j[keep], jump[keep], at[keep]
            extrapolated = [_extrapolate(time, q, w, j, at) for q, w in zip(angles, speeds)]
            q_at, w_at = [list(x) for x in zip(*extrapolated)] if extrapolated else ([], [])
            reached = direction * np.asarray(self.mesh_position(q_at), dtype=float)
            for side in (-1e-9, 1e-9):
                # the mover a hair before or after the jump, the keeper moved with it so that
                # the deflection stays the extrapolated one
                step = direction * (jump + side - reached) / weight
                q = list(q_at)
                q[mover] = q_at[mover] + step
                q[keeper] = q_at[keeper] - step * self.levers[mover] / self.levers[keeper]
                forces.append(exact.contact_force(q, w_at))
        return np.concatenate(forces)


def _extrapolate(time, angle, speed, j, at):
    """``(angle, speed)`` at the times ``at`` from the parabola of the speed through the samples
    ``j - 2, j - 1, j`` and its integral from sample ``j``."""
    t0, t1 = time[j - 2] - time[j], time[j - 1] - time[j]
    w0, w1, w2 = speed[j - 2], speed[j - 1], speed[j]
    # speed = w2 + b tau + c tau^2 through the three samples, tau from sample j
    c = ((w0 - w2) / t0 - (w1 - w2) / t1) / (t0 - t1)
    b = (w1 - w2) / t1 - c * t1
    tau = at - time[j]
    return angle[j] + w2 * tau + b * tau**2 / 2.0 + c * tau**3 / 3.0, w2 + b * tau + c * tau**2


NUMPY_KIT = SimpleNamespace(max=np.maximum, where=np.where, real=float, mesh_ops=mesh_stiffness.NUMPY_OPS,
                            scaled=lambda value, factors: [value * f for f in factors])
"""The numpy operations of :meth:`MeshParameters.contact_force` and :meth:`MeshParameters.generalized_forces`."""

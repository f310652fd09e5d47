"""A gear mesh of a drivetrain resolved into the numbers its equations need.

:func:`resolve_mesh` turns a :class:`~pbmva_exudyn.drivetrain.components.GearMesh` into a
:class:`MeshParameters` (base radii, ISO 6336 average stiffness, contact ratio, damping).
Its :meth:`MeshParameters.contact_force` is the one numpy definition of the mesh force
that results and tests use; the builder records the same expression for exudyn.

Example
-------
>>> from pbmva_exudyn.drivetrain.model_file import load_model
>>> dt = load_model("models/wind_turbine.toml").drivetrain
>>> p = resolve_mesh(dt, dt.of_type(GearMesh)[0])
>>> round(p.contact_ratio, 4)
1.7415
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from ..gears import geometry, iso6336, mesh_stiffness
from .components import Drivetrain, GearMesh

STIFFNESS_TRANSITION = 1e-5
"""Width of the stiffness ramps of a mesh resolved outside a simulation [mesh cycles]: 24 ns at
1000 rpm on the wind-turbine pair, the paper's jump for every practical purpose. With an exact
jump the implicit step now and then has no solution (1 of 25 nominal points from 100 to 1300
rpm failed Newton on the wind turbine with a PBMVA); with a ramp none did."""


@dataclass(frozen=True)
class MeshParameters:
    """Resolved gear mesh.

    Attributes
    ----------
    name, driver_shaft, driven_shaft : str
    driver_radius, driven_radius : float
        Base radii rb [m].
    driver_teeth : int
    contact_ratio : float
    k_ave : float
        Average mesh stiffness [N/m].
    damping : float
        Mesh damping c [Ns/m].
    equivalent_mass : float
        m_eq along the line of action of all inertia on the two shafts [kg] (the mesh mode).
    damping_basis : str
        ``"gear_pair"`` or ``"shafts"``: whose m_eq formed ``damping``.
    damping_mass : float
        That m_eq [kg]: of the two gear blanks, or ``equivalent_mass``.
    backlash : float
        [m]
    constant_stiffness : bool
    iso : IsoMeshStiffness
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
    contact_ratio: float
    k_ave: float
    damping: float
    equivalent_mass: float
    damping_basis: str
    damping_mass: float
    backlash: float
    constant_stiffness: bool
    iso: iso6336.IsoMeshStiffness
    transition: float = STIFFNESS_TRANSITION

    @property
    def natural_frequency(self) -> float:
        """Mesh mode ``sqrt(K_ave / m_eq) / 2 pi`` of the two shafts alone [Hz]."""
        return math.sqrt(self.k_ave / self.equivalent_mass) / (2.0 * math.pi)

    @property
    def effective_damping_ratio(self) -> float:
        """``c / (2 sqrt(K_ave m_eq))`` of the two shafts' mesh mode [-]."""
        return self.damping / (2.0 * math.sqrt(self.k_ave * self.equivalent_mass))

    def stiffness(self, theta_driver, ops=mesh_stiffness.NUMPY_OPS):
        """K_m at the driver angle [N/m]; with symbolic ``ops`` an exudyn expression."""
        if self.constant_stiffness:
            return self.k_ave
        position = theta_driver * (self.driver_teeth / (2.0 * math.pi))
        return self.k_ave * mesh_stiffness.normalised_stiffness(position, self.contact_ratio, ops,
                                                                self.transition)

    def stiffness_summary(self, samples: int = 4000) -> dict:
        """ISO 6336 and Cai-Hayashi numbers of the mesh (JSON-ready, unit-suffixed keys)."""
        theta = np.linspace(0.0, 2.0 * math.pi / self.driver_teeth, samples, endpoint=False)
        k_m = np.broadcast_to(self.stiffness(theta), theta.shape)
        iso = self.iso
        return {"mesh": self.name, "contact_ratio": self.contact_ratio, "k_ave_N_per_m": self.k_ave,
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

    def deflection(self, theta_a, theta_b):
        """Line-of-action deflection less backlash [m]."""
        delta = self.driver_radius * theta_a - self.driven_radius * theta_b
        return delta - self.backlash if self.backlash else delta

    def contact_force(self, theta_a, theta_b, omega_a, omega_b, kit=None):
        """``F = max(0, K_m delta + c d(delta)/dt)`` [N]; zero while the gap is open.

        ``kit`` gives the operations (``max``, ``where``, ``real``, ``mesh_ops``): numpy by
        default; the builder passes exudyn symbolic ones, so this is the one definition of
        the force that both the simulation and the results use.
        """
        kit = kit or NUMPY_KIT
        delta = self.deflection(theta_a, theta_b)
        rate = self.driver_radius * omega_a - self.driven_radius * omega_b
        force = kit.max(kit.real(0.0), self.stiffness(theta_a, kit.mesh_ops) * delta + self.damping * rate)
        return kit.where(delta > 0.0, force, kit.real(0.0)) if self.backlash else force

    def switch_forces(self, time, theta_a, theta_b, omega_a, omega_b) -> np.ndarray:
        """Contact force on both sides of every stiffness jump between the samples [N].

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
        if self.constant_stiffness:
            return np.empty(0)
        exact = dataclasses.replace(self, transition=0.0)
        time = np.asarray(time, dtype=float)
        position = self.driver_teeth * np.asarray(theta_a, dtype=float) / (2.0 * math.pi)
        angles = [np.asarray(x, dtype=float) for x in (theta_a, theta_b)]
        speeds = [np.asarray(x, dtype=float) for x in (omega_a, omega_b)]
        forces = []
        for end in (self.contact_ratio - 1.0, 1.0):
            cycle = np.floor(position - end)
            i = np.nonzero(cycle[1:] != cycle[:-1])[0]
            jump = cycle[i + 1] + end
            at = time[i] + (jump - position[i]) / (position[i + 1] - position[i]) * (time[i + 1] - time[i])
            # the last sample before the ramp starts, and two before it
            j = np.minimum(np.searchsorted(position, jump - 0.5 * self.transition, side="right") - 1, i)
            keep = j >= 2
            j, jump, at = j[keep], jump[keep], at[keep]
            (qa, wa), (qb, wb) = (_extrapolate(time, q, w, j, at) for q, w in zip(angles, speeds))
            for side in (-1e-9, 1e-9):
                # the driver a hair before or after the jump, the driven gear moved with it so
                # that the deflection stays the extrapolated one
                mesh_angle = (jump + side) * 2.0 * math.pi / self.driver_teeth
                driven = qb + (mesh_angle - qa) * self.driver_radius / self.driven_radius
                forces.append(exact.contact_force(mesh_angle, driven, wa, wb))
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


NUMPY_KIT = SimpleNamespace(max=np.maximum, where=np.where, real=float, mesh_ops=mesh_stiffness.NUMPY_OPS)
"""The numpy operations of :meth:`MeshParameters.contact_force`."""


def equivalent_mass(radius_a: float, inertia_a: float, radius_b: float, inertia_b: float) -> float:
    """``m_eq = 1 / (rb_a^2 / J_a + rb_b^2 / J_b)`` along the line of action [kg]."""
    return 1.0 / (radius_a**2 / inertia_a + radius_b**2 / inertia_b)


def resolve_mesh(drivetrain: Drivetrain, mesh: GearMesh, include_absorbers: bool = True) -> MeshParameters:
    """Numbers of a mesh within its drivetrain.

    ``equivalent_mass`` takes the whole inertia of each shaft; the damping takes the m_eq of
    the mesh's ``damping_basis`` (the gear blanks by default, see :class:`GearMesh`).
    """
    driver, driven = drivetrain[mesh.driver], drivetrain[mesh.driven]
    eps = mesh.contact_ratio
    if eps is None:
        eps = geometry.contact_ratio(driver.geometry, driven.geometry)
    iso = iso6336.iso_mesh_stiffness(driver.geometry, driven.geometry, contact_ratio=eps,
                                     c_m=mesh.theoretical_factor, c_r=mesh.blank_factor,
                                     c_b=mesh.basic_rack_factor)
    rb_a, rb_b = driver.geometry.base_radius, driven.geometry.base_radius
    m_eq = equivalent_mass(rb_a, drivetrain.shaft_inertia(driver.shaft, include_absorbers),
                           rb_b, drivetrain.shaft_inertia(driven.shaft, include_absorbers))
    m_damping = m_eq if mesh.damping_basis == "shafts" else equivalent_mass(
        rb_a, driver.blank_inertia, rb_b, driven.blank_inertia)
    return MeshParameters(
        name=mesh.name, driver_shaft=driver.shaft, driven_shaft=driven.shaft,
        driver_radius=rb_a, driven_radius=rb_b, driver_teeth=driver.geometry.teeth,
        contact_ratio=eps, k_ave=iso.k_ave,
        damping=2.0 * mesh.damping_ratio * math.sqrt(iso.k_ave * m_damping),
        equivalent_mass=m_eq, damping_basis=mesh.damping_basis, damping_mass=m_damping, backlash=mesh.backlash,
        constant_stiffness=mesh.constant_stiffness, iso=iso)


def resolve_meshes(drivetrain: Drivetrain, include_absorbers: bool = True) -> list[MeshParameters]:
    """:func:`resolve_mesh` for every mesh of the drivetrain, in model order."""
    return [resolve_mesh(drivetrain, m, include_absorbers) for m in drivetrain.of_type(GearMesh)]

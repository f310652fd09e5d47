"""A start close to the periodic steady state of the nominal scenario (first-order harmonic balance).

A nominal run starts from static equilibrium, but the excitations are periodic: the mesh
stiffness ripple ``(K_m - K_ave) delta`` of every mesh and the magnetic spring torques
``A sin(n theta + phi)``. From rest their forced response rings out as a free transient; a
lightly damped mode (the two-stage example's 140 Hz mode, zeta 0.007) takes seconds to settle,
and a spring's torque sets the drive shaft drifting at a speed the 5 Hz speed controller takes
0.2 s to pull back. So the start adds the steady-state response of the linear model (mesh
stiffness ``K_ave``, the PI controller as a spring ``K_i`` and a damper ``K_p`` to ground) to
each harmonic of those excitations, with the shafts turning at their rigid speeds: what is left
to settle is the second-order part (``(K_m - K_ave)`` times the dynamic deflection), far smaller.
The start depends only on the plant and the operating point, so a design's result does not
depend on the order in which a study evaluates designs.

Example
-------
>>> from pbmva_exudyn.drivetrain.files.model_file import load_model
>>> from pbmva_exudyn.drivetrain.solve.scenarios import nominal_drivetrain
>>> m = load_model("models/wind_turbine.toml")
>>> dt, gains = nominal_drivetrain(m.drivetrain, m.operating_point, m.controller)
>>> start = periodic_start(dt, "fast", m.operating_point.speed, (gains["kp_Nms_per_rad"], gains["ki_Nm_per_rad"]))
>>> round(float(start.speeds["fast"] - m.operating_point.speed), 2)  # the mesh ripple swings it [rad/s]
0.74
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..description import components as c
from ..plant.modal import LinearModel, linear_model
from ..plant.plant import resolve
from ..plant.statics import InitialState, static_state

HARMONICS = 12
"""Mesh-stiffness harmonics in the start [-]: the ripple's 12th harmonic is 0.3 % of its first
on the wind-turbine pair."""

_SAMPLES = 512
"""Samples of one mesh cycle for the stiffness harmonics [-]."""


def _stiffness_harmonics(mesh, harmonics: int) -> np.ndarray:
    """Complex ``C_k`` of ``K_m(s) - K_ave = sum_k Re(C_k exp(2 pi i k s))`` over a mesh cycle [N/m]."""
    s = np.arange(_SAMPLES) / _SAMPLES
    exact = dataclasses.replace(mesh, transition=0.0)
    k_m = np.broadcast_to(exact.stiffness_at(s), s.shape)
    spectrum = np.fft.rfft(k_m - mesh.k_ave) / _SAMPLES
    return 2.0 * spectrum[1:harmonics + 1]


def controlled_model(drivetrain: c.Drivetrain, drive_shaft: str, gains: tuple) -> LinearModel:
    """The linear model with the drive's PI controller as a spring ``K_i`` and a damper ``K_p`` to ground on
    ``drive_shaft`` (``gains``: ``(K_p [Nms/rad], K_i [Nm/rad])``)."""
    model = linear_model(drivetrain)
    drive = model.names.index(drive_shaft)
    kp, ki = gains
    stiffness, damping = model.stiffness.copy(), model.damping.copy()
    stiffness[drive, drive] += ki
    damping[drive, drive] += kp
    return LinearModel(model.names, model.mass, damping, stiffness)


def periodic_start(drivetrain: c.Drivetrain, drive_shaft: str, speed: float, gains: tuple,
                   harmonics: int = HARMONICS) -> InitialState:
    """The mean static state plus the linear forced response to the periodic excitations at ``t = 0``.

    The mean static state is the equilibrium with the average mesh stiffness ``K_ave``: the
    ripple's response is added around it.

    Parameters
    ----------
    drivetrain : Drivetrain
        With its drive and load.
    drive_shaft : str
    speed : float
        Drive shaft speed [rad/s].
    gains : tuple
        ``(K_p [Nms/rad], K_i [Nm/rad])`` of the drive's PI controller.
    harmonics : int
        Mesh-stiffness harmonics included [-].

    Returns
    -------
    InitialState
        Angles and speeds of every shaft and TMD with the forced response added; the drive
        torques of ``static``.
    """
    static = static_state(drivetrain.with_constant_stiffness(), drive_shaft, speed)
    model = controlled_model(drivetrain, drive_shaft, gains)
    names, stiffness, damping = model.names, model.stiffness, model.damping
    index = {name: i for i, name in enumerate(names)}
    plant = resolve(drivetrain)
    ratios = plant.speed_ratios(drive_shaft)
    q0 = np.array([static.angles[name] for name in names])
    excitations = []  # (angular frequency [rad/s], complex force vector): force(t) = Re(F exp(i w t))
    for p in plant.meshes:
        # the ripple of the drivetrain's own stiffness, around the mean deflection
        v = p.lever_vector(index, len(names))
        deflection = float(v @ q0) - p.backlash
        if p.constant_stiffness or deflection <= 0.0:
            continue
        mesh_rate = p.cycles_per_revolution(ratios, signed=True) * speed
        # the mesh position at t = 0 sets the phase of every harmonic
        position = p.mesh_position(static.angles)
        for k, coefficient in enumerate(_stiffness_harmonics(p, harmonics), start=1):
            phase = np.exp(2j * math.pi * k * position)
            excitations.append((k * mesh_rate, -coefficient * phase * deflection * v))
    for spring in drivetrain.of_type(c.MagneticSpring):
        f = np.zeros(len(names), complex)
        # A sin(n theta + phi) = Re(-i A exp(i (n theta + phi))), theta = theta_0 + w t
        f[index[spring.shaft]] = -1j * spring.amplitude * np.exp(1j * (spring.pole_pairs * static.angles[spring.shaft]
                                                                     + spring.phase))
        excitations.append((spring.pole_pairs * ratios[spring.shaft] * speed, f))
    angles, speeds = np.zeros(len(names)), np.zeros(len(names))
    for w, force in excitations:
        response = np.linalg.solve(stiffness - w**2 * model.mass + 1j * w * damping, force)
        angles += response.real
        speeds += (1j * w * response).real
    return InitialState({name: static.angles[name] + angles[i] for name, i in index.items()},
                        {name: static.speeds[name] + speeds[i] for name, i in index.items()},
                        dict(static.drive_torques))

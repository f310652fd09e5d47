"""Static equilibrium of a loaded drivetrain: the start of a scenario without start-up shock.

The drive shaft is held at angle 0 and every other shaft settles under the loads through
the mesh stiffness at the start phase and the shaft springs (a linear solve). The drive's
reaction is the static torque its motor must give. Magnetic spring torques average zero
over a revolution and are left to the controller.

Example
-------
>>> from pbmva_exudyn.drivetrain.files.model_file import load_model
>>> from pbmva_exudyn.drivetrain.solve.scenarios import nominal_drivetrain
>>> m = load_model("models/wind_turbine.toml")
>>> dt, _ = nominal_drivetrain(m.drivetrain, m.operating_point, m.controller)
>>> state = static_state(dt, "fast", m.operating_point.speed)
>>> round(state.drive_torques["motor"])  # 15 kNm through the ratio 25/120
3125
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..description import components as c
from .plant import resolve


@dataclass
class InitialState:
    """Angles [rad], speeds [rad/s] of every shaft and the static torque of each drive [Nm]."""

    angles: dict
    speeds: dict
    drive_torques: dict = field(default_factory=dict)


def static_state(drivetrain: c.Drivetrain, drive_shaft: str, speed: float, time: float = 0.0,
                 drive_angle: float = 0.0) -> InitialState:
    """Equilibrium angles, rigid-body speeds and drive torques at ``time``.

    Parameters
    ----------
    drivetrain : Drivetrain
        With its loads and drives.
    drive_shaft : str
        The shaft held by the drive (speed source or controller).
    speed : float
        Drive shaft speed [rad/s]; the others follow the gear ratios.
    time : float
        Time at which the load tables are read [s].
    drive_angle : float
        Angle at which the drive shaft is held [rad].

    Raises
    ------
    ValueError
        When a shaft is held by nothing stiff (a loose shaft has no static equilibrium).
    """
    shafts = drivetrain.shafts
    index = {s: i for i, s in enumerate(shafts)}
    n = len(shafts)
    load = np.zeros(n)
    for element in drivetrain.of_type(c.LoadTorque):
        load[index[element.shaft]] -= float(element.at(time))
    plant = resolve(drivetrain)
    meshes = plant.meshes
    angles = np.zeros(n)
    drive = index[drive_shaft]
    angles[drive] = drive_angle
    # the mesh stiffness depends on the driver's angle: two passes settle it
    for _ in range(2):
        stiffness = np.zeros((n, n))
        preload = np.zeros(n)
        for p in meshes:
            v = p.lever_vector(index, n)
            k = float(p.stiffness_at(p.mesh_position(dict(zip(shafts, angles)))))
            stiffness += k * np.outer(v, v)
            preload += k * p.backlash * v
        for s in drivetrain.of_type(c.ShaftSpring):
            v = np.zeros(n)
            v[index[s.shaft_a]], v[index[s.shaft_b]] = 1.0, -1.0
            stiffness += s.stiffness * np.outer(v, v)
        free = [i for i in range(n) if i != drive]
        rhs = (load + preload)[free] - stiffness[np.ix_(free, [drive])][:, 0] * drive_angle
        try:
            angles[free] = np.linalg.solve(stiffness[np.ix_(free, free)], rhs)
        except np.linalg.LinAlgError:
            raise ValueError(f"drivetrain {drivetrain.name!r}: a shaft is not held by any stiffness, "
                             "so it has no static equilibrium") from None
    _check_planet_flanks(drivetrain, meshes, dict(zip(shafts, angles)))
    reaction = stiffness[drive] @ angles - load[drive] - preload[drive]
    ratios = plant.speed_ratios(drive_shaft)
    state_angles = {s: float(angles[index[s]]) for s in shafts}
    speeds = {s: speed * ratios[s] for s in shafts}
    for tmd in drivetrain.of_type(c.TunedMassDamper):
        state_angles[tmd.name], speeds[tmd.name] = state_angles[tmd.shaft], speeds[tmd.shaft]
    drives = {d.name: float(reaction) for d in drivetrain.of_type(c.SpeedController, c.SpeedSource)
              if d.shaft == drive_shaft}
    return InitialState(state_angles, speeds, drives)


def _check_planet_flanks(drivetrain: c.Drivetrain, meshes, angles: dict):
    """A planet mesh whose static deflection is negative would lose contact: say which setting loads
    the other flanks instead of simulating teeth that pull."""
    for p in meshes:
        delta = float(p.deflection(angles)) if p.stage else 0.0
        # a rounding error of an unloaded stage is no lost contact
        if delta < -1e-12:
            stage = drivetrain[p.stage]
            other = "carrier" if stage.driving != "carrier" else stage.free_members[0]
            hint = (f"set driving = {other!r} (the member through which power enters)" if stage.fixed != "carrier"
                    else "reverse the drive speed or the loads (power enters through the driving member)")
            raise ValueError(f"PlanetaryStage {stage.name!r}: driving = {stage.driving!r}: the static contact force "
                             f"of {p.name} is {p.k_ave * delta:.6g} N < 0, the loads press the other flanks: {hint}")

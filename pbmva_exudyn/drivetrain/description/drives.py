"""Drives and loads of a drivetrain: speed profiles, ideal speed sources, PI speed-controlled
motors and load torques. Plain frozen dataclasses in SI units.

Example
-------
>>> ramp = SpeedProfile.ramp(104.72, 2.0)  # to 1000 rpm in 2 s
>>> float(ramp.speed(1.0)), round(float(ramp.angle(2.0)), 2)  # [rad/s], [rad]
(52.36, 104.72)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SpeedProfile:
    """Piecewise-linear speed against time, held constant after the last point.

    Parameters
    ----------
    times : tuple of float
        Increasing times [s], starting at 0.
    speeds : tuple of float
        Speeds at those times [rad/s].
    """

    times: tuple[float, ...]
    speeds: tuple[float, ...]

    def __post_init__(self):
        if len(self.times) != len(self.speeds) or len(self.times) < 1:
            raise ValueError("speed profile needs as many speeds as times, at least one")
        if self.times[0] != 0.0 or np.any(np.diff(self.times) <= 0):
            raise ValueError(f"speed profile times must start at 0 and increase, got {self.times}")

    @classmethod
    def constant(cls, speed: float) -> SpeedProfile:
        """A constant speed [rad/s]."""
        return cls((0.0,), (float(speed),))

    @classmethod
    def ramp(cls, end_speed: float, ramp_time: float, start_speed: float = 0.0) -> SpeedProfile:
        """A linear ramp from ``start_speed`` to ``end_speed`` [rad/s] in ``ramp_time`` [s]."""
        return cls((0.0, float(ramp_time)), (float(start_speed), float(end_speed)))

    def speed(self, t):
        """Speed at time ``t`` [rad/s]."""
        return np.interp(t, self.times, self.speeds)

    def angle(self, t):
        """Angle turned since t = 0 [rad] (exact integral of the piecewise-linear speed)."""
        t = np.asarray(t, dtype=float)
        times = np.asarray(self.times + (math.inf,))
        speeds = np.asarray(self.speeds + (self.speeds[-1],))
        total = np.zeros_like(t)
        for i in range(len(self.times)):
            t0, t1 = times[i], times[i + 1]
            tau = np.clip(t, t0, t1) - t0
            slope = 0.0 if math.isinf(t1) else (speeds[i + 1] - speeds[i]) / (t1 - t0)
            total = total + speeds[i] * tau + 0.5 * slope * tau**2
        return total

    @property
    def max_speed(self) -> float:
        """Highest speed of the profile [rad/s]."""
        return float(max(self.speeds))


@dataclass(frozen=True)
class SpeedSource:
    """Ideal speed source: the shaft angle follows the profile exactly (paper Fig. 4)."""

    name: str
    shaft: str
    profile: SpeedProfile


@dataclass(frozen=True)
class SpeedController:
    """PI speed-controlled motor-generator on a shaft (paper Fig. 7).

    Torque ``T = T0 + K_p (w_ref - w) + K_i int (w_ref - w) dt``. The gains come from a
    target closed-loop bandwidth on the inertia reflected to the shaft unless given:
    ``K_i = J w_c^2``, ``K_p = 2 zeta_c J w_c``. The drive has no torque limit in this model,
    so the integrator cannot wind up and no anti-windup is needed.

    Parameters
    ----------
    name, shaft : str
    profile : SpeedProfile
        Reference speed [rad/s].
    bandwidth : float
        Closed-loop bandwidth f_c [Hz]; keep it far below the mesh frequency (a stiff
        controller acts as a damper and hides the ripple).
    damping_ratio : float
        Closed-loop damping ratio [-].
    kp, ki : float, optional
        Explicit gains [Nms/rad], [Nm/rad]; override the bandwidth.
    """

    name: str
    shaft: str
    profile: SpeedProfile
    bandwidth: float = 2.0
    damping_ratio: float = 1.0
    kp: float | None = None
    ki: float | None = None

    def gains(self, reflected_inertia: float) -> tuple[float, float]:
        """``(K_p, K_i)`` for the inertia reflected to the shaft [kg m^2]."""
        w_c = 2.0 * math.pi * self.bandwidth
        kp = 2.0 * self.damping_ratio * reflected_inertia * w_c if self.kp is None else self.kp
        ki = reflected_inertia * w_c**2 if self.ki is None else self.ki
        return kp, ki

    def torque(self, t, theta, omega, gains, preload=0.0, angle0=0.0, reference=None):
        """Motor torque [Nm] at time ``t``, shaft angle ``theta`` [rad] and speed ``omega`` [rad/s].

        The integral of the speed error is the reference angle ``angle0 + int w_ref dt``
        minus the shaft angle, so the controller needs no state of its own. ``reference``
        is ``(angle(t), speed(t))`` of the profile; by default the profile's numpy methods
        (the builder passes symbolic ones).
        """
        angle, speed = reference or (self.profile.angle, self.profile.speed)
        kp, ki = gains
        return preload + ki * (angle0 + angle(t) - theta) + kp * (speed(t) - omega)


@dataclass(frozen=True)
class LoadTorque:
    """Load (reaction) torque opposing the rotation of a shaft.

    Parameters
    ----------
    name, shaft : str
    torque : float
        Constant torque [Nm], positive when it brakes the shaft.
    times, torques : tuple of float, optional
        A piecewise-linear torque against time [s], [Nm] that replaces the constant.
    """

    name: str
    shaft: str
    torque: float
    times: tuple[float, ...] = ()
    torques: tuple[float, ...] = ()

    def at(self, t):
        """Torque at time ``t`` [Nm]."""
        if not self.times:
            return np.full_like(np.asarray(t, dtype=float), self.torque)
        return np.interp(t, self.times, self.torques)

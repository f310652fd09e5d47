"""The PI speed controller: its gain formula, and how a controlled run-up follows the ramp.

The wind-turbine drivetrain is, for the controller, one inertia ``J`` (all inertia
reflected to the fast shaft: 1.0242 + 97.84 (25/120)^2 = 5.2708 kg m^2): the mesh mode
(348 Hz) is far above the loop. The motor torque is ``T = T0 + K_p e + K_i E`` with the
speed error ``e = w_ref - w``, the angle lag ``E = int e dt = theta_ref - theta`` and the
preload ``T0`` that balances the load at the start (the static reaction). With
``J w' = T - T0`` and ``w' = a - e'`` along a ramp of slope ``a``:

    ``J E'' + K_p E' + K_i E = J a``.

With the bandwidth gains ``K_p = 2 zeta_c J w_c``, ``K_i = J w_c^2`` and ``zeta_c = 1`` this is
``E'' + 2 w_c E' + w_c^2 E = a``: from rest ``E(t) = (a / w_c^2) (1 - (1 + w_c t) e^(-w_c t))``,
``e(t) = a t e^(-w_c t)``. So a PI loop follows the ramp with zero steady speed error and a
constant angle lag ``J a / K_i = a / w_c^2``; the integral term carries the torque ``J a``
of the acceleration (the load is in the preload). Without integral action (``K_i = 0``)
``J e' + K_p e = J a`` leaves a steady speed error ``J a / K_p = a / (2 zeta_c w_c)``. When
the ramp ends the acceleration steps back to 0: the response is the difference of two
such responses, ``t_ramp`` apart.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from pathlib import Path

import numpy as np
import pytest

from pbmva_exudyn.drivetrain.description import components as c
from pbmva_exudyn.drivetrain.files.model_file import load_model
from pbmva_exudyn.drivetrain.solve.scenarios import nominal_drivetrain, runup
from pbmva_exudyn.drivetrain.description.settings import RPM, ControllerSettings, RunupSettings

MODEL = load_model(Path(__file__).parent.parent / "models" / "wind_turbine.toml")
J_SYS = 1.0242 + 97.84 * (25 / 120) ** 2
"""Inertia reflected to the fast shaft, by hand from Table 2 [kg m^2]."""
RAMP = RunupSettings(end_speed=300 * RPM, ramp_time=0.5, hold_time=0.1)
TUNING = ControllerSettings(bandwidth=5.0, damping_ratio=1.0)
ACCELERATION = RAMP.end_speed / RAMP.ramp_time
"""Slope a of the speed reference [rad/s^2]."""
W_C = 2 * math.pi * TUNING.bandwidth
"""Closed-loop bandwidth w_c [rad/s]; the transient from rest has decayed to 1e-3 of its
peak after about 10 / w_c = 0.32 s."""
SETTLED = (0.35, RAMP.ramp_time)
"""Part of the ramp after the initial transient [s]."""
LAG_TOLERANCE = 2e-3
"""Angle lag against the analytic response, whole run [rad] (3 % of the steady lag); measured
5.5e-4 rad: the mesh ripple of the fast shaft (its speed swings by about 1 rad/s) and a slow
deviation of at most 3.5e-4 rad."""
SPEED_ERROR_TOLERANCE = 5e-3
"""Mean speed error over :data:`SETTLED` [rad/s] (0.05 rpm, 1.6e-4 of the end speed);
measured -8.0e-4 rad/s against an analytic 8.4e-5 rad/s."""
LAG_RTOL = 2e-3
"""Mean steady lag against ``a / w_c^2`` = 0.0637 rad [-]; measured -5.5e-5."""


def test_gains_from_the_bandwidth_by_hand():
    motor = c.SpeedController("motor", "fast", c.SpeedProfile.constant(100.0), bandwidth=2.0, damping_ratio=1.0)
    # K_p = 2 * 1 * 5.2707 * 4 pi = 132.467, K_i = 5.2707 * 16 pi^2 = 832.31
    assert motor.gains(5.2707) == (pytest.approx(132.467, abs=1e-3), pytest.approx(832.31, abs=1e-2))
    # 5 Hz, zeta_c 0.7, J 2: K_p = 2 * 0.7 * 2 * 10 pi = 87.965, K_i = 2 * 100 pi^2 = 1973.92
    motor = dataclasses.replace(motor, bandwidth=5.0, damping_ratio=0.7)
    assert motor.gains(2.0) == (pytest.approx(87.965, abs=1e-3), pytest.approx(1973.92, abs=1e-2))


def test_explicit_gains_override_the_bandwidth():
    motor = c.SpeedController("motor", "fast", c.SpeedProfile.constant(100.0), bandwidth=2.0)
    kp, ki = motor.gains(J_SYS)
    assert dataclasses.replace(motor, kp=100.0).gains(J_SYS) == (100.0, ki)
    assert dataclasses.replace(motor, ki=0.0).gains(J_SYS) == (kp, 0.0)
    assert dataclasses.replace(motor, kp=50.0, ki=7.0).gains(J_SYS) == (50.0, 7.0)


def test_the_scenario_tunes_on_the_inertia_reflected_to_the_drive_shaft():
    assert J_SYS == pytest.approx(5.2707, abs=1e-4)
    _, gains = nominal_drivetrain(MODEL.drivetrain, MODEL.operating_point, ControllerSettings(bandwidth=2.0))
    assert gains["kp_Nms_per_rad"] == pytest.approx(2 * J_SYS * 4 * math.pi, rel=1e-4)     # 132.5
    assert gains["ki_Nm_per_rad"] == pytest.approx(J_SYS * (4 * math.pi) ** 2, rel=1e-4)   # 832.3


@functools.lru_cache(maxsize=None)
def _runup(ki=None):
    """The controlled run-up of :data:`RAMP` with :data:`TUNING`, or with an explicit ``ki``."""
    return runup(MODEL.drivetrain, MODEL.operating_point, RAMP, controller=dataclasses.replace(TUNING, ki=ki))


def _lag(r):
    """Angle lag ``theta_ref - theta`` of the fast shaft [rad], the reference ramp by hand."""
    t, t_r = r.time, RAMP.ramp_time
    ramp_angle = np.where(t < t_r, 0.5 * ACCELERATION * t**2, 0.5 * ACCELERATION * t_r**2 + RAMP.end_speed * (t - t_r))
    angle = r.angles[MODEL.operating_point.drive_shaft]
    return angle[0] + ramp_angle - angle


def _analytic_lag(t):
    """``E(t)`` of the critically damped PI loop on a ramp of :data:`RAMP` [rad] (module docstring)."""
    def from_rest(tau):
        tau = np.maximum(tau, 0.0)
        return ACCELERATION / W_C**2 * (1.0 - (1.0 + W_C * tau) * np.exp(-W_C * tau))
    return from_rest(t) - from_rest(t - RAMP.ramp_time)


def _mean_speed_error(r, t0, t1):
    """Mean of ``w_ref - w`` over ``[t0, t1]`` [rad/s]: the change of the lag over the time.

    Averaging through the angle removes the mesh ripple of the speed.
    """
    lag = np.interp([t0, t1], r.time, _lag(r))
    return (lag[1] - lag[0]) / (t1 - t0)


def test_controlled_runup_follows_the_analytic_pi_response():
    r = _runup()
    assert r.settings["ki_Nm_per_rad"] == pytest.approx(J_SYS * W_C**2, rel=1e-4)
    assert np.max(np.abs(_lag(r) - _analytic_lag(r.time))) < LAG_TOLERANCE
    # after the initial transient: no speed error, and the constant lag J a / K_i = a / w_c^2
    assert abs(_mean_speed_error(r, *SETTLED)) < SPEED_ERROR_TOLERANCE
    settled = (r.time >= SETTLED[0]) & (r.time <= SETTLED[1])
    assert _lag(r)[settled].mean() == pytest.approx(ACCELERATION / W_C**2, rel=LAG_RTOL)


def test_without_integral_action_the_ramp_leaves_a_speed_error():
    """The mutant K_i = 0 (explicit ``ki=0.0``): the steady speed error is J a / K_p = a / (2 w_c)
    = 1.0 rad/s, 200 times the tracking tolerance, so the tracking test fails on it (measured
    0.9989 rad/s; its lag is 0.49 rad off the analytic PI response)."""
    error = _mean_speed_error(_runup(ki=0.0), *SETTLED)
    assert error == pytest.approx(ACCELERATION / (2 * W_C), rel=0.01)
    assert error > 100 * SPEED_ERROR_TOLERANCE

"""The EXUDYN simulator against the independent solve_ivp model (tests/scipy_reference.py).

Both implement the same equations (DESIGN-NOTES sec. 1-4); they share only the resolved
numbers of the mesh (base radii, teeth, contact ratio, K_ave) and the controller gains that
the exudyn run reports. The mesh damping is recomputed on the reference's side from the
damping ratio.

Sampling. The contact-force maximum sits right after the stiffness jump, so the p2p of a
sampled signal depends on where the samples fall in the mesh cycle (the reference's
docstring: -1.6 % at 10 us). The reference is therefore evaluated at the same mesh phases
as exudyn's output samples: for the nominal point that is exudyn's output times shifted by
the start offset (see :func:`_reference_nominal`), for the run-up exudyn's times themselves.
"""

from __future__ import annotations

import dataclasses
import functools
import os
import sys
from pathlib import Path

import numpy as np
import pytest

from pbmva_exudyn import components as c
from pbmva_exudyn.gear_pair import STIFFNESS_TRANSITION
from pbmva_exudyn.model_file import load_model
from pbmva_exudyn.scenarios import nominal, runup
from pbmva_exudyn.settings import RPM, RunupSettings, SolverSettings

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from scipy_reference import mesh_damping, simulate_nominal, simulate_runup  # noqa: E402

MODEL = load_model(Path(__file__).parent.parent / "models" / "wind_turbine.toml")
PLANT, OP, CTRL = MODEL.drivetrain, MODEL.operating_point, MODEL.controller
END_TIME = 0.3
# the reference docstring's table: LSODA rtol 1e-6 is within 0.01 % of DOP853 rtol 1e-11
REFERENCE = dict(method="LSODA", rtol=1e-6)
PBMVA = (c.MagneticSpring("n25", "fast", 1500.0, 25, 4.7), c.MagneticSpring("n50", "fast", 1000.0, 50, 4.2))
TMD = c.TunedMassDamper("tmd", "fast", 0.9378, 4.632e6, 992.0)


def _mesh_arguments(r):
    """Keyword arguments of the reference shared by both scenarios, from exudyn run ``r``."""
    dt, p = r.drivetrain, r.mesh
    j_a, j_b = dt.shaft_inertia(p.driver_shaft), dt.shaft_inertia(p.driven_shaft)
    zeta = next(m for m in dt.of_type(c.GearMesh) if m.name == p.name).damping_ratio
    return dict(rb_a=p.driver_radius, rb_b=p.driven_radius, z_a=p.driver_teeth, eps=p.contact_ratio,
                k_ave=p.k_ave, c_mesh=mesh_damping(zeta, p.k_ave, j_a, j_b, p.driver_radius, p.driven_radius),
                load_torque=r.settings["load_torque_Nm"]), j_a, j_b


def _reference_nominal(r, times):
    """The reference run of the exudyn nominal run ``r``, sampled at the mesh phases of ``times``.

    exudyn starts the fast shaft at 0 and the slow one at -delta0/rb_b; the reference starts
    the slow shaft at 0 and the fast one at +delta0/rb_a. Each controller holds the angle
    its shaft started from (relative to omega_ref t), and the equations are otherwise
    invariant under a shift of time, so the reference runs the same motion
    tau = delta0 / (rb_a omega_ref) earlier: F_ref(t - tau) = F_exudyn(t).
    """
    dt, p = r.drivetrain, r.mesh
    args, j_a, j_b = _mesh_arguments(r)
    speed = r.settings["speed_rpm"] * RPM
    tau = p.deflection(r.angles[p.driver_shaft][0], r.angles[p.driven_shaft][0]) / (p.driver_radius * speed)
    tmd = [(d.inertia, d.stiffness, d.damping) for d in dt.of_type(c.TunedMassDamper)]
    springs = [(s.amplitude, s.pole_pairs, s.phase) for s in dt.of_type(c.MagneticSpring)]
    return simulate_nominal(**args, J_a=j_a, J_b=j_b, omega_ref=speed, kp=r.settings["kp_Nms_per_rad"],
                            ki=r.settings["ki_Nm_per_rad"], springs=springs, tmd=tmd[0] if tmd else None,
                            t_end=times[-1], t_eval=times - tau, **REFERENCE)


@functools.lru_cache(maxsize=None)
def _nominal_case(step_multiple=1, absorber=None, op=OP, method="generalized_alpha"):
    """``(exudyn window force, reference force at the same mesh phases, exudyn run)``.

    ``step_multiple`` times the default step; ``absorber`` None, ``"pbmva"`` or ``"tmd"``;
    ``method`` the integrator (generalized-alpha, the default, or an explicit one).
    """
    plant = PLANT.replace(add={None: (), "pbmva": PBMVA, "tmd": (TMD,)}[absorber])
    step = None
    if step_multiple != 1:
        step = step_multiple * _nominal_case(1, absorber, op)[2].settings["step_s"]
    r = nominal(plant, op, CTRL, SolverSettings(step=step, method=method), end_time=END_TIME)
    k = r.in_window()
    return r.contact_force[r.mesh.name][k], _reference_nominal(r, r.time[k])["force"], r


def _p2p_error(case):
    f, f_ref, _ = case
    return np.ptp(f) / np.ptp(f_ref) - 1.0


JUMP_GUARD = 2e-3
"""Mesh cycles around each stiffness jump left out of pointwise comparisons: the force jumps
there, so a sample that the two solutions place 1e-3 cycle apart (their phase agreement)
can fall on different sides of it. It also covers the simulator's 1e-5-cycle ramps."""


def _away_from_jumps(r):
    """Window samples farther than :data:`JUMP_GUARD` from a stiffness jump."""
    p = r.mesh
    s = np.mod(p.driver_teeth * r.angles[p.driver_shaft][r.in_window()] / (2 * np.pi), 1.0)
    assert JUMP_GUARD > STIFFNESS_TRANSITION
    near = (np.abs(s - (p.contact_ratio - 1.0)) < JUMP_GUARD) | (s < JUMP_GUARD) | (s > 1.0 - JUMP_GUARD)
    return ~near


def _assert_agrees(case):
    """p2p within 2 %, and the whole waveform within 2 % of the p2p (pointwise at the same
    mesh phases away from the jumps: a wrong damping or phase can keep the p2p)."""
    f, f_ref, r = case
    assert abs(_p2p_error(case)) < 0.02
    keep = _away_from_jumps(r)
    assert keep.mean() > 0.98
    assert np.max(np.abs(f - f_ref)[keep]) < 0.02 * np.ptp(f_ref)


def test_nominal_point_agrees_with_reference():
    case = _nominal_case()
    _assert_agrees(case)
    f, _, r = case
    # The mean compares to the reference's time average (fine samples): exudyn's samples
    # average F exactly by its discrete momentum balance, while samples of the continuous
    # solution at a fixed phase of each mesh cycle are biased by the two stiffness jumps
    # per cycle (~0.15 % at 10 us).
    t0, t1 = r.window
    fine = _reference_nominal(r, np.arange(t0, t1, 1e-6))["force"]
    assert f.mean() == pytest.approx(fine.mean(), rel=1e-3)


def test_p2p_error_shrinks_with_the_step():
    """4, 2 and 1 times the default step (4e-5, 2e-5, 1e-5 s at the time of writing)."""
    errors = [abs(_p2p_error(_nominal_case(multiple))) for multiple in (4, 2, 1)]
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 0.01


@pytest.mark.parametrize("absorber", ["pbmva", "tmd"])
def test_absorbers_agree_with_reference(absorber):
    case = _nominal_case(absorber=absorber)
    _assert_agrees(case)
    # the absorber changes the ripple by far more than the tolerance, so a simulator that
    # dropped it would fail
    change = np.ptp(case[1]) / np.ptp(_nominal_case()[1]) - 1.0
    assert abs(change) > 0.1


def test_other_speed_and_load_agree_with_reference():
    op = dataclasses.replace(OP, speed=700 * RPM, load_torque=9e3)
    case = _nominal_case(op=op)
    _assert_agrees(case)


def test_runup_envelope_agrees_with_reference():
    """Ideal speed source, 0 to 1250 rpm in 1.5 s: max and min of F per 50 rpm bin.

    Both start at rest in static deflection with the driver at angle 0 and
    theta_slow(0) = -delta0/rb_b, so the same times are the same mesh phases.
    """
    settings = RunupSettings(end_speed=1250 * RPM, ramp_time=1.5)
    r = runup(PLANT, OP, settings)
    args, _, j_b = _mesh_arguments(r)
    ref = simulate_runup(**args, J_b=j_b, omega_end=settings.end_speed, t_ramp=settings.ramp_time,
                         t_end=r.time[-1], t_eval=r.time, **REFERENCE)
    assert r.speeds["fast"] == pytest.approx(ref["omega_a"], abs=1e-6 * settings.end_speed)
    f, f_ref = r.contact_force[r.mesh.name], ref["force"]
    rpm = r.speeds["fast"] / RPM
    edges = np.arange(100.0, 1250.0 + 1e-9, 50.0)
    worst = 0.0
    for lo, hi in zip(edges[:-1], edges[1:]):
        k = (rpm >= lo) & (rpm < hi)
        scale = f_ref[k].mean()
        worst = max(worst, abs(f[k].max() - f_ref[k].max()) / scale, abs(f[k].min() - f_ref[k].min()) / scale)
    assert worst < 0.02


def _continuous_p2p(r):
    """p2p of the reference sampled every 0.5 us over the window of run ``r``."""
    k = r.in_window()
    return np.ptp(_reference_nominal(r, np.arange(r.time[k][0], r.time[k][-1], 5e-7))["force"])


def test_p2p_with_the_switch_instants_approaches_the_continuous_peak():
    """metrics() adds the force at the ends of each stiffness ramp to the samples. With
    generalized-alpha, whose samples undershoot the peak after a jump, that p2p is within
    1.5 % of the reference sampled every 0.5 us, closer than the plain samples, and
    converges as the step shrinks."""
    errors = []
    for multiple in (2, 1):
        r = _nominal_case(multiple, method="generalized_alpha")[2]
        continuous = _continuous_p2p(r)
        m = r.metrics()
        errors.append(abs(m["contact_force_p2p_N"] / continuous - 1.0))
        assert errors[-1] < abs(m["contact_force_p2p_sampled_N"] / continuous - 1.0)
    assert errors[1] < errors[0]
    assert errors[1] < 0.015


@pytest.mark.parametrize("absorber", [None, "pbmva", "tmd"])
def test_default_integrator_reaches_one_percent_of_the_continuous_p2p(absorber):
    """The default (generalized-alpha, 280 steps a mesh-mode period) against the continuous
    peak-to-peak: within 1 %, and the explicit midpoint rule at the same step within 1 % too."""
    for method in ("generalized_alpha", "explicit_midpoint"):
        r = _nominal_case(absorber=absorber, method=method)[2]
        assert r.metrics()["contact_force_p2p_N"] == pytest.approx(_continuous_p2p(r), rel=0.01)

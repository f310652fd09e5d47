"""The EXUDYN simulator against the independent solve_ivp model (tests/scipy_model).

Both implement the same equations (DESIGN-NOTES sec. 1-4). They share no numbers: the
reference derives base radii, contact ratio, K_ave, blank inertias, the mesh damping and
the controller gains from the raw Table 2 data with its own hand formulas
(:func:`scipy_model.wind_turbine_params`), the package from its model file; the gains
the exudyn run reports must equal the reference's (only the controller's tuning, bandwidth
and damping ratio, is read from the model file). Every comparison runs in both readings
of the paper's mesh damping ratio (``damping_basis``): ``models/wind_turbine.toml`` (the
gear pair's m_eq, the default) and ``models/wind_turbine_shaft_damping.toml`` (all inertia
on the two shafts).

Sampling. The force jumps with the stiffness, and the simulator makes each jump a ramp a
couple of steps wide, so its samples near a jump are not the reference's. Peak-to-peak
values compare what the package reports (``metrics()``: the samples plus the forces on
both sides of each jump) with the reference sampled every 0.5 us; waveforms compare at the
same mesh phases outside the ramps: for the nominal point exudyn's output times shifted by
the start offset (see :func:`_reference_nominal`), for the run-up exudyn's times from
exudyn's start angle. Only that start alignment is read from the exudyn run.

Measured (PI 5 Hz, default step 2.87e-5 s: 100 steps a mesh-mode period), gear pair / shafts
damping: p2p -0.06 / +0.08 % (PBMVA -0.24 / -0.12 %, TMD +0.01 / +0.06 %); p2p at 4, 2, 1 times
the step -1.36, -0.29, -0.06 % / -1.01, -0.02, +0.08 %. The forces at the jumps come from the
states extrapolated from before each stiffness ramp (``MeshParameters.switch_forces``):
interpolated across the ramp, the shafts reading was -1.41 % at 2.05e-5 s.
"""

from __future__ import annotations

import dataclasses
import functools
import os
import sys
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pytest

from pbmva_exudyn.drivetrain.description import components as c
from pbmva_exudyn.drivetrain.files.model_file import load_model
from pbmva_exudyn.drivetrain.results.results import Result
from pbmva_exudyn.drivetrain.plant.statics import static_state
from pbmva_exudyn.drivetrain.solve.scenarios import nominal, runup
from pbmva_exudyn.drivetrain.description.settings import RPM, RunupSettings, SolverSettings

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from scipy_model import (  # noqa: E402
    runup_params,
    simulate_nominal,
    simulate_runup,
    stiffness_jump_times,
    wind_turbine_params,
)

MODEL_FILES = {"gear_pair": "wind_turbine.toml", "shafts": "wind_turbine_shaft_damping.toml"}
"""The model file of each damping reading."""
MODELS = {basis: load_model(Path(__file__).parent.parent / "models" / name) for basis, name in MODEL_FILES.items()}
BASES = tuple(MODEL_FILES)
END_TIME = 0.3
# tests/scipy_reference.py's table: LSODA rtol 1e-6 is within 0.01 % of DOP853 rtol 1e-11
REFERENCE = dict(method="LSODA", rtol=1e-6)
PBMVA = (c.MagneticSpring("n25", "fast", 1500.0, 25, 4.7), c.MagneticSpring("n50", "fast", 1000.0, 50, 4.2))
TMD = c.TunedMassDamper("tmd", "fast", 0.9378, 4.632e6, 992.0)
MEAN_TOLERANCE = 5e-4
"""Mean contact force against the reference's time average [-]."""
OTHER_POINT = (700.0, 9e3)
"""Speed [rpm] and load [N m] of the off-nominal comparison."""


def _reference_params(basis, absorber=None, point=None):
    """The reference's own parameters of a case: ``point`` (rpm, N m) or the nominal one.

    The controller tuning (bandwidth, damping ratio) is a setting of the model file, not a
    datum of the paper: it is handed to the reference, which derives the gains itself.
    """
    tuning = MODELS[basis].controller
    assert tuning.kp is None and tuning.ki is None, "the reference derives the gains from the bandwidth"
    tmd = (TMD.inertia, TMD.stiffness, TMD.damping) if absorber == "tmd" else None
    return wind_turbine_params(*(point or ()), damping_basis=basis, tmd=tmd, bandwidth_hz=tuning.bandwidth,
                               controller_damping=tuning.damping_ratio)


def _reference_nominal(r, params, absorber, times):
    """The reference run of the exudyn nominal run ``r``, sampled at the mesh phases of ``times``.

    exudyn starts the fast shaft at theta_0 (its periodic start, near 0); the reference starts
    in static equilibrium with the slow shaft at 0 and the fast one at +delta0/rb_a. Each
    controller holds the angle its shaft started from (relative to omega_ref t), and the
    steady motion is a function of the fast shaft's angle alone, so the reference runs the
    same motion tau = (delta0 / rb_a - theta_0) / omega_ref earlier: F_ref(t - tau) = F_exudyn(t).
    """
    p = r.mesh
    static = static_state(r.drivetrain, p.driver_shaft, params["omega_ref"])
    delta0 = p.deflection(static.angles[p.driver_shaft], static.angles[p.driven_shaft])
    tau = (delta0 / params["rb_a"] - r.initial.angles[p.driver_shaft]) / params["omega_ref"]
    springs = [(s.amplitude, s.pole_pairs, s.phase) for s in PBMVA] if absorber == "pbmva" else ()
    return simulate_nominal(**params, springs=springs, t_end=times[-1], t_eval=times - tau, **REFERENCE)


class Case(NamedTuple):
    """An exudyn nominal run and the reference's view of it."""

    force: np.ndarray
    """exudyn's contact force over the window [N]."""
    reference: np.ndarray
    """The reference's at the same mesh phases [N]."""
    continuous_p2p: float
    """The reference's p2p sampled every 0.5 us over the window [N]."""
    run: Result
    params: dict
    """The reference's parameters (:func:`_reference_params`)."""


@functools.lru_cache(maxsize=None)
def _nominal_case(basis, step_multiple=1, absorber=None, point=None, method="generalized_alpha") -> Case:
    """exudyn and the reference on one nominal case.

    ``basis`` the damping reading; ``step_multiple`` times the default step; ``absorber``
    None, ``"pbmva"`` or ``"tmd"``; ``point`` (rpm, N m) or the model's operating point;
    ``method`` the integrator (generalized-alpha, the default, or an explicit one).
    """
    model = MODELS[basis]
    plant = model.drivetrain.replace(add={None: (), "pbmva": PBMVA, "tmd": (TMD,)}[absorber])
    op = model.operating_point
    if point is not None:
        op = dataclasses.replace(op, speed=point[0] * RPM, load_torque=point[1])
    step = None
    if step_multiple != 1:
        step = step_multiple * _nominal_case(basis, 1, absorber, point).run.settings["step_s"]
    # the reference starts from static equilibrium: its transient is gone by END_TIME
    r = nominal(plant, op, model.controller, SolverSettings(step=step, method=method), end_time=END_TIME)
    params = _reference_params(basis, absorber, point)
    times = r.time[r.in_window()]
    fine = np.arange(times[0], times[-1], 5e-7)
    return Case(r.contact_force[r.mesh.name][r.in_window()], _reference_nominal(r, params, absorber, times)["force"],
                float(np.ptp(_reference_nominal(r, params, absorber, fine)["force"])), r, params)


def _p2p_error(case: Case, key: str = "contact_force_p2p_N") -> float:
    """exudyn's reported p2p (with the forces at the jumps; ``key`` of ``metrics()``) against the
    reference's continuous one [-]."""
    return case.run.metrics()[key] / case.continuous_p2p - 1.0


JUMP_GUARD = 2e-3
"""Mesh cycles beyond each simulated stiffness ramp left out of pointwise comparisons: the
force jumps there, so a sample that the two solutions place 1e-3 cycle apart (their phase
agreement) can fall on different sides of it."""


def _away_from_jumps(fast_angle, params, transition):
    """Samples outside the simulator's ramps (``transition`` wide [mesh cycles], centred on the
    reference's jumps) and farther than :data:`JUMP_GUARD` from them; the reference's mesh numbers."""
    s = np.mod(params["z_a"] * fast_angle / (2 * np.pi), 1.0)
    guard = 0.5 * transition + JUMP_GUARD
    near = (np.abs(s - (params["eps"] - 1.0)) < guard) | (s < guard) | (s > 1.0 - guard)
    return ~near


def _assert_agrees(case: Case):
    """The reference's own controller gains; p2p within 2 %, and the waveform within 1 % of
    the p2p (pointwise at the same mesh phases away from the jumps: a wrong damping or
    phase can keep the p2p). Measured: see the module docstring."""
    r, params = case.run, case.params
    assert r.settings["kp_Nms_per_rad"] == pytest.approx(params["kp"], rel=1e-9)
    assert r.settings["ki_Nm_per_rad"] == pytest.approx(params["ki"], rel=1e-9)
    assert abs(_p2p_error(case)) < 0.02
    keep = _away_from_jumps(r.angles[r.mesh.driver_shaft][r.in_window()], params, r.mesh.transition)
    assert keep.mean() > 0.9
    assert np.max(np.abs(case.force - case.reference)[keep]) < 0.01 * np.ptp(case.reference)


@pytest.mark.parametrize("basis", BASES)
def test_nominal_point_agrees_with_reference(basis):
    case = _nominal_case(basis)
    _assert_agrees(case)
    r, params = case.run, case.params
    # the model file runs the reference's operating point (Table 2)
    assert r.settings["speed_rpm"] * RPM == pytest.approx(params["omega_ref"], rel=1e-12)
    assert r.settings["load_torque_Nm"] == pytest.approx(params["load_torque"], rel=1e-12)
    # The mean compares to the reference's time average (fine samples): exudyn's samples
    # average F exactly by its discrete momentum balance, while samples of the continuous
    # solution at a fixed phase of each mesh cycle are biased by the two stiffness jumps
    # per cycle.
    t0, t1 = r.window
    fine = _reference_nominal(r, params, None, np.arange(t0, t1, 1e-6))["force"]
    assert case.force.mean() == pytest.approx(fine.mean(), rel=MEAN_TOLERANCE)




@pytest.mark.parametrize("basis", BASES)
def test_p2p_error_shrinks_with_the_step(basis):
    """4, 2 and 1 times the default step: the reported p2p converges to the continuous one
    (at 2 and 1 times it within 0.3 %, where the error may change sign) and is within 0.5 % at
    the default step."""
    errors = [abs(_p2p_error(_nominal_case(basis, multiple))) for multiple in (4, 2, 1)]
    assert errors[0] > max(errors[1], errors[2])
    assert errors[1] < 0.003 and errors[2] < 0.005


@pytest.mark.parametrize("basis", BASES)
def test_forces_at_the_jumps_bring_the_p2p_closer_than_the_samples(basis):
    """metrics() adds the force on both sides of each stiffness jump to the samples, whose
    extremes the simulated ramps cut."""
    for multiple in (2, 1):
        case = _nominal_case(basis, multiple)
        assert abs(_p2p_error(case)) < abs(_p2p_error(case, "contact_force_p2p_sampled_N"))


@pytest.mark.parametrize("basis", BASES)
@pytest.mark.parametrize("absorber", ["pbmva", "tmd"])
def test_absorbers_agree_with_reference(basis, absorber):
    case = _nominal_case(basis, absorber=absorber)
    _assert_agrees(case)
    # the absorber changes the waveform by far more than the 1 % tolerance (measured: 19 % of
    # the p2p for the TMD with the shafts damping, 56-104 % otherwise), so a simulator that
    # dropped it would fail
    r = case.run
    bare = _reference_nominal(r, _reference_params(basis), None, r.time[r.in_window()])["force"]
    assert np.max(np.abs(case.reference - bare)) > 0.1 * np.ptp(case.reference)


@pytest.mark.parametrize("basis", BASES)
def test_other_speed_and_load_agree_with_reference(basis):
    _assert_agrees(_nominal_case(basis, point=OTHER_POINT))


@pytest.mark.parametrize("basis", BASES)
def test_runup_envelope_agrees_with_reference(basis):
    """Ideal speed source, 0 to 1250 rpm in 1.5 s: max and min of F per 50 rpm bin within 2 %
    of the bin's mean force, and the waveform within 2 % of each 200 rpm bin's p2p away
    from the jumps. Both start at rest in static deflection from exudyn's start angle of
    the fast shaft, so the same times are the same mesh phases. The extremes sit at the
    jumps: exudyn's include its forces on both sides of each jump, the reference's its
    values just before and after the instants it crosses them."""
    model = MODELS[basis]
    settings = RunupSettings(end_speed=1250 * RPM, ramp_time=1.5)
    r = runup(model.drivetrain, model.operating_point, settings)
    params = _reference_params(basis)
    drive = dict(omega_end=settings.end_speed, t_ramp=settings.ramp_time, t_end=r.time[-1],
                 theta_a0=r.angles["fast"][0])
    jumps = stiffness_jump_times(z_a=params["z_a"], eps=params["eps"], **drive)
    times = np.concatenate([r.time, jumps - 1e-9, jumps + 1e-9])
    order = np.argsort(times)
    ref = simulate_runup(**runup_params(params), **drive, t_eval=times[order], **REFERENCE)
    # back to the order of ``times``: exudyn's samples first
    f_ref, w_ref = (ref[key][np.argsort(order)] for key in ("force", "omega_a"))
    rpm_ref = w_ref / RPM
    assert r.speeds["fast"] == pytest.approx(w_ref[:r.time.size], abs=1e-6 * settings.end_speed)
    f, q, w = r.contact_force[r.mesh.name], r.angles, r.speeds
    rpm = w["fast"] / RPM
    worst = 0.0
    for lo in np.arange(100.0, 1250.0, 50.0):
        k, k_ref = ((x >= lo) & (x < lo + 50.0) for x in (rpm, rpm_ref))
        jumps = r.mesh.switch_forces(r.time[k], q["fast"][k], q["slow"][k], w["fast"][k], w["slow"][k])
        ours = np.concatenate([f[k], jumps])
        theirs = f_ref[k_ref]
        worst = max(worst, max(abs(ours.max() - theirs.max()), abs(ours.min() - theirs.min())) / theirs.mean())
    assert worst < 0.02
    keep = _away_from_jumps(q["fast"], params, r.mesh.transition)
    sampled = f_ref[:r.time.size]
    for lo in np.arange(100.0, 1250.0, 200.0):
        k = (rpm >= lo) & (rpm < lo + 200.0)
        assert np.max(np.abs(f - sampled)[k & keep]) < 0.02 * np.ptp(sampled[k])


@pytest.mark.parametrize("basis,absorber", [
    ("gear_pair", None), ("gear_pair", "pbmva"), ("gear_pair", "tmd"), ("shafts", None),
    ("shafts", "pbmva"), ("shafts", "tmd")])
def test_default_integrator_reaches_one_percent_of_the_continuous_p2p(basis, absorber):
    """The default (generalized-alpha) against the continuous peak-to-peak: within 1 %, and
    the explicit midpoint rule at the same step within 1 % too."""
    for method in ("generalized_alpha", "explicit_midpoint"):
        assert abs(_p2p_error(_nominal_case(basis, absorber=absorber, method=method))) < 0.01

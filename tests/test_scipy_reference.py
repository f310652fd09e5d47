"""Checks of the independent scipy reference model (tests/scipy_model).

The hand formulas are pinned to numbers checked by hand (DESIGN-NOTES sec. 1-4), and the
package's resolved mesh numbers must equal them, so a wrong tooth count, module or
convention in the package fails here. Each simulation test checks a physical property that
a wrong equation would break (frequency of the mesh mode, damping ratio, static deflection,
momentum and power balance, tooth separation), not just the code's own arithmetic.
"""

from __future__ import annotations

import dataclasses
import math
import os
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from pbmva_exudyn.drivetrain.description import components as c
from pbmva_exudyn.drivetrain.plant.mesh_resolution import resolve_meshes
from pbmva_exudyn.gears.iso6336 import theoretical_single_stiffness as package_single_stiffness
from pbmva_exudyn.drivetrain.files.model_file import load_model

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from scipy_model import (  # noqa: E402
    equivalent_mass,
    gear_pair_params,
    mesh_damping,
    runup_params,
    simulate_nominal,
    simulate_runup,
    stiffness_factor,
    wind_turbine_params,
)
from scipy_model import gear_formulas as g  # noqa: E402

WT = wind_turbine_params()                 # wind-turbine nominal case, 1000 rpm, 15 kNm
# zeta 0.707 on the whole drivetrain's mesh mode: six times the default damping, so the
# transient after each stiffness jump dies out within a few ms (tests of steady behaviour)
WT_SHAFTS = wind_turbine_params(damping_basis="shafts")
M_EQ = equivalent_mass(WT["J_a"], WT["J_b"], WT["rb_a"], WT["rb_b"])
F0 = WT["load_torque"] / WT["rb_b"]
T_REV = 2.0 * math.pi / WT["omega_ref"]    # one fast-shaft revolution at 1000 rpm
WIN = (0.18, 0.18 + 2 * T_REV)             # two whole revolutions after the transient
DT = 1e-6
MODELS = Path(__file__).parent.parent / "models"
REFERENCE_PAIR = gear_pair_params(teeth=(50, 50), module=3e-3, face_width=0.020, zeta=0.08, load_torque=100.0,
                                  speed_rpm=1000.0)
"""Table 2, left column (no inertia besides the blanks, so both damping bases agree)."""


def window(r, t0, t1):
    return (r["t"] >= t0 - 1e-12) & (r["t"] <= t1 + 1e-12)


@pytest.fixture(scope="module")
def nominal():
    return simulate_nominal(**WT, t_end=0.3, t_eval=np.linspace(0.0, 0.3, 300001))


# ---------------------------------------------------------------------------------------
# hand formulas: pinned to the numbers of DESIGN-NOTES sec. 1-4, and the package must agree
# ---------------------------------------------------------------------------------------
def test_reference_pair_gives_the_papers_stiffness_and_contact_ratio():
    assert REFERENCE_PAIR["eps"] == pytest.approx(1.7547, abs=5e-5)
    assert REFERENCE_PAIR["k_ave"] / g.N_PER_UM == pytest.approx(451.47, abs=5e-3)      # N/um
    assert g.theoretical_single_stiffness(50, 50) == pytest.approx(18.0185, abs=5e-5)    # N/(mm um)
    assert g.blank_inertia(50, 3e-3, 0.020) == pytest.approx(7.7e-3, rel=1e-2)          # Table 2 rounds


def test_wind_turbine_hand_numbers():
    assert WT["eps"] == pytest.approx(1.7415, abs=5e-5)
    assert WT["rb_a"] == pytest.approx(0.1 * math.cos(math.radians(20)), rel=1e-12)
    blanks = g.blank_inertia(120, 8e-3, 0.020), g.blank_inertia(25, 8e-3, 0.020)
    assert blanks == (pytest.approx(12.84, abs=5e-3), pytest.approx(0.0242, abs=5e-5))
    assert (WT["J_a"], WT["J_b"]) == (pytest.approx(1.0242, abs=5e-5), pytest.approx(97.84, abs=5e-3))
    # m_eq of the two blanks (default damping basis) and of the two whole shafts
    assert equivalent_mass(blanks[1], blanks[0], WT["rb_a"], WT["rb_b"]) == pytest.approx(2.6255, abs=5e-5)
    assert M_EQ == pytest.approx(93.45, abs=5e-3)
    assert WT["c_mesh"] == pytest.approx(48485, abs=0.5)
    assert WT_SHAFTS["c_mesh"] == pytest.approx(289257, abs=0.5)
    assert WT["c_mesh"] / (2 * math.sqrt(WT["k_ave"] * M_EQ)) == pytest.approx(0.1185, abs=5e-5)
    # PI gains, 2 Hz, zeta_c 1, on J_sys = 1.0242 + 97.84 (25/120)^2 = 5.2708 kg m^2
    assert (WT["kp"], WT["ki"]) == (pytest.approx(132.47, abs=5e-3), pytest.approx(832.33, abs=5e-3))


@settings(max_examples=50, deadline=None)
@given(z1=st.integers(12, 150), extra=st.integers(1, 100), x1=st.floats(-0.5, 0.8), x2=st.floats(-0.5, 0.8))
def test_single_stiffness_with_profile_shift_agrees_with_the_package(z1, extra, x1, x2):
    # extra >= 1: with equal teeth, which gear is the pinion (and keeps x1) is a naming choice
    mine = g.theoretical_single_stiffness(z1, z1 + extra, x1, x2)
    assert package_single_stiffness(z1, z1 + extra, x1, x2) == pytest.approx(mine, rel=1e-12)
    assert package_single_stiffness(z1 + extra, z1, x2, x1) == pytest.approx(mine, rel=1e-12)


PACKAGE_CASES = {"wind_turbine": WT, "wind_turbine_shaft_damping": WT_SHAFTS, "reference_gear_pair": REFERENCE_PAIR}
RESOLVED = {"k_ave": "k_ave", "contact_ratio": "eps", "driver_radius": "rb_a", "driven_radius": "rb_b",
            "damping": "c_mesh", "driver_teeth": "z_a"}
"""``MeshParameters`` attribute of the package -> key of the reference's parameters."""


def _worst_mismatch(drivetrain, params):
    """Largest relative difference between the package's resolved mesh and the reference's numbers."""
    mesh = resolve_meshes(drivetrain)[0]
    return max(abs(getattr(mesh, name) / params[key] - 1.0) for name, key in RESOLVED.items())


@pytest.mark.parametrize("model", PACKAGE_CASES)
def test_package_resolves_the_hand_numbers(model):
    assert _worst_mismatch(load_model(MODELS / f"{model}.toml").drivetrain, PACKAGE_CASES[model]) < 1e-9


def test_a_wrong_tooth_count_in_the_package_fails_the_comparison():
    dt = load_model(MODELS / "wind_turbine.toml").drivetrain
    gears = [dataclasses.replace(e, geometry=dataclasses.replace(e.geometry, teeth=26)) if e.name == "pinion" else e
             for e in dt.of_type(c.Gear)]
    assert _worst_mismatch(dt.replace(add=gears, remove_types=(c.Gear,)), WT) > 1e-3


# ---------------------------------------------------------------------------------------
# stiffness function
# ---------------------------------------------------------------------------------------
@settings(max_examples=25, deadline=None)
@given(eps=st.floats(1.05, 1.95))
def test_stiffness_mean_is_one_and_jumps_where_pairs_change(eps):
    s = (np.arange(200000) + 0.5) / 200000
    kn = stiffness_factor(s, eps)
    assert abs(kn.mean() - 1.0) < 1e-5     # grid error at the jumps ~ 1e-6
    # one pair leaves at s = eps - 1: drop by k1(1) = 0.55/(0.85 eps); a pair enters at s = 0
    jump = 0.55 / (0.85 * eps)
    e = 1e-9
    assert stiffness_factor(eps - 1 - e, eps) - stiffness_factor(eps - 1 + e, eps) == pytest.approx(jump, rel=1e-6)
    assert stiffness_factor(0.0, eps) - stiffness_factor(1 - e, eps) == pytest.approx(jump, rel=1e-6)
    assert stiffness_factor(3.25, eps) == stiffness_factor(0.25, eps)


# ---------------------------------------------------------------------------------------
# free vibration of the mesh mode
# ---------------------------------------------------------------------------------------
def _free_vibration(zeta, t_end=0.05):
    p = dict(WT, kp=0.0, ki=0.0)
    p["c_mesh"] = mesh_damping(zeta, p["k_ave"], p["J_a"], p["J_b"], p["rb_a"], p["rb_b"])
    d_static = F0 / p["k_ave"]
    r = simulate_nominal(**p, t_end=t_end, t_eval=np.arange(0.0, t_end, 1e-6), constant_stiffness=True,
                         delta_offset=0.3 * d_static, rtol=1e-8)
    return r, r["delta"] - d_static, d_static


def test_free_vibration_frequency_of_mesh_mode():
    r, x, d_static = _free_vibration(zeta=0.0)
    t = r["t"]
    up = np.nonzero((x[:-1] < 0) & (x[1:] >= 0))[0]
    tc = t[up] - x[up] * (t[up + 1] - t[up]) / (x[up + 1] - x[up])      # linear interpolation
    f_meas = (len(tc) - 1) / (tc[-1] - tc[0])
    f_theory = math.sqrt(WT["k_ave"] / M_EQ) / (2 * math.pi)
    assert len(tc) > 10
    assert f_meas == pytest.approx(f_theory, rel=5e-3)
    # undamped: oscillates about the static deflection with the initial amplitude
    assert x.max() == pytest.approx(0.3 * d_static, rel=1e-3)
    assert x.min() == pytest.approx(-0.3 * d_static, rel=1e-3)
    assert np.all(r["force"] > 0)


def test_mesh_damping_gives_the_requested_damping_ratio():
    zeta = 0.05
    r, x, _ = _free_vibration(zeta=zeta, t_end=0.02)
    i = np.nonzero((x[1:-1] > x[:-2]) & (x[1:-1] >= x[2:]))[0] + 1         # maxima
    i = i[x[i] > 0][:5]
    lam = np.log(x[i[:-1]] / x[i[1:]]).mean()                            # log decrement
    assert lam / math.sqrt(4 * math.pi**2 + lam**2) == pytest.approx(zeta, rel=0.02)


# ---------------------------------------------------------------------------------------
# static deflection and mean force
# ---------------------------------------------------------------------------------------
def test_static_deflection_at_rest_and_quasi_static_runup():
    """At rest the deflection is F0/K_m; during a very slow ramp it follows F/K_m(s)."""
    w_end, t_ramp = 1.0, 2.0            # 1 rad/s: mesh frequency <= 4 Hz << mesh mode
    kw = dict(runup_params(WT_SHAFTS), omega_end=w_end, t_ramp=t_ramp, t_end=t_ramp)
    r = simulate_runup(**kw, t_eval=np.arange(0.0, t_ramp, 1e-4))
    kn0 = stiffness_factor(0.0, WT["eps"])
    assert r["delta"][0] == pytest.approx(F0 / (WT["k_ave"] * kn0), rel=1e-12)
    assert r["theta_b"][0] == pytest.approx(-F0 / (WT["k_ave"] * kn0) / WT["rb_b"], rel=1e-12)
    assert r["omega_b"][0] == 0.0
    # quasi-static: force carries the load plus the inertia of the slowly accelerated shaft b
    alpha_b = w_end / t_ramp * WT["rb_a"] / WT["rb_b"]
    F_qs = (WT["load_torque"] + WT["J_b"] * alpha_b) / WT["rb_b"]
    # away from the stiffness jumps (their transients decay within ~10 ms with this damping)
    cyc = WT["z_a"] * r["theta_a"] / (2 * math.pi)
    th_jumps = np.concatenate([np.arange(0, 5) + 0.0, np.arange(0, 5) + WT["eps"] - 1.0]) * 2 * math.pi / WT["z_a"]
    t_jumps = np.sqrt(2 * th_jumps / (w_end / t_ramp))
    far = np.all(np.abs(r["t"][:, None] - t_jumps[None, :] - 0.02) > 0.02, axis=1) & (r["t"] > 0.05)
    assert far.sum() > 5000
    K = WT["k_ave"] * stiffness_factor(cyc, WT["eps"])
    np.testing.assert_allclose(r["force"][far], F_qs, rtol=2e-4)
    np.testing.assert_allclose(r["delta"][far] * K[far], F_qs, rtol=2e-3)    # delta = F/K_m
    # constant stiffness: the static deflection is F0/K_ave
    rc = simulate_runup(**dict(kw, t_end=0.01), constant_stiffness=True)
    assert rc["delta"][0] == pytest.approx(F0 / WT["k_ave"], rel=1e-12)


def test_nominal_mean_force_equals_load_over_whole_revolutions(nominal):
    m = window(nominal, *WIN)
    F = nominal["force"][m]
    assert F.mean() == pytest.approx(F0, rel=1e-3)
    # sanity: the mesh ripple is large (order of 26 kN at 1000 rpm) and the controller holds speed
    assert 15e3 < F.max() - F.min() < 40e3
    assert np.abs(nominal["omega_a"][m] - WT["omega_ref"]).max() < 1e-2 * WT["omega_ref"]
    # starts from the static equilibrium of the project's convention
    d0 = F0 / (WT["k_ave"] * stiffness_factor(0.0, WT["eps"]))
    assert nominal["theta_b"][0] == 0.0 and nominal["delta"][0] == pytest.approx(d0, rel=1e-12)
    assert nominal["theta_a"][0] == pytest.approx(d0 / WT["rb_a"], rel=1e-12)
    assert nominal["omega_b"][0] == pytest.approx(WT["omega_ref"] * WT["rb_a"] / WT["rb_b"], rel=1e-12)
    assert nominal["force"][0] == pytest.approx(F0, rel=1e-2)   # s(0) = z theta_a(0)/2pi = 0.003
    for k in ("t", "theta_a", "theta_b", "omega_a", "omega_b", "force", "motor_torque", "absorber_torque"):
        assert nominal[k].shape == nominal["t"].shape
    assert nominal["nfev"] > 0 and nominal["solve_time_s"] > 0


def test_nominal_force_is_periodic_with_the_mesh_period(nominal):
    """In quasi-steady state the force repeats every mesh cycle of the driver, 2 pi/(z_a w)."""
    n = round(2 * math.pi / (WT["z_a"] * WT["omega_ref"]) / DT)         # 2400 samples
    assert abs(n * DT - 2 * math.pi / (WT["z_a"] * WT["omega_ref"])) < 1e-12
    F = nominal["force"][window(nominal, *WIN)]
    assert np.abs(F[n:] - F[:-n]).mean() < 1e-3 * (F.max() - F.min())


def test_runup_mean_force_after_ramp():
    w_end = 600 * 2 * math.pi / 60
    r = simulate_runup(**runup_params(WT), omega_end=w_end, t_ramp=0.2, t_end=0.3, t_eval=np.arange(0.0, 0.3, 1e-6))
    assert np.all(np.diff(r["t"]) > 0)
    np.testing.assert_allclose(np.diff(r["omega_a"])[r["t"][1:] < 0.2].mean() / 1e-6, w_end / 0.2, rtol=1e-6)
    t_mesh = 2 * math.pi / (WT["z_a"] * w_end)
    n = int((0.3 - 0.25) / t_mesh)
    m = (r["t"] >= 0.25) & (r["t"] < 0.25 + n * t_mesh)
    assert r["force"][m].mean() == pytest.approx(F0, rel=1e-3)


# ---------------------------------------------------------------------------------------
# power balance
# ---------------------------------------------------------------------------------------
def _power_balance(r, p, t0, t1, tmd=None):
    """Energy terms over [t0, t1] (all in J).

    The model's stiffness depends on the mesh angle but the mesh force acts only along the
    deflection, so the stiffness modulation itself does work on the spring:
    ``F d(delta)/dt = dU/dt - 1/2 delta^2 dK_m/dt + c (d delta/dt)^2`` with
    ``U = K_m delta^2 / 2``.  Hence (in contact)
    ``W_motor + W_springs - W_load - dKE - dU - dE_tmd + W_param = W_diss (+ W_diss_tmd)``,
    ``W_param = int 1/2 delta^2 dK_m`` (a Stieltjes sum: it includes the stiffness jumps).
    """
    m = window(r, t0, t1)
    t = r["t"][m]
    g = lambda k: r[k][m]  # noqa: E731
    wa, wb, d, vd, K, F = (g(k) for k in ("omega_a", "omega_b", "delta", "delta_dot", "stiffness", "force"))
    assert F.min() > 0                         # in contact throughout
    np.testing.assert_allclose(vd, p["rb_a"] * wa - p["rb_b"] * wb, rtol=0, atol=1e-9)
    W_motor = np.trapezoid(g("motor_torque") * wa, t)
    W_spr = np.trapezoid(g("spring_torque") * wa, t)
    W_load = np.trapezoid(p["load_torque"] * wb, t)
    dKE = 0.5 * p["J_a"] * (wa[-1] ** 2 - wa[0] ** 2) + 0.5 * p["J_b"] * (wb[-1] ** 2 - wb[0] ** 2)
    dU = 0.5 * (K[-1] * d[-1] ** 2 - K[0] * d[0] ** 2)
    d2 = d * d
    W_param = np.sum(0.25 * (d2[1:] + d2[:-1]) * np.diff(K))
    W_diss = np.trapezoid(p["c_mesh"] * vd * vd, t)
    lhs = W_motor + W_spr - W_load - dKE - dU + W_param
    if tmd is not None:
        J_t, K_t, c_t = tmd
        wt = g("omega_t")
        psi, psid = g("theta_t") - g("theta_a"), wt - wa
        lhs -= 0.5 * J_t * (wt[-1] ** 2 - wt[0] ** 2) + 0.5 * K_t * (psi[-1] ** 2 - psi[0] ** 2)
        W_diss += np.trapezoid(c_t * psid * psid, t)
    return dict(lhs=lhs, W_diss=W_diss, W_motor=W_motor, W_load=W_load, W_param=W_param, T=t[-1] - t[0])


def test_power_balance_nominal(nominal):
    e = _power_balance(nominal, WT, *WIN)
    # dissipation is only ~1e-4 of the throughput: check the balance against the dissipation itself
    assert e["W_diss"] > 1e-5 * e["W_motor"]
    assert e["lhs"] == pytest.approx(e["W_diss"], rel=1e-2)
    # the literal balance mean(T_m w_a) = mean(T_L w_b) + mean(c v^2) holds to 1 % of the power...
    P = lambda k: e[k] / e["T"]  # noqa: E731
    assert P("W_motor") == pytest.approx(P("W_load") + P("W_diss"), rel=1e-2)
    # ...but not to 1 % of the dissipation: the stiffness modulation supplies about as much energy
    assert abs(e["W_param"]) > 0.1 * e["W_diss"]


def test_power_balance_with_tmd_and_magnetic_springs():
    tmd = (0.9378, 4.638e6, 990.0)
    springs = [(1000.0, 25, 0.5), (300.0, 50, 1.0)]
    r = simulate_nominal(**wind_turbine_params(tmd=tmd), t_end=0.3, t_eval=np.arange(WIN[0] - 1e-3, 0.3 - DT / 2, DT),
                         springs=springs)
    e = _power_balance(r, WT, *WIN, tmd=tmd)
    assert e["lhs"] == pytest.approx(e["W_diss"], rel=1e-2)
    # the outputs carry the absorber torques
    th = r["theta_a"]
    T_spr = sum(A * np.sin(n * th + ph) for A, n, ph in springs)
    np.testing.assert_allclose(r["spring_torque"], T_spr, rtol=0, atol=1e-9)
    T_tmd = tmd[1] * (r["theta_t"] - th) + tmd[2] * (r["omega_t"] - r["omega_a"])
    np.testing.assert_allclose(r["absorber_torque"], T_spr + T_tmd, rtol=0, atol=1e-6 * np.abs(T_tmd).max())


# ---------------------------------------------------------------------------------------
# tooth separation
# ---------------------------------------------------------------------------------------
def test_light_load_homogeneity_and_separation(nominal):
    """Without a load-independent excitation the model is (to the mesh-phase shift) linear in
    the load: the force ripple scales with the load and light load alone does NOT separate
    the teeth.  A magnetic spring sized for the nominal load (order 25, 1 kNm) is such an
    excitation: at 500 Nm near the mesh resonance (835 rpm) the teeth separate (F == 0) for
    part of every revolution, while at the nominal load they stay in contact. With the heavy
    damping of ``WT_SHAFTS``: with the default one the teeth are apart ~85 % of the time and
    the motion does not settle into a periodic one (the mean force over two revolutions
    still wanders by 1-4 % after 1 s)."""
    w = 835 * 2 * math.pi / 60
    t_rev = 2 * math.pi / w
    win = (0.15, 0.15 + 2 * t_rev)
    te = np.arange(win[0] - 1e-3, win[1] + 1e-3, DT)
    light = dict(WT_SHAFTS, omega_ref=w, load_torque=500.0)
    ratios = []
    for p in (dict(WT_SHAFTS, omega_ref=w), light):
        r = simulate_nominal(**p, t_end=win[1] + 1e-3, t_eval=te)
        F = r["force"][window(r, *win)]
        assert F.min() > 0
        ratios.append((F.max() - F.min()) / F.mean())
    assert ratios[1] == pytest.approx(ratios[0], rel=1e-2)

    spring = [(1000.0, 25, 0.0)]
    r = simulate_nominal(**light, t_end=win[1] + 1e-3, t_eval=te, springs=spring)
    m = window(r, *win)
    F = r["force"][m]
    frac = np.mean(F == 0.0)
    assert 0.05 < frac < 0.95
    assert r["delta"][m].min() < 0                 # a real gap opens
    # momentum of shaft b: the mean force still carries the load over whole revolutions
    assert F.mean() == pytest.approx(500.0 / WT["rb_b"], rel=1e-2)
    # nominal load with the same spring, and the nominal case without it: always in contact
    rn = simulate_nominal(**dict(WT_SHAFTS, omega_ref=w), t_end=win[1] + 1e-3, t_eval=te, springs=spring)
    assert rn["force"][window(rn, *win)].min() > 0
    assert nominal["force"][window(nominal, *WIN)].min() > 0


# ---------------------------------------------------------------------------------------
# the tolerances documented in the docstring of tests/scipy_reference.py
# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("method,rtol", [("RK45", 5e-5), ("DOP853", 1e-4), ("LSODA", 1e-3), ("LSODA", 1e-4)])
def test_documented_tolerances_reach_one_percent_on_p2p(nominal, method, rtol):
    te = nominal["t"][window(nominal, *WIN)]
    ref = nominal["force"][window(nominal, *WIN)]
    r = simulate_nominal(**WT, t_end=0.3, t_eval=te, method=method, rtol=rtol)
    p2p = r["force"].max() - r["force"].min()
    assert p2p == pytest.approx(ref.max() - ref.min(), rel=1e-2)
    assert r["force"].mean() == pytest.approx(F0, rel=1e-3)


def test_backlash_shifts_the_static_deflection_only():
    b = 2e-5
    p = dict(WT, kp=0.0, ki=0.0)
    r = simulate_nominal(**p, t_end=0.01, t_eval=np.linspace(0, 0.01, 101), constant_stiffness=True, backlash=b)
    np.testing.assert_allclose(r["delta"], F0 / WT["k_ave"] + b, rtol=1e-9)
    np.testing.assert_allclose(r["force"], F0, rtol=1e-9)
    # with a backlash the gap (delta < b) carries no force at all
    r = simulate_nominal(**dict(p, load_torque=500.0), t_end=0.02, constant_stiffness=True, backlash=b,
                         delta_offset=-2 * b, t_eval=np.linspace(0, 0.02, 2001))
    gap = r["delta"] < b
    assert gap.any() and np.all(r["force"][gap] == 0.0)

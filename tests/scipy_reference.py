"""Independent scipy reference model of a spur gear pair with time-varying mesh stiffness.

This module re-implements, with :func:`scipy.integrate.solve_ivp` and nothing from
``pbmva_exudyn``, the torsional gear-pair equations of the project (DESIGN-NOTES sec. 1-4).
The test-suite uses it to cross-check the EXUDYN model, and the benchmark uses it as the
speed baseline.

Equations
---------
Shaft ``a`` drives shaft ``b``; every angle is positive in its own shaft's direction of
rotation.

* mesh position (mesh cycles of the driver) ``s = mod(z_a theta_a / (2 pi), 1)``
* Cai-Hayashi ``k1(u) = (-1.8 u^2 + 1.8 u + 0.55) / (0.85 eps)``;
  ``Kn(s) = k1(s/eps) + k1((s+1)/eps)`` if ``s < eps - 1`` else ``k1(s/eps)``;
  ``K_m = K_ave Kn(s)`` (``constant_stiffness``: ``K_m = K_ave``)
* ``delta = rb_a theta_a - rb_b theta_b``;
  ``F = max(0, K_m delta + c (rb_a omega_a - rb_b omega_b))``.
  With ``backlash = b > 0``: ``F = max(0, K_m (delta - b) + c d(delta)/dt)`` when
  ``delta > b``, else 0.  ``backlash = 0`` (default) is exactly the formula above.
* ``J_a omega_a' = T_motor + T_abs(theta_a) + T_tmd - rb_a F``;
  ``J_b omega_b' = rb_b F - T_load``
* magnetic springs (PBMVA) on shaft a: ``T_abs = sum_k A_k sin(n_k theta_a + phi_k)``
* optional TMD on shaft a: ``T_tmd = K_t (theta_t - theta_a) + c_t (omega_t - omega_a)`` on a,
  ``-T_tmd`` on the TMD inertia ``J_t``.

Scenarios
---------
* :func:`simulate_nominal` -- PI speed controller on shaft a,
  ``T_motor = T0 + K_p (omega_ref - omega_a) + K_i int_0^t (omega_ref - omega_a) dt``,
  ``T0 = F0 rb_a``, ``F0 = T_load / rb_b``, started from static equilibrium.
* :func:`simulate_runup` -- ideal speed source on shaft a (linear speed ramp from rest),
  constant load torque on b, one degree of freedom.

Integration coordinates
-----------------------
The deflection ``delta`` (~1e-4 m) is a tiny difference of two large, growing angles
(~30 rad after 0.3 s at 1000 rpm).  Integrating the absolute angles would make ``rtol``
act on ``|theta|`` and ruin ``delta``.  The same equations are therefore integrated in
well-scaled coordinates (an exact linear change of variables, nothing is linearised):

* nominal: ``y = [phi_a, delta, w_a, v_delta (, psi, psi_dot)]`` with
  ``phi_a = theta_a - omega_ref t``, ``w_a = omega_a - omega_ref``,
  ``v_delta = d(delta)/dt = rb_a omega_a - rb_b omega_b``, ``psi = theta_t - theta_a``.
  The PI integrator state is not integrated: ``int (omega_ref - omega_a) dt`` is exactly
  ``phi_a(0) - phi_a(t)``.
* run-up: ``y = [delta, v_delta]`` (``theta_a(t)`` is prescribed, so ``theta_b`` follows).

``atol=None`` gives ``atol_i = rtol * scale_i`` with the natural scale of each state
(static deflection ``F0/K_ave`` for ``delta``, that times the mesh angular frequency
``sqrt(K_ave/m_eq)`` for ``v_delta``, divided by ``rb_a`` for the shaft-a angles): every
state is then held to the same *relative* accuracy.  A user ``atol`` may be a scalar or a
sequence in the state order above.

Accuracy and cost (measured, wind-turbine nominal case)
-------------------------------------------------------
Case: :func:`wind_turbine_params` (z 25/120, m 8 mm, J_a 1.0242, J_b 97.84 kg m^2,
eps 1.7415, K_ave 4.4862e8 N/m, zeta 0.707 -> c 2.895e5 N s/m, T_load 15 kNm, 1000 rpm,
PI from a 2 Hz bandwidth on J_sys = 5.2707 kg m^2: K_p 132.5, K_i 832.3), 0.3 s simulated.
Cost function: contact-force peak-to-peak over the two whole fast-shaft revolutions
``[0.18 s, 0.30 s]``, sampled every 0.5 us.  Reference: DOP853, rtol 1e-11.  Default
``atol`` (``rtol`` times the state scales).  Times: the ``solve_ivp`` call with
``t_eval=None``, best of 3, on a shared 2-core machine (Python 3.11, scipy 1.17).
Reproduce with ``python tests/scipy_reference.py`` (~25 s).

==========  ======  ========  ==========  ===============  ======  =========
method      rtol    p2p [N]   vs ref      vs looser rtol   nfev    time [s]
==========  ======  ========  ==========  ===============  ======  =========
RK45        1e-4    26053.6   -2.11 %                      13556   0.075
RK45        5e-5    26634.4   +0.08 %     +2.23 %          18824   0.10
RK45        1e-5    26655.4   +0.16 %     +0.08 %          24062   0.13
RK45        1e-6    26626.1   +0.05 %     -0.11 %          42740   0.24
RK45        1e-7    26614.7   +0.00 %     -0.04 %          55202   0.31
DOP853      1e-3    26836.3   +0.84 %                      38630   0.19
DOP853      1e-4    26672.4   +0.22 %     -0.61 %          50114   0.25
DOP853      1e-6    26614.9   +0.00 %     -0.12 %          84554   0.43
LSODA       1e-3    26689.6   +0.29 %                      12172   0.029
LSODA       3e-4    26638.8   +0.09 %     -0.19 %          14936   0.035
LSODA       1e-4    26636.6   +0.09 %     -0.01 %          17456   0.041
LSODA       1e-6    26614.1   +0.00 %     -0.01 %          29261   0.075
RK23        1e-4    26646.8   +0.12 %                      14915   0.11
Radau       1e-4    26631.9   +0.07 %                      41838   0.97
==========  ======  ========  ==========  ===============  ======  =========

Settings that reach 1 % on the p2p *and* are converged by the rule "tightening changes
the p2p by < 0.2 %": **RK45 rtol 5e-5** (1e-5 for margin: RK45 1e-4 is already 2 % off),
**DOP853 rtol 1e-4**, **LSODA rtol 1e-3** (3e-4 / 1e-4 for margin; the cheapest by ~3x).
The test-suite checks RK45 1e-5 and LSODA 1e-4 against RK45 1e-6.

Converged values: mean contact force 33256.4 N over the window (T_load/rb_b = 33255.6 N),
p2p 26.61 kN at 0.5 us sampling.  **The p2p depends on the sampling** because the
maximum sits right after the stiffness jump at s = 0 (F jumps there by about
0.37 K_ave delta): sampled every 0.1 us 26634.7 N, 0.5 us 26613.9 N, 1 us 26583.3 N,
10 us 26199.2 N (-1.6 %).  Compare implementations on the same sampling grid.
Dense ``t_eval`` is not free: 300 000 output points add ~0.1 s of interpolation (RK45
rtol 1e-6: 0.23 s -> 0.34 s); the step sequence does not depend on ``t_eval``.

Other measured facts
--------------------
* Mesh mode (constant stiffness, no controller): 348.714 Hz = sqrt(K_ave/m_eq)/(2 pi),
  m_eq 93.449 kg.  With the driver speed-prescribed (run-up) the mode is
  sqrt(K_ave rb_b^2/J_b)/(2 pi) = 153.7 Hz (order 25 at 369 rpm).
* Energy: the stiffness depends on the mesh angle but the mesh force acts only along the
  deflection, so the modulation of ``K_m`` does work on the mesh spring,
  ``int 1/2 delta^2 dK_m``.  In the nominal case it is +97.5 W, against 94.3 W mesh
  dissipation and 327 kW throughput: ``mean(T_motor omega_a) - mean(T_load omega_b)`` is
  -3 W, not +94 W.  The balance closes only with that term (see the tests).
* Without a load-independent excitation the model is (up to the mesh-phase shift of the
  deflection) linear in the load: the ripple scales with the load and light load alone
  does not separate the teeth.  A magnetic spring (e.g. order 25, 1 kNm) at 500 Nm does.
"""

from __future__ import annotations

import math
import time
from typing import Sequence

import numpy as np
from scipy.integrate import solve_ivp

__all__ = [
    "mesh_damping",
    "equivalent_mass",
    "stiffness_factor",
    "simulate_nominal",
    "simulate_runup",
    "wind_turbine_params",
]

TWO_PI = 2.0 * math.pi


# ----------------------------------------------------------------------------------------
# helpers
# ----------------------------------------------------------------------------------------
def equivalent_mass(J_a: float, J_b: float, rb_a: float, rb_b: float) -> float:
    """Equivalent mass of the mesh mode on the line of action, ``1/(rb_a^2/J_a + rb_b^2/J_b)``."""
    return 1.0 / (rb_a * rb_a / J_a + rb_b * rb_b / J_b)


def mesh_damping(zeta: float, k_ave: float, J_a: float, J_b: float, rb_a: float, rb_b: float) -> float:
    """Mesh damping ``c = 2 zeta sqrt(K_ave m_eq)`` [N s/m]."""
    return 2.0 * zeta * math.sqrt(k_ave * equivalent_mass(J_a, J_b, rb_a, rb_b))


def stiffness_factor(s, eps: float):
    """Cai-Hayashi normalised stiffness ``Kn`` at mesh position ``s`` (any real, taken mod 1).

    Vectorised over ``s``; mean over one mesh cycle is exactly 1.
    """
    s = np.mod(np.asarray(s, dtype=float), 1.0)
    inv = 1.0 / (0.85 * eps)
    u1 = s / eps
    u2 = (s + 1.0) / eps
    k1 = (0.55 + 1.8 * u1 * (1.0 - u1)) * inv
    k2 = (0.55 + 1.8 * u2 * (1.0 - u2)) * inv
    return np.where(s < eps - 1.0, k1 + k2, k1)


def _check_eps(eps: float) -> None:
    if not (1.0 < eps < 2.0):
        raise ValueError(f"contact ratio eps must be in (1, 2) for this spur-gear model, got {eps}")


def _mesh_force_function(z_a, eps, k_ave, c, backlash, constant_stiffness):
    """``force(theta_a, delta, delta_dot)`` of the project formula, with the constants bound
    once (both scenarios' right-hand sides call it at every evaluation)."""
    cyc = z_a / TWO_PI                   # mesh cycles per radian of shaft a
    e1 = eps - 1.0
    inv_eps = 1.0 / eps
    kq = k_ave / (0.85 * eps)            # K_ave * k1 = kq * (0.55 + 1.8 u (1-u))
    floor = math.floor

    def force(th, d, vd):
        if constant_stiffness:
            K = k_ave
        else:
            x = cyc * th
            s = x - floor(x)
            u1 = s * inv_eps
            if s < e1:
                u2 = u1 + inv_eps
                K = kq * (1.1 + 1.8 * (u1 * (1.0 - u1) + u2 * (1.0 - u2)))
            else:
                K = kq * (0.55 + 1.8 * u1 * (1.0 - u1))
        if backlash == 0.0:
            F = K * d + c * vd
        elif d > backlash:
            F = K * (d - backlash) + c * vd
        else:
            return 0.0
        return F if F > 0.0 else 0.0
    return force


def _force_arrays(theta_a, d, vd, z_a, eps, k_ave, c, backlash, constant_stiffness):
    """``(K_m, F)`` over a solution (vectorised form of :func:`_mesh_force_function`)."""
    if constant_stiffness:
        K = np.full_like(d, k_ave)
    else:
        K = k_ave * stiffness_factor(z_a * theta_a / TWO_PI, eps)
    if backlash == 0.0:
        return K, np.maximum(0.0, K * d + c * vd)
    return K, np.where(d > backlash, np.maximum(0.0, K * (d - backlash) + c * vd), 0.0)


def _atol_vector(atol, rtol: float, scales: Sequence[float]) -> np.ndarray | float:
    if atol is None:
        return rtol * np.asarray(scales, dtype=float)
    a = np.asarray(atol, dtype=float)
    if a.ndim == 0:
        return float(a)
    if a.shape != (len(scales),):
        raise ValueError(f"atol must be a scalar or have {len(scales)} entries (state order), got {a.shape}")
    return a


def _solve(fun, t_span, y0, t_eval, method, rtol, atol, max_step):
    kw = {}
    if max_step is not None:
        kw["max_step"] = max_step
    t0 = time.perf_counter()
    sol = solve_ivp(fun, t_span, y0, method=method, t_eval=t_eval, rtol=rtol, atol=atol, **kw)
    dt = time.perf_counter() - t0
    if not sol.success:
        raise RuntimeError(f"solve_ivp failed: {sol.message}")
    return sol, dt


# ----------------------------------------------------------------------------------------
# nominal scenario: PI speed controller on shaft a, load torque on shaft b
# ----------------------------------------------------------------------------------------
def simulate_nominal(
    *,
    J_a: float,
    J_b: float,
    rb_a: float,
    rb_b: float,
    z_a: int,
    eps: float,
    k_ave: float,
    c_mesh: float,
    omega_ref: float,
    load_torque: float,
    kp: float,
    ki: float,
    t_end: float,
    t_eval=None,
    springs=(),
    tmd=None,
    constant_stiffness: bool = False,
    method: str = "RK45",
    rtol: float = 1e-6,
    atol=None,
    max_step=None,
    backlash: float = 0.0,
    delta_offset: float = 0.0,
) -> dict:
    """Gear pair driven by a PI speed controller on shaft a against a constant load on b.

    Parameters
    ----------
    J_a, J_b : total inertia rigidly attached to shafts a (driver) and b [kg m^2]
    rb_a, rb_b : base radii [m]
    z_a : teeth of the driver (mesh phase ``z_a theta_a``)
    eps : contact ratio, 1 < eps < 2
    k_ave : average mesh stiffness [N/m]
    c_mesh : mesh damping [N s/m] (see :func:`mesh_damping`)
    omega_ref : speed reference of shaft a [rad/s]
    load_torque : load torque on shaft b [N m]
    kp, ki : PI gains [N m s/rad], [N m/rad]
    t_end : end time [s]; integration starts at 0
    t_eval : output times (``None``: the solver's own steps)
    springs : sequence of ``(A [N m], n [-], phi [rad])`` magnetic springs on shaft a
    tmd : ``None`` or ``(J_t, K_t, c_t)`` tuned mass damper on shaft a
    constant_stiffness : use ``K_m = K_ave``
    method, rtol, atol, max_step : passed to :func:`scipy.integrate.solve_ivp`;
        state order for a vector ``atol``: ``[phi_a, delta, w_a, v_delta (, psi, psi_dot)]``
        (see the module docstring).  ``atol=None``: ``rtol`` times each state's scale.
    backlash : backlash on the line of action [m], default 0 (the project formula)
    delta_offset : extra initial deflection [m] added to the static one by rotating shaft a
        by ``delta_offset / rb_a`` (a perturbation for free-vibration tests; default 0)

    Initial state: static equilibrium ``theta_b = 0``, ``theta_a = delta0 / rb_a`` with
    ``delta0 = F0 / (K_ave Kn(0))`` (``F0/K_ave`` with constant stiffness), both shafts at
    the reference speed, PI integrator 0, TMD locked to shaft a.

    Returns
    -------
    dict of numpy arrays ``t, theta_a, theta_b, omega_a, omega_b, delta, delta_dot, force,
    stiffness, motor_torque, absorber_torque`` (PBMVA plus TMD torque on shaft a),
    ``spring_torque`` (PBMVA only), ``tmd_torque`` and, with a TMD, ``theta_t, omega_t``;
    plus ``nfev`` (int), ``solve_time_s`` (float, the ``solve_ivp`` call only), ``atol``,
    ``rtol``, ``method``, ``c_mesh``, ``F0``, ``T0``, ``delta0``.
    """
    _check_eps(eps)
    J_a, J_b, rb_a, rb_b = float(J_a), float(J_b), float(rb_a), float(rb_b)
    eps, k_ave, c = float(eps), float(k_ave), float(c_mesh)
    w_ref, T_load, kp, ki = float(omega_ref), float(load_torque), float(kp), float(ki)
    bl = float(backlash)

    F0 = T_load / rb_b
    T0 = F0 * rb_a
    Kn0 = 1.0 if constant_stiffness else float(stiffness_factor(0.0, eps))
    delta0 = F0 / (k_ave * Kn0) + bl
    phi0 = (delta0 + float(delta_offset)) / rb_a      # theta_a(0); theta_b(0) = 0
    y0 = [phi0, delta0 + float(delta_offset), 0.0, 0.0]

    springs = [(float(A), float(n), float(ph)) for (A, n, ph) in springs]
    has_tmd = tmd is not None
    if has_tmd:
        J_t, K_t, c_t = (float(v) for v in tmd)
        y0 += [0.0, 0.0]

    # constants for the right-hand side
    inv_Ja = 1.0 / J_a
    rbb_Jb = rb_b / J_b
    TL_Jb = T_load / J_b
    force = _mesh_force_function(z_a, eps, k_ave, c, bl, bool(constant_stiffness))
    spring_terms = tuple(springs)
    if has_tmd:
        inv_Jt = 1.0 / J_t
    sin = math.sin

    def rhs(t, y):
        if has_tmd:
            pa, d, wa, vd, ps, psd = y.tolist()
        else:
            pa, d, wa, vd = y.tolist()
        th = w_ref * t + pa
        F = force(th, d, vd)
        Ta = T0 - kp * wa + ki * (phi0 - pa) - rb_a * F
        for A, n, ph in spring_terms:
            Ta += A * sin(n * th + ph)
        if has_tmd:
            Tt = K_t * ps + c_t * psd
            Ta += Tt
        aa = Ta * inv_Ja
        ab = rbb_Jb * F - TL_Jb
        if has_tmd:
            return [wa, vd, aa, rb_a * aa - rb_b * ab, psd, -Tt * inv_Jt - aa]
        return [wa, vd, aa, rb_a * aa - rb_b * ab]

    # natural scales of the states -> atol = rtol * scale
    m_eq = equivalent_mass(J_a, J_b, rb_a, rb_b)
    wn = math.sqrt(k_ave / m_eq)
    d_s = abs(F0) / k_ave if F0 != 0.0 else 1e-6
    d_s = max(d_s, 1e-7)
    scales = [d_s / rb_a, d_s, d_s / rb_a * wn, d_s * wn]
    if has_tmd:
        scales += [d_s / rb_a, d_s / rb_a * wn]
    atol_v = _atol_vector(atol, rtol, scales)

    if t_eval is not None:
        t_eval = np.asarray(t_eval, dtype=float)
    sol, dt = _solve(rhs, (0.0, float(t_end)), np.array(y0), t_eval, method, rtol, atol_v, max_step)

    # ---- outputs (vectorised) ----
    t = sol.t
    pa, d, wa, vd = sol.y[0], sol.y[1], sol.y[2], sol.y[3]
    theta_a = w_ref * t + pa
    omega_a = w_ref + wa
    theta_b = (rb_a * theta_a - d) / rb_b
    omega_b = (rb_a * omega_a - vd) / rb_b
    K, F = _force_arrays(theta_a, d, vd, z_a, eps, k_ave, c, bl, constant_stiffness)
    T_motor = T0 - kp * wa + ki * (phi0 - pa)
    T_spr = np.zeros_like(t)
    for A, n, ph in spring_terms:
        T_spr += A * np.sin(n * theta_a + ph)
    out = {
        "t": t,
        "theta_a": theta_a,
        "theta_b": theta_b,
        "omega_a": omega_a,
        "omega_b": omega_b,
        "delta": d,
        "delta_dot": vd,
        "force": F,
        "stiffness": K,
        "motor_torque": T_motor,
        "spring_torque": T_spr,
    }
    if has_tmd:
        ps, psd = sol.y[4], sol.y[5]
        T_tmd = K_t * ps + c_t * psd
        out["theta_t"] = theta_a + ps
        out["omega_t"] = omega_a + psd
    else:
        T_tmd = np.zeros_like(t)
    out["tmd_torque"] = T_tmd
    out["absorber_torque"] = T_spr + T_tmd
    out.update(
        nfev=int(sol.nfev), solve_time_s=float(dt), rtol=float(rtol), atol=atol_v,
        method=method, c_mesh=c, F0=F0, T0=T0, delta0=delta0,
    )
    return out


# ----------------------------------------------------------------------------------------
# run-up scenario: ideal speed source (linear ramp) on shaft a, load torque on shaft b
# ----------------------------------------------------------------------------------------
def simulate_runup(
    *,
    J_b: float,
    rb_a: float,
    rb_b: float,
    z_a: int,
    eps: float,
    k_ave: float,
    c_mesh: float,
    omega_end: float,
    t_ramp: float,
    load_torque: float,
    t_end: float,
    t_eval=None,
    method: str = "RK45",
    rtol: float = 1e-6,
    atol=None,
    max_step=None,
    constant_stiffness: bool = False,
    backlash: float = 0.0,
) -> dict:
    """Run-up from rest: shaft a follows ``omega_a = omega_end min(t/t_ramp, 1)``.

    One degree of freedom (shaft b) against a constant ``load_torque``.  Starts at rest in
    static deflection ``theta_b(0) = -F0 / (K_ave Kn(0)) / rb_b``, ``omega_b(0) = 0``.
    Integrated as ``y = [delta, v_delta]`` in two pieces, ``[0, t_ramp]`` and
    ``[t_ramp, t_end]`` (the prescribed acceleration jumps at ``t_ramp``); ``nfev`` and
    ``solve_time_s`` are summed.  ``c_mesh`` is usually ``mesh_damping(zeta, k_ave, J_a, J_b,
    ...)`` with the driver's inertia, although the driver's inertia plays no role here.

    Returns the keys of :func:`simulate_nominal` that are meaningful here: ``t, theta_a,
    theta_b, omega_a, omega_b, delta, delta_dot, force, stiffness, nfev, solve_time_s``.
    """
    _check_eps(eps)
    J_b, rb_a, rb_b = float(J_b), float(rb_a), float(rb_b)
    eps, k_ave, c = float(eps), float(k_ave), float(c_mesh)
    w_end, t_ramp, T_load = float(omega_end), float(t_ramp), float(load_torque)
    t_end, bl = float(t_end), float(backlash)
    if t_ramp <= 0.0:
        raise ValueError("t_ramp must be > 0")
    alpha = w_end / t_ramp
    theta_ramp = 0.5 * w_end * t_ramp

    F0 = T_load / rb_b
    Kn0 = 1.0 if constant_stiffness else float(stiffness_factor(0.0, eps))
    delta0 = F0 / (k_ave * Kn0) + bl

    rbb_Jb = rb_b / J_b
    TL_Jb = T_load / J_b
    force = _mesh_force_function(z_a, eps, k_ave, c, bl, bool(constant_stiffness))

    def make_rhs(ramping):
        acc_a = rb_a * alpha if ramping else 0.0

        def rhs(t, y):
            d, vd = y.tolist()
            if ramping:
                th = 0.5 * alpha * t * t
            else:
                th = theta_ramp + w_end * (t - t_ramp)
            F = force(th, d, vd)
            return [vd, acc_a - rb_b * (rbb_Jb * F - TL_Jb)]

        return rhs

    m_eq = J_b / (rb_b * rb_b)
    wn = math.sqrt(k_ave / m_eq)
    d_s = max(abs(F0) / k_ave if F0 != 0.0 else 1e-6, 1e-7)
    atol_v = _atol_vector(atol, rtol, [d_s, d_s * wn])

    if t_eval is not None:
        t_eval = np.asarray(t_eval, dtype=float)
    pieces = []
    nfev = 0
    dt_total = 0.0
    y = np.array([delta0, 0.0])
    segs = [(0.0, min(t_ramp, t_end), True)]
    if t_end > t_ramp:
        segs.append((t_ramp, t_end, False))
    for k, (ta, tb, ramping) in enumerate(segs):
        last = k == len(segs) - 1
        if t_eval is not None:
            sel = t_eval[(t_eval >= ta) & ((t_eval <= tb) if last else (t_eval < tb))]
            te = np.append(sel, tb) if (sel.size == 0 or sel[-1] < tb) else sel
        else:
            te = None
        sol, dt = _solve(make_rhs(ramping), (ta, tb), y, te, method, rtol, atol_v, max_step)
        nfev += int(sol.nfev)
        dt_total += dt
        y = sol.y[:, -1].copy()                  # state at tb: start of the next piece
        ts, ys = sol.t, sol.y
        if t_eval is not None:
            keep = ts.size if (te is sel) else ts.size - 1   # drop the helper point tb
            ts, ys = ts[:keep], ys[:, :keep]
        elif not last:
            ts, ys = ts[:-1], ys[:, :-1]         # tb is the first point of the next piece
        pieces.append((ts, ys))

    t = np.concatenate([p[0] for p in pieces])
    Y = np.concatenate([p[1] for p in pieces], axis=1)
    d, vd = Y[0], Y[1]
    ramp = t < t_ramp
    theta_a = np.where(ramp, 0.5 * alpha * t * t, theta_ramp + w_end * (t - t_ramp))
    omega_a = np.where(ramp, alpha * t, w_end)
    theta_b = (rb_a * theta_a - d) / rb_b
    omega_b = (rb_a * omega_a - vd) / rb_b
    K, F = _force_arrays(theta_a, d, vd, z_a, eps, k_ave, c, bl, constant_stiffness)
    return {
        "t": t, "theta_a": theta_a, "theta_b": theta_b, "omega_a": omega_a, "omega_b": omega_b,
        "delta": d, "delta_dot": vd, "force": F, "stiffness": K,
        "motor_torque": np.full_like(t, np.nan),   # ideal speed source: torque not modelled
        "nfev": nfev, "solve_time_s": dt_total, "rtol": float(rtol), "atol": atol_v,
        "method": method, "c_mesh": c, "F0": F0, "delta0": delta0,
    }


# ----------------------------------------------------------------------------------------
# wind-turbine case (DESIGN-NOTES sec. 3) and the accuracy study for the docstring
# ----------------------------------------------------------------------------------------
def wind_turbine_params(omega_rpm: float = 1000.0, load_torque: float = 15000.0,
                        zeta: float = 0.707, bandwidth_hz: float = 2.0) -> dict:
    """Keyword arguments of :func:`simulate_nominal` for the wind-turbine nominal case
    (without ``t_end``)."""
    m = 8e-3
    alpha = math.radians(20.0)
    z_a, z_b = 25, 120
    rb_a = z_a * m * math.cos(alpha) / 2.0
    rb_b = z_b * m * math.cos(alpha) / 2.0
    J_a = 0.0242 + 1.0
    J_b = 12.84 + 85.0
    eps = 1.7415
    k_ave = 4.5147e8 * (0.75 * eps + 0.25) / (0.75 * 1.7547 + 0.25)
    J_sys = J_a + J_b * (rb_a / rb_b) ** 2
    w = TWO_PI * bandwidth_hz
    return dict(J_a=J_a, J_b=J_b, rb_a=rb_a, rb_b=rb_b, z_a=z_a, eps=eps, k_ave=k_ave,
                c_mesh=mesh_damping(zeta, k_ave, J_a, J_b, rb_a, rb_b),
                omega_ref=omega_rpm * TWO_PI / 60.0, load_torque=load_torque,
                kp=2.0 * J_sys * w, ki=J_sys * w * w)


def _accuracy_study(repeats: int = 3) -> str:  # pragma: no cover - documentation helper
    """Re-measure the accuracy/cost table of the module docstring (takes ~1 min)."""
    p = wind_turbine_params()
    t_rev = TWO_PI / p["omega_ref"]
    t0, t1, t_end = 0.18, 0.18 + 2 * t_rev, 0.3
    te = np.arange(t0, t1, 5e-7)

    def p2p(**kw):
        F = simulate_nominal(**p, t_end=t_end, t_eval=te, **kw)["force"]
        return F.max() - F.min(), F.mean()

    ref, ref_mean = p2p(method="DOP853", rtol=1e-11)
    lines = [f"reference p2p {ref:.1f} N, mean {ref_mean:.1f} N (T_load/rb_b = {p['load_torque'] / p['rb_b']:.1f} N)",
             "method  rtol   p2p [N]   err vs ref  change vs next-looser   nfev   "
             "solve_time_s (t_eval=None, best of %d)" % repeats]
    cases = [("RK45", [1e-4, 5e-5, 1e-5, 1e-6, 1e-7]), ("DOP853", [1e-3, 1e-4, 1e-5, 1e-6]),
             ("LSODA", [1e-3, 3e-4, 1e-4, 1e-5, 1e-6]), ("RK23", [1e-4, 1e-5]), ("Radau", [1e-4])]
    for meth, rtols in cases:
        prev = None
        for rt in rtols:
            v, _ = p2p(method=meth, rtol=rt)
            runs = [simulate_nominal(**p, t_end=t_end, method=meth, rtol=rt) for _ in range(repeats)]
            tmin = min(r["solve_time_s"] for r in runs)
            ch = "" if prev is None else f"{100 * (v / prev - 1):+.2f} %"
            lines.append(f"{meth:7s} {rt:.0e}  {v:8.1f}  {100 * (v / ref - 1):+7.3f} %  {ch:>10s}  "
                         f"{runs[0]['nfev']:7d}  {tmin:.3f}")
            prev = v
    for dt in (1e-7, 5e-7, 1e-6, 1e-5):
        F = simulate_nominal(**p, t_end=t_end, t_eval=np.arange(t0, t1, dt), method="DOP853", rtol=1e-11)["force"]
        lines.append(f"reference p2p sampled every {dt:.0e} s: {F.max() - F.min():.1f} N")
    return "\n".join(lines)


if __name__ == "__main__":  # pragma: no cover
    print(_accuracy_study())

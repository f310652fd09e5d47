"""Nominal scenario: PI speed controller on shaft a, constant load torque on shaft b.

* ``J_a omega_a' = T_motor + T_abs(theta_a) + T_tmd - rb_a F``;
  ``J_b omega_b' = rb_b F - T_load``
* ``T_motor = T0 + K_p (omega_ref - omega_a) + K_i int_0^t (omega_ref - omega_a) dt``,
  ``T0 = F0 rb_a``, ``F0 = T_load / rb_b``, started from static equilibrium
* magnetic springs (PBMVA) on shaft a: ``T_abs = sum_k A_k sin(n_k theta_a + phi_k)``
* optional TMD on shaft a: ``T_tmd = K_t (theta_t - theta_a) + c_t (omega_t - omega_a)`` on a,
  ``-T_tmd`` on the TMD inertia ``J_t``.

Integrated as ``y = [phi_a, delta, w_a, v_delta (, psi, psi_dot)]`` with
``phi_a = theta_a - omega_ref t``, ``w_a = omega_a - omega_ref``,
``v_delta = d(delta)/dt = rb_a omega_a - rb_b omega_b``, ``psi = theta_t - theta_a``
(see the package docstring for why). The PI integrator state is not integrated:
``int (omega_ref - omega_a) dt`` is exactly ``phi_a(0) - phi_a(t)``.
"""

from __future__ import annotations

import math

import numpy as np

from .gear_formulas import equivalent_mass
from .integration import atol_vector, deflection_scale, solve
from .mesh_force import check_eps, force_arrays, mesh_force_function, static_deflection


def simulate_nominal(
    *,
    J_a: float, J_b: float, rb_a: float, rb_b: float, z_a: int, eps: float, k_ave: float, c_mesh: float,
    omega_ref: float, load_torque: float, kp: float, ki: float, t_end: float, t_eval=None,
    springs=(), tmd=None, constant_stiffness: bool = False,
    method: str = "RK45", rtol: float = 1e-6, atol=None, max_step=None,
    backlash: float = 0.0, delta_offset: float = 0.0,
) -> dict:
    """Gear pair driven by a PI speed controller on shaft a against a constant load on b.

    Parameters
    ----------
    J_a, J_b : float
        Total inertia rigidly attached to shafts a (driver) and b [kg m^2].
    rb_a, rb_b : float
        Base radii [m].
    z_a : int
        Teeth of the driver (mesh phase ``z_a theta_a``) [-].
    eps : float
        Contact ratio, 1 < eps < 2 [-].
    k_ave : float
        Average mesh stiffness [N/m].
    c_mesh : float
        Mesh damping [N s/m] (see :func:`~scipy_model.gear_formulas.mesh_damping`).
    omega_ref : float
        Speed reference of shaft a [rad/s].
    load_torque : float
        Load torque on shaft b [N m].
    kp, ki : float
        PI gains [N m s/rad], [N m/rad].
    t_end : float
        End time [s]; integration starts at 0.
    t_eval : array_like, optional
        Output times [s] (``None``: the solver's own steps).
    springs : sequence of (float, float, float)
        ``(A [N m], n [-], phi [rad])`` magnetic springs on shaft a.
    tmd : (float, float, float), optional
        ``(J_t [kg m^2], K_t [N m/rad], c_t [N m s/rad])`` tuned mass damper on shaft a.
    constant_stiffness : bool
        Use ``K_m = K_ave``.
    method, rtol, atol, max_step
        Passed to :func:`scipy.integrate.solve_ivp`; state order for a vector ``atol``:
        ``[phi_a, delta, w_a, v_delta (, psi, psi_dot)]``. ``atol=None``: ``rtol`` times
        each state's scale (see the package docstring).
    backlash : float
        Backlash on the line of action [m], default 0 (the project formula).
    delta_offset : float
        Extra initial deflection [m] added to the static one by rotating shaft a by
        ``delta_offset / rb_a`` (a perturbation for free-vibration tests; default 0).

    Returns
    -------
    dict
        numpy arrays ``t, theta_a, theta_b, omega_a, omega_b, delta, delta_dot, force,
        stiffness, motor_torque, absorber_torque`` (PBMVA plus TMD torque on shaft a),
        ``spring_torque`` (PBMVA only), ``tmd_torque`` and, with a TMD, ``theta_t, omega_t``;
        plus ``nfev`` (int), ``solve_time_s`` (float, the ``solve_ivp`` call only), ``atol``,
        ``rtol``, ``method``, ``c_mesh``, ``F0``, ``T0``, ``delta0``.

    Notes
    -----
    Initial state: static equilibrium ``theta_b = 0``, ``theta_a = delta0 / rb_a`` with
    ``delta0 = F0 / (K_ave Kn(0))`` (``F0/K_ave`` with constant stiffness), both shafts at
    the reference speed, PI integrator 0, TMD locked to shaft a.
    """
    check_eps(eps)
    J_a, J_b, rb_a, rb_b = float(J_a), float(J_b), float(rb_a), float(rb_b)
    eps, k_ave, c = float(eps), float(k_ave), float(c_mesh)
    w_ref, T_load, kp, ki = float(omega_ref), float(load_torque), float(kp), float(ki)
    bl = float(backlash)

    F0 = T_load / rb_b
    T0 = F0 * rb_a
    delta0 = static_deflection(F0, k_ave, eps, constant_stiffness, bl)
    phi0 = (delta0 + float(delta_offset)) / rb_a      # theta_a(0); theta_b(0) = 0
    y0 = [phi0, delta0 + float(delta_offset), 0.0, 0.0]

    spring_terms = tuple((float(A), float(n), float(ph)) for (A, n, ph) in springs)
    has_tmd = tmd is not None
    if has_tmd:
        J_t, K_t, c_t = (float(v) for v in tmd)
        inv_Jt = 1.0 / J_t
        y0 += [0.0, 0.0]

    inv_Ja = 1.0 / J_a
    rbb_Jb = rb_b / J_b
    TL_Jb = T_load / J_b
    force = mesh_force_function(z_a, eps, k_ave, c, bl, bool(constant_stiffness))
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

    wn = math.sqrt(k_ave / equivalent_mass(J_a, J_b, rb_a, rb_b))
    d_s = deflection_scale(F0, k_ave)
    scales = [d_s / rb_a, d_s, d_s / rb_a * wn, d_s * wn]
    if has_tmd:
        scales += [d_s / rb_a, d_s / rb_a * wn]
    atol_v = atol_vector(atol, rtol, scales)

    if t_eval is not None:
        t_eval = np.asarray(t_eval, dtype=float)
    sol, dt = solve(rhs, (0.0, float(t_end)), np.array(y0), t_eval, method, rtol, atol_v, max_step)

    t = sol.t
    pa, d, wa, vd = sol.y[0], sol.y[1], sol.y[2], sol.y[3]
    theta_a = w_ref * t + pa
    omega_a = w_ref + wa
    K, F = force_arrays(theta_a, d, vd, z_a, eps, k_ave, c, bl, constant_stiffness)
    T_spr = np.zeros_like(t)
    for A, n, ph in spring_terms:
        T_spr += A * np.sin(n * theta_a + ph)
    out = {
        "t": t,
        "theta_a": theta_a,
        "theta_b": (rb_a * theta_a - d) / rb_b,
        "omega_a": omega_a,
        "omega_b": (rb_a * omega_a - vd) / rb_b,
        "delta": d,
        "delta_dot": vd,
        "force": F,
        "stiffness": K,
        "motor_torque": T0 - kp * wa + ki * (phi0 - pa),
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

"""Run-up scenario: ideal speed source (linear ramp from rest) on shaft a, load torque on b.

Shaft a follows ``omega_a = omega_end min(t/t_ramp, 1)`` exactly, so one degree of freedom
(shaft b) is left, integrated as ``y = [delta, v_delta]`` (``theta_b`` follows from
``theta_a(t)`` and ``delta``): ``J_b omega_b' = rb_b F - T_load``.
"""

from __future__ import annotations

import math

import numpy as np

from .integration import atol_vector, deflection_scale, solve
from .mesh_force import TWO_PI, check_eps, force_arrays, mesh_force_function, static_deflection


def _pieces(t_ramp, t_end, t_eval):
    """``(t_a, t_b, ramping, output times or None, whether the last time is a helper)`` of each
    integration piece: the prescribed acceleration jumps at ``t_ramp``, so the solver must
    not step across it."""
    segs = [(0.0, min(t_ramp, t_end), True)]
    if t_end > t_ramp:
        segs.append((t_ramp, t_end, False))
    for k, (ta, tb, ramping) in enumerate(segs):
        last = k == len(segs) - 1
        if t_eval is None:
            yield ta, tb, ramping, None, not last      # tb is the first point of the next piece
            continue
        sel = t_eval[(t_eval >= ta) & ((t_eval <= tb) if last else (t_eval < tb))]
        helper = sel.size == 0 or sel[-1] < tb          # solve_ivp needs tb to hand the state on
        yield ta, tb, ramping, (np.append(sel, tb) if helper else sel), helper


def stiffness_jump_times(*, z_a: int, eps: float, omega_end: float, t_ramp: float, t_end: float,
                         theta_a0: float = 0.0) -> np.ndarray:
    """Times [s] at which the prescribed shaft a crosses a stiffness jump, in order.

    The jumps sit at the mesh positions ``n + eps - 1`` (a pair leaves) and ``n`` (a pair
    enters); the force jumps with them, so its extremes are the values on either side.
    Arguments as :func:`simulate_runup`.
    """
    t_end = float(t_end)
    alpha = omega_end / t_ramp
    cycles = z_a / TWO_PI                                 # mesh cycles per radian of shaft a
    start = cycles * theta_a0
    ramp_end = start + cycles * 0.5 * omega_end * t_ramp
    last = ramp_end + cycles * omega_end * max(t_end - t_ramp, 0.0)
    positions = np.concatenate([np.arange(np.floor(start - offset) + 1, last - offset) + offset
                                for offset in (0.0, eps - 1.0)])
    positions = np.sort(positions[positions > start])
    on_ramp = positions <= ramp_end
    times = np.where(on_ramp, np.sqrt(2.0 * np.maximum(positions - start, 0.0) / (cycles * alpha)),
                     t_ramp + (positions - ramp_end) / (cycles * omega_end))
    return times[times <= t_end]


def simulate_runup(
    *,
    J_b: float, rb_a: float, rb_b: float, z_a: int, eps: float, k_ave: float, c_mesh: float,
    omega_end: float, t_ramp: float, load_torque: float, t_end: float, t_eval=None,
    method: str = "RK45", rtol: float = 1e-6, atol=None, max_step=None,
    constant_stiffness: bool = False, backlash: float = 0.0, theta_a0: float = 0.0,
) -> dict:
    """Run-up from rest: shaft a follows ``omega_a = omega_end min(t/t_ramp, 1)``.

    Parameters
    ----------
    J_b : float
        Inertia of shaft b [kg m^2] (the driver's plays no role under a speed source).
    rb_a, rb_b, z_a, eps, k_ave, c_mesh, load_torque, t_eval, method, rtol, max_step, constant_stiffness, backlash
        As :func:`~scipy_model.nominal.simulate_nominal`.
    omega_end : float
        Speed of shaft a at the end of the ramp [rad/s].
    t_ramp : float
        Ramp time [s], > 0.
    t_end : float
        End time [s].
    atol : float or sequence, optional
        State order ``[delta, v_delta]``; ``None``: ``rtol`` times each state's scale.
    theta_a0 : float
        Angle of shaft a at rest [rad]: where in the mesh cycle the run-up starts.

    Returns
    -------
    dict
        numpy arrays ``t, theta_a, theta_b, omega_a, omega_b, delta, delta_dot, force,
        stiffness, motor_torque`` (NaN: an ideal source has no torque model), plus ``nfev``
        and ``solve_time_s`` summed over the two pieces ``[0, t_ramp]``, ``[t_ramp, t_end]``,
        ``rtol, atol, method, c_mesh, F0, delta0``.

    Notes
    -----
    Starts at rest in static deflection: ``theta_a(0) = theta_a0``,
    ``theta_b(0) = (rb_a theta_a0 - delta0) / rb_b``, ``delta0 = F0 / (K_ave Kn(z_a theta_a0 / 2 pi))``,
    ``omega_b(0) = 0``.
    """
    check_eps(eps)
    J_b, rb_a, rb_b = float(J_b), float(rb_a), float(rb_b)
    eps, k_ave, c = float(eps), float(k_ave), float(c_mesh)
    w_end, t_ramp, T_load = float(omega_end), float(t_ramp), float(load_torque)
    t_end, bl, th0 = float(t_end), float(backlash), float(theta_a0)
    if t_ramp <= 0.0:
        raise ValueError("t_ramp must be > 0")
    alpha = w_end / t_ramp
    theta_ramp = th0 + 0.5 * w_end * t_ramp

    F0 = T_load / rb_b
    delta0 = static_deflection(F0, k_ave, eps, constant_stiffness, bl, z_a * th0 / TWO_PI)
    rbb_Jb = rb_b / J_b
    TL_Jb = T_load / J_b
    force = mesh_force_function(z_a, eps, k_ave, c, bl, bool(constant_stiffness))

    def make_rhs(ramping):
        acc_a = rb_a * alpha if ramping else 0.0

        def rhs(t, y):
            d, vd = y.tolist()
            th = th0 + 0.5 * alpha * t * t if ramping else theta_ramp + w_end * (t - t_ramp)
            F = force(th, d, vd)
            return [vd, acc_a - rb_b * (rbb_Jb * F - TL_Jb)]

        return rhs

    wn = math.sqrt(k_ave * rb_b * rb_b / J_b)
    d_s = deflection_scale(F0, k_ave)
    atol_v = atol_vector(atol, rtol, [d_s, d_s * wn])

    if t_eval is not None:
        t_eval = np.asarray(t_eval, dtype=float)
    times, states = [], []
    nfev, dt_total = 0, 0.0
    y = np.array([delta0, 0.0])
    for ta, tb, ramping, te, helper in _pieces(t_ramp, t_end, t_eval):
        sol, dt = solve(make_rhs(ramping), (ta, tb), y, te, method, rtol, atol_v, max_step)
        nfev += int(sol.nfev)
        dt_total += dt
        y = sol.y[:, -1].copy()                  # state at tb: start of the next piece
        keep = sol.t.size - 1 if helper else sol.t.size
        times.append(sol.t[:keep])
        states.append(sol.y[:, :keep])

    t = np.concatenate(times)
    d, vd = np.concatenate(states, axis=1)
    ramp = t < t_ramp
    theta_a = np.where(ramp, th0 + 0.5 * alpha * t * t, theta_ramp + w_end * (t - t_ramp))
    omega_a = np.where(ramp, alpha * t, w_end)
    K, F = force_arrays(theta_a, d, vd, z_a, eps, k_ave, c, bl, constant_stiffness)
    return {
        "t": t, "theta_a": theta_a, "theta_b": (rb_a * theta_a - d) / rb_b,
        "omega_a": omega_a, "omega_b": (rb_a * omega_a - vd) / rb_b,
        "delta": d, "delta_dot": vd, "force": F, "stiffness": K,
        "motor_torque": np.full_like(t, np.nan),
        "nfev": nfev, "solve_time_s": dt_total, "rtol": float(rtol), "atol": atol_v,
        "method": method, "c_mesh": c, "F0": F0, "delta0": delta0,
    }

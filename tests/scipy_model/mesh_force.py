"""Cai-Hayashi mesh stiffness and the contact force of the project's gear-pair formula.

* mesh position (mesh cycles of the driver) ``s = mod(z_a theta_a / (2 pi), 1)``
* ``k1(u) = (-1.8 u^2 + 1.8 u + 0.55) / (0.85 eps)``;
  ``Kn(s) = k1(s/eps) + k1((s+1)/eps)`` if ``s < eps - 1`` else ``k1(s/eps)``;
  ``K_m = K_ave Kn(s)`` (``constant_stiffness``: ``K_m = K_ave``)
* ``F = max(0, K_m delta + c d(delta)/dt)``; with a backlash ``b > 0``
  ``F = max(0, K_m (delta - b) + c d(delta)/dt)`` when ``delta > b``, else 0.
"""

from __future__ import annotations

import math

import numpy as np

TWO_PI = 2.0 * math.pi


def stiffness_factor(s, eps: float):
    """Cai-Hayashi normalised stiffness ``Kn`` [-] at mesh position ``s`` [mesh cycles, any real].

    Vectorised over ``s``; its mean over one mesh cycle is exactly 1.
    """
    s = np.mod(np.asarray(s, dtype=float), 1.0)
    inv = 1.0 / (0.85 * eps)
    u1 = s / eps
    u2 = (s + 1.0) / eps
    k1 = (0.55 + 1.8 * u1 * (1.0 - u1)) * inv
    k2 = (0.55 + 1.8 * u2 * (1.0 - u2)) * inv
    return np.where(s < eps - 1.0, k1 + k2, k1)


def check_eps(eps: float) -> None:
    """Refuse contact ratios outside (1, 2), where the one/two-pair formula does not hold."""
    if not (1.0 < eps < 2.0):
        raise ValueError(f"contact ratio eps must be in (1, 2) for this spur-gear model, got {eps}")


def static_deflection(force: float, k_ave: float, eps: float, constant_stiffness: bool, backlash: float,
                      position: float = 0.0) -> float:
    """Deflection [m] that carries ``force`` [N] at mesh ``position`` [mesh cycles]."""
    kn = 1.0 if constant_stiffness else float(stiffness_factor(position, eps))
    return force / (k_ave * kn) + backlash


def mesh_force_function(z_a, eps, k_ave, c, backlash, constant_stiffness):
    """``force(theta_a [rad], delta [m], delta_dot [m/s]) -> F [N]``, scalar and fast.

    The constants are bound once because every right-hand-side evaluation of both
    scenarios calls it; :func:`force_arrays` is the vectorised twin for the outputs.
    """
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


def force_arrays(theta_a, d, vd, z_a, eps, k_ave, c, backlash, constant_stiffness):
    """``(K_m [N/m], F [N])`` over a solution: vectorised :func:`mesh_force_function`."""
    if constant_stiffness:
        K = np.full_like(d, k_ave)
    else:
        K = k_ave * stiffness_factor(z_a * theta_a / TWO_PI, eps)
    if backlash == 0.0:
        return K, np.maximum(0.0, K * d + c * vd)
    return K, np.where(d > backlash, np.maximum(0.0, K * (d - backlash) + c * vd), 0.0)

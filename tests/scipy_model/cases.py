"""The paper's cases (Table 2) as arguments of the scenarios, derived from the raw data.

:func:`gear_pair_params` takes what Table 2 prints (teeth, module, face width, pressure
angle, extra inertias, damping ratio) plus the operating point and the controller
bandwidth, and derives every number the equations need with
:mod:`~scipy_model.gear_formulas`; nothing is taken from ``pbmva_exudyn``.
"""

from __future__ import annotations

import math

from . import gear_formulas as g

DAMPING_BASES = ("gear_pair", "shafts")
"""Whose inertias form the m_eq of the mesh damping (DESIGN-NOTES sec. 2): the two gear
blanks alone (the paper's one-degree-of-freedom pair) or all inertia on each shaft."""

RUNUP_KEYS = ("J_b", "rb_a", "rb_b", "z_a", "eps", "k_ave", "c_mesh", "load_torque")
"""The arguments of :func:`~scipy_model.runup.simulate_runup` that a case fixes."""


def gear_pair_params(*, teeth: tuple[int, int], module: float, face_width: float, pressure_angle_deg: float = 20.0,
                     extra_inertia: tuple[float, float] = (0.0, 0.0), zeta: float,
                     damping_basis: str = "gear_pair", load_torque: float, speed_rpm: float,
                     bandwidth_hz: float = 2.0, controller_damping: float = 1.0, tmd=None,
                     density: float = g.STEEL_DENSITY, c_m: float = 0.8, c_r: float = 1.0,
                     c_b: float = 1.0) -> dict:
    """Keyword arguments of :func:`~scipy_model.nominal.simulate_nominal` (without ``t_end``).

    Parameters
    ----------
    teeth : (int, int)
        Teeth of the driver (shaft a, the controlled one) and the driven gear [-].
    module, face_width : float
        [m]; both gears alike, standard addendum, no profile shift.
    pressure_angle_deg : float
        [deg]
    extra_inertia : (float, float)
        Inertia besides the gear blank on shafts a and b [kg m^2].
    zeta : float
        Mesh damping ratio [-].
    damping_basis : {"gear_pair", "shafts"}
        See :data:`DAMPING_BASES`.
    load_torque : float
        On shaft b [N m].
    speed_rpm : float
        Reference speed of shaft a [rpm].
    bandwidth_hz, controller_damping : float
        PI tuning [Hz], [-] on the inertia reflected to shaft a, TMD included.
    tmd : (float, float, float), optional
        ``(J_t [kg m^2], K_t [N m/rad], c_t [N m s/rad])`` on shaft a, passed on.
    density : float
        Gear blank density [kg/m^3].
    c_m, c_r, c_b : float
        ISO 6336 factors C_M, C_R, C_B [-].

    Returns
    -------
    dict
        Also carries ``tmd``; the blank inertias are :func:`~scipy_model.gear_formulas.blank_inertia`.
    """
    if damping_basis not in DAMPING_BASES:
        raise ValueError(f"damping_basis must be one of {DAMPING_BASES}, got {damping_basis!r}")
    alpha = math.radians(pressure_angle_deg)
    z_a, z_b = teeth
    rb_a, rb_b = (g.base_radius(z, module, alpha) for z in teeth)
    blank_a, blank_b = (g.blank_inertia(z, module, face_width, density) for z in teeth)
    J_a, J_b = blank_a + extra_inertia[0], blank_b + extra_inertia[1]
    eps = g.contact_ratio(teeth, module, alpha)
    k_ave = g.average_mesh_stiffness(teeth, face_width, eps, c_m, c_r, c_b)
    damped = (blank_a, blank_b) if damping_basis == "gear_pair" else (J_a, J_b)
    # shaft b turns z_a / z_b as fast as shaft a; a TMD inertia turns with shaft a
    J_sys = J_a + J_b * (z_a / z_b) ** 2 + (0.0 if tmd is None else tmd[0])
    kp, ki = g.pi_gains(J_sys, bandwidth_hz, controller_damping)
    return dict(J_a=J_a, J_b=J_b, rb_a=rb_a, rb_b=rb_b, z_a=z_a, eps=eps, k_ave=k_ave,
                c_mesh=g.mesh_damping(zeta, k_ave, *damped, rb_a, rb_b),
                omega_ref=speed_rpm * 2.0 * math.pi / 60.0, load_torque=load_torque, kp=kp, ki=ki, tmd=tmd)


def wind_turbine_params(speed_rpm: float = 1000.0, load_torque: float = 15000.0, **changes) -> dict:
    """:func:`gear_pair_params` of the wind-turbine case (Table 2, right column, DESIGN-NOTES sec. 3).

    Driver: the 25-tooth pinion on the fast shaft with 1 kg m^2 of generator side; driven:
    the 120-tooth wheel with 85 kg m^2 of rotor side; m 8 mm, b 20 mm, zeta 0.707 of the
    gear pair, PI 2 Hz. ``changes`` override any other argument of :func:`gear_pair_params`.
    """
    case = dict(teeth=(25, 120), module=8e-3, face_width=0.020, pressure_angle_deg=20.0, extra_inertia=(1.0, 85.0),
                zeta=0.707, damping_basis="gear_pair", bandwidth_hz=2.0)
    return gear_pair_params(**(case | changes), speed_rpm=speed_rpm, load_torque=load_torque)


def runup_params(params: dict) -> dict:
    """The arguments of :func:`~scipy_model.runup.simulate_runup` that ``params`` of a case fix."""
    return {k: params[k] for k in RUNUP_KEYS}

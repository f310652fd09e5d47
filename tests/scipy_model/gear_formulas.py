"""Hand formulas of a standard spur gear pair, written from DESIGN-NOTES sec. 1-4 alone.

Nothing here comes from ``pbmva_exudyn``: the cross-check compares the package's resolved
mesh numbers with these, so a wrong tooth count, module or convention in the package fails
it. Scope: spur gears (helix angle 0), standard addendum ``m``, standard centre distance;
the ISO flexibility keeps the profile-shift terms of the standard.

Units: SI, except the ISO 6336 stiffnesses, which keep the standard's N/(mm um).
"""

from __future__ import annotations

import math

ISO_C = (0.04723, 0.15551, 0.25791, -0.00635, -0.11654, -0.00193, -0.24188, 0.00529, 0.00182)
"""C1..C9 of the ISO 6336-1 method B flexibility q' [mm um/N]."""

STEEL_DENSITY = 7700.0
"""Gear blank density of the paper's cases [kg/m^3]."""

N_PER_UM = 1e6
"""One N/um in N/m: c_gamma_alpha [N/(mm um)] times b [mm] is in N/um."""


def pitch_radius(teeth: int, module: float) -> float:
    """``r = m z / 2`` [m]."""
    return module * teeth / 2.0


def base_radius(teeth: int, module: float, pressure_angle: float) -> float:
    """``rb = m z cos(alpha) / 2`` [m]; ``pressure_angle`` alpha [rad]."""
    return pitch_radius(teeth, module) * math.cos(pressure_angle)


def contact_ratio(teeth: tuple[int, int], module: float, pressure_angle: float) -> float:
    """Transverse contact ratio of a standard pair, no profile shift [-].

    ``eps = (sqrt(ra1^2 - rb1^2) + sqrt(ra2^2 - rb2^2) - a sin(alpha)) / (pi m cos(alpha))``
    with tip radius ``ra = r + m`` and centre distance ``a = r1 + r2``.

    Parameters
    ----------
    teeth : (int, int)
        Teeth of the two gears [-].
    module : float
        m [m].
    pressure_angle : float
        alpha [rad].
    """
    path = -sum(pitch_radius(z, module) for z in teeth) * math.sin(pressure_angle)
    for z in teeth:
        tip = pitch_radius(z, module) + module
        path += math.sqrt(tip**2 - base_radius(z, module, pressure_angle) ** 2)
    return path / (math.pi * module * math.cos(pressure_angle))


def theoretical_single_stiffness(pinion_teeth: int, wheel_teeth: int, x_pinion: float = 0.0,
                                 x_wheel: float = 0.0) -> float:
    """ISO 6336-1 ``c'_th = 1 / q'`` of a spur pair [N/(mm um)].

    ``q' = C1 + C2/zn1 + C3/zn2 + C4 x1 + C5 x1/zn1 + C6 x2 + C7 x2/zn2 + C8 x1^2 + C9 x2^2``
    (spur gears: ``zn = z``).

    Parameters
    ----------
    pinion_teeth, wheel_teeth : int
        zn1 of the pinion, the gear with fewer teeth, and zn2 [-].
    x_pinion, x_wheel : float
        Profile shift coefficients x1, x2 [-].
    """
    if pinion_teeth > wheel_teeth:
        raise ValueError(f"the pinion has the fewer teeth: got {pinion_teeth} against {wheel_teeth}")
    c1, c2, c3, c4, c5, c6, c7, c8, c9 = ISO_C
    z1, z2, x1, x2 = pinion_teeth, wheel_teeth, x_pinion, x_wheel
    q = c1 + c2 / z1 + c3 / z2 + c4 * x1 + c5 * x1 / z1 + c6 * x2 + c7 * x2 / z2 + c8 * x1**2 + c9 * x2**2
    return 1.0 / q


def average_mesh_stiffness(teeth: tuple[int, int], face_width: float, eps: float, c_m: float = 0.8,
                           c_r: float = 1.0, c_b: float = 1.0) -> float:
    """``K_ave = c_gamma_alpha b`` of a spur pair without profile shift [N/m].

    ``c' = c'_th C_M C_R C_B`` (cos(beta) = 1), ``c_gamma_alpha = c' (0.75 eps + 0.25)``.

    Parameters
    ----------
    teeth : (int, int)
        Teeth of the two gears, in either order [-].
    face_width : float
        b [m].
    eps : float
        Contact ratio [-].
    c_m, c_r, c_b : float
        ISO 6336 theoretical, blank and basic-rack factors C_M, C_R, C_B [-].
    """
    single = theoretical_single_stiffness(min(teeth), max(teeth)) * c_m * c_r * c_b
    return single * (0.75 * eps + 0.25) * face_width * 1e3 * N_PER_UM


def blank_inertia(teeth: int, module: float, face_width: float, density: float = STEEL_DENSITY) -> float:
    """Solid disc of the pitch radius, ``J = rho pi b r^4 / 2`` [kg m^2].

    Parameters
    ----------
    teeth : int
        [-]
    module, face_width : float
        m, b [m].
    density : float
        rho [kg/m^3].
    """
    return density * math.pi * face_width * pitch_radius(teeth, module) ** 4 / 2.0


def equivalent_mass(J_a: float, J_b: float, rb_a: float, rb_b: float) -> float:
    """Mass of the mesh mode on the line of action, ``1 / (rb_a^2/J_a + rb_b^2/J_b)`` [kg]."""
    return 1.0 / (rb_a * rb_a / J_a + rb_b * rb_b / J_b)


def mesh_damping(zeta: float, k_ave: float, J_a: float, J_b: float, rb_a: float, rb_b: float) -> float:
    """``c = 2 zeta sqrt(K_ave m_eq)`` [N s/m].

    Parameters
    ----------
    zeta : float
        Damping ratio [-].
    k_ave : float
        Average mesh stiffness [N/m].
    J_a, J_b : float
        The inertias whose m_eq the ratio refers to [kg m^2]: the gear blanks or the shafts.
    rb_a, rb_b : float
        Base radii [m].
    """
    return 2.0 * zeta * math.sqrt(k_ave * equivalent_mass(J_a, J_b, rb_a, rb_b))


def pi_gains(inertia: float, bandwidth: float, damping_ratio: float = 1.0) -> tuple[float, float]:
    """PI speed gains ``(K_p [N m s/rad], K_i [N m/rad])``.

    ``K_p = 2 zeta_c J w_c``, ``K_i = J w_c^2``, ``w_c = 2 pi f_c``: the closed loop
    ``J s^2 + K_p s + K_i`` then has poles of natural frequency w_c and damping ratio zeta_c.

    Parameters
    ----------
    inertia : float
        J, all inertia reflected to the controlled shaft [kg m^2].
    bandwidth : float
        f_c [Hz].
    damping_ratio : float
        zeta_c [-].
    """
    w_c = 2.0 * math.pi * bandwidth
    return 2.0 * damping_ratio * inertia * w_c, inertia * w_c * w_c

"""Torsional tuned mass damper (TMD) with Den Hartog tuning, the PBMVA's benchmark.

The primary system is one torsional DOF (inertia ``J1``, stiffness ``k1`` to ground); the
TMD is an inertia ``J2`` joined to it by a spring ``K`` and a damper ``c``. Den Hartog's
equal-peak tuning (J. P. Den Hartog, Mechanical Vibrations, 1956) sets ``K`` and ``c`` from the mass ratio
``mu = J2 / J1`` and the primary frequency ``f0``.
"""

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

# Default search grid for the peaks: wide enough that both peaks and the locked resonance
# lie well inside it, fine enough that the sampled maximum brackets the true one.
_GRID_SPAN = 10.0
_GRID_POINTS = 8001


def _check_positive(name, value):
    if not np.isfinite(value) or value <= 0:
        raise ValueError(f"{name} must be finite and > 0, got {value!r}")
    return float(value)


def _check_non_negative(name, value):
    if not np.isfinite(value) or value < 0:
        raise ValueError(f"{name} must be finite and >= 0, got {value!r}")
    return float(value)


@dataclass(frozen=True)
class TmdTuning:
    """Den Hartog tuning of a torsional TMD.

    Attributes
    ----------
    mass_ratio : float
        ``mu = J_TMD / J_primary`` [-].
    primary_inertia : float
        Primary inertia reflected to the absorber's shaft [kg m^2].
    target_frequency : float
        Primary (excitation) frequency ``f0`` [Hz], e.g. ``order * speed_rpm / 60``.
    frequency : float
        TMD natural frequency ``f_TMD = f0 / (1 + mu)`` [Hz].
    damping_ratio : float
        ``zeta_opt = sqrt(3 mu / (8 (1 + mu)^3))`` [-], referred to ``J_TMD`` and the
        primary frequency: ``c = 2 zeta_opt J_TMD (2 pi f0)``.
    inertia : float
        ``J_TMD`` [kg m^2].
    stiffness : float
        ``K_TMD = J_TMD (2 pi f_TMD)^2`` [Nm/rad].
    damping : float
        ``c_TMD`` [Nms/rad].

    Examples
    --------
    >>> t = den_hartog(5.27, 416.67, mass_ratio=0.1)
    >>> round(t.frequency, 2)
    378.79
    """

    mass_ratio: float
    primary_inertia: float
    target_frequency: float
    frequency: float
    damping_ratio: float
    inertia: float
    stiffness: float
    damping: float

    def as_dict(self):
        """Tuning as a JSON-ready dict with unit-suffixed keys.

        Returns
        -------
        dict
            Keys ``mu``, ``J_primary_kg_m2``, ``f0_Hz``, ``f_tmd_Hz``, ``zeta_opt``,
            ``J_tmd_kg_m2``, ``k_tmd_Nm_per_rad``, ``c_tmd_Nms_per_rad``; float values.

        Examples
        --------
        >>> den_hartog(5.27, 416.67, mass_ratio=0.1).as_dict()["mu"]
        0.1
        """
        return {
            "mu": float(self.mass_ratio),
            "J_primary_kg_m2": float(self.primary_inertia),
            "f0_Hz": float(self.target_frequency),
            "f_tmd_Hz": float(self.frequency),
            "zeta_opt": float(self.damping_ratio),
            "J_tmd_kg_m2": float(self.inertia),
            "k_tmd_Nm_per_rad": float(self.stiffness),
            "c_tmd_Nms_per_rad": float(self.damping),
        }


def den_hartog(primary_inertia, target_frequency, *, inertia=None, mass_ratio=None):
    """Den Hartog equal-peak tuning for an undamped primary.

    Parameters
    ----------
    primary_inertia : float
        Primary inertia reflected to the absorber's shaft ``J_primary`` [kg m^2], > 0.
    target_frequency : float
        Frequency to suppress ``f0`` [Hz], > 0; the primary's natural frequency.
    inertia : float, optional
        TMD inertia ``J_TMD`` [kg m^2], > 0. Give exactly one of ``inertia`` and
        ``mass_ratio``.
    mass_ratio : float, optional
        ``mu = J_TMD / J_primary`` [-], > 0.

    Returns
    -------
    TmdTuning

    Examples
    --------
    Wind-turbine case, order 25 at 1000 rpm; the paper's J_TMD = 0.9378 kg m^2 gives its
    K_TMD = 4.638e6 Nm/rad within 0.2 %:

    >>> j1 = reflected_inertia({"fast": 1.0242, "slow": 97.84}, {"fast": 1.0, "slow": 25 / 120})
    >>> t = den_hartog(j1, 25 * 1000 / 60, inertia=0.9378)
    >>> round(t.stiffness / 1e6, 3), round(t.damping)
    (4.632, 992)
    """
    primary_inertia = _check_positive("primary_inertia", primary_inertia)
    target_frequency = _check_positive("target_frequency", target_frequency)
    if (inertia is None) == (mass_ratio is None):
        raise ValueError(
            "give exactly one of inertia and mass_ratio, got "
            f"inertia={inertia!r}, mass_ratio={mass_ratio!r}"
        )
    if inertia is not None:
        inertia = _check_positive("inertia", inertia)
        mass_ratio = inertia / primary_inertia
    else:
        mass_ratio = _check_positive("mass_ratio", mass_ratio)
        inertia = mass_ratio * primary_inertia
    frequency = target_frequency / (1.0 + mass_ratio)
    omega_tmd = 2.0 * np.pi * frequency
    return TmdTuning(
        mass_ratio=mass_ratio,
        primary_inertia=primary_inertia,
        target_frequency=target_frequency,
        frequency=frequency,
        damping_ratio=float(np.sqrt(3.0 * mass_ratio / (8.0 * (1.0 + mass_ratio) ** 3))),
        inertia=inertia,
        stiffness=inertia * omega_tmd**2,
        damping=float(
            2.0 * inertia * omega_tmd * np.sqrt(3.0 * mass_ratio / (8.0 * (1.0 + mass_ratio)))
        ),
    )


def reflected_inertia(inertias_by_shaft, ratios_to_absorber_shaft):
    """Total inertia seen from the absorber's shaft through rigid gear ratios.

    Parameters
    ----------
    inertias_by_shaft : dict[str, float]
        Inertia on each shaft [kg m^2], > 0.
    ratios_to_absorber_shaft : dict[str, float]
        Speed ratio ``omega_shaft / omega_absorber`` [-] for the same keys, nonzero
        (1 for the absorber's own shaft).

    Returns
    -------
    float
        ``sum J_i (omega_i / omega_abs)^2`` [kg m^2].

    Examples
    --------
    >>> j = reflected_inertia({"fast": 1.0242, "slow": 97.84}, {"fast": 1.0, "slow": 25 / 120})
    >>> round(j, 4)
    5.2707
    """
    if set(inertias_by_shaft) != set(ratios_to_absorber_shaft):
        raise ValueError(
            "inertias_by_shaft and ratios_to_absorber_shaft need the same shafts, got "
            f"{sorted(inertias_by_shaft)} and {sorted(ratios_to_absorber_shaft)}"
        )
    total = 0.0
    for shaft, inertia in inertias_by_shaft.items():
        _check_positive(f"inertias_by_shaft[{shaft!r}]", inertia)
        ratio = ratios_to_absorber_shaft[shaft]
        if not np.isfinite(ratio) or ratio == 0:
            raise ValueError(
                f"ratios_to_absorber_shaft[{shaft!r}] must be finite and nonzero, got {ratio!r}"
            )
        total += inertia * ratio**2
    return float(total)


def _check_two_dof(primary_inertia, primary_stiffness, tmd_inertia, tmd_stiffness,
                   tmd_damping, primary_damping):
    return (
        _check_positive("primary_inertia", primary_inertia),
        _check_positive("primary_stiffness", primary_stiffness),
        _check_positive("tmd_inertia", tmd_inertia),
        _check_positive("tmd_stiffness", tmd_stiffness),
        _check_non_negative("tmd_damping", tmd_damping),
        _check_non_negative("primary_damping", primary_damping),
    )


def _receptance(j1, k1, j2, k2, c2, c1, frequency):
    omega = 2.0 * np.pi * np.asarray(frequency, dtype=float)
    primary = k1 - j1 * omega**2 + 1j * omega * c1
    coupling = k2 + 1j * omega * c2
    # det = (primary + coupling)(coupling - j2 w^2) - coupling^2, expanded so that a very
    # stiff or very damped coupling does not cancel catastrophically.
    det = primary * coupling - (primary + coupling) * j2 * omega**2
    return (coupling - j2 * omega**2) / det


def frequency_response(primary_inertia, primary_stiffness, tmd_inertia, tmd_stiffness,
                       tmd_damping, frequency, primary_damping=0.0):
    """Receptance of the primary DOF under a harmonic torque on the primary.

    Parameters
    ----------
    primary_inertia : float
        ``J1`` [kg m^2], > 0.
    primary_stiffness : float
        ``k1``, primary stiffness to ground [Nm/rad], > 0.
    tmd_inertia : float
        ``J2`` [kg m^2], > 0.
    tmd_stiffness : float
        ``K`` between primary and TMD [Nm/rad], > 0.
    tmd_damping : float
        ``c`` between primary and TMD [Nms/rad], >= 0.
    frequency : float or array_like
        Excitation frequency [Hz].
    primary_damping : float, optional
        ``c1``, primary damping to ground [Nms/rad], >= 0.

    Returns
    -------
    numpy.ndarray
        Complex ``X1 / T`` [rad/Nm], shaped like ``frequency``.

    Examples
    --------
    >>> x = frequency_response(1.0, 1e4, 0.1, 1e3, 1.0, [0.0, 10.0])
    >>> np.round(np.abs(x) * 1e4, 3)  # static receptance 1 / k1
    array([1.   , 1.851])
    """
    checked = _check_two_dof(primary_inertia, primary_stiffness, tmd_inertia,
                             tmd_stiffness, tmd_damping, primary_damping)
    return _receptance(*checked, frequency)


def _grid_around_peaks(j1, k1, j2, k2):
    # Undamped natural frequencies of the 2-DOF system (c = 0) bound the peaks from
    # outside; the locked resonance sqrt(k1 / (j1 + j2)) is where they merge as c -> inf.
    a = j1 * j2
    b = -(j1 * k2 + j2 * (k1 + k2))
    c = k1 * k2
    disc = np.sqrt(b * b - 4.0 * a * c)
    omega_sq = np.array([(-b - disc) / (2.0 * a), (-b + disc) / (2.0 * a), k1 / (j1 + j2)])
    f_n = np.sqrt(omega_sq) / (2.0 * np.pi)
    return np.concatenate(
        ([0.0], np.geomspace(f_n.min() / _GRID_SPAN, f_n.max() * _GRID_SPAN, _GRID_POINTS))
    )


def peak_amplification(primary_inertia, primary_stiffness, tmd_inertia, tmd_stiffness,
                       tmd_damping, frequency=None, primary_damping=0.0):
    """Largest dynamic amplification ``max_f |X1(f)| k1`` of the primary.

    Each local maximum of ``|X1|`` on the grid is refined by a bounded scalar search
    between its grid neighbours, which bracket the true peak of a unimodal resonance, so
    the result does not depend on the grid spacing.

    Parameters
    ----------
    primary_inertia, primary_stiffness, tmd_inertia, tmd_stiffness, tmd_damping : float
        As in :func:`frequency_response`.
    frequency : array_like, optional
        Increasing frequencies [Hz] to search; the maximum is refined only inside this
        range. By default a grid spanning a factor 10 beyond the natural frequencies.
    primary_damping : float, optional
        ``c1`` [Nms/rad], >= 0.

    Returns
    -------
    float
        Peak amplification [-]; ``inf`` when the system has no damping at all.

    Examples
    --------
    Den Hartog's classical estimate is ``sqrt(1 + 2 / mu)`` (3.317 for ``mu = 0.2``):

    >>> t = den_hartog(1.0, 100.0, mass_ratio=0.2)
    >>> k1 = (2 * np.pi * 100.0) ** 2
    >>> round(peak_amplification(1.0, k1, t.inertia, t.stiffness, t.damping), 2)
    3.33
    """
    j1, k1, j2, k2, c2, c1 = _check_two_dof(primary_inertia, primary_stiffness,
                                            tmd_inertia, tmd_stiffness, tmd_damping,
                                            primary_damping)
    if c1 == 0.0 and c2 == 0.0:
        return float("inf")
    if frequency is None:
        grid = _grid_around_peaks(j1, k1, j2, k2)
    else:
        grid = np.asarray(frequency, dtype=float).ravel()
        if grid.size == 0 or np.any(np.diff(grid) <= 0) or np.any(grid < 0):
            raise ValueError(
                f"frequency must be non-empty, >= 0 and strictly increasing, got {frequency!r}"
            )

    def magnitude(f):
        return np.abs(_receptance(j1, k1, j2, k2, c2, c1, f))

    sampled = magnitude(grid)
    inner = np.flatnonzero((sampled[1:-1] >= sampled[:-2]) & (sampled[1:-1] >= sampled[2:])) + 1
    best = sampled.max()
    for i in inner:
        result = minimize_scalar(
            lambda f: -magnitude(f),
            bounds=(grid[i - 1], grid[i + 1]),
            method="bounded",
            options={"xatol": 1e-10 * grid[i + 1]},
        )
        best = max(best, -result.fun)
    return float(best * k1)

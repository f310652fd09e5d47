"""The operating grid of a map design and the time shares of its points: a load spectrum.

Grids are fractions of nominal speed and torque (``--speeds 0.5,0.75,1.0``); weights are a
table ``[torque][speed]`` of operating-time shares, from a JSON file (:func:`read_load_spectrum`,
models/wind_turbine_load_spectrum.json) or derived from a Weibull wind and a power curve
(:func:`wind_load_spectrum`). Every ``check_*`` raises a one-line
:class:`~pbmva_exudyn.absorbers.design_options.OptionError` (a ValueError) naming option and value.

Example
-------
>>> check_grid("speeds", "0.5,0.75,1")
(0.5, 0.75, 1.0)
>>> check_weights([[1.0, 3.0]], (0.5, 1.0), (1.0,))
(0.25, 0.75)
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

import numpy as np

from ..drivetrain.files import model_schema as ms
from .design_options import OptionError

OBJECTIVES = ("weighted", "minimax")
"""Map objectives: time-weighted mean ratio, worst ratio."""

_GRID_TOLERANCE = 1e-9
"""Fractions of a weights file and of the grid asked for count as equal within this [-]."""


class LoadSpectrumError(ms.InputFileError):
    """A load-spectrum file that cannot be used; the one-line message names file, key and value."""


def check_grid(option: str, values) -> tuple:
    """Fractions of nominal speed or torque as distinct finite numbers > 0, or one-line OptionError.

    ``values`` is a sequence or the CLI text ``"0.5,0.75,1.0"``.
    """
    if isinstance(values, str):
        values = [v for v in values.split(",") if v.strip()]
    try:
        fractions = tuple(float(v) for v in values)
    except (TypeError, ValueError):
        raise OptionError(option, values, "must be a list of fractions of nominal like 0.5,0.75,1.0") from None
    if not fractions:
        raise OptionError(option, list(fractions), "needs at least one fraction of nominal")
    if not all(math.isfinite(v) and v > 0 for v in fractions):
        raise OptionError(option, list(fractions), "every fraction of nominal must be finite and > 0")
    if len(set(fractions)) != len(fractions):
        raise OptionError(option, list(fractions), "a fraction is given twice")
    return fractions


def check_objective(objective: str) -> str:
    if objective not in OBJECTIVES:
        raise OptionError("objective", objective, f"unknown map objective (known: {', '.join(OBJECTIVES)})")
    return objective


def check_weights(weights, speed_fractions, torque_fractions) -> tuple:
    """Weights as shares summing to 1, flat in :attr:`MapProblem.points` order (torque-major).

    ``weights`` is None (uniform) or a table ``[torque][speed]`` of non-negative numbers
    (operating-time shares or hours: they are normalised).
    """
    shape = (len(torque_fractions), len(speed_fractions))
    if weights is None:
        return tuple(np.full(shape[0] * shape[1], 1.0 / (shape[0] * shape[1])).tolist())
    try:
        table = np.asarray(weights, dtype=float)
    except (TypeError, ValueError):
        raise OptionError("weights", weights, "must be a table of numbers, rows torques, columns speeds") from None
    if table.shape != shape:
        raise OptionError("weights", table.shape, f"the table must have {shape[0]} rows (torques) and {shape[1]} "
                                                  "columns (speeds), as the grid")
    if not np.all(np.isfinite(table)) or np.any(table < 0):
        raise OptionError("weights", table.tolist(), "every weight must be finite and >= 0")
    if table.sum() <= 0:
        raise OptionError("weights", table.tolist(), "at least one weight must be > 0")
    return tuple((table / table.sum()).ravel().tolist())


@dataclass(frozen=True)
class LoadSpectrum:
    """Operating-time shares on a speed x torque grid of fractions of nominal.

    Attributes
    ----------
    speed_fractions, torque_fractions : tuple of float
        [-]
    shares : tuple of tuple of float
        ``shares[i][j]``: torque ``i``, speed ``j``; they sum to 1 [-].
    source : str
    derivation : dict
        The parameters of :func:`wind_load_spectrum` the shares came from (empty if none).
    """

    speed_fractions: tuple
    torque_fractions: tuple
    shares: tuple
    source: str = ""
    derivation: dict = field(default_factory=dict)

    def weights_for(self, speed_fractions, torque_fractions) -> tuple:
        """The shares as :func:`check_weights` gives them, for a grid that must be this one's.

        Raises
        ------
        OptionError
            Naming the grid that does not match.
        """
        for option, ours, asked in (("speeds", self.speed_fractions, speed_fractions),
                                    ("torques", self.torque_fractions, torque_fractions)):
            if len(ours) != len(asked) or not np.allclose(ours, asked, rtol=0.0, atol=_GRID_TOLERANCE):
                raise OptionError(option, list(asked), f"does not match the weights file's grid {list(ours)}")
        return check_weights(self.shares, speed_fractions, torque_fractions)


_SPECTRUM_SCHEMA = {"type": (str, True, None), "source": (str, False, None), "speed_fractions": (list, True, None),
                    "torque_fractions": (list, True, None), "shares": (list, True, None),
                    "derivation": (dict, False, None)}
_DERIVATION_SCHEMA = {key: (float, False, None) for key in ("mean_wind_m_s", "shape", "cut_in_m_s", "rated_m_s",
                                                            "cut_out_m_s", "min_speed_fraction")}


def read_load_spectrum(path) -> LoadSpectrum:
    """Read a load-spectrum JSON file (``"type": "load_spectrum"``, models/wind_turbine_load_spectrum.json).

    Keys: ``speed_fractions``, ``torque_fractions``, ``shares`` (rows torques, columns
    speeds), optional ``source`` and ``derivation`` (the keyword arguments of
    :func:`wind_load_spectrum` that give the shares).

    Raises
    ------
    LoadSpectrumError
        (a ValueError, one line) for a file that cannot be read or parsed, a bad grid, negative
        or mis-shaped shares.
    """
    text = ms.read_text_file(path, LoadSpectrumError)
    try:
        raw = json.loads(text)
    except (json.JSONDecodeError, RecursionError) as err:
        raise LoadSpectrumError(path, "(file)", ms.MISSING, f"not valid JSON: {err}") from None

    def fail(key, value, problem):
        raise LoadSpectrumError(path, key, value, problem)

    if not isinstance(raw, dict) or raw.get("type") != "load_spectrum":
        fail("type", raw.get("type") if isinstance(raw, dict) else raw, "must be 'load_spectrum'")
    table = ms.check_table(raw, _SPECTRUM_SCHEMA, "", fail)
    derivation = ms.check_table(table.get("derivation", {}), _DERIVATION_SCHEMA, "derivation", fail)
    try:
        speeds = check_grid("speed_fractions", table["speed_fractions"])
        torques = check_grid("torque_fractions", table["torque_fractions"])
        check_weights(table["shares"], speeds, torques)
    except OptionError as err:
        fail(err.option.replace("weights", "shares"), err.value, str(err).split(": ", 1)[1])
    shares = tuple(tuple(float(v) for v in row) for row in table["shares"])
    return LoadSpectrum(speeds, torques, shares, table.get("source", ""), derivation)


def wind_load_spectrum(speed_fractions, torque_fractions, mean_wind_m_s: float = 10.0, shape: float = 2.0,
                       cut_in_m_s: float = 3.0, rated_m_s: float = 11.4, cut_out_m_s: float = 25.0,
                       min_speed_fraction: float = 6.9 / 12.1) -> np.ndarray:
    """Operating-time shares ``[torque][speed]`` of a variable-speed wind turbine on a Weibull wind.

    The hub-height wind is Weibull with ``shape`` k and the scale
    ``C = mean / Gamma(1 + 1/k)`` (k = 2: the Rayleigh distribution of IEC 61400-1; class I
    has a mean of 10 m/s, class II 8.5 m/s). The turbine operates from cut-in to cut-out; the
    defaults are the NREL 5-MW reference turbine's (Jonkman et al., NREL/TP-500-38060, 2009):
    3, 11.4 and 25 m/s, rotor speed 6.9-12.1 rpm. The idealised power curve: below rated wind
    the rotor speed follows the wind at constant tip-speed ratio, ``s = v / v_rated``, not
    below ``min_speed_fraction``, with the power ``(v / v_rated)^3`` of rated (constant
    power coefficient); from rated wind on, rated speed and rated power. The torque fraction
    is power over speed, ``tau = (v / v_rated)^3 / s``. Each wind speed counts for the grid
    point nearest in speed and nearest in torque (the edges take what lies beyond them); the
    shares are of the operating time, so they sum to 1. docs/load_spectrum.md shows the
    arithmetic.

    Parameters
    ----------
    speed_fractions, torque_fractions : sequence of float
        The grid [-], of rated speed and rated torque.
    mean_wind_m_s, shape : float
        Annual mean wind [m/s] and Weibull shape [-].
    cut_in_m_s, rated_m_s, cut_out_m_s : float
        [m/s]
    min_speed_fraction : float
        Lowest rotor speed over rated [-].

    Example
    -------
    >>> shares = wind_load_spectrum((0.5, 0.75, 1.0), (0.25, 0.5, 0.75, 1.0))
    >>> round(float(shares.sum()), 12), round(float(shares[-1, -1]), 3)  # rated speed and torque
    (1.0, 0.435)
    """
    speeds, torques = np.sort(speed_fractions), np.sort(torque_fractions)
    scale = mean_wind_m_s / math.gamma(1.0 + 1.0 / shape)

    def cdf(v):
        return 1.0 - np.exp(-(np.asarray(v) / scale) ** shape)

    def operating_point(v):
        s = np.clip(v / rated_m_s, min_speed_fraction, 1.0)
        return s, np.minimum(v / rated_m_s, 1.0) ** 3 / s

    # the nearest grid point changes where speed or torque cross a midpoint between grid values:
    # both rise with the wind, so each midpoint is crossed once; the inverses give the wind speeds
    speed_edges = rated_m_s * (speeds[1:] + speeds[:-1]) / 2.0
    torque_mid = (torques[1:] + torques[:-1]) / 2.0
    knee = min_speed_fraction**2
    torque_edges = np.where(torque_mid < knee, rated_m_s * np.cbrt(torque_mid * min_speed_fraction),
                            rated_m_s * np.sqrt(torque_mid))
    edges = np.unique(np.clip(np.concatenate([[cut_in_m_s, cut_out_m_s], speed_edges, torque_edges]),
                              cut_in_m_s, cut_out_m_s))
    shares = np.zeros((len(torques), len(speeds)))
    for low, high in zip(edges[:-1], edges[1:]):
        s, t = operating_point(0.5 * (low + high))
        shares[np.argmin(np.abs(torques - t)), np.argmin(np.abs(speeds - s))] += cdf(high) - cdf(low)
    # rows and columns in the order asked for
    shares = shares[np.argsort(np.argsort(torque_fractions))][:, np.argsort(np.argsort(speed_fractions))]
    return shares / shares.sum()


def check_map_options(speeds, torques, weights=None, objective: str = "weighted") -> tuple:
    """The options of a map design checked, the weights file read: what a command line passes on.

    Parameters
    ----------
    speeds, torques : str or sequence of float
        ``--speeds``, ``--torques``: fractions of nominal [-].
    weights : str or Path, optional
        ``--weights``: a load-spectrum file (:func:`read_load_spectrum`) of exactly this grid;
        without it every point weighs the same.
    objective : str
        ``--objective``, one of :data:`OBJECTIVES`.

    Returns
    -------
    (speeds, torques, weights, source)
        The fractions, the flat shares (:func:`check_weights`) and where they came from.

    Raises
    ------
    ValueError
        One line naming the option (or the file and its key) and the value.
    """
    speeds, torques = check_grid("speeds", speeds), check_grid("torques", torques)
    check_objective(objective)
    if weights is None:
        return speeds, torques, check_weights(None, speeds, torques), "uniform"
    spectrum = read_load_spectrum(weights)
    try:
        shares = spectrum.weights_for(speeds, torques)
    except OptionError as err:
        raise OptionError("weights", str(weights), str(err)) from None
    return speeds, torques, shares, spectrum.source or str(weights)

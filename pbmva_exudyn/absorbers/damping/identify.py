"""The mesh damping ratio identified from a measured run-up order curve (``pbmva identify``).

A run-up's order curve, the amplitude of one order of the contact force against the drive speed
(``pbmva runup --json`` reports it in ``order_slices``), is shaped by the damping near every
resonance it crosses. The model's run-up is simulated with every mesh's damping ratio times a scale
``s`` (:func:`~pbmva_exudyn.drivetrain.plant.damping_models.scale_mesh_damping`), interpolated onto the
measured speeds, and ``s`` minimises the sum of squared log residuals ``log(model / measured)``: a
multiplicative measurement error weighs the same on the flanks as at the peak.

Cost: a run-up is the expensive part, so the fit is a bracket on a coarse grid of scales
(:data:`BRACKET`, five run-ups) and a bounded Brent search in ``log s`` between the grid neighbours of
the best (a handful more). The uncertainty is the linearised one: with the sensitivity
``J = d r / d log s`` by a central difference (two run-ups) and the residual variance
``sigma^2 = SSR / (N - 1)``, ``std(log s) = sigma / |J|``; the reported standard deviation of the
damping ratio is ``zeta std(log s)``.

Example
-------
>>> import tempfile, os
>>> path = os.path.join(tempfile.mkdtemp(), "m.csv")
>>> with open(path, "w") as f:
...     _ = f.write("speed_rpm,amplitude_N\\n700,15000\\n800,21000\\n900,18000\\n")
>>> read_order_curve(path)[1].tolist()
[15000.0, 21000.0, 18000.0]
"""

from __future__ import annotations

import csv
import io
import math

import numpy as np

from ...analysis.runup import runup_analysis
from ...drivetrain.description.settings import SolverSettings
from ...drivetrain.files import model_schema as ms
from ...drivetrain.plant.damping_models import damping_ratio, scale_mesh_damping
from ...drivetrain.plant.plant import resolve

BRACKET = (0.25, 0.5, 1.0, 2.0, 4.0)
"""Scales of the model's damping ratios the fit first simulates [-]."""

LOG_TOLERANCE = 2e-3
"""Brent's tolerance on ``log s`` [-]: 0.2 % of the damping ratio."""

SENSITIVITY_STEP = 0.02
"""Central-difference step in ``log s`` of the uncertainty [-]."""

COLUMNS = ("speed_rpm", "amplitude_N")


class MeasurementFileError(ms.InputFileError):
    """A measured order curve that cannot be used; the message names file, column and value."""


def read_order_curve(path) -> tuple:
    """Speeds [rpm] and order amplitudes [N] of a CSV with the columns ``speed_rpm,amplitude_N``.

    Raises
    ------
    MeasurementFileError
        For a file that cannot be read, a missing column, a value that is not a finite number (an
        amplitude >= 0, a speed > 0), speeds that do not rise, or fewer than 3 rows.
    """
    text = ms.read_text_file(path, MeasurementFileError)
    rows = list(csv.DictReader(io.StringIO(text)))
    header = rows[0].keys() if rows else next(csv.reader(io.StringIO(text)), [])
    for column in COLUMNS:
        if column not in header:
            raise MeasurementFileError(path, column, ms.MISSING, f"missing column (the columns: {', '.join(COLUMNS)})")
    values = {column: [] for column in COLUMNS}
    for i, row in enumerate(rows, 2):
        for column in COLUMNS:
            try:
                v = float(row[column])
            except (TypeError, ValueError):
                v = math.nan
            if not math.isfinite(v) or v < 0 or (column == "speed_rpm" and v == 0):
                raise MeasurementFileError(path, f"line {i}: {column}", row[column],
                                           "must be a finite number " + ("> 0" if column == "speed_rpm" else ">= 0"))
            values[column].append(v)
    speeds, amplitudes = np.array(values["speed_rpm"]), np.array(values["amplitude_N"])
    if len(speeds) < 3:
        raise MeasurementFileError(path, "(file)", f"{len(speeds)} rows", "needs at least 3 rows to fit a damping")
    if np.any(np.diff(speeds) <= 0):
        k = int(np.argmax(np.diff(speeds) <= 0)) + 3
        raise MeasurementFileError(path, f"line {k}: speed_rpm", float(speeds[k - 2]), "speeds must rise row by row")
    return speeds, amplitudes


def model_curve(model, scale: float, order: float, mesh=None, runup=None, controlled: bool = False) -> tuple:
    """The model's run-up order curve with every mesh's damping ratio times ``scale``: speeds [rpm], amplitudes [N]."""
    plant = scale_mesh_damping(model.drivetrain, scale)
    analysis = runup_analysis("identify", plant, model.operating_point, runup or model.runup,
                              model.controller if controlled else None, SolverSettings(dofs=model.dofs), mesh)
    return analysis.order_map.speed_rpm, analysis.order_map.slice(order)


def identify_damping(model, speeds_rpm, amplitudes_N, order: float, mesh: str | None = None, runup=None,
                     controlled: bool = False) -> dict:
    """Fit the mesh damping ratio to a measured run-up order curve (module docstring).

    Parameters
    ----------
    model : Model
        Its run-up (or ``runup``), operating point (load) and, with ``controlled``, its controller
        must be those of the measurement.
    speeds_rpm, amplitudes_N : array_like
        The measured curve: drive speeds [rpm] and the order's contact-force amplitude [N].
    order : float
        The order of the curve, counted on the drive shaft [-].
    mesh : str, optional
        The mesh whose contact force was measured (default the first).
    runup : RunupSettings, optional
    controlled : bool
        A PI-controlled run-up instead of the ideal speed source (``pbmva runup --controlled``).

    Returns
    -------
    dict
        ``damping_ratio`` (of ``mesh``), ``damping_ratio_std`` and ``interval_95`` (its linearised
        standard deviation and +-1.96 std), ``scale`` (on every mesh's damping ratio),
        ``model_damping_ratio``, ``rms_log_residual``, ``runups`` (simulated), ``points`` (used) and
        ``mesh``, ``order``.

    Raises
    ------
    ValueError
        For measured speeds outside the model's run-up, or a mesh or order the run-up does not hold.
    """
    from scipy.optimize import minimize_scalar

    speeds, measured = np.asarray(speeds_rpm, dtype=float), np.asarray(amplitudes_N, dtype=float)
    names = [p.name for p in resolve(model.drivetrain).meshes]
    if mesh is not None and mesh not in names:
        raise ValueError(f"--mesh {mesh!r}: not a mesh of {model.name!r} (meshes: {', '.join(names)})")
    cache = {}

    def residuals(log_scale):
        if log_scale not in cache:
            grid, curve = model_curve(model, math.exp(log_scale), order, mesh, runup, controlled)
            # a controlled run-up's block speeds move a little with the damping: half a block is allowed
            margin = 0.5 * float(np.max(np.diff(grid))) if grid.size > 1 else 0.0
            if speeds.min() < grid.min() - margin or speeds.max() > grid.max() + margin:
                raise ValueError(f"measured speeds {speeds.min():.0f}-{speeds.max():.0f} rpm lie outside the model's "
                                 f"run-up order curve ({grid.min():.0f}-{grid.max():.0f} rpm): give the run-up of the "
                                 "measurement")
            floor = 1e-9 * max(float(np.max(measured)), 1.0)
            model_values = np.interp(speeds, grid, curve)
            cache[log_scale] = np.log(np.maximum(model_values, floor)) - np.log(np.maximum(measured, floor))
        return cache[log_scale]

    def ssr(log_scale):
        return float(np.sum(residuals(log_scale) ** 2))

    grid = [math.log(s) for s in BRACKET]
    k = int(np.argmin([ssr(x) for x in grid]))
    low, high = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
    best = minimize_scalar(ssr, bounds=(low, high), method="bounded", options={"xatol": LOG_TOLERANCE})
    x = float(best.x)
    sensitivity = (residuals(x + SENSITIVITY_STEP) - residuals(x - SENSITIVITY_STEP)) / (2 * SENSITIVITY_STEP)
    n = len(speeds)
    sigma = math.sqrt(ssr(x) / max(n - 1, 1))
    gain = float(np.sqrt(np.sum(sensitivity**2)))
    std_log = sigma / gain if gain > 0 else math.inf
    p = resolve(model.drivetrain).mesh(mesh or names[0])
    zeta0 = damping_ratio(p)
    zeta = zeta0 * math.exp(x)
    return {"damping_ratio": zeta, "damping_ratio_std": zeta * std_log,
            "interval_95": [zeta * math.exp(-1.96 * std_log), zeta * math.exp(1.96 * std_log)],
            "scale": math.exp(x), "model_damping_ratio": zeta0, "rms_log_residual": math.sqrt(ssr(x) / n),
            "runups": len(cache), "points": n, "mesh": p.name, "order": float(order)}


def identify(model, measured_path, order: float, mesh: str | None = None, json_path=None, runup=None,
             controlled: bool = False) -> dict:
    """``pbmva identify``: read the measured curve, fit (:func:`identify_damping`), write ``json_path``."""
    from ...files import write_json

    speeds, amplitudes = read_order_curve(measured_path)
    result = {"model": model.name, "measured": str(measured_path),
              **identify_damping(model, speeds, amplitudes, order, mesh, runup, controlled)}
    if json_path is not None:
        write_json(json_path, result)
    return result

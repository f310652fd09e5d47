"""Sweep and run-up analysis files: a :class:`~pbmva_exudyn.analysis.sweeps.Sweep` or a
:class:`~pbmva_exudyn.analysis.runup.RunupAnalysis` saved as JSON and loaded back.

Each file is the document of :mod:`pbmva_exudyn.file_format` (kind ``"sweep"`` or ``"runup"``)
around the object's ``to_json()`` layout, plus what that layout leaves out to rebuild the
object exactly (the nominal speed in rad/s; the run-up's orders, full order map and frequency
map). The loaders also read the headerless files of ``pbmva sweep --json`` and
``pbmva runup --json`` (format version 0; a run-up of those keeps its order slices only).
Saving is atomic.

Example
-------
>>> import tempfile
>>> from pbmva_exudyn.analysis.sweeps import Sweep
>>> point = {"speed_rpm": 1000.0, "contact_force_p2p_N": 35894.2, "order_amplitudes_N": {"25": 16372.1}}
>>> path = tempfile.mkdtemp() + "/sweep.json"
>>> save_sweep(Sweep((1.0,), (1.0,), 104.72, 15e3, {"original": [[point]]}), path)
>>> load_sweep(path).metric("original", "order_25").tolist()  # [N]
[16372.1]
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..drivetrain.description.settings import RPM
from ..file_format import decoding, document
from ..files import write_json
from ..signals.waterfall import FrequencyMap, OrderMap
from .runup import RunupAnalysis
from .sweeps import Sweep, finite_or_none


def save_sweep(sweep: Sweep, path):
    """Write a sweep (its :meth:`~pbmva_exudyn.analysis.sweeps.Sweep.to_json` and the exact
    nominal speed [rad/s]) as a JSON file with a header."""
    write_json(path, document("sweep", {**sweep.to_json(), "nominal_speed_rad_s": sweep.nominal_speed}))


def load_sweep(path) -> Sweep:
    """The sweep of a file of :func:`save_sweep` or of ``pbmva sweep --json``.

    Raises
    ------
    ValueError
        Naming the file, the key and the format version, for a file this version cannot read.
    """
    with decoding(path, "sweep", headerless=True) as data:
        settings = data["settings"]
        # every system is an object with its map; the other keys are settings and labels
        points = {name: value["map"]["points"] for name, value in data.items()
                  if isinstance(value, dict) and "map" in value}
        speed = data.get("nominal_speed_rad_s", settings["nominal_speed_rpm"] * RPM)
        return Sweep(tuple(settings["speed_fractions"]), tuple(settings["torque_fractions"]), speed,
                     settings["nominal_torque_Nm"], points, settings["wall_time_s"], settings["workers"])


def _rows(amplitude) -> list:
    """A 2-d array as JSON rows, NaN (an empty speed bin) as None."""
    return [finite_or_none(row) for row in amplitude]


def _map_array(rows) -> np.ndarray:
    return np.array([[np.nan if v is None else v for v in row] for row in rows], dtype=float)


def orders_only(analysis: RunupAnalysis) -> RunupAnalysis:
    """The analysis with its order maps cut to its orders and no frequency map: its order slices,
    metrics and settings in a file of a few kB."""
    def cut(omap):
        columns = [int(np.argmin(np.abs(omap.orders - o))) for o in analysis.orders]
        return OrderMap(omap.speed_rpm, omap.orders[columns], omap.amplitude[:, columns])
    return dataclasses.replace(analysis, order_map=cut(analysis.order_map), binned=cut(analysis.binned),
                               frequency_map=None)


def save_runup(analysis: RunupAnalysis, path):
    """Write a run-up analysis as a JSON file with a header: its
    :meth:`~pbmva_exudyn.analysis.runup.RunupAnalysis.to_json`, its orders, its whole order map
    and its frequency map (:func:`orders_only` cuts both out)."""
    data = {**analysis.to_json(), "orders": list(analysis.orders)}
    omap, fmap = analysis.order_map, analysis.frequency_map
    if not np.array_equal(omap.orders, analysis.orders):
        # a map of the sliced orders alone is its order slices, already in the file
        data["order_map"] = {"speed_rpm": omap.speed_rpm.tolist(), "orders": omap.orders.tolist(),
                             "amplitude_N": _rows(omap.amplitude)}
    if fmap is not None:
        data["frequency_map"] = {"speed_rpm": fmap.speed_rpm.tolist(), "frequency_Hz": fmap.frequency.tolist(),
                                 "amplitude_N": _rows(fmap.amplitude),
                                 "time_s": fmap.time.tolist()}
    write_json(path, document("runup", data))


def load_runup(path) -> RunupAnalysis:
    """The run-up analysis of a file of :func:`save_runup` or of ``pbmva runup --json`` (whose
    order map holds the sliced orders alone, and which has no frequency map); a file this
    version cannot read raises the ValueError of :func:`load_sweep`."""
    with decoding(path, "runup", headerless=True) as data:
        slices = data["order_slices"]
        orders = tuple(data.get("orders") or (float(o) for o in slices if o != "speed_rpm"))
        if "order_map" in data:
            m = data["order_map"]
            omap = OrderMap(np.array(m["speed_rpm"], dtype=float), np.array(m["orders"], dtype=float),
                            _map_array(m["amplitude_N"]))
        else:
            omap = OrderMap(np.array(slices["speed_rpm"], dtype=float), np.array(orders, dtype=float),
                            np.column_stack([np.asarray(slices[f"{o:g}"], dtype=float) for o in orders]))
        spectra = data["order_spectra"]
        binned = OrderMap(np.array(spectra["speed_rpm"], dtype=float), np.array(spectra["orders"], dtype=float),
                          _map_array(spectra["amplitude_N"]))
        f = data.get("frequency_map")
        fmap = None if f is None else FrequencyMap(np.array(f["speed_rpm"], dtype=float),
                                                   np.array(f["frequency_Hz"], dtype=float),
                                                   _map_array(f["amplitude_N"]), np.array(f["time_s"], dtype=float))
        return RunupAnalysis(data["system"], orders, omap, binned, fmap, data["metrics"], data["settings"])

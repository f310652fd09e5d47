"""Regression checks: the metrics of a new result against a reference, each within a tolerance.

A result to compare is a saved file or the object itself, of one of four kinds; every number
in it is a metric, named by the path of keys to it:

- ``result`` (:meth:`~pbmva_exudyn.drivetrain.results.results.Result.save`, NPZ or JSON, or the
  summary JSON of ``pbmva simulate --json``, :meth:`~pbmva_exudyn.drivetrain.results.results.Result.save_json`):
  per mesh its metrics (``stage/contact_force_p2p_N``, ``stage/order_amplitudes_N/25``), ``window_s``
  (the length of the evaluation window [s]) and the run's settings (``settings/step_s``,
  ``settings/ki_Nm_per_rad``, ...); a file's are the metrics saved in it, so the three formats of
  one run compare equal (the summary's bearing forces, which the other two do not hold, are left out);
- ``sweep`` (:func:`~pbmva_exudyn.analysis.analysis_files.save_sweep`): every point's metrics,
  ``original/15000Nm/900rpm/contact_force_p2p_N``;
- ``runup`` (:func:`~pbmva_exudyn.analysis.analysis_files.save_runup`): the analysis's metrics
  and settings, ``original/order_peaks_N/25``;
- ``design_table`` (:func:`~pbmva_exudyn.study.table_files.save_table`, the rows of
  :func:`~pbmva_exudyn.study.design_study.run_design_study`): every row's numbers under its
  orders, per order where a list runs over them: ``25+50/amplitudes_Nm/50``.

Timings (``solve_time_s``, ``wall_time_s``), text and booleans are not compared. A metric
name given to select metrics picks every metric whose path contains it as whole keys
(``contact_force_p2p_N``, ``order_amplitudes_N`` or ``order_amplitudes_N/25``). The reference
sets the metrics: one the new result lacks fails, one only the new result has is ignored
(so a reference stays valid when a later version adds metrics). A metric is within tolerance
when ``|value - reference| <= atol + rtol |reference|`` (two NaN match).

Example
-------
>>> rows = compare([{"orders": [25], "reduction_percent": 59.6}], [{"orders": [25], "reduction_percent": 59.4}],
...                rtol=0.0, atol=0.5)
>>> print(format_rows(rows, summary(rows)))
0 of 1 metrics out of tolerance (rtol 0, atol 0.5)
  metric                value  reference  difference  drift [%]  status
  25/reduction_percent   59.6       59.4         0.2     +0.337  ok
"""

from __future__ import annotations

import math
import os
import re
import shutil
from pathlib import Path

import numpy as np

from ..analysis.analysis_files import load_runup, load_sweep
from ..analysis.runup import RunupAnalysis
from ..analysis.sweeps import Sweep
from ..drivetrain.files.result_files import mesh_metrics, read_result_document
from ..drivetrain.results.results import Result
from ..file_format import read_json, reading
from ..files import write_atomic
from .table_files import load_table

KINDS = ("result", "sweep", "runup", "design_table")
"""The kinds of results that can be compared."""

UNCOMPARED = frozenset({"solve_time_s", "wall_time_s"})
"""Keys never compared: they time the machine, not the model."""


def _result_tree(metrics: dict, window, settings: dict) -> dict:
    return {**metrics, "window_s": window[1] - window[0], "settings": settings}


SUMMARY_KEYS = frozenset({"scenario", "model", "meshes", "window_s"})
"""Keys of a run's summary JSON that are not its settings."""

_BEARING_KEY = re.compile(r"(bearing|absorber_path)_(force_mean|force_p2p|order_amplitudes)_N")


def _is_summary(doc) -> bool:
    """Whether a JSON document is a run's summary (:meth:`Result.summary`, no header)."""
    return isinstance(doc, dict) and isinstance(doc.get("meshes"), dict) and isinstance(doc.get("window_s"), list) \
        and isinstance(doc.get("scenario"), str)


def _summary_tree(doc: dict) -> dict:
    """The tree of a run's summary, keyed as a saved result's: the summary repeats the first
    mesh's metrics and spreads the settings at its top level."""
    first = next(iter(doc["meshes"].values()), {})
    settings = {k: v for k, v in doc.items()
                if k not in SUMMARY_KEYS and k not in first and not _BEARING_KEY.fullmatch(k)}
    return _result_tree(doc["meshes"], doc["window_s"], settings)


def _tree(source) -> tuple[str, dict]:
    """``(kind, nested metrics)`` of a result object."""
    if isinstance(source, Result):
        return "result", _result_tree(mesh_metrics(source), source.window, source.settings)
    if isinstance(source, Sweep):
        return "sweep", {name: {f"{torque:g}Nm": {f"{speed:g}rpm": point for speed, point in zip(source.speed_rpm, row)}
                                for torque, row in zip(source.torque_Nm, rows)} for name, rows in source.points.items()}
    if isinstance(source, RunupAnalysis):
        return "runup", {source.name: {**source.metrics, "settings": source.settings}}
    if isinstance(source, list):
        return "design_table", {"+".join(map(str, row["orders"])): _by_order(row) for row in source}
    raise ValueError(f"cannot compare a {type(source).__name__}: need a Result, Sweep, RunupAnalysis, design-table "
                     "rows or the path of a saved one")


def _by_order(row: dict) -> dict:
    """A design-table row with every list that runs over its orders keyed by order, so that a
    row of other orders compares order by order, not position by position."""
    orders = [str(o) for o in row["orders"]]
    return {key: dict(zip(orders, value)) if isinstance(value, list) and len(value) == len(orders) else value
            for key, value in row.items() if key != "orders"}


def file_kind(path) -> str:
    """The kind of a saved result: from its header, or, for a JSON file without one (format
    version 0), from its layout."""
    if Path(path).suffix.lower() == ".npz":
        return "result"
    doc = read_json(path)
    if isinstance(doc, dict) and isinstance(doc.get("header"), dict):
        kind = doc["header"].get("kind")
        if kind not in KINDS:
            raise ValueError(f"{path}: kind = {kind!r}: none of {', '.join(KINDS)}")
        return kind
    if isinstance(doc, list):
        return "design_table"
    if _is_summary(doc):
        return "result"
    if isinstance(doc, dict) and "order_slices" in doc:
        return "runup"
    if isinstance(doc, dict) and isinstance(doc.get("settings"), dict) and "speed_fractions" in doc["settings"]:
        return "sweep"
    raise ValueError(f"{path}: header: missing, and the layout is none of a run summary (simulate --json), sweep, "
                     "run-up or design table")


def read_metrics(source) -> tuple[str, dict]:
    """``(kind, {metric path: value})`` of a result object or a saved file."""
    if isinstance(source, (str, os.PathLike)):
        kind = file_kind(source)
        if kind == "result" and Path(source).suffix.lower() == ".json" and _is_summary(doc := read_json(source)):
            with reading(source, "summary", 0):
                tree = _summary_tree(doc)
        elif kind == "result":
            doc = read_result_document(source)
            with reading(source, "result", doc["header"]["format_version"]):
                p = doc["result"]
                tree = _result_tree(p["metrics"], p["window_s"], p["settings"])
        else:
            kind, tree = _tree({"sweep": load_sweep, "runup": load_runup, "design_table": load_table}[kind](source))
    else:
        kind, tree = _tree(source)
    return kind, _flatten(tree)


def _flatten(tree, prefix: str = "") -> dict:
    out = {}
    for key, value in tree.items():
        path = f"{prefix}{key}"
        if key in UNCOMPARED:
            continue
        if isinstance(value, dict):
            out.update(_flatten(value, path + "/"))
        elif isinstance(value, (list, tuple)):
            out.update(_flatten(dict(enumerate(value)), path + "/"))
        elif isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_)):
            out[path] = float(value)
    return out


def describe(source) -> str:
    """How a message names a result: a path quoted, an object by its type."""
    return repr(str(source)) if isinstance(source, (str, os.PathLike)) else f"the {type(source).__name__}"


def _select(reference: dict, metrics, label: str) -> list:
    if metrics is None:
        return list(reference)
    chosen = {}
    for name in [metrics] if isinstance(metrics, str) else metrics:
        hits = [key for key in reference if f"/{name}/" in f"/{key}/"]
        if not hits:
            raise ValueError(f"{label}: metric {name!r} is none of its {len(reference)} metrics "
                             f"({', '.join(list(reference)[:4])}, ...)")
        chosen.update(dict.fromkeys(hits))
    return list(chosen)


def _row(metric, value, reference, rtol, atol) -> dict:
    row = {"metric": metric, "value": value, "reference": reference, "difference": None, "drift": None,
           "rtol": rtol, "atol": atol}
    if value is None:
        return {**row, "ok": False}
    if math.isnan(value) or math.isnan(reference):
        return {**row, "ok": math.isnan(value) and math.isnan(reference)}
    difference = value - reference
    drift = difference / abs(reference) if reference else (0.0 if value == reference else math.inf)
    return {**row, "difference": difference, "drift": drift, "ok": abs(difference) <= atol + rtol * abs(reference)}


def compare(new, reference, rtol: float = 0.005, metrics=None, atol: float = 0.0) -> list:
    """Rows of the metrics of ``reference`` (or those named) against those of ``new``.

    Parameters
    ----------
    new, reference
        Result objects (Result, Sweep, RunupAnalysis, design-table rows) or paths of saved ones,
        of one kind.
    rtol : float
        Relative tolerance [-].
    metrics : str or sequence of str, optional
        Metric names (see the module docstring); default every metric of ``reference``.
    atol : float
        Absolute tolerance [unit of each metric].

    Returns
    -------
    list of dict
        Per metric: ``metric``, ``value`` (None when ``new`` lacks it), ``reference``,
        ``difference``, ``drift`` (difference over ``|reference|`` [-]), ``rtol``, ``atol``, ``ok``.

    Raises
    ------
    ValueError
        For bad input: an unreadable file, kinds that differ, a metric name that names none,
        a reference without metrics, a bad tolerance.
    """
    for name, value in (("rtol", rtol), ("atol", atol)):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not value >= 0 or math.isinf(value):
            raise ValueError(f"{name} = {value!r}: must be a finite number >= 0")
    new_kind, values = read_metrics(new)
    kind, expected = read_metrics(reference)
    if new_kind != kind:
        raise ValueError(f"{describe(new)} is a {new_kind}, {describe(reference)} a {kind}: they cannot be compared")
    keys = _select(expected, metrics, describe(reference))
    if not keys:
        raise ValueError(f"{describe(reference)}: holds no metrics to compare")
    return [_row(key, values.get(key), expected[key], rtol, atol) for key in keys]


def check_files(new, reference, rtol: float = 0.005, metrics=None, atol: float = 0.0) -> tuple[list, bool]:
    """``(rows, ok)``: :func:`compare` of two saved results, ``ok`` when every metric is within tolerance.

    Raises
    ------
    ValueError
        For bad input (see :func:`compare`).
    """
    rows = compare(new, reference, rtol, metrics, atol)
    return rows, all(r["ok"] for r in rows)


def _number(value) -> str:
    return "-" if value is None else f"{value:.8g}"


def summary(rows) -> str:
    """``"N of M metrics out of tolerance (rtol R, atol A)"`` for rows of :func:`compare`."""
    bad = sum(not r["ok"] for r in rows)
    tolerance = f"rtol {rows[0]['rtol']:g}" + (f", atol {rows[0]['atol']:g}" if rows[0]["atol"] else "")
    return f"{bad} of {len(rows)} metrics out of tolerance ({tolerance})"


def format_rows(rows, title: str = "") -> str:
    """The table of rows of :func:`compare`: a title line, then metric, value, reference,
    difference, drift [%] and status (``ok``, ``OUT`` of tolerance, ``MISSING`` in the new result)."""
    header = ("metric", "value", "reference", "difference", "drift [%]", "status")
    cells = [(r["metric"], _number(r["value"]), _number(r["reference"]), _number(r["difference"]),
              "-" if r["drift"] is None else f"{100 * r['drift']:+.3f}",
              "ok" if r["ok"] else "MISSING" if r["value"] is None else "OUT") for r in rows]
    widths = [max(len(h), *(len(c[i]) for c in cells)) for i, h in enumerate(header)]

    def line(cells):
        return "  " + "  ".join(c.ljust(w) if i in (0, 5) else c.rjust(w)
                                for i, (c, w) in enumerate(zip(cells, widths))).rstrip()
    return "\n".join([title] * bool(title) + [line(header)] + [line(c) for c in cells])


def update_reference(new, reference) -> Path:
    """Copy a new result onto its reference, on purpose (atomic write).

    Raises
    ------
    ValueError
        When ``new`` is not a readable result, the suffixes differ, or an existing reference
        is of another kind (arguments swapped?) or unreadable.
    """
    new, reference = Path(new), Path(reference)
    kind = file_kind(new)
    read_metrics(new)
    if new.suffix.lower() != reference.suffix.lower():
        raise ValueError(f"{reference}: a {new.suffix or 'suffix-less'} file cannot replace it: the suffixes differ")
    if reference.exists() and file_kind(reference) != kind:
        raise ValueError(f"{reference}: is a {file_kind(reference)}, {new} a {kind}: not replaced")
    write_atomic(reference, lambda tmp: shutil.copyfile(new, tmp))
    return reference

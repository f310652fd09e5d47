"""Result files: a :class:`~pbmva_exudyn.drivetrain.results.results.Result` saved and loaded, no pickle.

A result file is an NPZ: every time history under its ``kind/name`` key (``time``,
``angles/fast``, ``contact_force/stage``, ...) and, as the 0-d string array ``header``, the
JSON document of :mod:`pbmva_exudyn.file_format` (kind ``"result"``) whose payload holds the
scenario, window, drive shaft and settings, the metrics of every mesh, the unit of every
array, the drivetrain description (every element a JSON object with its type name, see
:func:`encode_description`) and its hash, the resolved meshes (their stiffness-ramp widths
and, to notice a change of the physics, ``K_ave``, damping and contact ratio), the initial
state and the package versions. A path ending in ``.json`` keeps the document alone: the
metrics a regression test compares, a few kB.

Loading rebuilds the description's frozen dataclasses and its meshes with
:func:`~pbmva_exudyn.drivetrain.plant.mesh_resolution.resolve_meshes`, with the saved ramp widths put back,
so the loaded result's ``metrics()`` are the saved ones, as long as this version resolves the
meshes as the one that saved them did (a warning says when it does not).

Example
-------
>>> from pbmva_exudyn.drivetrain.files.model_file import load_model
>>> dt = load_model("wind_turbine").drivetrain
>>> decode_description(encode_description(dt)) == dt
True
>>> encode_description(dt)["elements"][0]["type"], len(drivetrain_hash(dt))
('Gear', 64)
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import warnings
import zipfile
from pathlib import Path

import numpy as np

from ..description import components as c
from ...file_format import document, parse_document, read_json, reading
from ...files import write_atomic, write_json
from ...gears.geometry import GearGeometry
from ..plant.mesh_resolution import resolve_meshes
from ..plant.lateral_model import lateral_mesh
from ..plant.statics import InitialState

UNITS = {"time": "s", "angles": "rad", "speeds": "rad/s", "contact_force": "N", "transmission_error": "m",
         "transmitted_torque": "Nm", "drive_torque": "Nm", "load_torque": "Nm", "absorber_torque": "Nm",
         "bearing_force": "N (Nm for moment_x, moment_y)"}
"""Unit of every kind of time history of a Result (the part of an array key before ``/``)."""

_TYPES = {cls.__name__: cls for cls in (*vars(c).values(), GearGeometry)
          if isinstance(cls, type) and dataclasses.is_dataclass(cls)}
"""The frozen dataclasses a description is made of, by type name."""

_MESH_NUMBERS = (("k_ave", "k_ave_N_per_m"), ("damping", "damping_Ns_per_m"), ("contact_ratio", "contact_ratio"))
"""Resolved mesh numbers kept in the file to tell whether this version resolves meshes as the
saving one did: (attribute of MeshParameters, key in the file)."""


def plain(value):
    """A JSON-ready copy: a dataclass becomes an object with its ``type`` name, tuples lists,
    numpy scalars and arrays Python numbers and lists."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {"type": type(value).__name__,
                **{f.name: plain(getattr(value, f.name)) for f in dataclasses.fields(value) if f.init}}
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def encode_description(drivetrain: c.Drivetrain) -> dict:
    """A drivetrain description as JSON: ``{"type": "Drivetrain", "name", "elements": [...]}``,
    every element ``{"type": "Gear", "name": ..., "geometry": {"type": "GearGeometry", ...}}``."""
    return plain(drivetrain)


def decode_description(data) -> c.Drivetrain:
    """The description of :func:`encode_description` rebuilt (JSON lists become tuples, as the
    frozen dataclasses hold them).

    Raises
    ------
    ValueError
        For an unknown type name or a field its class does not have.
    """
    if isinstance(data, list):
        return tuple(decode_description(v) for v in data)
    if not isinstance(data, dict):
        return data
    fields = {k: decode_description(v) for k, v in data.items() if k != "type"}
    name = data.get("type")
    if name not in _TYPES:
        raise ValueError(f"element type {name!r} is none of {sorted(_TYPES)}")
    try:
        return _TYPES[name](**fields)
    except TypeError as err:
        raise ValueError(f"{name}: {err}") from None


def _canonical_hash(encoded) -> str:
    return hashlib.sha256(json.dumps(encoded, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def drivetrain_hash(drivetrain: c.Drivetrain) -> str:
    """SHA-256 of the canonical JSON of a description (hex): equal descriptions, equal hashes."""
    return _canonical_hash(encode_description(drivetrain))


def mesh_metrics(result) -> dict:
    """Mesh name -> :meth:`~pbmva_exudyn.drivetrain.results.results.Result.metrics` of that mesh."""
    return {p.name: result.metrics(p.name) for p in result.meshes}


def result_document(result) -> dict:
    """The header document of a result (everything but the time histories), JSON-ready."""
    dt = result.drivetrain
    arrays = result.arrays()
    meshes = [{"name": p.name, "transition": p.transition, **{key: getattr(p, attr) for attr, key in _MESH_NUMBERS}}
              for p in result.meshes]
    return document("result", plain({
        "scenario": result.scenario, "drive_shaft": result.drive_shaft, "window_s": result.window,
        "settings": result.settings, "metrics": mesh_metrics(result),
        "units": {key: UNITS[key.split("/", 1)[0]] for key in arrays},
        "drivetrain": encode_description(dt), "drivetrain_hash": drivetrain_hash(dt), "meshes": meshes,
        "initial": None if result.initial is None else dataclasses.asdict(result.initial),
        # a thinned-out result's metrics are those of its full histories (Result.decimated)
        **({"decimated": True} if getattr(result, "saved_metrics", None) is not None else {})}))


def save_result(result, path, arrays: bool = True):
    """Save a result atomically: an NPZ with the header and the time histories (none if not
    ``arrays``), or, for a path ending in ``.json``, the header alone."""
    doc = result_document(result)
    if Path(path).suffix.lower() == ".json":
        write_json(path, doc)
        return

    def write(tmp):
        # a file object, so that numpy appends no ".npz" to a path that lacks it
        with open(tmp, "wb") as f:
            np.savez_compressed(f, header=np.array(json.dumps(doc)), **(result.arrays() if arrays else {}))
    write_atomic(path, write)


def _open_npz(path, arrays: bool):
    """``(header document, arrays or None)`` of a result NPZ."""
    try:
        with np.load(path, allow_pickle=False) as z:
            doc = json.loads(str(z["header"][()])) if "header" in z.files else None
            data = {key: z[key] for key in z.files if key != "header"} if arrays else None
    except OSError as err:
        raise ValueError(f"{path}: cannot be read: {err.strerror or err}") from None
    except (zipfile.BadZipFile, ValueError) as err:
        raise ValueError(f"{path}: not a result file: {err}") from None
    except EOFError:
        # numpy's answer to a file of 0 bytes
        raise ValueError(f"{path}: not a result file: it is empty (0 bytes)") from None
    if doc is None:
        raise ValueError(f"{path}: header: missing: an NPZ of bare time histories without the JSON header "
                         "cannot be loaded; save with Result.save")
    return doc, data


def read_result_document(path) -> dict:
    """The document ``{"header": ..., "result": payload}`` of a result file (NPZ or JSON),
    checked, without the arrays; ``doc["result"]["metrics"]`` are the saved metrics of every mesh."""
    doc = read_json(path) if Path(path).suffix.lower() == ".json" else _open_npz(path, arrays=False)[0]
    parse_document(path, doc, "result")
    return doc


def load_result(path) -> dict:
    """The fields of the :class:`~pbmva_exudyn.drivetrain.results.results.Result` saved in an NPZ.

    Raises
    ------
    ValueError
        Naming the file (and the key and version) for a file that is not a readable result, a
        ``.json`` file (it has no time histories) or a description that does not match its hash.
    """
    if Path(path).suffix.lower() == ".json":
        raise ValueError(f"{path}: a result file without time histories: read_result_document reads its metrics")
    doc, arrays = _open_npz(path, arrays=True)
    version, p = parse_document(path, doc, "result")
    if "time" not in arrays:
        raise ValueError(f"{path}: a result file without time histories (saved with keep='metrics'): "
                         "read_result_document reads its metrics")
    with reading(path, "result", version):
        if _canonical_hash(p["drivetrain"]) != p["drivetrain_hash"]:
            raise ValueError("drivetrain_hash: does not match the drivetrain description (edited?)")
        dt = decode_description(p["drivetrain"])
        saved = {m["name"]: m for m in p["meshes"]}
        meshes = [dataclasses.replace(q, transition=saved[q.name]["transition"]) for q in resolve_meshes(dt)]
        if p["settings"].get("dofs") == 6:
            # a 6-DOF run's meshes span their lateral approach too
            meshes = [lateral_mesh(q) for q in meshes]
        for q in meshes:
            changed = [f"{key} {getattr(q, attr):.10g}, saved {saved[q.name][key]:.10g}" for attr, key in _MESH_NUMBERS
                       if not math.isclose(getattr(q, attr), saved[q.name][key], rel_tol=1e-12)]
            if changed:
                warnings.warn(f"{path}: mesh {q.name!r} resolves differently in this version ({'; '.join(changed)}): "
                              "metrics() of the loaded result differ from the saved ones", stacklevel=3)
        series = {kind: {} for kind in UNITS if kind != "time"}
        for key, values in arrays.items():
            if key != "time":
                kind, name = key.split("/", 1)
                if kind == "bearing_force":
                    name, part = name.rsplit("/", 1)
                    series[kind].setdefault(name, {})[part] = values
                else:
                    series[kind][name] = values
        initial = p["initial"]
        return dict(scenario=p["scenario"], drivetrain=dt, time=arrays["time"], meshes=meshes, **series,
                    drive_shaft=p["drive_shaft"], window=tuple(p["window_s"]), settings=p["settings"],
                    initial=None if initial is None else InitialState(**initial),
                    saved_metrics=p["metrics"] if p.get("decimated") else None)

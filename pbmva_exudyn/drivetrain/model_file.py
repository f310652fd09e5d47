"""Model files: TOML in SI units (key names carry the unit), validated on load.

Every problem is one :class:`ModelFileError` naming the file, the key and the value, e.g.
``models/x.toml: gear[0].teeth = 3: must be an integer >= 5``. The keys are listed in the
README ("Model files") and in :data:`SCHEMA`.

Example
-------
>>> model = load_model("models/wind_turbine.toml")
>>> model.operating_point.speed_rpm
1000.0
"""

from __future__ import annotations

import importlib.resources
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

from . import components as c
from ..gears.geometry import GearGeometry
from ..gears.mesh_stiffness import CONTACT_RATIO_RANGE
from .settings import (RPM, AbsorberSettings, ControllerSettings, OperatingPoint, RunupSettings,
                       TmdSettings)


class ModelFileError(ValueError):
    """A model file that cannot be used; the message names file, key and value."""

    def __init__(self, path, key, value, problem):
        self.path, self.key, self.value, self.problem = str(path), key, value, problem
        shown = "" if value is _MISSING else f" = {value!r}"
        super().__init__(f"{self.path}: {key}{shown}: {problem}")


_MISSING = object()


def _positive(v):
    return None if v > 0 else "must be > 0"


def _non_negative(v):
    return None if v >= 0 else "must be >= 0"


def _teeth(v):
    return None if v >= 5 else "must be an integer >= 5"


def _pressure_angle(v):
    return None if 10.0 <= v <= 35.0 else "must be between 10 and 35 degrees"


def _contact_ratio(v):
    low, high = CONTACT_RATIO_RANGE
    return None if low <= v < high else f"must be in [{low}, {high}) where the Cai-Hayashi model holds"


def _helix(v):
    return None if 0.0 <= v < 45.0 else "must be in [0, 45) degrees"


def _damping_basis(v):
    return None if v in c.DAMPING_BASES else f"must be one of {', '.join(map(repr, c.DAMPING_BASES))}"


def _fraction(v):
    return None if 0.0 < v <= 1.0 else "must be in (0, 1]"


def _orders(v):
    return None if v and all(isinstance(n, int) and n >= 1 for n in v) else "must be a list of integers >= 1"


# key -> (type, required, check); int values are accepted where a float is asked.
SCHEMA = {
    "model": {"name": (str, True, None), "description": (str, False, None)},
    "gear": {
        "name": (str, True, None), "shaft": (str, True, None), "teeth": (int, True, _teeth),
        "module_m": (float, True, _positive), "face_width_m": (float, True, _positive),
        "pressure_angle_deg": (float, False, _pressure_angle), "helix_angle_deg": (float, False, _helix),
        "profile_shift": (float, False, None), "addendum_coefficient": (float, False, _positive),
        "dedendum_coefficient": (float, False, _positive), "density_kg_m3": (float, False, _positive),
        "inertia_kg_m2": (float, False, _positive),
    },
    "inertia": {"name": (str, True, None), "shaft": (str, True, None),
                "inertia_kg_m2": (float, True, _positive)},
    "mesh": {
        "name": (str, True, None), "driver": (str, True, None), "driven": (str, True, None),
        "damping_ratio": (float, True, _non_negative), "contact_ratio": (float, False, _contact_ratio),
        "basic_rack_factor": (float, False, _positive), "theoretical_factor": (float, False, _positive),
        "blank_factor": (float, False, _positive), "backlash_m": (float, False, _non_negative),
        "constant_stiffness": (bool, False, None), "damping_basis": (str, False, _damping_basis),
    },
    "shaft_spring": {"name": (str, True, None), "shaft_a": (str, True, None), "shaft_b": (str, True, None),
                     "stiffness_Nm_per_rad": (float, True, _positive),
                     "damping_Nms_per_rad": (float, False, _non_negative)},
    "magnetic_spring": {"name": (str, True, None), "shaft": (str, True, None),
                        "amplitude_Nm": (float, True, _non_negative), "pole_pairs": (int, True, _positive),
                        "phase_rad": (float, True, None), "rotor_inertia_kg_m2": (float, False, _non_negative)},
    "operating_point": {"drive_shaft": (str, True, None), "speed_rpm": (float, True, _positive),
                        "load_shaft": (str, True, None), "load_torque_Nm": (float, True, _non_negative)},
    "controller": {"bandwidth_Hz": (float, False, _positive), "damping_ratio": (float, False, _positive),
                   "kp_Nms_per_rad": (float, False, _non_negative), "ki_Nm_per_rad": (float, False, _non_negative)},
    "runup": {"end_speed_rpm": (float, False, _positive), "ramp_time_s": (float, False, _positive),
              "hold_time_s": (float, False, _non_negative)},
    "absorber": {"shaft": (str, False, None), "orders": (list, False, _orders),
                 "aspect_ratio": (float, False, _positive), "max_amplitude_Nm": (float, False, _positive),
                 "include_rotor_inertia": (bool, False, None)},
    "tmd": {"shaft": (str, False, None), "target_order": (float, True, _positive),
            "inertia_kg_m2": (float, False, _positive), "mass_ratio": (float, False, _positive),
            "variants": (dict, False, None)},
    "tmd_variant": {"inertia_kg_m2": (float, True, _positive), "stiffness_Nm_per_rad": (float, True, _positive),
                    "damping_Nms_per_rad": (float, True, _non_negative)},
}
_TABLES = {"model", "operating_point", "controller", "runup", "absorber", "tmd"}
_ARRAYS = {"gear", "inertia", "mesh", "shaft_spring", "magnetic_spring"}


@dataclass(frozen=True)
class Model:
    """A loaded model file: the drivetrain plant and the settings of its studies."""

    path: str
    name: str
    description: str
    drivetrain: c.Drivetrain
    operating_point: OperatingPoint
    controller: ControllerSettings
    runup: RunupSettings
    absorber: AbsorberSettings
    tmd: TmdSettings | None


class _Reader:
    """Checks one file's tables against :data:`SCHEMA`, raising at the first problem."""

    def __init__(self, path):
        self.path = path

    def fail(self, key, value, problem):
        raise ModelFileError(self.path, key, value, problem)

    def table(self, kind, data, label):
        if not isinstance(data, dict):
            self.fail(label, data, "must be a table")
        schema = SCHEMA[kind]
        for key in data:
            if key not in schema:
                self.fail(f"{label}.{key}", data[key], f"unknown key (known: {', '.join(schema)})")
        out = {}
        for key, (kind_type, required, check) in schema.items():
            name = f"{label}.{key}"
            if key not in data:
                if required:
                    self.fail(name, _MISSING, "missing required key")
                continue
            value = data[key]
            if kind_type is float and isinstance(value, int) and not isinstance(value, bool):
                value = float(value)
            if not isinstance(value, kind_type) or (kind_type is int and isinstance(value, bool)):
                self.fail(name, value, f"must be of type {kind_type.__name__}")
            if kind_type is float and not math.isfinite(value):
                self.fail(name, value, "must be finite")
            problem = check(value) if check else None
            if problem:
                self.fail(name, value, problem)
            out[key] = value
        return out

    def array(self, kind, data):
        if not isinstance(data, list):
            self.fail(kind, data, f"must be an array of tables ([[{kind}]])")
        return [self.table(kind, item, f"{kind}[{i}]") for i, item in enumerate(data)]


def _gear(d):
    optional = {"pressure_angle": math.radians(d.get("pressure_angle_deg", 20.0)),
                "helix_angle": math.radians(d.get("helix_angle_deg", 0.0))}
    for key, field in (("profile_shift", "profile_shift"), ("addendum_coefficient", "addendum_coefficient"),
                       ("dedendum_coefficient", "dedendum_coefficient"), ("density_kg_m3", "density")):
        if key in d:
            optional[field] = d[key]
    geometry = GearGeometry(teeth=d["teeth"], module=d["module_m"], face_width=d["face_width_m"], **optional)
    return c.Gear(d["name"], d["shaft"], geometry, d.get("inertia_kg_m2"))


def _elements(tables):
    yield from (_gear(d) for d in tables.get("gear", []))
    yield from (c.Inertia(d["name"], d["shaft"], d["inertia_kg_m2"]) for d in tables.get("inertia", []))
    for d in tables.get("mesh", []):
        yield c.GearMesh(d["name"], d["driver"], d["driven"], d["damping_ratio"],
                         contact_ratio=d.get("contact_ratio"), basic_rack_factor=d.get("basic_rack_factor"),
                         theoretical_factor=d.get("theoretical_factor", 0.8), blank_factor=d.get("blank_factor", 1.0),
                         backlash=d.get("backlash_m", 0.0), constant_stiffness=d.get("constant_stiffness", False),
                         damping_basis=d.get("damping_basis", "gear_pair"))
    for d in tables.get("shaft_spring", []):
        yield c.ShaftSpring(d["name"], d["shaft_a"], d["shaft_b"], d["stiffness_Nm_per_rad"],
                            d.get("damping_Nms_per_rad", 0.0))
    for d in tables.get("magnetic_spring", []):
        yield c.MagneticSpring(d["name"], d["shaft"], d["amplitude_Nm"], d["pole_pairs"], d["phase_rad"],
                               d.get("rotor_inertia_kg_m2", 0.0))


def _check_references(reader, tables):
    """Names that must point at shafts or gears of the drivetrain."""
    shafts = {d["shaft"] for kind in ("gear", "inertia") for d in tables.get(kind, [])}
    gears = {d["name"] for d in tables.get("gear", [])}
    for kind, keys in (("magnetic_spring", ("shaft",)), ("shaft_spring", ("shaft_a", "shaft_b"))):
        for i, d in enumerate(tables.get(kind, [])):
            for key in keys:
                if d[key] not in shafts:
                    reader.fail(f"{kind}[{i}].{key}", d[key],
                                f"no gear or inertia sits on this shaft (shafts: {sorted(shafts)})")
    for i, d in enumerate(tables.get("mesh", [])):
        for key in ("driver", "driven"):
            if d[key] not in gears:
                reader.fail(f"mesh[{i}].{key}", d[key], f"not a gear name (gears: {sorted(gears)})")
        if d["driver"] == d["driven"]:
            reader.fail(f"mesh[{i}].driven", d["driven"], "a gear cannot mesh with itself")
    for table, key in (("operating_point", "drive_shaft"), ("operating_point", "load_shaft"),
                       ("absorber", "shaft"), ("tmd", "shaft")):
        value = tables.get(table, {}).get(key)
        if value is not None and value not in shafts:
            reader.fail(f"{table}.{key}", value, f"not a shaft of the drivetrain (shafts: {sorted(shafts)})")


def _check_contact_ratios(reader, drivetrain, tables):
    """The Cai-Hayashi model covers one or two pairs in contact: check eps from geometry too."""
    from ..gears.geometry import contact_ratio

    low, high = CONTACT_RATIO_RANGE
    for i, d in enumerate(tables.get("mesh", [])):
        if "contact_ratio" in d:
            continue
        eps = contact_ratio(drivetrain[d["driver"]].geometry, drivetrain[d["driven"]].geometry)
        if not low <= eps < high:
            reader.fail(f"mesh[{i}]", f"contact ratio {eps:.4f} from geometry",
                        f"outside [{low}, {high}) where the Cai-Hayashi model holds; "
                        "set mesh.contact_ratio or change the gears")


def parse_model(text: str, path: str = "<string>") -> Model:
    """Parse and validate the TOML text of a model file."""
    reader = _Reader(path)
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        reader.fail("(file)", _MISSING, f"not valid TOML: {err}")
    for key in raw:
        if key not in _TABLES | _ARRAYS:
            reader.fail(key, _MISSING, f"unknown table (known: {', '.join(sorted(_TABLES | _ARRAYS))})")
    for required in ("model", "gear", "mesh", "operating_point"):
        if required not in raw:
            reader.fail(required, _MISSING, "missing required table")
    tables = {k: reader.array(k, v) if k in _ARRAYS else reader.table(k, v, k) for k, v in raw.items()}
    variants = {name: reader.table("tmd_variant", v, f"tmd.variants.{name}")
                for name, v in tables.get("tmd", {}).get("variants", {}).items()}
    _check_references(reader, tables)
    try:
        drivetrain = c.Drivetrain(tables["model"]["name"], tuple(_elements(tables)),
                                  tables["model"].get("description", ""))
    except ValueError as err:
        reader.fail("(drivetrain)", _MISSING, str(err))
    _check_contact_ratios(reader, drivetrain, tables)
    op = tables["operating_point"]
    operating_point = OperatingPoint(op["drive_shaft"], op["speed_rpm"] * RPM, op["load_shaft"], op["load_torque_Nm"])
    ctrl = tables.get("controller", {})
    controller = ControllerSettings(ctrl.get("bandwidth_Hz", 2.0), ctrl.get("damping_ratio", 1.0),
                                    ctrl.get("kp_Nms_per_rad"), ctrl.get("ki_Nm_per_rad"))
    ru = tables.get("runup", {})
    runup = RunupSettings(ru.get("end_speed_rpm", 1250.0) * RPM, ru.get("ramp_time_s", 4.0), ru.get("hold_time_s", 0.0))
    ab = tables.get("absorber", {})
    absorber = AbsorberSettings(ab.get("shaft", operating_point.drive_shaft), tuple(ab.get("orders", (25, 50, 75))),
                                ab.get("aspect_ratio", 1.0), ab.get("max_amplitude_Nm", 10e3),
                                ab.get("include_rotor_inertia", True))
    tmd = None
    if "tmd" in tables:
        t = tables["tmd"]
        if ("inertia_kg_m2" in t) == ("mass_ratio" in t):
            reader.fail("tmd", _MISSING, "give exactly one of inertia_kg_m2 and mass_ratio")
        tmd = TmdSettings(t.get("shaft", operating_point.drive_shaft), t["target_order"], t.get("inertia_kg_m2"),
                          t.get("mass_ratio"),
                          {n: (v["inertia_kg_m2"], v["stiffness_Nm_per_rad"], v["damping_Nms_per_rad"])
                           for n, v in variants.items()})
    return Model(str(path), drivetrain.name, drivetrain.description, drivetrain, operating_point, controller,
                 runup, absorber, tmd)


def load_model(path) -> Model:
    """Load and validate a model file.

    Parameters
    ----------
    path : str or Path
        A TOML file, or the name of a model shipped with the package
        (``"wind_turbine"``, ``"reference_gear_pair"``).

    Raises
    ------
    ModelFileError
        For any unreadable file, unknown or missing key, wrong type or non-physical value.
    """
    path = Path(path)
    if not path.exists() and path.suffix == "" and path.parent == Path("."):
        shipped = importlib.resources.files("pbmva_exudyn.models") / f"{path.name}.toml"
        if shipped.is_file():
            return parse_model(shipped.read_text(), f"{path.name}.toml (shipped)")
    try:
        text = path.read_text()
    except OSError as err:
        raise ModelFileError(path, "(file)", _MISSING, f"cannot be read: {err.strerror}") from None
    return parse_model(text, str(path))


def shipped_models() -> list[str]:
    """Names of the model files shipped with the package."""
    files = importlib.resources.files("pbmva_exudyn.models").iterdir()
    return sorted(f.name[:-5] for f in files if f.name.endswith(".toml"))

"""Model files: TOML in SI units (key names carry the unit), validated on load.

Every problem is one :class:`ModelFileError` naming the file, the key and the value, e.g.
``models/x.toml: gear[0].teeth = 3: must be in [5, 1000]``. The keys are listed in the
README ("Model files") and in :data:`SCHEMA`; every number has a physical :class:`Range`,
defined with its reason beside :data:`SCHEMA`, so that an accepted file resolves to finite,
positive stiffnesses and inertias and nothing overflows later. Beyond single values, loading
checks that names point at gears and shafts, that meshing gears fit each other (module,
pressure and helix angle, profile shifts, contact ratio) and the graph of
:class:`~pbmva_exudyn.drivetrain.components.Drivetrain`, with the key of the element at
fault.

Example
-------
>>> model = load_model("models/wind_turbine.toml")
>>> model.operating_point.speed_rpm
1000.0
"""

from __future__ import annotations

import importlib.resources
import json
import math
import re
import reprlib
import tomllib
from dataclasses import dataclass
from pathlib import Path

from . import components as c
from ..gears.geometry import GearGeometry, contact_ratio, working_pressure_angle
from ..gears.iso6336 import PROFILE_SHIFT_SUM_RANGE
from ..gears.mesh_stiffness import CONTACT_RATIO_RANGE
from .settings import (RPM, AbsorberSettings, ControllerSettings, OperatingPoint, RunupSettings,
                       TmdSettings)

MISSING = object()
"""The value of a key that is not there: an :class:`InputFileError` then shows no value."""

MAX_FILE_BYTES = 1 << 20
"""Largest model or absorber file read [B]: the shipped ones have 3 kB, and a cap keeps a wrong
path (``/dev/zero``, a data file) from filling the memory."""

# values are shown short: a message stays one readable line whatever the file holds
_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxstring, _REPR.maxother, _REPR.maxlist, _REPR.maxdict = 3, 60, 60, 8, 4


def _shown(value) -> str:
    """``value`` as a message shows it: its repr, cut short."""
    try:
        return _REPR.repr(value)
    except (ValueError, RecursionError):
        # an int beyond Python's 4300-digit conversion limit, a nest beyond the recursion limit
        return f"<{type(value).__name__} too large to show>"


def key_label(name: str) -> str:
    """A key as TOML (and JSON) writes it: bare when it can be, else quoted with its escapes (no raw newline)."""
    return name if re.fullmatch(r"[A-Za-z0-9_-]+", name) else json.dumps(name)


class InputFileError(ValueError):
    """An input file that cannot be used; the one-line message names file, key and value.

    Attributes
    ----------
    path, key : str
    value
        The value at fault, :data:`MISSING` for a missing key or a problem of the whole file.
    problem : str
    """

    def __init__(self, path, key, value, problem):
        self.path, self.key, self.value, self.problem = str(path), key, value, problem
        shown = "" if value is MISSING else f" = {_shown(value)}"
        super().__init__(f"{self.path}: {key}{shown}: {problem}")


class ModelFileError(InputFileError):
    """A model file that cannot be used; the message names file, key and value."""


def read_text_file(path, error=ModelFileError) -> str:
    """The UTF-8 text of a small input file.

    Parameters
    ----------
    path : str or Path
    error : type
        The :class:`InputFileError` class to raise.

    Raises
    ------
    InputFileError
        Of class ``error``, key ``(file)``, for a file that cannot be read, is larger than
        :data:`MAX_FILE_BYTES` or is not UTF-8 (with the line of the first bad byte).
    """
    try:
        with open(path, "rb") as f:
            data = f.read(MAX_FILE_BYTES + 1)
    except OSError as err:
        raise error(path, "(file)", MISSING, f"cannot be read: {err.strerror}") from None
    if len(data) > MAX_FILE_BYTES:
        raise error(path, "(file)", MISSING, f"is larger than {MAX_FILE_BYTES} bytes: not an input file")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        line = data[:err.start].count(b"\n") + 1
        raise error(path, "(file)", MISSING,
                    f"is not UTF-8 text: byte {data[err.start]:#04x} on line {line}") from None


@dataclass(frozen=True)
class Range:
    """The physical range of a number, ``low <= v <= high`` (strict at an ``open_`` end).

    Called with a value, it returns what is wrong with it, or None.

    Example
    -------
    >>> Range(5, 1000)(3)
    'must be in [5, 1000]'
    """

    low: float
    high: float
    open_low: bool = False
    open_high: bool = False

    def __call__(self, v):
        above = self.low < v if self.open_low else self.low <= v
        below = v < self.high if self.open_high else v <= self.high
        return None if above and below else f"must be in {self}"

    def __str__(self):
        return f"{'(' if self.open_low else '['}{self.low:g}, {self.high:g}{')' if self.open_high else ']'}"


# The ranges: wide enough for any gearbox from an instrument to a wind turbine (every shipped
# model lies well inside), narrow enough that no product or power of them overflows later.
TEETH = Range(5, 1000)  # fewer than 5 teeth leave no involute contact; 1000 exceeds the largest bull gears
MODULE = Range(1e-4, 0.1)  # [m]: 0.1 mm (instrument gears) to 100 mm (mill and kiln drives)
FACE_WIDTH = Range(1e-3, 2.0)  # [m]: 1 mm to the 2 m of the widest girth gears
PRESSURE_ANGLE = Range(10.0, 35.0)  # [deg]: the span of the basic-rack factor C_B of ISO 6336-1
HELIX_ANGLE = Range(0.0, 45.0, open_high=True)  # [deg]: helical gears stay below 45 deg
PROFILE_SHIFT = Range(-1.0, 2.0)  # [-]: per gear; the pair's sum must lie in PROFILE_SHIFT_SUM_RANGE
ADDENDUM = Range(0.5, 2.0)  # h_aP/m_n [-]: stub (0.8) to long-addendum (1.4) teeth, with margin
DEDENDUM = Range(0.5, 2.5)  # h_fP/m_n [-]: standard racks have 1.25; C_B stays positive up to 3.2
DENSITY = Range(1000.0, 20000.0)  # [kg/m^3]: plastics (about 1100) to tungsten alloys (about 19000)
INERTIA = Range(1e-9, 1e9)  # [kg m^2]: a miniature gear to beyond a wind-turbine rotor (about 1e8)
ROTOR_INERTIA = Range(0.0, INERTIA.high)  # [kg m^2]: 0 leaves a spring's rotor out
FACTOR = Range(0.1, 2.0)  # ISO 6336-1 factors C_B, C_M, C_R [-] lie near 1 (C_M 0.8, C_R down to about 0.7)
DAMPING_RATIO = Range(0.0, 10.0)  # [-]: meshes have 0.02-0.2; 10 is far beyond critical
BACKLASH = Range(0.0, 0.01)  # [m]: a tenth of the largest module
STIFFNESS = Range(1e-3, 1e13)  # [Nm/rad]: a hairspring to beyond a steel shaft 1 m thick, 0.1 m long (8e10)
DAMPING = Range(0.0, 1e12)  # [Nms/rad]: above 2 sqrt(k J) = 2e11, critical for the stiffest spring on 1e9 kg m^2
TORQUE = Range(0.0, 1e9)  # [Nm]: the largest drivetrains carry about 1e7 Nm
ORDER = Range(1, 1000)  # pole pairs and orders [-]: 40 times the wind turbine's first mesh order
PHASE = Range(-1000.0, 1000.0)  # [rad]: any phase is one in (-pi, pi] plus turns; the bound keeps sin's digits
SPEED = Range(0.1, 1e5)  # [rpm]: a slow rotor to turbomachinery
DURATION = Range(0.0, 1e5)  # [s]: no run-up lasts a day
RAMP_TIME = Range(1e-3, DURATION.high)  # [s]: a shorter ramp is a jump in speed
BANDWIDTH = Range(1e-3, 1e4)  # [Hz]: the loop must stay below the mesh frequencies to leave the ripple
CONTROLLER_DAMPING = Range(0.0, 10.0, open_low=True)  # [-]: as DAMPING_RATIO, and the PI law needs > 0
ASPECT_RATIO = Range(0.01, 100.0)  # k_AR of eq. 11 [-]: a thin disc to a long cylinder
TARGET_ORDER = Range(0.01, 1000.0)  # [-]: as ORDER, fractional orders allowed
MASS_RATIO = Range(1e-4, 1.0)  # mu [-]: Den Hartog absorbers have 0.01-0.25; none outweighs its plant


def _contact_ratio(v):
    low, high = CONTACT_RATIO_RANGE
    return None if low <= v < high else f"must be in [{low}, {high}) where the Cai-Hayashi model holds"


def _damping_basis(v):
    return None if v in c.DAMPING_BASES else f"must be one of {', '.join(map(repr, c.DAMPING_BASES))}"


def _orders(v):
    if not v or not all(isinstance(n, int) and not isinstance(n, bool) and ORDER(n) is None for n in v):
        return f"must be a non-empty list of integers in {ORDER}"
    repeated = [n for i, n in enumerate(v) if n in v[:i]]
    return f"lists order {repeated[0]} twice: one spring per order" if repeated else None


# key -> (type, required, check); int values are accepted where a float is asked, and every
# float must be finite.
SCHEMA = {
    "model": {"name": (str, True, None), "description": (str, False, None)},
    "gear": {
        "name": (str, True, None), "shaft": (str, True, None), "teeth": (int, True, TEETH),
        "module_m": (float, True, MODULE), "face_width_m": (float, True, FACE_WIDTH),
        "pressure_angle_deg": (float, False, PRESSURE_ANGLE), "helix_angle_deg": (float, False, HELIX_ANGLE),
        "profile_shift": (float, False, PROFILE_SHIFT), "addendum_coefficient": (float, False, ADDENDUM),
        "dedendum_coefficient": (float, False, DEDENDUM), "density_kg_m3": (float, False, DENSITY),
        "inertia_kg_m2": (float, False, INERTIA),
    },
    "inertia": {"name": (str, True, None), "shaft": (str, True, None), "inertia_kg_m2": (float, True, INERTIA)},
    "mesh": {
        "name": (str, True, None), "driver": (str, True, None), "driven": (str, True, None),
        "damping_ratio": (float, True, DAMPING_RATIO), "contact_ratio": (float, False, _contact_ratio),
        "basic_rack_factor": (float, False, FACTOR), "theoretical_factor": (float, False, FACTOR),
        "blank_factor": (float, False, FACTOR), "backlash_m": (float, False, BACKLASH),
        "constant_stiffness": (bool, False, None), "damping_basis": (str, False, _damping_basis),
    },
    "shaft_spring": {"name": (str, True, None), "shaft_a": (str, True, None), "shaft_b": (str, True, None),
                     "stiffness_Nm_per_rad": (float, True, STIFFNESS),
                     "damping_Nms_per_rad": (float, False, DAMPING)},
    "magnetic_spring": {"name": (str, True, None), "shaft": (str, True, None),
                        "amplitude_Nm": (float, True, TORQUE), "pole_pairs": (int, True, ORDER),
                        "phase_rad": (float, True, PHASE), "rotor_inertia_kg_m2": (float, False, ROTOR_INERTIA)},
    "operating_point": {"drive_shaft": (str, True, None), "speed_rpm": (float, True, SPEED),
                        "load_shaft": (str, True, None), "load_torque_Nm": (float, True, TORQUE)},
    "controller": {"bandwidth_Hz": (float, False, BANDWIDTH), "damping_ratio": (float, False, CONTROLLER_DAMPING),
                   "kp_Nms_per_rad": (float, False, DAMPING),
                   "ki_Nm_per_rad": (float, False, Range(0.0, STIFFNESS.high))},
    "runup": {"end_speed_rpm": (float, False, SPEED), "ramp_time_s": (float, False, RAMP_TIME),
              "hold_time_s": (float, False, DURATION)},
    "absorber": {"shaft": (str, False, None), "orders": (list, False, _orders),
                 "aspect_ratio": (float, False, ASPECT_RATIO),
                 "max_amplitude_Nm": (float, False, Range(0.0, TORQUE.high, open_low=True)),
                 "include_rotor_inertia": (bool, False, None)},
    "tmd": {"shaft": (str, False, None), "target_order": (float, True, TARGET_ORDER),
            "inertia_kg_m2": (float, False, INERTIA), "mass_ratio": (float, False, MASS_RATIO),
            "variants": (dict, False, None)},
    "tmd_variant": {"inertia_kg_m2": (float, True, INERTIA), "stiffness_Nm_per_rad": (float, True, STIFFNESS),
                    "damping_Nms_per_rad": (float, True, DAMPING)},
}
_TABLES = {"model", "operating_point", "controller", "runup", "absorber", "tmd"}
_ARRAYS = {"gear", "inertia", "mesh", "shaft_spring", "magnetic_spring"}
# the defaults of the gear keys that meshing gears must share (and GearGeometry's)
_GEAR_DEFAULTS = {"pressure_angle_deg": 20.0, "helix_angle_deg": 0.0}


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


def check_table(data: dict, schema: dict, label: str, fail, missing=MISSING) -> dict:
    """The entries of ``data`` checked against ``schema``, a new dict.

    Parameters
    ----------
    data : dict
    schema : dict
        key -> ``(type, required, check)``, as :data:`SCHEMA`'s tables. An int is accepted
        where a float is asked (and made one), a bool is no int, every float must be finite,
        and ``check(value)`` (a :class:`Range` or a function) returns a problem or None.
    label : str
        Where ``data`` sits (``"gear[0]"``; empty at the top of a file), the prefix of its keys.
    fail : callable
        ``fail(key, value, problem)`` raises the caller's :class:`InputFileError`.
    missing
        The value a missing required key is reported with.
    """
    prefix = f"{label}." if label else ""
    for key in data:
        if key not in schema:
            fail(prefix + key_label(key), data[key], f"unknown key (known: {', '.join(schema)})")
    out = {}
    for key, (kind_type, required, check) in schema.items():
        if key not in data:
            if required:
                fail(prefix + key, missing, "missing required key")
            continue
        value = data[key]
        if kind_type is float and isinstance(value, int) and not isinstance(value, bool):
            try:
                value = float(value)
            except OverflowError:
                fail(prefix + key, value, "must be finite: beyond the range of a float")
        if not isinstance(value, kind_type) or (kind_type is not bool and isinstance(value, bool)):
            fail(prefix + key, value, f"must be of type {kind_type.__name__}")
        if kind_type is float and not math.isfinite(value):
            fail(prefix + key, value, "must be finite")
        problem = check(value) if check else None
        if problem:
            fail(prefix + key, value, problem)
        out[key] = value
    return out


class _Reader:
    """Checks one file's tables against :data:`SCHEMA`, raising at the first problem."""

    def __init__(self, path):
        self.path = path

    def fail(self, key, value, problem):
        raise ModelFileError(self.path, key, value, problem)

    def table(self, kind, data, label):
        if not isinstance(data, dict):
            self.fail(label, data, "must be a table")
        return check_table(data, SCHEMA[kind], label, self.fail)

    def array(self, kind, data):
        if not isinstance(data, list):
            self.fail(kind, data, f"must be an array of tables ([[{kind}]])")
        return [self.table(kind, item, f"{kind}[{i}]") for i, item in enumerate(data)]


def _gear(d):
    d = {**_GEAR_DEFAULTS, **d}
    optional = {"pressure_angle": math.radians(d["pressure_angle_deg"]),
                "helix_angle": math.radians(d["helix_angle_deg"])}
    for key, field in (("profile_shift", "profile_shift"), ("addendum_coefficient", "addendum_coefficient"),
                       ("dedendum_coefficient", "dedendum_coefficient"), ("density_kg_m3", "density")):
        if key in d:
            optional[field] = d[key]
    geometry = GearGeometry(teeth=d["teeth"], module=d["module_m"], face_width=d["face_width_m"], **optional)
    return c.Gear(d["name"], d["shaft"], geometry, d.get("inertia_kg_m2"))


def _mesh(d):
    return c.GearMesh(d["name"], d["driver"], d["driven"], d["damping_ratio"],
                      contact_ratio=d.get("contact_ratio"), basic_rack_factor=d.get("basic_rack_factor"),
                      theoretical_factor=d.get("theoretical_factor", 0.8), blank_factor=d.get("blank_factor", 1.0),
                      backlash=d.get("backlash_m", 0.0), constant_stiffness=d.get("constant_stiffness", False),
                      damping_basis=d.get("damping_basis", "gear_pair"))


# array of tables -> its element
_BUILDERS = {
    "gear": _gear,
    "inertia": lambda d: c.Inertia(d["name"], d["shaft"], d["inertia_kg_m2"]),
    "mesh": _mesh,
    "shaft_spring": lambda d: c.ShaftSpring(d["name"], d["shaft_a"], d["shaft_b"], d["stiffness_Nm_per_rad"],
                                            d.get("damping_Nms_per_rad", 0.0)),
    "magnetic_spring": lambda d: c.MagneticSpring(d["name"], d["shaft"], d["amplitude_Nm"], d["pole_pairs"],
                                                  d["phase_rad"], d.get("rotor_inertia_kg_m2", 0.0)),
}


def _drivetrain(reader, tables):
    """The drivetrain of the element tables; a graph problem named at its element's key."""
    labelled = [(f"{kind}[{i}]", build(d)) for kind, build in _BUILDERS.items()
                for i, d in enumerate(tables.get(kind, []))]
    try:
        return c.Drivetrain(tables["model"]["name"], tuple(e for _, e in labelled),
                            tables["model"].get("description", ""))
    except c.DrivetrainError as err:
        reader.fail(f"{labelled[err.index][0]}.{err.field}", err.value, err.problem)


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
    for table, key in (("operating_point", "drive_shaft"), ("operating_point", "load_shaft"),
                       ("absorber", "shaft"), ("tmd", "shaft")):
        value = tables.get(table, {}).get(key)
        if value is not None and value not in shafts:
            reader.fail(f"{table}.{key}", value, f"not a shaft of the drivetrain (shafts: {sorted(shafts)})")


def _check_tips(reader, tables, drivetrain):
    """Every tip circle lies outside its base circle, or the gear has no involute flank."""
    for j, d in enumerate(tables["gear"]):
        g = drivetrain[d["name"]].geometry
        if not g.tip_radius > g.base_radius:
            # with an addendum in its range only a negative profile shift pulls the tip in so far
            reader.fail(f"gear[{j}].profile_shift", d["profile_shift"], f"puts the tip circle "
                        f"({g.tip_radius * 1e3:.4g} mm) inside the base circle ({g.base_radius * 1e3:.4g} mm): "
                        "the teeth have no involute flank")


def _check_gear_pairs(reader, tables, drivetrain):
    """Meshing gears share module, pressure and helix angle; their profile shifts keep ISO 6336-1
    valid and leave a working pressure angle; the contact ratio suits the Cai-Hayashi model."""
    index = {d["name"]: j for j, d in enumerate(tables["gear"])}
    low, high = CONTACT_RATIO_RANGE
    for i, mesh in enumerate(tables["mesh"]):
        a, b = index[mesh["driver"]], index[mesh["driven"]]
        da, db = tables["gear"][a], tables["gear"][b]
        for key in ("module_m", "pressure_angle_deg", "helix_angle_deg"):
            va, vb = ({**_GEAR_DEFAULTS, **d}[key] for d in (da, db))
            if not math.isclose(va, vb, rel_tol=1e-9, abs_tol=1e-12):
                reader.fail(f"gear[{b}].{key}", vb, f"differs from the {va!r} of gear[{a}] {da['name']!r}, its mate "
                            f"in mesh[{i}]: meshing gears share module, pressure angle and helix angle")
        # a profile-shift problem is named at a gear whose shift the file gives, the driven one if both
        (j, dj), (k, dk) = ((b, db), (a, da)) if "profile_shift" in db else ((a, da), (b, db))
        xj, xk = dj.get("profile_shift", 0.0), dk.get("profile_shift", 0.0)
        mate = f"with the {xk!r} of gear[{k}] {dk['name']!r}, its mate in mesh[{i}],"
        low_sum, high_sum = PROFILE_SHIFT_SUM_RANGE
        if not low_sum <= xj + xk <= high_sum:
            reader.fail(f"gear[{j}].profile_shift", xj, f"{mate} sums to {xj + xk:.6g}, outside "
                        f"[{low_sum}, {high_sum}] where ISO 6336-1 method B holds")
        ga, gb = drivetrain[da["name"]].geometry, drivetrain[db["name"]].geometry
        try:
            working_pressure_angle(ga, gb)
        except ValueError as err:
            reader.fail(f"gear[{j}].profile_shift", xj, f"{mate} {err}")
        eps = contact_ratio(ga, gb)
        if "contact_ratio" not in mesh and not low <= eps < high:
            reader.fail(f"mesh[{i}]", f"contact ratio {eps:.4f} from geometry",
                        f"outside [{low}, {high}) where the Cai-Hayashi model holds; "
                        "set mesh.contact_ratio or change the gears")


def _check_connected(reader, drivetrain, drive_shaft):
    """Every shaft turns with the drive shaft: a loose one has no speed and no static state."""
    try:
        drivetrain.speed_ratios(drive_shaft)
    except ValueError as err:
        reader.fail("operating_point.drive_shaft", drive_shaft,
                    f"{err}: join every shaft by a [[mesh]] or a [[shaft_spring]]")


def _tables(reader, text):
    """The checked tables of the TOML text, and the checked TMD variants."""
    try:
        raw = tomllib.loads(text)
    except RecursionError:
        reader.fail("(file)", MISSING, "not valid TOML: nested too deeply")
    except ValueError as err:
        # TOMLDecodeError, and the ValueError of an integer beyond Python's 4300 digits
        reader.fail("(file)", MISSING, f"not valid TOML: {err}")
    for key in raw:
        if key not in _TABLES | _ARRAYS:
            reader.fail(key_label(key), MISSING, f"unknown table (known: {', '.join(sorted(_TABLES | _ARRAYS))})")
    for required in ("model", "gear", "mesh", "operating_point"):
        if required not in raw:
            reader.fail(required, MISSING, "missing required table")
    tables = {k: reader.array(k, v) if k in _ARRAYS else reader.table(k, v, k) for k, v in raw.items()}
    variants = {name: reader.table("tmd_variant", v, f"tmd.variants.{key_label(name)}")
                for name, v in tables.get("tmd", {}).get("variants", {}).items()}
    return tables, variants


def parse_model(text: str, path: str = "<string>") -> Model:
    """Parse and validate the TOML text of a model file.

    Raises
    ------
    ModelFileError
        At the first problem, naming ``path``, the key and its value.
    """
    reader = _Reader(path)
    tables, variants = _tables(reader, text)
    _check_references(reader, tables)
    drivetrain = _drivetrain(reader, tables)
    _check_tips(reader, tables, drivetrain)
    _check_gear_pairs(reader, tables, drivetrain)
    op = tables["operating_point"]
    _check_connected(reader, drivetrain, op["drive_shaft"])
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
            reader.fail("tmd", MISSING, "give exactly one of inertia_kg_m2 and mass_ratio")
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
        For any unreadable, oversized or non-UTF-8 file, invalid TOML, unknown or missing
        key, wrong type, value outside its physical range, dangling name, mismatched gear
        pair or drivetrain graph that cannot be simulated.
    """
    path = Path(path)
    if not path.exists() and path.suffix == "" and path.parent == Path("."):
        shipped = importlib.resources.files("pbmva_exudyn.models") / f"{path.name}.toml"
        if shipped.is_file():
            return parse_model(shipped.read_text(), f"{path.name}.toml (shipped)")
    return parse_model(read_text_file(path), str(path))


def shipped_models() -> list[str]:
    """Names of the model files shipped with the package."""
    files = importlib.resources.files("pbmva_exudyn.models").iterdir()
    return sorted(f.name[:-5] for f in files if f.name.endswith(".toml"))

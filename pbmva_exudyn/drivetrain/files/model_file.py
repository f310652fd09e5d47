"""Model files: TOML in SI units (key names carry the unit), validated on load.

Every problem is one :class:`ModelFileError` naming the file, the key and the value, e.g.
``models/x.toml: gear[0].teeth = 3: must be in [5, 1000]``. The keys are listed in the
``docs/model_files.md`` and in :mod:`~pbmva_exudyn.drivetrain.files.model_schema`, where every number
has a physical range with its reason, so that an accepted file resolves to finite, positive
stiffnesses and inertias and nothing overflows later. Beyond single values, loading checks
that names point at gears and shafts, that meshing gears fit each other (module, pressure and
helix angle, profile shifts, contact ratio) and the graph of
:class:`~pbmva_exudyn.drivetrain.description.components.Drivetrain`, with the key of the element at
fault.

Example
-------
>>> model = load_model("models/wind_turbine.toml")
>>> model.operating_point.speed_rpm
1000.0
"""

from __future__ import annotations

import difflib
import importlib.resources
import math
import tomllib
from pathlib import Path

from ..description import components as c
from ...gears import internal
from ...gears.geometry import GearGeometry, contact_ratio, working_pressure_angle
from ...gears.iso6336 import PROFILE_SHIFT_SUM_RANGE, theoretical_single_stiffness
from ...gears.mesh_stiffness import CONTACT_RATIO_RANGE
from ..plant.damping_models import apply_damping_model
from ..plant.lateral_model import check_sixdof
from .model_schema import (ARRAYS, MAX_FILE_BYTES, MISSING, SCHEMA, TABLES, InputFileError, ModelFileError, Range,
                           check_table, key_label, read_text_file)
from ..description.model import Model
from ..description.planetary import MEMBERS
from ..description.settings import (RPM, AbsorberSettings, ControllerSettings, OperatingPoint, RunupSettings,
                       TmdSettings)

# the schema's names are re-exported: model_file is where users and the absorber files look for them (and
# Model, which the reader makes)
__all__ = ["MAX_FILE_BYTES", "MISSING", "SCHEMA", "InputFileError", "Model", "ModelFileError", "Range",
           "check_table", "load_model", "parse_model", "read_text_file", "shipped_models"]

# the defaults of the gear keys that meshing gears must share (and GearGeometry's)
_GEAR_DEFAULTS = {"pressure_angle_deg": 20.0, "helix_angle_deg": 0.0}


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


def _geometry(d, teeth_key, suffix=""):
    """The gear of a table: a [[gear]]'s (``suffix`` empty) or one of a [[planetary]]'s (``"_sun"`` ...)."""
    d = {**_GEAR_DEFAULTS, **d}
    optional = {"pressure_angle": math.radians(d["pressure_angle_deg"]),
                "helix_angle": math.radians(d["helix_angle_deg"])}
    for field in ("profile_shift", "addendum_coefficient", "dedendum_coefficient"):
        if field + suffix in d:
            optional[field] = d[field + suffix]
    if "density_kg_m3" in d:
        optional["density"] = d["density_kg_m3"]
    return GearGeometry(teeth=d[teeth_key], module=d["module_m"], face_width=d["face_width_m"], **optional)


def _gear(d):
    return c.Gear(d["name"], d["shaft"], _geometry(d, "teeth"), d.get("inertia_kg_m2"), d.get("position_m", 0.0))


STAGE_GEARS = ("sun", "planet", "ring")

# [[planetary]] key -> PlanetaryStage field, for the keys that map one to one
_STAGE_FIELDS = {
    "planets": "planets", "fixed": "fixed", "driving": "driving", "sun_shaft": "sun_shaft",
    "ring_shaft": "ring_shaft", "carrier_shaft": "carrier_shaft", "carrier_inertia_kg_m2": "carrier_inertia",
    "planet_inertia_kg_m2": "planet_inertia", "planet_mass_kg": "planet_mass", "sun_inertia_kg_m2": "sun_inertia",
    "ring_inertia_kg_m2": "ring_inertia", "damping_ratio": "damping_ratio", "ring_damping_ratio": "ring_damping_ratio",
    "theoretical_factor": "theoretical_factor", "blank_factor": "blank_factor",
    "constant_stiffness": "constant_stiffness", "mesh_stiffness_N_per_m": "mesh_stiffness",
    "ring_mesh_stiffness_N_per_m": "ring_mesh_stiffness", "support_stiffness_Nm_per_rad": "support_stiffness",
    **{f"{body}_mass_kg": f"{body}_mass" for body in ("sun", "ring", "carrier")},
    **{f"{body}_bearing_stiffness_N_per_m": f"{body}_bearing_stiffness"
       for body in ("sun", "ring", "carrier", "planet")}}
# PlanetaryStage field -> the key a problem of it is reported at
_STAGE_KEYS = {**{field: key for key, field in _STAGE_FIELDS.items()}, "sun": "teeth_sun", "ring": "teeth_ring",
               "planet_angles": "planet_angles_deg"}


def _planetary(d):
    fields = {field: d[key] for key, field in _STAGE_FIELDS.items() if key in d}
    if isinstance(fields["fixed"], list):
        # two members or none: the stage itself says what is wrong
        fields["fixed"] = tuple(fields["fixed"])
    if "planet_angles_deg" in d:
        fields["planet_angles"] = tuple(math.radians(a) for a in d["planet_angles_deg"])
    gears = {gear: _geometry(d, f"teeth_{gear}", f"_{gear}") for gear in STAGE_GEARS}
    return c.PlanetaryStage(d["name"], **gears, **fields)


def _stage_key(field, d):
    """The [[planetary]] key of a stage field: a planet that does not fit at its shift if the file gives one."""
    if field == "planet":
        return "profile_shift_planet" if "profile_shift_planet" in d else "teeth_planet"
    return _STAGE_KEYS.get(field, field)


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
    "planetary": _planetary,
    "shaft_spring": lambda d: c.ShaftSpring(d["name"], d["shaft_a"], d["shaft_b"], d["stiffness_Nm_per_rad"],
                                            d.get("damping_Nms_per_rad", 0.0)),
    "magnetic_spring": lambda d: c.MagneticSpring(d["name"], d["shaft"], d["amplitude_Nm"], d["pole_pairs"],
                                                  d["phase_rad"], d.get("rotor_inertia_kg_m2", 0.0),
                                                  d.get("radial_stiffness_N_per_m"), d.get("axial_stiffness_N_per_m"),
                                                  d.get("position_m", 0.0)),
    "bearing": lambda d: c.Bearing(d["name"], d["shaft"], **{field: d[key] for key, field in _BEARING_FIELDS.items()
                                                            if key in d}),
}

# [[bearing]] key -> Bearing field
_BEARING_FIELDS = {"radial_stiffness_N_per_m": "radial_stiffness", "position_m": "position",
                   "axial_stiffness_N_per_m": "axial_stiffness", "tilting_stiffness_Nm_per_rad": "tilting_stiffness",
                   "radial_damping_Ns_per_m": "radial_damping", "axial_damping_Ns_per_m": "axial_damping",
                   "tilting_damping_Nms_per_rad": "tilting_damping"}
# element fields -> the key a 6-DOF problem of them is reported at
_FIELD_KEYS = {**{field: key for key, field in _BEARING_FIELDS.items()}, "position": "position_m"}


def _drivetrain(reader, tables):
    """The drivetrain of the element tables; a graph problem (or one of the 6-DOF level with
    ``[model] dofs = 6``) named at its element's key."""
    labelled = [(kind, i, d, build(d)) for kind, build in _BUILDERS.items()
                for i, d in enumerate(tables.get(kind, []))]
    try:
        drivetrain = c.Drivetrain(tables["model"]["name"], tuple(e for *_, e in labelled),
                                  tables["model"].get("description", ""))
        if tables["model"].get("dofs", 1) == 6:
            check_sixdof(drivetrain, time_domain=False)
        return drivetrain
    except c.DrivetrainError as err:
        kind, i, d, _ = labelled[err.index]
        if kind == "planetary":
            # the stage's fields are geometries and radians: name the file's key and value
            key = _stage_key(err.field, d)
            reader.fail(f"planetary[{i}].{key}", d.get(key, MISSING), err.problem)
        if kind in ("bearing", "gear", "magnetic_spring"):
            key = _FIELD_KEYS.get(err.field, err.field)
            # a field left at its default (None: a coupling's stiffness from its torque) is no value of the file
            reader.fail(f"{kind}[{i}].{key}", d.get(key, MISSING if err.value is None else err.value), err.problem)
        reader.fail(f"{kind}[{i}].{err.field}", err.value, err.problem)


def _check_references(reader, tables):
    """Names that must point at shafts or gears of the drivetrain."""
    shafts = {d["shaft"] for kind in ("gear", "inertia") for d in tables.get(kind, [])}
    shafts |= {d[f"{m}_shaft"] for d in tables.get("planetary", []) for m in MEMBERS if f"{m}_shaft" in d}
    gears = {d["name"] for d in tables.get("gear", [])}
    for kind, keys in (("magnetic_spring", ("shaft",)), ("shaft_spring", ("shaft_a", "shaft_b")),
                       ("bearing", ("shaft",))):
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
    for j, d in enumerate(tables.get("gear", [])):
        g = drivetrain[d["name"]].geometry
        if not g.tip_radius > g.base_radius:
            # with an addendum in its range only a negative profile shift pulls the tip in so far
            reader.fail(f"gear[{j}].profile_shift", d["profile_shift"], f"puts the tip circle "
                        f"({g.tip_radius * 1e3:.4g} mm) inside the base circle ({g.base_radius * 1e3:.4g} mm): "
                        "the teeth have no involute flank")


def _check_gear_pairs(reader, tables, drivetrain):
    """Meshing gears share module, pressure and helix angle; their profile shifts keep ISO 6336-1
    valid and leave a working pressure angle; the contact ratio suits the Cai-Hayashi model."""
    index = {d["name"]: j for j, d in enumerate(tables.get("gear", []))}
    low, high = CONTACT_RATIO_RANGE
    for i, mesh in enumerate(tables.get("mesh", [])):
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


def _check_stages(reader, tables, drivetrain):
    """Each planetary stage: no shaft for the fixed member, involute flanks on every gear, ISO 6336-1
    valid and contact ratios that suit the Cai-Hayashi model (the inertia of every coordinate the
    drivetrain checks itself)."""
    low, high = CONTACT_RATIO_RANGE
    for i, d in enumerate(tables.get("planetary", [])):
        label, stage = f"planetary[{i}]", drivetrain[d["name"]]
        if f"{stage.fixed}_shaft" in d:
            reader.fail(f"{label}.{stage.fixed}_shaft", d[f"{stage.fixed}_shaft"],
                        f"the {stage.fixed} is fixed (it turns with the frame): it takes no shaft")
        for gear in STAGE_GEARS:
            g = getattr(stage, gear)
            tip = internal.ring_tip_radius(g) if gear == "ring" else g.tip_radius
            if not tip > g.base_radius:
                key = next((k for k in (f"profile_shift_{gear}", f"addendum_coefficient_{gear}") if k in d),
                           f"profile_shift_{gear}")
                reader.fail(f"{label}.{key}", d.get(key, MISSING), f"puts the {gear}'s tip circle "
                            f"({tip * 1e3:.4g} mm) inside its base circle ({g.base_radius * 1e3:.4g} mm): "
                            "the teeth have no involute flank")
        x_s, x_p = stage.sun.profile_shift, stage.planet.profile_shift
        low_sum, high_sum = PROFILE_SHIFT_SUM_RANGE
        if not low_sum <= x_s + x_p <= high_sum:
            reader.fail(f"{label}.profile_shift_planet", x_p, f"with the {x_s!r} of the sun sums to "
                        f"{x_s + x_p:.6g}, outside [{low_sum}, {high_sum}] where ISO 6336-1 method B holds")
        try:
            theoretical_single_stiffness(stage.planet.teeth, math.inf, x_p, stage.ring.profile_shift,
                                         stage.planet.helix_angle, stage.planet.pressure_angle)
        except ValueError as err:
            reader.fail(f"{label}.profile_shift_ring", stage.ring.profile_shift, str(err))
        for what, eps in (("sun-planet", contact_ratio(stage.sun, stage.planet)),
                          ("ring-planet", internal.transverse_contact_ratio(stage.planet, stage.ring))):
            if not low <= eps < high:
                reader.fail(label, f"{what} contact ratio {eps:.4f} from geometry",
                            f"outside [{low}, {high}) where the Cai-Hayashi model holds; change the gears")


def _damping(reader, table, drivetrain):
    """The drivetrain with the damping model of ``[damping]`` (every mesh's and shaft spring's damping)."""
    model = table.get("model", "mesh")
    needs = {"rayleigh": "beta_s", "modal": "modal_damping_ratio"}
    for name, key in needs.items():
        if key in table and model != name:
            reader.fail(f"damping.{key}", table[key], f"belongs to model = '{name}', not {model!r}")
    if model in needs and needs[model] not in table:
        reader.fail(f"damping.{needs[model]}", MISSING, f"model = '{model}' needs it")
    return apply_damping_model(drivetrain, model, table.get("beta_s"), table.get("modal_damping_ratio"))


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
        if key not in TABLES | ARRAYS:
            reader.fail(key_label(key), MISSING, f"unknown table (known: {', '.join(sorted(TABLES | ARRAYS))})")
    # a drivetrain of planetary stages alone needs no [[gear]] or [[mesh]]
    for required in ("model", "operating_point") + (() if "planetary" in raw else ("gear", "mesh")):
        if required not in raw:
            reader.fail(required, MISSING, "missing required table")
    tables = {k: reader.array(k, v) if k in ARRAYS else reader.table(k, v, k) for k, v in raw.items()}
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
    _check_stages(reader, tables, drivetrain)
    op = tables["operating_point"]
    _check_connected(reader, drivetrain, op["drive_shaft"])
    drivetrain = _damping(reader, tables.get("damping", {}), drivetrain)
    operating_point = OperatingPoint(op["drive_shaft"], op["speed_rpm"] * RPM, op["load_shaft"], op["load_torque_Nm"])
    ctrl = tables.get("controller", {})
    controller = ControllerSettings(ctrl.get("bandwidth_Hz", 2.0), ctrl.get("damping_ratio", 1.0),
                                    ctrl.get("kp_Nms_per_rad"), ctrl.get("ki_Nm_per_rad"))
    ru = tables.get("runup", {})
    runup = RunupSettings(ru.get("end_speed_rpm", 1250.0) * RPM, ru.get("ramp_time_s", 4.0), ru.get("hold_time_s", 0.0),
                          ru.get("start_speed_rpm", 0.0) * RPM)
    if not runup.start_speed < runup.end_speed:
        reader.fail("runup.start_speed_rpm", ru["start_speed_rpm"],
                    f"must lie below end_speed_rpm ({runup.end_speed / RPM:g}): a run-up speeds up")
    ab = tables.get("absorber", {})
    absorber = AbsorberSettings(ab.get("shaft", operating_point.drive_shaft), tuple(ab.get("orders", ())),
                                ab.get("aspect_ratio", 1.0), ab.get("max_amplitude_Nm", 10e3),
                                ab.get("include_rotor_inertia", True), ab.get("inertia_model", "ring"),
                                ab.get("thickness_ratio", 0.1), ab.get("back_iron_ratio", 1.0),
                                ab.get("envelope_radius_m"), ab.get("envelope_length_m"), ab.get("bore_radius_m", 0.0))
    tmd = None
    if "tmd" in tables:
        t = tables["tmd"]
        if ("inertia_kg_m2" in t) == ("mass_ratio" in t):
            reader.fail("tmd", MISSING, "give exactly one of inertia_kg_m2 and mass_ratio")
        tmd = TmdSettings(t.get("shaft", operating_point.drive_shaft), t["target_order"], t.get("inertia_kg_m2"),
                          t.get("mass_ratio"),
                          {n: (v["inertia_kg_m2"], v["stiffness_Nm_per_rad"], v["damping_Nms_per_rad"])
                           for n, v in variants.items()})
    return Model(drivetrain, operating_point, controller, absorber, runup, tmd, tables["model"].get("dofs", 1),
                 path=str(path), bodies=tables["model"].get("bodies", "linear"))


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
    if not path.exists() and path.suffix in ("", ".toml") and path.parent == Path("."):
        # a bare name: most likely a shipped model's, mistyped
        names = shipped_models()
        close = dict.fromkeys(difflib.get_close_matches(path.stem, names, n=3)
                              + [name for name in names if name.startswith(path.stem)])
        hint = f"; did you mean {' or '.join(map(repr, close))}?" if close else ""
        raise ModelFileError(path, "(file)", MISSING, f"no such file, nor a shipped model of this name{hint} "
                             "(`pbmva models` lists the shipped models)")
    return parse_model(read_text_file(path), str(path))


def shipped_models() -> list[str]:
    """Names of the model files shipped with the package."""
    files = importlib.resources.files("pbmva_exudyn.models").iterdir()
    return sorted(f.name[:-5] for f in files if f.name.endswith(".toml"))

"""The keys of model files, their types and physical ranges, and the errors that name them.

:data:`SCHEMA` lists every table's keys as ``(type, required, check)``; each number has a
:class:`Range` defined with its reason, so that an accepted file resolves to finite, positive
stiffnesses and inertias and nothing overflows later. :func:`check_table` applies a table of
the schema, and every problem is one :class:`InputFileError` (a :class:`ModelFileError` for
model files) naming the file, the key and the value. The loading itself is
:mod:`pbmva_exudyn.drivetrain.files.model_file`.

Example
-------
>>> check_table({"teeth": 3}, {"teeth": (int, True, TEETH)}, "gear[0]", print)
gear[0].teeth 3 must be in [5, 1000]
{'teeth': 3}
"""

from __future__ import annotations

import json
import math
import re
import reprlib
from dataclasses import dataclass

from ..description import components as c
from ..description.planetary import MEMBERS
from ...gears.mesh_stiffness import CONTACT_RATIO_RANGE

class _Missing:
    """The type of :data:`MISSING`: one object, in every process (an error crosses process pools)."""

    def __repr__(self):
        return "MISSING"

    def __reduce__(self):
        return "MISSING"


MISSING = _Missing()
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

    def __reduce__(self):
        # rebuilt from its parts: Exception's own pickling would call __init__ with the message alone
        return type(self), (self.path, self.key, self.value, self.problem)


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
THICKNESS_RATIO = Range(0.01, 0.45)  # t_m / r [-]: a thin shell to 0.45, where the rotor iron clears the axis
BACK_IRON_RATIO = Range(0.0, 1.0)  # back iron over magnet thickness [-]: none (Halbach) to as thick as the magnet
RAYLEIGH_BETA = Range(0.0, 1.0)  # beta of C = beta K [s]: 1 s damps a 1 Hz mode 3 times critically
BORE = Range(0.0, 5.0)  # [m]: the shaft under the spring rotors, at most a main shaft
ENVELOPE = Range(0.0, 10.0, open_low=True)  # [m]: an absorber's outer radius or axial length, at most a nacelle
TARGET_ORDER = Range(0.01, 1000.0)  # [-]: as ORDER, fractional orders allowed
MASS_RATIO = Range(1e-4, 1.0)  # mu [-]: Den Hartog absorbers have 0.01-0.25; none outweighs its plant
PLANETS = Range(1, 64)  # [-]: stages have 3 to about 12; the tip-circle check rejects what does not fit
MASS = Range(1e-9, 1e9)  # [kg]: a miniature planet to beyond a wind-turbine ring gear (about 1e4)
PLANET_ANGLE = Range(-360.0, 360.0)  # [deg]: one turn either way covers every position
POSITION = Range(-100.0, 100.0)  # axial position on a shaft [m]: beyond the longest drivetrain shafts
BEARING_STIFFNESS = Range(0.0, 1e13)  # [N/m, Nm/rad]: 0 (a floating bearing) to far beyond a main bearing (1.5e10)
BEARING_DAMPING = Range(0.0, 1e12)  # [Ns/m, Nms/rad]: as DAMPING
COUPLING_STIFFNESS = Range(-1e12, 1e12)  # [N/m]: a magnetic coupling's pull, either sign, below any bearing's


def _contact_ratio(v):
    low, high = CONTACT_RATIO_RANGE
    return None if low <= v < high else f"must be in [{low}, {high}) where the Cai-Hayashi model holds"


def _damping_basis(v):
    return None if v in c.DAMPING_BASES else f"must be one of {', '.join(map(repr, c.DAMPING_BASES))}"


def _member(v):
    return None if v in MEMBERS else f"must be one of {', '.join(map(repr, MEMBERS))}"


def _fixed(v):
    # a list is read so that two fixed members (or none) get the stage's own message
    if isinstance(v, list) and all(isinstance(m, str) for m in v):
        return next((f"lists {m!r}: {_member(m)}" for m in v if _member(m)), None)
    return _member(v) if isinstance(v, str) else "must be a member name (str)"


def _planet_angles(v):
    if not v or not all(isinstance(a, (int, float)) and not isinstance(a, bool) and math.isfinite(a)
                        and PLANET_ANGLE(a) is None for a in v):
        return f"must be a non-empty list of finite numbers in {PLANET_ANGLE}"
    return None


def _dofs(v):
    return None if v in (1, 6) else "must be 1 (torsional) or 6 (shafts as rigid bodies on bearings)"


def _bodies(v):
    return None if v in ("linear", "rigid") else ("must be 'linear' (the linear lateral model) "
                                                  "or 'rigid' (exudyn rigid bodies)")


def _damping_model(v):
    return None if v in ("mesh", "rayleigh", "modal") else "must be 'mesh', 'rayleigh' or 'modal'"


def _inertia_model(v):
    return None if v in ("ring", "paper") else "must be 'ring' (the stated geometry) or 'paper' (eq. 11 printed)"


def _orders(v):
    if not v or not all(isinstance(n, int) and not isinstance(n, bool) and ORDER(n) is None for n in v):
        return f"must be a non-empty list of integers in {ORDER}"
    repeated = [n for i, n in enumerate(v) if n in v[:i]]
    return f"lists order {repeated[0]} twice: one spring per order" if repeated else None


# key -> (type, required, check); int values are accepted where a float is asked, and every
# float must be finite.
SCHEMA = {
    "model": {"name": (str, True, None), "description": (str, False, None), "dofs": (int, False, _dofs),
              "bodies": (str, False, _bodies)},
    "gear": {
        "name": (str, True, None), "shaft": (str, True, None), "teeth": (int, True, TEETH),
        "module_m": (float, True, MODULE), "face_width_m": (float, True, FACE_WIDTH),
        "pressure_angle_deg": (float, False, PRESSURE_ANGLE), "helix_angle_deg": (float, False, HELIX_ANGLE),
        "profile_shift": (float, False, PROFILE_SHIFT), "addendum_coefficient": (float, False, ADDENDUM),
        "dedendum_coefficient": (float, False, DEDENDUM), "density_kg_m3": (float, False, DENSITY),
        "inertia_kg_m2": (float, False, INERTIA), "position_m": (float, False, POSITION),
    },
    "inertia": {"name": (str, True, None), "shaft": (str, True, None), "inertia_kg_m2": (float, True, INERTIA)},
    "mesh": {
        "name": (str, True, None), "driver": (str, True, None), "driven": (str, True, None),
        "damping_ratio": (float, True, DAMPING_RATIO), "contact_ratio": (float, False, _contact_ratio),
        "basic_rack_factor": (float, False, FACTOR), "theoretical_factor": (float, False, FACTOR),
        "blank_factor": (float, False, FACTOR), "backlash_m": (float, False, BACKLASH),
        "constant_stiffness": (bool, False, None), "damping_basis": (str, False, _damping_basis),
    },
    "planetary": {
        "name": (str, True, None), "teeth_sun": (int, True, TEETH), "teeth_planet": (int, True, TEETH),
        "teeth_ring": (int, True, TEETH), "module_m": (float, True, MODULE), "face_width_m": (float, True, FACE_WIDTH),
        "pressure_angle_deg": (float, False, PRESSURE_ANGLE), "helix_angle_deg": (float, False, HELIX_ANGLE),
        **{f"{what}_{gear}": (float, False, check) for gear in ("sun", "planet", "ring")
           for what, check in (("profile_shift", PROFILE_SHIFT), ("addendum_coefficient", ADDENDUM),
                               ("dedendum_coefficient", DEDENDUM))},
        "density_kg_m3": (float, False, DENSITY), "planets": (int, True, PLANETS),
        "planet_angles_deg": (list, False, _planet_angles), "fixed": (object, True, _fixed),
        "driving": (str, True, _member), "sun_shaft": (str, False, None), "ring_shaft": (str, False, None),
        "carrier_shaft": (str, False, None), "carrier_inertia_kg_m2": (float, False, ROTOR_INERTIA),
        "planet_inertia_kg_m2": (float, False, INERTIA), "planet_mass_kg": (float, False, MASS),
        "sun_inertia_kg_m2": (float, False, INERTIA), "ring_inertia_kg_m2": (float, False, ROTOR_INERTIA),
        "damping_ratio": (float, True, DAMPING_RATIO), "ring_damping_ratio": (float, False, DAMPING_RATIO),
        "theoretical_factor": (float, False, FACTOR), "blank_factor": (float, False, FACTOR),
        "constant_stiffness": (bool, False, None), "mesh_stiffness_N_per_m": (float, False, STIFFNESS),
        "ring_mesh_stiffness_N_per_m": (float, False, STIFFNESS),
        **{f"{body}_mass_kg": (float, False, MASS) for body in ("sun", "ring", "carrier")},
        **{f"{body}_bearing_stiffness_N_per_m": (float, False, BEARING_STIFFNESS)
           for body in ("sun", "ring", "carrier", "planet")},
        "support_stiffness_Nm_per_rad": (float, False, STIFFNESS),
    },
    "shaft_spring": {"name": (str, True, None), "shaft_a": (str, True, None), "shaft_b": (str, True, None),
                     "stiffness_Nm_per_rad": (float, True, STIFFNESS),
                     "damping_Nms_per_rad": (float, False, DAMPING)},
    "magnetic_spring": {"name": (str, True, None), "shaft": (str, True, None),
                        "amplitude_Nm": (float, True, TORQUE), "pole_pairs": (int, True, ORDER),
                        "phase_rad": (float, True, PHASE), "rotor_inertia_kg_m2": (float, False, ROTOR_INERTIA),
                        "radial_stiffness_N_per_m": (float, False, COUPLING_STIFFNESS),
                        "axial_stiffness_N_per_m": (float, False, COUPLING_STIFFNESS),
                        "position_m": (float, False, POSITION)},
    "bearing": {"name": (str, True, None), "shaft": (str, True, None), "position_m": (float, False, POSITION),
                "radial_stiffness_N_per_m": (float, True, BEARING_STIFFNESS),
                "axial_stiffness_N_per_m": (float, False, BEARING_STIFFNESS),
                "tilting_stiffness_Nm_per_rad": (float, False, BEARING_STIFFNESS),
                "radial_damping_Ns_per_m": (float, False, BEARING_DAMPING),
                "axial_damping_Ns_per_m": (float, False, BEARING_DAMPING),
                "tilting_damping_Nms_per_rad": (float, False, BEARING_DAMPING)},
    "operating_point": {"drive_shaft": (str, True, None), "speed_rpm": (float, True, SPEED),
                        "load_shaft": (str, True, None), "load_torque_Nm": (float, True, TORQUE)},
    "controller": {"bandwidth_Hz": (float, False, BANDWIDTH), "damping_ratio": (float, False, CONTROLLER_DAMPING),
                   "kp_Nms_per_rad": (float, False, DAMPING),
                   "ki_Nm_per_rad": (float, False, Range(0.0, STIFFNESS.high))},
    "runup": {"start_speed_rpm": (float, False, Range(0.0, SPEED.high)),
              "end_speed_rpm": (float, False, SPEED), "ramp_time_s": (float, False, RAMP_TIME),
              "hold_time_s": (float, False, DURATION)},
    "absorber": {"shaft": (str, False, None), "orders": (list, False, _orders),
                 "aspect_ratio": (float, False, ASPECT_RATIO),
                 "max_amplitude_Nm": (float, False, Range(0.0, TORQUE.high, open_low=True)),
                 "include_rotor_inertia": (bool, False, None), "inertia_model": (str, False, _inertia_model),
                 "thickness_ratio": (float, False, THICKNESS_RATIO), "back_iron_ratio": (float, False, BACK_IRON_RATIO),
                 "envelope_radius_m": (float, False, ENVELOPE), "envelope_length_m": (float, False, ENVELOPE),
                 "bore_radius_m": (float, False, BORE)},
    "damping": {"model": (str, False, _damping_model), "beta_s": (float, False, RAYLEIGH_BETA),
                "modal_damping_ratio": (float, False, DAMPING_RATIO)},
    "tmd": {"shaft": (str, False, None), "target_order": (float, True, TARGET_ORDER),
            "inertia_kg_m2": (float, False, INERTIA), "mass_ratio": (float, False, MASS_RATIO),
            "variants": (dict, False, None)},
    "tmd_variant": {"inertia_kg_m2": (float, True, INERTIA), "stiffness_Nm_per_rad": (float, True, STIFFNESS),
                    "damping_Nms_per_rad": (float, True, DAMPING)},
}
TABLES = {"model", "operating_point", "controller", "runup", "absorber", "tmd", "damping"}
"""The tables of a model file that appear once."""
ARRAYS = {"gear", "inertia", "mesh", "planetary", "shaft_spring", "magnetic_spring", "bearing"}
"""The arrays of tables of a model file: its elements."""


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

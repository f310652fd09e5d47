"""Absorber designs (PBMVA and TMD) as plain dataclasses, their JSON files and elements.

A :class:`PbmvaDesign` is a set of magnetic springs on one shaft, each sized by its magnet
geometry (:class:`~pbmva_exudyn.absorbers.magnets.magnetic_spring.MagneticSpringDesign`); a :class:`TmdDesign`
is a Den Hartog tuned mass damper or a named fixed variant of the model file. Both turn
into drivetrain elements and into the JSON file that ``pbmva simulate --absorber FILE``
reads (:func:`load_absorber` accepts either kind).

Example
-------
>>> design = PbmvaDesign.from_parameters("fast", [25], [1237.0], [3.718])
>>> round(design.springs[0].rotor_inertia, 5), round(design.springs[0].size.magnet_mass, 3)
(0.00509, 1.85)
>>> [e.name for e in design.elements()]
['pbmva_n25']
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

from ..drivetrain.description import components as c
from ..drivetrain.description.model import require_model
from ..drivetrain.files import model_schema as ms
from .magnets.geometry import MagnetGeometry, geometry_of
from .magnets.magnetic_spring import DEFAULT_ASPECT_RATIO, MagneticSpringDesign
from .scheduled import ScheduledPbmva
from ..files import write_json
from .tmd import den_hartog

DEN_HARTOG = "den_hartog"
"""Name of the consistent Den Hartog tuning among the TMD variants."""


class AbsorberFileError(ms.InputFileError):
    """An absorber file that cannot be used; the one-line message names file, key and value."""


@dataclass(frozen=True)
class PbmvaDesign:
    """A phase bound magnetic vibration absorber: magnetic springs on one shaft.

    Parameters
    ----------
    shaft : str
        Shaft carrying every spring rotor.
    springs : tuple of MagneticSpringDesign
        One spring per order, each with its sizes and rotor inertia [kg m^2].
    aspect_ratio : float
        k_AR used to size the rotors [-].
    include_rotor_inertia : bool
        Add the rotor inertias to the shaft in the simulation (off: torque sources only).
    geometry : MagnetGeometry
        Cross-section, materials and rotor-inertia variant of the springs.
    """

    shaft: str
    springs: tuple
    aspect_ratio: float = DEFAULT_ASPECT_RATIO
    include_rotor_inertia: bool = True
    geometry: MagnetGeometry = MagnetGeometry()

    def __post_init__(self):
        orders = self.orders
        if len(set(orders)) != len(orders):
            raise ValueError(f"a PBMVA needs one spring per order, got pole pairs {orders}")

    @classmethod
    def from_parameters(cls, shaft, orders, amplitudes, phases, aspect_ratio=DEFAULT_ASPECT_RATIO,
                        include_rotor_inertia=True, geometry: MagnetGeometry = MagnetGeometry()) -> PbmvaDesign:
        """Size the springs of given orders [-], amplitudes [Nm] and phases [rad].

        Example
        -------
        >>> PbmvaDesign.from_parameters("fast", [25, 50], [1000.0, 500.0], [0.1, 0.2]).orders
        (25, 50)
        """
        if not len(orders) == len(amplitudes) == len(phases):
            raise ValueError(f"need one amplitude and one phase per order, got {len(orders)} orders, "
                             f"{len(amplitudes)} amplitudes, {len(phases)} phases")
        springs = tuple(MagneticSpringDesign.from_torque(a, n, p, aspect_ratio, geometry)
                        for n, a, p in zip(orders, amplitudes, phases))
        return cls(shaft, springs, float(aspect_ratio), bool(include_rotor_inertia), geometry)

    @classmethod
    def from_model(cls, model, orders, amplitudes, phases) -> PbmvaDesign:
        """Springs on the model's absorber shaft with its aspect ratio, geometry and inertia switch."""
        ab = model.absorber
        return cls.from_parameters(ab.shaft, orders, amplitudes, phases, ab.aspect_ratio,
                                   ab.include_rotor_inertia, geometry_of(ab))

    @property
    def orders(self) -> tuple:
        """Pole pairs of the springs [-]."""
        return tuple(s.pole_pairs for s in self.springs)

    @property
    def amplitudes(self) -> tuple:
        """Torque amplitudes [Nm]."""
        return tuple(s.amplitude for s in self.springs)

    @property
    def phases(self) -> tuple:
        """Phases [rad]."""
        return tuple(s.phase for s in self.springs)

    @property
    def rotor_inertias(self) -> tuple:
        """Rotor inertias of the geometry's variant [kg m^2] (whether or not they are simulated)."""
        return tuple(s.rotor_inertia for s in self.springs)

    def elements(self) -> tuple:
        """One :class:`~pbmva_exudyn.drivetrain.description.components.MagneticSpring` per spring."""
        return tuple(c.MagneticSpring(f"pbmva_n{s.pole_pairs}", self.shaft, s.amplitude, s.pole_pairs, s.phase,
                                      s.rotor_inertia if self.include_rotor_inertia else 0.0)
                     for s in self.springs)

    def to_dict(self) -> dict:
        """The JSON form (energy swing, stiffness and sizes included for the reader)."""
        return {"type": "pbmva", "shaft": self.shaft, "aspect_ratio": self.aspect_ratio,
                "include_rotor_inertia": self.include_rotor_inertia, "geometry": self.geometry.to_dict(),
                "magnet_mass_kg": self.magnet_mass, "axial_length_m": self.axial_length,
                "outer_radius_m": self.outer_radius,
                "springs": [{"pole_pairs": s.pole_pairs, "amplitude_Nm": s.amplitude, "phase_rad": s.phase,
                             "rotor_inertia_kg_m2": s.rotor_inertia, "energy_swing_J": s.energy_swing,
                             "stiffness_Nm_per_rad": s.stiffness, **s.size.to_dict()} for s in self.springs]}

    @property
    def magnet_mass(self) -> float:
        """NdFeB of every spring, rotors and stators [kg]."""
        return sum(s.size.magnet_mass for s in self.springs)

    @property
    def axial_length(self) -> float:
        """Axial length of the springs side by side on the shaft [m]."""
        return sum(s.size.axial_length for s in self.springs)

    @property
    def outer_radius(self) -> float:
        """Largest outer radius of a spring [m]."""
        return max((s.size.outer_radius for s in self.springs), default=0.0)


@dataclass(frozen=True)
class TmdDesign:
    """A torsional tuned mass damper on a shaft.

    Parameters
    ----------
    shaft : str
    inertia : float
        J_TMD [kg m^2].
    stiffness : float
        K_TMD [Nm/rad].
    damping : float
        c_TMD [Nms/rad].
    variant : str
        ``"den_hartog"`` (consistent tuning) or the name of a fixed variant (``"paper"``).
    """

    shaft: str
    inertia: float
    stiffness: float
    damping: float
    variant: str = DEN_HARTOG

    def element(self) -> c.TunedMassDamper:
        """The drivetrain element (named ``tmd``)."""
        return c.TunedMassDamper("tmd", self.shaft, self.inertia, self.stiffness, self.damping)

    def elements(self) -> tuple:
        """``(element(),)``, as :meth:`PbmvaDesign.elements`."""
        return (self.element(),)

    def to_dict(self) -> dict:
        """The JSON form."""
        return {"type": "tmd", "shaft": self.shaft, "inertia_kg_m2": self.inertia,
                "stiffness_Nm_per_rad": self.stiffness, "damping_Nms_per_rad": self.damping,
                "variant": self.variant}


def _tmd_settings(model, caller):
    """The model's TMD settings; for a model without them the error says what to give."""
    require_model(model, caller)
    if model.tmd is None and model.path:
        raise ms.ModelFileError(model.path, "tmd", ms.MISSING, "missing table: a TMD needs the model file's [tmd] "
                                "(target_order, and inertia_kg_m2 or mass_ratio)")
    if model.tmd is None:
        raise ValueError(f"{caller}() needs the model's TMD settings: pv.Model(..., tmd=pv.TmdSettings(shaft, "
                         "target_order, inertia=J_TMD [kg m^2] or mass_ratio=mu [-]))")
    return model.tmd


def tmd_tuning(model, speed_rpm: float | None = None):
    """Den Hartog tuning of the model's TMD (:class:`~pbmva_exudyn.absorbers.tmd.TmdTuning`).

    ``J_primary`` is the inertia of the plant without any TMD reflected to the TMD shaft;
    ``f0 = target_order * n / 60`` with ``n`` the speed of the TMD shaft [rpm].

    Parameters
    ----------
    model : Model
        A loaded model file, or a ``pv.Model(drivetrain=..., operating_point=..., tmd=pv.TmdSettings(...))``.
    speed_rpm : float, optional
        Drive shaft speed tuned for [rpm]; by default the operating point's.

    Raises
    ------
    TypeError
        For a ``model`` that is not a :class:`~pbmva_exudyn.drivetrain.description.model.Model`.
    ValueError
        For a model without TMD settings.

    Example
    -------
    >>> from pbmva_exudyn.drivetrain.files.model_file import load_model
    >>> round(tmd_tuning(load_model("models/wind_turbine.toml")).stiffness / 1e6, 3)
    4.632
    """
    tmd = _tmd_settings(model, "tmd_tuning")
    op = model.operating_point
    speed = op.speed_rpm if speed_rpm is None else float(speed_rpm)
    plant = model.drivetrain.replace(remove_types=(c.TunedMassDamper,))
    shaft_rpm = speed * plant.speed_ratios(op.drive_shaft)[tmd.shaft]
    return den_hartog(plant.reflected_inertia(tmd.shaft), tmd.target_order * shaft_rpm / 60.0,
                      inertia=tmd.inertia, mass_ratio=tmd.mass_ratio)


def tmd_for_model(model, variant: str = DEN_HARTOG, speed_rpm: float | None = None) -> TmdDesign:
    """The model's TMD: the Den Hartog tuning or a named variant of ``[tmd.variants]``.

    Raises
    ------
    TypeError
        For a ``model`` that is not a :class:`~pbmva_exudyn.drivetrain.description.model.Model`.
    ValueError
        For a model without TMD settings (a model file's ``[tmd]``) or an unknown variant.

    Example
    -------
    >>> from pbmva_exudyn.drivetrain.files.model_file import load_model
    >>> tmd_for_model(load_model("models/wind_turbine.toml"), "paper").damping
    254.22
    """
    tmd = _tmd_settings(model, "tmd_for_model")
    if variant == DEN_HARTOG:
        t = tmd_tuning(model, speed_rpm)
        return TmdDesign(tmd.shaft, t.inertia, t.stiffness, t.damping, DEN_HARTOG)
    if variant not in tmd.variants:
        raise ValueError(f"TMD variant {variant!r} is not in {model.path or model.name} "
                         f"(known: {', '.join([DEN_HARTOG, *tmd.variants])})")
    inertia, stiffness, damping = tmd.variants[variant]
    return TmdDesign(tmd.shaft, inertia, stiffness, damping, variant)


def tmd_summary(model, speed_rpm: float | None = None) -> dict:
    """The consistent Den Hartog tuning beside the model's fixed variants (``pbmva tmd``).

    Returns
    -------
    dict
        ``target_order``, ``speed_rpm`` and the keys of
        :meth:`~pbmva_exudyn.absorbers.tmd.TmdTuning.as_dict` (``mu``, ``f_tmd_Hz``,
        ``k_tmd_Nm_per_rad``, ``c_tmd_Nms_per_rad``, ...), plus ``variants``: name ->
        ``inertia_kg_m2``, ``mu``, ``f_tmd_Hz``, ``k_tmd_Nm_per_rad``, ``c_tmd_Nms_per_rad``,
        ``zeta`` (damping over ``2 J_TMD omega_0``) and ``mu_matching_damping``, the mass
        ratio at which the Den Hartog formula would give the variant's damping: None, with a
        ``mu_matching_note``, when no mass ratio gives it (``zeta >= sqrt(3/8)``, e.g. the
        paper's variant tuned below about 85 rpm).

    Example
    -------
    >>> from pbmva_exudyn.drivetrain.files.model_file import load_model
    >>> s = tmd_summary(load_model("models/wind_turbine.toml"))
    >>> round(s["c_tmd_Nms_per_rad"]), round(s["variants"]["paper"]["c_tmd_Nms_per_rad"], 2)
    (992, 254.22)
    """
    tmd = _tmd_settings(model, "tmd_summary")
    tuning = tmd_tuning(model, speed_rpm)
    omega0 = 2.0 * math.pi * tuning.target_frequency
    variants = {}
    for name, (inertia, stiffness, damping) in tmd.variants.items():
        zeta = damping / (2.0 * inertia * omega0)
        variants[name] = {"inertia_kg_m2": inertia, "mu": inertia / tuning.primary_inertia,
                          "f_tmd_Hz": math.sqrt(stiffness / inertia) / (2.0 * math.pi),
                          "k_tmd_Nm_per_rad": stiffness, "c_tmd_Nms_per_rad": damping, "zeta": zeta,
                          "mu_matching_damping": _mass_ratio_for_zeta(zeta)}
        if variants[name]["mu_matching_damping"] is None:
            variants[name]["mu_matching_note"] = (f"zeta = {zeta:.4g} is at or above sqrt(3/8) = 0.6124, the "
                                                  "Den Hartog damping of an infinite mass ratio: no mass ratio "
                                                  "gives this damping")
    speed = model.operating_point.speed_rpm if speed_rpm is None else float(speed_rpm)
    return {"target_order": tmd.target_order, "speed_rpm": speed, "shaft": tmd.shaft, **tuning.as_dict(),
            "variants": variants}


def _mass_ratio_for_zeta(zeta):
    """mu with ``sqrt(3 mu / (8 (1 + mu)))`` = zeta: where a printed damping would fit Den Hartog;
    None when ``zeta >= sqrt(3/8)``, which no finite mass ratio reaches (JSON has no infinity)."""
    s = 8.0 * zeta**2 / 3.0
    return s / (1.0 - s) if s < 1.0 else None


def _non_negative(v):
    return None if v >= 0 else "must be >= 0"


_SIZE_KEYS = ("magnet_volume_m3", "magnet_mass_kg", "air_gap_radius_m", "axial_length_m", "magnet_thickness_m",
              "outer_radius_m", "ring_rotor_inertia_kg_m2")

# kind -> key -> (type, required, check), with the physical ranges of the model files; every
# float must be finite. Energy swing and stiffness are derived from amplitude and order.
_SCHEMA = {
    "pbmva": {"type": (str, True, None), "shaft": (str, True, None), "aspect_ratio": (float, False, ms.ASPECT_RATIO),
              "include_rotor_inertia": (bool, False, None), "springs": (list, True, None),
              "geometry": (dict, False, None), "magnet_mass_kg": (float, False, _non_negative),
              "axial_length_m": (float, False, _non_negative), "outer_radius_m": (float, False, _non_negative),
              "source": (dict, False, None)},
    "spring": {"pole_pairs": (int, True, ms.ORDER), "amplitude_Nm": (float, True, ms.TORQUE),
               "phase_rad": (float, True, ms.PHASE), "rotor_inertia_kg_m2": (float, False, ms.ROTOR_INERTIA),
               "energy_swing_J": (float, False, _non_negative), "stiffness_Nm_per_rad": (float, False, _non_negative),
               **{key: (float, False, _non_negative) for key in _SIZE_KEYS}},
    "tmd": {"type": (str, True, None), "shaft": (str, True, None), "inertia_kg_m2": (float, True, ms.INERTIA),
            "stiffness_Nm_per_rad": (float, True, ms.STIFFNESS), "damping_Nms_per_rad": (float, True, ms.DAMPING),
            "variant": (str, False, None), "source": (dict, False, None)},
}
_DERIVED_TOLERANCE = 1e-6


def _checked(path, kind, data, label):
    """A copy of the JSON object ``data`` checked against ``_SCHEMA[kind]``, ints made floats where asked."""
    def fail(key, value, problem):
        raise AbsorberFileError(path, key, value, problem)

    if not isinstance(data, dict):
        fail(label or "(file)", data, "must be a JSON object")
    # JSON has no Infinity or NaN, but Python's json module reads them: check_table refuses them
    return ms.check_table(data, _SCHEMA[kind], label, fail, missing=None)


def absorber_from_dict(data, path="<dict>", model=None) -> PbmvaDesign | TmdDesign:
    """A design from its JSON form, checked key by key.

    Stored rotor inertias, energy swings, stiffnesses and sizes must match the ones the
    geometry and the spring formulas give for the stored amplitude (they are derived, not
    free). A file without ``geometry`` is read with the default ring geometry.

    Raises
    ------
    AbsorberFileError
        Naming file, key and value of the first problem.
    """
    if not isinstance(data, dict):
        raise AbsorberFileError(path, "(file)", data, "must be a JSON object with a 'type' key")
    kind = data.get("type")
    if kind == "scheduled":
        return ScheduledPbmva.from_dict(data, path, lambda level: absorber_from_dict(level, path, model),
                                        AbsorberFileError)
    if kind not in ("pbmva", "tmd"):
        raise AbsorberFileError(path, "type", kind, "must be 'pbmva', 'tmd' or 'scheduled'")
    data = _checked(path, kind, data, "")
    if model is not None and data["shaft"] not in model.drivetrain.shafts:
        raise AbsorberFileError(path, "shaft", data["shaft"],
                                f"not a shaft of model {model.name!r} (shafts: {model.drivetrain.shafts})")
    if kind == "tmd":
        return TmdDesign(data["shaft"], data["inertia_kg_m2"], data["stiffness_Nm_per_rad"],
                         data["damping_Nms_per_rad"], data.get("variant", DEN_HARTOG))
    springs = [_checked(path, "spring", s, f"springs[{i}]") for i, s in enumerate(data["springs"])]
    if not springs:
        raise AbsorberFileError(path, "springs", [], "needs at least one spring")
    orders = [s["pole_pairs"] for s in springs]
    for i, n in enumerate(orders):
        if orders.index(n) != i:
            raise AbsorberFileError(path, f"springs[{i}].pole_pairs", n, "a second spring of the same order")
    try:
        geometry = MagnetGeometry.from_dict(data.get("geometry", {}))
    except (TypeError, ValueError) as err:
        raise AbsorberFileError(path, "geometry", data.get("geometry"), str(err)) from None
    design = PbmvaDesign.from_parameters(data["shaft"], orders, [s["amplitude_Nm"] for s in springs],
                                         [s["phase_rad"] for s in springs],
                                         data.get("aspect_ratio", DEFAULT_ASPECT_RATIO),
                                         data.get("include_rotor_inertia", True), geometry)
    for i, (stored, sized) in enumerate(zip(springs, design.springs)):
        for key, value in (("rotor_inertia_kg_m2", sized.rotor_inertia), ("energy_swing_J", sized.energy_swing),
                           ("stiffness_Nm_per_rad", sized.stiffness), *sized.size.to_dict().items()):
            if key in stored and not math.isclose(stored[key], value, rel_tol=_DERIVED_TOLERANCE, abs_tol=1e-12):
                raise AbsorberFileError(path, f"springs[{i}].{key}", stored[key],
                                        f"does not match the amplitude and order ({value:.6g} expected)")
    return design


def save_absorber(design: PbmvaDesign | TmdDesign, path, source: dict | None = None):
    """Write a design to JSON atomically; ``source`` (provenance: model, reduction...) is kept."""
    data = design.to_dict()
    if source:
        data["source"] = source
    write_json(path, data)


def read_absorber(path, model=None) -> PbmvaDesign | TmdDesign:
    """Read and check an absorber JSON file (PBMVA or TMD); ``model`` checks the shaft.

    Raises
    ------
    AbsorberFileError
        For a file that cannot be read, is too large or not UTF-8, is not JSON, or holds a
        design that :func:`absorber_from_dict` refuses.
    """
    text = ms.read_text_file(path, AbsorberFileError)
    try:
        data = json.loads(text)
    except json.JSONDecodeError as err:
        raise AbsorberFileError(path, "(file)", f"line {err.lineno} column {err.colno}",
                                f"not valid JSON: {err.msg}") from None
    except RecursionError:
        raise AbsorberFileError(path, "(file)", ms.MISSING, "not valid JSON: nested too deeply") from None
    return absorber_from_dict(data, path, model)


def load_absorber(path, model=None) -> tuple:
    """Drivetrain elements of an absorber file, ready for ``plant.replace(add=...)``.

    Example
    -------
    >>> import tempfile, os
    >>> path = os.path.join(tempfile.mkdtemp(), "a.json")
    >>> save_absorber(TmdDesign("fast", 0.9378, 4.638e6, 254.22, "paper"), path)
    >>> load_absorber(path)[0].stiffness
    4638000.0
    """
    return read_absorber(path, model).elements()

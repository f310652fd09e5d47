"""A model: a drivetrain with the operating point and the settings of its studies.

:class:`Model` is what the studies take (:func:`~pbmva_exudyn.absorbers.optimization.optimize`,
:func:`~pbmva_exudyn.study.design_study.run_design_study`, the TMD tuning of
:mod:`~pbmva_exudyn.absorbers.designs`, :func:`~pbmva_exudyn.analysis.sweeps.sweep_systems`). A
model file gives one (:func:`~pbmva_exudyn.drivetrain.files.model_file.load_model`), and a script
builds one in Python from a :class:`~pbmva_exudyn.drivetrain.description.components.Drivetrain` and an
:class:`~pbmva_exudyn.drivetrain.description.settings.OperatingPoint`; every other setting has the
default a model file without that table gets. A plain frozen dataclass in SI units, no exudyn.

Example
-------
>>> from pbmva_exudyn.drivetrain.description import components as c
>>> from pbmva_exudyn.gears.geometry import GearGeometry
>>> gear = lambda name, shaft, teeth: c.Gear(name, shaft, GearGeometry(teeth, module=0.008, face_width=0.02))
>>> pair = c.Drivetrain("pair", (gear("pinion", "fast", 25), gear("wheel", "slow", 120),
...                              c.GearMesh("mesh", "pinion", "wheel", 0.707),
...                              c.Inertia("generator", "fast", 1.0), c.Inertia("rotor", "slow", 85.0)))
>>> model = Model(pair, OperatingPoint.from_rpm("fast", 1000.0, "slow", 15e3),
...               absorber=AbsorberSettings("fast", orders=(25,), max_amplitude=2e3))
>>> model.name, model.controller.bandwidth, model.absorber.orders  # bandwidth [Hz]
('pair', 2.0, (25,))
>>> Model(pair, model.operating_point).absorber.shaft  # by default on the drive shaft
'fast'
"""

from __future__ import annotations

from dataclasses import dataclass

from .components import Drivetrain
from .settings import AbsorberSettings, ControllerSettings, OperatingPoint, RunupSettings, TmdSettings

__all__ = ["Model", "require_model"]

# field -> its type, in the order checked: the default absorber needs the operating point
_KINDS = {"drivetrain": Drivetrain, "operating_point": OperatingPoint, "controller": ControllerSettings,
          "runup": RunupSettings, "absorber": AbsorberSettings}


@dataclass(frozen=True)
class Model:
    """A drivetrain, where it runs and how its absorbers are designed.

    Parameters
    ----------
    drivetrain : Drivetrain
        The plant: gears, meshes, inertias, shaft springs (drives and loads come from the
        operating point and the controller).
    operating_point : OperatingPoint
        Drive shaft speed [rad/s] and load torque [Nm] of the nominal scenario and the designs.
    controller : ControllerSettings
        PI speed controller of the drive shaft (default: 2 Hz bandwidth, damping ratio 1).
    absorber : AbsorberSettings, optional
        Where and how a PBMVA is designed: shaft, candidate orders per revolution of that
        shaft [-], amplitude bound [Nm]. Default: ``AbsorberSettings(drive_shaft)``, as a model
        file without ``[absorber]`` (no orders given: the designs take the first mesh order that
        is whole on the shaft and its harmonics).
    runup : RunupSettings
        Speed ramp of a run-up (default: 0 to 1250 rpm in 4 s).
    tmd : TmdSettings, optional
        Den Hartog TMD design (target order [-], inertia [kg m^2] or mass ratio [-]); the TMD
        tuning needs it.
    dofs : int
        Kinematic level of the designs' simulations: 1 (a spin per shaft) or 6.
    bodies : str
        At 6 DOF, how ``pbmva simulate`` moves the shafts: ``"linear"`` (the linear lateral model, the
        default) or ``"rigid"`` (exudyn rigid bodies with gyroscopic terms).
    name, description : str
        Default: the drivetrain's.
    path : str
        The model file read, empty for a model built in Python (error messages name it).

    Raises
    ------
    TypeError
        For a field of the wrong type (a Drivetrain where settings belong, say).
    ValueError
        For a shaft of the operating point, the absorber or the TMD that is not a shaft of the
        drivetrain, or ``dofs`` other than 1 or 6.
    """

    drivetrain: Drivetrain
    operating_point: OperatingPoint
    controller: ControllerSettings = ControllerSettings()
    absorber: AbsorberSettings | None = None
    runup: RunupSettings = RunupSettings()
    tmd: TmdSettings | None = None
    dofs: int = 1
    name: str = ""
    description: str = ""
    path: str = ""
    bodies: str = "linear"

    def __post_init__(self):
        for field, kind in _KINDS.items():
            value = getattr(self, field)
            if field == "absorber" and value is None:
                # as a model file without [absorber]: on the drive shaft
                value = AbsorberSettings(self.operating_point.drive_shaft)
                object.__setattr__(self, field, value)
            if not isinstance(value, kind):
                raise TypeError(f"Model({field}=...) takes a pv.{kind.__name__}, got {_kind(value)}")
        if self.tmd is not None and not isinstance(self.tmd, TmdSettings):
            raise TypeError(f"Model(tmd=...) takes a pv.TmdSettings or None, got {_kind(self.tmd)}")
        if self.bodies not in ("linear", "rigid"):
            raise ValueError(f"Model(bodies={self.bodies!r}): must be 'linear' or 'rigid'")
        if self.dofs not in (1, 6):
            raise ValueError(f"Model(dofs={self.dofs!r}): must be 1 or 6")
        shafts = self.drivetrain.shafts
        named = {"operating_point.drive_shaft": self.operating_point.drive_shaft,
                 "operating_point.load_shaft": self.operating_point.load_shaft, "absorber.shaft": self.absorber.shaft}
        if self.tmd is not None:
            named["tmd.shaft"] = self.tmd.shaft
        for field, shaft in named.items():
            if shaft not in shafts:
                raise ValueError(f"Model {field} = {shaft!r}: not a shaft of drivetrain {self.drivetrain.name!r} "
                                 f"(shafts: {', '.join(shafts)})")
        for field in ("name", "description"):
            if not getattr(self, field):
                object.__setattr__(self, field, getattr(self.drivetrain, field))


def _kind(value) -> str:
    """``"a Drivetrain"``, ``"an OperatingPoint"``, ``"None"``: what was passed, for a message."""
    if value is None:
        return "None"
    name = type(value).__name__
    return f"{'an' if name[0] in 'AEIOU' else 'a'} {name}"


def require_model(model, caller: str) -> Model:
    """``model`` if it is a :class:`Model`, else a TypeError that says what to pass.

    Example
    -------
    >>> from pbmva_exudyn.drivetrain.files.model_file import load_model
    >>> require_model(load_model("wind_turbine").drivetrain, "optimize")
    Traceback (most recent call last):
    ...
    TypeError: optimize() needs a pv.Model(drivetrain=..., operating_point=...), got a Drivetrain
    """
    if not isinstance(model, Model):
        raise TypeError(f"{caller}() needs a pv.Model(drivetrain=..., operating_point=...), got {_kind(model)}")
    return model

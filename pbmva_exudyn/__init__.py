"""pbmva-exudyn: gearbox dynamics with time-varying mesh stiffness on EXUDYN, and phase bound
magnetic vibration absorbers (PBMVA) against gear-mesh torque ripple.

The data flow is one way: a model file (:func:`load_model`) or the Python API gives a plain
:class:`Drivetrain` description; a scenario (:func:`nominal`, :func:`runup`) resolves it once,
builds the exudyn system, solves it and returns a :class:`Result` of numpy arrays; metrics,
order analysis, plots and reports read the result. The optimizer (:func:`optimize`) only
changes the description and reads metrics.

The sub-packages are layers, each importing only from those below it:
``gears`` and ``signals`` (numbers and signal processing), ``drivetrain`` (description,
builder, scenarios, results), ``absorbers`` (PBMVA and TMD design), ``analysis`` (sweeps,
run-ups, comparisons), ``study`` (the paper study and the commands' studies), and the
command line on top. The everyday names are here.

Units: SI inside and in the Python API (rad/s, Nm, m); rpm only where a name says so
(``speed_rpm``, :meth:`OperatingPoint.from_rpm`, ``1000 * RPM``).

Example
-------
>>> import pbmva_exudyn as pv
>>> model = pv.load_model("wind_turbine")
>>> result = pv.nominal(model.drivetrain, model.operating_point, model.controller)
>>> round(result.metrics()["contact_force_mean_N"] / 1e3, 1)  # 15 kNm over the wheel's base radius [kN]
33.3
"""

from .absorbers.designs import PbmvaDesign, TmdDesign, load_absorber, save_absorber, tmd_for_model, tmd_tuning
from .absorbers.optimization import optimize
from .absorbers.tmd import den_hartog
from .drivetrain.components import (ActiveRippleCancellation, Drivetrain, Gear, GearMesh, Inertia, LoadTorque,
                                    MagneticSpring, ShaftSpring, SpeedController, SpeedProfile, SpeedSource,
                                    TunedMassDamper)
from .drivetrain.modal import linear_modes
from .drivetrain.model_file import ModelFileError, load_model
from .drivetrain.results import Result
from .drivetrain.scenarios import nominal, runup
from .drivetrain.settings import (RPM, AbsorberSettings, ControllerSettings, OperatingPoint, RunupSettings,
                                  SolverSettings)
from .gears.geometry import GearGeometry
from .signals.order_analysis import order_amplitudes, order_spectrum
from .study.design_study import run_design_study
from .version import __version__

__all__ = [
    "__version__", "load_model", "ModelFileError",
    "Drivetrain", "Inertia", "Gear", "GearGeometry", "ShaftSpring", "GearMesh", "SpeedProfile", "SpeedSource",
    "SpeedController", "LoadTorque", "MagneticSpring", "ActiveRippleCancellation", "TunedMassDamper",
    "RPM", "OperatingPoint", "ControllerSettings", "RunupSettings", "SolverSettings", "AbsorberSettings",
    "nominal", "runup", "Result", "linear_modes",
    "optimize", "run_design_study", "PbmvaDesign", "TmdDesign", "load_absorber", "save_absorber",
    "den_hartog", "tmd_tuning", "tmd_for_model",
    "order_amplitudes", "order_spectrum",
]

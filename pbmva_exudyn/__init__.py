"""pbmva-exudyn: gearbox dynamics with time-varying mesh stiffness on EXUDYN, and phase bound
magnetic vibration absorbers (PBMVA) against gear-mesh torque ripple.

The data flow is one way: a model file (:func:`load_model`) or the Python API gives a plain
:class:`Drivetrain` description; a scenario (:func:`nominal`, :func:`runup`) resolves it once,
builds the exudyn system, solves it and returns a :class:`Result` of numpy arrays; metrics,
order analysis, plots and reports read the result. The optimizer (:func:`optimize`) only
changes the description and reads metrics. The studies (:func:`optimize`,
:func:`run_design_study`, :func:`tmd_tuning`, :func:`sweep_systems`) take a :class:`Model`: the
drivetrain with its operating point and settings, which a model file gives or a script builds
(``pv.Model(drivetrain=..., operating_point=...)``, docs/python_api.md).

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

import importlib

from .version import __version__

# name -> the module that defines it. The names are imported when first used (PEP 562), so that
# `python -m pbmva_exudyn` starts its command line (and its Ctrl-C handling) before exudyn, scipy
# and matplotlib load, and `import pbmva_exudyn` costs nothing until a name is used.
_NAMES = {
    "absorbers.designs": ("PbmvaDesign", "TmdDesign", "load_absorber", "save_absorber", "tmd_for_model",
                          "tmd_tuning"),
    "absorbers.optimization": ("optimize",),
    "absorbers.tmd": ("den_hartog",),
    "analysis.sweeps": ("Sweep", "absorber_verdict", "sweep_systems"),
    "drivetrain.description.components": ("ActiveRippleCancellation", "Drivetrain", "Gear", "GearMesh", "Inertia",
                                          "LoadTorque", "MagneticSpring", "PlanetaryStage", "ShaftSpring",
                                          "SpeedController", "SpeedProfile", "SpeedSource", "TunedMassDamper"),
    "drivetrain.description.model": ("Model",),
    "drivetrain.plant.modal": ("linear_modes",),
    "drivetrain.plant.mode_table": ("mode_table",),
    "drivetrain.files.model_file": ("ModelFileError", "load_model"),
    "drivetrain.results.results": ("Result",),
    "drivetrain.solve.scenarios": ("nominal", "runup"),
    "drivetrain.description.settings": ("RPM", "AbsorberSettings", "ControllerSettings", "OperatingPoint",
                                        "RunupSettings", "SolverSettings", "TmdSettings"),
    "gears.geometry": ("GearGeometry",),
    "signals.order_analysis": ("order_amplitudes", "order_spectrum"),
    "study.design_study": ("run_design_study",),
}
_MODULE_OF = {name: module for module, names in _NAMES.items() for name in names}


def __getattr__(name):
    if name not in _MODULE_OF:
        raise AttributeError(f"module 'pbmva_exudyn' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{_MODULE_OF[name]}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_MODULE_OF))

__all__ = [
    "__version__", "load_model", "ModelFileError", "Model",
    "Drivetrain", "Inertia", "Gear", "GearGeometry", "ShaftSpring", "GearMesh", "SpeedProfile", "SpeedSource",
    "SpeedController", "LoadTorque", "MagneticSpring", "ActiveRippleCancellation", "TunedMassDamper",
    "RPM", "OperatingPoint", "ControllerSettings", "RunupSettings", "SolverSettings", "AbsorberSettings", "TmdSettings",
    "PlanetaryStage", "nominal", "runup", "Result", "linear_modes", "mode_table",
    "optimize", "run_design_study", "PbmvaDesign", "TmdDesign", "load_absorber", "save_absorber",
    "den_hartog", "tmd_tuning", "tmd_for_model",
    "order_amplitudes", "order_spectrum", "sweep_systems", "Sweep", "absorber_verdict",
]

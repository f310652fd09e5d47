"""pbmva-exudyn: gearbox torsional dynamics and phase bound magnetic vibration absorbers.

The data flow is one way: a model file or the Python API gives a plain
:class:`~pbmva_exudyn.components.Drivetrain` description, the builder turns it into an
exudyn system, a scenario solves it into a :class:`~pbmva_exudyn.results.Result`, and
metrics, order analysis, plots and reports read the result.
"""

__version__ = "0.1.0"

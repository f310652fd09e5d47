"""Independent scipy reference model of a spur gear pair with time-varying mesh stiffness.

This package re-implements, with :func:`scipy.integrate.solve_ivp` and nothing from
``pbmva_exudyn``, the torsional gear-pair equations of the project (DESIGN-NOTES sec. 1-4),
and the hand formulas that give their numbers from the raw gear data. The test-suite uses
it to cross-check the EXUDYN model, the benchmark as the speed baseline;
``tests/scipy_reference.py`` measures its accuracy and cost.

Modules
-------
* :mod:`.gear_formulas` -- base radius, contact ratio, ISO 6336 ``K_ave``, blank inertia,
  mesh damping, PI gains: hand formulas.
* :mod:`.cases` -- the paper's cases from Table 2's raw data (:func:`wind_turbine_params`).
* :mod:`.mesh_force` -- Cai-Hayashi stiffness and the contact force.
* :mod:`.nominal` -- :func:`simulate_nominal`, PI speed controller on shaft a.
* :mod:`.runup` -- :func:`simulate_runup`, ideal speed ramp on shaft a, and the instants it
  crosses the stiffness jumps (:func:`stiffness_jump_times`).

Shaft ``a`` drives shaft ``b``; every angle is positive in its own shaft's direction of
rotation; ``delta = rb_a theta_a - rb_b theta_b`` is the deflection on the line of action.

Integration coordinates
-----------------------
The deflection ``delta`` (~1e-4 m) is a tiny difference of two large, growing angles
(~30 rad after 0.3 s at 1000 rpm). Integrating the absolute angles would make ``rtol``
act on ``|theta|`` and ruin ``delta``. The same equations are therefore integrated in
well-scaled coordinates (an exact linear change of variables, nothing is linearised) that
each scenario's module names. ``atol=None`` gives ``atol_i = rtol * scale_i`` with the
natural scale of each state (static deflection ``F0/K_ave`` for ``delta``, that times the
mesh angular frequency for ``v_delta``, divided by ``rb_a`` for the shaft-a angles): every
state is then held to the same *relative* accuracy.
"""

from .cases import gear_pair_params, runup_params, wind_turbine_params
from .gear_formulas import equivalent_mass, mesh_damping
from .mesh_force import stiffness_factor
from .nominal import simulate_nominal
from .runup import simulate_runup, stiffness_jump_times

__all__ = [
    "equivalent_mass",
    "gear_pair_params",
    "mesh_damping",
    "runup_params",
    "simulate_nominal",
    "simulate_runup",
    "stiffness_factor",
    "stiffness_jump_times",
    "wind_turbine_params",
]

"""Accuracy and cost of the independent scipy reference model (``tests/scipy_model``).

Run ``python tests/scipy_reference.py`` (~25 s) to re-measure the table below; the
test-suite and the benchmark import the model from :mod:`scipy_model`.

Accuracy and cost (measured, wind-turbine nominal case)
-------------------------------------------------------
Case: :func:`scipy_model.wind_turbine_params` (z 25/120, m 8 mm, J_a 1.0242, J_b 97.84 kg m^2,
eps 1.7415, K_ave 4.4781e8 N/m, zeta 0.707 of the gear pair -> c 4.848e4 N s/m, T_load
15 kNm, 1000 rpm, PI from a 2 Hz bandwidth on J_sys = 5.2708 kg m^2: K_p 132.5, K_i 832.3),
0.3 s simulated. Cost function: contact-force peak-to-peak over the two whole fast-shaft
revolutions ``[0.18 s, 0.30 s]``, sampled every 0.5 us. Reference: DOP853, rtol 1e-11.
Default ``atol`` (``rtol`` times the state scales). Times: the ``solve_ivp`` call with
``t_eval=None``, best of 3, on a shared 2-core machine (Python 3.11, scipy 1.17).

==========  ======  ========  ==========  ===============  ======  =========
method      rtol    p2p [N]   vs ref      vs looser rtol   nfev    time [s]
==========  ======  ========  ==========  ===============  ======  =========
RK45        1e-4    37620.6   -1.04 %                      13874   0.081
RK45        5e-5    38123.7   +0.28 %     +1.34 %          15770   0.088
RK45        1e-5    38366.9   +0.92 %     +0.64 %          26018   0.14
RK45        1e-6    38017.7   +0.00 %     -0.91 %          39968   0.22
RK45        1e-7    38018.6   +0.00 %     +0.00 %          57458   0.31
DOP853      1e-3    37947.9   -0.18 %                      29306   0.14
DOP853      1e-4    38104.2   +0.23 %     +0.41 %          46190   0.23
DOP853      1e-5    38036.6   +0.05 %     -0.18 %          56114   0.27
DOP853      1e-6    38019.5   +0.00 %     -0.04 %          75194   0.36
LSODA       1e-3    38223.9   +0.54 %                       9937   0.024
LSODA       3e-4    38154.5   +0.36 %     -0.18 %          14041   0.033
LSODA       1e-4    38075.9   +0.15 %     -0.21 %          15857   0.037
LSODA       1e-5    38023.1   +0.01 %     -0.14 %          22300   0.052
LSODA       1e-6    38017.9   +0.00 %     -0.01 %          29150   0.071
RK23        1e-4    38007.1   -0.03 %                      16190   0.11
RK23        1e-5    38020.0   +0.01 %     +0.03 %          28193   0.19
Radau       1e-4    38019.0   +0.00 %                      36915   0.84
==========  ======  ========  ==========  ===============  ======  =========

Settings that reach 1 % on the p2p *and* are converged by the rule "tightening changes
the p2p by < 0.2 %": **RK45 rtol 1e-6** (RK45's error is not monotonic here: 5e-5 is
+0.28 % by luck, 1e-5 +0.92 %), **DOP853 rtol 1e-4**, **LSODA rtol 1e-3** (1e-4 for
margin; the cheapest, ~4x below RK45 5e-5). The cheapest within 1 %, whatever the rule: RK45 5e-5 and
LSODA 1e-3 (the benchmark's). The test-suite checks RK45 5e-5, DOP853 1e-4 and LSODA
1e-3 / 1e-4 against RK45 1e-6. (The previous table, with zeta on the whole drivetrain,
the ``"shafts"`` damping, gave by the same rule RK45 5e-5, DOP853 1e-4 and LSODA 1e-3: the lightly damped
default needs the tighter RK45.)

Converged values: mean contact force 33256.1 N over the window (T_load/rb_b = 33255.6 N),
p2p 38.02 kN. The p2p hardly depends on the sampling with this damping: 38020.7 N sampled
every 0.1 us, 38017.7 N at 0.5 us and 1 us, 37979.4 N at 10 us (-0.10 %). With the
``"shafts"`` damping the maximum sat right after the stiffness jump at s = 0 and 10 us
sampling lost 1.6 %: compare implementations on the same sampling grid all the same.
Dense ``t_eval`` is not free: 300 000 output points add ~0.12 s of interpolation (RK45
rtol 1e-6: 0.22 s -> 0.34 s); the step sequence does not depend on ``t_eval``.

Other measured facts
--------------------
* Mesh mode (constant stiffness, no controller): 348.40 Hz = sqrt(K_ave/m_eq)/(2 pi),
  m_eq 93.449 kg of all inertia on the two shafts, so order 25 meets it at 836 rpm. With
  the driver speed-prescribed (run-up) the mode is sqrt(K_ave rb_b^2/J_b)/(2 pi) = 153.6 Hz
  (order 25 at 369 rpm). The default damping takes the m_eq of the two gear blanks alone,
  2.6255 kg: c = 48 485 N s/m, an effective zeta of 0.1185 on the 348 Hz mode.
* Energy: the stiffness depends on the mesh angle but the mesh force acts only along the
  deflection, so the modulation of ``K_m`` does work on the mesh spring,
  ``int 1/2 delta^2 dK_m``. In the nominal case it is +152.9 W, against 127.3 W mesh
  dissipation and 327 kW throughput: ``mean(T_motor omega_a) - mean(T_load omega_b)`` is
  -25.6 W, not +127 W. The balance closes only with that term (see the tests).
* Without a load-independent excitation the model is (up to the mesh-phase shift of the
  deflection) linear in the load: the ripple scales with the load and light load alone
  does not separate the teeth. A magnetic spring (e.g. order 25, 1 kNm) at 500 Nm does.
"""

from __future__ import annotations

import math

import numpy as np

from scipy_model import simulate_nominal, wind_turbine_params

CASES = (("RK45", (1e-4, 5e-5, 1e-5, 1e-6, 1e-7)), ("DOP853", (1e-3, 1e-4, 1e-5, 1e-6)),
         ("LSODA", (1e-3, 3e-4, 1e-4, 1e-5, 1e-6)), ("RK23", (1e-4, 1e-5)), ("Radau", (1e-4,)))
"""Methods and tolerances of the table, each list from loose to tight."""

REFERENCE = ("DOP853", 1e-11)
WINDOW_START, END_TIME = 0.18, 0.3
"""Start of the two-revolution window and end of the run [s]."""


def accuracy_study(repeats: int = 3) -> str:
    """Re-measure the accuracy/cost table of the module docstring; returns it as text."""
    p = wind_turbine_params()
    t0 = WINDOW_START
    t1 = t0 + 2 * 2.0 * math.pi / p["omega_ref"]

    def sampled(dt, method, rtol):
        return simulate_nominal(**p, t_end=END_TIME, t_eval=np.arange(t0, t1, dt), method=method, rtol=rtol)["force"]

    ref_force = sampled(5e-7, *REFERENCE)
    ref = np.ptp(ref_force)
    lines = [f"reference p2p {ref:.1f} N, mean {ref_force.mean():.1f} N "
             f"(T_load/rb_b = {p['load_torque'] / p['rb_b']:.1f} N)",
             f"method  rtol   p2p [N]   vs ref    vs looser rtol   nfev   solve_time_s (best of {repeats})"]
    for method, rtols in CASES:
        previous = None
        for rtol in rtols:
            value = np.ptp(sampled(5e-7, method, rtol))
            runs = [simulate_nominal(**p, t_end=END_TIME, method=method, rtol=rtol) for _ in range(repeats)]
            change = "" if previous is None else f"{100 * (value / previous - 1):+.2f} %"
            lines.append(f"{method:7s} {rtol:.0e}  {value:8.1f}  {100 * (value / ref - 1):+6.2f} %  {change:>10s}  "
                         f"{runs[0]['nfev']:7d}  {min(r['solve_time_s'] for r in runs):.3f}")
            previous = value
    for dt in (1e-7, 5e-7, 1e-6, 1e-5):
        lines.append(f"reference p2p sampled every {dt:.0e} s: {np.ptp(sampled(dt, *REFERENCE)):.1f} N")
    return "\n".join(lines)


if __name__ == "__main__":
    print(accuracy_study())

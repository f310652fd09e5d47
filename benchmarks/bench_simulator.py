"""Wall time of the nominal wind-turbine point: the exudyn paths against solve_ivp.

The nominal point (1000 rpm, 15 kNm, PI controller, 0.3 s simulated at the default step)
is run, in one process, best of ``--repeat``:

1. exudyn, compiled symbolic user functions (the default, ``formulation="symbolic"``);
2. exudyn, plain-Python user functions (``formulation="python"``);
3. the independent solve_ivp model (tests/scipy_reference.py) at the settings its
   docstring table gives for 1 % on the contact-force p2p (RK45 rtol 5e-5, LSODA rtol
   1e-3), with the error achieved in this run;
4. exudyn with constant mesh stiffness (``formulation="linear"``): the engine's floor.

Every p2p is compared with a tight solve_ivp run (DOP853 rtol 1e-11) on exudyn's output
grid at the same mesh phases (the p2p depends on the sampling because the peak sits right
after the stiffness jump; see tests/test_crosscheck_scipy.py for the phase shift).
Then the default path's call is split into its parts. Prints tables; asserts nothing.

Run from the repository root::

    python benchmarks/bench_simulator.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
from scipy_model import mesh_damping, simulate_nominal  # noqa: E402

from pbmva_exudyn.drivetrain import components as c  # noqa: E402
from pbmva_exudyn.drivetrain.builder import build  # noqa: E402
from pbmva_exudyn.drivetrain.model_file import load_model  # noqa: E402
from pbmva_exudyn.drivetrain.results import Result  # noqa: E402
from pbmva_exudyn.drivetrain.scenarios import choose_step, nominal, nominal_drivetrain, settling_time  # noqa: E402
from pbmva_exudyn.drivetrain.settings import RPM, SolverSettings  # noqa: E402
from pbmva_exudyn.drivetrain.statics import static_state  # noqa: E402

MODEL = load_model(ROOT / "models" / "wind_turbine.toml")
END_TIME = 0.3
# the cheapest settings that reach 1 % on the p2p, from the reference's docstring table
MATCHING = (("RK45", 5e-5), ("LSODA", 1e-3))
TIGHT = ("DOP853", 1e-11)
TARGETS = {"solve_ivp": 5.0, "floor": 2.0}


COARSE_STEP = 1.5
"""Step multiple of the extra exudyn row: about the coarsest step still within 1 % of the p2p."""


def _timed(function):
    started = time.perf_counter()
    value = function()
    return time.perf_counter() - started, value


def _best(repeat, function):
    """``(best wall time, values of all runs)`` of ``repeat`` calls."""
    runs = [_timed(function) for _ in range(repeat)]
    return min(t for t, _ in runs), [v for _, v in runs]


class Reference:
    """The solve_ivp model of an exudyn nominal run, sampled at the mesh phases of its window."""

    def __init__(self, r):
        dt, p = r.drivetrain, r.mesh
        j_a, j_b = dt.shaft_inertia(p.driver_shaft), dt.shaft_inertia(p.driven_shaft)
        zeta = next(m for m in dt.of_type(c.GearMesh) if m.name == p.name).damping_ratio
        speed = r.settings["speed_rpm"] * RPM
        self.kwargs = dict(J_a=j_a, J_b=j_b, rb_a=p.driver_radius, rb_b=p.driven_radius, z_a=p.driver_teeth,
                           eps=p.contact_ratio, k_ave=p.k_ave,
                           c_mesh=mesh_damping(zeta, p.k_ave, j_a, j_b, p.driver_radius, p.driven_radius),
                           omega_ref=speed, load_torque=r.settings["load_torque_Nm"],
                           kp=r.settings["kp_Nms_per_rad"], ki=r.settings["ki_Nm_per_rad"])
        # the reference starts the fast shaft delta0/rb_a ahead, so it runs the same motion
        # delta0/(rb_a omega) earlier
        self.shift = p.deflection(r.angles[p.driver_shaft][0], r.angles[p.driven_shaft][0]) / (p.driver_radius * speed)
        self.window_times = r.time[r.in_window()]

    def run(self, method, rtol, times=None):
        times = self.window_times if times is None else times
        return simulate_nominal(**self.kwargs, t_end=self.window_times[-1], t_eval=times - self.shift,
                                method=method, rtol=rtol)


def _exudyn(formulation, step=None):
    m = MODEL
    return nominal(m.drivetrain, m.operating_point, m.controller, SolverSettings(step=step, formulation=formulation),
                   end_time=END_TIME)


def _p2p(r):
    return float(np.ptp(r.contact_force[r.mesh.name][r.in_window()]))


def _profile(repeat):
    """Best-of-``repeat`` wall time of each part of the default call [s]."""
    m = MODEL
    op, solver = m.operating_point, SolverSettings()

    def setup():
        dt, gains = nominal_drivetrain(m.drivetrain, op, m.controller)
        return dt, gains, settling_time(dt, op.drive_shaft), choose_step(dt, op.drive_shaft, op.speed, solver)

    parts = {}
    parts["drivetrain, settling time, step (modal)"], ((dt, gains, settle, step), *_) = _best(repeat, setup)
    parts["static equilibrium"], (state, *_) = _best(repeat, lambda: static_state(dt, op.drive_shaft, op.speed))
    parts["build, symbolic"], systems = _best(repeat, lambda: build(dt, state, "symbolic"))
    build_python, _ = _best(repeat, lambda: build(dt, state, "python"))
    # the Python build is the same system without recording the expressions
    parts["  of which recording the expressions (vs Python build)"] = parts["build, symbolic"] - build_python
    method = _exudyn("symbolic").settings["method"]
    solves = [_timed(lambda s=s: s.solve(END_TIME, step, solver.spectral_radius, solver.output_every, method))
              for s in systems]
    raws = [raw for _, raw in solves]
    parts["exudyn SolveSystem"] = min(raw.solve_time for raw in raws)
    parts["solve() outside SolveSystem (settings, sensor read)"] = min(t - raw.solve_time for t, raw in solves)
    window = (END_TIME - 2 * 2 * np.pi / op.speed, END_TIME)
    settings = dict(gains, speed_rpm=op.speed_rpm, load_torque_Nm=op.load_torque, settle_time_s=settle)
    parts["Result.from_raw (forces, torques)"], results = _best(
        repeat, lambda: Result.from_raw(raws[0], systems[0], "nominal", op.drive_shaft, window, settings))
    parts["Result.metrics (not in the call; order analysis)"], _ = _best(repeat, results[0].metrics)
    return parts


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=3, help="best of N runs (default 3)")
    args = parser.parse_args(argv)
    n = args.repeat

    rows = {}
    for label, formulation in (("exudyn symbolic (default)", "symbolic"), ("exudyn python user functions", "python"),
                               ("exudyn linear mesh (floor)", "linear")):
        call, runs = _best(n, lambda f=formulation: _exudyn(f))
        rows[label] = dict(solve=min(r.settings["solve_time_s"] for r in runs), call=call, r=runs[0],
                           work=f"{runs[0].settings['steps']} steps", p2p=_p2p(runs[0]))
    default = rows["exudyn symbolic (default)"]["r"]
    # the cheapest solve_ivp tolerances within 1 % are compared below; this is exudyn's counterpart
    coarse = COARSE_STEP * default.settings["step_s"]
    call, runs = _best(n, lambda: _exudyn("symbolic", coarse))
    rows[f"exudyn symbolic, {COARSE_STEP:g}x step"] = dict(
        solve=min(r.settings["solve_time_s"] for r in runs), call=call, r=runs[0],
        work=f"{runs[0].settings['steps']} steps", p2p=_p2p(runs[0]))
    reference = Reference(default)
    tight = reference.run(*TIGHT)
    tight_p2p = float(np.ptp(tight["force"]))
    for method, rtol in MATCHING:
        call, runs = _best(n, lambda m=method, t=rtol: reference.run(m, t))
        rows[f"solve_ivp {method} rtol {rtol:g}"] = dict(
            solve=min(o["solve_time_s"] for o in runs), call=call, work=f"{runs[0]['nfev']} nfev",
            p2p=float(np.ptp(runs[0]["force"])))
    t0, t1 = default.window
    fine = reference.run(*TIGHT, times=np.arange(t0, t1, 5e-7))
    step = default.settings["step_s"]

    print(f"Nominal wind-turbine point: {default.settings['speed_rpm']:.0f} rpm, "
          f"{default.settings['load_torque_Nm'] / 1e3:g} kNm, {END_TIME} s simulated, best of {n}")
    print(f"exudyn: {default.settings['method']}, {default.settings['steps']} steps of {step:.3g} s "
          "(the default step); "
          f"window {t0:.4g}-{t1:.4g} s, {reference.window_times.size} samples")
    print(f"tight reference {TIGHT[0]} rtol {TIGHT[1]:g} at exudyn's output phases: p2p {tight_p2p:.1f} N "
          f"(sampled every 0.5 us: {np.ptp(fine['force']):.1f} N)")
    print()
    head = f"{'path':34s} {'solve [s]':>10s} {'call [s]':>10s} {'work':>14s} {'p2p [N]':>10s} {'vs tight':>9s}"
    print(head)
    print("-" * len(head))
    for label, row in rows.items():
        error = "-" if "floor" in label else f"{100 * (row['p2p'] / tight_p2p - 1):+.2f} %"
        print(f"{label:34s} {row['solve']:10.4f} {row['call']:10.4f} {row['work']:>14s} {row['p2p']:10.1f} "
              f"{error:>9s}")
    print("(solve: the integrator alone; call: the whole scenario call incl. build and post-processing;\n"
          " the floor has constant stiffness, so it has no ripple to compare)")
    print()
    ours = rows["exudyn symbolic (default)"]
    for name in ("exudyn symbolic (default)", f"exudyn symbolic, {COARSE_STEP:g}x step"):
        mine = rows[name]
        print(f"speed-up of {name} (solve / call):")
        comparisons = [(label, "solve_ivp") for label in rows if label.startswith("solve_ivp")]
        if mine is ours:
            comparisons.append(("exudyn python user functions", None))
        for label, target in comparisons:
            row = rows[label]
            solve, call = row["solve"] / mine["solve"], row["call"] / mine["call"]
            verdict = "" if target is None else (
                f"   target >= {TARGETS[target]:g}x: {'met' if min(solve, call) >= TARGETS[target] else 'MISSED'}")
            print(f"  vs {label:30s} {solve:6.2f}x / {call:6.2f}x{verdict}")
    floor = rows["exudyn linear mesh (floor)"]
    solve, call = ours["solve"] / floor["solve"], ours["call"] / floor["call"]
    print(f"  default / floor (slowdown)        {solve:6.2f}x / {call:6.2f}x   target <= {TARGETS['floor']:g}x: "
          f"{'met' if max(solve, call) <= TARGETS['floor'] else 'MISSED'}")
    print(f"  exudyn cost per step: default {1e6 * ours['solve'] / ours['r'].settings['steps']:.2f} us, "
          f"floor {1e6 * floor['solve'] / floor['r'].settings['steps']:.2f} us")
    print()
    print(f"where the default call's time goes (best of {n} each):")
    parts = _profile(n)
    for label, seconds in parts.items():
        print(f"  {label:56s} {1e3 * seconds:8.2f} ms")
    print(f"  {'mesh expression in the solve (default - floor SolveSystem)':56s} "
          f"{1e3 * (ours['solve'] - floor['solve']):8.2f} ms")


if __name__ == "__main__":
    main()

"""Cost of the 6-DOF level against the torsional one, on the wind-turbine pair on its bearings.

1. CPU time per step of the nominal drivetrain's exudyn system at 1 DOF and at 6 DOF on the linear
   lateral model and on exudyn rigid bodies (``bodies = "rigid"``), at the same fixed steps (the
   torsional rule's and the 6-DOF rule's), with the symbolic mesh, the same mesh as a Python user
   function (the cross-check path) and the linear constant-stiffness mesh (the engine's floor at
   each level).
2. The nominal evaluation (``nominal()`` at its defaults, periodic start, settling, one revolution)
   at 1 DOF and at 6 DOF on both bodies: steps, step, settling time, CPU time, the ratio to 1 DOF
   (the 6-DOF default must stay within 5x), and what sets the 6-DOF step.
3. The optimiser's throughput at 6 DOF: one order-25 design (``run_design_study`` on a copy of the
   model at ``dofs = 6``) in one process and on two worker processes, evaluations per second, against
   the same design at 1 DOF.

CPU time (``time.process_time``), best of ``--repeat``, except the two-worker design (wall time).
Prints tables; asserts nothing. Run from the repository root::

    python benchmarks/bench_sixdof.py [--repeat 3] [--budget 30]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import tempfile
import time
from pathlib import Path

import pbmva_exudyn as pv
from pbmva_exudyn.drivetrain.plant.lateral_model import sixdof_modes
from pbmva_exudyn.drivetrain.solve.periodic_start import periodic_start
from pbmva_exudyn.drivetrain.build.rigid_builder import build_level
from pbmva_exudyn.drivetrain.solve.scenarios import MODE_CUTOFF, choose_step, nominal, nominal_drivetrain
from pbmva_exudyn.drivetrain.description.settings import SolverSettings
from pbmva_exudyn.study.design_study import run_design_study

from bench_simulator import _cpu  # noqa: E402  (the benchmarks folder is the script's own)

MODEL = pv.load_model("wind_turbine_bearings")


LEVELS = ((1, "linear"), (6, "linear"), (6, "rigid"))
"""``(dofs, bodies)`` of the columns: torsional, 6 DOF on the linear lateral model, 6 DOF on rigid bodies."""


def per_step(repeat, steps=20000):
    """CPU ns a step of the nominal system's solve at each level of :data:`LEVELS`, three meshes, two steps."""
    op, plant = MODEL.operating_point, MODEL.drivetrain
    dt, gains = nominal_drivetrain(plant, op, MODEL.controller)
    start = periodic_start(dt, op.drive_shaft, op.speed, (gains["kp_Nms_per_rad"], gains["ki_Nm_per_rad"]))
    steps_of = {"torsional rule": choose_step(dt, op.drive_shaft, op.speed, SolverSettings()),
                "6-DOF rule": choose_step(dt, op.drive_shaft, op.speed, SolverSettings(dofs=6))}
    rows = []
    for label, step in steps_of.items():
        for formulation in ("symbolic", "python", "linear"):
            system_dt = dt.with_constant_stiffness() if formulation == "linear" else dt
            times = []
            for dofs, bodies in LEVELS:
                def run():
                    system = build_level(system_dt, start, formulation, dofs=dofs, bodies=bodies)
                    started = time.process_time()
                    system.solve(steps * step, step)
                    return time.process_time() - started
                times.append(min(run() for _ in range(repeat)) / steps * 1e9)
            rows.append((label, step, formulation, *times))
    print(f"CPU time per step, {steps} steps of the nominal system (solve only, best of {repeat})")
    print(f"  {'step':>16} {'':>12} {'mesh':>9} {'1 DOF [ns]':>11} {'6 linear':>9} {'6 rigid':>9} "
          f"{'lin/1':>6} {'rig/1':>6} {'rig/lin':>7}")
    for label, step, formulation, one, six, rigid in rows:
        print(f"  {label:>16} {step:12.3g} {formulation:>9} {one:11.0f} {six:9.0f} {rigid:9.0f} "
              f"{six / one:6.2f} {rigid / one:6.2f} {rigid / six:7.2f}")
    return rows


def evaluation(repeat):
    """Nominal evaluation at each level of :data:`LEVELS`, and the mode that sets the 6-DOF step."""
    op = MODEL.operating_point
    out = {}
    for dofs, bodies in LEVELS:
        cpu, result = _cpu(lambda: nominal(MODEL.drivetrain, op, MODEL.controller,
                                           SolverSettings(dofs=dofs, bodies=bodies)), repeat)
        s = result.settings
        out[dofs, bodies] = (cpu, s["steps"], s["step_s"], s["settle_time_s"], result.metrics()["contact_force_p2p_N"])
    print("\nNominal evaluation (nominal() at its defaults)")
    print(f"  {'dofs':>4} {'bodies':>7} {'CPU [s]':>8} {'x 1 DOF':>7} {'steps':>7} {'step [s]':>10} {'settle [s]':>10} "
          f"{'p2p [kN]':>9}")
    one = out[1, "linear"][0]
    for (dofs, bodies), (cpu, steps, step, settle, p2p) in out.items():
        print(f"  {dofs:>4} {bodies if dofs == 6 else '':>7} {cpu:8.3f} {cpu / one:7.2f} {steps:7d} {step:10.3g} "
              f"{settle:10.3g} {p2p / 1e3:9.2f}")
    dt, _ = nominal_drivetrain(MODEL.drivetrain, op, MODEL.controller)
    modes = sixdof_modes(dt)
    mesh = 3 * 25 * op.speed / (2 * math.pi)
    interest = modes.natural_frequencies[modes.natural_frequencies <= MODE_CUTOFF * mesh]
    print(f"  6-DOF step: 100 steps a period of the highest mode that rings below {MODE_CUTOFF:g} x the 3rd mesh "
          f"harmonic ({MODE_CUTOFF * mesh:.0f} Hz): {interest.max():.0f} Hz (the torsional level's: the mesh mode)")
    return out


def throughput(budget):
    """Evaluations per second of an order-25 design at 1 and 6 DOF, one process and two workers."""
    rows = []
    for dofs in (1, 6):
        model = dataclasses.replace(MODEL, dofs=dofs)
        for workers in (1, 2):
            with tempfile.TemporaryDirectory() as out:
                started = time.perf_counter()
                run_design_study(model, combinations=[(25,)], budget=budget, workers=workers, out_dir=out,
                                 progress=False)
                wall = time.perf_counter() - started
                study = json.loads((Path(out) / "study.json").read_text())
            rows.append((dofs, workers, study["simulations"], wall, study["best_orders"]))
    print(f"\nOptimiser: order-25 design, budget {budget} (simulations include the step check and validation)")
    print(f"  {'dofs':>4} {'workers':>7} {'simulations':>11} {'wall [s]':>9} {'per s':>7}")
    for dofs, workers, simulations, wall, _ in rows:
        print(f"  {dofs:>4} {workers:>7} {simulations:>11} {wall:9.2f} {simulations / wall:7.2f}")
    return rows


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--budget", type=int, default=30)
    parser.add_argument("--skip-throughput", action="store_true", help="leave out the optimiser's throughput")
    args = parser.parse_args(argv)
    per_step(args.repeat)
    evaluation(args.repeat)
    if not args.skip_throughput:
        throughput(args.budget)


if __name__ == "__main__":
    main()

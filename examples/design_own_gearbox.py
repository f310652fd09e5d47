"""Design a PBMVA for a gearbox built in Python, without a model file.

An e-machine on the input shaft drives a helical stage (23/89 teeth, normal module 5 mm, 12 deg
helix); a drum on the output shaft takes the load. At 2000 rpm the mesh frequency (767 Hz) lies
above the mesh mode (635 Hz), as in the paper's wind turbine. The absorber's magnetic springs sit
on the input shaft, at the mesh order 23 and its second harmonic 46 counted on that shaft. The
design runs on worker processes, so the script's work stands under ``if __name__ == "__main__":``
(each worker runs the script's top level again). The best design is checked against an
independent nominal run and written for ``pbmva simulate --absorber``.

Run: python examples/design_own_gearbox.py [--budget N] [--workers N] [--out FOLDER]
"""

import argparse
import math
from pathlib import Path

import pbmva_exudyn as pv


def helical_stage() -> pv.Drivetrain:
    """The drivetrain: shafts are names, elements sit on them (SI units: kg m^2, m)."""
    helix = math.radians(12.0)
    pinion = pv.GearGeometry(teeth=23, module=0.005, face_width=0.04, helix_angle=helix)
    wheel = pv.GearGeometry(teeth=89, module=0.005, face_width=0.04, helix_angle=helix)
    return pv.Drivetrain("helical_stage", (
        pv.Inertia("e_machine", "input", 0.2),
        pv.Gear("pinion", "input", pinion), pv.Gear("wheel", "output", wheel),
        pv.Inertia("drum", "output", 8.0),
        pv.GearMesh("stage", "pinion", "wheel", damping_ratio=0.1)))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budget", type=int, default=40, help="evaluations per order configuration")
    parser.add_argument("--workers", type=int, default=2, help="worker processes")
    parser.add_argument("--out", type=Path, default=Path("design_own_gearbox_out"))
    args = parser.parse_args(argv)

    model = pv.Model(drivetrain=helical_stage(),
                     operating_point=pv.OperatingPoint.from_rpm("input", 2000.0, "output", 400.0),
                     controller=pv.ControllerSettings(bandwidth=2.0),
                     absorber=pv.AbsorberSettings("input", orders=(23, 46), max_amplitude=100.0))
    result = pv.optimize(model, budget=args.budget, workers=args.workers, progress=False)
    print(f"original contact-force p2p {result.original_cost:.1f} N")
    for conf in result.configurations:
        print(f"orders {'+'.join(map(str, conf.orders))}: {conf.reduction_percent:.1f} % with "
              f"{', '.join(f'{a:.2f}' for a in conf.design.amplitudes)} Nm")

    best = result.best
    checked = pv.nominal(model.drivetrain.replace(add=best.design.elements()), model.operating_point,
                         model.controller).metrics()["contact_force_p2p_N"]
    print(f"best: orders {'+'.join(map(str, best.orders))}, p2p {best.cost:.1f} N, "
          f"independent nominal run {checked:.1f} N")
    args.out.mkdir(parents=True, exist_ok=True)
    pv.save_absorber(best.design, args.out / "absorber.json")
    return result, checked


if __name__ == "__main__":
    main()

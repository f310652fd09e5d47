"""A two-stage gearbox built in Python, without a model file.

Motor -> flexible coupling -> stage 1 (21/63) -> intermediate shaft -> stage 2 (19/76) ->
output hub with a load. The nominal scenario puts a PI speed-controlled motor on the motor
shaft and the load on the output; the script prints the mesh forces against the torque
balance, the linear modes, and plots the contact force of both stages.

Run: python examples/two_stage_gearbox.py [output folder]
"""

import sys
from pathlib import Path

from pbmva_exudyn.drivetrain.description import components as c
from pbmva_exudyn.drivetrain.plant.mesh_resolution import resolve_meshes
from pbmva_exudyn.gears.geometry import GearGeometry
from pbmva_exudyn.drivetrain.plant.modal import linear_modes
from pbmva_exudyn.drivetrain.results.plots import plot_time_series
from pbmva_exudyn.drivetrain.solve.scenarios import nominal
from pbmva_exudyn.drivetrain.description.settings import RPM, ControllerSettings, OperatingPoint


def gear(name, shaft, teeth, module):
    return c.Gear(name, shaft, GearGeometry(teeth=teeth, module=module, face_width=0.03))


def two_stage_gearbox() -> c.Drivetrain:
    """The drivetrain description: shafts are names, elements sit on them."""
    return c.Drivetrain("two_stage", (
        c.Inertia("e_machine", "motor", 0.5),
        c.ShaftSpring("coupling", "motor", "input", stiffness=2.0e5, damping=5.0),
        gear("g1", "input", 21, 0.004), gear("g2", "middle", 63, 0.004),
        gear("g3", "middle", 19, 0.006), gear("g4", "output", 76, 0.006),
        c.Inertia("hub", "output", 20.0),
        c.GearMesh("stage1", "g1", "g2", damping_ratio=0.1),
        c.GearMesh("stage2", "g3", "g4", damping_ratio=0.1)))


def main(out: Path):
    plant = two_stage_gearbox()
    print("modes [Hz]:", ", ".join(f"{f:.1f}" for f in linear_modes(plant).frequencies))
    op = OperatingPoint("motor", 1500 * RPM, "output", 800.0)
    # the window is 3 motor revolutions by default: one of the middle shaft, whole stage-2 mesh cycles
    result = nominal(plant, op, ControllerSettings(bandwidth=2.0))
    for p in resolve_meshes(plant):
        m = result.metrics(p.name)
        print(f"{p.name}: mean {m['contact_force_mean_N']:.1f} N, p2p {m['contact_force_p2p_N']:.1f} N, "
              f"teeth apart {100 * m['contact_loss_fraction']:.1f} % of the time, "
              f"mesh mode of the pair alone {p.natural_frequency:.0f} Hz")
    out.mkdir(parents=True, exist_ok=True)
    for name in ("stage1", "stage2"):
        plot_time_series(result, path=out / f"{name}_contact_force.png", mesh=name, label=name)
    return result


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("two_stage_out"))

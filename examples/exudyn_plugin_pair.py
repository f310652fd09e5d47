"""The wind-turbine gear pair as a plain exudyn script, with this project's items from the plugin.

An exudyn user's own model: the script makes its ``SystemContainer``, the two shafts' nodes and
inertias itself, then adds the gear mesh (Cai-Hayashi time-varying stiffness, damping, contact
loss), the PI speed-controlled motor, the load and, if asked, magnetic springs through
``pbmva_exudyn.exudyn_items``, and solves with exudyn's ``mbs.SolveDynamic``. Nothing here uses the
project's builder, model files or scenarios: the numbers are the paper's (Table 2, right column),
the controller the 5 Hz rule of ``models/wind_turbine.toml``.

The contact force's peak-to-peak over one fast-shaft revolution after a settling time equals
``pbmva simulate wind_turbine`` to well within 0.5 % (tests/test_exudyn_items.py runs both).

Run: python examples/exudyn_plugin_pair.py [--json FILE] [--spring ORDER:AMPLITUDE_NM:PHASE_RAD ...]
"""

import argparse
import json
import math

import exudyn as exu
import numpy as np
from exudyn import itemInterface as ei

from pbmva_exudyn import exudyn_items as items
from pbmva_exudyn.gears.geometry import GearGeometry

SPEED_RPM = 1000.0  # fast shaft
LOAD_NM = 15000.0  # on the slow shaft
BANDWIDTH_HZ, CONTROLLER_DAMPING = 5.0, 1.0  # PI rule: kp = 2 zeta J w_c, ki = J w_c^2
STEP_S, SETTLE_S = 2.5e-5, 0.3


def build(springs=()):
    """``(mbs, system container, mesh items, sensors, window length [s])`` of the pair."""
    pinion = GearGeometry(teeth=25, module=0.008, face_width=0.020, density=7700.0)
    wheel = GearGeometry(teeth=120, module=0.008, face_width=0.020, density=7700.0)
    inertia_fast = 1.0 + pinion.blank_inertia()  # generator side + gear blank [kg m^2]
    inertia_slow = 85.0 + wheel.blank_inertia()  # rotor side + gear blank
    speed = SPEED_RPM * 2.0 * math.pi / 60.0
    ratio = pinion.teeth / wheel.teeth
    mesh_frequency = pinion.teeth * speed / (2.0 * math.pi)
    # the paper's zeta 0.707 belongs to the gear pair (its m_eq of the two blanks); ISO 6336 with C_B = 1
    mesh = items.pair_mesh("stage", pinion, wheel, damping_ratio=0.707, inertias=(inertia_fast, inertia_slow),
                           c_b=1.0, transition=2.0 * STEP_S * mesh_frequency)

    # static start: the fast shaft at 0, the slow one turned back by the mesh's static deflection
    force = LOAD_NM / mesh.driven_radius
    slow_angle = -force / float(mesh.stiffness_at(mesh.mesh_position(0.0, 0.0))) / mesh.driven_radius

    container = exu.SystemContainer()
    mbs = container.AddSystem()
    nodes, markers = [], []
    for inertia, angle, omega in ((inertia_fast, 0.0, speed), (inertia_slow, slow_angle, speed * ratio)):
        node = mbs.AddNode(ei.Node1D(referenceCoordinates=[0.0], initialCoordinates=[angle],
                                     initialVelocities=[omega]))
        mbs.AddObject(ei.ObjectRotationalMass1D(nodeNumber=node, inertia=inertia))
        nodes.append(node)
        markers.append(mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=node, coordinate=0)))

    # the plugin's items
    mesh_items = items.add_gear_mesh(mbs, nodes, mesh)
    reflected = inertia_fast + inertia_slow * ratio**2
    w_c = 2.0 * math.pi * BANDWIDTH_HZ
    items.add_pi_speed_motor(mbs, markers[0], kp=2.0 * CONTROLLER_DAMPING * reflected * w_c, ki=reflected * w_c**2,
                             times=(0.0,), speeds=(speed,), preload=force * mesh.driver_radius)
    items.add_load_torque(mbs, markers[1], LOAD_NM)
    for order, amplitude, phase in springs:
        items.add_magnetic_spring(mbs, markers[0], amplitude, order, phase)

    output = exu.OutputVariableType
    sensors = {"angles": [mbs.AddSensor(ei.SensorNode(nodeNumber=n, outputVariableType=output.Coordinates,
                                                      storeInternal=True)) for n in nodes],
               "speeds": [mbs.AddSensor(ei.SensorNode(nodeNumber=n, outputVariableType=output.Coordinates_t,
                                                      storeInternal=True)) for n in nodes],
               "force": items.add_mesh_force_sensor(mbs, mesh_items)}
    mbs.Assemble()
    return mbs, container, mesh_items, sensors, 2.0 * math.pi / speed


def solve(springs=()) -> dict:
    """Run to the settling time plus one fast-shaft revolution; the contact force over that revolution."""
    mbs, _container, mesh_items, sensors, window = build(springs)
    end = SETTLE_S + window
    settings = exu.SimulationSettings()
    ti = settings.timeIntegration
    ti.numberOfSteps = int(round(end / STEP_S))
    ti.endTime = ti.numberOfSteps * STEP_S
    ti.verboseMode = 0
    ti.generalizedAlpha.spectralRadius = 0.9
    ti.newton.useModifiedNewton = True
    ti.newton.relativeTolerance = 1e-4
    ti.adaptiveStep = False
    settings.solution.file.write = False
    settings.solution.sensors.writePeriod = STEP_S * (1 - 1e-9)
    mbs.SolveDynamic(settings, solverType=exu.DynamicSolverType.GeneralizedAlpha)

    angles = [mbs.GetSensorStoredData(s) for s in sensors["angles"]]
    speeds = [mbs.GetSensorStoredData(s) for s in sensors["speeds"]]
    t = angles[0][:, 0]
    k = t >= ti.endTime - window - 1e-12
    forces = items.mesh_force_history(mesh_items, t[k], [a[k, 1] for a in angles], [w[k, 1] for w in speeds])
    sampled = mbs.GetSensorStoredData(sensors["force"])[k, 1]
    return {"contact_force_p2p_N": float(np.ptp(forces)), "contact_force_p2p_sampled_N": float(np.ptp(sampled)),
            "contact_force_mean_N": float(np.mean(sampled)), "window_s": [float(ti.endTime - window), ti.endTime],
            "step_s": STEP_S, "springs": [list(s) for s in springs]}


def _spring(text):
    order, amplitude, phase = text.split(":")
    return int(order), float(amplitude), float(phase)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", metavar="FILE", help="write the results as JSON")
    parser.add_argument("--spring", action="append", type=_spring, default=[], metavar="ORDER:AMPLITUDE:PHASE",
                        help="a magnetic spring on the fast shaft: pole pairs, amplitude [Nm], phase [rad]")
    args = parser.parse_args(argv)
    result = solve(args.spring)
    print(f"contact force p2p {result['contact_force_p2p_N'] / 1e3:.3f} kN over {result['window_s']} s "
          f"(sampled {result['contact_force_p2p_sampled_N'] / 1e3:.3f} kN, "
          f"mean {result['contact_force_mean_N'] / 1e3:.3f} kN)")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(result, f, indent=2)


if __name__ == "__main__":
    main()

"""The user functions of the exudyn items, written once for both paths.

The mesh force, the magnetic spring and active cancellation torques, the speed profiles and the
load tables are written against a small operations kit (:class:`Kit`) that is either exudyn
symbolic (an expression tree recorded once and evaluated in C++, no Python per step) or plain
Python (the cross-check path). :func:`record_symbolic` records a function as an exudyn symbolic
user function.

Example
-------
>>> kit = Kit(symbolic=False)
>>> piecewise(kit, 1.5, (0.0, 2.0), (0.0, 10.0))  # half-way up a ramp
7.5
"""

from __future__ import annotations

import math

from ..gears.mesh_stiffness import Ops, symbolic_ops
from ..drivetrain.plant.gear_pair import MeshParameters


class Kit:
    """Operations the user functions need, as numpy (Python path) or exudyn symbolic."""

    def __init__(self, symbolic: bool):
        if symbolic:
            import exudyn

            esym = exudyn.symbolic
            self.mesh_ops = symbolic_ops()
            self.sin, self.max = esym.sin, esym.max
            self.where = self.mesh_ops.where
            self.real = lambda v: v if isinstance(v, esym.Real) else esym.Real(float(v))
            # one vector node: the expression tree evaluates the scalar once, not per component
            self.scaled = lambda value, factors: value * esym.Vector([float(f) for f in factors])
        else:
            self.mesh_ops = Ops(mod=lambda x, y: x % y, where=lambda cond, a, b: a if cond else b,
                                clip01=lambda x: min(1.0, max(0.0, x)))
            self.sin, self.max, self.where = math.sin, max, self.mesh_ops.where
            self.real = float
            self.scaled = lambda value, factors: [value * f for f in factors]


def piecewise(kit, t, times, values, integral=False):
    """Piecewise-linear ``values(times)`` held after the end, or its integral from 0.

    Built from clamped segments so that the same code gives a float or an expression.
    """
    total = kit.real(0.0) if integral else kit.real(values[0])
    for (t0, t1), (v0, v1) in zip(zip(times[:-1], times[1:]), zip(values[:-1], values[1:])):
        slope = (v1 - v0) / (t1 - t0)
        tau = kit.where(t < t0, kit.real(0.0), kit.where(t > t1, kit.real(t1 - t0), t - t0))
        total = total + (v0 * tau + 0.5 * slope * tau * tau if integral else slope * tau)
    if integral:
        # after the last point the last value holds
        total = total + values[-1] * kit.max(kit.real(0.0), t - times[-1])
    return total


def mesh_force(kit, p: MeshParameters):
    """Mesh user function ``(mbs, t, itemNumber, q, q_t) -> generalized forces`` over the mesh's coordinates."""
    n = len(p.shafts)

    def mesh_force(mbs, t, itemNumber, q, q_t):
        force = p.contact_force([q[i] for i in range(n)], [q_t[i] for i in range(n)], kit)
        return p.generalized_forces(force, kit)
    return mesh_force



def spring_torque(kit, amplitude: float, pole_pairs: int, phase: float):
    """Coordinate spring user function of ``A sin(n theta + phi)`` [Nm]; the connector applies minus its force
    to the shaft."""
    def spring_torque(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
        return -amplitude * kit.sin(pole_pairs * displacement + phase)
    return spring_torque


def pi_motor_torque(kit, kp: float, ki: float, times, speeds, preload: float = 0.0, angle0: float = 0.0):
    """Coordinate spring user function of a PI speed controller (to ground, so its displacement is the angle).

    ``T = T0 + K_i (angle0 + int w_ref dt - theta) + K_p (w_ref - w)`` with the piecewise-linear reference
    ``speeds(times)``: the integral of the speed error is the reference angle less the shaft angle, so the
    controller needs no state of its own. The connector applies minus its force.
    """
    def motor_torque(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
        angle, speed = piecewise(kit, t, times, speeds, integral=True), piecewise(kit, t, times, speeds)
        return -(preload + ki * (angle0 + angle - displacement) + kp * (speed - velocity))
    return motor_torque


def load_table(kit, times, torques):
    """Load user function ``(mbs, t, load) -> -torque(t)`` of a piecewise-linear torque [Nm] that brakes the shaft."""
    def load_torque(mbs, t, load_value):
        return -piecewise(kit, t, times, torques)
    return load_torque


def source_angle(kit, times, speeds, angle0: float = 0.0):
    """Offset user function of a coordinate constraint: the angle ``angle0 + int w(t) dt`` of a speed profile."""
    def source_angle(mbs, t, itemNumber, lOffset):
        return angle0 + piecewise(kit, t, times, speeds, integral=True)
    return source_angle


def active_torque(kit, active):
    """Coordinate spring user function of the drive's cancelling torque (angle and speed)."""
    def active_torque(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
        return -active.torque(displacement, velocity, kit.sin, kit.mesh_ops.clip01)
    return active_torque


def record_symbolic(mbs, function, name, item_type, vector_size=None):
    """Record ``function`` as an exudyn symbolic user function.

    exudyn's ``CreateSymbolicUserFunction`` cannot size vector arguments (it makes them
    empty), so the recording dictionary is built here for both cases.
    """
    import exudyn

    esym = exudyn.symbolic
    from exudyn.itemInterface import userFunctionArgsDict

    types, names, (return_type, *_) = userFunctionArgsDict[f"{item_type},{name}"][:3]
    args = []
    for arg_type, arg_name in zip(types, names):
        if arg_type == "MainSystem":
            args.append(mbs)
        elif arg_type == "StdVector":
            args.append(esym.Vector(arg_name, [0.0] * vector_size))
        else:
            args.append(esym.Real(arg_name, 0.0))
    recording = esym.GetRecording()
    esym.SetRecording(True)
    try:
        value = function(*args)
    finally:
        esym.SetRecording(recording)
    value = esym.Vector(value) if isinstance(value, list) else value
    recorded = {"functionName": function.__name__, "argList": args, "argTypeList": list(types),
                "returnValue": value, "returnType": return_type}
    user_function = esym.UserFunction()
    user_function.SetUserFunctionFromDict(mbs, recorded, name, None, item_type)
    # the expression tree must outlive the system: keep its pieces with the function
    return user_function, args, value

"""Bearing forces of a 6-DOF run and their metrics: what the shafts put on the housing.

A :class:`~pbmva_exudyn.drivetrain.results.results.Result` of the 6-DOF level holds, per bearing (and
per magnetic spring, the force of its rotor-stator coupling, the absorber's own transfer path),
the histories of :data:`~pbmva_exudyn.drivetrain.build.rigid_builder.FORCE_PARTS`. Here they become
the radial force ``hypot(Fx, Fy)`` and the axial force, with their mean, peak-to-peak over the
evaluation window and, for a nominal run, their order amplitudes in the order shaft's angle
domain (the mesh orders by default, as the contact force's).

Example
-------
>>> import numpy as np
>>> radial_force({"radial_x": np.array([3.0]), "radial_y": np.array([4.0])})
array([5.])
"""

from __future__ import annotations

import numpy as np

from ..description import components as c


def radial_force(parts: dict) -> np.ndarray:
    """``hypot(Fx, Fy)`` of a bearing's histories [N]."""
    return np.hypot(parts["radial_x"], parts["radial_y"])


def _signals(parts: dict) -> dict:
    return {"radial": radial_force(parts), "axial": np.asarray(parts["axial"])}


def bearing_metrics(result, orders=None) -> dict:
    """Window metrics of every bearing's radial and axial force (JSON-ready, SI units).

    Returns
    -------
    dict
        ``bearing_force_mean_N``, ``bearing_force_p2p_N`` and (nominal runs)
        ``bearing_order_amplitudes_N``: bearing -> ``{"radial": ..., "axial": ...}``; the same
        for the magnetic springs' couplings under ``absorber_path_*`` keys. Empty for a
        torsional result.
    """
    if not result.bearing_force:
        return {}
    k = result.in_window()
    springs = {s.name for s in result.drivetrain.of_type(c.MagneticSpring)}
    orders = result.default_orders() if orders is None else orders
    out = {}
    for name, parts in result.bearing_force.items():
        prefix = "absorber_path" if name in springs else "bearing"
        signals = _signals(parts)
        out.setdefault(f"{prefix}_force_mean_N", {})[name] = {kind: float(np.mean(f[k])) for kind, f in signals.items()}
        out.setdefault(f"{prefix}_force_p2p_N", {})[name] = {kind: float(np.ptp(f[k])) for kind, f in signals.items()}
        if result.scenario == "nominal":
            amplitudes = {}
            for kind, f in signals.items():
                spectrum = result.order_amplitudes(f, orders, result.order_shaft())
                amplitudes[kind] = {f"{o:g}": float(a) for o, a in zip(spectrum.orders, spectrum.amplitude)}
            out.setdefault(f"{prefix}_order_amplitudes_N", {})[name] = amplitudes
    return out


def housing_ripple(result, names=None) -> float:
    """Peak-to-peak over the window of the summed radial force vector of ``names`` (default every
    bearing and coupling) on the housing [N]: the ripple the housing feels through those paths."""
    k = result.in_window()
    names = list(result.bearing_force) if names is None else names
    fx = sum(np.asarray(result.bearing_force[n]["radial_x"])[k] for n in names)
    fy = sum(np.asarray(result.bearing_force[n]["radial_y"])[k] for n in names)
    return float(np.ptp(np.hypot(fx, fy)))

"""Matplotlib figures of the paper (Figs. 3, 5, 8) with labelled axes in engineering units.

Figures are written with the Agg backend; ``path`` may end in .png or .svg (both are
written when it has no suffix).

Example
-------
>>> from pbmva_exudyn.drivetrain.model_file import load_model
>>> fig = plot_mesh_stiffness(load_model("models/reference_gear_pair.toml").drivetrain)
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..files import write_atomic
from .settings import RPM

COLOURS = {"original": "k", "pbmva": "tab:blue", "pbmva_active": "tab:green", "tmd": "tab:red",
           "tmd_paper": "tab:orange"}


def _figure(ax=None, size=(8, 4.5)):
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    if ax is not None:
        return ax.figure, ax
    fig, ax = plt.subplots(figsize=size, layout="constrained")
    return fig, ax


def save_figure(fig, path, formats=(".png",)):
    """Save atomically; without a suffix in ``path`` every format of ``formats`` is written."""
    path = Path(path)
    paths = [path] if path.suffix else [path.with_suffix(s) for s in formats]
    for p in paths:
        write_atomic(p, lambda tmp, p=p: fig.savefig(tmp, dpi=130, format=p.suffix[1:]))
    import matplotlib.pyplot as plt

    plt.close(fig)
    return paths


def plot_mesh_stiffness(drivetrain, mesh=None, cycles: float = 3.0, path=None, ax=None):
    """K_m and K_ave over mesh cycles of the driver (paper Fig. 3)."""
    from .gear_pair import resolve_mesh
    from .components import GearMesh

    mesh = mesh or drivetrain.of_type(GearMesh)[0]
    p = resolve_mesh(drivetrain, mesh)
    theta = np.linspace(0.0, cycles * 2 * math.pi / p.driver_teeth, 2000)
    k_m = p.stiffness(theta) if not p.constant_stiffness else np.full_like(theta, p.k_ave)
    fig, ax = _figure(ax)
    ax.plot(np.degrees(theta), k_m / 1e6, label="$K_m$ (Cai-Hayashi)")
    ax.axhline(p.k_ave / 1e6, color="k", ls="--", label=f"$K_{{ave}}$ = {p.k_ave / 1e6:.2f} N/µm")
    ax.set_xlabel(f"Rotation of {mesh.driver} [deg]")
    ax.set_ylabel("Mesh stiffness [N/µm]")
    ax.set_title(f"{drivetrain.name}: mesh stiffness, contact ratio {p.contact_ratio:.4f}")
    ax.grid(True, alpha=0.3)
    ax.legend()
    if path:
        save_figure(fig, path)
    return fig


_SIGNALS = {"contact_force": ("Contact force [kN]", 1e-3), "transmitted_torque": ("Transmitted torque [kNm]", 1e-3),
            "transmission_error": ("Transmission error [µm]", 1e6)}


def plot_time_series(result, path=None, ax=None, signal="contact_force", label=None, mesh=None):
    """A mesh signal over time; run-ups get a second axis with the drive speed [rpm]."""
    ylabel, scale = _SIGNALS[signal]
    values = getattr(result, signal)[mesh or result.mesh.name]
    fig, ax = _figure(ax)
    ax.plot(result.time, values * scale, lw=0.5, label=label)
    ax.set_xlabel("Time [s]")
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    if result.scenario == "runup":
        speed = result.speeds[result.drive_shaft] / RPM
        twin = ax.twinx()
        twin.plot(result.time, speed, color="tab:gray", lw=1.0)
        twin.set_ylabel(f"Speed of {result.drive_shaft} shaft [rpm]", color="tab:gray")
    else:
        ax.axvspan(*result.window, color="tab:green", alpha=0.08, label="evaluation window")
    if label:
        ax.legend(loc="upper left")
    if path:
        save_figure(fig, path)
    return fig


def plot_comparison(results: dict, path=None, window_only=True, title=""):
    """Contact force and transmitted torque of several systems over time (paper Fig. 8)."""
    fig, axes = _figure(size=(9, 6))[0], None
    fig.clf()
    axes = fig.subplots(2, 1, sharex=True)
    for name, r in results.items():
        k = r.in_window() if window_only else slice(None)
        t = r.time[k] - (r.time[k][0] if window_only else 0.0)
        colour = COLOURS.get(name)
        axes[0].plot(t, r.contact_force[r.mesh.name][k] * 1e-3, lw=0.8, color=colour, label=name)
        axes[1].plot(t, r.transmitted_torque[r.mesh.name][k] * 1e-3, lw=0.8, color=colour, label=name)
    axes[0].set_ylabel("Contact force [kN]")
    axes[1].set_ylabel("Transmitted torque [kNm]")
    axes[1].set_xlabel("Time in the evaluation window [s]" if window_only else "Time [s]")
    for a in axes:
        a.grid(True, alpha=0.3)
        a.legend(loc="upper right")
    if title:
        axes[0].set_title(title)
    if path:
        save_figure(fig, path)
    return fig

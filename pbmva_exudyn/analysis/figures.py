"""Figures of the absorber comparison (paper Figs. 8, 9): waterfalls on one colour scale,
order slices, p2p against speed and the speed-torque map. PNG and SVG, axes in kN, rpm, Hz.

"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from typing import TYPE_CHECKING

from ..files import check_figure_path
from ..drivetrain.plots import COLOURS, save_figure
from ..signals.waterfall import plot_order_slices

if TYPE_CHECKING:
    from .runup import RunupAnalysis
    from .sweeps import Sweep

LINE_STYLES = {"pbmva_active": "--", "tmd_paper": "-."}
"""Line styles that keep overlapping systems apart (pbmva_active equals pbmva above its crossover)."""

COLOUR_RANGE = 1e-3
"""Lowest colour of the waterfalls relative to the highest (60 dB)."""

_FORMATS = (".png", ".svg")


def _new_figure(size):
    from matplotlib.figure import Figure

    return Figure(figsize=size, layout="constrained")


def _kilo(map_):
    """A copy of an order or frequency map in kN (the figures' unit)."""
    return dataclasses.replace(map_, amplitude=map_.amplitude * 1e-3)


def colour_range(analyses: dict) -> tuple:
    """``(vmin, vmax)`` [N] shared by the waterfalls of all systems: the highest amplitude of
    any of them and :data:`COLOUR_RANGE` below it."""
    vmax = max(float(np.nanmax(a.frequency_map.amplitude)) for a in analyses.values())
    return COLOUR_RANGE * vmax, vmax


def plot_waterfall(analysis: RunupAnalysis, path, vmin=None, vmax=None, title: str | None = None) -> dict:
    """The Fig. 9 waterfall of one run-up: contact-force amplitude over speed and frequency.

    Parameters
    ----------
    analysis : RunupAnalysis
    path : str or Path
        File; without a suffix both PNG and SVG are written.
    vmin, vmax : float, optional
        Colour range [N]; give the same to every system (:func:`colour_range`).
    title : str, optional

    Returns
    -------
    dict
        ``paths`` (files written) and ``vmin_N``, ``vmax_N``: the colour range as drawn.
    """
    check_figure_path(path)
    fig = _new_figure((8, 5))
    mesh = _kilo(analysis.frequency_map).plot(
        ax=fig.subplots(), vmin=None if vmin is None else vmin * 1e-3, vmax=None if vmax is None else vmax * 1e-3,
        order_lines=analysis.orders, amplitude_label="Contact-force amplitude [kN]")
    mesh.axes.set_title(title or f"{analysis.name}: run-up waterfall of the contact force")
    # the same speed axis for every system, whatever speed its order analysis starts at
    mesh.axes.set_xlim(0.0, analysis.settings["end_speed_rpm"])
    drawn = {"vmin_N": float(mesh.norm.vmin) * 1e3, "vmax_N": float(mesh.norm.vmax) * 1e3}
    return {"paths": save_figure(fig, path, _FORMATS), **drawn}


def plot_waterfalls(analyses: dict, directory, prefix: str = "fig9_waterfall_", titles: dict | None = None) -> dict:
    """A waterfall per system on the colour scale of all of them (:func:`colour_range`).

    Returns
    -------
    dict
        Name -> :func:`plot_waterfall` result (files ``<prefix><name>.png`` and ``.svg``).
    """
    vmin, vmax = colour_range(analyses)
    titles = titles or {}
    return {name: plot_waterfall(a, Path(directory) / f"{prefix}{name}", vmin, vmax, titles.get(name))
            for name, a in analyses.items()}


def plot_slices(analyses: dict, path, orders=None) -> list:
    """Order slices (25, 50, 75 on the wind turbine) against speed of all systems, one panel per order,
    at the block speeds of each run-up's order map.

    Returns
    -------
    list of Path
    """
    check_figure_path(path)
    orders = next(iter(analyses.values())).orders if orders is None else tuple(orders)
    fig = _new_figure((8, 2.6 * len(orders)))
    axes = fig.subplots(len(orders), 1, sharex=True, squeeze=False)[:, 0]
    maps = {name: _kilo(a.order_map) for name, a in analyses.items()}
    for ax, order in zip(axes, orders):
        plot_order_slices(maps, [order], ax=ax, amplitude_label=f"Order {order:g} [kN]")
        for line, name in zip(ax.get_lines(), maps):
            line.set(color=COLOURS.get(name, line.get_color()), linestyle=LINE_STYLES.get(name, "-"), marker=".")
        ax.legend(fontsize="small", ncol=2)
        ax.grid(True, alpha=0.3)
    for ax in axes[:-1]:
        ax.set_xlabel("")
    # the order resolution of a map is one over its block length in revolutions
    revolutions = round(1.0 / float(np.diff(next(iter(maps.values())).orders[:2])[0]))
    axes[0].set_title(f"Contact-force order amplitudes over the run-up (blocks of {revolutions} revolutions)")
    return save_figure(fig, path, _FORMATS)


def plot_p2p(sweep: Sweep, path, torque_index: int | None = None) -> list:
    """Contact-force p2p and first mesh-order amplitude against speed, all systems, at one torque (default nominal)."""
    check_figure_path(path)
    i = sweep.nominal_torque_index if torque_index is None else torque_index
    fig = _new_figure((10, 4.2))
    left, right = fig.subplots(1, 2, sharex=True)
    first = (sweep.orders or [None])[0]
    for name in sweep.points:
        style = {"color": COLOURS.get(name), "linestyle": LINE_STYLES.get(name, "-"), "marker": "o", "label": name}
        left.plot(sweep.speed_rpm, sweep.metric(name, "contact_force_p2p_N", i) * 1e-3, **style)
        if first is not None:
            right.plot(sweep.speed_rpm, sweep.metric(name, f"order_{first}", i) * 1e-3, **style)
    left.set_ylabel("Contact-force peak-to-peak [kN]")
    right.set_ylabel(f"Contact force, order {first} [kN]")
    for ax in (left, right):
        ax.set_xlabel("Drive shaft speed [rpm]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="small")
    fig.suptitle(f"Steady state at {sweep.torque_Nm[i]:.0f} Nm load")
    return save_figure(fig, path, _FORMATS)


def plot_speed_torque_map(sweep: Sweep, path, reference: str = "original") -> list:
    """Speed-torque maps: p2p of ``reference`` [kN], and of each other system its p2p change
    against ``reference`` [%] (negative: lower ripple), numbers in the cells."""
    check_figure_path(path)
    names = list(sweep.points)
    fig = _new_figure((4.2 * len(names), 3.6))
    axes = np.atleast_1d(fig.subplots(1, len(names), sharey=True))
    base = sweep.map(reference, "contact_force_p2p_N")
    for ax, name in zip(axes, names):
        values = sweep.map(name, "contact_force_p2p_N")
        if name == reference:
            shown, label, kw = values * 1e-3, "p2p [kN]", {"cmap": "viridis"}
        else:
            shown, label = 100.0 * (values / base - 1.0), "p2p change [%]"
            limit = float(np.nanmax(np.abs(shown))) or 1.0
            kw = {"cmap": "RdBu_r", "vmin": -limit, "vmax": limit}
        mesh = ax.pcolormesh(sweep.speed_rpm, sweep.torque_Nm * 1e-3, shown, shading="nearest", **kw)
        fig.colorbar(mesh, ax=ax, label=label)
        for (i, j), v in np.ndenumerate(shown):
            ax.annotate(f"{v:.0f}", (sweep.speed_rpm[j], sweep.torque_Nm[i] * 1e-3), ha="center", va="center",
                        fontsize="x-small")
        ax.set_title(name)
        ax.set_xlabel("Drive shaft speed [rpm]")
    axes[0].set_ylabel("Load torque [kNm]")
    return save_figure(fig, path, _FORMATS)


def plot_sweep(sweep: Sweep, path) -> list:
    """Contact-force p2p against speed, one line per system and torque (the ``pbmva sweep`` plot)."""
    check_figure_path(path)
    fig = _new_figure((8, 4.5))
    ax = fig.subplots()
    styles = ["-", "--", ":", "-."]
    for k, name in enumerate(sweep.points):
        for i, torque in enumerate(sweep.torque_Nm):
            ax.plot(sweep.speed_rpm, sweep.metric(name, "contact_force_p2p_N", i) * 1e-3, marker="o",
                    color=COLOURS.get(name, f"C{k}"), linestyle=styles[i % len(styles)],
                    label=f"{name}, {torque:.0f} Nm")
    ax.set_xlabel("Drive shaft speed [rpm]")
    ax.set_ylabel("Contact-force peak-to-peak [kN]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    return save_figure(fig, path, _FORMATS)


# --------------------------------------------------------------------------- verdicts

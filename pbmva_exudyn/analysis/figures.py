"""Figures of the absorber comparison (paper Figs. 8, 9): waterfalls on one colour scale,
order slices, p2p against speed and the speed-torque map. PNG and SVG, axes in kN, rpm, Hz.

"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from typing import TYPE_CHECKING

from ..files import check_figure_path
from ..drivetrain.results.plots import COLOURS, save_figure
from ..signals.waterfall import LABEL_BOX, plot_order_slices

if TYPE_CHECKING:
    from .runup import RunupAnalysis
    from .sweeps import Sweep

SYSTEM_STYLES = {
    "original": {"marker": "o", "markersize": 6},
    # pbmva and pbmva_active coincide above the crossover, tmd and tmd_paper often: the first of
    # each pair is a wide line with large open markers, the second a thin broken line with small
    # filled ones drawn on top, so that both stay visible where they lie on each other
    "pbmva": {"marker": "s", "markersize": 10, "markerfacecolor": "none", "markeredgewidth": 1.5, "linewidth": 3.0},
    "pbmva_active": {"marker": "^", "markersize": 5, "linestyle": "--", "linewidth": 1.2},
    "tmd": {"marker": "D", "markersize": 9, "markerfacecolor": "none", "markeredgewidth": 1.5, "linewidth": 3.0},
    "tmd_paper": {"marker": "v", "markersize": 5, "linestyle": "-.", "linewidth": 1.2},
}
"""Line and marker styles per system (colours: :data:`~pbmva_exudyn.drivetrain.results.plots.COLOURS`)."""

_OTHER_MARKERS = ("P", "X", "*", "h", "<", ">")

COLOUR_RANGE = 1e-3
"""Lowest colour of the waterfalls relative to the highest (60 dB)."""

_FORMATS = (".png", ".svg")


def system_style(name: str, index: int = 0) -> dict:
    """Matplotlib ``plot`` keywords of a system: colour, marker, marker size, line style and width.

    Parameters
    ----------
    name : str
        System name; those of :data:`SYSTEM_STYLES` keep their style, others get one by ``index``.
    index : int
        Position of the system in its figure [-].

    Example
    -------
    >>> system_style("pbmva_active")["marker"], system_style("other", 1)["marker"]
    ('^', 'X')
    """
    fallback = {"marker": _OTHER_MARKERS[index % len(_OTHER_MARKERS)], "markersize": 6}
    return {"color": COLOURS.get(name, f"C{index}"), "linestyle": "-", "linewidth": 1.5,
            **SYSTEM_STYLES.get(name, fallback)}


def _speed_label(shaft: str | None) -> str:
    return f"{shaft.capitalize()}-shaft speed [rpm]" if shaft else "Drive-shaft speed [rpm]"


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


def plot_waterfall(analysis: RunupAnalysis, path, vmin=None, vmax=None, title: str | None = None,
                   mode_frequencies_Hz=()) -> dict:
    """The Fig. 9 waterfall of one run-up: contact-force amplitude over speed and frequency.

    Parameters
    ----------
    analysis : RunupAnalysis
    path : str or Path
        File; without a suffix both PNG and SVG are written.
    vmin, vmax : float, optional
        Colour range [N]; give the same to every system (:func:`colour_range`).
    title : str, optional
    mode_frequencies_Hz : sequence of float
        Natural frequencies of the system's linear modes [Hz] (e.g. the non-zero
        ``linear_modes(plant).natural_frequencies``), each drawn as a dotted line with the speed
        where the first mesh order meets it.

    Returns
    -------
    dict
        ``paths`` (files written) and ``vmin_N``, ``vmax_N``: the colour range as drawn.
    """
    check_figure_path(path)
    fig = _new_figure((9, 5.5))
    end_speed = analysis.settings["end_speed_rpm"]
    kilo = _kilo(analysis.frequency_map)
    # the map holds, per short-time segment, the peak of a sine centred on each frequency bin
    resolution = float(kilo.frequency[1] - kilo.frequency[0])
    mesh = kilo.plot(ax=fig.subplots(), vmin=None if vmin is None else vmin * 1e-3,
                     vmax=None if vmax is None else vmax * 1e-3, order_lines=analysis.orders,
                     amplitude_label=f"Contact-force amplitude [kN], peak per {resolution:.3g} Hz bin",
                     speed_limits=(0.0, end_speed))
    ax = mesh.axes
    ax.set_title(title or f"{analysis.name}: run-up waterfall of the contact force")
    # the same speed axis for every system, whatever speed its order analysis starts at
    ax.set_xlim(0.0, end_speed)
    ax.set_xlabel(_speed_label(analysis.settings.get("order_shaft")))
    for frequency in mode_frequencies_Hz:
        _mark_mode(ax, float(frequency), analysis.orders[0], end_speed)
    drawn = {"vmin_N": float(mesh.norm.vmin) * 1e3, "vmax_N": float(mesh.norm.vmax) * 1e3}
    return {"paths": save_figure(fig, path, _FORMATS), **drawn}


def _mark_mode(ax, frequency: float, order: float, end_speed: float):
    """A dotted line at a mode's frequency [Hz] and the speed [rpm] where ``order`` meets it."""
    speed = 60.0 * frequency / order
    line = {"color": "white", "linestyle": ":", "linewidth": 1.2}
    ax.axhline(frequency, **line)
    if speed <= end_speed:
        ax.plot([speed, speed], [0.0, frequency], **line)
        ax.plot(speed, frequency, "o", markersize=9, markerfacecolor="none", markeredgecolor="white")
        text = f"mode {frequency:.0f} Hz: order {order:g} meets it at {speed:.0f} rpm"
    else:
        text = f"mode {frequency:.0f} Hz: order {order:g} would meet it at {speed:.0f} rpm, beyond the run-up"
    ax.annotate(text, (0.0, frequency), xycoords=("axes fraction", "data"), xytext=(4, 4),
                textcoords="offset points", ha="left", va="bottom", color="white", fontsize="small",
                bbox=LABEL_BOX)


def plot_waterfalls(analyses: dict, directory, prefix: str = "fig9_waterfall_", titles: dict | None = None,
                    mode_frequencies_Hz: dict | None = None) -> dict:
    """A waterfall per system on the colour scale of all of them (:func:`colour_range`).

    Parameters
    ----------
    analyses : dict
        Name -> RunupAnalysis.
    directory : str or Path
    prefix : str
    titles : dict, optional
        Name -> figure title.
    mode_frequencies_Hz : dict, optional
        Name -> the system's mode frequencies [Hz] (see :func:`plot_waterfall`).

    Returns
    -------
    dict
        Name -> :func:`plot_waterfall` result (files ``<prefix><name>.png`` and ``.svg``).
    """
    vmin, vmax = colour_range(analyses)
    titles, modes = titles or {}, mode_frequencies_Hz or {}
    return {name: plot_waterfall(a, Path(directory) / f"{prefix}{name}", vmin, vmax, titles.get(name),
                                 modes.get(name, ()))
            for name, a in analyses.items()}


def plot_slices(analyses: dict, path, orders=None) -> list:
    """Order slices (25, 50, 75 on the wind turbine) against speed of all systems, one panel per order,
    at the block speeds of each run-up's order map.

    Parameters
    ----------
    analyses : dict
        Name -> RunupAnalysis.
    path : str or Path
        File; without a suffix both PNG and SVG are written.
    orders : sequence of float, optional
        Orders [-] (default: those of the first analysis).

    Returns
    -------
    list of Path
    """
    check_figure_path(path)
    first = next(iter(analyses.values()))
    orders = first.orders if orders is None else tuple(orders)
    fig = _new_figure((8, 2.6 * len(orders) + 0.6))
    axes = fig.subplots(len(orders), 1, sharex=True, squeeze=False)[:, 0]
    maps = {name: _kilo(a.order_map) for name, a in analyses.items()}
    for ax, order in zip(axes, orders):
        plot_order_slices(maps, [order], ax=ax, amplitude_label=f"Order {order:g} [kN]")
        for k, (line, name) in enumerate(zip(ax.get_lines(), maps)):
            line.set(**system_style(name, k), label=name)
        ax.get_legend().remove()
        ax.grid(True, alpha=0.3)
        ax.set_xlabel("")
    axes[-1].set_xlabel(_speed_label(first.settings.get("order_shaft")))
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center", ncol=len(maps), fontsize="small")
    # the order resolution of a map is one over its block length in revolutions
    revolutions = round(1.0 / float(np.diff(next(iter(maps.values())).orders[:2])[0]))
    axes[0].set_title(f"Contact-force order amplitudes over the run-up (blocks of {revolutions} "
                      f"revolution{'s' * (revolutions != 1)})")
    return save_figure(fig, path, _FORMATS)


def plot_p2p(sweep: Sweep, path, torque_index: int | None = None, shaft: str | None = None) -> list:
    """Contact-force p2p and first mesh-order amplitude against speed, all systems, at one torque.

    Parameters
    ----------
    sweep : Sweep
    path : str or Path
        File; without a suffix both PNG and SVG are written.
    torque_index : int, optional
        Row of ``sweep.torque_Nm`` (default the nominal torque).
    shaft : str, optional
        Name of the drive shaft whose speed the sweep sets, for the axis label.

    Returns
    -------
    list of Path
    """
    check_figure_path(path)
    i = sweep.nominal_torque_index if torque_index is None else torque_index
    first = (sweep.orders or [None])[0]
    fig = _new_figure((10, 4.8))
    axes = np.atleast_1d(fig.subplots(1, 1 if first is None else 2, sharex=True))
    for k, name in enumerate(sweep.points):
        style = dict(system_style(name, k), label=name)
        axes[0].plot(sweep.speed_rpm, sweep.metric(name, "contact_force_p2p_N", i) * 1e-3, **style)
        if first is not None:
            axes[1].plot(sweep.speed_rpm, sweep.metric(name, f"order_{first}", i) * 1e-3, **style)
    axes[0].set_title("Contact-force peak-to-peak")
    axes[0].set_ylabel("Contact-force p2p [kN]")
    if first is not None:
        axes[1].set_title(f"Order-{first} amplitude")
        axes[1].set_ylabel(f"Contact-force order-{first} amplitude [kN]")
    for ax in axes:
        ax.set_xlabel(_speed_label(shaft))
        ax.grid(True, alpha=0.3)
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center", ncol=len(sweep.points))
    fig.suptitle(f"Steady state at {sweep.torque_Nm[i]:.0f} Nm load")
    return save_figure(fig, path, _FORMATS)


def symmetric_limit(values) -> float:
    """Largest magnitude of all ``values`` (arrays, NaN ignored), 1 if there is none: the half range of a
    colour scale centred on 0."""
    finite = np.concatenate([np.ravel(v) for v in values])
    finite = np.abs(finite[np.isfinite(finite)])
    return float(finite.max()) if finite.size and finite.max() > 0 else 1.0


FAR_OUT = 3.0
"""Tukey's "far out": a map cell more than this many interquartile ranges outside the quartiles
of all the changes is an outlier, left out of the colour scale and outlined [-]."""


def bulk_limit(values) -> float:
    """Half range of a colour scale centred on 0 that the bulk of ``values`` sets: the largest
    magnitude among the values within :data:`FAR_OUT` interquartile ranges of the quartiles (NaN
    ignored), so that one far-out cell does not wash every other cell out to white; 1 if there is none.

    Example
    -------
    >>> bulk_limit([[-20.0, -45.0, -70.0, -30.0], [-60.0, -25.0, 391.0, -50.0]])
    70.0
    """
    finite = np.concatenate([np.ravel(v) for v in values])
    finite = finite[np.isfinite(finite)]
    if not finite.size:
        return 1.0
    q1, q3 = np.percentile(finite, [25, 75])
    reach = FAR_OUT * (q3 - q1)
    return symmetric_limit([finite[(finite >= q1 - reach) & (finite <= q3 + reach)]])


def cell_text(value: float) -> str:
    """A map cell's number rounded to a whole unit; no "-0" for small negative values, "" for NaN.

    Example
    -------
    >>> cell_text(-0.4), cell_text(-12.6), cell_text(float("nan"))
    ('0', '-13', '')
    """
    # adding +0.0 turns the -0.0 that rounding leaves of small negatives into 0.0
    return "" if not np.isfinite(value) else f"{np.round(value) + 0.0:.0f}"


def plot_speed_torque_map(sweep: Sweep, path, reference: str = "original", shaft: str | None = None,
                          columns: int = 2) -> list:
    """Speed-torque maps: p2p of ``reference`` [kN], and of each other system its p2p change
    against ``reference`` [%] (negative: lower ripple), numbers in the cells.

    The changes of all systems share one colour scale, symmetric about 0, whose limits the bulk of
    the cells sets (:func:`bulk_limit`); a far-out cell takes the end colour, its number is outlined
    and the colour bar's end is an arrow.

    Parameters
    ----------
    sweep : Sweep
    path : str or Path
        File; without a suffix both PNG and SVG are written.
    reference : str
        System the others are compared with.
    shaft : str, optional
        Name of the drive shaft whose speed the sweep sets, for the axis label.
    columns : int
        Panels per row [-].

    Returns
    -------
    list of Path
    """
    from matplotlib.colors import Normalize

    check_figure_path(path)
    names = list(sweep.points)
    base = sweep.map(reference, "contact_force_p2p_N")
    shown = {name: sweep.map(name, "contact_force_p2p_N") * 1e-3 if name == reference
             else 100.0 * (sweep.map(name, "contact_force_p2p_N") / base - 1.0) for name in names}
    changed = [v for name, v in shown.items() if name != reference]
    limit = bulk_limit(changed)
    outliers = symmetric_limit(changed) > limit
    change_norm = Normalize(-limit, limit)
    rows = -(-len(names) // columns)
    # a panel's height grows with the torques, so that its cells stay about square
    fig = _new_figure((5.0 * columns + 1.0, (0.8 + 0.8 * sweep.torque_Nm.size) * rows + 0.8))
    axes = fig.subplots(rows, columns, sharex=True, sharey=True, squeeze=False).ravel()
    for ax in axes[len(names):]:
        ax.remove()
    changes = []
    for ax, name in zip(axes, names):
        kw = {"cmap": "viridis"} if name == reference else {"cmap": "RdBu_r", "norm": change_norm}
        mesh = ax.pcolormesh(sweep.speed_rpm, sweep.torque_Nm * 1e-3, shown[name], shading="nearest", **kw)
        if name == reference:
            fig.colorbar(mesh, ax=ax, label=f"{reference} p2p [kN]")
        else:
            changes.append(mesh)
        for (i, j), v in np.ndenumerate(shown[name]):
            # light numbers on dark cells, dark ones on light cells
            r, g, b, _ = mesh.cmap(mesh.norm(v))
            colour = "white" if 0.299 * r + 0.587 * g + 0.114 * b < 0.5 else "black"
            far = name != reference and abs(v) > limit
            ax.text(sweep.speed_rpm[j], sweep.torque_Nm[i] * 1e-3, cell_text(v), ha="center", va="center",
                    fontsize="large", color=colour, gid="outlier" if far else None,
                    bbox={"boxstyle": "round", "fc": "none", "ec": colour, "lw": 1.5} if far else None)
        ax.set_title(name if name == reference else f"{name}: change against {reference}")
    if changes:
        fig.colorbar(changes[0], ax=[mesh.axes for mesh in changes], extend="both" if outliers else "neither",
                     label=f"p2p change against {reference} [%]"
                     + (f"; outlined: beyond ±{limit:.0f} %, outside the scale" if outliers else ""))
    for ax in axes[:len(names)]:
        # ticks at the grid's speeds (at most about six) and torques, labelled on every panel
        ax.set_xticks(sweep.speed_rpm[::max(1, sweep.speed_rpm.size // 6)])
        ax.set_yticks(sweep.torque_Nm * 1e-3)
        ax.xaxis.set_tick_params(labelbottom=True)
    fig.supxlabel(_speed_label(shaft))
    fig.supylabel("Load torque [kNm]")
    fig.suptitle(f"Contact-force p2p of the {reference} [kN] and its change by each absorber [%] (negative: lower)")
    return save_figure(fig, path, _FORMATS)


def plot_sweep(sweep: Sweep, path) -> list:
    """Contact-force p2p against speed, one line per system and torque (the ``pbmva sweep`` plot).

    Parameters
    ----------
    sweep : Sweep
    path : str or Path
        File; without a suffix both PNG and SVG are written.

    Returns
    -------
    list of Path
    """
    check_figure_path(path)
    fig = _new_figure((8, 4.5))
    ax = fig.subplots()
    styles = ["-", "--", ":", "-."]
    for k, name in enumerate(sweep.points):
        for i, torque in enumerate(sweep.torque_Nm):
            ax.plot(sweep.speed_rpm, sweep.metric(name, "contact_force_p2p_N", i) * 1e-3,
                    **dict(system_style(name, k), linestyle=styles[i % len(styles)]),
                    label=f"{name}, {torque:.0f} Nm")
    ax.set_xlabel(_speed_label(None))
    ax.set_ylabel("Contact-force peak-to-peak [kN]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    return save_figure(fig, path, _FORMATS)

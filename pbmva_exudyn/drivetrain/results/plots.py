"""Matplotlib figures of the paper (Figs. 3, 5, 8) with labelled axes in engineering units.

Figures are written with the Agg backend; ``path`` may end in .png or .svg (both are
written when it has no suffix).

Example
-------
>>> from pbmva_exudyn.drivetrain.files.model_file import load_model
>>> fig = plot_mesh_stiffness(load_model("models/reference_gear_pair.toml").drivetrain)
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ...files import write_atomic
from ..description.settings import RPM

COLOURS = {"original": "k", "pbmva": "tab:blue", "pbmva_active": "tab:green", "tmd": "tab:red",
           "tmd_paper": "tab:orange"}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _figure(ax=None):
    """``ax``'s figure and ``ax``, or a new 8 x 4.5 in figure and its axes."""
    if ax is not None:
        return ax.figure, ax
    return _pyplot().subplots(figsize=(8, 4.5), layout="constrained")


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
    """K_m and K_ave over mesh cycles of the driver (paper Fig. 3), from the middle of a single-contact
    zone, so that the plot neither starts nor ends on a stiffness jump (half a jump would stand there
    as a stray vertical stub); the legend stands below the axes, clear of the curve."""
    from ..plant.mesh_resolution import resolve_mesh
    from ..description.components import GearMesh

    mesh = mesh or drivetrain.of_type(GearMesh)[0]
    p = resolve_mesh(drivetrain, mesh)
    # the single-contact zone runs from eps - 1 to 1 mesh cycles
    start = 0.5 * p.contact_ratio if p.contact_ratio < 2.0 else 0.0
    position = np.linspace(start, start + cycles, 2000)
    theta = 2 * math.pi * position / p.driver_teeth
    k_m = p.stiffness_at(position) if not p.constant_stiffness else np.full_like(theta, p.k_ave)
    fig, ax = _figure(ax)
    ax.plot(np.degrees(theta), k_m / 1e6, label="$K_m$ (Cai-Hayashi)")
    ax.axhline(p.k_ave / 1e6, color="k", ls="--", label=f"$K_{{ave}}$ = {p.k_ave / 1e6:.2f} N/µm")
    ax.set_xlabel(f"Rotation of {mesh.driver} [deg] (mesh cycle 0 at a pair's first contact)")
    ax.set_ylabel("Mesh stiffness [N/µm]")
    ax.set_title(f"{drivetrain.name}: mesh stiffness, contact ratio {p.contact_ratio:.4f}")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), ncols=2, frameon=False)
    if path:
        save_figure(fig, path)
    return fig


_SIGNALS = {"contact_force": ("Contact force [kN]", 1e-3), "transmitted_torque": ("Transmitted torque [kNm]", 1e-3),
            "transmission_error": ("Transmission error [µm]", 1e6)}


ZOOM_MESH_PERIODS = 3
"""Mesh periods [-] the zoom of :func:`plot_comparison` and :func:`plot_time_series` shows from the start of
the evaluation window."""

ZOOM_FROM = 12
"""Mesh periods [-] in a window above which :func:`plot_time_series` adds its zoom."""


def _zoomed(result, mesh: str | None = None) -> float | None:
    """Length of the zoom of a nominal run's window [s], :data:`ZOOM_MESH_PERIODS` mesh periods, or
    None when the window holds fewer than :data:`ZOOM_FROM` of them (the plot shows the periods)."""
    if result.scenario != "nominal":
        return None
    period = 1.0 / abs(result.mesh_frequency(mesh))
    return ZOOM_MESH_PERIODS * period if result.window[1] - result.window[0] > ZOOM_FROM * period else None


def plot_time_series(result, path=None, ax=None, signal="contact_force", label=None, mesh=None):
    """A mesh signal over time; run-ups get a second axis with the drive speed [rpm]. A nominal run
    whose window holds more than :data:`ZOOM_FROM` mesh periods (a long window drawn whole is a
    block of ink) gets a zoom panel beside it on the first :data:`ZOOM_MESH_PERIODS` of them,
    unless ``ax`` is given.

    Parameters
    ----------
    result : Result
    path : str or Path, optional
        File (.png or .svg) to write.
    ax : matplotlib.axes.Axes, optional
        Axes to draw in; a new figure is made if omitted.
    signal : {"contact_force", "transmitted_torque", "transmission_error"}
    label : str, optional
        Legend entry of the signal (default: its name and the mesh's).
    mesh : str, optional
        Mesh name (default the first).

    Returns
    -------
    matplotlib.figure.Figure
    """
    zoom = _zoomed(result, mesh) if ax is None else None
    if zoom is None:
        fig, ax = _figure(ax)
        _draw_series(result, ax, signal, label, mesh)
    else:
        fig, (ax, inset) = _pyplot().subplots(1, 2, figsize=(11, 4.5), layout="constrained", width_ratios=(3, 1))
        _draw_series(result, ax, signal, label, mesh, inset, zoom)
    if path:
        save_figure(fig, path)
    return fig


def _draw_series(result, ax, signal, label, mesh, inset=None, zoom=None):
    """Draw a signal into ``ax`` (and its first ``zoom`` seconds of the window into ``inset``)."""
    ylabel, scale = _SIGNALS[signal]
    mesh = mesh or result.mesh.name
    values = getattr(result, signal)[mesh]
    ax.plot(result.time, values * scale, lw=0.5, label=label or f"{signal.replace('_', ' ')} of mesh {mesh}")
    ax.set_xlabel("Time [s]")
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    handles = ax.get_legend_handles_labels()
    if result.scenario == "runup":
        speed = result.speeds[result.drive_shaft] / RPM
        twin = ax.twinx()
        twin.plot(result.time, speed, color="tab:gray", lw=1.0, label=f"speed of the {result.drive_shaft} shaft")
        twin.set_ylabel(f"Speed of {result.drive_shaft} shaft [rpm]", color="tab:gray")
        handles = [a + b for a, b in zip(handles, twin.get_legend_handles_labels())]
    else:
        t0, t1 = result.window
        span = ax.axvspan(t0, t1, color="tab:green", alpha=0.08, label=f"evaluation window {t0:.3f}-{t1:.3f} s")
        handles = ([*handles[0], span], [*handles[1], span.get_label()])
    if inset is not None:
        t0 = result.window[0]
        k = (result.time >= t0) & (result.time <= t0 + zoom)
        inset.plot(1e3 * (result.time[k] - t0), values[k] * scale, lw=1.0, marker=".", ms=2)
        inset.set(xlabel="Time in the window [ms]", title=f"Zoom: first {ZOOM_MESH_PERIODS} mesh periods")
        inset.grid(True, alpha=0.3)
        ax.axvspan(t0, t0 + zoom, color="0.8", zorder=0.5)
    # above the axes: a run-up's signal and speed leave no corner free
    legend = ax.legend(*handles, loc="lower left", bbox_to_anchor=(0.0, 1.0), ncol=len(handles[0]), frameon=False,
                       fontsize="small")
    # the signal's hairline would hardly show in the legend
    legend.legend_handles[0].set_linewidth(1.5)


def plot_meshes(result, path=None, signal="contact_force"):
    """:func:`plot_time_series` of every mesh of a result, a panel each, sharing the time axis (and
    a zoom panel beside each when the window is long)."""
    long = all(_zoomed(result, p.name) for p in result.meshes)
    fig, axes = _pyplot().subplots(len(result.meshes), 2 if long else 1,
                                   figsize=(11 if long else 8, 2.6 * len(result.meshes) + 1.0),
                                   layout="constrained", squeeze=False, **({"width_ratios": (3, 1)} if long else {}))
    # the time axes shared, each zoom on its own mesh's periods
    for ax in axes[1:, 0]:
        ax.sharex(axes[0, 0])
    for row, p in zip(axes, result.meshes):
        _draw_series(result, row[0], signal, None, p.name, *((row[1], _zoomed(result, p.name)) if long else ()))
    if path:
        save_figure(fig, path)
    return fig


def plot_comparison(results: dict, path=None, window_only=True, title=""):
    """Contact force and transmitted torque of several systems over time (paper Fig. 8), with a zoom
    on the first :data:`ZOOM_MESH_PERIODS` mesh periods of the evaluation window beside them.

    Parameters
    ----------
    results : dict
        Name -> Result; the first one's evaluation window is shown (and stated in the legend).
    path : str or Path, optional
        File (.png or .svg) to write.
    window_only : bool
        Draw only the evaluation window, its time counted from the window's start.
    title : str
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = _pyplot().subplots(2, 2, figsize=(11, 6.5), layout="constrained", sharex="col", sharey="row",
                                   width_ratios=(3, 1))
    first = next(iter(results.values()))
    t0, t1 = first.window
    zoom = ZOOM_MESH_PERIODS / first.mesh_frequency()
    offset = t0 if window_only else 0.0
    for name, r in results.items():
        k = r.in_window() if window_only else slice(None)
        z = (r.time >= t0) & (r.time <= t0 + zoom)
        colour = COLOURS.get(name)
        for row, signal in enumerate((r.contact_force, r.transmitted_torque)):
            values = signal[r.mesh.name] * 1e-3
            axes[row, 0].plot(r.time[k] - offset, values[k], lw=0.8, color=colour, label=name)
            axes[row, 1].plot(1e3 * (r.time[z] - t0), values[z], lw=1.2, color=colour)
    for row, ylabel in enumerate(("Contact force [kN]", "Transmitted torque [kNm]")):
        axes[row, 0].set_ylabel(ylabel)
        axes[row, 0].axvspan(t0 - offset, t0 + zoom - offset, color="0.85", zorder=0)
        for a in axes[row]:
            a.grid(True, alpha=0.3)
    axes[1, 0].set_xlabel("Time in the evaluation window [s]" if window_only else "Time [s]")
    axes[1, 1].set_xlabel("Time in the window [ms]")
    axes[0, 0].set_title("Whole evaluation window (grey: zoom)")
    axes[0, 1].set_title(f"Zoom: first {ZOOM_MESH_PERIODS} mesh periods")
    revolutions = first.settings.get("revolutions")
    turns = (f", {revolutions} revolution{'s' * (revolutions != 1)} of the {first.order_shaft()} shaft"
             if revolutions else "")
    fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="outside lower center", ncol=len(results),
               title=f"evaluation window {t0:.3f}-{t1:.3f} s{turns}")
    if title:
        fig.suptitle(title)
    if path:
        save_figure(fig, path)
    return fig


MODE_SHARE_SHOWN = 0.01
"""A shaft or element appears in :func:`plot_mode_shares` when it has at least this share of some
mode's energy [-]; the cells print shares from 5 %."""


def plot_mode_shares(table, path=None, title: str = ""):
    """Where each linear mode lives: per mode (a row, with its natural frequency), each shaft's
    share of its kinetic energy and each mesh's and shaft spring's share of its strain energy [%],
    as two coloured tables side by side (ROSS and openTorsion draw mode shapes; with planets, 6-DOF
    coordinates and many stages the energy shares say more per line).

    Parameters
    ----------
    table : ModeTable
        Of :func:`~pbmva_exudyn.drivetrain.plant.mode_table.mode_table` (or the 6-DOF table).
    path : str or Path, optional
        File to write: .png or .svg, both without a suffix.
    title : str
        Figure title (default the drivetrain's name and the held shafts).

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> from pbmva_exudyn.drivetrain.files.model_file import load_model
    >>> from pbmva_exudyn.drivetrain.plant.mode_table import mode_table
    >>> fig = plot_mode_shares(mode_table(load_model("two_stage_gearbox").drivetrain))
    >>> [t.get_text() for t in fig.axes[0].get_yticklabels()][:2]
    ['1: 0 Hz (rigid)', '2: 140.4 Hz']
    """
    from matplotlib.figure import Figure

    from ...files import check_figure_path

    check_figure_path(path)
    modes = table.modes
    parts = []
    for kind, label in (("kinetic_shares", "kinetic energy [%] by coordinate"),
                        ("strain_shares", "strain energy [%] by element")):
        names = list(dict.fromkeys(n for m in modes for n in getattr(m, kind)))
        names = [n for n in names if max(getattr(m, kind).get(n, 0.0) for m in modes) >= MODE_SHARE_SHOWN]
        shares = np.array([[getattr(m, kind).get(n, 0.0) for n in names] for m in modes]).reshape(len(modes), -1)
        parts.append((names, shares, label))
    cell = 0.42  # [in]
    widths = [max(2.0, cell * len(names)) for names, _, _ in parts]
    fig = Figure(figsize=(sum(widths) + 3.0, cell * len(modes) + 2.6), layout="constrained")
    axes = fig.subplots(1, 2, sharey=True, width_ratios=widths)
    for ax, (names, shares, label) in zip(axes, parts):
        image = ax.imshow(100 * shares, cmap="Blues", vmin=0.0, vmax=100.0, aspect="auto")
        for (i, j), v in np.ndenumerate(shares):
            if v >= 0.05:
                ax.text(j, i, f"{100 * v:.0f}", ha="center", va="center", fontsize="small",
                        color="white" if v > 0.6 else "black")
        ax.set_xticks(range(len(names)), names, rotation=60, ha="right", fontsize="small")
        ax.set_title(label)
    axes[0].set_yticks(range(len(modes)), [f"{i}: {m.natural_frequency:.4g} Hz" + (" (rigid)" if not m.strain_shares
                                                                                    else "")
                                          for i, m in enumerate(modes, 1)])
    axes[0].set_ylabel("mode: natural frequency")
    fig.colorbar(image, ax=axes, label="share of the mode's energy [%]", shrink=0.8)
    held = f", {', '.join(table.grounded)} held" if table.grounded else ""
    fig.suptitle(title or f"{table.drivetrain}: {len(modes)} modes{held}, where each one lives")
    if path:
        save_figure(fig, path, (".png", ".svg"))
    return fig

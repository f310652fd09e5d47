"""Topology plot of a drivetrain: every shaft, gear, inertia, spring, mesh, absorber, drive and
load in one side view, so that the graph of a multi-stage model can be checked by eye (after
openTorsion's ``plot_assembly``).

The view is the section of a parallel-axis gearbox. Shafts are horizontal lines laid out along
the power flow from the drive shaft; the two gears of a mesh touch at their pitch circles, so the
driven shaft sits one centre distance away; a flexible shaft goes on along the same line behind
a zig-zag spring. Gear diameters are to scale, lengths along the shafts are not.

Example
-------
>>> from pbmva_exudyn.drivetrain.files.model_file import load_model
>>> model = load_model("wind_turbine")
>>> fig = plot_topology(model.drivetrain, operating_point=model.operating_point)
>>> fig.axes[0].get_title()
'wind_turbine: 2 shafts, 1 mesh, drive shaft fast'
"""

from __future__ import annotations

import math

import numpy as np

from ...files import check_figure_path
from ..description.components import (Drivetrain, Gear, GearMesh, Inertia, ShaftSpring)
from ..description.planetary import PlanetaryStage
from ..description.settings import OperatingPoint

# Lengths of the drawing are in units of the mean pitch radius of the gears, so that gears
# of any size come out at a readable scale; labels are measured in the same unit.
from .topology_layout import (ABSORBERS, BAR, BOX, FONT, GROUND, INCH_PER_UNIT, KINDS, LABELS, MARGIN, MARK,
                              MAX_WIDTH, PAD, PLANET_BAR, RIM, SPRING, TOOTH, Arrow, Layout, StagePlace,
                              connected_components, drive_arrows)


def _zigzag(p0, p1, teeth: int = 4, amplitude: float = TOOTH, length: float = 0.6 * SPRING) -> np.ndarray:
    """Points (n, 2) of a zig-zag spring from ``p0`` to ``p1`` [unit]: ``teeth`` teeth over at most
    ``length`` in the middle, straight leads to the ends."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    along = p1 - p0
    distance = max(np.hypot(*along), 1e-12)
    across = np.array([-along[1], along[0]]) / distance
    half = min(0.3, length / 2 / distance)
    s = np.concatenate(([0.0], np.linspace(0.5 - half, 0.5 + half, 2 * teeth + 1), [1.0]))
    offset = np.zeros_like(s)
    offset[2:-2] = amplitude * np.resize([1.0, -1.0], len(s) - 4)
    return p0 + s[:, None] * along + offset[:, None] * across


def _handles(kinds) -> list:
    """Legend entries of the symbol kinds drawn, in the order of :data:`KINDS`."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    from matplotlib.path import Path

    def marker(kind, symbol, size=8):
        return Line2D([], [], ls="none", marker=symbol, ms=size, color=KINDS[kind][1], mec="k", mew=0.5)

    proxies = {"shaft": Line2D([], [], color=KINDS["shaft"][1], lw=2.5),
               "gear": Patch(fc=KINDS["gear"][1], ec="k"), "inertia": Patch(fc=KINDS["inertia"][1], ec="k"),
               "mesh": marker("mesh", "o", 5), "mesh_apart": Line2D([], [], color=KINDS["mesh"][1], ls="--"),
               "shaft_spring": Line2D([], [], ls="none", marker=Path(_zigzag((-1, 0), (1, 0), 3, 0.5, 1.2)), ms=18,
                                      color="k", fillstyle="none"),
               **{kind: marker(kind, symbol) for kind, symbol in ABSORBERS.values()},
               "drive": marker("drive", r"$\circlearrowleft$", 11), "load": marker("load", r"$\circlearrowright$", 11),
               "planet": Patch(fc=KINDS["planet"][1], ec="k"), "ring": Patch(fc=KINDS["ring"][1], ec="k"),
               "carrier": Line2D([], [], color=KINDS["carrier"][1], lw=1.5),
               "fixed": Patch(fc="white", ec=KINDS["fixed"][1], hatch="////"),
               "wrap": Line2D([], [], color=KINDS["wrap"][1], lw=1.2, ls=(0, (4, 2)))}
    for kind, proxy in proxies.items():
        proxy.set_label(KINDS[kind][0])
    return [proxies[k] for k in KINDS if k in kinds]


def _draw(ax, layout: Layout, font: float):
    """Draw the laid-out drivetrain into ``ax``."""
    from matplotlib.patches import FancyArrowPatch, Rectangle

    def label(x, y, text, gid, **where):
        # a white ground keeps a label readable where a line of a loop crosses it
        ax.text(x, y, text, fontsize=font, gid=gid, zorder=5, bbox={"fc": "white", "ec": "none", "alpha": 0.8,
                                                                     "pad": 0.5}, **where)

    dt = layout.dt
    for shaft, (x0, x1) in layout.span.items():
        y = layout.level[shaft]
        ax.plot([x0, x1], [y, y], color=KINDS["shaft"][1], lw=2.5, zorder=1, solid_capstyle="butt",
                gid=f"shaft:{shaft}")
        label(layout.label_x[shaft], y - PAD, layout.shaft_label[shaft],
              f"shaft_label:{shaft}", ha="left", va="top")
    for item, x, y in layout.items:
        kind = item.kind if isinstance(item, Arrow) else "inertia" if isinstance(item, Inertia) else \
            ABSORBERS[type(item)][0]
        gid = f"{kind}:{item.shaft if isinstance(item, Arrow) else item.name}"
        if isinstance(item, Arrow):  # a torque: a half turn around the shaft, a load's against the drive's
            ends = [(x, y - MARK / 2), (x, y + MARK / 2)][:: 1 if item.kind == "drive" else -1]
            ax.add_patch(FancyArrowPatch(*ends, connectionstyle="arc3,rad=-0.9",
                                         arrowstyle="-|>", mutation_scale=9 * font / FONT, lw=1.5,
                                         color=KINDS[kind][1], zorder=3, gid=gid))
        elif isinstance(item, Inertia):
            ax.add_patch(Rectangle((x - BOX / 2, y - BOX / 2), BOX, BOX, fc=KINDS[kind][1], ec="k", zorder=2,
                                   gid=gid))
        else:
            ax.plot([x], [y], ls="none", marker=ABSORBERS[type(item)][1], ms=11 * font / FONT,
                    color=KINDS[kind][1], mec="k", mew=0.5, zorder=3, gid=gid)
        height = BOX if isinstance(item, Inertia) else MARK
        text = item.text if isinstance(item, Arrow) else LABELS[type(item)](item)
        label(x, y + height / 2 + PAD, text, f"{gid}:label", ha="center", va="bottom")
    for gear in dt.of_type(Gear):
        (x, y), r, side = layout.gear_at[gear.name], layout.radius(gear), layout.label_side[gear.name]
        ax.add_patch(Rectangle((x - BAR / 2, y - r), BAR, 2 * r, fc=KINDS["gear"][1], ec="k", lw=0.6, zorder=2,
                               gid=f"gear:{gear.name}"))
        where = {1: (x, y + r + PAD, "center", "bottom"), -1: (x, y - r - PAD, "center", "top"),
                 0: (x + BAR / 2 + PAD, y, "left", "center")}[side]
        label(*where[:2], LABELS[Gear](gear), f"gear_label:{gear.name}", ha=where[2], va=where[3])
    for mesh in dt.of_type(GearMesh):
        if mesh.name in layout.touching:
            px, py = layout.touching[mesh.name]
            ax.plot([px], [py], ls="none", marker="o", ms=5 * font / FONT, color=KINDS["mesh"][1], mec="k",
                    mew=0.5, zorder=4, gid=f"mesh:{mesh.name}")
            label(px + BAR / 2 + PAD, py, mesh.name, f"mesh_label:{mesh.name}", ha="left", va="center")
            continue
        (xa, ya), (xb, yb) = layout.gear_at[mesh.driver], layout.gear_at[mesh.driven]
        ra, rb = layout.radius(dt[mesh.driver]), layout.radius(dt[mesh.driven])
        # from the end of each bar that faces the other gear
        sa, sb = (-1, 1) if ya > yb else (1, -1) if ya < yb else (-1, -1)
        ax.plot([xa, xb], [ya + sa * ra, yb + sb * rb], color=KINDS["mesh"][1], ls="--", lw=1.2, zorder=4,
                gid=f"mesh:{mesh.name}")
        label((xa + xb) / 2, (ya + sa * ra + yb + sb * rb) / 2, mesh.name, f"mesh_label:{mesh.name}",
              ha="center", va="bottom")
    for spring in dt.of_type(ShaftSpring):
        # a spring that closes a loop joins the ends of its shafts' lines
        p0, p1 = layout.spring_ends.get(spring.name) or [(layout.span[s][1], layout.level[s])
                                                          for s in (spring.shaft_a, spring.shaft_b)]
        points = _zigzag(p0, p1)
        ax.plot(points[:, 0], points[:, 1], color="k", lw=1.2, zorder=2, gid=f"shaft_spring:{spring.name}")
        (x, y), along = (np.add(p0, p1) / 2), p0[1] == p1[1]
        label(x + (0 if along else TOOTH + PAD), y + (MARK / 2 + PAD if along else 0), LABELS[ShaftSpring](spring),
              f"shaft_spring_label:{spring.name}", ha="center" if along else "left", va="bottom" if along else "center")
    for place in layout.stages.values():
        _draw_stage(ax, place, label, font)
    for i, corners in enumerate(layout.wraps):
        x, y = zip(*corners)
        ax.plot(x, y, color=KINDS["wrap"][1], lw=1.2, ls=(0, (4, 2)), zorder=1, gid=f"wrap:{i}")


def _draw_stage(ax, place: StagePlace, label, font: float):
    """Draw a planetary stage in section: sun, a planet above and below the axis on the carrier's
    axles, the ring, the bracket of a turning ring, the hatched ground of the fixed member, and the
    pitch points of the sun-planet and ring-planet meshes."""
    from matplotlib.patches import Rectangle

    stage, x, y = place.stage, place.x, place.y
    name = stage.name

    def bar(y0, height, gid, kind="gear", width=BAR):
        ax.add_patch(Rectangle((x - width / 2, y0), width, height, fc=KINDS[kind][1], ec="k", lw=0.6, zorder=2,
                               gid=gid))

    def ground(x0, y0, width, height):
        ax.add_patch(Rectangle((x0, y0), width, height, fc="white", ec=KINDS["fixed"][1], lw=0.6, hatch="////",
                               zorder=2, gid=f"fixed:{name}.{stage.fixed}"))

    bar(y - place.sun, 2 * place.sun, f"gear:{name}.sun")
    for sign, tag in ((1, ""), (-1, ":below")):
        bar(y + sign * place.carrier - place.planet, 2 * place.planet, f"planet:{name}{tag}", "planet", PLANET_BAR)
        bar(y + sign * place.ring + (0 if sign > 0 else -RIM), RIM, f"ring:{name}{tag}", "ring")
    xc = place.attach("carrier")
    c = place.carrier
    ax.plot([x, xc, xc, x], [y + c, y + c, y - c, y - c], color=KINDS["carrier"][1], lw=1.5, zorder=1,
            solid_joinstyle="miter", gid=f"carrier:{name}")
    if "ring" in place.side:
        xr, top = place.attach("ring"), place.ring + RIM
        edge = x + place.side["ring"] * BAR / 2
        ax.plot([edge, xr, xr, edge], [y + top, y + top, y - top, y - top], color=KINDS["ring"][1], lw=1.5,
                zorder=1, gid=f"ring_bracket:{name}")
    if stage.fixed == "ring":
        for sign in (1, -1):
            ground(x - BAR, y + sign * (place.ring + RIM) - (GROUND if sign < 0 else 0), 2 * BAR, GROUND)
    elif stage.fixed == "carrier":
        ground(xc - GROUND, y - MARK / 2, 2 * GROUND, MARK)
    else:
        ground(x + (BAR / 2 if place.labels > 0 else -BAR / 2 - 2 * GROUND), y - MARK / 2, 2 * GROUND, MARK)
    side, ha = place.labels, "left" if place.labels > 0 else "right"
    for kind, radius in (("sun", place.sun), ("ring", place.ring)):
        ax.plot([x, x], [y + radius, y - radius], ls="none", marker="o", ms=5 * font / FONT,
                color=KINDS["mesh"][1], mec="k", mew=0.5, zorder=4, gid=f"stage_mesh:{name}.{kind}-planet")
        label(x + side * (PLANET_BAR / 2 + PAD), y + radius, place.texts[kind],
              f"mesh_label:{name}.{kind}-planet", ha=ha, va="center")
    label(x + side * (PLANET_BAR / 2 + PAD), y + c, place.texts["planet"], f"planet_label:{name}", ha=ha, va="center")
    label(x, y + place.ring + RIM + GROUND + PAD, place.texts["stage"], f"stage_label:{name}", ha="center",
          va="bottom")


def _count(n: int, word: str, plural: str) -> str:
    return f"{n} {word if n == 1 else plural}"


def plot_topology(drivetrain: Drivetrain, path=None, ax=None, operating_point: OperatingPoint | None = None):
    """The topology of a drivetrain: shafts, gears, meshes, springs, inertias, absorbers, drives, loads.

    Every shaft is a horizontal line labelled with its name and its speed over the drive shaft's
    speed, laid out along the power flow from the drive shaft; each gear a vertical bar whose
    height is its pitch diameter, labelled with name and teeth; the gears of a mesh touch at
    their pitch point, so the driven shaft is offset by the centre distance as in a real
    parallel-axis gearbox (a mesh that closes a loop is a dashed line). Inertias are boxes,
    shaft springs zig-zags between their shafts, magnetic springs, active ripple cancellation and
    tuned mass dampers marked symbols on their shafts, drives and loads arrows around their
    shafts. Shafts not connected to the drive shaft are drawn too, and the title names them.

    Parameters
    ----------
    drivetrain : Drivetrain
    path : str or Path, optional
        File to write: .png or .svg, both without a suffix.
    ax : matplotlib.axes.Axes, optional
        Axes to draw in (its figure keeps its size); by default a new figure sized to the drawing.
    operating_point : OperatingPoint, optional
        Draws its drive and load and adds every shaft's speed [rpm]. Without it the drives and
        loads are the drivetrain's SpeedSource, SpeedController and LoadTorque elements, and the
        drive shaft is the first drive's shaft (or the first shaft).

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        If the drivetrain has no shaft or the operating point names a shaft it does not have.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from pbmva_exudyn.drivetrain.files.model_file import load_model
    >>> model = load_model("reference_gear_pair")
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     fig = plot_topology(model.drivetrain, pathlib.Path(tmp) / "pair.png", operating_point=model.operating_point)
    ...     written = (pathlib.Path(tmp) / "pair.png").stat().st_size > 0
    >>> written, [t.get_text() for t in fig.axes[0].texts if t.get_gid().startswith("gear_label")]
    (True, ['pinion\\nz 50', 'wheel\\nz 50'])
    """
    check_figure_path(path)
    if not drivetrain.shafts:
        raise ValueError(f"drivetrain {drivetrain.name!r} has no shaft to draw")
    arrows = drive_arrows(drivetrain, operating_point)
    drives = [a.shaft for a in arrows if a.kind == "drive"]
    drive = operating_point.drive_shaft if operating_point else (drives or drivetrain.shafts)[0]
    layout = Layout(drivetrain, arrows, drive, operating_point)
    x0, x1, y0, y1 = layout.box
    margin = MARGIN
    width, height = x1 - x0 + 2 * margin, y1 - y0 + 2 * margin
    meshes = len(drivetrain.of_type(GearMesh)) + sum(2 * st.planets for st in drivetrain.of_type(PlanetaryStage))
    stages = len(drivetrain.of_type(PlanetaryStage))
    in_stages = f" ({_count(stages, 'planetary stage', 'planetary stages')})" if stages else ""
    title = (f"{drivetrain.name}: {_count(len(drivetrain.shafts), 'shaft', 'shafts')}, "
             f"{_count(meshes, 'mesh', 'meshes')}{in_stages}, "
             f"{'drive' if drives or operating_point else 'reference'} shaft {drive}")
    apart = [s for s in drivetrain.shafts if layout.root[s] != drive]
    if apart:
        title += f"\n{_count(len(apart), 'shaft', 'shafts')} not connected to {drive}: {', '.join(apart)}"
    handles = _handles(_kinds(layout))
    own = ax is None
    if own:
        fig, ax, font, columns = _figure(width, height, title, len(handles))
    else:  # the labels shrink with a drawing that the axes hold at less than the drawing scale
        fig = ax.figure
        box = ax.get_position()
        fit = min(box.width * fig.get_figwidth() / width, box.height * fig.get_figheight() / height)
        font = FONT * min(1.0, fit / INCH_PER_UNIT)
    _draw(ax, layout, font)
    ax.set_xlim(x0 - margin, x1 + margin)
    ax.set_ylim(y0 - margin, y1 + margin)
    ax.set_aspect("equal")
    ax.set_axis_off()
    ax.set_title(title, fontsize=FONT + 2)
    if own:
        fig.legend(handles=handles, loc="lower center", ncols=columns, fontsize=FONT, frameon=False)
    else:
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.0), ncols=2, fontsize=font,
                  frameon=False)
    if path:
        from .plots import save_figure

        save_figure(fig, path, (".png", ".svg"))
    return fig


def topology_graph(drivetrain: Drivetrain, operating_point: OperatingPoint | None = None) -> dict:
    """The graph that :func:`plot_topology` draws, as plain data (``pbmva draw --json``).

    Parameters
    ----------
    drivetrain : Drivetrain
    operating_point : OperatingPoint, optional
        Sets the drive shaft (default the first shaft) whose speed the ratios are over.

    Returns
    -------
    dict
        ``shafts`` (names), ``meshes`` (every mesh, each planet's sun-planet and ring-planet mesh
        too: name, stage or None, kind ``"external"``, ``"sun"`` or ``"ring"``, driver and driven
        shaft, the shafts it couples, teeth), ``shaft_springs``, ``planetary_stages``,
        ``connected_components`` (a list of shaft lists, the drive shaft's first) and
        ``speed_ratios`` over the drive shaft [-] (None if some shaft is not connected to it);
        a fixed member's mesh has no driven shaft (None).

    Examples
    --------
    >>> from pbmva_exudyn.drivetrain.files.model_file import load_model
    >>> model = load_model("nrel_5mw_gearbox")
    >>> graph = topology_graph(model.drivetrain, model.operating_point)
    >>> len(graph["meshes"]), len(graph["connected_components"]), graph["meshes"][1]["name"]
    (13, 1, 'stage1.sun-planet1')
    >>> [m["name"] for m in graph["meshes"] if m["stage"] is None]
    ['stage3']
    """
    dt = drivetrain
    drive = operating_point.drive_shaft if operating_point else dt.shafts[0]
    meshes, stages = [], []
    for e in dt.elements:
        if isinstance(e, GearMesh):
            a, b = dt[e.driver], dt[e.driven]
            meshes.append({"name": e.name, "stage": None, "kind": "external", "driver_shaft": a.shaft,
                           "driven_shaft": b.shaft, "shafts": [a.shaft, b.shaft],
                           "teeth": [a.geometry.teeth, b.geometry.teeth]})
        elif isinstance(e, PlanetaryStage):
            stages.append({"name": e.name, "planets": e.planets, "fixed": e.fixed, "driving": e.driving,
                           "members": {m: e.member_shaft(m) for m in ("sun", "ring", "carrier")},
                           "planet_shafts": list(e.planet_shafts),
                           "teeth": {"sun": e.sun.teeth, "planet": e.planet.teeth, "ring": e.ring.teeth}})
            meshes += [{"name": m["name"], "stage": e.name, "kind": m["kind"], "driver_shaft": m["driver_shaft"],
                        "driven_shaft": m["reference_shaft"], "shafts": list(m["shafts"]),
                        "teeth": [e.planet.teeth, getattr(e, m["kind"]).teeth]} for m in e.mesh_layouts()]
    components = connected_components(dt)
    components.sort(key=lambda c: drive not in c)
    return {"model": dt.name, "drive_shaft": drive, "shafts": dt.shafts, "meshes": meshes,
            "shaft_springs": [{"name": s.name, "shafts": [s.shaft_a, s.shaft_b],
                               "stiffness_Nm_per_rad": s.stiffness} for s in dt.of_type(ShaftSpring)],
            "planetary_stages": stages, "connected_components": components,
            "speed_ratios": dt.speed_ratios(drive) if len(components) == 1 else None}


def _kinds(layout: Layout) -> set:
    """The symbol kinds the drawing of ``layout`` has."""
    dt = layout.dt
    kinds = {"shaft"} | {a.kind for a in layout.arrows} | {ABSORBERS[type(e)][0] for e in dt.of_type(*ABSORBERS)}
    present = {"gear": dt.of_type(Gear) or layout.stages, "inertia": dt.of_type(Inertia),
               "shaft_spring": dt.of_type(ShaftSpring), "mesh": layout.touching or layout.stages,
               "mesh_apart": len(dt.of_type(GearMesh)) > len(layout.touching),
               "planet": layout.stages, "ring": layout.stages, "carrier": layout.stages, "fixed": layout.stages,
               "wrap": layout.wraps}
    return kinds | {kind for kind, drawn in present.items() if drawn}


def _figure(width: float, height: float, title: str, entries: int):
    """A figure that holds a drawing of ``width`` x ``height`` [unit] at the drawing scale, the title
    above and a legend of ``entries`` below; returns it, its axes, the label size [pt] and the
    legend's columns."""
    from matplotlib.figure import Figure

    scale = min(1.0, MAX_WIDTH / (width * INCH_PER_UNIT))
    draw_w, draw_h = width * INCH_PER_UNIT * scale, height * INCH_PER_UNIT * scale
    fig_w = max(draw_w, 6.0)
    columns = max(1, min(entries, int(fig_w // 2.3)))
    legend_h = 0.2 * math.ceil(entries / columns) + 0.15
    title_h = 0.22 * (title.count("\n") + 1) + 0.15
    fig_h = legend_h + draw_h + title_h
    fig = Figure(figsize=(fig_w, fig_h))
    ax = fig.add_axes(((fig_w - draw_w) / 2 / fig_w, legend_h / fig_h, draw_w / fig_w, draw_h / fig_h))
    return fig, ax, FONT * scale, columns

"""The layout of a drivetrain's topology plot: the shafts along the power flow, the slot of every
gear, inertia, absorber, drive and load on its shaft, and the sizes of the drawing.
"""


from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ..description.components import (ActiveRippleCancellation, Drivetrain, Gear, GearMesh, Inertia, LoadTorque,
                                      MagneticSpring, ShaftSpring, SpeedController, SpeedSource, TunedMassDamper)
from ..description.settings import RPM, OperatingPoint

# Lengths of the drawing are in units of the mean pitch radius of the gears, so that gears
# of any size come out at a readable scale; labels are measured in the same unit.

FONT = 8.0  # label size [pt]
INCH_PER_UNIT = 0.55  # drawing scale [in per unit]
MAX_WIDTH = 16.0  # widest figure [in]; a wider drawing shrinks together with its labels
GAP = 0.35  # between neighbouring slots on a shaft [unit]
PAD = 0.08  # between a symbol and its label [unit]
BAR = 0.22  # width of a gear bar [unit]
BOX = 0.7  # side of an inertia box [unit]
MARK = 0.5  # height of an absorber marker or a drive or load arrow [unit]
SPRING = 1.2  # length of a zig-zag spring [unit]
TOOTH = 0.18  # height of a zig-zag's teeth [unit]
OFFSET = 2.5  # level step to a shaft drawn apart from its neighbour [unit]

KINDS = {  # kind: legend entry, colour
    "shaft": ("shaft: name, speed / drive speed", "0.4"),
    "gear": ("gear: name, teeth (height: pitch diameter)", "tab:blue"),
    "inertia": ("inertia", "0.85"),
    "mesh": ("gear mesh (pitch point)", "tab:red"),
    "mesh_apart": ("gear mesh (gears drawn apart)", "tab:red"),
    "shaft_spring": ("shaft spring", "k"),
    "magnetic_spring": ("magnetic spring (PBMVA)", "tab:purple"),
    "active": ("active ripple cancellation", "tab:olive"),
    "tmd": ("tuned mass damper", "tab:orange"),
    "drive": ("drive (power in)", "tab:green"),
    "load": ("load (power out)", "tab:brown"),
}
ABSORBERS = {MagneticSpring: ("magnetic_spring", "D"), ActiveRippleCancellation: ("active", "*"),
              TunedMassDamper: ("tmd", "h")}
LABELS = {
    Gear: lambda e: f"{e.name}\nz {e.geometry.teeth}",
    Inertia: lambda e: f"{e.name}\n{e.inertia:.3g} kg m²",
    ShaftSpring: lambda e: f"{e.name}\n{e.stiffness:.3g} Nm/rad",
    MagneticSpring: lambda e: f"{e.name}\nn {e.pole_pairs}, {e.amplitude:.4g} Nm",
    ActiveRippleCancellation: lambda e: f"{e.name}\norders {', '.join(map(str, e.orders))}",
    TunedMassDamper: lambda e: f"{e.name}\n{e.inertia:.3g} kg m²",
    SpeedSource: lambda e: f"{e.name}\nspeed source {e.profile.max_speed / RPM:.4g} rpm",
    SpeedController: lambda e: f"{e.name}\nPI {e.profile.max_speed / RPM:.4g} rpm",
    LoadTorque: lambda e: f"{e.name}\n{e.torque:.6g} Nm",
}


@dataclass(frozen=True)
class Arrow:
    """A drive (power in) or a load (power out) on a shaft."""

    kind: str
    shaft: str
    text: str


@functools.cache
def text_size(text: str) -> tuple[float, float]:
    """Width and height of a label at the drawing scale [unit]."""
    from matplotlib.font_manager import FontProperties
    from matplotlib.textpath import TextToPath

    lines = text.split("\n")
    measure = TextToPath().get_text_width_height_descent
    width = max(measure(line, FontProperties(size=FONT), ismath=False)[0] for line in lines)
    # matplotlib's default line spacing is 1.2 font sizes; the rest is the descent of the last line
    height = FONT * (1.2 * len(lines) + 0.1)
    return width / 72 / INCH_PER_UNIT, height / 72 / INCH_PER_UNIT


def drive_arrows(drivetrain: Drivetrain, operating_point: OperatingPoint | None) -> list[Arrow]:
    """Drives and loads: the drivetrain's own, and the operating point's on shafts without one."""
    arrows = [Arrow("drive", e.shaft, LABELS[type(e)](e)) for e in drivetrain.of_type(SpeedSource, SpeedController)]
    arrows += [Arrow("load", e.shaft, LABELS[LoadTorque](e)) for e in drivetrain.of_type(LoadTorque)]
    if operating_point is not None:
        op = operating_point
        for kind, shaft, text in (("drive", op.drive_shaft, f"drive\n{op.speed_rpm:.4g} rpm"),
                                  ("load", op.load_shaft, f"load\n{op.load_torque:.6g} Nm")):
            if shaft not in drivetrain.shafts:
                raise ValueError(f"operating point: {kind} shaft {shaft!r} is not a shaft of {drivetrain.name!r} "
                                 f"(shafts: {drivetrain.shafts})")
            if not any(a.kind == kind and a.shaft == shaft for a in arrows):
                arrows.append(Arrow(kind, shaft, text))
    return arrows


class Layout:
    """Where everything goes [unit]: shafts on levels along the power flow, elements in slots.

    A shaft is laid out left to right: the gear by which it was reached, its drives, inertias,
    absorbers and gears that drive nothing, its loads, its label, then the gears that drive
    further shafts, each of which is laid out (depth first) before the next element, and last
    the shaft it goes on into through a spring. A driven shaft lies on the side of the driving
    gear away from the shaft before it, so the picture grows away from the drive, and every
    later slot starts right of all that is drawn before it: nothing overlaps but the lines of
    the meshes and springs that close a loop, drawn last between their places. The speed ratios
    come from the same walk (as :meth:`Drivetrain.speed_ratios` has them).
    """

    def __init__(self, drivetrain: Drivetrain, arrows: list[Arrow], drive: str, operating_point=None):
        self.dt, self.arrows, self.drive, self.op = drivetrain, arrows, drive, operating_point
        gears = drivetrain.of_type(Gear)
        self.unit = float(np.mean([g.geometry.pitch_radius for g in gears])) if gears else 1.0
        self.level, self.span, self.ratio, self.root = {}, {}, {}, {}
        self.shaft_label, self.label_x = {}, {}  # shaft: text, x of its label
        self.items = []  # (element or arrow, x, y) of what sits on a shaft
        self.gear_at, self.label_side = {}, {}  # gear: (x, y); side of its label (+1 above, -1 below, 0 right)
        self.touching = {}  # mesh name: pitch point (x, y) of the gears drawn touching
        self.spring_ends = {}  # spring name: zig-zag ends ((x, y), (x, y)) of the springs laid out with a shaft
        self.box = [math.inf, -math.inf, math.inf, -math.inf]
        self.current_root, x = drive, 0.0  # one walk from each root: the drive shaft, then each loose shaft
        for shaft in [drive, *drivetrain.shafts]:
            if shaft not in self.level:
                self.current_root = shaft
                x = self._shaft(shaft, 0.0, -1, x, 1.0, None) + 2 * GAP

    def cover(self, x0, x1, y0, y1):
        """Grow the drawn area to include a rectangle."""
        b = self.box
        self.box = [min(b[0], x0), max(b[1], x1), min(b[2], y0), max(b[3], y1)]

    def radius(self, gear: Gear) -> float:
        return gear.geometry.pitch_radius / self.unit

    def plan(self, gear: Gear, growth: int, link: GearMesh | None, root: bool) -> dict:
        """The meshes by which ``gear`` drives shafts not laid out yet, each with the side of the
        gear it touches (0: drawn apart), the side of the label and the slot's half width."""
        # off a root both sides are free; further on only the side away from the drive
        free = [growth, -growth] if root else [growth]
        children = []
        for mesh in self.dt.of_type(GearMesh):
            if gear.name in (mesh.driver, mesh.driven) and mesh is not link:
                other = self.dt[mesh.driven if mesh.driver == gear.name else mesh.driver]
                if other.shaft not in self.level and other.shaft not in [o.shaft for _, o, _ in children]:
                    children.append((mesh, other, free.pop(0) if free else 0))
        used = {side for _, _, side in children} | ({-growth} if link else set())
        label_side = next((s for s in (1, -1) if s not in used), 0)
        label_w = text_size(LABELS[Gear](gear))[0]
        half = BAR / 2 + PAD + label_w if label_side == 0 else max(BAR / 2, label_w / 2)
        # a touching mesh's name stands right of its pitch point
        touching = [m for m, _, side in children if side] + ([link] if link else [])
        half = max([half] + [BAR / 2 + PAD + text_size(m.name)[0] for m in touching]) + GAP / 2
        return {"children": children, "label_side": label_side, "half": half}

    def _slot(self, item, text: str, height: float, cursor: float, y: float) -> float:
        """A symbol of ``height`` on the shaft with its label above; returns the cursor after it."""
        w, h = text_size(text)
        width = max(BOX, w) + GAP
        self.items.append((item, cursor + width / 2, y))
        self.cover(cursor, cursor + width, y - height / 2, y + height / 2 + PAD + h)
        return cursor + width

    def _gear(self, gear: Gear, plan: dict, y: float, growth: int, cursor: float = 0.0, x: float | None = None):
        """Place a gear at ``x``, or as soon after ``cursor`` as it and the gears it touches fit, and
        lay out the shafts it drives; returns the x where all that ends."""
        r = self.radius(gear)
        children = [(mesh, other, side, self.plan(other, side or growth, mesh, False))
                    for mesh, other, side in plan["children"]]
        if x is None:
            x = cursor + max([plan["half"]] + [p["half"] for _, _, side, p in children if side])
        self.gear_at[gear.name], self.label_side[gear.name] = (x, y), plan["label_side"]
        h = text_size(LABELS[Gear](gear))[1] + PAD
        self.cover(x - plan["half"], x + plan["half"], y - r - h * (plan["label_side"] == -1),
                   y + r + h * (plan["label_side"] == 1))
        end = x + plan["half"]
        for mesh, other, side, other_plan in children:
            if other.shaft in self.level:  # reached meanwhile on another path: a loop, its mesh drawn apart
                continue
            if side:
                self.touching[mesh.name] = (x, y + side * r)
                level, other_x = y + side * (r + self.radius(other)), x
            else:
                level = y + growth * (r + self.radius(other) + OFFSET)
                other_x = end + other_plan["half"]
            ratio = self.ratio[gear.shaft] * gear.geometry.base_radius / other.geometry.base_radius
            end = max(end, self._shaft(other.shaft, level, side or growth, other_x - other_plan["half"], ratio,
                                       (other, other_plan, other_x)))
        return end

    def _shaft(self, shaft: str, y: float, growth: int, cursor: float, ratio: float, link) -> float:
        """Lay out ``shaft`` on level ``y`` from ``cursor`` and all it leads to; returns the x where that ends.

        ``ratio`` is its speed over the speed of the walk's root, ``link`` the ``(gear, plan, x)``
        of the gear by which it was reached through a mesh.
        """
        self.level[shaft], self.root[shaft], self.ratio[shaft] = y, self.current_root, ratio
        start = cursor
        if link:  # the line starts just before the gear it was reached by
            start, cursor = link[2] - BAR, self._gear(link[0], link[1], y, growth, x=link[2])
        gears = [g for g in self.dt.of_type(Gear) if g.shaft == shaft and not (link and g is link[0])]
        plans = {g.name: self.plan(g, growth, None, shaft == self.current_root) for g in gears}
        for a in self.arrows:
            if a.kind == "drive" and a.shaft == shaft:
                cursor = self._slot(a, a.text, MARK, cursor, y)
        for e in self.dt.of_type(Inertia, *ABSORBERS):
            if e.shaft == shaft:
                cursor = self._slot(e, LABELS[type(e)](e), BOX if isinstance(e, Inertia) else MARK, cursor, y)
        for g in gears:
            if not plans[g.name]["children"]:
                cursor = self._gear(g, plans[g.name], y, growth, cursor)
        for a in self.arrows:
            if a.kind == "load" and a.shaft == shaft:
                cursor = self._slot(a, a.text, MARK, cursor, y)
        self.shaft_label[shaft] = text = self._shaft_text(shaft)
        w, h = text_size(text)
        self.label_x[shaft] = cursor
        self.cover(cursor, cursor + w, y - PAD - h, y)
        line_end, cursor = cursor + w, cursor + w + GAP
        for g in gears:
            if plans[g.name]["children"]:
                cursor = self._gear(g, plans[g.name], y, growth, cursor)
                line_end = self.gear_at[g.name][0] + BAR
        onward = None
        for s in self.dt.of_type(ShaftSpring):
            other = s.shaft_b if s.shaft_a == shaft else s.shaft_a if s.shaft_b == shaft else None
            if other is None or other in self.level:
                continue
            if onward is None:  # the first goes on along the shaft, after everything else on it
                onward = (s, other)
                continue
            # the others hang off the shaft on levels of their own, joined by a vertical zig-zag
            level, line_end = y + growth * OFFSET, cursor
            self.spring_ends[s.name] = ((cursor, y), (cursor, level))
            w = text_size(LABELS[ShaftSpring](s))[0]
            self.cover(cursor, cursor + TOOTH + PAD + w, min(y, level), max(y, level))
            # the shaft's elements start right of the spring's label, its line at the zig-zag
            end = self._shaft(other, level, growth, cursor + TOOTH + PAD + w + GAP, ratio, None)
            self.span[other] = (cursor, self.span[other][1])
            cursor = end
        self.span[shaft] = (start, line_end)
        if onward is None:
            return cursor
        s, other = onward
        w, h = text_size(LABELS[ShaftSpring](s))
        width = max(SPRING, w)
        self.spring_ends[s.name] = ((line_end, y), (line_end + width, y))
        self.cover(line_end, line_end + width, y, y + MARK / 2 + PAD + h)
        # the shaft goes on from the spring; its elements start right of all that is drawn
        end = self._shaft(other, y, growth, max(cursor, line_end + width), ratio, None)
        self.span[other] = (line_end + width, self.span[other][1])
        return end

    def _shaft_text(self, shaft: str) -> str:
        if self.current_root != self.drive:
            return f"{shaft}\nnot connected to {self.drive}"
        text = f"{shaft}\nspeed × {self.ratio[shaft]:.4g}"
        if self.op is not None:
            text += f"\n{self.op.speed_rpm * self.ratio[shaft]:.4g} rpm"
        return text

"""The layout of a drivetrain's topology plot: the shafts along the power flow, the slot of every
gear, inertia, absorber, drive and load on its shaft, and the sizes of the drawing.
"""


from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass

import numpy as np

from ..description.components import (ActiveRippleCancellation, Drivetrain, Gear, GearMesh, Inertia, LoadTorque,
                                      MagneticSpring, ShaftSpring, SpeedController, SpeedSource, TunedMassDamper)
from ..description.planetary import PlanetaryStage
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
RIM = 0.2  # radial thickness of a ring gear [unit]
PLANET_BAR = 1.6 * BAR  # width of a planet's bar, wider than the sun's and ring's to tell them apart [unit]
GROUND = 0.15  # thickness of the hatched ground of a fixed member [unit]
MARGIN = 0.3  # around the drawing [unit]
ROW_GAP = 0.8  # between the rows of a drawing folded to fit MAX_WIDTH [unit]

KINDS = {  # kind: legend entry, colour
    "shaft": ("shaft: name, speed / drive speed", "0.4"),
    "gear": ("gear: name, teeth (height: pitch diameter)", "tab:blue"),
    "inertia": ("inertia", "0.85"),
    "mesh": ("gear mesh (pitch point)", "tab:red"),
    "mesh_apart": ("gear mesh (gears drawn apart)", "tab:red"),
    "shaft_spring": ("shaft spring", "k"),
    "planet": ("planet gear: above and below the sun", "#9ecae1"),
    "ring": ("ring gear", "#08306b"),
    "carrier": ("planet carrier", "0.15"),
    "fixed": ("fixed member (ground)", "k"),
    "wrap": ("shaft continued in the next row", "0.4"),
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


def connected_components(drivetrain: Drivetrain) -> list[list[str]]:
    """The shafts joined by meshes, shaft springs and planetary stages, one list per group, each in
    the drivetrain's shaft order, the groups in the order of their first shaft.

    >>> from pbmva_exudyn.drivetrain.files.model_file import load_model
    >>> connected_components(load_model("two_stage_gearbox").drivetrain)
    [['input', 'middle', 'output', 'motor']]
    """
    group = {s: s for s in drivetrain.shafts}

    def find(s):
        while group[s] != s:
            s = group[s]
        return s

    def join(shafts):
        roots = [find(s) for s in shafts]
        for r in roots[1:]:
            group[r] = roots[0]

    for e in drivetrain.elements:
        if isinstance(e, GearMesh):
            join([drivetrain[e.driver].shaft, drivetrain[e.driven].shaft])
        elif isinstance(e, ShaftSpring):
            join([e.shaft_a, e.shaft_b])
        elif isinstance(e, PlanetaryStage):
            join(e.coordinates)
    components = {}
    for s in drivetrain.shafts:
        components.setdefault(find(s), []).append(s)
    return list(components.values())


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


@dataclass(frozen=True)
class StagePlace:
    """Where a planetary stage is drawn [unit]: its gears at ``x`` on the axis ``y`` in section, a
    planet above and one below the axis; each member's shaft line meets the stage ``reach`` from
    ``x`` on its ``side`` (-1 left, +1 right)."""

    stage: PlanetaryStage
    x: float
    y: float
    sun: float  # radii of the sun, a planet, the planet centres and the ring's pitch circle
    planet: float
    carrier: float
    side: dict  # member: side; a fixed ring has none
    reach: dict  # member: distance from x of where its shaft line meets the stage
    labels: int  # side of the planet and mesh labels
    texts: dict  # "planet", "sun", "ring" (the meshes), "stage": label text
    member_of: dict  # shaft: member
    right: float  # x where the stage's slot ends

    @property
    def ring(self) -> float:
        return self.carrier + self.planet

    def attach(self, member: str) -> float:
        """x where a member's shaft line meets the stage."""
        return self.x + self.side[member] * self.reach[member]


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
        radii = [g.geometry.pitch_radius for g in gears] + [g.pitch_radius for st in drivetrain.of_type(PlanetaryStage)
                                                             for g in (st.sun, st.planet, st.ring)]
        self.unit = float(np.mean(radii)) if radii else 1.0
        self.level, self.span, self.ratio, self.root = {}, {}, {}, {}
        self.shaft_label, self.label_x = {}, {}  # shaft: text, x of its label
        self.items = []  # (element or arrow, x, y) of what sits on a shaft
        self.gear_at, self.label_side = {}, {}  # gear: (x, y); side of its label (+1 above, -1 below, 0 right)
        self.touching = {}  # mesh name: pitch point (x, y) of the gears drawn touching
        self.stages = {}  # planetary stage name: its StagePlace
        self.spring_ends = {}  # spring name: zig-zag ends ((x, y), (x, y)) of the springs laid out with a shaft
        self.covers = []  # (x0, x1, y0, y1) of everything drawn
        self.folds = []  # x of the springs where a shaft may go on in a new row below
        self.wraps = []  # (x, y) corners of the line that carries a shaft from the end of a row to the next
        self.current_root, x = drive, 0.0  # one walk from each root: the drive shaft, then each loose shaft
        for shaft in [drive, *drivetrain.shafts]:
            if shaft not in self.level:
                self.current_root = shaft
                x = self._shaft(shaft, 0.0, -1, x, 1.0, None) + 2 * GAP
        self._fold(MAX_WIDTH / INCH_PER_UNIT - 2 * MARGIN)

    @property
    def box(self) -> list:
        """``[x0, x1, y0, y1]`` of the drawn area [unit]."""
        x0, x1, y0, y1 = zip(*self.covers) if self.covers else ([0.0],) * 4
        return [min(x0), max(x1), min(y0), max(y1)]

    def cover(self, x0, x1, y0, y1):
        """Grow the drawn area to include a rectangle."""
        self.covers.append((x0, x1, y0, y1))

    def _fold(self, width: float):
        """Break a drawing wider than ``width`` [unit] into rows, one below the other, at shaft
        springs that nothing else crosses, as text wraps; a line carries the shaft round."""
        x0, x1 = self.box[:2]
        if x1 - x0 <= width:
            return
        crossing = [c[:2] for c in self.covers] + list(self.span.values())
        crossing += [sorted((a[0], b[0])) for a, b in self.spring_ends.values()]
        crossing += [sorted((self.gear_at[m.driver][0], self.gear_at[m.driven][0]))
                     for m in self.dt.of_type(GearMesh) if m.name not in self.touching]
        free = sorted((f, y) for f, y in self.folds if not any(a < f - 1e-9 and b > f + 1e-9 for a, b in crossing))
        folds, start = [], x0
        while x1 - start > width:
            fits = [(f, y) for f, y in free if start < f <= start + width]
            later = [(f, y) for f, y in free if f > start]
            if not (fits or later):
                break
            folds.append(fits[-1] if fits else later[0])
            start = folds[-1][0]
        if not folds:
            return
        starts = [x0] + [f for f, _ in folds]

        def row(x0_, x1_=None):  # of a point, or of a segment by its middle
            middle = x0_ if x1_ is None else (x0_ + x1_) / 2
            return sum(f <= middle for f in starts[1:])

        rows = [[c for c in self.covers if row(*c[:2]) == r] for r in range(len(starts))]
        shift, bottom = [0.0], min(c[2] for c in rows[0])
        for covers in rows[1:]:
            shift.append(bottom - ROW_GAP - max(c[3] for c in covers))
            bottom = shift[-1] + min(c[2] for c in covers)

        def move(x, y, r):
            return x - starts[r] + x0, y + shift[r]

        for shaft, (a, b) in list(self.span.items()):
            r = row(a, b)
            self.span[shaft] = (move(a, 0, r)[0], move(b, 0, r)[0])
            self.label_x[shaft] = move(self.label_x[shaft], 0, r)[0]
            self.level[shaft] += shift[r]
        self.items = [(item, *move(x, y, row(x))) for item, x, y in self.items]
        for store in (self.gear_at, self.touching):
            store.update({k: move(*v, row(v[0])) for k, v in store.items()})
        for name, (a, b) in self.spring_ends.items():
            r = row(a[0], b[0])
            self.spring_ends[name] = (move(*a, r), move(*b, r))
        for name, place in self.stages.items():
            r = row(place.x)
            x, y = move(place.x, place.y, r)
            self.stages[name] = dataclasses.replace(place, x=x, y=y, right=place.right - place.x + x)
            for p in place.stage.planet_shafts:
                self.level[p] += shift[r]
        for r, (f, y) in enumerate(folds, start=1):
            end, y_end = move(f, y, r - 1)
            mid = shift[r - 1] + min(c[2] for c in rows[r - 1]) - ROW_GAP / 2
            y_start = y + shift[r]
            self.wraps.append([(end, y_end), (end + GAP, y_end), (end + GAP, mid), (x0 - GAP, mid),
                               (x0 - GAP, y_start), (x0, y_start)])
        self.covers = [(*(c[i] - starts[r] + x0 for i in (0, 1)), c[2] + shift[r], c[3] + shift[r])
                       for r, covers in enumerate(rows) for c in covers]
        self.cover(x0 - GAP, x0, *self.box[2:])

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
        # a planetary stage the shaft enters goes on along the line; then every spring hangs off it
        stage = next((st for st in self.dt.of_type(PlanetaryStage) if st.name not in self.stages
                      and shaft in [st.member_shaft(m) for m in st.free_members]), None)
        onward = None
        for s in self.dt.of_type(ShaftSpring):
            other = s.shaft_b if s.shaft_a == shaft else s.shaft_a if s.shaft_b == shaft else None
            if other is None or other in self.level:
                continue
            if onward is None and stage is None:  # the first goes on along the shaft, after everything else on it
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
        if stage is not None:
            place = self._stage(stage, shaft, y, cursor)
            self.span[shaft] = (start, place.attach(place.member_of[shaft]))
            other = next(stage.member_shaft(m) for m in stage.free_members if stage.member_shaft(m) != shaft)
            if other in self.level:  # reached meanwhile on another path: the stage closes a loop
                return place.right
            end = self._shaft(other, y, growth, place.right, self.ratio[other], None)
            self.span[other] = (place.attach(place.member_of[other]), self.span[other][1])
            return end
        self.span[shaft] = (start, line_end)
        if onward is None:
            return cursor
        s, other = onward
        w, h = text_size(LABELS[ShaftSpring](s))
        width = max(SPRING, w)
        self.folds.append((line_end, y))
        self.spring_ends[s.name] = ((line_end, y), (line_end + width, y))
        self.cover(line_end, line_end + width, y, y + MARK / 2 + PAD + h)
        # the shaft goes on from the spring; its elements start right of all that is drawn
        end = self._shaft(other, y, growth, max(cursor, line_end + width), ratio, None)
        self.span[other] = (line_end + width, self.span[other][1])
        return end

    def _stage(self, stage: PlanetaryStage, shaft: str, y: float, cursor: float) -> StagePlace:
        """Place a planetary stage that ``shaft`` enters after ``cursor``, with its gears on the axis
        ``y``; sets the speed ratios of its other shafts and returns the place."""
        member_of = {stage.member_shaft(m): m for m in stage.free_members}
        entering = member_of[shaft]
        side = {entering: -1, next(m for m in stage.free_members if m != entering): 1}
        # a fixed carrier sits inside the ring's bracket, on the side of the ring's shaft
        side.setdefault("carrier", side.get("ring"))
        labels = -side["carrier"]  # the labels stand on the side free of the planet axles
        planet = stage.planet.pitch_radius / self.unit
        carrier = stage.centre_distance / self.unit
        speeds = stage.speed_ratios()
        for coordinate, speed in speeds.items():
            self.ratio[coordinate] = self.ratio[shaft] * speed / speeds[shaft]
        for p in stage.planet_shafts:
            self.level[p], self.root[p] = y + carrier, self.current_root
        n = stage.planets
        texts = {"planet": self._planet_text(stage), "sun": f"sun-planet × {n}", "ring": f"ring-planet × {n}",
                 "stage": f"{stage.name}: {n} planet{'s' * (n != 1)}, {stage.fixed} fixed\n"
                          f"sun z {stage.sun.teeth}, planet z {stage.planet.teeth}, ring z {stage.ring.teeth}"}
        label_w = max(text_size(texts[k])[0] for k in ("planet", "sun", "ring"))
        reach = {"sun": 0.0, "carrier": PLANET_BAR / 2 + GAP}
        if "ring" in side:  # outside the labels, or outside the carrier on the carrier's side
            reach["ring"] = (reach["carrier"] + GAP if side["ring"] == side["carrier"]
                             else PLANET_BAR / 2 + 2 * PAD + label_w)
        extent = {s: max([BAR / 2 + 2 * GROUND, text_size(texts["stage"])[0] / 2]
                         + [reach[m] for m in reach if side.get(m) == s]
                         + [PLANET_BAR / 2 + PAD + label_w] * (s == labels)) + GAP / 2 for s in (-1, 1)}
        x = cursor + extent[-1]
        place = StagePlace(stage, x, y, carrier - planet, planet, carrier, side, reach, labels, texts, member_of,
                           x + extent[1])
        self.stages[stage.name] = place
        outer = carrier + planet + RIM + GROUND
        self.cover(cursor, place.right, y - outer, y + outer + PAD + text_size(texts["stage"])[1])
        return place

    def _planet_text(self, stage: PlanetaryStage) -> str:
        first, n = stage.planet_shafts[0], stage.planets
        text = f"{first}{f'-{n}' if n > 1 else ''}\nz {stage.planet.teeth}"
        if self.current_root != self.drive:
            return text
        ratio = self.ratio[first]
        text += f", speed × {ratio:.4g}"
        if self.op is not None:
            text += f"\n{self.op.speed_rpm * ratio:.4g} rpm"
        return text

    def _shaft_text(self, shaft: str) -> str:
        if self.current_root != self.drive:
            return f"{shaft}\nnot connected to {self.drive}"
        text = f"{shaft}\nspeed × {self.ratio[shaft]:.4g}"
        if self.op is not None:
            text += f"\n{self.op.speed_rpm * self.ratio[shaft]:.4g} rpm"
        return text

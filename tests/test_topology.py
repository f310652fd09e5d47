"""The topology plot draws every shaft, gear, mesh, spring, absorber, drive and load of any
drivetrain graph, with labels that do not overlap on the shipped models and the example."""

import runpy
from pathlib import Path

import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from pbmva_exudyn.drivetrain.description import components as c
from pbmva_exudyn.drivetrain.files.model_file import load_model
from pbmva_exudyn.drivetrain.description.settings import RPM, OperatingPoint
from pbmva_exudyn.drivetrain.results.topology import plot_topology
from pbmva_exudyn.gears.geometry import GearGeometry

ROOT = Path(__file__).parent.parent


def two_stage():
    """The drivetrain of examples/two_stage_gearbox.py and its operating point."""
    example = runpy.run_path(str(ROOT / "examples" / "two_stage_gearbox.py"))
    return example["two_stage_gearbox"](), OperatingPoint("motor", 1500 * RPM, "output", 800.0)


def shipped(name):
    model = load_model(name)
    return model.drivetrain, model.operating_point


CASES = {"wind_turbine": lambda: shipped("wind_turbine"),
         "reference_gear_pair": lambda: shipped("reference_gear_pair"), "two_stage": two_stage}


def gear(name, shaft, teeth, module=0.004):
    return c.Gear(name, shaft, GearGeometry(teeth=teeth, module=module, face_width=0.03))


def three_stage():
    """Three stages, a coupling, and two shafts joined to nothing else by a spring."""
    return c.Drivetrain("three_stage", (
        c.Inertia("motor", "s0", 0.5), c.ShaftSpring("coupling", "s0", "s1", 1e5),
        gear("a1", "s1", 20), gear("a2", "s2", 60), gear("b1", "s2", 18), gear("b2", "s3", 54),
        gear("c1", "s3", 17, 0.006), gear("c2", "s4", 68, 0.006), c.Inertia("hub", "s4", 20.0),
        c.GearMesh("m1", "a1", "a2", 0.1), c.GearMesh("m2", "b1", "b2", 0.1), c.GearMesh("m3", "c1", "c2", 0.1),
        c.LoadTorque("brake", "s4", 500.0), c.SpeedController("pi", "s0", c.SpeedProfile.constant(100.0)),
        c.Inertia("spare", "x", 1.0), c.Inertia("spare2", "y", 1.0), c.ShaftSpring("k_xy", "x", "y", 1e4)))


def four_square():
    """A back-to-back test rig: two gear pairs and two torsion bars in a loop."""
    return c.Drivetrain("four_square", (
        gear("t1", "A", 20), gear("t2", "B", 40), gear("s1", "C", 20), gear("s2", "D", 40),
        c.GearMesh("test", "t1", "t2", 0.1), c.GearMesh("slave", "s2", "s1", 0.1),
        c.ShaftSpring("bar_AC", "A", "C", 5e4), c.ShaftSpring("bar_BD", "B", "D", 5e4),
        c.SpeedSource("motor", "A", c.SpeedProfile.constant(100.0))))


def gids(fig, kind):
    """The ids ``kind:name`` of the artists of one kind in the drawing."""
    return [a.get_gid() for a in fig.axes[0].get_children() if (a.get_gid() or "").startswith(kind + ":")]


def texts(fig, kind):
    return {t.get_gid().split(":", 1)[1]: t.get_text() for t in fig.axes[0].texts if t.get_gid().startswith(kind)}


def legend(fig):
    return [t.get_text() for lg in [*fig.legends, fig.axes[0].get_legend()] if lg for t in lg.get_texts()]


def overlaps(fig):
    """Pairs of labels, or of a label and a gear or inertia, that overlap on the canvas."""
    canvas = FigureCanvasAgg(fig)
    canvas.draw()  # places the axes of equal aspect as saved
    renderer = canvas.get_renderer()
    ax = fig.axes[0]
    labels = [(t.get_gid(), t.get_window_extent(renderer)) for t in ax.texts]
    boxes = [(p.get_gid(), p.get_window_extent(renderer)) for p in ax.patches
             if p.get_gid().split(":")[0] in ("gear", "inertia")]
    found = [(a, b) for i, (a, box_a) in enumerate(labels) for b, box_b in labels[i + 1:] if box_a.overlaps(box_b)]
    return found + [(a, b) for a, box_a in labels for b, box_b in boxes if box_a.overlaps(box_b)]


@pytest.mark.parametrize("case", CASES)
def test_every_gear_shaft_mesh_and_spring_is_drawn_and_labelled(case, tmp_path):
    drivetrain, op = CASES[case]()
    fig = plot_topology(drivetrain, path=tmp_path / "topology.png", operating_point=op)
    gear_labels = texts(fig, "gear_label")
    assert gear_labels == {g.name: f"{g.name}\nz {g.geometry.teeth}" for g in drivetrain.of_type(c.Gear)}
    shaft_labels = texts(fig, "shaft_label")
    assert sorted(shaft_labels) == sorted(drivetrain.shafts)
    assert all(text.startswith(shaft + "\n") for shaft, text in shaft_labels.items())
    assert len(gids(fig, "mesh")) == len(drivetrain.of_type(c.GearMesh))
    springs = drivetrain.of_type(c.ShaftSpring)
    assert sorted(gids(fig, "shaft_spring")) == sorted(f"shaft_spring:{s.name}" for s in springs)
    assert {"drive:" + op.drive_shaft, "load:" + op.load_shaft} <= set(gids(fig, "drive") + gids(fig, "load"))
    assert (tmp_path / "topology.png").stat().st_size > 10_000


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("with_operating_point", [True, False])
def test_labels_do_not_overlap(case, with_operating_point):
    drivetrain, op = CASES[case]()
    fig = plot_topology(drivetrain, operating_point=op if with_operating_point else None)
    assert overlaps(fig) == []


def test_the_example_coupling_is_a_spring_and_no_shaft_is_loose():
    drivetrain, op = two_stage()
    fig = plot_topology(drivetrain, operating_point=op)
    assert gids(fig, "shaft_spring") == ["shaft_spring:coupling"]
    assert "shaft spring" in legend(fig)
    assert "not connected" not in fig.axes[0].get_title()


@pytest.mark.parametrize("case", CASES)
def test_shaft_labels_give_the_speed_ratios_of_the_drivetrain(case):
    drivetrain, op = CASES[case]()
    shaft_labels = texts(plot_topology(drivetrain, operating_point=op), "shaft_label")
    for shaft, ratio in drivetrain.speed_ratios(op.drive_shaft).items():
        assert f"speed × {ratio:.4g}\n{op.speed_rpm * ratio:.4g} rpm" in shaft_labels[shaft]


def test_an_added_magnetic_spring_appears_on_its_shaft_and_in_the_legend():
    drivetrain, op = shipped("wind_turbine")
    before = legend(plot_topology(drivetrain, operating_point=op))
    spring = c.MagneticSpring("n25", "fast", amplitude=1218.0, pole_pairs=25, phase=-1.021)
    fig = plot_topology(drivetrain.replace(add=(spring,)), operating_point=op)
    assert "magnetic spring (PBMVA)" in legend(fig) and "magnetic spring (PBMVA)" not in before
    assert gids(fig, "magnetic_spring") == ["magnetic_spring:n25", "magnetic_spring:n25:label"]
    assert overlaps(fig) == []


def test_every_absorber_kind_has_its_own_symbol():
    drivetrain, op = shipped("wind_turbine")
    fig = plot_topology(drivetrain.replace(add=(
        c.MagneticSpring("n25", "fast", 1218.0, 25, -1.021),
        c.TunedMassDamper("tmd", "fast", 0.9378, 4.6e6, 990.0),
        c.ActiveRippleCancellation("active", "fast", (25, 50), (300.0, 200.0), (0.5, 1.0), 60.0))),
        operating_point=op)
    markers = {a.get_gid(): a.get_marker() for a in fig.axes[0].lines if a.get_gid() in
               ("magnetic_spring:n25", "tmd:tmd", "active:active")}
    assert len(set(markers.values())) == 3
    assert {"magnetic spring (PBMVA)", "tuned mass damper", "active ripple cancellation"} <= set(legend(fig))
    assert overlaps(fig) == []


def test_more_stages_and_disconnected_shafts_are_drawn_and_named_in_the_title(tmp_path):
    drivetrain = three_stage()
    fig = plot_topology(drivetrain, path=tmp_path / "three.svg")
    assert (tmp_path / "three.svg").read_text().lstrip().startswith("<?xml")
    assert sorted(texts(fig, "shaft_label")) == sorted(drivetrain.shafts)
    assert len(gids(fig, "mesh")) == 3 and len(gids(fig, "shaft_spring")) == 2
    title = fig.axes[0].get_title()
    assert "drive shaft s0" in title and "2 shafts not connected to s0: x, y" in title
    assert texts(fig, "shaft_label")["x"] == "x\nnot connected to s0"
    assert overlaps(fig) == []


def test_a_loop_of_meshes_and_springs_draws_each_once():
    drivetrain = four_square()
    fig = plot_topology(drivetrain)
    assert sorted(gids(fig, "mesh")) == ["mesh:slave", "mesh:test"]
    assert sorted(gids(fig, "shaft_spring")) == ["shaft_spring:bar_AC", "shaft_spring:bar_BD"]
    assert texts(fig, "shaft_label")["C"] == "C\nspeed × 1"


def test_draws_into_given_axes_and_without_gears():
    fig = Figure(figsize=(6, 3))
    ax = fig.subplots()
    springs = c.Drivetrain("springs", (c.Inertia("j0", "a", 1.0), c.Inertia("j1", "b", 1.0),
                                       c.Inertia("j2", "c", 1.0), c.ShaftSpring("kab", "a", "b", 1e4),
                                       c.ShaftSpring("kac", "a", "c", 1e4)))
    assert plot_topology(springs, ax=ax) is fig
    assert "reference shaft a" in ax.get_title() and "shaft spring" in legend(fig)
    assert sorted(gids(fig, "shaft_spring")) == ["shaft_spring:kab", "shaft_spring:kac"]


def test_bad_path_and_operating_point_are_refused():
    drivetrain, op = shipped("wind_turbine")
    with pytest.raises(ValueError, match="must end in .png or .svg"):
        plot_topology(drivetrain, path="topology.pdf")
    with pytest.raises(ValueError, match="load shaft 'rotor' is not a shaft"):
        plot_topology(drivetrain, operating_point=OperatingPoint("fast", 100.0, "rotor", 1.0))


def ring_fixed_stage(**changes):
    """A planetary stage on its own between two shafts, ring fixed, sun in, carrier out (after
    the module example of drivetrain.description.planetary)."""
    from pbmva_exudyn.drivetrain.description.planetary import PlanetaryStage

    g = lambda z: GearGeometry(z, 0.01, 0.1)  # noqa: E731
    fields = dict(planets=3, fixed="ring", driving="sun", sun_shaft="sun", carrier_shaft="carrier",
                  carrier_inertia=10.0, ring_inertia=2.0)
    fields.update(changes)
    stage = PlanetaryStage("stage", g(21), g(18), g(57), **fields)
    return c.Drivetrain("planetary", (c.Inertia("motor", stage.sun_shaft or "ring", 1.0), stage)), stage


def test_nrel_draws_both_planetary_stages_and_one_connected_graph(tmp_path):
    from pbmva_exudyn.drivetrain.results.topology_layout import MAX_WIDTH

    drivetrain, op = shipped("nrel_5mw_gearbox")
    fig = plot_topology(drivetrain, path=tmp_path / "nrel.png", operating_point=op)
    title = fig.axes[0].get_title()
    assert title == "nrel_5mw_gearbox: 14 shafts, 13 meshes (2 planetary stages), drive shaft generator"
    for stage in ("stage1", "stage2"):
        assert {f"gear:{stage}.sun", f"planet:{stage}", f"planet:{stage}:below", f"ring:{stage}",
                f"carrier:{stage}", f"fixed:{stage}.ring"} <= set(a.get_gid() for a in fig.axes[0].get_children())
        assert len(gids(fig, "stage_mesh")) == 4
    # every shaft but the planets has its line and label; the planets one label per stage
    assert sorted(texts(fig, "shaft_label")) == sorted(s for s in drivetrain.shafts if ".planet" not in s)
    planet_labels = texts(fig, "planet_label")
    assert planet_labels["stage1"].startswith("stage1.planet1-3\nz 17, speed × -0.02381\n")
    assert overlaps(fig) == []
    # readable at the default size: folded into rows at full label size, not shrunk to one long line
    assert fig.get_figwidth() <= MAX_WIDTH and len(gids(fig, "wrap")) == 2
    assert {t.get_fontsize() for t in fig.axes[0].texts} == {8.0}


def test_a_stage_is_drawn_in_section_with_touching_pitch_circles():
    drivetrain, stage = ring_fixed_stage()
    fig = plot_topology(drivetrain)
    patches = {p.get_gid(): p for p in fig.axes[0].patches}
    sun, planet, ring = (patches[k] for k in ("gear:stage.sun", "planet:stage", "ring:stage"))
    scale = sun.get_height() / (2 * (stage.centre_distance - stage.planet.pitch_radius))
    # the planet touches the sun at its top and the ring at the planet's top
    assert planet.get_y() == pytest.approx(sun.get_y() + sun.get_height())
    assert ring.get_y() == pytest.approx(planet.get_y() + planet.get_height())
    assert planet.get_height() == pytest.approx(2 * stage.planet.pitch_radius * scale)
    assert "planetary: 5 shafts, 6 meshes (1 planetary stage), reference shaft sun" == fig.axes[0].get_title()
    assert texts(fig, "shaft_label")["carrier"] == f"carrier\nspeed × {1 / (1 + 57 / 21):.4g}"
    assert overlaps(fig) == []


@pytest.mark.parametrize("fixed, driving, shafts", [("carrier", "sun", {"sun_shaft": "sun", "ring_shaft": "ring",
                                                                       "carrier_shaft": None}),
                                                    ("sun", "ring", {"sun_shaft": None, "ring_shaft": "ring",
                                                                     "carrier_shaft": "carrier"})])
def test_any_member_may_be_the_fixed_one(fixed, driving, shafts):
    drivetrain, stage = ring_fixed_stage(fixed=fixed, driving=driving, **shafts)
    fig = plot_topology(drivetrain)
    assert gids(fig, "fixed") == [f"fixed:stage.{fixed}"]
    assert gids(fig, "ring_bracket") == ["ring_bracket:stage"]
    assert "not connected" not in fig.axes[0].get_title() and overlaps(fig) == []


def test_the_graph_lists_every_planet_mesh_and_the_components():
    from pbmva_exudyn.drivetrain.results.topology import topology_graph

    drivetrain, op = shipped("nrel_5mw_gearbox")
    graph = topology_graph(drivetrain, op)
    assert len(graph["meshes"]) == 13 and len({m["name"] for m in graph["meshes"]}) == 13
    assert sum(m["kind"] == "sun" for m in graph["meshes"]) == 6
    assert graph["connected_components"] == [drivetrain.shafts]
    assert graph["speed_ratios"]["rotor"] == pytest.approx(1 / 96.354, rel=1e-4)
    # the drawing's walk and the graph agree on what is loose
    loose = topology_graph(three_stage())
    assert loose["connected_components"] == [["s0", "s1", "s2", "s3", "s4"], ["x", "y"]]
    assert loose["speed_ratios"] is None


def test_draw_json_from_the_command_line(tmp_path):
    import json

    from pbmva_exudyn.cli import main

    out = tmp_path / "graph.json"
    assert main(["draw", "nrel_5mw_gearbox", "--json", str(out)]) == 0
    graph = json.loads(out.read_text())
    assert len(graph["meshes"]) == 13 and len(graph["connected_components"]) == 1
    assert not list(tmp_path.glob("*.png"))
    assert main(["draw", "nrel_5mw_gearbox"]) == 2

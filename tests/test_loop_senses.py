"""Loops of meshes must close in sign as well as in size: the product of the signed speed ratios round
every loop is 1. An external mesh reverses the sense of rotation, a shaft spring keeps it, and a
planetary stage's members turn as Willis' equation says (a star stage's ring against its sun). Three
external gears in a triangle have ratios that agree in size and cannot turn; four in a ring can.
Which element of a loop is reported is the one the graph search meets last: any of the loop's."""

import math
import re
import sys
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pbmva_exudyn.drivetrain.description import components as c
from pbmva_exudyn.drivetrain.description.planetary import PlanetaryStage
from pbmva_exudyn.drivetrain.files.model_file import load_model, shipped_models
from pbmva_exudyn.gears.geometry import GearGeometry

ROOT = Path(__file__).parent.parent
MODULE = 0.004
SENSES = "closes a loop of meshes and shaft springs whose senses of rotation disagree"


def gear(name, shaft, teeth, module=MODULE):
    return c.Gear(name, shaft, GearGeometry(teeth=teeth, module=module, face_width=0.03))


def mesh(name, driver, driven):
    return c.GearMesh(name, driver, driven, 0.1)


def ring_of_gears(teeth):
    """Gear k on shaft k meshes gear k + 1, the last one the first: a closed ring of external meshes."""
    n = len(teeth)
    gears = tuple(gear(f"g{k}", f"s{k}", z) for k, z in enumerate(teeth))
    return c.Drivetrain("ring", gears + tuple(mesh(f"m{k}", f"g{k}", f"g{(k + 1) % n}") for k in range(n)))


def test_three_external_gears_in_a_triangle_are_refused_at_the_mesh_that_closes_the_loop():
    with pytest.raises(c.DrivetrainError) as err:
        ring_of_gears([30, 30, 30])
    # the sizes agree (ratio 1 every way round): only the senses can tell
    assert isinstance(err.value.element, c.GearMesh) and err.value.field == "driven"
    assert SENSES in str(err.value) and "the product of the signed speed ratios round the loop is -1" in str(err.value)


def test_four_external_gears_in_a_ring_turn():
    dt = ring_of_gears([30, 20, 45, 25])
    # every ratio is the first gear's teeth over this one's, whichever way round it is counted
    ratios = dt.speed_ratios("s0")
    assert [ratios[f"s{k}"] for k in range(4)] == pytest.approx([1.0, 30 / 20, 30 / 45, 30 / 25], rel=1e-12)


def _idler_and(closing):
    """Shaft A to shaft C through an idler (two external meshes, 30 -> 20 -> 30 teeth: C turns as A), the
    loop closed by ``closing``."""
    return c.Drivetrain("idler", (gear("a1", "A", 30), gear("i", "I", 20), gear("c1", "C", 30),
                                  mesh("a1_i", "a1", "i"), mesh("i_c1", "i", "c1"), *closing))


def test_a_loop_through_an_idler_closes_on_a_spring_and_not_on_a_direct_pair():
    # the idler path keeps the sense, as does a torsion bar from A to C: consistent in size and sign
    rig = _idler_and([c.ShaftSpring("bar", "A", "C", 5e4)])
    assert rig.speed_ratios("A") == pytest.approx({"A": 1.0, "I": 1.5, "C": 1.0}, rel=1e-12)
    # a direct pair of the same ratio reverses it: C would turn both ways at once
    with pytest.raises(c.DrivetrainError, match=SENSES):
        _idler_and([gear("a2", "A", 40), gear("c2", "C", 40), mesh("a2_c2", "a2", "c2")])
    # two pairs of one ratio between the same two shafts share the load (one external mesh each way)
    two_paths = c.Drivetrain("two", (gear("p1", "X", 20), gear("w1", "Y", 40), gear("p2", "X", 25),
                                     gear("w2", "Y", 50), mesh("m1", "p1", "w1"), mesh("m2", "p2", "w2")))
    assert two_paths.speed_ratios("X")["Y"] == pytest.approx(0.5, rel=1e-12)


@settings(max_examples=60, deadline=None, database=None)
@given(st.lists(st.integers(12, 80), min_size=3, max_size=7))
def test_a_ring_of_external_gears_turns_exactly_when_it_has_an_even_number_of_them(teeth):
    if len(teeth) % 2:
        with pytest.raises(c.DrivetrainError, match=SENSES):
            ring_of_gears(teeth)
    else:
        ratios = ring_of_gears(teeth).speed_ratios("s0")
        assert all(math.isclose(ratios[f"s{k}"], teeth[0] / z, rel_tol=1e-12) for k, z in enumerate(teeth))


@settings(max_examples=60, deadline=None, database=None)
@given(st.lists(st.integers(12, 80), min_size=0, max_size=3), st.lists(st.integers(12, 80), min_size=0, max_size=3),
       st.integers(15, 60))
def test_two_paths_of_idlers_agree_when_their_mesh_counts_have_one_parity(first, second, end):
    # A carries gear a_k and C gear c_k of the same teeth per path, so the sizes always agree
    elements = []
    for p, idlers in enumerate((first, second)):
        names = [f"a{p}", *(f"i{p}{k}" for k in range(len(idlers))), f"c{p}"]
        shafts = ["A", *(f"I{p}{k}" for k in range(len(idlers))), "C"]
        elements += [gear(n, s, z) for n, s, z in zip(names, shafts, [end, *idlers, end])]
        elements += [mesh(f"{x}_{y}", x, y) for x, y in zip(names, names[1:])]
    if (len(first) - len(second)) % 2:
        with pytest.raises(c.DrivetrainError, match=SENSES):
            c.Drivetrain("paths", tuple(elements))
    else:
        assert c.Drivetrain("paths", tuple(elements)).speed_ratios("A")["C"] == pytest.approx(1.0, rel=1e-12)


def _stage(fixed, **shafts):
    g = lambda z: GearGeometry(teeth=z, module=0.01, face_width=0.1)  # noqa: E731
    return PlanetaryStage("stage", g(21), g(18), g(57), planets=3, fixed=fixed, driving="sun", carrier_inertia=10.0,
                          ring_inertia=5.0, **shafts)


def test_a_planetary_stage_counts_with_its_own_kinematics():
    # ring fixed: the carrier turns with the sun at 21 / 78 of its speed; an external pair of that ratio
    # (14 -> 52 teeth) from the sun's shaft to the carrier's closes only through an idler
    planetary = _stage("ring", sun_shaft="sun", carrier_shaft="carrier")
    assert planetary.speed_ratios()["sun"] == pytest.approx(78 / 21, rel=1e-15)
    idler = (gear("s1", "sun", 14), gear("i", "idler", 30), gear("k1", "carrier", 52),
             mesh("s1_i", "s1", "i"), mesh("i_k1", "i", "k1"))
    dt = c.Drivetrain("planetary_and_idler", (planetary, *idler))
    assert dt.speed_ratios("sun")["carrier"] == pytest.approx(21 / 78, rel=1e-12)
    with pytest.raises(c.DrivetrainError, match=SENSES):
        c.Drivetrain("planetary_and_pair", (planetary, gear("s1", "sun", 14), gear("k1", "carrier", 52),
                                            mesh("s1_k1", "s1", "k1")))
    # carrier fixed (a star stage): the ring turns against the sun at 21 / 57 of its speed. Through an idler
    # a pair of 21 and 57 teeth turns them the same way: they cannot turn
    star = _stage("carrier", sun_shaft="sun", ring_shaft="ring")
    assert star.speed_ratios()["ring"] / star.speed_ratios()["sun"] == pytest.approx(-21 / 57, rel=1e-15)
    with pytest.raises(c.DrivetrainError, match=SENSES):
        c.Drivetrain("star_and_idler", (star, gear("s1", "sun", 21), gear("i", "idler", 30), gear("r1", "ring", 57),
                                        mesh("s1_i", "s1", "i"), mesh("i_r1", "i", "r1")))
    # one pair turns them as the stage does, a real mechanism; but the mesh law takes the ring's angle against
    # the sun's while the stage takes it in the sun's sense, so this model would lock it: refused, saying so
    with pytest.raises(c.DrivetrainError, match="closes a loop that turns, but not in this model: shaft 'ring' "
                                                r"turns at -0\.368421 times the speed of 'sun' either way round"):
        c.Drivetrain("star_and_pair", (star, gear("s1", "sun", 21), gear("r1", "ring", 57), mesh("s1_r1", "s1", "r1")))


TRIANGLE = """
[model]
name = "triangle"

[[gear]]
name = "a"
shaft = "A"
teeth = 30
module_m = 0.003
face_width_m = 0.020

[[gear]]
name = "b"
shaft = "B"
teeth = 30
module_m = 0.003
face_width_m = 0.020

[[gear]]
name = "c"
shaft = "C"
teeth = 30
module_m = 0.003
face_width_m = 0.020

[[mesh]]
name = "ab"
driver = "a"
driven = "b"
damping_ratio = 0.08

[[mesh]]
name = "bc"
driver = "b"
driven = "c"
damping_ratio = 0.08

[[mesh]]
name = "ca"
driver = "c"
driven = "a"
damping_ratio = 0.08

[operating_point]
drive_shaft = "A"
speed_rpm = 1000.0
load_shaft = "C"
load_torque_Nm = 100.0
"""


@pytest.mark.parametrize("command", ["stiffness", "simulate"])
def test_the_triangle_model_file_is_refused_in_one_line_naming_a_mesh_of_it(tmp_path, capsys, command):
    from pbmva_exudyn.cli import main

    path = tmp_path / "triangle.toml"
    path.write_text(TRIANGLE)
    assert main(["-q", command, str(path)]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in lines[0]
    assert re.match(rf"pbmva: error: {re.escape(str(path))}: mesh\[[0-2]\]\.driven = '[abc]': {SENSES}", lines[0])


def test_every_shipped_model_and_example_drivetrain_still_loads():
    for name in shipped_models():
        model = load_model(name)
        assert model.drivetrain.speed_ratios(model.operating_point.drive_shaft)
    sys.path.insert(0, str(ROOT / "examples"))
    try:
        import design_own_gearbox
        import two_stage_gearbox
    finally:
        sys.path.remove(str(ROOT / "examples"))
    ratios = two_stage_gearbox.two_stage_gearbox().speed_ratios("motor")
    assert ratios["output"] == pytest.approx(21 / 63 * 19 / 76, rel=1e-12)
    helical = design_own_gearbox.helical_stage()
    assert 0 < helical.speed_ratios(helical.shafts[0])[helical.shafts[-1]] < 1
    nrel = load_model("nrel_5mw_gearbox")
    generator, rotor = nrel.operating_point.drive_shaft, nrel.operating_point.load_shaft
    # the total ratio of the reference gearbox: (1 + 56/19)(1 + 93/18)(95/24)
    assert 1 / nrel.drivetrain.speed_ratios(generator)[rotor] == pytest.approx((1 + 56 / 19) * (1 + 93 / 18) * 95 / 24,
                                                                                rel=1e-12)

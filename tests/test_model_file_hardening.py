"""Bad input refused in one line: numbers outside their physical ranges, non-finite numbers,
deep nesting, files that are not UTF-8, gear pairs that do not fit, drivetrain graphs that
lock or do not close, repeated orders, and absorber JSON files of the wrong shape. Every case
names the file, the key and the value, from Python and through the CLI (exit status 2)."""

import json
import math
import pickle
import re
import subprocess
import sys

import pytest

from pbmva_exudyn.absorbers.designs import AbsorberFileError, absorber_from_dict, read_absorber
from pbmva_exudyn.cli import main
from pbmva_exudyn.drivetrain.description import components as c
from pbmva_exudyn.drivetrain.files.model_file import MAX_FILE_BYTES, MISSING, ModelFileError, parse_model
from pbmva_exudyn.gears import geometry, iso6336
from pbmva_exudyn.gears.geometry import GearGeometry
from test_model_file import MODELS, WIND, _edit, assert_refused

REFERENCE = (MODELS / "reference_gear_pair.toml").read_text()


def _gear_pair(pinion, wheel, text=REFERENCE):
    """The reference pair with extra lines in the pinion's and the wheel's tables."""
    text = text.replace('shaft = "input"\n', f'shaft = "input"\n{pinion}\n', 1)
    return text.replace('shaft = "output"\n', f'shaft = "output"\n{wheel}\n', 1)


SECOND_STAGE = """
[[gear]]
name = "pinion2"
shaft = "fast"
teeth = {teeth}
module_m = 0.008
face_width_m = 0.020

[[gear]]
name = "wheel2"
shaft = "slow"
teeth = 120
module_m = 0.008
face_width_m = 0.020

[[mesh]]
name = "stage2"
driver = "pinion2"
driven = "wheel2"
damping_ratio = 0.1
"""


def _appended(table):
    return lambda: WIND + table


CASES = [
    # (text, key and value the message starts with, words of the problem)
    # 1. numbers finite and in a physical range
    (lambda: _edit(r"^module_m = 0.008$", "module_m = 1e300"), "gear[0].module_m = 1e+300", "in [0.0001, 0.1]"),
    (lambda: _edit(r"^face_width_m = 0.020$", "face_width_m = 1e300"), "gear[0].face_width_m = 1e+300",
     "in [0.001, 2]"),
    (lambda: _edit(r"^face_width_m = 0.020$", "face_width_m = 1e-300"), "gear[0].face_width_m = 1e-300",
     "in [0.001, 2]"),
    (lambda: _edit(r"^teeth = 25$", "teeth = 1000000000000000000"), "gear[0].teeth = 1000000000000000000",
     "in [5, 1000]"),
    (lambda: _edit(r"^teeth = 25$", "teeth = 0x" + "f" * 4000), "gear[0].teeth = <int too large to show>",
     "in [5, 1000]"),
    (lambda: _edit(r"^density_kg_m3 = 7700.0$", "density_kg_m3 = 1e6"), "gear[0].density_kg_m3 = 1000000.0",
     "in [1000, 20000]"),
    (lambda: _edit(r"^inertia_kg_m2 = 1.0$", "inertia_kg_m2 = 1e12"), "inertia[0].inertia_kg_m2 = 1000000000000.0",
     "in [1e-09, 1e+09]"),
    (lambda: _edit(r"^bandwidth_Hz = 5.0$", "bandwidth_Hz = 1e300"), "controller.bandwidth_Hz = 1e+300",
     "in [0.001, 10000]"),
    (lambda: _edit(r"^speed_rpm = 1000.0$", "speed_rpm = 1e300"), "operating_point.speed_rpm = 1e+300",
     "in [0.1, 100000]"),
    (lambda: _edit(r"^end_speed_rpm = 1250.0$", "end_speed_rpm = 1e300"), "runup.end_speed_rpm = 1e+300",
     "in [0.1, 100000]"),
    (lambda: _edit(r"^ramp_time_s = 4.0$", "ramp_time_s = 1e300"), "runup.ramp_time_s = 1e+300", "in [0.001, 100000]"),
    (lambda: _edit(r"^end_speed_rpm = 1250.0$", "start_speed_rpm = 1250.0\nend_speed_rpm = 1250.0"),
     "runup.start_speed_rpm = 1250.0", "must lie below end_speed_rpm (1250)"),
    (lambda: _edit(r"^load_torque_Nm = 15000.0$", "load_torque_Nm = 1" + "0" * 400),
     "operating_point.load_torque_Nm = 1000", "must be finite"),
    (lambda: _edit(r"^load_torque_Nm = 15000.0$", "load_torque_Nm = 1e10"),
     "operating_point.load_torque_Nm = 10000000000.0", "in [0, 1e+09]"),
    (lambda: _edit(r"^stiffness_Nm_per_rad = 4.638e6$", "stiffness_Nm_per_rad = 1e20"),
     "tmd.variants.paper.stiffness_Nm_per_rad = 1e+20", "in [0.001, 1e+13]"),
    (lambda: _edit(r"^damping_ratio = 0.707$", "damping_ratio = 1e3"), "mesh[0].damping_ratio = 1000.0", "in [0, 10]"),
    (lambda: _edit(r"^module_m = 0.008$", "module_m = inf"), "gear[0].module_m = inf", "must be finite"),
    (lambda: _edit(r"^module_m = 0.008$", "module_m = -inf"), "gear[0].module_m = -inf", "must be finite"),
    (lambda: _edit(r"^speed_rpm = 1000.0$", "speed_rpm = nan"), "operating_point.speed_rpm = nan", "must be finite"),
    # 2. nesting, encoding, the gear pair
    (lambda: WIND.replace("[model]\n", "[model]\nx = " + "[" * 5000 + "]" * 5000 + "\n"), "(file)",
     "nested too deeply"),
    (lambda: _edit(r"^description = .*$", "description = [[[[[[[[1]]]]]]]]"), "model.description = [[[[...]]]]",
     "type str"),
    (lambda: WIND.replace("[model]\n", '[model]\n"line\\nbreak" = "x"\n'), 'model."line\\nbreak" = \'x\'',
     "unknown key"),
    (lambda: _edit(r'^load_shaft = "slow"$', f'load_shaft = "{"s" * 10_000}"'),
     "operating_point.load_shaft = 'sssssssssssssssssssssssssss...ssssssssssssssssssssssssssss': ", "not a shaft"),
    (lambda: _edit(r"^pressure_angle_deg = 20.0$", "pressure_angle_deg = 25.0"),
     "gear[1].pressure_angle_deg = 20.0", "differs from the 25.0 of gear[0] 'pinion', its mate in mesh[0]"),
    (lambda: _edit(r"^module_m = 0.008$", "module_m = 0.009"), "gear[1].module_m = 0.008",
     "differs from the 0.009 of gear[0] 'pinion'"),
    (lambda: _gear_pair("profile_shift = 1.5", "profile_shift = 1.0"), "gear[1].profile_shift = 1.0",
     "with the 1.5 of gear[0] 'pinion', its mate in mesh[0], sums to 2.5, outside [-0.5, 2.0] where ISO 6336-1"),
    (lambda: _gear_pair("profile_shift = -0.75", ""), "gear[0].profile_shift = -0.75",
     "with the 0.0 of gear[1] 'wheel', its mate in mesh[0], sums to -0.75"),
    # 5/5 teeth at 10 deg: inv(alpha_wt) = inv(10 deg) - 0.5 tan(10 deg) / 5 < 0, where the root
    # finder used to say "f(a) and f(b) must have different signs"
    (lambda: _gear_pair("profile_shift = -0.25", "profile_shift = -0.25",
                        REFERENCE.replace("teeth = 50", "teeth = 5").replace("pressure_angle_deg = 20.0",
                                                                             "pressure_angle_deg = 10.0")),
     "gear[1].profile_shift = -0.25", "leave no working pressure angle"),
    (lambda: _gear_pair("profile_shift = -1.0\naddendum_coefficient = 0.5", "profile_shift = 1.0",
                        REFERENCE.replace("teeth = 50", "teeth = 5", 1)), "gear[0].profile_shift = -1.0",
     "inside the base circle"),
    # 3. the drivetrain graph
    (lambda: _edit(r'^shaft = "slow"$', 'shaft = "fast"'), "mesh[0].driven = 'wheel'",
     "sits on the driver's shaft 'fast'"),
    (lambda: _edit(r'^driven = "wheel"$', 'driven = "pinion"'), "mesh[0].driven = 'pinion'",
     "cannot mesh with itself"),
    (_appended('[[mesh]]\nname = "again"\ndriver = "wheel"\ndriven = "pinion"\ndamping_ratio = 0.1\n'),
     "mesh[1].driven = 'pinion'", "a second mesh of these two gears (the first is 'stage')"),
    (_appended('[[mesh]]\nname = "again"\ndriver = "pinion"\ndriven = "wheel"\ndamping_ratio = 0.1\n'),
     "mesh[1].driven = 'wheel'", "a second mesh of these two gears"),
    (_appended(SECOND_STAGE.format(teeth=30)), "mesh[1].driven = 'wheel2'",
     "speed ratios disagree: shaft 'slow' turns at 0.208333 times the speed of 'fast' one way round and at 0.25"),
    (_appended('[[shaft_spring]]\nname = "bar"\nshaft_a = "fast"\nshaft_b = "slow"\nstiffness_Nm_per_rad = 1e5\n'),
     "shaft_spring[0].shaft_b = 'slow'", "speed ratios disagree"),
    (_appended('[[shaft_spring]]\nname = "bar"\nshaft_a = "fast"\nshaft_b = "fast"\nstiffness_Nm_per_rad = 1e5\n'),
     "shaft_spring[0].shaft_b = 'fast'", "not a shaft to itself"),
    (_appended('[[inertia]]\nname = "spare"\nshaft = "loose"\ninertia_kg_m2 = 1.0\n'),
     "operating_point.drive_shaft = 'fast'", "shafts ['loose'] are not connected to 'fast'"),
    (lambda: WIND.replace('name = "rotor_side"', 'name = "pinion"'), "inertia[1].name = 'pinion'", "used twice"),
    # 4. integer lists
    (lambda: _edit(r"^orders = \[25, 50, 75\]$", "orders = [25, 25]"), "absorber.orders = [25, 25]",
     "lists order 25 twice"),
    (lambda: _edit(r"^orders = \[25, 50, 75\]$", "orders = [true, 50]"), "absorber.orders = [True, 50]",
     "integers in [1, 1000]"),
    (lambda: _edit(r"^orders = \[25, 50, 75\]$", "orders = [25.0]"), "absorber.orders = [25.0]", "integers"),
    (lambda: _edit(r"^orders = \[25, 50, 75\]$", "orders = []"), "absorber.orders = []", "non-empty"),
    (lambda: _edit(r"^orders = \[25, 50, 75\]$", "orders = [25, 5000]"), "absorber.orders = [25, 5000]",
     "integers in [1, 1000]"),
]


@pytest.mark.parametrize("make, key, problem", CASES, ids=[re.sub(r"\s+", " ", k)[:60] for _, k, _ in CASES])
def test_bad_value_is_refused_in_one_line_naming_file_key_and_value(tmp_path, capsys, make, key, problem):
    path = tmp_path / "bad.toml"
    path.write_text(make())
    assert_refused(path, capsys, key, problem)


def test_parallel_meshes_of_one_ratio_are_accepted():
    # a second pair of the first pair's ratio shares the load: no lock
    two_paths = parse_model(WIND + SECOND_STAGE.format(teeth=25), "two_paths.toml")
    assert two_paths.drivetrain.speed_ratios("fast")["slow"] == pytest.approx(25 / 120)


def test_file_that_is_not_utf8_is_named(tmp_path, capsys):
    path = tmp_path / "latin1.toml"
    path.write_bytes(("# caf\xe9\n" + WIND).encode("latin-1"))
    assert_refused(path, capsys, "(file)", "is not UTF-8 text: byte 0xe9 on line 1")


def test_oversized_file_is_refused_without_reading_it_all(tmp_path, capsys):
    path = tmp_path / "huge.toml"
    path.write_text(WIND + "#" * MAX_FILE_BYTES)
    assert_refused(path, capsys, "(file)", f"larger than {MAX_FILE_BYTES} bytes")


def test_drivetrain_graph_errors_name_element_and_field():
    gear = lambda name, shaft, z: c.Gear(name, shaft, GearGeometry(teeth=z, module=0.004, face_width=0.03))  # noqa: E731
    parts = (gear("a", "s1", 20), gear("b", "s2", 40), gear("c", "s1", 30), gear("d", "s2", 40))
    with pytest.raises(c.DrivetrainError) as err:
        c.Drivetrain("lock", parts + (c.GearMesh("ab", "a", "b", 0.1), c.GearMesh("cd", "c", "d", 0.1)))
    assert (err.value.index, err.value.field, err.value.value) == (5, "driven", "d")
    assert str(err.value).startswith("GearMesh 'cd': driven = 'd': closes a loop")
    with pytest.raises(c.DrivetrainError, match="ShaftSpring 'k': shaft_b = 's1': .*itself"):
        c.Drivetrain("self", parts[:1] + (c.ShaftSpring("k", "s1", "s1", 1e4),))
    # the back-to-back rig of two pairs of one ratio and two torsion bars closes consistently
    rig = c.Drivetrain("rig", (gear("t1", "A", 20), gear("t2", "B", 40), gear("s1", "C", 20), gear("s2", "D", 40),
                               c.GearMesh("test", "t1", "t2", 0.1), c.GearMesh("slave", "s2", "s1", 0.1),
                               c.ShaftSpring("ac", "A", "C", 5e4), c.ShaftSpring("bd", "B", "D", 5e4)))
    assert rig.speed_ratios("A")["D"] == pytest.approx(0.5)


def test_geometry_messages_name_the_problem_not_the_root_finder():
    g = GearGeometry(teeth=50, module=3e-3, face_width=20e-3)
    with pytest.raises(ValueError, match=r"pressure_angle differs \(25 deg vs 20 deg\)"):
        geometry.contact_ratio(GearGeometry(teeth=50, module=3e-3, face_width=20e-3,
                                            pressure_angle=math.radians(25)), g)
    huge = GearGeometry(teeth=50, module=3e-3, face_width=20e-3, profile_shift=1e12)
    with pytest.raises(ValueError, match="leave no working pressure angle"):
        geometry.working_pressure_angle(huge, g)
    with pytest.raises(ValueError, match="module must be finite, got inf"):
        GearGeometry(teeth=50, module=math.inf, face_width=20e-3)
    with pytest.raises(ValueError, match=r"pressure_angle must be in \(0, 90\) degrees, got 95 deg"):
        GearGeometry(teeth=50, module=3e-3, face_width=20e-3, pressure_angle=math.radians(95))
    stub = GearGeometry(teeth=5, module=3e-3, face_width=20e-3, profile_shift=-1.0, addendum_coefficient=0.5)
    with pytest.raises(ValueError, match="inside its base circle"):
        geometry.contact_ratio(stub, GearGeometry(teeth=5, module=3e-3, face_width=20e-3, profile_shift=1.0))
    with pytest.raises(ValueError, match="q' = .* is not positive: outside ISO 6336-1 method B"):
        iso6336.theoretical_single_stiffness(5, 5, 2.0, 2.0)


def _spring(**changes):
    return {"pole_pairs": 25, "amplitude_Nm": 1000.0, "phase_rad": 0.5, **changes}


def _pbmva(**changes):
    return json.dumps({"type": "pbmva", "shaft": "fast", "springs": [_spring()], **changes})


ABSORBER_CASES = [
    # (JSON text, key and value the message starts with, words of the problem)
    ("[1, 2]", "(file) = [1, 2]", "must be a JSON object"),
    ('"pbmva"', "(file) = 'pbmva'", "must be a JSON object"),
    ("null", "(file) = None", "must be a JSON object"),
    ('{"type": null}', "type = None", "must be 'pbmva', 'tmd' or 'scheduled'"),
    (_pbmva(shaft=None), "shaft = None", "type str"),
    (_pbmva(springs="abc"), "springs = 'abc'", "type list"),
    (_pbmva(springs=None), "springs = None", "type list"),
    (_pbmva(springs=[1]), "springs[0] = 1", "must be a JSON object"),
    (_pbmva(springs=[[25, 1000.0, 0.5]]), "springs[0] = [25, 1000.0, 0.5]", "must be a JSON object"),
    (_pbmva(springs=[_spring(amplitude_Nm=None)]), "springs[0].amplitude_Nm = None", "type float"),
    (_pbmva(springs=[{"pole_pairs": 25, "phase_rad": 0.5}]), "springs[0].amplitude_Nm", "missing required key"),
    (_pbmva(springs=[_spring(amplitude_Nm=math.inf)]), "springs[0].amplitude_Nm = inf", "must be finite"),
    (_pbmva(springs=[_spring(phase_rad=math.nan)]), "springs[0].phase_rad = nan", "must be finite"),
    (_pbmva(springs=[_spring(amplitude_Nm=1e300)]), "springs[0].amplitude_Nm = 1e+300", "in [0, 1e+09]"),
    (_pbmva(springs=[_spring(pole_pairs=10**30)]), "springs[0].pole_pairs = 1000000000000000000000000000000",
     "in [1, 1000]"),
    (_pbmva(springs=[_spring(pole_pairs=True)]), "springs[0].pole_pairs = True", "type int"),
    (_pbmva(springs=[_spring(amplitude_Nm=10**400)]), "springs[0].amplitude_Nm = 1000", "must be finite"),
    (_pbmva(springs=[_spring(**{"a\nb": 1})]), 'springs[0]."a\\nb" = 1', "unknown key"),
    (json.dumps({"type": "tmd", "shaft": "fast", "inertia_kg_m2": 0.9, "stiffness_Nm_per_rad": -math.inf,
                 "damping_Nms_per_rad": 3.0}), "stiffness_Nm_per_rad = -inf", "must be finite"),
    ('{"type": "pbmva", "source": ' + "[" * 100_000 + "]" * 100_000 + "}", "(file)", "nested too deeply"),
]


@pytest.mark.parametrize("text, key, problem", ABSORBER_CASES, ids=[k[:50] for _, k, _ in ABSORBER_CASES])
def test_bad_absorber_file_is_refused_in_one_line_naming_file_and_key(tmp_path, capsys, text, key, problem):
    path = tmp_path / "absorber.json"
    path.write_text(text)
    with pytest.raises(AbsorberFileError) as err:
        read_absorber(path)
    message = str(err.value)
    assert message.startswith(f"{path}: {key}") and problem in message and "\n" not in message
    assert main(["simulate", "wind_turbine", "--absorber", str(path)]) == 2
    assert capsys.readouterr().err.strip().splitlines() == [f"pbmva: error: {message}"]


def test_absorber_file_that_is_not_utf8_is_named(tmp_path):
    path = tmp_path / "latin1.json"
    path.write_bytes('{"type": "pbmva", "shaft": "f\xe9"}'.encode("latin-1"))
    with pytest.raises(AbsorberFileError, match=r"latin1.json: \(file\): is not UTF-8 text: byte 0xe9 on line 1"):
        read_absorber(path)


def test_absorber_dict_keeps_the_callers_data():
    data = {"type": "pbmva", "shaft": "fast", "springs": [{"pole_pairs": 25, "amplitude_Nm": 1000, "phase_rad": 0}]}
    before = json.dumps(data)
    assert absorber_from_dict(data).amplitudes == (1000.0,)
    assert json.dumps(data) == before


def test_model_file_error_is_a_value_error_with_its_parts():
    with pytest.raises(ModelFileError) as err:
        parse_model(_edit(r"^teeth = 25$", "teeth = 3"), "x.toml")
    assert isinstance(err.value, ValueError)
    assert (err.value.path, err.value.key, err.value.value) == ("x.toml", "gear[0].teeth", 3)


def test_input_errors_cross_process_pools_whole():
    """Errors raised in a worker come back pickled: each class rebuilt with its message and its parts."""
    with pytest.raises(ModelFileError) as model_error:
        parse_model(_edit(r"^teeth = 25$", "teeth = 3"), "x.toml")
    with pytest.raises(AbsorberFileError) as absorber_error:
        absorber_from_dict({"type": "pbmva"}, "a.json")
    with pytest.raises(c.DrivetrainError) as graph_error:
        c.Drivetrain("d", (c.Inertia("a", "s", 1.0), c.Inertia("a", "t", 2.0)))
    whole_file = ModelFileError("x.toml", "(file)", MISSING, "is not UTF-8 text")
    for error in (model_error.value, absorber_error.value, graph_error.value, whole_file):
        copy = pickle.loads(pickle.dumps(error))
        assert type(copy) is type(error) and str(copy) == str(error) and copy.args == error.args
    assert str(absorber_error.value) == "a.json: shaft = None: missing required key"
    assert str(whole_file) == "x.toml: (file): is not UTF-8 text"
    copy = pickle.loads(pickle.dumps(graph_error.value))
    assert (copy.index, copy.field, copy.value, copy.element) == (1, "name", "a", c.Inertia("a", "t", 2.0))
    assert pickle.loads(pickle.dumps(MISSING)) is MISSING


def test_solver_failures_cross_process_pools_whole():
    from pbmva_exudyn.drivetrain.build.builder import SolverError

    error = SolverError(0.125, "the Newton iteration diverged")
    copy = pickle.loads(pickle.dumps(error))
    assert (copy.time, copy.cause, str(copy)) == (0.125, "the Newton iteration diverged", str(error))


PLANETARY = """[model]
name = "planetary"

[[planetary]]
name = "st"
teeth_sun = 21
teeth_planet = 18
teeth_ring = 57
planets = 3
module_m = 0.004
face_width_m = 0.03
fixed = "ring"
driving = "sun"
sun_shaft = "sun"
carrier_shaft = "carrier"
carrier_inertia_kg_m2 = 0.5
damping_ratio = 0.05

[[inertia]]
name = "motor"
shaft = "sun"
inertia_kg_m2 = 0.05

[[inertia]]
name = "load"
shaft = "carrier"
inertia_kg_m2 = 2.0

[operating_point]
drive_shaft = "sun"
speed_rpm = 1500.0
load_shaft = "carrier"
load_torque_Nm = 300.0
"""


def _stage(*edits):
    """The planetary model with ``(pattern, replacement)`` edits of its lines."""
    text = PLANETARY
    for pattern, replacement in edits:
        text = _edit(pattern, replacement, text)
    return text


PLANETARY_CASES = [
    ((r"^planets = 3$", "planets = 4"), "planetary[0].planets = 4",
     "the teeth do not assemble: (z_s + z_r) / N = 19.5 is not a whole number"),
    ((r"^planets = 3$", "planets = 3\nplanet_angles_deg = [0, 120, 241]"),
     "planetary[0].planet_angles_deg = [0, 120, 241]", "do not assemble"),
    ((r"^teeth_ring = 57$", "teeth_ring = 58"), "planetary[0].teeth_ring = 58", "need z_r = z_s + 2 z_p = 57"),
    ((r"^teeth_planet = 18$", "teeth_planet = 18\nprofile_shift_planet = 0.4"),
     "planetary[0].profile_shift_planet = 0.4", "does not fit: sun-planet working centre distance"),
    ((r"^teeth_planet = 18$", "teeth_planet = 21"), (r"^teeth_ring = 57$", "teeth_ring = 63"),
     (r"^planets = 3$", "planets = 7"), "planetary[0].planets = 7", "adjacent planets' tip circles overlap"),
    ((r'^fixed = "ring"$', 'fixed = ["ring", "carrier"]'), "planetary[0].fixed = ['ring', 'carrier']",
     "fix exactly one of"),
    ((r'^fixed = "ring"$', "fixed = []"), "planetary[0].fixed = []", "a differential of two degrees of freedom"),
    ((r'^fixed = "ring"$', 'fixed = "moon"'), "planetary[0].fixed = 'moon'",
     "must be one of 'sun', 'ring', 'carrier'"),
    ((r'^driving = "sun"$', 'driving = "ring"'), "planetary[0].driving = 'ring'", "one of the free members"),
    ((r'^carrier_shaft = "carrier"$', 'carrier_shaft = "sun"'), "planetary[0].carrier_shaft = 'sun'",
     "two members of a stage share a shaft"),
    ((r'^carrier_shaft = "carrier"$', ""), "planetary[0].carrier_shaft: ", "the free carrier needs a shaft"),
    ((r'^carrier_shaft = "carrier"$', 'carrier_shaft = "carrier"\nring_shaft = "housing"'),
     "planetary[0].ring_shaft = 'housing'", "the ring is fixed"),
    ((r'^fixed = "ring"$', 'fixed = "carrier"'), (r'^carrier_shaft = "carrier"$', 'ring_shaft = "ring"'),
     "planetary[0].ring_inertia_kg_m2: ", "the free ring's shaft 'ring' carries no inertia"),
    ((r"^teeth_sun = 21$", "teeth_sun = 21\nteeth_moon = 3"), "planetary[0].teeth_moon = 3", "unknown key"),
    ((r"^planets = 3$", "planets = 0"), "planetary[0].planets = 0", "must be in [1, 64]"),
    ((r"^planets = 3$", "planets = 3\nplanet_angles_deg = [0, 120, inf]"),
     "planetary[0].planet_angles_deg = [0, 120, inf]", "finite numbers in [-360, 360]"),
    ((r"^damping_ratio = 0.05$", "damping_ratio = -1.0"), "planetary[0].damping_ratio = -1.0", "must be in [0, 10]"),
]


@pytest.mark.parametrize("case", PLANETARY_CASES, ids=[case[-2][:60] for case in PLANETARY_CASES])
def test_bad_planetary_stage_is_refused_in_one_line_naming_file_key_and_value(tmp_path, capsys, case):
    *edits, key, problem = case
    path = tmp_path / "bad.toml"
    path.write_text(_stage(*edits))
    assert_refused(path, capsys, key, problem)


def test_the_planetary_model_of_the_bad_cases_loads_with_exact_ratio():
    model = parse_model(PLANETARY, "planetary.toml")
    assert model.drivetrain.speed_ratios("carrier")["sun"] == pytest.approx(1 + 57 / 21, rel=1e-15)
    # a stage alone needs no [[gear]] or [[mesh]]; an inertia on the ring shaft makes a free ring sound
    ring_free = _stage((r'^fixed = "ring"$', 'fixed = "carrier"'),
                       (r'^carrier_shaft = "carrier"$', 'ring_shaft = "ring"'),
                       (r'^load_shaft = "carrier"$', 'load_shaft = "ring"'), (r'^shaft = "carrier"$', 'shaft = "ring"'))
    assert parse_model(ring_free).drivetrain.speed_ratios("sun")["ring"] == pytest.approx(-21 / 57, rel=1e-15)


@pytest.mark.parametrize("edit, key", [((r"^planets = 3$", "planets = 4"), "planetary[0].planets = 4"),
                                       ((r'^fixed = "ring"$', 'fixed = ["ring", "sun"]'),
                                        "planetary[0].fixed = ['ring', 'sun']")])
def test_pbmva_simulate_refuses_a_bad_stage_with_exit_2_and_one_line(tmp_path, edit, key):
    path = tmp_path / "bad.toml"
    path.write_text(_stage(edit))
    done = subprocess.run([sys.executable, "-m", "pbmva_exudyn", "simulate", str(path)], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"pbmva: error: {path}: {key}: ")
    assert "Traceback" not in done.stderr + done.stdout

"""Model files: the shipped cases load to the paper's numbers; every kind of bad file gives one
clear error naming file, key and value, and the CLI turns it into exit status 2."""

import math
import re
from pathlib import Path

import pytest

from pbmva_exudyn.drivetrain.description import components as c
from pbmva_exudyn.cli import main
from pbmva_exudyn.drivetrain.files.model_file import ModelFileError, load_model, parse_model, shipped_models

MODELS = Path(__file__).parent.parent / "models"
WIND = (MODELS / "wind_turbine.toml").read_text()


def test_shipped_models_are_the_files_in_models():
    assert shipped_models() == sorted(p.stem for p in MODELS.glob("*.toml"))
    assert load_model("wind_turbine").drivetrain == load_model(MODELS / "wind_turbine.toml").drivetrain


def test_wind_turbine_reads_as_design_notes_section_3():
    m = load_model(MODELS / "wind_turbine.toml")
    dt = m.drivetrain
    assert dt.shaft_inertia("fast") == pytest.approx(1.0242, rel=1e-3)
    assert dt.shaft_inertia("slow") == pytest.approx(97.84, rel=1e-3)
    assert m.operating_point.speed == pytest.approx(1000 * 2 * math.pi / 60)
    assert m.operating_point.load_torque == 15000
    assert dt.speed_ratios("fast")["slow"] == pytest.approx(25 / 120)
    assert dt.reflected_inertia("fast") == pytest.approx(1.0242 + 97.84 * (25 / 120) ** 2, rel=1e-3)
    assert m.tmd.variants["paper"] == (0.9378, 4.638e6, 254.22)
    assert m.absorber.orders == (25, 50, 75)


def test_reference_pair_uses_c_b_one():
    mesh = load_model(MODELS / "reference_gear_pair.toml").drivetrain.of_type(c.GearMesh)[0]
    assert mesh.basic_rack_factor == 1.0
    assert mesh.damping_ratio == 0.08


def _edit(pattern, replacement, text=WIND, count=1):
    edited = re.sub(pattern, replacement, text, count=count, flags=re.M)
    assert edited != text, f"pattern {pattern!r} did not match"
    return edited


BAD = [
    # (edit, key named in the message, words of the problem)
    (lambda: _edit(r"^teeth = 25$", "teeth = 3"), "gear[0].teeth = 3", "in [5, 1000]"),
    (lambda: _edit(r"^teeth = 25$", "teeth = 25.5"), "gear[0].teeth = 25.5", "type int"),
    (lambda: _edit(r"^module_m = 0.008$", "module_m = 0.0"), "gear[0].module_m = 0.0", "in [0.0001, 0.1]"),
    (lambda: _edit(r"^module_m = 0.008$", 'module_m = "8 mm"'), "gear[0].module_m = '8 mm'", "type float"),
    (lambda: _edit(r"^face_width_m = 0.020$", "face_width_m = -0.02"), "gear[0].face_width_m = -0.02", "in [0.001, 2]"),
    (lambda: _edit(r"^inertia_kg_m2 = 1.0$", "inertia_kg_m2 = 0"), "inertia[0].inertia_kg_m2 = 0.0",
     "in [1e-09, 1e+09]"),
    (lambda: _edit(r"^pressure_angle_deg = 20.0$", "pressure_angle_deg = 40.0"), "gear[0].pressure_angle_deg = 40.0",
     "in [10, 35]"),
    (lambda: _edit(r"^pressure_angle_deg = 20.0$", "pressure_angle_deg = 9.0"), "gear[0].pressure_angle_deg = 9.0",
     "in [10, 35]"),
    (lambda: _edit(r"^damping_ratio = 0.707$", "damping_ratio = -0.1"), "mesh[0].damping_ratio = -0.1", "in [0, 10]"),
    (lambda: _edit(r"^basic_rack_factor = 1.0$", "basic_rack_factor = 1.0\ncontact_ratio = 2.3"),
     "mesh[0].contact_ratio = 2.3", "Cai-Hayashi"),
    (lambda: _edit(r"^basic_rack_factor = 1.0$", "basic_rack_factor = 1.0\ncontact_ratio = 0.9"),
     "mesh[0].contact_ratio = 0.9", "Cai-Hayashi"),
    (lambda: _edit(r"^teeth = 25$", "teeth = 25\ntooth_count = 3"), "gear[0].tooth_count = 3", "unknown key"),
    (lambda: _edit(r"^module_m = 0.008\n", ""), "gear[0].module_m", "missing required key"),
    (lambda: _edit(r"^\[operating_point\]", "[operating_piont]"), "operating_piont", "unknown table"),
    (lambda: _edit(r'^driven = "wheel"$', 'driven = "whee1"'), "mesh[0].driven = 'whee1'", "not a gear name"),
    (lambda: _edit(r'^load_shaft = "slow"$', 'load_shaft = "medium"'), "operating_point.load_shaft = 'medium'",
     "not a shaft"),
    (lambda: _edit(r"^speed_rpm = 1000.0$", "speed_rpm = -5"), "operating_point.speed_rpm = -5.0", "in [0.1, 100000]"),
    (lambda: _edit(r"^orders = \[25, 50, 75\]$", "orders = [25, 0]"), "absorber.orders = [25, 0]",
     "integers in [1, 1000]"),
    (lambda: _edit(r"^damping_Nms_per_rad = 254.22$", "damping_Nms_per_rad = -1"),
     "tmd.variants.paper.damping_Nms_per_rad = -1.0", "in [0, 1e+12]"),
    (lambda: _edit(r"^teeth = 25$", "teeth = "), "(file)", "not valid TOML"),
]


def assert_refused(path, capsys, key, problem, argv=("stiffness",)):
    """The model file at ``path`` fails to load with one message that starts with the file and
    ``key`` (with its value) and holds ``problem``; ``pbmva ARGV path`` prints just that line
    and exits with status 2."""
    with pytest.raises(ModelFileError) as err:
        load_model(path)
    message = str(err.value)
    assert message.startswith(f"{path}: {key}")
    assert problem in message
    assert main([*argv, str(path)]) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert lines == [f"pbmva: error: {message}"], "one line, no traceback"
    assert "Traceback" not in captured.err + captured.out


@pytest.mark.parametrize("make, key, problem", BAD, ids=[b[1] for b in BAD])
def test_bad_model_file_names_file_key_and_value(tmp_path, capsys, make, key, problem):
    path = tmp_path / "broken.toml"
    path.write_text(make())
    assert_refused(path, capsys, key, problem)


def test_contact_ratio_from_geometry_outside_the_model_is_refused():
    # 200/200 teeth with addendum 1.2 m give eps = 2.28: the Cai-Hayashi pair model does not cover it
    text = WIND.replace("teeth = 25\n", "teeth = 200\naddendum_coefficient = 1.2\n", 1)
    text = text.replace("teeth = 120\n", "teeth = 200\naddendum_coefficient = 1.2\n", 1)
    with pytest.raises(ModelFileError, match=r"mesh\[0\].*contact ratio 2\.\d+ from geometry.*Cai-Hayashi"):
        parse_model(text, "deep.toml")


def test_missing_file_is_an_input_error(tmp_path, capsys):
    assert main(["stiffness", str(tmp_path / "nothing.toml")]) == 2
    assert "cannot be read" in capsys.readouterr().err


def test_duplicate_element_names_are_refused():
    text = WIND.replace('name = "rotor_side"', 'name = "generator_side"')
    with pytest.raises(ModelFileError, match="used twice"):
        parse_model(text, "dup.toml")

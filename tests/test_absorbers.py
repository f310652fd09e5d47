"""Absorber designs: JSON files, elements, TMD tuning from a model (no simulation)."""

import dataclasses
import json

import pytest

from pbmva_exudyn.drivetrain.description import components as c
from pbmva_exudyn.absorbers.designs import (AbsorberFileError, PbmvaDesign, TmdDesign, load_absorber, read_absorber,
                                    save_absorber, tmd_for_model, tmd_summary, tmd_tuning)
from pbmva_exudyn.absorbers.magnets.geometry import PAPER_GEOMETRY
from pbmva_exudyn.absorbers.magnets.magnetic_spring import energy_swing, rotor_inertia, spring_stiffness
from pbmva_exudyn.drivetrain.files.model_file import load_model


@pytest.fixture(scope="module")
def model():
    return load_model("models/wind_turbine.toml")


@pytest.fixture
def pbmva():
    return PbmvaDesign.from_parameters("fast", [25, 50, 75], [1237.0, 1094.0, 300.0], [3.718, -1.2, 0.4],
                                       aspect_ratio=2.0, geometry=PAPER_GEOMETRY)


def test_pbmva_round_trip_keeps_design_and_eq11_inertias(tmp_path, pbmva):
    path = tmp_path / "pbmva.json"
    save_absorber(pbmva, path, source={"model": "wind_turbine"})
    data = json.loads(path.read_text())
    assert data["type"] == "pbmva" and data["aspect_ratio"] == 2.0
    for spring, (a, n) in zip(data["springs"], [(1237.0, 25), (1094.0, 50), (300.0, 75)]):
        assert spring["rotor_inertia_kg_m2"] == pytest.approx(rotor_inertia(a, n, 2.0), rel=1e-12)
        assert spring["energy_swing_J"] == pytest.approx(energy_swing(a, n))
        assert spring["stiffness_Nm_per_rad"] == pytest.approx(spring_stiffness(a, n))
    assert read_absorber(path) == pbmva


def test_pbmva_elements_carry_rotor_inertia_only_when_included(pbmva):
    on = pbmva.elements()
    off = PbmvaDesign(pbmva.shaft, pbmva.springs, pbmva.aspect_ratio, include_rotor_inertia=False).elements()
    assert [e.rotor_inertia for e in on] == pytest.approx(list(pbmva.rotor_inertias))
    assert all(e.rotor_inertia == 0.0 for e in off)
    assert all(isinstance(e, c.MagneticSpring) for e in on)
    assert [(e.pole_pairs, e.amplitude, e.phase) for e in on] == list(zip(pbmva.orders, pbmva.amplitudes,
                                                                           pbmva.phases))


def test_pbmva_from_model_uses_absorber_settings(model):
    design = PbmvaDesign.from_model(model, [25], [1000.0], [0.0])
    assert (design.shaft, design.aspect_ratio, design.include_rotor_inertia) == ("fast", 1.0, True)


@pytest.mark.parametrize("variant", ["den_hartog", "paper"])
def test_tmd_round_trip_and_load_as_elements(tmp_path, model, variant):
    design = tmd_for_model(model, variant)
    path = tmp_path / "tmd.json"
    save_absorber(design, path)
    assert read_absorber(path, model) == design
    (element,) = load_absorber(path, model)
    assert isinstance(element, c.TunedMassDamper)
    assert (element.inertia, element.stiffness, element.damping) == (design.inertia, design.stiffness,
                                                                     design.damping)


def test_tmd_summary_matches_design_notes(model):
    s = tmd_summary(model)
    print(f"\nDen Hartog: mu {s['mu']:.4f}, f_TMD {s['f_tmd_Hz']:.2f} Hz, K {s['k_tmd_Nm_per_rad']:.4e} Nm/rad, "
          f"c {s['c_tmd_Nms_per_rad']:.1f} Nms/rad; paper {s['variants']['paper']}")
    assert s["k_tmd_Nm_per_rad"] == pytest.approx(4.638e6, rel=5e-3)
    assert s["c_tmd_Nms_per_rad"] == pytest.approx(990.0, rel=5e-3)
    assert s["J_primary_kg_m2"] == pytest.approx(5.27, rel=1e-3)
    assert s["f0_Hz"] == pytest.approx(25 * 1000 / 60)
    assert s["f_tmd_Hz"] == pytest.approx(s["f0_Hz"] / (1 + s["mu"]))
    paper = s["variants"]["paper"]
    assert (paper["k_tmd_Nm_per_rad"], paper["c_tmd_Nms_per_rad"]) == (4.638e6, 254.22)
    # DESIGN-NOTES sec. 4: the paper's damping fits the Den Hartog formula only near mu = 0.01
    assert paper["mu_matching_damping"] == pytest.approx(0.01, abs=0.005)


def test_tmd_tuning_scales_with_speed(model):
    assert tmd_tuning(model, 500.0).target_frequency == pytest.approx(tmd_tuning(model).target_frequency / 2)


def test_tmd_primary_inertia_excludes_an_existing_tmd(model):
    with_tmd = model.drivetrain.replace(add=[tmd_for_model(model).element()])
    again = tmd_tuning(dataclasses.replace(model, drivetrain=with_tmd))
    assert again.primary_inertia == pytest.approx(tmd_tuning(model).primary_inertia)


def test_unknown_tmd_variant(model):
    with pytest.raises(ValueError, match="'nope'.*known: den_hartog, paper"):
        tmd_for_model(model, "nope")


def _spring(**changes):
    return {"pole_pairs": 25, "amplitude_Nm": 1000.0, "phase_rad": 0.5, **changes}


@pytest.mark.parametrize("data, key, value", [
    ({"type": "damper", "shaft": "fast"}, "type", "damper"),
    ({"type": "pbmva", "springs": [_spring()]}, "shaft", None),
    ({"type": "pbmva", "shaft": "fast", "springs": [_spring(amplitude_Nm=-1.0)]},
     "springs[0].amplitude_Nm", -1.0),
    ({"type": "pbmva", "shaft": "fast", "springs": [_spring(pole_pairs=2.5)]}, "springs[0].pole_pairs", 2.5),
    ({"type": "pbmva", "shaft": "fast", "springs": [_spring(pole_pairs=0)]}, "springs[0].pole_pairs", 0),
    ({"type": "pbmva", "shaft": "fast", "springs": [_spring(), _spring()]}, "springs[1].pole_pairs", 25),
    ({"type": "pbmva", "shaft": "fast", "springs": [_spring(rotor_inertia_kg_m2=1.0)]},
     "springs[0].rotor_inertia_kg_m2", 1.0),
    ({"type": "pbmva", "shaft": "fast", "springs": [_spring(colour="red")]}, "springs[0].colour", "red"),
    ({"type": "pbmva", "shaft": "fast", "springs": []}, "springs", []),
    ({"type": "pbmva", "shaft": "fast", "aspect_ratio": True, "springs": [_spring()]}, "aspect_ratio", True),
    ({"type": "pbmva", "shaft": "wheel_shaft", "springs": [_spring()]}, "shaft", "wheel_shaft"),
    ({"type": "tmd", "shaft": "fast", "inertia_kg_m2": 0.9, "stiffness_Nm_per_rad": 4e6,
      "damping_Nms_per_rad": -3.0}, "damping_Nms_per_rad", -3.0),
    ({"type": "tmd", "shaft": "fast", "inertia_kg_m2": "heavy", "stiffness_Nm_per_rad": 4e6,
      "damping_Nms_per_rad": 3.0}, "inertia_kg_m2", "heavy"),
])
def test_bad_absorber_file_names_file_key_and_value(tmp_path, model, data, key, value):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    with pytest.raises(AbsorberFileError) as err:
        load_absorber(path, model)
    assert isinstance(err.value, ValueError)
    assert (err.value.key, err.value.value) == (key, value)
    message = str(err.value)
    assert str(path) in message and key in message and repr(value) in message


def test_unreadable_and_invalid_json_files(tmp_path):
    with pytest.raises(AbsorberFileError, match="missing.json.*cannot be read"):
        load_absorber(tmp_path / "missing.json")
    broken = tmp_path / "broken.json"
    broken.write_text('{"type": "pbmva",')
    with pytest.raises(AbsorberFileError, match="broken.json.*not valid JSON"):
        load_absorber(broken)


def test_duplicate_orders_rejected_in_code():
    with pytest.raises(ValueError, match="one spring per order"):
        PbmvaDesign.from_parameters("fast", [25, 25], [1.0, 2.0], [0.0, 0.0])


def test_tmd_design_json_form():
    assert TmdDesign("fast", 1.0, 2.0, 3.0, "paper").to_dict() == {
        "type": "tmd", "shaft": "fast", "inertia_kg_m2": 1.0, "stiffness_Nm_per_rad": 2.0,
        "damping_Nms_per_rad": 3.0, "variant": "paper"}

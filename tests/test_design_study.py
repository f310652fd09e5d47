"""The Table 3 design study: its files, the best absorber file and the resume path."""

import csv
import json

import pytest

from pbmva_exudyn.drivetrain.description.settings import SolverSettings

from pbmva_exudyn.absorbers.designs import load_absorber, read_absorber
from pbmva_exudyn.study.design_study import PAPER_TABLE3, resonance_speed_rpm, run_design_study
from pbmva_exudyn.absorbers.magnets.magnetic_spring import rotor_inertia
from pbmva_exudyn.drivetrain.files.model_file import load_model
from pbmva_exudyn.drivetrain.solve.scenarios import nominal

ROW_KEYS = {"orders", "amplitudes_Nm", "phases_rad", "rotor_inertias_kg_m2", "reduction_percent", "evaluations",
            "wall_time_s", "cost_N", "hot_start_reduction_percent", "fourier_start_reduction_percent",
            "paper_reduction_percent", "reduction_without_rotor_inertia_percent"}


@pytest.fixture(scope="module")
def model():
    return load_model("models/wind_turbine.toml")


@pytest.fixture(scope="module")
def study(model, tmp_path_factory):
    out = tmp_path_factory.mktemp("study")
    rows = run_design_study(model, combinations="25;25+50", budget=12, workers=1, out_dir=out, progress=False)
    return out, rows


def test_rows_and_table_files(study):
    out, rows = study
    assert [r["orders"] for r in rows] == [[25], [25, 50]]
    for r in rows:
        assert ROW_KEYS <= set(r)
        assert r["paper_reduction_percent"] == PAPER_TABLE3[tuple(r["orders"])]
        assert r["reduction_percent"] >= r["hot_start_reduction_percent"] > 0.0
        assert r["rotor_inertias_kg_m2"] == pytest.approx(
            [rotor_inertia(a, n) for a, n in zip(r["amplitudes_Nm"], r["orders"])])
        assert r["evaluations"] == 12
    assert json.loads((out / "table.json").read_text()) == rows
    with open(out / "table.csv") as f:
        table = list(csv.DictReader(f))
    assert [float(t["reduction_percent"]) for t in table] == pytest.approx([r["reduction_percent"] for r in rows])
    md = (out / "table.md").read_text()
    assert "| 25 |" in md and "60.76" in md and "64.09" in md
    for name in ("validation_nominal.png", "validation_resonance.png", "study.json", "evaluations.jsonl"):
        assert (out / name).stat().st_size > 0


def test_best_absorber_file_reproduces_its_reduction(model, study):
    out, rows = study
    best = max(rows, key=lambda r: r["reduction_percent"])
    design = read_absorber(out / "best_absorber.json", model)
    assert list(design.orders) == best["orders"]
    # every design of the study ran at the step checked on the original system (study.json)
    step = json.loads((out / "study.json").read_text())["step_check"]["step_s"]
    r = nominal(model.drivetrain.replace(add=load_absorber(out / "best_absorber.json", model)),
                model.operating_point, model.controller, SolverSettings(step=step))
    assert r.metrics()["contact_force_p2p_N"] == pytest.approx(best["cost_N"], rel=1e-9)


def test_study_json_has_validation_at_nominal_and_resonance(study):
    out, _ = study
    s = json.loads((out / "study.json").read_text())
    print(f"\nvalidation: {s['validation']}")
    assert s["validation"]["nominal"]["speed_rpm"] == pytest.approx(1000.0)
    assert s["validation"]["resonance"]["speed_rpm"] == pytest.approx(838.0, rel=0.01)
    assert s["validation"]["nominal"]["reduction_percent"] > 40.0
    assert len(s["influence_map"]["matrix_N_per_Nm"]) == 6


def test_resumed_study_simulates_nothing_new(model, study):
    out, rows = study
    again = run_design_study(model, combinations="25;25+50", budget=12, workers=1, out_dir=out, resume=True,
                             progress=False)
    assert [r["simulations"] for r in again] == [0, 0]
    assert [r["amplitudes_Nm"] for r in again] == [r["amplitudes_Nm"] for r in rows]


def test_resonance_speed_of_the_wind_turbine(model):
    assert resonance_speed_rpm(model.drivetrain, "fast") == pytest.approx(838.0, rel=0.01)


def test_bad_option_writes_nothing(model, tmp_path):
    with pytest.raises(ValueError, match="^budget = 0"):
        run_design_study(model, budget=0, out_dir=tmp_path / "out", progress=False)
    assert not (tmp_path / "out").exists()

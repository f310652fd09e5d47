"""Damping models of the drivetrain, the damping sensitivity of a design and designs robust to the damping."""

import math

import pytest

from pbmva_exudyn.absorbers.damping.robust import damping_sensitivity, robust_design
from pbmva_exudyn.drivetrain.description import components as c
from pbmva_exudyn.drivetrain.description.planetary import PlanetaryStage
from pbmva_exudyn.drivetrain.files.model_file import ModelFileError, load_model, parse_model
from pbmva_exudyn.drivetrain.plant.damping_models import apply_damping_model, modal_fit, scale_mesh_damping
from pbmva_exudyn.drivetrain.plant.mode_table import mode_table


@pytest.fixture(scope="module")
def nrel():
    return load_model("models/nrel_5mw_gearbox.toml")


def test_rayleigh_damping_gives_every_mode_beta_omega_over_two(nrel):
    """C = beta K: the mode table's modal damping (from the assembled damping matrix) is beta omega / 2."""
    beta = 2e-5
    table = mode_table(apply_damping_model(nrel.drivetrain, "rayleigh", beta=beta))
    elastic = [m for m in table.modes if m.natural_frequency > 0]
    assert len(elastic) == 13
    for m in elastic:
        assert m.damping_ratio == pytest.approx(beta * math.pi * m.natural_frequency, rel=1e-6)


def test_modal_damping_fit_predicts_the_mode_table_and_is_exact_for_one_mode(nrel):
    fit = modal_fit(nrel.drivetrain, 0.05)
    table = mode_table(apply_damping_model(nrel.drivetrain, "modal", modal_ratio=0.05))
    got = [m.damping_ratio for m in table.modes if m.natural_frequency > 0]
    # the fit's formula is first order in the damping: the mode table's complex eigenvalues of a damping that
    # is not proportional (one beta per element) differ from it by 0.5 % at most
    assert got == pytest.approx(fit["damping_ratios"], rel=1e-2)
    assert 0.02 < min(got) and max(got) < 0.07
    wind = load_model("models/wind_turbine.toml").drivetrain
    (mode,) = [m for m in mode_table(apply_damping_model(wind, "modal", modal_ratio=0.05)).modes
               if m.natural_frequency > 0]
    assert mode.damping_ratio == pytest.approx(0.05, rel=1e-9)


def test_scaling_reaches_every_mesh_and_planetary_stage(nrel):
    scaled = scale_mesh_damping(nrel.drivetrain, 2.0)
    for before, after in zip(nrel.drivetrain.elements, scaled.elements):
        if isinstance(before, (c.GearMesh, PlanetaryStage)):
            assert after.damping_ratio == pytest.approx(2 * before.damping_ratio)
        else:
            assert after == before
    with pytest.raises(ValueError, match="damping scale"):
        scale_mesh_damping(nrel.drivetrain, -1.0)


@pytest.mark.parametrize("table, message", [
    ('model = "rayleigh"', "damping.beta_s: model = 'rayleigh' needs it"),
    ('model = "modal"\nbeta_s = 1e-5', "damping.beta_s = 1e-05: belongs to model = 'rayleigh'"),
    ('model = "viscous"', "damping.model = 'viscous': must be 'mesh', 'rayleigh' or 'modal'"),
    ('model = "rayleigh"\nbeta_s = 2.0', "damping.beta_s = 2.0"),
])
def test_bad_damping_table_is_named(table, message):
    text = open("models/wind_turbine.toml").read() + f"\n[damping]\n{table}\n"
    with pytest.raises(ModelFileError, match=message):
        parse_model(text, "x.toml")


def test_a_rayleigh_model_file_damps_the_mesh_by_beta_k():
    text = open("models/wind_turbine.toml").read() + "\n[damping]\nmodel = \"rayleigh\"\nbeta_s = 1e-5\n"
    model = parse_model(text, "x.toml")
    from pbmva_exudyn.drivetrain.plant.plant import resolve

    p = resolve(model.drivetrain).meshes[0]
    assert p.damping == pytest.approx(1e-5 * p.k_ave, rel=1e-12)


@pytest.fixture(scope="module")
def wind():
    return load_model("models/wind_turbine.toml")


def test_robust_design_is_no_worse_at_its_worst_damping_than_the_single_damping_design(wind):
    r = robust_design(wind, "0.5,1,2", orders=(25,), budget=10)
    single, robust = r.per_scale(r.single_ratios), r.per_scale(r.robust_ratios)
    print(r.rows())
    assert max(robust) <= max(single) * (1 + 1e-9)
    # the single design is made for scale 1 and loses most where the damping doubles
    assert single[2] > single[1]
    assert r.problem.damping_scales == (0.5, 1.0, 2.0) and len(r.problem.points) == 3


def test_damping_sensitivity_redesigns_at_each_scale_from_the_nominal_design(wind):
    rows = damping_sensitivity(wind, (0.5, 2.0), orders=(25,), budget=6)
    print(rows)
    assert [r["damping_scale"] for r in rows] == [0.5, 1.0, 2.0]
    assert [r["damping_ratio"] for r in rows] == pytest.approx([0.3535, 0.707, 1.414])
    for r in rows:
        # started from the nominal design, the design made at a damping is at least as good there
        assert r["reduction_percent"] >= r["nominal_design_reduction_percent"] - 1e-9
    assert rows[0]["original_p2p_N"] > rows[2]["original_p2p_N"]


@pytest.mark.parametrize("args, message", [
    (["--damping-scales", "0.5,x"], "damping_scales"),
    (["--damping-scales", "0.5,1", "--schedule"], "--schedule: a design over --damping-scales"),
])
def test_bad_robust_design_options_exit_2_in_one_line_before_any_simulation(tmp_path, capsys, args, message):
    from pbmva_exudyn.cli import main

    assert main(["optimize", "models/wind_turbine.toml", "--orders", "25", "--out", str(tmp_path / "o"),
                 "--workers", "1", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and message in err
    assert not (tmp_path / "o" / "evaluations.jsonl").exists()

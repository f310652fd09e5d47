"""The comparison of the five systems (paper sec. 4, Figs. 8, 9): sweeps, active variant,
run-up waterfalls, sweep.json, the CLI and the reproduce sections, on simulated numbers."""

import json

import numpy as np
import pytest

from pbmva_exudyn.analysis import comparison as cmp
from pbmva_exudyn.analysis import runup as runup_mod
from pbmva_exudyn.analysis import sweeps
from pbmva_exudyn.analysis import figures as cplots
from pbmva_exudyn.study.reproduce import comparison_sections as study_comparison
from pbmva_exudyn.study.reproduce import sweep_sections
from pbmva_exudyn.absorbers.designs import PbmvaDesign
from pbmva_exudyn.cli import main
from pbmva_exudyn.drivetrain.files.model_file import load_model
from pbmva_exudyn.study.reproduce.report import Report
from pbmva_exudyn.files import write_json
from pbmva_exudyn.drivetrain.description.settings import RPM, RunupSettings
from pbmva_exudyn.study.reproduce.paper import StudyContext
from pbmva_exudyn.absorbers.systems import SYSTEM_NAMES, ActiveSettings, named_systems

# The 25+50+75 PBMVA of the Table 3 study, optimization.optimize(model, combinations="all",
# workers=2) at the default budget (63.1 % contact-force p2p reduction at 1000 rpm / 15 kNm).
# The assertions below are on fresh simulations of it.
ORDERS, AMPLITUDES, PHASES = (25, 50, 75), (1013.0, 700.0, 15.0), (-0.918, -0.055, 1.018)
SPEEDS = (0.5, 0.6, 0.7, 0.8, 0.9, 1.0)


@pytest.fixture(scope="module")
def model():
    return load_model("wind_turbine")


@pytest.fixture(scope="module")
def springs(model):
    return PbmvaDesign.from_model(model, ORDERS, AMPLITUDES, PHASES).elements()


@pytest.fixture(scope="module")
def systems(model, springs):
    return named_systems(model, springs)


@pytest.fixture(scope="module")
def sweep(model, systems):
    return sweeps.sweep_systems(model, systems, SPEEDS, (1.0,), workers=2, progress=False)


@pytest.fixture(scope="module")
def runups(model, systems):
    return cmp.runup_systems(model, systems, RunupSettings(1250 * RPM, 0.8), workers=2, progress=False)


def test_pbmva_lowers_the_contact_force_p2p_at_every_sweep_speed(sweep):
    original = sweep.metric("original", "contact_force_p2p_N")
    pbmva = sweep.metric("pbmva", "contact_force_p2p_N")
    assert np.all(np.isfinite(original)) and np.all(pbmva < original)
    assert sweeps.absorber_verdict(sweep, "pbmva")["worse_p2p_speeds_rpm"] == []
    # the design study's reduction at the design point
    assert 100 * (1 - pbmva[-1] / original[-1]) == pytest.approx(63.1, abs=0.5)


def test_tmd_lowers_order_25_at_its_tuning_speed_and_is_worse_elsewhere(sweep):
    for name in ("tmd", "tmd_paper"):
        verdict = sweeps.absorber_verdict(sweep, name)
        assert verdict["order"] == "25" and verdict["nominal_speed_rpm"] == pytest.approx(1000.0)
        assert verdict["order_reduction_at_nominal_percent"] > 5.0
        # the detuned TMD amplifies the first mesh order below its tuning speed
        assert verdict["worse_order_speeds_rpm"] and verdict["worst_order_ratio"] > 1.5
    # the paper's lightly damped TMD is worse than the original on the p2p somewhere in 50-100 %
    assert sweeps.absorber_verdict(sweep, "tmd_paper")["worse_p2p_speeds_rpm"]


def test_active_variant_cancels_low_speed_ripple_and_is_the_pbmva_above_the_crossover(model, systems):
    active = systems["pbmva_active"]["active"]
    assert active.crossover_speed == pytest.approx(0.5 * model.operating_point.speed)
    assert active.torque_bandwidth == 500.0
    # order 75 at the 500 rpm crossover is 625 Hz, beyond the drive's bandwidth
    assert active.orders == (25, 50)
    chosen = {n: systems[n] for n in ("pbmva", "pbmva_active")}
    below = sweeps.sweep_systems(model, chosen, (0.2, 0.3), (1.0,), workers=1, progress=False)
    for order in active.orders:
        ripple = {n: below.metric(n, f"order_{order}") for n in chosen}
        assert np.all(ripple["pbmva_active"] < 0.5 * ripple["pbmva"])
    # order 75 is left to the springs: at 300 rpm it is 375 Hz, next to the 348 Hz mesh mode
    ripple = {n: below.metric(n, "order_ripple_rms_N") for n in chosen}
    assert np.all(ripple["pbmva_active"] < ripple["pbmva"])
    above = sweeps.sweep_systems(model, chosen, (0.6, 0.9), (1.0,), workers=1, progress=False)
    np.testing.assert_allclose(above.metric("pbmva_active", "contact_force_p2p_N"),
                               above.metric("pbmva", "contact_force_p2p_N"), rtol=1e-9)


def test_active_settings_reject_a_design_speed_in_the_fade():
    with pytest.raises(ValueError, match="design_fraction"):
        ActiveSettings(design_fraction=0.9)


def test_waterfalls_of_all_systems_share_one_colour_scale(runups, tmp_path):
    assert set(runups) == set(SYSTEM_NAMES)
    drawn = cplots.plot_waterfalls(runups, tmp_path)
    vmin, vmax = cplots.colour_range(runups)
    assert vmax == max(float(np.nanmax(a.frequency_map.amplitude)) for a in runups.values())
    for name, d in drawn.items():
        assert d["vmin_N"] == pytest.approx(vmin) and d["vmax_N"] == pytest.approx(vmax)
        assert {p.suffix for p in d["paths"]} == {".png", ".svg"}
        assert all(p.stat().st_size > 20_000 for p in d["paths"])
    slices = cplots.plot_slices(runups, tmp_path / "slices")
    assert all(p.stat().st_size > 20_000 for p in slices)
    for a in runups.values():
        assert a.settings["start_speed_rpm"] in (0.0, pytest.approx(runup_mod.START_SPEED_FRACTION * 1250))
        assert set(a.slices()) == {"25", "50", "75"}
        assert np.all(np.isfinite(a.order_map.slice(25)))


def test_sweep_json_has_the_lists_and_the_map_for_every_system(sweep, tmp_path):
    path = tmp_path / "sweep.json"
    write_json(path, sweep.to_json())
    data = json.loads(path.read_text())
    for name in SYSTEM_NAMES:
        entry = data[name]
        assert entry["speed_rpm"] == pytest.approx([1000 * f for f in SPEEDS])
        assert len(entry["contact_force_p2p_N"]) == len(SPEEDS) and all(v > 0 for v in entry["contact_force_p2p_N"])
        assert entry["map"]["torque_Nm"] == [15000.0]
        assert entry["map"]["contact_force_p2p_N"][0] == entry["contact_force_p2p_N"]
        assert set(entry["order_amplitudes_N"]) == {"25", "50", "75"}
    assert data["settings"]["speed_fractions"] == list(SPEEDS)


def test_cli_runup_writes_waterfall_and_order_slices(tmp_path, capsys):
    figure, out = tmp_path / "w.png", tmp_path / "r.json"
    assert main(["runup", "wind_turbine", "--to", "800", "--ramp-time", "0.8", "--controlled",
                 "--waterfall", str(figure), "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["system"] == "original" and data["settings"]["controlled"]
    assert set(data["order_slices"]) == {"speed_rpm", "25", "50", "75"}
    assert data["metrics"]["order_peaks_N"]["25"] > 1e3
    assert figure.stat().st_size > 20_000
    assert "order 25 peak [kN] at [rpm]" in capsys.readouterr().out
    # a TMD behind an ideal speed source cannot act, and the output says so
    assert main(["runup", "wind_turbine", "--tmd", "--to", "600", "--ramp-time", "1.0"]) == 0
    assert "note: the ideal speed source holds" in capsys.readouterr().out


def test_cli_sweep_writes_json_and_plot(tmp_path, capsys):
    out, plot = tmp_path / "s.json", tmp_path / "s.svg"
    assert main(["sweep", "wind_turbine", "--tmd", "paper", "--speeds", "0.7,1", "--torques", "0.5,1",
                 "--workers", "1", "--no-progress", "--json", str(out), "--plot", str(plot)]) == 0
    data = json.loads(out.read_text())
    assert data["tmd"]["map"]["torque_Nm"] == [7500.0, 15000.0]
    assert len(data["tmd"]["contact_force_p2p_N"]) == 2
    assert plot.stat().st_size > 10_000
    assert "1000 rpm, 15000 Nm: contact-force p2p [kN]" in capsys.readouterr().out


@pytest.mark.parametrize("argv, message", [
    (["sweep", "wind_turbine", "--speeds", "0.5,-1"], "--speeds values must be > 0"),
    (["sweep", "wind_turbine", "--speeds", "0.5", "--workers", "0"], "workers = 0"),
    (["sweep", "wind_turbine", "--speeds", "0.5", "--plot", "p.txt"], "must end in .png or .svg"),
    (["runup", "wind_turbine", "--waterfall", "w.jpg"], "must end in .png or .svg"),
    (["runup", "wind_turbine", "--to", "100", "--ramp-time", "0.5"], "needs at least 4 revolutions"),
])
def test_cli_bad_values_exit_2_with_one_line(argv, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("pbmva: error:") and message in err
    assert not list(tmp_path.iterdir())


def _context(tmp_path, model, springs=None):
    ctx = StudyContext(tmp_path, True, 2, False, Report("test"), models={"wind_turbine": model})
    if springs is not None:
        ctx.results["pbmva_springs"] = list(springs)
    return ctx


def _text(report):
    return "\n".join(str(b[1]) if b[0] != "table" else "\n".join(" | ".join(r) for r in [b[1], *b[2]])
                     for b in report.blocks)


def test_reproduce_sections_write_their_files_and_print_the_results(model, springs, tmp_path):
    ctx = _context(tmp_path, model, springs)
    for section in study_comparison.SECTIONS + sweep_sections.SECTIONS:
        section(ctx)
    text = _text(ctx.report)
    for name in ["comparison_systems.json", "fig8c_validation_resonance.png", "runups.json", "sweep.json",
                 "fig9_order_slices.svg", "fig_p2p_vs_speed.png", "fig_speed_torque_map.svg", "active_low_speed.json",
                 *[f"fig9_waterfall_{n}.{s}" for n in SYSTEM_NAMES for s in ("png", "svg")]]:
        assert (tmp_path / name).stat().st_size > 1000, name
    assert all(path.exists() for path in ctx.report.figures())
    data = json.loads((tmp_path / "sweep.json").read_text())
    assert all(set(data[n]) >= {"speed_rpm", "contact_force_p2p_N", "map"} for n in SYSTEM_NAMES)
    assert "The PBMVA lowers the contact-force p2p against the original at every speed of the sweep" in text
    assert "tmd lowers order 25 at its tuning speed 1000 rpm" in text
    verdict = sweeps.absorber_verdict(ctx.results["comparison_sweep"], "tmd")
    if verdict["worse_p2p_speeds_rpm"]:
        assert "tmd lowers order 25" in text and "its contact-force p2p is above the original" in text
    else:
        assert "this sweep found no speed where its contact-force p2p is above the original's" in text
    assert "2-DOF peak amplification" in text and "9.52" in text and "3.51" in text
    assert "The active variant lowers the mesh-order ripple against the plain PBMVA at every speed tried" in text
    assert "the same system: the largest p2p difference" in text
    assert "the influence-coefficient solve of the hot start" in text


def test_sections_design_a_pbmva_when_the_design_study_did_not(model, tmp_path):
    ctx = _context(tmp_path, model)
    study_comparison.section_comparison_systems(ctx)
    assert len(ctx.results["pbmva_springs"]) == 3
    assert "designed by this section" in _text(ctx.report)

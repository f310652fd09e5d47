"""Saved results round-trip: Result (NPZ and JSON), sweeps, run-up analyses and design tables;
other format versions and damaged files give one clear ValueError."""

import dataclasses
import json
import math

import numpy as np
import pytest

import pbmva_exudyn as pv
from pbmva_exudyn.analysis.analysis_files import load_runup, load_sweep, orders_only, save_runup, save_sweep
from pbmva_exudyn.analysis.runup import runup_analysis
from pbmva_exudyn.analysis.sweeps import Sweep
from pbmva_exudyn.drivetrain.description import components as c
from pbmva_exudyn.drivetrain.files.result_files import (decode_description, drivetrain_hash, encode_description,
                                                  read_result_document)
from pbmva_exudyn.file_format import FORMAT_VERSION
from pbmva_exudyn.files import write_json
from pbmva_exudyn.study.table_files import load_table, save_table


@pytest.fixture(scope="module")
def model():
    return pv.load_model("wind_turbine")


@pytest.fixture(scope="module")
def absorbed(model):
    """A nominal run with a PBMVA spring and a TMD: every kind of time history."""
    plant = model.drivetrain.replace(add=(pv.MagneticSpring("n25", "fast", 1218.0, 25, -1.021, 0.01),
                                          pv.TunedMassDamper("tmd", "fast", 0.05, 2e5, 500.0)))
    return pv.nominal(plant, model.operating_point, model.controller)


def _relative_equal(a, b):
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_relative_equal(a[k], b[k]) for k in a)
    if isinstance(a, float):
        return math.isclose(a, b, rel_tol=1e-12, abs_tol=1e-300)
    return a == b


def test_result_round_trip_gives_the_saved_metrics(absorbed, tmp_path):
    path = tmp_path / "run.npz"
    absorbed.save(path)
    loaded = pv.Result.load(path)
    assert _relative_equal(loaded.metrics(), absorbed.metrics())
    assert loaded.drivetrain == absorbed.drivetrain and loaded.meshes == absorbed.meshes
    assert loaded.initial == absorbed.initial and loaded.settings == absorbed.settings
    assert (loaded.scenario, loaded.drive_shaft, loaded.window) == (absorbed.scenario, absorbed.drive_shaft,
                                                                    absorbed.window)
    for key, values in absorbed.arrays().items():
        np.testing.assert_array_equal(loaded.arrays()[key], values)
    payload = read_result_document(path)["result"]
    assert payload["units"]["absorber_torque/fast"] == "Nm" and payload["units"]["angles/tmd"] == "rad"
    assert payload["metrics"]["stage"] == json.loads(json.dumps(absorbed.metrics()))
    assert payload["drivetrain_hash"] == drivetrain_hash(absorbed.drivetrain)


def test_runup_result_round_trip(model, tmp_path):
    r = pv.runup(model.drivetrain, model.operating_point, pv.RunupSettings(300 * pv.RPM, 0.2))
    r.save(tmp_path / "runup")  # no suffix: still one file of that name
    loaded = pv.Result.load(tmp_path / "runup")
    assert loaded.drivetrain.of_type(c.SpeedSource) and _relative_equal(loaded.metrics(), r.metrics())


def test_every_element_type_round_trips():
    g = pv.GearGeometry(teeth=25, module=0.008, face_width=0.02, helix_angle=0.1, profile_shift=0.2)
    dt = pv.Drivetrain("all", (
        pv.Gear("p", "a", g), pv.Gear("w", "b", dataclasses.replace(g, teeth=60), inertia=2.0),
        pv.Inertia("i", "c", 3.0), pv.ShaftSpring("s", "b", "c", 1e6, 10.0),
        pv.GearMesh("m", "p", "w", 0.1, contact_ratio=1.6, backlash=1e-5, damping_basis="shafts"),
        pv.SpeedSource("src", "a", pv.SpeedProfile.ramp(100.0, 2.0)),
        pv.SpeedController("ctl", "a", pv.SpeedProfile.constant(50.0), kp=3.0),
        pv.LoadTorque("load", "c", 10.0, times=(0.0, 1.0), torques=(0.0, 10.0)),
        pv.MagneticSpring("n25", "a", 100.0, 25, 0.5, 0.01), pv.TunedMassDamper("tmd", "a", 0.1, 1e4, 5.0),
        pv.ActiveRippleCancellation("act", "a", (25, 50), (10.0, 5.0), (0.1, 0.2), 50.0)), "every element")
    encoded = json.loads(json.dumps(encode_description(dt)))
    assert {e["type"] for e in encoded["elements"]} == {type(e).__name__ for e in dt.elements}
    rebuilt = decode_description(encoded)
    assert rebuilt == dt and hash(rebuilt) == hash(dt) and drivetrain_hash(rebuilt) == drivetrain_hash(dt)


def test_json_result_keeps_the_header_alone(absorbed, tmp_path):
    path = tmp_path / "run.json"
    absorbed.save(path)
    assert path.stat().st_size < 8000
    assert read_result_document(path)["result"]["window_s"] == list(absorbed.window)
    with pytest.raises(ValueError, match="without time histories"):
        pv.Result.load(path)


def _rewrite_npz_header(path, change):
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files}
    doc = json.loads(str(arrays.pop("header")[()]))
    change(doc)
    np.savez_compressed(path, header=np.array(json.dumps(doc)), **arrays)


def test_other_format_versions_and_damaged_files(absorbed, tmp_path):
    path = tmp_path / "run.npz"
    absorbed.save(path)
    _rewrite_npz_header(path, lambda doc: doc["header"].update(format_version=FORMAT_VERSION + 1))
    with pytest.raises(ValueError, match=rf"run.npz: format_version = {FORMAT_VERSION + 1}: .* reads result files"):
        pv.Result.load(path)
    absorbed.save(path)
    _rewrite_npz_header(path, lambda doc: doc["result"].pop("meshes"))
    with pytest.raises(ValueError, match=r"run.npz: meshes: missing from this result file \(format version 1\)"):
        pv.Result.load(path)
    absorbed.save(path)
    _rewrite_npz_header(path, lambda doc: doc["result"]["drivetrain"].update(name="edited"))
    with pytest.raises(ValueError, match="drivetrain_hash: does not match"):
        pv.Result.load(path)
    np.savez_compressed(tmp_path / "plain.npz", **absorbed.arrays())
    with pytest.raises(ValueError, match=r"plain.npz: header: missing"):
        pv.Result.load(tmp_path / "plain.npz")
    (tmp_path / "text.npz").write_text("not a zip")
    with pytest.raises(ValueError, match="text.npz: not a result file"):
        pv.Result.load(tmp_path / "text.npz")
    with pytest.raises(ValueError, match="absent.npz: cannot be read"):
        pv.Result.load(tmp_path / "absent.npz")


def test_a_changed_mesh_resolution_is_warned(absorbed, tmp_path):
    path = tmp_path / "run.npz"
    absorbed.save(path)
    _rewrite_npz_header(path, lambda doc: doc["result"]["meshes"][0].update(damping_Ns_per_m=1.0))
    changed = r"mesh 'stage' resolves differently .*\(damping_Ns_per_m 4\d+\.\d+, saved 1\): metrics\(\)"
    with pytest.warns(UserWarning, match=changed):
        pv.Result.load(path)


def test_saving_is_atomic(absorbed, tmp_path, monkeypatch):
    path = tmp_path / "run.npz"
    absorbed.save(path)
    before = path.read_bytes()

    def fail(*args, **kwargs):
        raise RuntimeError("disk full")
    monkeypatch.setattr(np, "savez_compressed", fail)
    with pytest.raises(RuntimeError):
        absorbed.save(path)
    assert path.read_bytes() == before and [p.name for p in tmp_path.iterdir()] == ["run.npz"]


def test_sweep_round_trip_and_headerless_file(tmp_path):
    point = {"speed_rpm": 500.0, "load_torque_Nm": 15e3, "retried": False, "error": None,
             "contact_force_p2p_N": 3.6e4, "order_amplitudes_N": {"25": 4e3, "50": 1.2e4}}
    failed = {**point, "speed_rpm": 1000.0, "retried": True, "error": "Newton", "contact_force_p2p_N": math.nan,
              "order_amplitudes_N": None}
    sweep = Sweep((0.5, 1.0), (1.0,), 1000 * pv.RPM, 15e3, {"original": [[point, failed]]}, 1.5, "ProcessPool")
    save_sweep(sweep, tmp_path / "sweep.json")
    loaded = load_sweep(tmp_path / "sweep.json")
    assert loaded.nominal_speed == sweep.nominal_speed
    assert json.dumps(loaded.to_json()) == json.dumps(sweep.to_json())
    write_json(tmp_path / "old.json", {"model": "wind_turbine", **sweep.to_json()})
    assert json.dumps(load_sweep(tmp_path / "old.json").to_json()) == json.dumps(sweep.to_json())
    write_json(tmp_path / "bad.json", {"settings": {"speed_fractions": [1.0]}})
    with pytest.raises(ValueError, match=r"bad.json: nominal_speed_rpm: missing from this sweep file"):
        load_sweep(tmp_path / "bad.json")


def _assert_maps_equal(a, b):
    for name in ("speed_rpm", "orders", "amplitude"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))


def test_runup_round_trip_full_and_orders_only(model, tmp_path):
    a = runup_analysis("original", model.drivetrain, model.operating_point, pv.RunupSettings(600 * pv.RPM, 0.6),
                       model.controller)
    save_runup(a, tmp_path / "full.json")
    loaded = load_runup(tmp_path / "full.json")
    for name in ("order_map", "binned"):
        _assert_maps_equal(getattr(loaded, name), getattr(a, name))
    for name in ("speed_rpm", "frequency", "amplitude", "time"):
        np.testing.assert_array_equal(getattr(loaded.frequency_map, name), getattr(a.frequency_map, name))
    assert (loaded.name, loaded.orders, loaded.metrics, loaded.settings) == (a.name, a.orders, a.metrics, a.settings)
    save_runup(orders_only(a), tmp_path / "slices.json")
    small = load_runup(tmp_path / "slices.json")
    assert (tmp_path / "slices.json").stat().st_size < 8000 and small.frequency_map is None
    assert all(np.array_equal(small.slices()[o], v) for o, v in a.slices().items())
    # the headerless file of `pbmva runup --json`
    write_json(tmp_path / "old.json", {"model": "wind_turbine", "note": "", **a.to_json()})
    old = load_runup(tmp_path / "old.json")
    assert old.orders == a.orders and all(np.array_equal(old.slices()[o], v) for o, v in a.slices().items())
    _assert_maps_equal(old.binned, a.binned)


def test_design_table_round_trip_and_headerless_file(tmp_path):
    rows = [{"orders": [25, 50], "amplitudes_Nm": [1200.0, 300.0], "reduction_percent": 62.5, "backend": "scipy"}]
    save_table(rows, tmp_path / "table.json")
    assert load_table(tmp_path / "table.json") == rows
    write_json(tmp_path / "old.json", rows)
    assert load_table(tmp_path / "old.json") == rows
    write_json(tmp_path / "sweep.json", {"header": {"kind": "sweep", "format_version": 1}, "sweep": {}})
    with pytest.raises(ValueError, match="sweep.json: kind = 'sweep': not a design_table file"):
        load_table(tmp_path / "sweep.json")
    write_json(tmp_path / "bad.json", [{"amplitudes_Nm": [1.0]}])
    with pytest.raises(ValueError, match="bad.json: orders: missing"):
        load_table(tmp_path / "bad.json")


@pytest.fixture(scope="module")
def two_stage():
    m = pv.load_model("two_stage_gearbox")
    return pv.nominal(m.drivetrain, m.operating_point, m.controller)


def test_a_compact_npz_keeps_the_metrics_and_both_sides_of_every_jump(two_stage, tmp_path):
    sizes = {}
    for keep in ("all", "window", "metrics"):
        two_stage.save(tmp_path / f"{keep}.npz", keep=keep)
        sizes[keep] = (tmp_path / f"{keep}.npz").stat().st_size
    two_stage.save(tmp_path / "header.json")
    # measured: 1.13 MB in full, 0.33 MB thinned to every 7th sample, 3 kB metrics only
    assert sizes["window"] < 0.4 * sizes["all"] and sizes["metrics"] < 5_000
    assert sizes["metrics"] < 2 * (tmp_path / "header.json").stat().st_size
    thin = pv.Result.load(tmp_path / "window.npz")
    assert thin.metrics("stage1") == two_stage.metrics("stage1") and thin.mesh_metrics() == two_stage.mesh_metrics()
    assert thin.time.size < 0.35 * two_stage.time.size and two_stage.plot_every() == 7
    for p in two_stage.meshes:
        k, kept = two_stage.in_window(), thin.in_window()
        full, stored = two_stage.contact_force[p.name][k], thin.contact_force[p.name][kept]
        # the stored samples hold the sampled extremes and, from the states on both sides of each
        # stiffness jump, the same forces at the jumps
        assert np.ptp(stored) == np.ptp(full)
        np.testing.assert_allclose(np.sort(thin.switch_forces(p.name)), np.sort(two_stage.switch_forces(p.name)),
                                   rtol=1e-12)
    with pytest.raises(ValueError, match="metrics.npz: a result file without time histories"):
        pv.Result.load(tmp_path / "metrics.npz")
    from pbmva_exudyn.study.check import check_files

    for path in ("window.npz", "metrics.npz"):
        assert check_files(tmp_path / path, tmp_path / "all.npz", rtol=0.0)[1]
    with pytest.raises(ValueError, match="keep = 'some': none of all, window, metrics"):
        two_stage.save(tmp_path / "x.npz", keep="some")
    with pytest.raises(ValueError, match="every = 0: must be a whole number >= 1"):
        two_stage.decimated(0)


def test_the_plot_of_a_long_window_has_a_zoom_of_a_few_mesh_periods(two_stage, absorbed):
    from pbmva_exudyn.drivetrain.results.plots import ZOOM_MESH_PERIODS

    fig = two_stage.plot()
    zoom = fig.axes[1]
    assert zoom.get_title() == f"Zoom: first {ZOOM_MESH_PERIODS} mesh periods" and len(fig.axes) == 4
    shown = zoom.get_lines()[0].get_xdata()
    period_ms = 1e3 / two_stage.mesh_frequency("stage1")
    assert shown[-1] == pytest.approx(ZOOM_MESH_PERIODS * period_ms, abs=2 * 1e3 * two_stage.settings["step_s"])
    # a window of 25 mesh periods (one wind-turbine revolution) gets its zoom too; a given axes none
    assert len(absorbed.plot().axes) == 2
    from matplotlib.figure import Figure

    assert len(absorbed.plot(ax=Figure().subplots()).axes) == 1

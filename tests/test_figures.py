"""What a reader of the study's figures and report relies on: one symmetric colour scale for the
absorbers' changes, no "-0" in a map, systems told apart where their lines coincide, waterfalls
that stay small as SVG and mark the mesh mode, validation plots with a zoom, legends, and a
report with a table of contents and no column of zeros."""

import re

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.collections import QuadMesh  # noqa: E402

from pbmva_exudyn.analysis import figures as cplots  # noqa: E402
from pbmva_exudyn.analysis.runup import analyse_runup, run_runup  # noqa: E402
from pbmva_exudyn.analysis.sweeps import Sweep  # noqa: E402
from pbmva_exudyn.drivetrain.results import plots  # noqa: E402
from pbmva_exudyn.drivetrain.solve import scenarios  # noqa: E402
from pbmva_exudyn.drivetrain.files.model_file import load_model  # noqa: E402
from pbmva_exudyn.drivetrain.plant.modal import linear_modes  # noqa: E402
from pbmva_exudyn.study.reproduce.report import Report, anchor  # noqa: E402

SYSTEMS = ("original", "pbmva", "pbmva_active", "tmd", "tmd_paper")
SPEEDS = (0.5, 0.6, 0.7, 0.8, 0.9, 1.0)
TORQUES = (0.5, 1.0)


@pytest.fixture
def drawn(monkeypatch):
    """The figures the plot functions save, kept for inspection after they are written."""
    figures = []
    save = plots.save_figure

    def keep(fig, path, formats=(".png",)):
        figures.append(fig)
        return save(fig, path, formats)

    monkeypatch.setattr(cplots, "save_figure", keep)
    return figures


@pytest.fixture(scope="module")
def sweep():
    """A synthetic sweep: pbmva_active equals pbmva above 600 rpm, tmd_paper a hair under the original
    (-0.3 %, which rounds to "-0") at 1000 rpm."""
    rng = np.random.default_rng(1)
    speeds = np.asarray(SPEEDS)
    original = 30e3 + 20e3 * np.exp(-((speeds - 0.8) / 0.1) ** 2)
    p2p = {"original": original, "pbmva": 0.5 * original, "tmd": original * (1 + rng.uniform(-0.6, 0.5, speeds.size))}
    p2p["pbmva_active"] = np.where(speeds > 0.6, p2p["pbmva"], 0.4 * original)
    p2p["tmd_paper"] = np.where(speeds == 1.0, 0.997 * original, p2p["tmd"] * 1.1)

    def point(name, i, j):
        value = TORQUES[i] * p2p[name][j]
        return {"contact_force_p2p_N": value, "order_amplitudes_N": {"25": 0.4 * value, "50": 0.1 * value}}

    points = {name: [[point(name, i, j) for j in range(len(SPEEDS))] for i in range(len(TORQUES))]
              for name in SYSTEMS}
    return Sweep(SPEEDS, TORQUES, 1000 * np.pi / 30, 15000.0, points)


@pytest.fixture(scope="module")
def model():
    return load_model("wind_turbine")


@pytest.fixture(scope="module")
def runup(model):
    """The study's PI-controlled run-up of the original system (full length: the largest waterfall)."""
    return run_runup(model.drivetrain, model.operating_point, model.runup, model.controller)


def _texts(fig):
    """Every string drawn in a figure: cell numbers, titles, labels, tick labels."""
    for ax in fig.axes:
        yield from (t.get_text() for t in ax.texts)
        yield from (t.get_text() for t in ax.get_xticklabels() + ax.get_yticklabels())
        yield ax.get_title()


def test_speed_torque_map_shares_one_symmetric_scale_and_prints_no_minus_zero(sweep, drawn, tmp_path):
    cplots.plot_speed_torque_map(sweep, tmp_path / "map.png", shaft="fast")
    (fig,) = drawn
    meshes = {ax.get_title(): next(c for c in ax.collections if isinstance(c, QuadMesh)) for ax in fig.axes
              if ax.get_title()}
    changes = [mesh for title, mesh in meshes.items() if "change" in title]
    assert len(changes) == len(SYSTEMS) - 1
    base = sweep.map("original", "contact_force_p2p_N")
    largest = max(np.abs(100 * (sweep.map(n, "contact_force_p2p_N") / base - 1)).max() for n in SYSTEMS[1:])
    for mesh in changes:
        assert mesh.norm is changes[0].norm
        assert (mesh.norm.vmin, mesh.norm.vmax) == pytest.approx((-largest, largest))
        assert mesh.cmap.name == "RdBu_r"
    texts = list(_texts(fig))
    assert not [t for t in texts if re.fullmatch(r"[-\u2212]0(\.0*)?", t)]
    # the -0.3 % cell is there and prints as 0
    tmd_paper = next(ax for ax in fig.axes if ax.get_title().startswith("tmd_paper"))
    assert "0" in [t.get_text() for t in tmd_paper.texts]
    assert cplots.cell_text(-0.4) == "0" and cplots.cell_text(float("nan")) == ""
    # at most two panels a row: the numbers stay readable where the HTML shrinks the figure
    assert len({round(ax.get_position().x0, 2) for ax in fig.axes if ax.get_title()}) == 2


def test_one_far_out_cell_does_not_set_the_map_colour_scale(sweep, drawn, tmp_path):
    """A design 391 % worse in one cell (as single_point at 3.75 kNm, 500 rpm): the scale comes from
    the other cells, that cell is outlined and the colour bar says so."""
    import copy

    far = copy.deepcopy(sweep)
    cell = far.points["tmd"][0][0]
    base = sweep.map("original", "contact_force_p2p_N")
    cell["contact_force_p2p_N"] = 4.91 * base[0, 0]
    cplots.plot_speed_torque_map(far, tmp_path / "map.png", shaft="fast")
    (fig,) = drawn
    changes = {ax.get_title().split(":")[0]: ax for ax in fig.axes if "change" in ax.get_title()}
    norm = next(c for c in changes["tmd"].collections if isinstance(c, QuadMesh)).norm
    rest = [100 * (far.map(n, "contact_force_p2p_N") / base - 1) for n in SYSTEMS[1:]]
    bulk = max(np.abs(np.where(np.isclose(r, 391.0), 0.0, r)).max() for r in rest)
    assert (norm.vmin, norm.vmax) == pytest.approx((-bulk, bulk)) and bulk < 100
    outlined = [t for ax in fig.axes for t in ax.texts if t.get_gid() == "outlier"]
    assert [t.get_text() for t in outlined] == ["391"] and outlined[0].get_bbox_patch() is not None
    bar = next(ax for ax in fig.axes if "p2p change" in ax.get_ylabel())
    assert f"outlined: beyond ±{bulk:.0f} %" in bar.get_ylabel()
    # a cell of -40 % is clearly blue, not washed out to near white as on a scale of +-391 %
    red, green, blue, _ = changes["tmd"].collections[0].cmap(norm(-40.0))
    assert blue > 0.7 and red < 0.6
    assert cplots.bulk_limit([[-20.0, -45.0, -70.0, -30.0, -60.0, -25.0, 391.0, -50.0]]) == 70.0


def test_p2p_figure_tells_coinciding_systems_apart(sweep, drawn, tmp_path):
    cplots.plot_p2p(sweep, tmp_path / "p2p.png", shaft="fast")
    (fig,) = drawn
    left, right = fig.axes
    for ax in (left, right):
        lines = {line.get_label(): line for line in ax.get_lines()}
        assert list(lines) == list(SYSTEMS)
        assert len({line.get_marker() for line in lines.values()}) == len(SYSTEMS)
        for pair in (("pbmva", "pbmva_active"), ("tmd", "tmd_paper")):
            a, b = (lines[n] for n in pair)
            assert a.get_markersize() > b.get_markersize() and a.get_linestyle() != b.get_linestyle()
        assert ax.get_xlabel() == "Fast-shaft speed [rpm]"
    assert "order-25 amplitude" in right.get_ylabel().lower() and right.get_title() == "Order-25 amplitude"
    # one legend, outside the axes
    assert len(fig.legends) == 1 and left.get_legend() is None and right.get_legend() is None


def test_waterfall_svg_is_small_rasterized_and_marks_the_mesh_mode(model, runup, drawn, tmp_path):
    analysis = analyse_runup(runup, "original")
    mode = float(linear_modes(model.drivetrain).natural_frequencies[-1])
    result = cplots.plot_waterfall(analysis, tmp_path / "waterfall", mode_frequencies_Hz=[mode])
    svg = next(p for p in result["paths"] if p.suffix == ".svg")
    assert svg.stat().st_size < 1_000_000
    assert "<image" in svg.read_text()
    ax = drawn[0].axes[0]
    (mesh,) = [c for c in ax.collections if isinstance(c, QuadMesh)]
    assert mesh.get_rasterized()
    assert ax.get_xlim() == (0.0, analysis.settings["end_speed_rpm"])
    assert ax.get_xlabel() == "Fast-shaft speed [rpm]"
    assert "peak per 10 Hz bin" in mesh.colorbar.ax.get_ylabel()
    # the mode line and the speed where order 25 meets it
    crossing = 60 * mode / analysis.orders[0]
    assert any(np.allclose(line.get_ydata(), mode) for line in ax.get_lines())
    assert any(np.allclose(line.get_xdata(), crossing) for line in ax.get_lines())
    assert any(f"{crossing:.0f} rpm" in t.get_text() for t in ax.texts)
    # the order lines span the whole speed axis, thin and half transparent
    orders = [line for line in ax.get_lines() if line.get_linestyle() == "--"]
    assert len(orders) == len(analysis.orders)
    for order, line in zip(analysis.orders, orders):
        assert tuple(line.get_xdata()) == (0.0, analysis.settings["end_speed_rpm"])
        assert line.get_linewidth() < 1.0 and line.get_alpha() < 1.0
        assert any(t.get_text() == f"order {order:g}" for t in ax.texts)


def test_runup_time_series_has_a_legend_of_force_and_speed(runup):
    fig = plots.plot_time_series(runup)
    legend = fig.axes[0].get_legend()
    assert [t.get_text() for t in legend.get_texts()] == ["contact force of mesh stage", "speed of the fast shaft"]


def test_validation_figure_zooms_on_mesh_periods_and_states_the_window(model):
    op = model.operating_point
    results = {"original": scenarios.nominal(model.drivetrain, op, model.controller)}
    fig = plots.plot_comparison(results, title="Nominal point")
    whole, zoom = fig.axes[:2]
    assert len(fig.axes) == 4 and "Zoom" in zoom.get_title()
    period_ms = 1e3 * 60 / (25 * op.speed_rpm)
    assert zoom.get_xlim()[1] == pytest.approx(plots.ZOOM_MESH_PERIODS * period_ms, rel=0.1)
    t0, t1 = results["original"].window
    assert whole.get_xlim()[1] >= t1 - t0 > 2 * zoom.get_xlim()[1] * 1e-3
    # the legend sits outside the axes and names the window
    assert all(ax.get_legend() is None for ax in fig.axes)
    (legend,) = fig.legends
    assert legend.get_title().get_text().startswith(f"evaluation window {t0:.3f}-{t1:.3f} s")


def test_report_has_contents_linking_every_heading_and_no_column_of_zeros():
    report = Report("Study")
    for heading in ("Stiffness (Fig. 3)", "Run-ups [rpm]", "Run-ups [rpm]", "Run"):
        report.heading(heading)
        report.paragraph("text")
    report.table(["system", "start [rpm]", "peak [kN]", "failed", "max|X1| [-]"],
                 [["original", "0.0", "24.16", "0", "3.5"], ["tmd", "-0.0", "0", "0", "9.5"]])
    md = report.markdown()
    headings = re.findall(r"^## (.+)$", md, re.M)
    links = re.findall(r"^- \[(.+)\]\[(.+)\]$", md, re.M)
    assert all(f"\n[{slug}]: #{slug}\n" in md for _, slug in links)
    taken = set()
    assert [(text.replace("\\", ""), slug) for text, slug in links] == [(h, anchor(h, taken)) for h in headings]
    assert len({slug for _, slug in links}) == len(headings) == 4
    # cells split at the pipes that are not escaped
    rows = [[cell.strip() for cell in re.split(r"(?<!\\)\|", line)[1:-1]] for line in md.splitlines()
            if line.startswith("| ")]
    assert rows[0] == ["system", "peak [kN]", "max\\|X1\\| [-]"] and all(len(row) == 3 for row in rows)
    assert not [column for column in zip(*rows[1:]) if all(re.fullmatch(r"[-+]?0(\.0*)?", c) for c in column)]
    assert "Left out, 0 in every row: start [rpm], failed." in md
    page = report.html()
    for _, slug in links:
        assert f'<a href="#{slug}">' in page and f'<h2 id="{slug}">' in page


def _sixdof_data(low_speed_peak=1.0):
    """Numbers of the shape of ``sixdof.json``: three systems on four bearings, a run-up of four bins
    whose first bin ``pbmva_6dof`` multiplies by ``low_speed_peak``, a transfer-path sweep from 0."""
    bearings = ("HS-A", "HS-B", "IMS-A", "IMS-B")
    nominal = {s: {"bearings": {b: {"radial_p2p_N": v * (1 + i)} for i, b in enumerate(bearings)}}
               for s, v in (("original", 8e3), ("pbmva_1dof", 4e3), ("pbmva_6dof", 3e3))}
    runup = {s: {"speed_rpm": [250.0, 500.0, 750.0, 1000.0], **{b: [v] * 4 for b in bearings}}
             for s, v in (("original", 18e3), ("pbmva_1dof", 9e3), ("pbmva_6dof", 8e3))}
    runup["pbmva_6dof"]["IMS-A"] = [8e3 * low_speed_peak, 8e3, 8e3, 8e3]
    transfer = [{"factor": f, "path_share": 0.003 * f} for f in (0.0, 0.25, 0.5, 1.0, 2.0, 5.0, 20.0)]
    return {"nominal": nominal, "runup": runup, "transfer_path": transfer}


def _figure_of(monkeypatch, module, plot, *args):
    figures = []
    monkeypatch.setattr(plots, "save_figure", lambda fig, path, formats=(".png",): figures.append(fig) or [path])
    plot(*args)
    return figures[0]


def test_sixdof_figure_legend_clear_of_the_bars_every_factor_ticked_and_the_peak_named(monkeypatch, tmp_path):
    from pbmva_exudyn.study.reproduce import sixdof_study

    fig = _figure_of(monkeypatch, sixdof_study, sixdof_study.plot_sixdof, _sixdof_data(), tmp_path / "a.png")
    bars, runup, path = fig.axes
    assert bars.get_legend() is None and runup.get_legend() is None and len(fig.legends) == 1
    assert [t.get_text() for t in path.get_xticklabels()] == ["0", "0.25", "0.5", "1", "2", "5", "20"]
    assert len(runup.texts) == 0  # no PBMVA above the original: nothing to say
    fig = _figure_of(monkeypatch, sixdof_study, sixdof_study.plot_sixdof, _sixdof_data(9.4), tmp_path / "b.png")
    (note,) = fig.axes[1].texts
    assert note.get_text().startswith("pbmva_6dof peak 75 kN at 250 rpm,\n4.2x the original there")


def test_helical_figure_titles_every_panel_and_names_both_units(monkeypatch, tmp_path):
    from pbmva_exudyn.study.reproduce import helical_study

    rows = [{"helix_angle_deg": a, "orders": orders, "original_p2p_N": 36e3 - 400 * a, "reduction_percent": r,
             "reduction_N": r * (360 - 4 * a)} for a in (0.0, 10.0) for orders, r in (([25], 60.0), ([25, 50], 65.0))]
    fig = _figure_of(monkeypatch, helical_study, helical_study.plot_helical, rows, tmp_path / "h.png")
    assert all(ax.get_title() for ax in fig.axes)
    assert fig.axes[1].get_ylabel() == "reduction [% of the original p2p]"
    assert fig.axes[2].get_ylabel() == "original minus PBMVA p2p [kN]"
    (legend,) = fig.legends
    assert [t.get_text() for t in legend.get_texts()] == ["original (no absorber)", "PBMVA orders 25",
                                                         "PBMVA orders 25+50"]


def test_stiffness_figure_starts_and_ends_clear_of_a_jump(model):
    fig = plots.plot_mesh_stiffness(model.drivetrain)
    ax = fig.axes[0]
    k_m = ax.get_lines()[0].get_ydata()
    # both ends lie on the flat single-contact stiffness, not half-way up a jump
    single = np.min(k_m)
    assert k_m[0] == pytest.approx(k_m[-1], rel=1e-6) and k_m[0] < single * 1.02
    legend = ax.get_legend()
    assert legend.get_bbox_to_anchor().y0 < ax.get_window_extent().y0


def test_nrel_figure_has_every_mesh_and_marks_the_resolved_orders(monkeypatch, tmp_path):
    from pbmva_exudyn.study.reproduce import nrel_study

    names = ["stage3", *(f"stage{s}.{m}-planet{n}" for s in (1, 2) for n in (1, 2, 3) for m in ("sun", "ring"))]
    meshes = {n: {"contact_force_mean_N": 3e5, "contact_force_p2p_N": 2e5,
                  "order_amplitudes_N": {"24": 9.3e4} if n == "stage3" else None} for n in names}
    data = {"nominal": {"meshes": meshes, "order_shaft": "generator", "revolutions": 2},
            "first_orders": {n: 24.0 if n == "stage3" else 0.58 if "stage1" in n else 3.81 for n in names}}
    fig = _figure_of(monkeypatch, nrel_study, nrel_study.plot_nrel, data, tmp_path / "n.png")
    forces, orders = fig.axes
    assert len(forces.patches) == 2 * 13 and [t.get_text() for t in forces.get_xticklabels()] == names
    assert [t.get_text() for t in orders.texts] == ["93.0 kN"]
    assert "not resolved in 2 revolutions" in [t.get_text() for t in orders.get_legend().get_texts()]


def test_modes_plot_shows_every_modes_energy_shares(tmp_path, capsys):
    from pbmva_exudyn.cli import main
    from pbmva_exudyn.drivetrain.plant.mode_table import mode_table

    assert main(["modes", "nrel_5mw_gearbox", "--plot", str(tmp_path / "modes.png")]) == 0
    assert (tmp_path / "modes.png").stat().st_size > 20_000
    capsys.readouterr()
    table = mode_table(load_model("nrel_5mw_gearbox").drivetrain)
    fig = plots.plot_mode_shares(table)
    kinetic, strain = fig.axes[:2]
    shares = kinetic.get_images()[0].get_array()
    # a mode's kinetic energy is all in its coordinates, its strain energy all in its elements
    np.testing.assert_allclose(shares.sum(axis=1), 100.0, rtol=1e-9)
    np.testing.assert_allclose(strain.get_images()[0].get_array()[1:].sum(axis=1), 100.0, rtol=1e-9)
    assert len(kinetic.get_yticklabels()) == len(table.modes) == 14
    # the double planet modes of stage 1 (551 Hz) live on its planets and its planet meshes
    row = next(i for i, m in enumerate(table.modes) if abs(m.natural_frequency - 551) < 1)
    columns = [t.get_text() for t in kinetic.get_xticklabels()]
    planets = [columns.index(f"stage1.planet{n}") for n in (1, 2, 3)]
    assert shares[row, planets].sum() > 95

"""Campbell diagram at 6 DOF: gyroscopic terms against the disc's closed form, whirl, order lines, CLI."""

import json
import math

import numpy as np
import pytest

from pbmva_exudyn.cli import main
from pbmva_exudyn.drivetrain.description import components as c
from pbmva_exudyn.drivetrain.description.settings import RPM
from pbmva_exudyn.drivetrain.files.model_file import load_model
from pbmva_exudyn.drivetrain.plant.campbell import campbell, campbell_modes
from pbmva_exudyn.drivetrain.plant.lateral_model import gyroscopic_matrix, sixdof_linear_model, sixdof_mode_table
from pbmva_exudyn.gears.geometry import GearGeometry

DENSITY, WIDTH, SPAN, RADIAL = 7700.0, 0.02, 0.3, 5e8


def disc_pair():
    """Two spur discs, each at the middle of a symmetric pair of bearings (no tilting stiffness): the
    mesh acts at the discs' centre planes, so each disc's tilting is its own two-coordinate problem."""
    elements = []
    for shaft, teeth in (("fast", 25), ("slow", 120)):
        geometry = GearGeometry(teeth, 0.008, WIDTH, density=DENSITY)
        elements.append(c.Gear(f"{shaft}_gear", shaft, geometry))
        for name, s, axial in (("A", -SPAN / 2, 1e8), ("B", SPAN / 2, 0.0)):
            elements.append(c.Bearing(f"{shaft}_{name}", shaft, RADIAL, position=s, axial_stiffness=axial))
    elements.append(c.GearMesh("mesh", "fast_gear", "slow_gear", 0.05))
    return c.Drivetrain("discs", tuple(elements))


def whirl_closed_form(teeth, spin):
    """Forward and backward whirl of a rigid disc (pitch radius, solid) on two bearings a span apart [Hz]:
    ``J_d w^2 -+ J_p W w - k_t = 0``, ``k_t = 2 k (L / 2)^2``, ``J_p = m r^2 / 2``, ``J_d = m (3 r^2 + b^2) / 12``."""
    r = teeth * 0.008 / 2
    m = DENSITY * math.pi * WIDTH * r**2
    j_p, j_d, k_t = m * r**2 / 2, m * (3 * r**2 + WIDTH**2) / 12, 2 * RADIAL * (SPAN / 2) ** 2
    root = math.sqrt((j_p * spin) ** 2 + 4 * j_d * k_t)
    return (j_p * spin + root) / (2 * j_d) / (2 * math.pi), (-j_p * spin + root) / (2 * j_d) / (2 * math.pi)


@pytest.mark.parametrize("speed_rpm", [3000.0, 30000.0])
def test_disc_whirl_follows_the_closed_form_with_polar_inertia(speed_rpm):
    point = campbell_modes(disc_pair(), "fast", speed_rpm)
    for teeth, spin in ((25, speed_rpm * RPM), (120, speed_rpm * RPM * 25 / 120)):
        forward, backward = whirl_closed_form(teeth, spin)
        for expected, whirl in ((forward, "forward"), (backward, "backward")):
            mode = min(point.modes, key=lambda m: abs(m.natural_frequency - expected))
            assert mode.natural_frequency == pytest.approx(expected, rel=1e-9)
            assert mode.whirl == whirl and abs(mode.whirl_measure) == pytest.approx(1.0, rel=1e-6)
        assert forward > backward


def test_zero_speed_is_pbmva_modes_at_six_dof():
    for name in ("models/wind_turbine_bearings.toml", "models/lin_parker_1999.toml"):
        dt = load_model(name).drivetrain
        table = [m.natural_frequency for m in sixdof_mode_table(dt).modes]
        point = campbell_modes(dt, dt.shafts[0], 0.0)
        assert [m.natural_frequency for m in point.modes] == pytest.approx(table, rel=1e-9, abs=1e-6)
        assert {m.whirl for m in point.modes} == {"none"}


def test_gyroscopic_matrix_is_skew_and_scales_with_speed():
    dt = load_model("models/wind_turbine_bearings.toml").drivetrain
    g = gyroscopic_matrix(dt, "fast")
    assert np.array_equal(g, -g.T) and np.count_nonzero(g) == 4
    # the slow shaft's entry is its blank's polar inertia at its speed, the other sense (external mesh)
    names = sixdof_linear_model(dt).names
    slow = g[names.index("slow.tilt_x"), names.index("slow.tilt_y")]
    fast = g[names.index("fast.tilt_x"), names.index("fast.tilt_y")]
    assert slow / fast == pytest.approx(-(120 / 25) ** 4 * 25 / 120, rel=1e-12)


def test_crossings_of_a_speed_independent_mode_are_where_the_order_reaches_it():
    dt = load_model("models/wind_turbine_bearings.toml").drivetrain
    diagram = campbell(dt, "fast", np.linspace(0.0, 1500.0, 7))
    flat = [x for x in diagram.crossings if x["whirl"] == "none"]
    assert flat
    for x in flat:
        f = diagram.points[0].modes[x["mode"] - 1].natural_frequency
        mesh_frequency = x["harmonic"] * 25 * x["speed_rpm"] / 60
        assert mesh_frequency == pytest.approx(x["frequency_Hz"], rel=1e-12)
        assert x["frequency_Hz"] == pytest.approx(f, rel=1e-4)
    # every line meets every mode below its top frequency once: modes rise at most slightly with speed
    top = diagram.points[-1]
    for line in diagram.lines:
        below = sum(0 < m.natural_frequency < line.frequency(top.speed_rpm) for m in top.modes)
        assert sum(1 for x in diagram.crossings if (x["mesh"], x["harmonic"]) == (line.mesh, line.harmonic)) == below


def test_cli_writes_the_diagram(tmp_path, capsys):
    out = tmp_path / "campbell.json"
    assert main(["campbell", "wind_turbine_bearings", "--speeds", "0,500,1000", "--json", str(out), "--plot",
                 str(tmp_path / "campbell.png")]) == 0
    data = json.loads(out.read_text())
    assert [p["speed_rpm"] for p in data["points"]] == [0.0, 500.0, 1000.0]
    modes = data["points"][2]["modes"]
    assert {m["whirl"] for m in modes} == {"forward", "backward", "none"}
    assert all({"natural_frequency_Hz", "whirl"} <= set(m) for m in modes)
    assert data["crossings"] and {"mesh", "harmonic", "mode", "speed_rpm", "frequency_Hz", "whirl"} <= set(
        data["crossings"][0])
    assert (tmp_path / "campbell.png").stat().st_size > 0
    assert "Campbell diagram (6 DOF)" in capsys.readouterr().out


@pytest.mark.parametrize("argv, message", [
    (["campbell", "wind_turbine_bearings", "--speeds", "500,0"], "--speeds '500,0': must be rising"),
    (["campbell", "wind_turbine_bearings", "--speeds", "0,fast"], "--speeds '0,fast': must be numbers"),
    (["campbell", "wind_turbine_bearings", "--speeds", "0,,500"], "--speeds '0,,500': item 2 is empty"),
    (["campbell", "wind_turbine", "--speeds", "0,500"], "its bearings do not hold shaft"),
])
def test_cli_bad_input_is_one_line(argv, message, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err

"""Planetary stages at 6 DOF: Lin and Parker's planar model against their published example, and the NREL
5 MW gearbox at 6 DOF on its bearings.

Lin and Parker, "Analytical characterization of the unique properties of planetary gear free
vibration", J. Vib. Acoust. 121 (1999) 316-321: the natural frequencies of their example system
(Table 1) for 3, 4 and 5 planets, and the three kinds of mode they prove (rotational modes:
single, the central members only turn; translational modes: double, the central members only
translate; planet modes: N - 3 fold, the central members stay still).
"""

import dataclasses
import json
import math

import numpy as np
import pytest
import scipy.linalg

from pbmva_exudyn.drivetrain.description import components as c
from pbmva_exudyn.drivetrain.files.model_file import load_model, parse_model
from pbmva_exudyn.drivetrain.files.model_schema import ModelFileError
from pbmva_exudyn.drivetrain.plant.lateral_model import (check_sixdof, sixdof_linear_model, sixdof_mode_table,
                                                         static_support_forces)
from pbmva_exudyn.drivetrain.plant.modal import linear_model, linear_modes
from pbmva_exudyn.drivetrain.plant.plant import resolve

MODEL = "models/lin_parker_1999.toml"

# Lin and Parker 1999, Table 2 (natural frequencies [Hz] of the Table 1 system), as transcribed in
# gfsReboucas/Drivetrain-python, tests/test_lin_parker_1999.py (commit 03030f8): rotational modes,
# translational modes (each twice), planet modes (each N - 3 times)
ROTATIONAL = {3: (0.0, 1475.7, 1930.3, 2658.3, 7462.8, 11775.3),
              4: (0.0, 1536.6, 1970.6, 2625.7, 7773.6, 13071.1),
              5: (0.0, 1567.4, 2006.1, 2614.8, 8065.4, 14253.1)}
TRANSLATIONAL = {3: (743.2, 1102.4, 1896.0, 2276.4, 6986.3, 9647.9),
                 4: (727.0, 1091.0, 1892.8, 2342.5, 7189.9, 10437.6),
                 5: (710.0, 1072.0, 1888.1, 2425.3, 7382.4, 11172.3)}
PLANET = (1808.2, 5963.8, 6981.7)
CENTRAL = ("sun", "carrier", "stage.ring")


def stage_drivetrain(planets: int) -> c.Drivetrain:
    dt = load_model(MODEL).drivetrain
    stage = dataclasses.replace(dt["stage"], planets=planets)
    return dataclasses.replace(dt, elements=(stage,))


def published(planets: int) -> list:
    """``(frequency [Hz], kind)`` of every published mode, with its multiplicity."""
    modes = [(f, "rotational") for f in ROTATIONAL[planets]]
    modes += [(f, "translational") for f in TRANSLATIONAL[planets] for _ in range(2)]
    modes += [(f, "planet") for f in PLANET for _ in range(planets - 3)]
    return sorted(modes)


def undamped_modes(dt):
    model = sixdof_linear_model(dt)
    omega2, shapes = scipy.linalg.eigh(model.stiffness, model.mass)
    return model, np.sqrt(np.clip(omega2, 0.0, None)) / (2 * math.pi), shapes


def kind_of(model, shape) -> str:
    """Lin and Parker's kind of a mode shape, from the central members' motion."""
    part = {name: abs(value) for name, value in zip(model.names, shape / np.max(np.abs(shape)))}
    turns = max(part[name] for name in ("sun", "carrier", "stage.ring.spin"))
    moves = max(part[f"{body}.{q}"] for body in CENTRAL for q in "xy")
    if turns < 1e-8 and moves < 1e-8:
        return "planet"
    return "rotational" if moves < 1e-8 else "translational" if turns < 1e-8 else "mixed"


@pytest.mark.parametrize("planets", [3, 4, 5])
def test_natural_frequencies_and_kinds_match_lin_parker_1999(planets):
    model, frequencies, shapes = undamped_modes(stage_drivetrain(planets))
    expected = published(planets)
    assert len(frequencies) == len(expected) == 9 + 3 * planets
    for f, shape, (f_paper, kind) in zip(frequencies, shapes.T, expected):
        assert f == pytest.approx(f_paper, rel=1e-3, abs=1e-3)
        assert kind_of(model, shape) == kind


@pytest.mark.parametrize("planets", [3, 4, 5])
def test_multiplicities_are_lin_parkers(planets):
    _, frequencies, _ = undamped_modes(stage_drivetrain(planets))
    elastic = frequencies[1:]
    groups = np.split(elastic, np.flatnonzero(np.diff(elastic) > 1e-6 * elastic[1:]) + 1)
    counts = sorted(len(g) for g in groups)
    # rotational modes single, translational double, planet modes N - 3 fold (N = 4: single)
    rotational, translational, planet = 5, 6, 3 * (planets > 3)
    expected = ([1] * (rotational + (planet if planets == 4 else 0)) + [2] * (translational + (planet if planets == 5
                                                                                                 else 0)))
    assert counts == sorted(expected)


def test_pbmva_modes_table_of_the_model_file_is_the_published_one():
    model = load_model(MODEL)
    assert model.dofs == 6
    table = sixdof_mode_table(model.drivetrain)
    f = np.array([m.natural_frequency for m in table.modes])
    paper = np.array([value for value, _ in published(4)])
    assert np.max(np.abs(f[1:] / paper[1:] - 1)) < 1e-3
    assert f[0] == pytest.approx(0.0, abs=1e-6)


def test_stiff_bearings_give_the_torsional_levels_modes():
    # the torsional level holds every centre on the axis and the ring at angle 0: bearings and the
    # ring's support 1e6 times the meshes' stiffness leave its modes as the 6-DOF model's lowest
    stage = stage_drivetrain(4)["stage"]
    stiff = {f"{b}_bearing_stiffness": 5e14 for b in ("sun", "ring", "carrier", "planet")}
    stiff["support_stiffness"] = 5e14 * stage.ring.base_radius**2
    dt = c.Drivetrain("stiff", (dataclasses.replace(stage, **stiff),))
    torsional = linear_modes(dt).natural_frequencies
    _, frequencies, _ = undamped_modes(dt)
    assert frequencies[: torsional.size] == pytest.approx(torsional, rel=1e-4, abs=1e-3)
    assert frequencies[torsional.size] > 50 * torsional[-1]


def test_static_bearing_forces_follow_the_torque_balance():
    # a sun torque T (positive sense) with the carrier held: each planet takes F = T / (N rb_s) at
    # both meshes (its spin balance), both pushing it forward, so its pin takes 2 F cos(alpha) along
    # the positive tangent and their radial parts cancel; by symmetry the central bearings carry
    # nothing; the planets turn the ring backwards against its support: -N F rb_r
    dt = stage_drivetrain(4)
    stage = dt["stage"]
    torque = 1000.0
    forces = static_support_forces(dt, "carrier", {"sun": torque})
    mesh_force = torque / (4 * stage.sun.base_radius)
    alpha = math.radians(24.6)
    for n, psi in enumerate(stage.angles, start=1):
        force = forces[f"stage.planet{n}_bearing"]
        tangent = np.array([-math.sin(psi), math.cos(psi)])
        assert force @ tangent == pytest.approx(2 * mesh_force * math.cos(alpha), rel=1e-9)
        assert abs(force @ np.array([math.cos(psi), math.sin(psi)])) < 1e-9 * mesh_force
    for member in ("sun", "ring", "carrier"):
        assert np.linalg.norm(forces[f"stage.{member}_bearing"]) < 1e-9 * mesh_force
    assert forces["stage.ring_support"][0] == pytest.approx(-4 * mesh_force * stage.ring.base_radius, rel=1e-9)


def test_planet_mass_moves_with_the_carrier_spin():
    # kinetic energy of a rigid turn of the carrier with its planets riding on their pins: the
    # torsional level's carrier inertia (with N m_p a^2), whatever the planets' bearings
    dt = stage_drivetrain(4)
    model = sixdof_linear_model(dt)
    turn = np.zeros(len(model.names))
    turn[model.names.index("carrier")] = 1.0
    assert turn @ model.mass @ turn == pytest.approx(resolve(dt).inertias["carrier"], rel=1e-12)
    # a carrier translation drags its planets: N m_p more than the carrier's own mass
    shift = np.zeros(len(model.names))
    shift[model.names.index("carrier.x")] = 1.0
    assert shift @ model.mass @ shift == pytest.approx(5.43 + 4 * 0.66, rel=1e-12)


def test_the_time_domain_refuses_a_planetary_stage_in_one_line():
    dt = stage_drivetrain(4)
    check_sixdof(dt, time_domain=False)
    with pytest.raises(c.DrivetrainError) as err:
        check_sixdof(dt)
    assert len(str(err.value).splitlines()) == 1 and "time domain" in str(err.value)


def test_a_member_with_a_bearing_needs_a_mass_in_one_line():
    text = open(MODEL).read().replace("ring_mass_kg = 2.35\n", "")
    with pytest.raises(ModelFileError) as err:
        parse_model(text, "lp.toml")
    message = str(err.value)
    assert len(message.splitlines()) == 1 and "planetary[0].ring_mass_kg" in message


def test_a_negative_bearing_stiffness_is_named_at_its_key():
    text = open(MODEL).read().replace("planet_bearing_stiffness_N_per_m = 1e8",
                                      "planet_bearing_stiffness_N_per_m = -1.0")
    with pytest.raises(ModelFileError) as err:
        parse_model(text, "lp.toml")
    assert "planetary[0].planet_bearing_stiffness_N_per_m" in str(err.value)


def nrel():
    return load_model("models/nrel_5mw_gearbox.toml").drivetrain


def test_nrel_gearbox_on_stiff_bearings_gives_its_torsional_modes():
    # every bearing of the 6-DOF data (planar stages and stage 3) made rigid: the 14 torsional modes
    # are the 6-DOF model's lowest, the lateral ones far above
    def rigid(e):
        if isinstance(e, c.Bearing):
            return dataclasses.replace(e, radial_stiffness=1e14 + 1e5 * e.radial_stiffness, axial_stiffness=1e14,
                                       tilting_stiffness=1e13)
        if isinstance(e, c.PlanetaryStage):
            return dataclasses.replace(e, **{f"{b}_bearing_stiffness": 1e15 for b in ("sun", "carrier", "planet")})
        return e

    dt = nrel()
    stiff = dataclasses.replace(dt, elements=tuple(rigid(e) for e in dt.elements))
    torsional = linear_model(stiff)
    expected = np.sqrt(np.clip(scipy.linalg.eigh(torsional.stiffness, torsional.mass, eigvals_only=True), 0, None))
    _, frequencies, _ = undamped_modes(stiff)
    n = len(torsional.names)
    assert frequencies[1:n] == pytest.approx(expected[1:] / (2 * math.pi), rel=2e-5)
    assert frequencies[n] > 20 * frequencies[n - 1]


def test_nrel_planet_bearings_carry_the_carrier_torque():
    # rated torque through the gearbox with the rotor held: the planet pins of each stage carry the
    # carrier's torque, a sum_n t_n . F_n = T_c, equally shared; the carriers' own bearings nothing
    dt = nrel()
    rated = 3945990.3
    forces = static_support_forces(dt, "rotor", {"generator": rated / (4625 / 48)})
    for name, carrier_torque in (("stage1", rated), ("stage2", rated / (1 + 56 / 19))):
        stage = dt[name]
        tangential = [forces[f"{name}.planet{n + 1}_bearing"] @ np.array([-math.sin(psi), math.cos(psi)])
                      for n, psi in enumerate(stage.angles)]
        assert stage.centre_distance * sum(tangential) == pytest.approx(carrier_torque, rel=1e-6)
        assert tangential == pytest.approx([carrier_torque / (3 * stage.centre_distance)] * 3, rel=1e-6)
        assert np.linalg.norm(forces[f"{name}.carrier_bearing"]) < 1e-6 * carrier_torque


def test_cli_modes_of_the_model_file_and_the_refused_run(tmp_path, capsys):
    from pbmva_exudyn.cli import main

    out = tmp_path / "modes.json"
    assert main(["modes", "lin_parker_1999", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["dofs"] == 6
    f = [m["natural_frequency_Hz"] for m in data["modes"]]
    assert f[1:] == pytest.approx([value for value, _ in published(4)][1:], rel=1e-3)
    capsys.readouterr()
    assert main(["simulate", "lin_parker_1999"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "the 6-DOF time domain takes no planetary stage" in err


def test_a_floating_sun_on_one_planet_has_no_static_equilibrium_in_one_line():
    stage = stage_drivetrain(4)["stage"]
    one = dataclasses.replace(stage, planets=1, sun_bearing_stiffness=0.0)
    with pytest.raises(ValueError) as err:
        static_support_forces(c.Drivetrain("one", (one,)), "carrier", {"sun": 1.0})
    assert len(str(err.value).splitlines()) == 1 and "no static equilibrium" in str(err.value)


def test_the_other_flank_mirrors_the_stage():
    # power in through the carrier loads the other flanks: every line of action mirrored about its
    # planet's radius, which for equally spaced planets is the stage mirrored about the x axis, so the
    # frequencies stay and the shapes mirror
    dt = stage_drivetrain(4)
    other = dataclasses.replace(dt, elements=(dataclasses.replace(dt["stage"], driving="carrier"),))
    _, frequencies, _ = undamped_modes(dt)
    _, mirrored, _ = undamped_modes(other)
    assert mirrored == pytest.approx(frequencies, rel=1e-9, abs=1e-3)
    # the same frequencies from other matrices: the y rows of the lines of action change sign
    assert not np.allclose(sixdof_linear_model(other).stiffness, sixdof_linear_model(dt).stiffness)


def test_a_star_stage_on_stiff_bearings_gives_its_torsional_modes():
    # carrier fixed on a torsional support, ring free: the fixed member's spin joins the lateral
    # coordinates with the planets' mass coupling; rigid bearings and support give the torsional modes
    stage = stage_drivetrain(4)["stage"]
    star = dataclasses.replace(stage, fixed="carrier", carrier_shaft=None, ring_shaft="ring", ring_inertia=0.05,
                               **{f"{b}_bearing_stiffness": 5e14 for b in ("sun", "ring", "carrier", "planet")},
                               support_stiffness=5e14 * stage.centre_distance**2)
    dt = c.Drivetrain("star", (star,))
    torsional = linear_model(dt)
    expected = np.sqrt(np.clip(scipy.linalg.eigh(torsional.stiffness, torsional.mass, eigvals_only=True), 0, None))
    _, frequencies, _ = undamped_modes(dt)
    assert frequencies[: expected.size] == pytest.approx(expected / (2 * math.pi), rel=1e-4, abs=1e-3)
    # a turn of the held carrier on its support moves its planets' mass: its inertia with N m_p a^2
    model = sixdof_linear_model(dt)
    turn = np.zeros(len(model.names))
    turn[model.names.index("stage.carrier.spin")] = 1.0
    assert turn @ model.mass @ turn == pytest.approx(star.body_inertia("carrier"), rel=1e-12)


def test_only_the_mode_that_strains_nothing_is_called_rigid_body():
    # the planet mode at 5964 Hz spreads its strain below the 20 % of a dominant element; the table used to
    # call it a rigid-body mode
    table = sixdof_mode_table(load_model(MODEL).drivetrain)
    rows = table.format().splitlines()[1:]
    rigid = [row for row in rows if "rigid-body" in row]
    assert len(rigid) == 1 and [m.natural_frequency for m in table.modes if not m.strain_shares] == [0.0]
    assert all(row.split()[1] == "0" for row in rigid)

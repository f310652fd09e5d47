"""The magnet sizing model (absorbers/magnets/geometry.py), the envelope and the orders that reach a mesh."""

import dataclasses
import json
import logging
import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from pbmva_exudyn.absorbers.designs import PbmvaDesign, read_absorber, save_absorber
from pbmva_exudyn.absorbers.design_options import OptionError, default_orders, model_orders, order_warnings
from pbmva_exudyn.absorbers.magnets.geometry import (MAX_ENERGY_DENSITY, NDFEB_DENSITY, PAPER_GEOMETRY, STEEL_DENSITY,
                                                     Envelope, MagnetGeometry, size_spring)
from pbmva_exudyn.absorbers.magnets.magnetic_spring import rotor_inertia
from pbmva_exudyn.absorbers.optimization import optimize
from pbmva_exudyn.drivetrain.files.model_file import load_model


def test_hand_checked_spring_of_the_order_25_design():
    """A = 1237 Nm, n = 25, k_AR = 1, k_t = 0.1, k_b = 1, worked by hand from the stated geometry."""
    volume = 2 * 1237 / (25 * 403.8e3)  # 2.4507e-4 m^3
    # V / 2 = pi L (r^2 - (0.9 r)^2) = pi r^3 (1 - 0.81): r = (V / (2 pi 0.19))^(1/3)
    r = (volume / (2 * math.pi * 0.19)) ** (1 / 3)
    assert r == pytest.approx(0.058991, abs=1e-6)
    r_i, r_b = 0.9 * r, 0.8 * r
    inertia = math.pi * r / 2 * (7550 * (r**4 - r_i**4) + 7850 * (r_i**4 - r_b**4))
    outer = r * math.sqrt(1 + 0.19) + 0.1 * r
    s = size_spring(1237.0, 25)
    assert s.magnet_volume == pytest.approx(volume, rel=1e-12)
    assert s.magnet_mass == pytest.approx(7550 * volume, rel=1e-12) == pytest.approx(1.8503, abs=1e-4)
    assert (s.air_gap_radius, s.axial_length, s.magnet_thickness) == pytest.approx((r, r, 0.1 * r), rel=1e-12)
    assert s.outer_radius == pytest.approx(outer, rel=1e-12)
    assert s.rotor_inertia == pytest.approx(inertia, rel=1e-12) == pytest.approx(5.085e-3, rel=1e-3)
    # the printed eq. 11 is the inertia of a solid cylinder of the whole volume, one radius short
    r_c = (volume / math.pi) ** (1 / 3)
    # (to the 2.8e-4 by which 2.93 rounds 2 pi^(1/3) = 2.9292)
    assert rotor_inertia(1237.0, 25) * r_c == pytest.approx(7550 * volume * r_c**2 / 2, rel=3e-4)


@given(st.floats(1.0, 1e5), st.integers(1, 300), st.floats(0.1, 10.0), st.floats(0.02, 0.45),
       st.floats(0.0, 1.0))
def test_mass_volume_and_length_laws(amplitude, n, k_ar, k_t, k_b):
    if k_t * (1 + k_b) >= 1:
        return
    g = MagnetGeometry(thickness_ratio=k_t, back_iron_ratio=k_b)
    s = size_spring(amplitude, n, k_ar, g)
    volume = 2 * amplitude / (n * MAX_ENERGY_DENSITY)
    assert s.magnet_mass == pytest.approx(NDFEB_DENSITY * volume, rel=1e-12)
    assert s.axial_length == pytest.approx(k_ar * s.air_gap_radius, rel=1e-12)
    r, t = s.air_gap_radius, s.magnet_thickness
    # rotor and stator rings hold half the volume each
    assert math.pi * s.axial_length * (r**2 - (r - t) ** 2) == pytest.approx(volume / 2, rel=1e-9)
    r_s = s.outer_radius - k_b * t
    assert math.pi * s.axial_length * (r_s**2 - r**2) == pytest.approx(volume / 2, rel=1e-9)
    # the inertia is kg m^2: twice the amplitude is twice the volume, 2^(5/3) the inertia
    assert size_spring(2 * amplitude, n, k_ar, g).rotor_inertia == pytest.approx(2 ** (5 / 3) * s.rotor_inertia,
                                                                                rel=1e-9)


def test_bad_geometry_names_the_parameter():
    with pytest.raises(ValueError, match="inertia_model"):
        MagnetGeometry("solid")
    with pytest.raises(ValueError, match="past the axis"):
        MagnetGeometry(thickness_ratio=0.5, back_iron_ratio=1.0)
    with pytest.raises(ValueError, match="iron_density"):
        MagnetGeometry(iron_density=0.0)
    assert STEEL_DENSITY == 7850.0


def test_design_file_carries_every_spring_size_and_round_trips(tmp_path):
    design = PbmvaDesign.from_parameters("fast", [25, 75], [1237.0, 2400.0], [0.1, 0.2])
    path = tmp_path / "a.json"
    save_absorber(design, path)
    data = json.loads(path.read_text())
    for spring in data["springs"]:
        for key in ("magnet_volume_m3", "magnet_mass_kg", "air_gap_radius_m", "axial_length_m",
                    "rotor_inertia_kg_m2"):
            assert spring[key] > 0
    assert data["magnet_mass_kg"] == pytest.approx(sum(s["magnet_mass_kg"] for s in data["springs"]))
    assert read_absorber(path) == design
    data["springs"][0]["magnet_mass_kg"] *= 1.01
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError, match=r"springs\[0\].magnet_mass_kg"):
        read_absorber(path)
    paper = PbmvaDesign.from_parameters("fast", [25], [1237.0], [0.1], geometry=PAPER_GEOMETRY)
    assert paper.springs[0].rotor_inertia == rotor_inertia(1237.0, 25)
    assert paper.springs[0].size == design.springs[0].size


def test_envelope_limits_and_fit():
    g = MagnetGeometry()
    e = Envelope(radius=0.05, length=0.08)
    for n in (25, 50):
        a = e.max_amplitude(n, 1.0, g)
        assert size_spring(a, n, 1.0, g).outer_radius == pytest.approx(0.05, rel=1e-8)
    fitted = e.fit((25, 50), (5000.0, 5000.0), 1.0, g)
    sizes = [size_spring(a, n) for n, a in zip((25, 50), fitted)]
    assert max(s.outer_radius for s in sizes) <= 0.05 * (1 + 1e-9)
    assert sum(s.axial_length for s in sizes) <= 0.08 * (1 + 1e-9)
    assert e.active((25, 50), fitted, 1.0, g) in ("length", "radius+length")
    assert Envelope().fit((25,), (1e6,)) == (1e6,)


@pytest.fixture(scope="module")
def wind():
    return load_model("models/wind_turbine.toml")


def test_a_design_in_an_envelope_of_0_7_times_its_air_gap_radius_stays_inside_and_reduces_less(wind):
    free = optimize(wind, combinations=[(25,)], budget=16, progress=False).best
    radius = 0.7 * free.design.springs[0].size.air_gap_radius
    ab = dataclasses.replace(wind.absorber, envelope_radius=radius)
    tight = optimize(dataclasses.replace(wind, absorber=ab), combinations=[(25,)], budget=16, progress=False).best
    print(f"free: {free.reduction_percent:.1f} % at r = {1e3 * radius / 0.7:.1f} mm; in {1e3 * radius:.1f} mm: "
          f"{tight.reduction_percent:.1f} %, A = {tight.design.amplitudes[0]:.0f} Nm")
    assert tight.design.outer_radius <= radius * (1 + 1e-9)
    assert 0.0 <= tight.reduction_percent < free.reduction_percent - 5.0


def test_an_order_that_reaches_no_mesh_is_named_and_its_design_is_no_worse_than_none(caplog):
    model = load_model("models/two_stage_gearbox.toml")
    assert order_warnings(model.drivetrain, "middle", [19, 38, 63]) == []
    with caplog.at_level(logging.WARNING):
        result = optimize(model, orders=[17], budget=8, progress=False)
    assert any("order 17 reaches no mesh" in r.getMessage() for r in caplog.records)
    assert result.warnings and "order 17" in result.warnings[0]
    print(result.best.message, result.best.reduction_percent)
    assert result.best.reduction_percent >= 0.0


def test_default_orders_are_the_mesh_order_and_its_harmonics_or_say_where_they_are_whole():
    model = load_model("models/two_stage_gearbox.toml")
    assert default_orders(model.drivetrain, "middle") == (63, 126, 189)
    assert default_orders(model.drivetrain, "motor", "stage1") == (21, 42, 63)
    with pytest.raises(OptionError, match=r"stage2: 6.333 here, whole on middle \(19\), output \(76\)"):
        default_orders(model.drivetrain, "motor", "stage2")
    bare = dataclasses.replace(model, absorber=dataclasses.replace(model.absorber, orders=()))
    assert model_orders(bare, "stage2") == (19, 38, 57)


def test_a_spring_on_a_bore_keeps_its_radius_and_takes_thinner_magnets():
    """On the NREL high-speed shaft (radius 166.5 mm) the free spring of 5 kNm at order 24 (r = 95 mm)
    cannot sit: the rotor iron clears the bore at r = 166.5 / 0.8 mm and the magnets are thinner."""
    bore = MagnetGeometry(bore_radius=0.1665)
    free, ring = size_spring(5000.0, 24), size_spring(5000.0, 24, 0.25, bore)
    assert free.air_gap_radius < 0.1665
    r = 0.1665 / 0.8
    length = 0.25 * r
    volume = 2 * 5000 / (24 * 403.8e3)
    t = r - math.sqrt(r**2 - volume / (2 * math.pi * length))
    assert (ring.air_gap_radius, ring.axial_length, ring.magnet_thickness) == pytest.approx((r, length, t), rel=1e-12)
    assert ring.magnet_thickness < 0.1 * r and ring.magnet_mass == pytest.approx(free.magnet_mass)
    assert ring.air_gap_radius - 2 * ring.magnet_thickness >= 0.1665
    assert ring.outer_radius == pytest.approx(math.sqrt(r**2 + volume / (2 * math.pi * length)) + t, rel=1e-12)
    # a length the bore's smallest spring does not fit in leaves no spring
    assert Envelope(length=0.5 * length).max_amplitude(24, 0.25, bore) == 0.0


def test_on_the_nrel_gearbox_the_hss_reaches_stage_3_and_a_carrier_its_planet_meshes():
    """With the ring fixed, a planet mesh runs ring-teeth cycles per carrier turn (56 and 93); stage 3's order is
    the pinion's 24 teeth on the HSS and the wheel's 95 on the IMS; no planet mesh order is whole on the HSS."""
    from pbmva_exudyn.study.reproduce.industrial_study import reach_rows

    rows = {(shaft, mesh): (order, whole) for shaft, mesh, order, whole in
            reach_rows(load_model("models/nrel_5mw_gearbox.toml").drivetrain)}
    assert rows["hss", "stage3"] == ("24", "yes") and rows["wheel3", "stage3"] == ("95", "yes")
    assert rows["carrier1", "stage1.ring-planet"] == ("56", "yes")
    assert rows["carrier2", "stage2.sun-planet"] == ("93", "yes")
    assert all(whole == "no" for (shaft, mesh), (_, whole) in rows.items() if shaft == "hss" and mesh != "stage3")

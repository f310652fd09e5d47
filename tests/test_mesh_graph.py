"""The generalized mesh: a fixed-axis pair through the 2-or-3-coordinate methods, by hand."""

import math
import runpy
from pathlib import Path

import numpy as np
import pytest

from pbmva_exudyn.drivetrain.plant.plant import resolve

EXAMPLE = runpy.run_path(str(Path(__file__).resolve().parents[1] / "examples" / "two_stage_gearbox.py"))
PLANT = resolve(EXAMPLE["two_stage_gearbox"]())


def test_a_fixed_axis_mesh_spans_its_two_shafts_with_the_base_radii():
    p = PLANT.mesh("stage2")
    assert p.shafts == ("middle", "output") and p.levers == (p.driver_radius, -p.driven_radius)
    q = {"middle": 0.3, "output": -0.1, "input": 5.0}
    assert p.deflection(q) == p.driver_radius * 0.3 + p.driven_radius * 0.1
    assert p.deflection(0.3, -0.1) == p.deflection(q)
    assert p.mesh_position(q) == pytest.approx(19 * 0.3 / (2 * math.pi), rel=1e-15)
    assert p.generalized_forces(2.0) == [-2.0 * p.driver_radius, 2.0 * p.driven_radius]


def test_mesh_cycles_per_revolution_of_any_shaft():
    # stage 2 turns 19 mesh cycles per middle revolution, the middle shaft a third of the input's
    assert PLANT.mesh("stage2").cycles_per_revolution(PLANT.speed_ratios("input")) == pytest.approx(19 / 3, rel=1e-12)
    assert PLANT.mesh("stage1").cycles_per_revolution(PLANT.speed_ratios("output")) == pytest.approx(21 * 12, rel=1e-12)


def test_lever_vector_leaves_held_coordinates_out():
    p = PLANT.mesh("stage1")
    v = p.lever_vector({"middle": 0, "motor": 1}, 2)
    assert np.array_equal(v, [-p.driven_radius, 0.0])

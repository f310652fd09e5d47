"""Golden outputs: fresh runs of the shipped models against tests/reference/, at tolerances
that a real change of the physics or the numerics breaks.

The references are recorded by ``tests/reference/record.py`` (on purpose, never by a test);
the runs are those of ``tests/golden_cases.py`` (about 2 s in all). The tolerances, by group
of metrics (names as in :mod:`pbmva_exudyn.study.check`):

- ``p2p``: contact-force p2p (exact-jump and sampled), extremes, rms, transmitted-torque p2p,
  transmission-error p2p, contact-loss share: 0.5 %;
- ``mean``: mean contact force and transmitted torque (the torque balance): 0.1 %;
- ``orders``: order amplitudes (and the sweep's order ripple and drive acceleration): 1 %;
- ``run``: the numbers of the run, exact but for rounding (1e-6): window length, step,
  steps, settling time, controller gains. They catch what the metrics hardly see: a window of
  2 revolutions instead of 1 moves the p2p by 0.01 % and the order amplitudes by 0.5 % at
  most, twice the controller's K_i the p2p by 0.2 % and the order amplitudes by 0.4 %;
- Table 3 (order 25 alone, budget 40): reduction 0.5 points, amplitude 1 %, phase 0.02 rad,
  original p2p 0.5 %, evaluations exact;
- run-up: contact-force extremes 0.5 %, order peaks 1 %, the speeds of the peaks 1 % (the
  order-map blocks lie 2-11 % apart in speed at the peaks: a peak moved by one block fails),
  its settings 1e-6.
"""

import functools
import os
import sys

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from golden_cases import CASES, REFERENCE  # noqa: E402

from pbmva_exudyn.study.check import compare, read_metrics  # noqa: E402
from pbmva_exudyn.testing import assert_matches  # noqa: E402

P2P = ["contact_force_p2p_N", "contact_force_p2p_sampled_N", "contact_force_min_N", "contact_force_max_N",
       "contact_force_rms_N", "transmitted_torque_p2p_Nm", "transmission_error_p2p_m", "contact_loss_fraction"]
MEAN = ["contact_force_mean_N", "transmitted_torque_mean_Nm"]
NOMINAL = {"p2p": (P2P, 0.005, 0.0), "mean": (MEAN, 0.001, 0.0), "orders": (["order_amplitudes_N"], 0.01, 0.0),
           "run": (["window_s", "settings"], 1e-6, 0.0)}

TOLERANCES = {
    "nominal_wind_turbine.json": NOMINAL,
    "nominal_reference_gear_pair.json": NOMINAL,
    "table3_order25.json": {"reduction": (["reduction_percent"], 0.0, 0.5), "amplitude": (["amplitudes_Nm"], 0.01, 0.0),
                            "phase": (["phases_rad"], 0.0, 0.02), "original": (["original_cost"], 0.005, 0.0),
                            "evaluations": (["evaluations"], 0.0, 0.0)},
    "sweep_wind_turbine.json": {
        "p2p": (P2P, 0.005, 0.0), "mean": (MEAN, 0.001, 0.0),
        "orders": (["order_amplitudes_N", "order_ripple_rms_N", "drive_acceleration_p2p_rad_s2"], 0.01, 0.0),
        "run": (["speed_rpm", "load_torque_Nm", "step_s"], 1e-6, 0.0)},
    "runup_wind_turbine.json": {
        "extremes": (["contact_force_max_N", "contact_force_min_N", "contact_loss_fraction"], 0.005, 0.0),
        "orders": (["order_peaks_N"], 0.01, 0.0),
        "peak_speeds": (["order_peak_speeds_rpm", "contact_force_max_speed_rpm"], 0.01, 0.0),
        "run": (["settings"], 1e-6, 0.0)},
}
"""Reference file -> group -> (metric names, rtol, atol)."""


@functools.cache
def fresh(name):
    """The run of a reference, once per test session."""
    return CASES[name][0]()


@pytest.mark.parametrize("name, group", [(n, g) for n, groups in TOLERANCES.items() for g in groups])
def test_fresh_run_matches_reference(name, group):
    metrics, rtol, atol = TOLERANCES[name][group]
    assert_matches(fresh(name), REFERENCE / name, rtol, metrics, atol=atol)


@pytest.mark.parametrize("name", TOLERANCES)
def test_every_reference_metric_has_a_tolerance(name):
    path = REFERENCE / name
    covered = {r["metric"] for metrics, _, _ in TOLERANCES[name].values() for r in compare(path, path, metrics=metrics)}
    assert set(read_metrics(path)[1]) - covered == set()


def test_every_reference_is_tested():
    assert set(TOLERANCES) == set(CASES) == {p.name for p in REFERENCE.glob("*.json")}

"""The steady state on the torus of the excitation phases (drivetrain/solve/steady_state.py): its start is
periodic under exudyn, its p2p is the long exudyn run's, the periodic start's harmonics have the right phase,
and the defaults of the pair, the two-stage example and the NREL 5 MW gearbox agree with long references."""

import math

import numpy as np
import pytest

from pbmva_exudyn.drivetrain.files.model_file import load_model
from pbmva_exudyn.drivetrain.plant.plant import resolve
from pbmva_exudyn.drivetrain.solve.periodic_start import periodic_start
from pbmva_exudyn.drivetrain.solve.scenarios import nominal, nominal_drivetrain, settling_time
from pbmva_exudyn.drivetrain.solve.steady_state import _phases, torus_steady_state

PAIR = load_model("models/wind_turbine.toml")
TWO_STAGE = load_model("models/two_stage_gearbox.toml")
NREL = load_model("models/nrel_5mw_gearbox.toml")


def _torus(model):
    dt, gains = nominal_drivetrain(model.drivetrain, model.operating_point, model.controller)
    pi = (gains["kp_Nms_per_rad"], gains["ki_Nm_per_rad"])
    return dt, pi, torus_steady_state(dt, model.operating_point.drive_shaft, model.operating_point.speed, pi)


def _periodicity_defect(model, start, periods, period):
    """Largest change of a coordinate (its angle less the rigid rotation, its speed) after one period of the
    response, run by exudyn from ``start`` with no settling, over its swing in that period [-]."""
    op = model.operating_point
    r = nominal(model.drivetrain, op, model.controller, revolutions=periods, settle_time=0.0, start=start)
    ratios = resolve(r.drivetrain).speed_ratios(r.drive_shaft)
    worst = 0.0
    for s in r.angles:
        for x in (r.angles[s] - ratios[s] * op.speed * r.time, r.speeds[s]):
            first = r.time <= period
            worst = max(worst, abs(np.interp(period, r.time, x) - x[0]) / np.ptp(x[first]))
    return worst


def test_torus_start_is_periodic_on_the_pair():
    # one revolution (0.06 s, 25 mesh cycles) is the period; the torus start comes back to within 0.5 % of
    # each coordinate's swing (the controller settles 7e-7 rad of the drive's offset), the first-order start of
    # periodic_start to 22 % (its controller preload ignores the start's offset from the static angle)
    period = 2 * math.pi / PAIR.operating_point.speed
    assert _periodicity_defect(PAIR, "torus", 2, period) < 0.01
    assert _periodicity_defect(PAIR, "linear", 2, period) > 0.05


def test_torus_start_is_periodic_on_the_two_stage_example():
    # the meshes are 63 and 19 times 8.333 Hz: one torus phase of period 0.12 s (3 motor revolutions), whose
    # state comes back to 1.0 % of each swing (the linear start: 15 %), though the 140 Hz mode at zeta 0.007
    # rings for seconds
    (phase,), _ = _phases(resolve(_torus(TWO_STAGE)[0]), TWO_STAGE.operating_point.drive_shaft, ())
    assert phase == pytest.approx(1 / 3)  # cycles per motor revolution
    assert _periodicity_defect(TWO_STAGE, "torus", 6, 0.12) < 0.015


def test_periodic_start_harmonics_have_the_phase_of_the_torus_solution():
    # periodic_start is the first-order part of the torus solution (K_ave for K_m in the response): its speed
    # swing at t = 0 lies within 11 % of the torus one on the pair (0.74 against 0.67 rad/s on the fast shaft),
    # 20 % on the NREL gearbox, whose meshes start at positions 0.002-0.669 (the pair's at 0, where the phase's
    # sign does not show); with the sign of the harmonics' phase flipped, NREL's is 31 % off. (The two-stage
    # example's is 140 % off: the ripple's second order matters near its 140 Hz mode.)
    for model, tolerance in ((PAIR, 0.15), (NREL, 0.25)):
        dt, pi, torus = _torus(model)
        op = model.operating_point
        linear = periodic_start(dt, op.drive_shaft, op.speed, pi)
        exact = torus.state()
        swing = np.array([exact.speeds[s] - torus.static.speeds[s] for s in torus.names])
        first = np.array([linear.speeds[s] - torus.static.speeds[s] for s in torus.names])
        assert np.linalg.norm(first - swing) < tolerance * np.linalg.norm(swing), model.name


def test_torus_p2p_of_the_pair_is_the_long_exudyn_run():
    # the default nominal run reads one period from the periodic start after settling: 35887.2 N, a
    # 64-revolution run after 10x the decay time 35887.4 N; the torus model's exact-jump extremes give
    # 35944.6 N, the mesh position taken as the rigid rotation's (+0.16 %)
    _, _, torus = _torus(PAIR)
    run = nominal(PAIR.drivetrain, PAIR.operating_point, PAIR.controller)
    extremes = torus.force_extremes()["stage"]
    metrics = run.metrics()
    assert extremes.p2p == pytest.approx(metrics["contact_force_p2p_N"], rel=0.003)
    assert extremes.maximum == pytest.approx(metrics["contact_force_max_N"], rel=0.002)
    assert extremes.minimum == pytest.approx(metrics["contact_force_min_N"], rel=0.003)
    # the first mesh order over all time, against the run's order analysis
    harmonics = torus.order_amplitudes("stage")
    assert harmonics[1] == pytest.approx(metrics["order_amplitudes_N"]["25"], rel=0.01)


def test_first_revolution_from_the_torus_start_is_the_settled_window():
    for model in (PAIR, TWO_STAGE):
        first = nominal(model.drivetrain, model.operating_point, model.controller, settle_time=0.0, start="torus")
        settled = nominal(model.drivetrain, model.operating_point, model.controller)
        for name, m in settled.mesh_metrics().items():
            assert first.metrics(name)["contact_force_p2p_N"] == pytest.approx(m["contact_force_p2p_N"],
                                                                               rel=0.01), (model.name, name)


def test_nrel_torus_has_the_three_stage_frequencies_and_equal_planets():
    _, _, torus = _torus(NREL)
    assert sorted(torus.frequencies) == pytest.approx([11.293, 74.033, 466.354], abs=1e-3)
    extremes = torus.force_extremes()
    # a planet's meshes are the first planet's shifted by a third of a mesh cycle: equal long-time p2p (the
    # stage-1 grid of 512 points holds them to 2 %, its 2048 to 0.2 %)
    for stage, tolerance in (("stage1", 0.025), ("stage2", 1e-6)):
        for flank in ("sun", "ring"):
            p2p = [extremes[f"{stage}.{flank}-planet{i}"].p2p for i in (1, 2, 3)]
            assert max(p2p) / min(p2p) - 1 < tolerance, (stage, flank, p2p)


def _long_reference(model, revolutions):
    """Per-mesh p2p of a run after 10x the slowest decay time, over ``revolutions`` and over their last half."""
    dt, _ = nominal_drivetrain(model.drivetrain, model.operating_point, model.controller)
    from pbmva_exudyn.drivetrain.solve.scenarios import SETTLING_DECAY

    settle = 10 * settling_time(dt, model.operating_point.drive_shaft) / SETTLING_DECAY
    from pbmva_exudyn.drivetrain.description.settings import SolverSettings

    r = nominal(model.drivetrain, model.operating_point, model.controller,
                SolverSettings(max_steps=1e9, max_memory=8e9), revolutions=revolutions, settle_time=settle)
    half = type(r)(**{**r.__dict__, "window": (0.5 * sum(r.window), r.window[1])})
    return ({p.name: r.metrics(p.name, orders=[])["contact_force_p2p_N"] for p in r.meshes},
            {p.name: half.metrics(p.name, orders=[])["contact_force_p2p_N"] for p in r.meshes})


@pytest.mark.slow
@pytest.mark.parametrize("model, revolutions", [(PAIR, 64), (TWO_STAGE, 60)], ids=["pair", "two_stage"])
def test_periodic_defaults_within_1_percent_of_a_long_reference(model, revolutions):
    # measured: pair 35887.2 against 35887.4 N; two-stage 3446.1 / 4990.3 against 3446.7 / 4990.9 N; the
    # reference's half window agrees with its whole to 1e-6
    full, half = _long_reference(model, revolutions)
    default = nominal(model.drivetrain, model.operating_point, model.controller)
    for name, p2p in full.items():
        assert half[name] == pytest.approx(p2p, rel=0.002), name
        assert default.metrics(name)["contact_force_p2p_N"] == pytest.approx(p2p, rel=0.01), name


@pytest.mark.slow
def test_nrel_default_estimate_against_a_long_reference():
    # 400 generator revolutions after 12.3 s of settling (about 200 s CPU): the window still grows (stage 3
    # 384.1 kN over its last 200, 390.2 kN over 400), so the reference is a lower bound of the long-time p2p
    # where it is not converged. The default (2 revolutions from the torus start, 2.2 s CPU) was within
    # -0.6..+1.8 % on 12 meshes, -8.1 % on the stage-2 sun-planet meshes; each within its error estimate,
    # and none then reported converged
    full, half = _long_reference(NREL, 400)
    default = nominal(NREL.drivetrain, NREL.operating_point, NREL.controller)
    for name, p2p in full.items():
        m = default.metrics(name, orders=[])
        assert abs(m["contact_force_p2p_N"] - p2p) <= m["contact_force_p2p_error_N"] + 0.002 * p2p, name
        assert m["p2p_converged"] == (m["contact_force_p2p_error_N"] <= 0.01 * m["contact_force_p2p_N"])
        assert m["contact_force_p2p_window_N"] <= m["contact_force_p2p_N"]


def test_nrel_default_reports_long_time_extremes_and_orders_on_their_whole_shaft():
    # 2 generator revolutions from the torus start: each mesh's p2p is the run's plus the model's window
    # deficit, with its error estimate; planet-mesh orders (0.58 and 3.8 per generator revolution) come from
    # the torus on the shaft where they are whole (stage 1: 56 a rotor revolution, the fixed ring's teeth)
    r = nominal(NREL.drivetrain, NREL.operating_point, NREL.controller)
    assert r.settings["settle_time_s"] == 0.0 and r.settings["revolutions"] == 2
    metrics = r.mesh_metrics()
    for name, m in metrics.items():
        assert m["contact_force_p2p_window_N"] < m["contact_force_p2p_N"], name
        assert 0 < m["contact_force_p2p_error_N"] < 0.15 * m["contact_force_p2p_N"], name
        assert "order_analysis_error" not in m, name
    planet = metrics["stage1.sun-planet1"]
    assert planet["order_shaft"] == "rotor" and list(planet["order_amplitudes_N"]) == ["56", "112", "168"]
    # stage 3 is whole on the generator: the window's order analysis (93.1 kN) and the torus's first harmonic
    # (96.2 kN) agree to 3.4 % (the second: 4.01 and 4.16 kN, the third 1.49 and 1.48 kN)
    stage3 = r.settings["steady_state"]["stage3"]["harmonic_amplitudes_N"]["1"]
    assert metrics["stage3"]["order_amplitudes_N"]["24"] == pytest.approx(stage3, rel=0.05)

"""PBMVA design over the operating map, the load-scheduled PBMVA and the load spectrum.

The default tests use a 2 x 2 grid (75 and 100 % speed, 50 and 100 % torque) and budgets of
14 evaluations (one map evaluation: 4 simulations of ~0.05 s); the slow test runs the quick
study's 3 x 3 grid. The numbers asserted are simulations of the wind-turbine model; the load
spectrum is checked against hand arithmetic and an independent integration with scipy.stats.
"""

import json
import math

import numpy as np
import pytest
import scipy.stats
from hypothesis import given, settings
from hypothesis import strategies as st

from pbmva_exudyn.absorbers.designs import PbmvaDesign, read_absorber, save_absorber
from pbmva_exudyn.absorbers.design_problem import simulate
from pbmva_exudyn.absorbers.evaluation_log import EvaluationLog, Evaluator
from pbmva_exudyn.absorbers.load_spectrum import (LoadSpectrum, check_grid, check_map_options, check_objective,
                                                  check_weights, read_load_spectrum, wind_load_spectrum)
from pbmva_exudyn.absorbers.map_design import design_schedule, map_cost, map_problem, point_tasks
from pbmva_exudyn.absorbers.optimization import optimize
from pbmva_exudyn.absorbers.scheduled import ScheduledPbmva
from pbmva_exudyn.drivetrain.files.model_file import load_model
from pbmva_exudyn.parallel import make_executor
from pbmva_exudyn.study.map_study import LOAD_SPECTRUM

SPEEDS, TORQUES = (0.75, 1.0), (0.5, 1.0)
BUDGET = 14

NEVER_WORSE_SHARE = 0.5
"""Share of the single-point design's nominal reduction the never-worse map design keeps at
least (measured: 0.55 on this grid and budget, see the test's print)."""


@pytest.fixture(scope="module")
def model():
    return load_model("wind_turbine")


@pytest.fixture(scope="module")
def single(model):
    """The single-point design of order 25 at 1000 rpm, 15 kNm, on a short budget."""
    return optimize(model, combinations=[(25,)], budget=BUDGET, progress=False).best.design


@pytest.fixture(scope="module")
def problem(model, single):
    return map_problem(model, SPEEDS, TORQUES, orders=single.orders)


def _map_ratios(problem, design):
    """p2p over the original per point, simulated again outside the optimizer."""
    return problem.ratios(problem.combine([simulate(*task) for task in point_tasks(problem, design)]))


def _design_on(model, problem, objective, never_worse, single):
    import dataclasses

    p = dataclasses.replace(problem, objective=objective, never_worse=never_worse)
    return optimize(model, combinations=[single.orders], budget=BUDGET, problem=p, given_starts=(single,),
                    progress=False)


def test_never_worse_design_is_nowhere_above_the_original_and_keeps_a_share_at_nominal(model, problem, single):
    result = _design_on(model, problem, "weighted", True, single)
    design = result.best.design
    ratios = _map_ratios(problem, design)
    single_ratios = _map_ratios(problem, single)
    nominal = problem.nominal_index
    print(f"\nnever-worse ratios {ratios.round(4)}, single-point {single_ratios.round(4)}")
    # the single-point design is above the original somewhere on this map: the constraint binds
    assert single_ratios.max() > 1.0
    assert np.all(ratios <= 1.0)
    assert result.best.cost == pytest.approx(np.dot(problem.weights, ratios), rel=1e-12)
    assert 1.0 - ratios[nominal] >= NEVER_WORSE_SHARE * (1.0 - single_ratios[nominal])


def test_minimax_worst_point_no_worse_than_the_single_point_designs(model, problem, single):
    result = _design_on(model, problem, "minimax", False, single)
    ratios, single_ratios = _map_ratios(problem, result.best.design), _map_ratios(problem, single)
    print(f"\nminimax worst {ratios.max():.4f}, single-point worst {single_ratios.max():.4f}")
    assert ratios.max() <= single_ratios.max()
    assert result.best.cost == pytest.approx(ratios.max(), rel=1e-12)
    # the record keeps every point's metrics, whose ratios give the cost
    record = result.best.metrics
    assert record["map_contact_force_p2p"] == pytest.approx(ratios.max(), rel=1e-12)


def test_scheduled_design_at_each_level_at_least_as_good_as_the_fixed_one(model, single, tmp_path):
    schedule, levels = design_schedule(model, TORQUES, single.orders, given_starts=(single,), budget=BUDGET,
                                       progress=False)
    op = model.operating_point
    assert schedule.torques == tuple(t * op.load_torque for t in TORQUES)
    for torque, level in zip(schedule.torques, levels):
        point = level.problem
        assert point.operating_point.load_torque == torque
        fixed = simulate(point, single.orders, single.amplitudes, single.phases)["metrics"]["contact_force_p2p_N"]
        ours = simulate(point, *schedule.parameters(torque))["metrics"]["contact_force_p2p_N"]
        print(f"\n{torque:.0f} Nm: scheduled {ours:.0f} N, fixed {fixed:.0f} N, original {level.original_cost:.0f} N")
        assert ours <= fixed
    # the JSON file round-trips through the reader of every absorber file
    path = tmp_path / "scheduled.json"
    save_absorber(schedule, path, source={"test": True})
    again = read_absorber(path, model)
    assert again == schedule
    assert again.elements(0.75 * op.load_torque) == schedule.at(0.75 * op.load_torque).elements()


def test_schedule_interpolates_amplitude_linearly_and_phase_along_the_shorter_arc():
    low = PbmvaDesign.from_parameters("fast", [25, 50], [400.0, 100.0], [3.0, 0.5])
    high = PbmvaDesign.from_parameters("fast", [25, 50], [1200.0, 300.0], [-3.0, 1.5])
    s = ScheduledPbmva((5000.0, 15000.0), (low, high))
    orders, amplitudes, phases = s.parameters(7500.0)  # a quarter of the way
    assert orders == (25, 50)
    assert amplitudes == pytest.approx((600.0, 150.0))
    # 3.0 -> -3.0 is 0.283 rad forward across pi, not 6 rad back
    assert phases[0] == pytest.approx(math.remainder(3.0 + 0.25 * (2 * math.pi - 6.0), 2 * math.pi))
    assert phases[1] == pytest.approx(0.75)
    # the end levels hold outside
    assert s.parameters(1000.0)[1] == low.amplitudes and s.parameters(20000.0)[1] == high.amplitudes
    with pytest.raises(ValueError, match="increase strictly"):
        ScheduledPbmva((15000.0, 5000.0), (low, high))


def test_points_run_in_parallel_with_the_same_record(problem, single):
    design = (single.orders, single.amplitudes, single.phases)
    inline = Evaluator(problem, EvaluationLog(None, problem.fingerprint)).evaluate([design])[0]
    executor, _ = make_executor(2)
    with executor:
        pooled = Evaluator(problem, EvaluationLog(None, problem.fingerprint), executor).evaluate([design])[0]
    assert pooled["metrics"] == inline["metrics"]
    assert [p["metrics"] for p in pooled["points"]] == [p["metrics"] for p in inline["points"]]
    assert len(inline["points"]) == len(SPEEDS) * len(TORQUES)


@pytest.mark.parametrize("call, option", [
    (lambda: check_grid("speeds", ""), "speeds"),
    (lambda: check_grid("speeds", "0.5,0,1"), "speeds"),
    (lambda: check_grid("torques", "-0.5,1"), "torques"),
    (lambda: check_grid("torques", "half,1"), "torques"),
    (lambda: check_grid("speeds", "1,1"), "speeds"),
    (lambda: check_weights([[0.5, -0.1]], (0.5, 1.0), (1.0,)), "weights"),
    (lambda: check_weights([[0.5, 0.5]], (0.5, 0.75, 1.0), (1.0,)), "weights"),
    (lambda: check_weights([[0.0, 0.0]], (0.5, 1.0), (1.0,)), "weights"),
    (lambda: LoadSpectrum((0.5, 1.0), (1.0,), ((0.5, 0.5),)).weights_for((0.5, 0.75), (1.0,)), "speeds"),
    (lambda: check_objective("mean"), "objective"),
])
def test_bad_options_raise_one_clear_line(call, option):
    with pytest.raises(ValueError) as err:
        call()
    message = str(err.value)
    assert message.startswith(f"{option} = ") and "\n" not in message


def test_map_options_read_the_weights_file_of_their_grid_and_name_it_otherwise():
    speeds, torques, weights, source = check_map_options("0.5,0.625,0.75,0.875,1", "0.25,0.5,0.75,1", LOAD_SPECTRUM)
    assert len(weights) == 20 and sum(weights) == pytest.approx(1.0) and "NREL" in source
    assert weights[-1] == pytest.approx(0.4331234762)
    with pytest.raises(ValueError) as err:
        check_map_options("0.5,0.75,1.0", "0.5,0.75,1.0", LOAD_SPECTRUM)
    message = str(err.value)
    assert message.startswith(f"weights = '{LOAD_SPECTRUM}': speeds = [0.5, 0.75, 1.0]: does not match") \
        and "\n" not in message
    assert check_map_options("1", "0.5,1")[2] == (0.5, 0.5)


def test_a_resumed_map_design_replays_its_log(model, problem, single, tmp_path):
    log = tmp_path / "evaluations.jsonl"
    first = optimize(model, combinations=[single.orders], budget=4, problem=problem, log_path=log, progress=False)
    again = optimize(model, combinations=[single.orders], budget=4, problem=problem, log_path=log, resume=True,
                     progress=False)
    assert first.simulations > 0 and again.simulations == 0
    assert again.best.design == first.best.design and again.best.cost == first.best.cost
    line = json.loads(log.read_text().splitlines()[0])
    assert len(line["points"]) == len(problem.points) and line["metrics"]["map_contact_force_p2p"] == 1.0


def test_bad_options_fail_before_anything_is_simulated(model):
    with pytest.raises(ValueError, match=r"^weights = \(1, 2\): the table must have 2 rows"):
        map_problem(model, "0.5,1", "0.5,1", [[1.0, 2.0]])


def test_bad_load_spectrum_files_raise_one_line_naming_the_key(tmp_path):
    good = json.loads(open(LOAD_SPECTRUM).read())
    for change, key in ((lambda d: d["shares"][0].__setitem__(1, -0.2), "shares"),
                        (lambda d: d.__setitem__("speed_fractions", []), "speed_fractions"),
                        (lambda d: d.__setitem__("type", "pbmva"), "type"),
                        (lambda d: d["derivation"].__setitem__("wind", 3.0), "derivation.wind")):
        data = json.loads(json.dumps(good))
        change(data)
        path = tmp_path / "spectrum.json"
        path.write_text(json.dumps(data))
        with pytest.raises(ValueError) as err:
            read_load_spectrum(path)
        assert f": {key}" in str(err.value) and "\n" not in str(err.value)


def test_shipped_load_spectrum_sums_to_one_and_matches_its_derivation():
    spectrum = read_load_spectrum(LOAD_SPECTRUM)
    shares = np.asarray(spectrum.shares)
    assert shares.sum() == pytest.approx(1.0, abs=1e-9)
    derived = wind_load_spectrum(spectrum.speed_fractions, spectrum.torque_fractions, **spectrum.derivation)
    np.testing.assert_allclose(shares, derived, atol=1e-10)
    # by hand (docs/load_spectrum.md): Rayleigh scale C = 2 * 10 / sqrt(pi) = 11.2838 m/s; the rated
    # cell begins where the speed passes 0.9375 of rated (10.6875 m/s; the torque passes 0.875 at
    # 11.4 sqrt(0.875) = 10.664 m/s, earlier): (F(25) - F(10.6875)) / (F(25) - F(3))
    c = 20.0 / math.sqrt(math.pi)

    def cdf(v):
        return 1.0 - math.exp(-((v / c) ** 2))

    assert shares[-1, -1] == pytest.approx((cdf(25.0) - cdf(10.6875)) / (cdf(25.0) - cdf(3.0)), rel=1e-9)
    assert shares[-1, -1] == pytest.approx(0.43312, abs=1e-5)


def test_wind_load_spectrum_matches_an_independent_integration():
    speeds, torques = (0.5, 0.625, 0.75, 0.875, 1.0), (0.25, 0.5, 0.75, 1.0)
    wind = scipy.stats.weibull_min(2.0, scale=10.0 / math.gamma(1.5))
    v = np.linspace(3.0, 25.0, 400_001)
    mid = 0.5 * (v[1:] + v[:-1])
    p = np.diff(wind.cdf(v))
    s = np.clip(mid / 11.4, 6.9 / 12.1, 1.0)
    tau = np.minimum(mid / 11.4, 1.0) ** 3 / s
    independent = np.zeros((4, 5))
    np.add.at(independent, (np.abs(tau[:, None] - np.array(torques)).argmin(1),
                            np.abs(s[:, None] - np.array(speeds)).argmin(1)), p)
    independent /= independent.sum()
    np.testing.assert_allclose(wind_load_spectrum(speeds, torques), independent, atol=2e-5)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(0.05, 3.0), min_size=1, max_size=12), st.sampled_from(("weighted", "minimax")))
def test_never_worse_ranks_every_feasible_design_before_every_infeasible_one(ratios, objective):
    weights = np.full(len(ratios), 1.0 / len(ratios))
    cost = map_cost(ratios, weights, objective, never_worse=True)
    if max(ratios) <= 1.0:
        assert cost <= 1.0 + 1e-12
        assert cost == pytest.approx(map_cost(ratios, weights, objective))
    else:
        assert cost > 1.0
        assert cost == pytest.approx(1.0 + sum(max(r - 1.0, 0.0) for r in ratios))


def test_map_cost_of_a_failed_point_is_infinite_whatever_its_weight():
    assert map_cost([0.5, math.inf], (1.0, 0.0), "weighted") == math.inf
    assert map_cost([0.5, 0.7], (0.25, 0.75), "weighted") == pytest.approx(0.65)
    assert map_cost([0.5, 0.7], (0.25, 0.75), "minimax") == 0.7


@pytest.mark.slow
def test_quick_study_holds_every_claim_on_its_map(model):
    from pbmva_exudyn.study.map_study import QUICK, compare_map_designs, spectrum_weights

    single = optimize(model, combinations=[(25, 50)], budget=40, workers=2, progress=False).best.design
    speeds, torques = QUICK["speed_fractions"], QUICK["torque_fractions"]
    shares, _ = spectrum_weights(speeds, torques)
    cmp = compare_map_designs(model, single, speeds, torques, shares, budget=QUICK["budget"], workers=2)
    assert np.all(cmp.ratios("map_never_worse") <= 1.0)
    # each map design starts from those before it: minimax ends no worse than any of them at its worst point
    for name in ("single_point", "map_weighted", "map_never_worse"):
        assert cmp.ratios("map_minimax").max() <= cmp.ratios(name).max()
    assert cmp.summary("map_weighted")["weighted_reduction_percent"] >= \
        cmp.summary("single_point")["weighted_reduction_percent"]
    nominal_speed = len(speeds) - 1
    for i in range(len(torques)):
        assert cmp.ratios("scheduled")[i, nominal_speed] <= cmp.ratios("single_point")[i, nominal_speed]

"""PBMVA optimization on the wind-turbine model: Table 3, hot starts, resume, determinism.

The Table 3 study runs at the budget ``pbmva reproduce`` uses (120 evaluations of ~0.05 s per
configuration, about 40 s on two workers); the other tests use short budgets. The reductions
asserted are real numbers of this model, printed beside the paper's.
"""

import dataclasses
import json
import math

import numpy as np
import pytest

from pbmva_exudyn.absorbers import backends
from pbmva_exudyn.study.design_study import PAPER_TABLE3
from pbmva_exudyn.absorbers.design_problem import DesignProblem, simulate
from pbmva_exudyn.absorbers.evaluation_log import read_log, record_key
from pbmva_exudyn.absorbers.hot_start import hot_start
from pbmva_exudyn.drivetrain.files.model_file import load_model
from pbmva_exudyn.absorbers.design_options import OptionError, configurations
from pbmva_exudyn.absorbers.optimization import DEFAULT_BUDGET, optimize
from pbmva_exudyn.study.reproduce.table3 import PAPER_DESIGNS


@pytest.fixture(scope="module")
def model():
    return load_model("models/wind_turbine.toml")


@pytest.fixture(scope="module")
def log_path(tmp_path_factory):
    return tmp_path_factory.mktemp("table3") / "evaluations.jsonl"


@pytest.fixture(scope="module")
def study(model, log_path):
    """Paper Table 3: the seven configurations at the default budget, on two workers."""
    result = optimize(model, combinations="all", budget=DEFAULT_BUDGET, workers=2, log_path=log_path,
                      progress=False)
    print(f"\noriginal p2p {result.original_cost:.0f} N, {result.wall_time_s:.1f} s")
    for conf in result.configurations:
        print(f"{'+'.join(map(str, conf.orders))}: {conf.reduction_percent:.2f} % (paper "
              f"{PAPER_TABLE3[conf.orders]} %), A {[round(a) for a in conf.design.amplitudes]} Nm, "
              f"{conf.evaluations} evaluations, {conf.message}")
    return result


def _by_orders(result):
    return {c.orders: c for c in result.configurations}


def test_table3_rows_lie_within_three_points_of_the_paper(study):
    """Every row but 50+75: the paper's 50+75 design has A50 = 0 (its order-75 design again, 9.55 %
    against 9.54 %), while this search finds both springs large and about 15 %; that row must
    still be no worse than order 75 alone."""
    confs = _by_orders(study)
    for orders, paper in PAPER_TABLE3.items():
        if orders != (50, 75):
            assert confs[orders].reduction_percent == pytest.approx(paper, abs=3.0), orders
    assert confs[(50, 75)].reduction_percent >= confs[(75,)].reduction_percent


def test_order_75_alone_leaves_the_bad_hot_start(study):
    c75 = _by_orders(study)[(75,)]
    # the influence start makes the ripple worse; a single Nelder-Mead run from it stopped at A = 0
    assert c75.starts["influence"]["reduction_percent"] < 0.0
    assert c75.reduction_percent >= 7.0 and c75.design.amplitudes[0] > 1000.0


def test_single_order_amplitudes_match_the_paper_within_15_percent(study):
    for n in (25, 50, 75):
        amplitude = _by_orders(study)[(n,)].design.amplitudes[0]
        assert amplitude == pytest.approx(PAPER_DESIGNS[(n,)][0][0], rel=0.15), n


def test_no_configuration_ends_below_its_sub_configurations(study):
    confs = _by_orders(study)
    for orders, conf in confs.items():
        for sub, other in confs.items():
            if len(sub) < len(orders) and set(sub) <= set(orders):
                assert conf.reduction_percent >= other.reduction_percent - 1e-9, (orders, sub)


def test_reported_design_is_the_best_logged_evaluation(study, log_path):
    records = read_log(log_path)
    for conf in study.configurations:
        own = [r for r in records if tuple(r["orders"]) == conf.orders]
        best = min(own, key=lambda r: r["metrics"]["contact_force_p2p_N"])
        assert conf.cost == best["metrics"]["contact_force_p2p_N"]
        assert conf.design.amplitudes == tuple(best["amplitudes_Nm"])
        assert conf.design.phases == tuple(best["phases_rad"])
        # the budget, the two analytic starts reported beside it and, for a single order, its two probes
        assert len(own) <= DEFAULT_BUDGET + 2 + 2 * (len(conf.orders) == 1)


def test_order_25_spring_reduces_contact_force_ripple(study):
    c25 = _by_orders(study)[(25,)]
    assert c25.reduction_percent >= 55.0
    assert c25.metrics["contact_force_p2p_N"] == pytest.approx(c25.cost)


def test_hot_starts_reduce_and_influence_beats_fourier(study):
    confs = _by_orders(study)
    for orders in ((25,), (25, 50, 75)):
        s = confs[orders].starts
        print(f"{orders}: influence start {s['influence']['reduction_percent']:.1f} %, "
              f"Fourier start {s['fourier']['reduction_percent']:.1f} %")
        assert s["influence"]["reduction_percent"] > s["fourier"]["reduction_percent"]
    # under the gear-pair damping reading the influence start removes most of the ripple already
    assert confs[(25,)].starts["influence"]["reduction_percent"] > 50.0
    assert confs[(25, 50, 75)].starts["influence"]["reduction_percent"] > 50.0
    # ... and the optimizer still gains on it
    assert confs[(25,)].reduction_percent > confs[(25,)].starts["influence"]["reduction_percent"] + 2.0


def test_spring_rotor_inertia_changes_the_result(study):
    design = _by_orders(study)[(25,)].design
    without = dataclasses.replace(study.problem, include_rotor_inertia=False)
    cost = simulate(without, design.orders, design.amplitudes, design.phases)["metrics"]["contact_force_p2p_N"]
    change = _by_orders(study)[(25,)].cost - cost
    print(f"rotor inertia {design.rotor_inertias[0]:.4f} kg m^2 changes the contact-force p2p by {change:+.1f} N")
    assert math.isfinite(change) and change != 0.0


def test_hot_start_alone_matches_the_study(model, study):
    problem = DesignProblem.from_model(model, orders=(25,))
    design = hot_start(problem, (25,), max_amplitude=model.absorber.max_amplitude)
    start = _by_orders(study)[(25,)].starts["influence"]["design"]
    assert design.amplitudes[0] == pytest.approx(start.amplitudes[0], rel=0.05)
    assert design.phases[0] == pytest.approx(start.phases[0], abs=0.05)


def _log_keys(path):
    return [record_key(json.loads(line)) for line in path.read_text().splitlines()]


def _signature(result):
    return [(c.orders, c.design.amplitudes, c.design.phases, c.cost, c.evaluations) for c in result.configurations]


def test_serial_and_parallel_nelder_mead_agree(model):
    # 30: the 18 starts of a single order and a few Nelder-Mead steps
    serial = optimize(model, combinations="25;50", budget=30, workers=1, progress=False)
    parallel = optimize(model, combinations="25;50", budget=30, workers=2, progress=False)
    assert _signature(serial) == _signature(parallel)


def test_differential_evolution_is_deterministic_with_a_seed(model, tmp_path):
    paths = []
    for i, seed in enumerate((3, 3, 4)):
        log = tmp_path / f"{i}.jsonl"
        optimize(model, orders=(25,), backend="scipy-de", budget=30, seed=seed, log_path=log, progress=False)
        paths.append(_log_keys(log))
    assert paths[0] == paths[1]
    assert paths[0] != paths[2]


class _InterruptAfter:
    def __init__(self, count):
        self.count, self.seen = count, 0

    def __call__(self, record):
        self.seen += 1
        if self.seen == self.count:
            raise KeyboardInterrupt


@pytest.mark.parametrize("backend", ["scipy", "nomad"])
def test_resume_after_interrupt_repeats_no_evaluation(model, tmp_path, backend):
    options = dict(orders=(25,), backend=backend, budget=30, progress=False)
    reference = optimize(model, log_path=tmp_path / "reference.jsonl", **options)
    log = tmp_path / "interrupted.jsonl"
    with pytest.raises(KeyboardInterrupt):
        optimize(model, log_path=log, on_evaluation=_InterruptAfter(9), **options)
    assert len(_log_keys(log)) == 9
    resumed = optimize(model, log_path=log, resume=True, **options)
    keys = _log_keys(log)
    print(f"\n{backend}: {reference.simulations} simulations uninterrupted, 9 + {resumed.simulations} "
          f"interrupted and resumed")
    assert len(keys) == len(set(keys)) == reference.simulations
    assert resumed.simulations == reference.simulations - 9
    assert _signature(resumed) == _signature(reference)
    again = optimize(model, log_path=log, resume=True, **options)
    assert again.simulations == 0 and _signature(again) == _signature(reference)


def test_interrupt_in_parallel_configurations_keeps_the_log(model, tmp_path):
    log = tmp_path / "log.jsonl"
    with pytest.raises(KeyboardInterrupt):
        optimize(model, combinations="25;50", budget=30, workers=2, log_path=log, progress=False,
                 on_evaluation=_InterruptAfter(12))
    keys = _log_keys(log)
    assert len(keys) >= 12 and len(keys) == len(set(keys))


def test_other_costs_run(model):
    result = optimize(model, orders=(25,), budget=4, cost="transmitted_torque_p2p", progress=False)
    conf = result.configurations[0]
    assert conf.cost == pytest.approx(conf.metrics["transmitted_torque_p2p_Nm"])
    assert result.original_cost == pytest.approx(result.original_metrics["transmitted_torque_p2p_Nm"])


def test_configurations():
    assert configurations([25, 50, 75]) == [(25,), (50,), (75,), (25, 50), (25, 75), (50, 75), (25, 50, 75)]
    assert set(configurations([25, 50, 75])) == set(PAPER_TABLE3)
    assert configurations([25, 50, 75], "singles") == [(25,), (50,), (75,)]
    assert configurations([25, 50, 75], "25+75;50") == [(25, 75), (50,)]
    assert configurations([25, 50, 75], [[50, 25], (25, 50)]) == [(25, 50)]


@pytest.mark.parametrize("options, option", [
    (dict(orders=[0]), "orders"),
    (dict(orders=[25, -50]), "orders"),
    (dict(orders=[25, 25]), "orders"),
    (dict(combinations="25+100"), "combinations"),
    (dict(combinations="twenty-five"), "combinations"),
    (dict(combinations=[[0]]), "combinations"),
    (dict(max_amplitude=-1.0), "max_amplitude"),
    (dict(max_amplitude=0.0), "max_amplitude"),
    (dict(budget=0), "budget"),
    (dict(budget=2.5), "budget"),
    (dict(backend="simplex"), "backend"),
    (dict(cost="energy"), "cost"),
    (dict(seed=-1), "seed"),
    (dict(tolerance=0.0), "tolerance"),
    (dict(workers=0), "workers"),
    (dict(hot_start="magic"), "hot_start"),
    (dict(speed_rpm=-1000.0), "speed_rpm"),
    (dict(torque_Nm=-5.0), "torque_Nm"),
])
def test_bad_options_raise_value_error_naming_the_option(model, tmp_path, options, option):
    with pytest.raises(ValueError) as err:
        optimize(model, log_path=tmp_path / "log.jsonl", progress=False, **options)
    assert isinstance(err.value, OptionError) and err.value.option == option
    assert str(err.value).startswith(f"{option} = ")
    assert not (tmp_path / "log.jsonl").exists()


class _Bowl:
    """Cheap objective for the backends: a quadratic with its minimum at 0.3."""

    def __init__(self, interrupt_after=None):
        self.calls, self.interrupt_after = [], interrupt_after

    def __call__(self, x):
        return self.map([x])[0]

    def map(self, xs):
        if self.interrupt_after is not None and len(self.calls) >= self.interrupt_after:
            raise KeyboardInterrupt
        self.calls += [tuple(x) for x in xs]
        return [float(np.sum((np.asarray(x) - 0.3) ** 2)) for x in xs]


@pytest.mark.parametrize("backend", backends.BACKENDS)
def test_backends_find_a_bowl_minimum_deterministically(backend):
    paths = []
    for _ in range(2):
        bowl = _Bowl()
        backends.run(backend, bowl, [0.6, 0.0], [0.0, -1.0], [1.0, 1.0],
                     backends.BackendOptions(seed=1, amplitude_mask=(True, False)))
        best = min(bowl.calls, key=lambda x: sum((v - 0.3) ** 2 for v in x))
        assert best == pytest.approx((0.3, 0.3), abs=0.02)
        paths.append(bowl.calls)
    assert paths[0] == paths[1]


def test_nomad_passes_an_interrupt_through_without_crashing():
    with pytest.raises(KeyboardInterrupt):
        backends.run("nomad", _Bowl(interrupt_after=8), [0.6, 0.0], [0.0, -1.0], [1.0, 1.0],
                     backends.BackendOptions())

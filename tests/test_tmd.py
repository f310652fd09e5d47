import numpy as np
import pytest
from scipy.optimize import minimize

from pbmva_exudyn.absorbers.tmd import (
    TmdTuning,
    den_hartog,
    frequency_response,
    peak_amplification,
    reflected_inertia,
)

# Wind-turbine case (DESIGN-NOTES sec. 3-4): order 25 at 1000 rpm on the fast shaft.
F0 = 25 * 1000 / 60
J_PRIMARY = 1.0242 + 97.84 * (25 / 120) ** 2
K_PRIMARY = J_PRIMARY * (2 * np.pi * F0) ** 2
PAPER_TMD = {"tmd_inertia": 0.9378, "tmd_stiffness": 4.638e6, "tmd_damping": 254.22}


@pytest.fixture(scope="module")
def tuning():
    return den_hartog(J_PRIMARY, F0, inertia=PAPER_TMD["tmd_inertia"])


def amplification(tmd_inertia, tmd_stiffness, tmd_damping):
    return peak_amplification(J_PRIMARY, K_PRIMARY, tmd_inertia, tmd_stiffness, tmd_damping)


def test_reflected_inertia_wind_turbine():
    j = reflected_inertia({"fast": 1.0242, "slow": 97.84}, {"fast": 1.0, "slow": 25 / 120})
    assert j == pytest.approx(5.2707, abs=1e-4)
    assert j == pytest.approx(J_PRIMARY, rel=1e-15)


def test_den_hartog_reproduces_paper_stiffness(tuning):
    print(f"mu = {tuning.mass_ratio:.5f}, f_TMD = {tuning.frequency:.3f} Hz, "
          f"K = {tuning.stiffness:.5e} Nm/rad (paper 4.638e6), c = {tuning.damping:.2f} Nms/rad")
    assert tuning.mass_ratio == pytest.approx(0.9378 / 5.2707, rel=1e-4)
    assert tuning.stiffness == pytest.approx(PAPER_TMD["tmd_stiffness"], rel=5e-3)


def test_den_hartog_damping_by_hand(tuning):
    mu = 0.9378 / J_PRIMARY
    omega = 2 * np.pi * F0 / (1 + mu)
    by_hand = 2 * 0.9378 * omega * (3 * mu / (8 * (1 + mu))) ** 0.5
    assert tuning.damping == pytest.approx(by_hand, rel=1e-12)
    assert tuning.damping == pytest.approx(990.0, rel=1e-2)
    # zeta is referred to J_TMD and the primary frequency.
    assert tuning.damping == pytest.approx(
        2 * tuning.damping_ratio * tuning.inertia * 2 * np.pi * F0, rel=1e-12
    )


def test_mass_ratio_and_inertia_give_the_same_tuning(tuning):
    assert den_hartog(J_PRIMARY, F0, mass_ratio=tuning.mass_ratio) == pytest.approx(tuning)


def test_as_dict_is_json_ready(tuning):
    import json

    d = json.loads(json.dumps(tuning.as_dict()))
    assert d["mu"] == tuning.mass_ratio
    assert d["f_tmd_Hz"] == tuning.frequency
    assert d["k_tmd_Nm_per_rad"] == tuning.stiffness
    assert d["c_tmd_Nms_per_rad"] == tuning.damping
    assert d["J_tmd_kg_m2"] == 0.9378 and d["f0_Hz"] == F0


def test_receptance_matches_direct_solve():
    j1, k1, j2, k2, c2, c1 = 2.0, 3e5, 0.3, 4e4, 35.0, 12.0
    f = np.array([0.0, 10.0, 55.0, 61.3, 400.0])
    got = frequency_response(j1, k1, j2, k2, c2, f, primary_damping=c1)
    for fi, xi in zip(f, got):
        w = 2 * np.pi * fi
        z = np.array([[k1 + k2 - j1 * w**2 + 1j * w * (c1 + c2), -(k2 + 1j * w * c2)],
                      [-(k2 + 1j * w * c2), k2 - j2 * w**2 + 1j * w * c2]])
        assert xi == pytest.approx(np.linalg.solve(z, [1.0, 0.0])[0], rel=1e-12)


def test_peak_is_accurate_against_a_dense_grid(tuning):
    got = amplification(tuning.inertia, tuning.stiffness, tuning.damping)
    f = np.linspace(250.0, 600.0, 2_000_001)
    dense = np.max(np.abs(frequency_response(
        J_PRIMARY, K_PRIMARY, tuning.inertia, tuning.stiffness, tuning.damping, f))) * K_PRIMARY
    assert got == pytest.approx(dense, rel=1e-4)
    assert got >= dense * (1 - 1e-9)
    # A coarse user grid still gives the refined peak.
    coarse = peak_amplification(J_PRIMARY, K_PRIMARY, tuning.inertia, tuning.stiffness,
                                tuning.damping, frequency=np.linspace(0.0, 1000.0, 101))
    assert coarse == pytest.approx(dense, rel=1e-4)


def test_den_hartog_is_near_the_brute_force_optimum(tuning):
    def cost(x):
        return amplification(tuning.inertia, tuning.stiffness * np.exp(x[0]),
                             tuning.damping * np.exp(x[1]))

    # The minimax cost is not smooth at equal peaks: several simplex starts.
    starts = [(0.0, 0.0), (0.05, 0.5), (-0.05, -0.5), (0.03, -0.3)]
    best = min((minimize(cost, x0, method="Nelder-Mead",
                         options={"xatol": 1e-7, "fatol": 1e-10, "maxiter": 2000})
                for x0 in starts), key=lambda r: r.fun)
    tuned = cost((0.0, 0.0))
    gap = 100 * (tuned / best.fun - 1)
    k_best, c_best = tuning.stiffness * np.exp(best.x[0]), tuning.damping * np.exp(best.x[1])
    print(f"Den Hartog peak {tuned:.5f}; brute force {best.fun:.5f} at K = {k_best:.5e}, "
          f"c = {c_best:.2f}; gap {gap:.3f} %")
    assert best.fun <= tuned * (1 + 1e-9)
    assert gap < 2.0


def test_paper_damping_is_far_off_the_optimum(tuning):
    paper = amplification(**PAPER_TMD)
    consistent = amplification(tuning.inertia, tuning.stiffness, tuning.damping)
    print(f"peak amplification: paper c = 254.22 -> {paper:.3f}; "
          f"consistent c = {tuning.damping:.1f} -> {consistent:.3f}")
    assert paper == pytest.approx(9.5, rel=0.05)
    assert consistent == pytest.approx(3.5, rel=0.05)


@pytest.mark.parametrize("mu", [0.05, 0.1, 0.2])
def test_classical_den_hartog_peak(mu):
    t = den_hartog(1.0, 50.0, mass_ratio=mu)
    k1 = (2 * np.pi * 50.0) ** 2
    got = peak_amplification(1.0, k1, t.inertia, t.stiffness, t.damping)
    print(f"mu = {mu}: peak {got:.4f}, sqrt(1 + 2/mu) = {np.sqrt(1 + 2 / mu):.4f}")
    assert got == pytest.approx(np.sqrt(1 + 2 / mu), rel=0.03)


def test_vanishing_mass_ratio_tunes_to_the_target():
    t = den_hartog(5.0, F0, mass_ratio=1e-10)
    assert t.frequency == pytest.approx(F0, rel=1e-9)
    assert t.damping_ratio < 1e-4


def test_locked_tmd_is_one_dof_of_the_summed_inertia(tuning):
    f_locked = np.sqrt(K_PRIMARY / (J_PRIMARY + tuning.inertia)) / (2 * np.pi)
    f = np.linspace(0.8 * f_locked, 1.2 * f_locked, 400_000)  # skips f_locked itself
    locked = frequency_response(J_PRIMARY, K_PRIMARY, tuning.inertia, tuning.stiffness, 1e12, f)
    one_dof = 1 / (K_PRIMARY - (J_PRIMARY + tuning.inertia) * (2 * np.pi * f) ** 2)
    off_peak = np.abs(f / f_locked - 1) > 1e-3
    np.testing.assert_allclose(locked[off_peak], one_dof[off_peak], rtol=1e-5)
    assert f[np.argmax(np.abs(locked))] == pytest.approx(f_locked, rel=1e-5)
    # Over-damping raises the peak again: the optimum lies in between.
    assert amplification(tuning.inertia, tuning.stiffness, 1e5) > 5 * amplification(
        tuning.inertia, tuning.stiffness, tuning.damping)


def test_undamped_system_has_infinite_peak(tuning):
    assert amplification(tuning.inertia, tuning.stiffness, 0.0) == np.inf


def test_tuning_is_frozen(tuning):
    assert isinstance(tuning, TmdTuning)
    with pytest.raises(AttributeError):
        tuning.damping = 254.22


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: den_hartog(0.0, F0, mass_ratio=0.1), "primary_inertia"),
        (lambda: den_hartog(5.0, -1.0, mass_ratio=0.1), "target_frequency"),
        (lambda: den_hartog(5.0, F0, mass_ratio=0.0), "mass_ratio"),
        (lambda: den_hartog(5.0, F0, inertia=-0.9), "inertia"),
        (lambda: den_hartog(5.0, F0), "inertia"),
        (lambda: den_hartog(5.0, F0, inertia=0.9, mass_ratio=0.1), "mass_ratio"),
        (lambda: reflected_inertia({"fast": -1.0}, {"fast": 1.0}), "inertias_by_shaft"),
        (lambda: reflected_inertia({"fast": 1.0}, {"slow": 1.0}), "ratios_to_absorber_shaft"),
        (lambda: reflected_inertia({"fast": 1.0}, {"fast": 0.0}), "ratios_to_absorber_shaft"),
        (lambda: frequency_response(0.0, 1.0, 1.0, 1.0, 1.0, 1.0), "primary_inertia"),
        (lambda: frequency_response(1.0, 1.0, 1.0, 1.0, -1.0, 1.0), "tmd_damping"),
        (lambda: frequency_response(1.0, 1.0, 1.0, 1.0, np.inf, 1.0), "tmd_damping"),
        (lambda: peak_amplification(1.0, 0.0, 1.0, 1.0, 1.0), "primary_stiffness"),
        (lambda: peak_amplification(1.0, 1.0, 0.0, 1.0, 1.0), "tmd_inertia"),
        (lambda: peak_amplification(1.0, 1.0, 1.0, -1.0, 1.0), "tmd_stiffness"),
        (lambda: peak_amplification(1.0, 1.0, 1.0, 1.0, 1.0, frequency=[2.0, 1.0]), "frequency"),
        (lambda: peak_amplification(1.0, 1.0, 1.0, 1.0, 1.0, primary_damping=-1.0),
         "primary_damping"),
    ],
)
def test_bad_input_names_the_parameter(call, name):
    with pytest.raises(ValueError, match=name):
        call()

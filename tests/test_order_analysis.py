"""Order analysis on synthetic signals with known orders, amplitudes and phases."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from pbmva_exudyn.signals import order_analysis as oa  # noqa: E402
from pbmva_exudyn.signals import waterfall as wf  # noqa: E402

SAMPLING_RATE = 20_000.0  # [Hz]
RPM = np.pi / 30.0  # [rad/s] per rpm
MESH_ORDERS = (25, 50, 75)


def phase_error(measured, expected):
    return abs(np.angle(np.exp(1j * (measured - expected))))


@pytest.fixture(scope="module")
def steady():
    """1000 rpm, 2 s: mesh orders on an offset, a non-order sine and white noise."""
    t = np.arange(int(2.0 * SAMPLING_RATE)) / SAMPLING_RATE
    theta = 1000 * RPM * t + 0.3
    amplitudes = {25: 1.0, 50: 0.4, 75: 0.25}
    phases = {25: 0.7, 50: -2.0, 75: 2.9}
    rng = np.random.default_rng(1)
    x = (2.0 + sum(amplitudes[n] * np.sin(n * theta + phases[n]) for n in MESH_ORDERS)
         + 0.5 * np.sin(37.3 * theta + 1.0) + rng.normal(0.0, 0.05, t.size))
    return t, theta, x, amplitudes, phases


def run_up_amplitudes(speed_rpm):
    """Known smooth amplitude of each mesh order against speed [rpm]."""
    r = speed_rpm / 1250.0
    return {25: 1.0 + 0.5 * r**2, 50: 0.6 + 0.3 * np.sin(np.pi * r), 75: 0.3 * (1.0 + r)}


@pytest.fixture(scope="module")
def run_up():
    """Linear ramp 200 -> 1250 rpm in 4 s; mesh orders plus a 348 Hz resonance."""
    duration = 4.0
    t = np.arange(int(duration * SAMPLING_RATE)) / SAMPLING_RATE
    start, acceleration = 200 * RPM, 1050 * RPM / duration
    speed = start + acceleration * t
    theta = start * t + 0.5 * acceleration * t**2
    amplitudes = run_up_amplitudes(speed / RPM)
    x = (sum(amplitudes[n] * np.sin(n * theta + 0.3 * n) for n in MESH_ORDERS)
         + 0.8 * np.sin(2 * np.pi * 348.0 * t))
    return t, theta, speed, x


def test_steady_orders_amplitude_and_phase(steady):
    t, theta, x, amplitudes, phases = steady
    spectrum = oa.order_amplitudes(t, x, theta, MESH_ORDERS)
    np.testing.assert_array_equal(spectrum.orders, MESH_ORDERS)
    for n in MESH_ORDERS:
        amplitude, phase = spectrum.at(n)
        assert amplitude == pytest.approx(amplitudes[n], rel=0.01)
        assert phase_error(phase, phases[n]) < 0.02


def test_steady_offset_is_order_zero_with_sine_phase(steady):
    t, theta, x, _, _ = steady
    amplitude, phase = oa.order_amplitudes(t, x, theta, [0]).at(0)
    assert amplitude == pytest.approx(2.0, rel=0.01)
    assert phase == pytest.approx(np.pi / 2)


def test_half_order_uses_an_even_number_of_revolutions():
    t = np.arange(int(1.05 * SAMPLING_RATE)) / SAMPLING_RATE
    theta = 2 * np.pi * 10.0 * t  # 10.5 revolutions, of which 10 are used
    x = 1.5 * np.sin(12.5 * theta - 1.0) + np.sin(25 * theta)
    amplitude, phase = oa.order_amplitudes(t, x, theta, [12.5, 25]).at(12.5)
    assert amplitude == pytest.approx(1.5, rel=1e-3)
    assert phase_error(phase, -1.0) < 1e-3


def test_order_spectrum_resolution_and_last_revolutions(steady):
    t, theta, x, amplitudes, _ = steady
    spectrum = oa.order_spectrum(t, x, theta, max_order=100, revolutions=10)
    assert np.diff(spectrum.orders) == pytest.approx(0.1)
    assert spectrum.orders[-1] == pytest.approx(100.0)
    for n in MESH_ORDERS:
        assert spectrum.at(n)[0] == pytest.approx(amplitudes[n], rel=0.01)
    # 37.3 lies on the 0.1 grid of 10 revolutions: it is a line, not leakage.
    assert spectrum.at(37.3)[0] == pytest.approx(0.5, rel=0.01)


@pytest.mark.parametrize("start_rpm", [1000.0, 200.0])
def test_order_above_angular_nyquist_does_not_fold(start_rpm):
    """Order 130 sampled at 128/rev would alias to order 2 without the filters."""
    duration = 2.0
    t = np.arange(int(duration * SAMPLING_RATE)) / SAMPLING_RATE
    acceleration = (1000.0 - start_rpm) * RPM / duration
    theta = start_rpm * RPM * t + 0.5 * acceleration * t**2
    x = np.sin(130 * theta) + 0.5 * np.sin(20 * theta + 0.4)

    tracked = oa.angle_domain(t, x, theta, samples_per_rev=128)
    revolutions = int(tracked.revolutions)
    kept = tracked.signal[:revolutions * 128]
    spectrum = 2 * np.abs(np.fft.rfft(kept)) / kept.size
    assert spectrum[2 * revolutions] < 2e-3
    assert spectrum[20 * revolutions] == pytest.approx(0.5, rel=0.01)

    # The same sampling by plain interpolation shows the alias at full size.
    naive = np.interp(tracked.angle, theta, x)[:revolutions * 128]
    assert 2 * np.abs(np.fft.rfft(naive))[2 * revolutions] / naive.size > 0.5


def test_angle_domain_grid_and_defaults(steady):
    t, theta, x, _, _ = steady
    tracked = oa.angle_domain(t, x, theta, max_order=80)
    assert tracked.samples_per_rev == 320
    step = 2 * np.pi / 320
    np.testing.assert_allclose(np.diff(tracked.angle), step)
    assert tracked.angle[0] / step == pytest.approx(round(tracked.angle[0] / step))
    assert tracked.revolutions == pytest.approx(tracked.signal.size / 320)
    np.testing.assert_allclose(tracked.speed, 1000 * RPM, rtol=1e-9)
    # Without arguments the angular sampling matches the time sampling at top speed.
    assert oa.angle_domain(t, x, theta).samples_per_rev == 1200


@pytest.mark.parametrize("bad", ["reversing", "non-uniform", "max_order"])
def test_invalid_inputs_are_rejected(steady, bad):
    t, theta, x, _, _ = steady
    kwargs = {"max_order": 50}
    if bad == "reversing":
        theta = theta.copy()
        theta[100] = theta[99] - 1e-3
    elif bad == "non-uniform":
        t = t.copy()
        t[100:] += 1e-5
    else:
        kwargs = {"samples_per_rev": 100, "max_order": 50}
    with pytest.raises(ValueError):
        oa.angle_domain(t, x, theta, **kwargs)


@pytest.fixture(scope="module")
def run_up_order_map(run_up):
    t, theta, _, x = run_up
    return wf.order_map(t, x, theta, revolutions_per_block=4, max_order=100)


@pytest.mark.parametrize("speed_rpm", [600.0, 1000.0, 1200.0])
def test_order_map_follows_speed_dependent_amplitudes(run_up_order_map, speed_rpm):
    # Speeds away from where the 348 Hz resonance crosses an order (278, 418, 835 rpm).
    m = run_up_order_map
    block = int(np.argmin(np.abs(m.speed_rpm - speed_rpm)))
    assert m.speed_rpm[block] == pytest.approx(speed_rpm, abs=40.0)
    expected = run_up_amplitudes(m.speed_rpm[block])
    for n in MESH_ORDERS:
        assert m.slice(n)[block] == pytest.approx(expected[n], rel=0.02)


def test_order_map_shape_and_speed_tags(run_up_order_map, run_up):
    m = run_up_order_map
    assert m.amplitude.shape == (m.speed_rpm.size, m.orders.size)
    assert np.diff(m.orders) == pytest.approx(0.25)
    assert m.orders[-1] == pytest.approx(100.0)
    assert np.all(np.diff(m.speed_rpm) > 0)
    assert 200.0 < m.speed_rpm[0] and m.speed_rpm[-1] < 1250.0
    # Half-overlapping blocks of 4 revolutions over ~48 revolutions.
    assert m.speed_rpm.size == 23


@pytest.fixture(scope="module")
def run_up_frequency_map(run_up):
    t, _, speed, x = run_up
    return wf.frequency_map(t, x, speed, segment_duration=0.05, max_frequency=2500.0)


@pytest.mark.parametrize("speed_rpm", [500.0, 700.0, 1000.0, 1200.0])
def test_frequency_map_orders_lie_on_their_lines(run_up_frequency_map, speed_rpm):
    m = run_up_frequency_map
    segment = int(np.argmin(np.abs(m.speed_rpm - speed_rpm)))
    resolution = m.frequency[1] - m.frequency[0]
    assert resolution == pytest.approx(20.0)
    for n in MESH_ORDERS:
        line = n * m.speed_rpm[segment] / 60.0
        band = np.abs(m.frequency - line) < 0.2 * line
        peak = m.frequency[band][np.argmax(m.amplitude[segment, band])]
        assert abs(peak - line) <= resolution


def test_frequency_map_resonance_stays_at_its_frequency(run_up_frequency_map):
    m = run_up_frequency_map
    resolution = m.frequency[1] - m.frequency[0]
    band = (m.frequency > 300.0) & (m.frequency < 400.0)
    order_lines = np.array(MESH_ORDERS)[:, np.newaxis] * m.speed_rpm / 60.0
    # Segments with no order line within 100 Hz: 540-595 rpm and above 1075 rpm.
    clear = np.all(np.abs(order_lines - 348.0) > 100.0, axis=0)
    assert clear.sum() > 20
    peaks = m.frequency[band][np.argmax(m.amplitude[clear][:, band], axis=1)]
    assert np.all(np.abs(peaks - 348.0) <= resolution)


def test_frequency_map_amplitude_scaling_and_speed_tag():
    t = np.arange(int(1.0 * SAMPLING_RATE)) / SAMPLING_RATE
    speed = 100.0 + 20.0 * t
    m = wf.frequency_map(t, 1.7 * np.sin(2 * np.pi * 400.0 * t) + 0.3, speed,
                         segment_duration=0.1, overlap=0.0)
    assert m.time == pytest.approx(0.05 + 0.1 * np.arange(10))
    assert m.speed_rpm == pytest.approx((100.0 + 20.0 * m.time) / RPM, rel=1e-6)
    assert m.amplitude[:, m.frequency == 400.0] == pytest.approx(1.7, rel=1e-6)
    assert m.amplitude[:, 0] == pytest.approx(0.3, rel=1e-6)


@settings(max_examples=25, deadline=None)
@given(
    speed_rpm=st.floats(300.0, 1500.0),
    start_angle=st.floats(-np.pi, np.pi),
    lines=st.lists(
        st.tuples(st.integers(1, 60), st.floats(0.1, 10.0), st.floats(-np.pi, np.pi)),
        min_size=1, max_size=4, unique_by=lambda line: line[0]),
)
def test_random_steady_orders_are_recovered(speed_rpm, start_angle, lines):
    t = np.arange(int(1.0 * SAMPLING_RATE)) / SAMPLING_RATE
    theta = speed_rpm * RPM * t + start_angle
    x = sum(a * np.sin(n * theta + p) for n, a, p in lines)
    spectrum = oa.order_amplitudes(t, x, theta, [n for n, _, _ in lines])
    for n, a, p in lines:
        amplitude, phase = spectrum.at(n)
        assert amplitude == pytest.approx(a, rel=0.01)
        assert phase_error(phase, p) < 0.01


def test_binned_averages_blocks_on_a_common_grid():
    m = wf.OrderMap(speed_rpm=np.array([90.0, 110.0, 120.0, 380.0]),
                    orders=np.array([25.0, 50.0]),
                    amplitude=np.array([[1.0, 2.0], [3.0, 4.0], [5.0, 6.0], [7.0, 8.0]]))
    binned = m.binned([0.0, 100.0, 200.0, 300.0, 400.0])
    np.testing.assert_allclose(binned.speed_rpm, [50.0, 150.0, 250.0, 350.0])
    np.testing.assert_allclose(binned.amplitude,
                               [[1.0, 2.0], [4.0, 5.0], [np.nan, np.nan], [7.0, 8.0]])
    np.testing.assert_allclose(m.slice(48.0), [2.0, 4.0, 6.0, 8.0])


def test_order_spectrum_at_picks_nearest_line():
    s = oa.OrderSpectrum(np.array([0.0, 0.5, 1.0]), np.array([1.0, 2.0, 3.0]),
                         np.array([0.1, 0.2, 0.3]))
    assert s.at(0.6) == (2.0, 0.2)


def test_plots_label_axes_with_units(run_up_order_map, run_up_frequency_map):
    ax = Figure().subplots()
    mesh = run_up_order_map.plot(ax=ax, vmin=1e-3, vmax=2.0,
                                 amplitude_label="Torque [N m]")
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("Shaft speed [rpm]", "Order [-]")
    assert mesh.colorbar.ax.get_ylabel() == "Torque [N m]"
    assert mesh.norm.vmin == 1e-3 and mesh.norm.vmax == 2.0

    mesh = run_up_frequency_map.plot(amplitude_label="Force [N]")
    ax = mesh.axes
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("Shaft speed [rpm]", "Frequency [Hz]")
    assert mesh.colorbar.ax.get_ylabel() == "Force [N]"
    dashed = [line for line in ax.get_lines() if line.get_linestyle() == "--"]
    assert len(dashed) == 3
    for n, line in zip(MESH_ORDERS, dashed):
        np.testing.assert_allclose(line.get_ydata(), n * line.get_xdata() / 60.0)
    plt.close(ax.figure)

    ax = wf.plot_order_slices({"original": run_up_order_map,
                               "binned": run_up_order_map.binned(np.arange(200, 1300, 100))},
                              [25, 50], amplitude_label="Torque [N m]")
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("Shaft speed [rpm]", "Torque [N m]")
    assert len(ax.get_lines()) == 4
    plt.close(ax.figure)

    spectrum = oa.OrderSpectrum(np.arange(3.0), np.ones(3), np.zeros(3))
    ax = spectrum.plot(ax=Figure().subplots(), amplitude_label="Torque [N m]")
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("Order [-]", "Torque [N m]")

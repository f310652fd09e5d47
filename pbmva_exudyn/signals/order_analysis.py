"""Order analysis of drivetrain signals against the angle of any shaft.

A signal (torque, contact force, acceleration) is resampled uniformly in the angle
of a chosen shaft, so that an excitation locked to that shaft, e.g. the gear mesh
at 25, 50, 75 orders of the fast shaft, becomes a pure harmonic of the angle
whatever the speed history.  Amplitudes are single-sided peak values and phases
follow the sine convention: ``A*sin(n*theta + phi)`` is order ``n`` with amplitude
``A`` and phase ``phi`` [rad], ``theta`` being the absolute shaft angle.

Run-up maps (``order_map``, ``frequency_map``, ``plot_order_slices`` and their
classes) build on this module and live in :mod:`pbmva_exudyn.signals.waterfall`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import interpolate
from scipy import signal as sps

__all__ = ["AngleSignal", "OrderSpectrum", "angle_domain", "order_amplitudes", "order_spectrum", "sine_coefficients"]

# Below 1/16 of the top speed the intermediate angle grid would have to grow without
# bound (a run-up from standstill); such slow samples are accepted as possibly aliased.
_MAX_SPEED_RATIO = 16.0
_STOPBAND_DB = 80.0
# The decimation filter's edge transients last a few output samples; a minimum density
# keeps them to a small fraction of a revolution when max_order is low.
_MIN_SAMPLES_PER_REV = 64
_ORDER_TOLERANCE = 1e-6


@dataclass(frozen=True)
class AngleSignal:
    """Signal sampled uniformly in shaft angle.

    Attributes
    ----------
    angle : numpy.ndarray
        Shaft angle [rad], step ``2*pi/samples_per_rev``, on integer multiples of
        that step so that whole revolutions start at a common angle.
    signal : numpy.ndarray
        Signal at those angles [unit of the input signal].
    samples_per_rev : int
        Samples per shaft revolution [-].
    time : numpy.ndarray
        Time at which the shaft passes each angle sample [s].
    """

    angle: np.ndarray
    signal: np.ndarray
    samples_per_rev: int
    time: np.ndarray

    @property
    def revolutions(self) -> float:
        """Revolutions covered by the samples [-] (``len(signal)/samples_per_rev``)."""
        return self.signal.size / self.samples_per_rev

    @property
    def speed(self) -> np.ndarray:
        """Shaft speed at each angle sample [rad/s]."""
        return (2.0 * np.pi / self.samples_per_rev) / np.gradient(self.time)


@dataclass(frozen=True)
class OrderSpectrum:
    """Amplitudes and phases of order lines.

    Attributes
    ----------
    orders : numpy.ndarray
        Orders [-] (cycles per shaft revolution).
    amplitude : numpy.ndarray
        Single-sided peak amplitude [unit of the signal].
    phase : numpy.ndarray
        Phase ``phi`` of ``amplitude*sin(order*theta + phi)`` [rad], in (-pi, pi].
    """

    orders: np.ndarray
    amplitude: np.ndarray
    phase: np.ndarray

    def at(self, order: float) -> tuple[float, float]:
        """Amplitude [signal unit] and phase [rad] of the line nearest to `order` [-]."""
        index = int(np.argmin(np.abs(self.orders - order)))
        return float(self.amplitude[index]), float(self.phase[index])

    def plot(self, ax=None, amplitude_label: str = "Amplitude [-]"):
        """Draw the amplitude lines against order.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw in; a new figure is made if omitted.
        amplitude_label : str
            Amplitude axis label, with its unit in brackets.

        Returns
        -------
        matplotlib.axes.Axes
        """
        if ax is None:
            import matplotlib.pyplot as plt

            _, ax = plt.subplots()
        ax.vlines(self.orders, 0.0, self.amplitude)
        ax.set_xlabel("Order [-]")
        ax.set_ylabel(amplitude_label)
        return ax


def angle_domain(t, signal, shaft_angle, samples_per_rev=None, max_order=None) -> AngleSignal:
    """Resample a time signal uniformly in the angle of a shaft.

    Orders up to `max_order` are kept free of aliasing: the signal is interpolated
    (cubic spline in time) onto an angle grid at least as dense as the time samples,
    then low-passed in the angle domain (Kaiser FIR, 80 dB stop band from
    ``samples_per_rev - max_order``) and decimated to `samples_per_rev`.  Speeds
    below 1/16 of the top speed (the start of a run-up from standstill) get a
    coarser fine grid and are not protected.

    Parameters
    ----------
    t : array_like
        Uniformly spaced sample times [s].
    signal : array_like
        Signal samples at `t` [any unit].
    shaft_angle : array_like
        Angle of the reference shaft at `t` [rad], non-decreasing.
    samples_per_rev : int, optional
        Output samples per revolution [-]; default ``4*max_order``, or when neither
        argument is given, the time-sample density at the top speed, but at least 64.
    max_order : float, optional
        Highest order to keep [-]; default ``samples_per_rev/4``.  Must be below
        ``samples_per_rev/2``.

    Returns
    -------
    AngleSignal

    Example
    -------
    >>> t = np.arange(20000) / 20000.0
    >>> theta = 2 * np.pi * 10.0 * t
    >>> tracked = angle_domain(t, np.sin(25 * theta), theta, max_order=50)
    >>> tracked.samples_per_rev
    200
    """
    t, x, theta = _checked_inputs(t, signal, shaft_angle)
    sampling_rate = 1.0 / np.mean(np.diff(t))
    speed = np.gradient(theta, t)
    top_speed = speed.max()
    if samples_per_rev is None:
        if max_order is None:
            samples_per_rev = math.ceil(2 * np.pi * sampling_rate / top_speed)
        else:
            samples_per_rev = math.ceil(4 * max_order)
        samples_per_rev = max(samples_per_rev, _MIN_SAMPLES_PER_REV)
    samples_per_rev = int(samples_per_rev)
    if max_order is None:
        max_order = samples_per_rev / 4
    if not 0 < max_order < samples_per_rev / 2:
        raise ValueError(f"max_order={max_order} must lie in (0, samples_per_rev/2 = "
                         f"{samples_per_rev / 2})")

    # The anti-aliasing low-pass acts in the angle domain, where the kept order band is
    # one fixed band at every speed.  The fine grid is at least as dense as the time
    # samples down to the lowest tracked speed, so interpolating onto it cannot alias.
    lowest_speed = max(speed.min(), top_speed / _MAX_SPEED_RATIO)
    factor = max(2, math.ceil(2 * np.pi * sampling_rate / (lowest_speed * samples_per_rev)))

    step = 2 * np.pi / samples_per_rev
    first = math.ceil(theta[0] / step)
    count = math.floor(theta[-1] / step) - first + 1
    if count < 2:
        raise ValueError("shaft_angle spans less than two angle samples")
    fine_angle = (first * factor + np.arange((count - 1) * factor + 1)) * (step / factor)
    fine_time = np.interp(fine_angle, theta, t)
    fine_signal = interpolate.CubicSpline(t, x)(fine_time)
    taps = _decimation_filter(factor, samples_per_rev, max_order)
    resampled = sps.resample_poly(fine_signal, 1, factor, window=taps,
                                  padtype="antireflect")
    return AngleSignal(angle=(first + np.arange(count)) * step, signal=resampled,
                       samples_per_rev=samples_per_rev, time=fine_time[::factor])


def order_amplitudes(t, signal, shaft_angle, orders) -> OrderSpectrum:
    """Amplitudes and phases of chosen orders of a steady-state signal.

    The analysis uses the last ``R`` whole revolutions, ``R`` being the largest
    number available for which every order completes whole cycles (any ``R`` for
    integer orders, even ``R`` for an order 12.5), so that each order is exactly on
    a spectral line of a rectangular window.

    Parameters
    ----------
    t : array_like
        Uniformly spaced sample times [s].
    signal : array_like
        Signal samples [any unit].
    shaft_angle : array_like
        Reference shaft angle [rad], non-decreasing.
    orders : array_like
        Orders to evaluate [-].

    Returns
    -------
    OrderSpectrum
        Lines at `orders`, in the given sequence.

    Example
    -------
    >>> t = np.arange(20000) / 20000.0
    >>> theta = 2 * np.pi * 10.0 * t
    >>> spectrum = order_amplitudes(t, 3 * np.sin(25 * theta + 0.5), theta, [25])
    >>> [round(value, 3) for value in spectrum.at(25)]
    [3.0, 0.5]
    """
    orders = np.atleast_1d(np.asarray(orders, dtype=float))
    tracked = angle_domain(t, signal, shaft_angle, max_order=max(orders.max(), 1.0))
    available = int(tracked.revolutions)
    for revolutions in range(available, 0, -1):
        lines = orders * revolutions
        if np.allclose(lines, np.round(lines), rtol=0, atol=_ORDER_TOLERANCE):
            break
    else:
        raise ValueError(f"orders {orders} do not all complete whole cycles within "
                         f"{available} revolutions")
    spectrum = _block_spectrum(tracked, revolutions, "boxcar")
    index = np.round(lines).astype(int)
    return OrderSpectrum(orders=orders, amplitude=spectrum.amplitude[index],
                         phase=spectrum.phase[index])


def order_spectrum(t, signal, shaft_angle, max_order, revolutions=None,
                   window="boxcar") -> OrderSpectrum:
    """Order spectrum over whole shaft revolutions.

    Parameters
    ----------
    t : array_like
        Uniformly spaced sample times [s].
    signal : array_like
        Signal samples [any unit].
    shaft_angle : array_like
        Reference shaft angle [rad], non-decreasing.
    max_order : float
        Highest order returned [-].
    revolutions : int, optional
        Analyse the last `revolutions` revolutions [-]; default all whole ones.
        The order resolution is ``1/revolutions``.
    window : str or tuple
        :func:`scipy.signal.get_window` name.  The rectangular default is exact for
        shaft-locked orders; a window reduces leakage of non-order content.

    Returns
    -------
    OrderSpectrum
        Lines at ``k/revolutions`` for ``k = 0, 1, ...`` up to `max_order`.

    Example
    -------
    >>> t = np.arange(20000) / 20000.0
    >>> theta = 2 * np.pi * 10.0 * t
    >>> spectrum = order_spectrum(t, np.sin(25 * theta), theta, max_order=50)
    >>> round(spectrum.at(25)[0], 3), float(spectrum.orders[1])
    (1.0, 0.1)
    """
    tracked = angle_domain(t, signal, shaft_angle, max_order=max_order)
    available = int(tracked.revolutions)
    revolutions = available if revolutions is None else int(revolutions)
    if not 1 <= revolutions <= available:
        raise ValueError(f"revolutions={revolutions} outside [1, {available}] available")
    spectrum = _block_spectrum(tracked, revolutions, window)
    keep = spectrum.orders <= max_order
    return OrderSpectrum(orders=spectrum.orders[keep], amplitude=spectrum.amplitude[keep],
                         phase=spectrum.phase[keep])


def sine_coefficients(blocks, start_angle, revolutions, window):
    """Complex sine-convention coefficients of angle-domain blocks.

    Parameters
    ----------
    blocks : numpy.ndarray
        Blocks of whole revolutions along the last axis [signal unit].
    start_angle : float or numpy.ndarray
        Shaft angle of the first sample of each block [rad].
    revolutions : int
        Revolutions per block [-].
    window : str or tuple
        :func:`scipy.signal.get_window` name.

    Returns
    -------
    orders : numpy.ndarray
        Orders ``k/revolutions`` [-].
    coefficients : numpy.ndarray
        ``amplitude*exp(1j*phase)`` per block and order, for
        ``amplitude*sin(order*theta + phase)`` [signal unit].

    Example
    -------
    >>> theta = np.arange(400) * 2 * np.pi / 100
    >>> orders, c = sine_coefficients(2 * np.sin(3 * theta + 0.1), 0.0, 4, "boxcar")
    >>> round(float(abs(c[12])), 6), round(float(np.angle(c[12])), 6)
    (2.0, 0.1)
    """
    size = blocks.shape[-1]
    weights = sps.get_window(window, size)
    spectrum = np.fft.rfft(blocks * weights, axis=-1) * (2.0 / weights.sum())
    spectrum[..., 0] /= 2.0
    orders = np.arange(spectrum.shape[-1]) / revolutions
    # The FFT phase refers to the block start; the sine convention refers to
    # theta = 0 and is a quarter period ahead of the cosine the FFT measures.
    start = np.asarray(start_angle, dtype=float)[..., np.newaxis]
    return orders, spectrum * np.exp(-1j * orders * start + 0.5j * np.pi)


def _block_spectrum(tracked: AngleSignal, revolutions: int, window) -> OrderSpectrum:
    size = revolutions * tracked.samples_per_rev
    orders, coefficients = sine_coefficients(tracked.signal[-size:], tracked.angle[-size],
                                             revolutions, window)
    return OrderSpectrum(orders=orders, amplitude=np.abs(coefficients),
                         phase=np.angle(coefficients))


def _decimation_filter(factor: int, samples_per_rev: int, max_order: float) -> np.ndarray:
    # Pass band up to max_order, stop band from the order that decimation folds back
    # onto max_order; odd length keeps resample_poly's output on the input samples.
    fine_nyquist = 0.5 * factor * samples_per_rev
    width = (samples_per_rev - 2 * max_order) / fine_nyquist
    numtaps, beta = sps.kaiserord(_STOPBAND_DB, width)
    return sps.firwin(numtaps | 1, 1.0 / factor, window=("kaiser", beta))


def _checked_inputs(t, signal, shaft_angle):
    t = np.asarray(t, dtype=float)
    x = np.asarray(signal, dtype=float)
    theta = np.asarray(shaft_angle, dtype=float)
    if not (t.ndim == 1 and t.shape == x.shape == theta.shape and t.size >= 4):
        raise ValueError("t, signal and shaft_angle must be 1-D arrays of one length >= 4")
    steps = np.diff(t)
    if not np.allclose(steps, steps.mean(), rtol=1e-3, atol=0.0) or steps.mean() <= 0:
        raise ValueError("t must be uniformly spaced and increasing")
    if np.any(np.diff(theta) < 0) or theta[-1] <= theta[0]:
        raise ValueError("shaft_angle must be non-decreasing (use the angle of a shaft "
                         "that does not reverse, or flip its sign)")
    return t, x, theta

"""Run-up waterfalls: order maps, time-frequency maps and order slices.

Amplitudes are single-sided peak values (a sine of amplitude ``A`` shows ``A``).
Speeds are handled in [rad/s] and stored in [rpm] only in ``speed_rpm`` for the
plots.  All names are also available from :mod:`pbmva_exudyn.signals.order_analysis`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from scipy import signal as sps

from .order_analysis import angle_domain, sine_coefficients

__all__ = ["FrequencyMap", "OrderMap", "frequency_map", "order_map", "plot_order_slices"]

_RAD_PER_S_TO_RPM = 30.0 / np.pi
# Default colour range of a logarithmic map: 60 dB below its maximum.
_LOG_RANGE = 1e-3
_DEFAULT_SEGMENT_DURATION = 0.1

LABEL_BOX = {"facecolor": "black", "alpha": 0.5, "edgecolor": "none", "pad": 1.5}
"""Box behind white labels on a colour map, readable on dark and light cells alike."""


@dataclass(frozen=True)
class OrderMap:
    """Order spectra of a run-up, one per block of whole revolutions.

    Attributes
    ----------
    speed_rpm : numpy.ndarray
        Mean shaft speed of each block [rpm], shape ``(n_blocks,)``.
    orders : numpy.ndarray
        Orders [-], shape ``(n_orders,)``.
    amplitude : numpy.ndarray
        Single-sided peak amplitude [signal unit], shape ``(n_blocks, n_orders)``.
    """

    speed_rpm: np.ndarray
    orders: np.ndarray
    amplitude: np.ndarray

    def slice(self, order: float) -> np.ndarray:
        """Amplitude [signal unit] against `speed_rpm` of the line nearest `order` [-]."""
        return self.amplitude[:, int(np.argmin(np.abs(self.orders - order)))].copy()

    def binned(self, speed_edges_rpm) -> OrderMap:
        """Average the blocks into speed bins, to compare systems on one speed grid.

        Parameters
        ----------
        speed_edges_rpm : array_like
            Increasing bin edges [rpm].

        Returns
        -------
        OrderMap
            One row per bin, tagged with the bin centre; NaN where a bin is empty.

        Example
        -------
        >>> m = OrderMap(np.array([100.0, 110.0, 300.0]), np.array([1.0]),
        ...              np.array([[1.0], [3.0], [5.0]]))
        >>> m.binned([50, 150, 250]).amplitude.ravel().tolist()
        [2.0, nan]
        """
        edges = np.asarray(speed_edges_rpm, dtype=float)
        bins = np.digitize(self.speed_rpm, edges) - 1
        inside = (bins >= 0) & (bins < edges.size - 1)
        totals = np.zeros((edges.size - 1, self.orders.size))
        np.add.at(totals, bins[inside], self.amplitude[inside])
        counts = np.bincount(bins[inside], minlength=edges.size - 1)[:, np.newaxis]
        with np.errstate(invalid="ignore"):
            mean = totals / counts
        return OrderMap(speed_rpm=0.5 * (edges[:-1] + edges[1:]), orders=self.orders,
                        amplitude=mean)

    def plot(self, ax=None, vmin=None, vmax=None, log=True,
             amplitude_label="Amplitude [-]"):
        """Colour map of amplitude over shaft speed and order.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw in; a new figure is made if omitted.
        vmin, vmax : float, optional
            Colour range [signal unit]; pass the same values to several maps to
            share one scale.  Default: data maximum, and 60 dB below it when `log`.
        log : bool
            Logarithmic colour scale.
        amplitude_label : str
            Colour bar label, with its unit in brackets.

        Returns
        -------
        matplotlib.collections.QuadMesh
            The map; its ``axes`` and ``colorbar`` attributes give the rest.
        """
        return _colour_map(ax, self.speed_rpm, self.orders, self.amplitude, vmin, vmax,
                           log, "Order [-]", amplitude_label)


@dataclass(frozen=True)
class FrequencyMap:
    """Time-frequency amplitude map of a run-up.

    Attributes
    ----------
    speed_rpm : numpy.ndarray
        Mean shaft speed of each segment [rpm], shape ``(n_segments,)``.
    frequency : numpy.ndarray
        Frequency [Hz], shape ``(n_frequencies,)``.
    amplitude : numpy.ndarray
        Single-sided peak amplitude [signal unit], ``(n_segments, n_frequencies)``.
    time : numpy.ndarray
        Centre time of each segment [s].
    """

    speed_rpm: np.ndarray
    frequency: np.ndarray
    amplitude: np.ndarray
    time: np.ndarray

    def plot(self, ax=None, vmin=None, vmax=None, log=True, order_lines=(25, 50, 75),
             amplitude_label="Amplitude [-]", speed_limits=None):
        """Colour map over shaft speed and frequency with dashed order lines.

        The order lines are thin, half transparent and labelled where they leave the axes,
        so that the ridges they follow stay visible.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw in; a new figure is made if omitted.
        vmin, vmax : float, optional
            Colour range [signal unit], see :meth:`OrderMap.plot`.
        log : bool
            Logarithmic colour scale.
        order_lines : sequence of float
            Orders [-] drawn as ``f = order*rpm/60``.
        amplitude_label : str
            Colour bar label, with its unit in brackets.
        speed_limits : (float, float), optional
            Speed axis [rpm] the order lines span; default the map's speeds.

        Returns
        -------
        matplotlib.collections.QuadMesh
        """
        mesh = _colour_map(ax, self.speed_rpm, self.frequency, self.amplitude, vmin, vmax,
                           log, "Frequency [Hz]", amplitude_label)
        ax = mesh.axes
        speeds = np.array(speed_limits if speed_limits is not None else (self.speed_rpm.min(), self.speed_rpm.max()))
        top = float(self.frequency[-1])
        for order in order_lines:
            ax.plot(speeds, order * speeds / 60.0, "--", color="white", linewidth=0.6, alpha=0.6, dashes=(4, 4))
            # labelled where the line leaves the axes: at the right edge, or at the top if it gets there first
            end = min(float(speeds[1]), 60.0 * top / order)
            # on a dark box: beyond the last segment the axes are white
            ax.annotate(f"order {order:g}", (end, order * end / 60.0), xytext=(-4, -3), textcoords="offset points",
                        ha="right", va="top", color="white", fontsize="small", annotation_clip=True,
                        bbox=LABEL_BOX)
        ax.set_ylim(self.frequency[0], top)
        return mesh


def order_map(t, signal, shaft_angle, revolutions_per_block=4, max_order=100, overlap=0.5,
              window="hann") -> OrderMap:
    """Order spectra of a run-up over blocks of whole revolutions.

    Parameters
    ----------
    t : array_like
        Uniformly spaced sample times [s].
    signal : array_like
        Signal samples [any unit].
    shaft_angle : array_like
        Reference shaft angle [rad], non-decreasing.
    revolutions_per_block : int
        Block length [-]; the order resolution is ``1/revolutions_per_block``.
    max_order : float
        Highest order [-].
    overlap : float
        Block overlap fraction [-], in [0, 1).
    window : str or tuple
        :func:`scipy.signal.get_window` name.  Hann suppresses the leakage of
        non-order content (resonances sweep through the orders during a run-up).

    Returns
    -------
    OrderMap
        Blocks tagged with their window-weighted mean shaft speed, the speed the
        windowed amplitude estimate refers to.

    Example
    -------
    >>> t = np.arange(40000) / 20000.0
    >>> theta = 2 * np.pi * (5.0 * t + 5.0 * t**2)
    >>> m = order_map(t, np.sin(25 * theta), theta, max_order=50)
    >>> bool(np.allclose(m.slice(25), 1.0, atol=1e-3))
    True
    """
    tracked = angle_domain(t, signal, shaft_angle, max_order=max_order)
    size = int(revolutions_per_block) * tracked.samples_per_rev
    if size > tracked.signal.size:
        raise ValueError(f"the signal covers {tracked.revolutions:.2f} revolutions, "
                         f"less than one block of {revolutions_per_block}")
    hop = max(1, round(size * (1.0 - overlap)))
    blocks = sliding_window_view(tracked.signal, size)[::hop]
    orders, coefficients = sine_coefficients(
        blocks, sliding_window_view(tracked.angle, size)[::hop, 0],
        int(revolutions_per_block), window)
    keep = orders <= max_order
    return OrderMap(speed_rpm=_weighted_speed_rpm(tracked.speed, size, hop, window),
                    orders=orders[keep], amplitude=np.abs(coefficients[:, keep]))


def frequency_map(t, signal, shaft_speed, segment_duration=None, overlap=0.5,
                  max_frequency=None, window="hann") -> FrequencyMap:
    """Short-time amplitude spectra of a run-up, tagged with shaft speed.

    Parameters
    ----------
    t : array_like
        Uniformly spaced sample times [s].
    signal : array_like
        Signal samples [any unit].
    shaft_speed : array_like
        Reference shaft speed at `t` [rad/s].
    segment_duration : float, optional
        Segment length [s]; default 0.1 s (10 Hz resolution).
    overlap : float
        Segment overlap fraction [-], in [0, 1).
    max_frequency : float, optional
        Highest frequency kept [Hz]; default the Nyquist frequency.
    window : str or tuple
        :func:`scipy.signal.get_window` name.

    Returns
    -------
    FrequencyMap
        Segments tagged with the window-weighted mean shaft speed.

    Example
    -------
    >>> t = np.arange(20000) / 20000.0
    >>> m = frequency_map(t, 2 * np.sin(2 * np.pi * 400 * t), np.full(t.size, 100.0))
    >>> round(float(m.amplitude.max()), 3), round(float(m.frequency[m.amplitude[0].argmax()]))
    (2.0, 400)
    """
    t = np.asarray(t, dtype=float)
    speed = np.asarray(shaft_speed, dtype=float)
    sampling_rate = 1.0 / np.mean(np.diff(t))
    duration = _DEFAULT_SEGMENT_DURATION if segment_duration is None else segment_duration
    size = round(duration * sampling_rate)
    if not 2 <= size <= t.size or speed.shape != t.shape:
        raise ValueError("need 1-D t and shaft_speed of one length, at least one segment")
    overlap_samples = min(size - 1, round(overlap * size))
    frequency, times, spectra = sps.stft(
        np.asarray(signal, dtype=float), fs=sampling_rate, window=window, nperseg=size,
        noverlap=overlap_samples, detrend=False, boundary=None, padded=False,
        scaling="spectrum")
    # scaling="spectrum" gives half the amplitude of a sine on each side of zero
    # frequency; only the DC and Nyquist lines have no mirror image.
    amplitude = 2.0 * np.abs(spectra.T)
    amplitude[:, 0] /= 2.0
    if size % 2 == 0:
        amplitude[:, -1] /= 2.0
    keep = slice(None) if max_frequency is None else frequency <= max_frequency
    return FrequencyMap(
        speed_rpm=_weighted_speed_rpm(speed, size, size - overlap_samples, window),
        frequency=frequency[keep], amplitude=amplitude[:, keep], time=t[0] + times)


def plot_order_slices(order_maps, orders, ax=None, amplitude_label="Amplitude [-]"):
    """Amplitude of chosen orders against shaft speed for several systems.

    Parameters
    ----------
    order_maps : dict[str, OrderMap]
        Maps by system name.
    orders : sequence of float
        Orders to draw [-]; one line per system and order.
    ax : matplotlib.axes.Axes, optional
        Axes to draw in; a new figure is made if omitted.
    amplitude_label : str
        Amplitude axis label, with its unit in brackets.

    Returns
    -------
    matplotlib.axes.Axes

    Example
    -------
    >>> from matplotlib.figure import Figure
    >>> m = OrderMap(np.array([500.0, 1000.0]), np.array([25.0]), np.ones((2, 1)))
    >>> plot_order_slices({"original": m}, [25], ax=Figure().subplots()).get_xlabel()
    'Shaft speed [rpm]'
    """
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots()
    styles = ["-", "--", ":", "-."]
    for colour, (name, system_map) in enumerate(order_maps.items()):
        for line, order in enumerate(orders):
            ax.plot(system_map.speed_rpm, system_map.slice(order), color=f"C{colour}",
                    linestyle=styles[line % len(styles)], label=f"{name}, order {order:g}")
    ax.set_xlabel("Shaft speed [rpm]")
    ax.set_ylabel(amplitude_label)
    ax.legend()
    return ax


def _weighted_speed_rpm(speed, size, hop, window):
    weights = sps.get_window(window, size)
    frames = sliding_window_view(speed, size)[::hop]
    return _RAD_PER_S_TO_RPM * (frames @ weights) / weights.sum()


def _colour_map(ax, speed_rpm, y, amplitude, vmin, vmax, log, ylabel, amplitude_label):
    from matplotlib.colors import LogNorm, Normalize

    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots()
    values = np.ma.masked_invalid(amplitude.T)
    vmax = float(values.max()) if vmax is None else vmax
    if log:
        norm = LogNorm(vmin=vmax * _LOG_RANGE if vmin is None else vmin, vmax=vmax)
    else:
        norm = Normalize(vmin=vmin, vmax=vmax)
    # rasterized: as vectors the thousands of cells make an SVG of megabytes
    mesh = ax.pcolormesh(speed_rpm, y, values, norm=norm, shading="nearest", rasterized=True)
    ax.figure.colorbar(mesh, ax=ax, label=amplitude_label)
    ax.set_xlabel("Shaft speed [rpm]")
    ax.set_ylabel(ylabel)
    return mesh

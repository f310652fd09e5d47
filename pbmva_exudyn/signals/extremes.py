"""Extremes of a sampled smooth signal between its samples (three-point parabolic vertices).

A peak that falls between two samples is missed by the samples' maximum by about
``(pi f / f_s)^2 / 2`` of the oscillation that makes it (0.3 % of a 1250 Hz component sampled
at 49 kHz). The vertex of the parabola through a local extremum and its two neighbours
removes that error to the fourth order in the step. Where the signal is not smooth (a jump
between the samples) a parabola would overshoot, so such samples are left out by the caller.

Example
-------
>>> import numpy as np
>>> t = np.arange(0.0, 1.0, 0.05)
>>> x = np.cos(2 * np.pi * (t - 0.262))  # the peak lies between two samples
>>> round(float(x.max()), 4), round(float(vertex_extremes(x).max()), 4)
(0.9972, 0.9999)
"""

from __future__ import annotations

import numpy as np


def vertex_extremes(values, smooth=None) -> np.ndarray:
    """Values at the vertices of the parabolas through every interior local extremum.

    Parameters
    ----------
    values : array_like
        Uniformly spaced samples [any unit].
    smooth : array_like of bool, optional
        Samples where the signal is smooth; a vertex needs its three samples smooth.

    Returns
    -------
    ndarray
        One value per local maximum or minimum whose vertex lies within a sample of it.
    """
    y = np.asarray(values, dtype=float)
    if y.size < 3:
        return np.empty(0)
    y0, y1, y2 = y[:-2], y[1:-1], y[2:]
    curvature = y0 - 2.0 * y1 + y2
    extremum = ((y1 >= y0) & (y1 >= y2) & (curvature < 0)) | ((y1 <= y0) & (y1 <= y2) & (curvature > 0))
    if smooth is not None:
        ok = np.asarray(smooth, dtype=bool)
        extremum &= ok[:-2] & ok[1:-1] & ok[2:]
    with np.errstate(divide="ignore", invalid="ignore"):
        offset = 0.5 * (y0 - y2) / curvature
    keep = extremum & (np.abs(offset) <= 1.0)
    return (y1 - 0.25 * (y0 - y2) * offset)[keep]

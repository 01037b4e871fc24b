"""Periods of recorded signals (the oscillating plate's tip, the breathing sphere's modal velocity)."""
from __future__ import annotations

import math

import numpy as np


def crossing_period(t: np.ndarray, y: np.ndarray, skip: float) -> tuple[float, int]:
    """Period from the zero crossings of y(t) after t > skip: 2 (t_last - t_first) / (n - 1).
    Returns (period, number of crossings); NaN when fewer than 2 crossings."""
    s = np.sign(y)
    idx = np.nonzero((s[:-1] * s[1:] < 0) & (t[:-1] > skip))[0]
    if len(idx) < 2:
        return math.nan, len(idx)
    tc = t[idx] - y[idx] * (t[idx + 1] - t[idx]) / (y[idx + 1] - y[idx])
    return 2.0 * (tc[-1] - tc[0]) / (len(tc) - 1), len(tc)

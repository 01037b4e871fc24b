"""Neighbour search backed by the C++ cell list (the solver's own)."""
from __future__ import annotations

import numpy as np

from . import _core


def neighbour_pairs(points, radius: float) -> np.ndarray:
    """All pairs (i, j), i < j, of points closer than ``radius`` (strictly), as an (m, 2) int64 array.

    ``points`` has shape (n, d), d = 1, 2 or 3, in metres. Pairs come in ascending i, then in the
    cell-list order of j; sort them if a canonical order is needed.
    """
    pts = np.ascontiguousarray(points, dtype=float)
    if pts.ndim != 2 or not 1 <= pts.shape[1] <= 3:
        raise ValueError(f"points must have shape (n, d) with d in 1..3, got {pts.shape}")
    if not np.all(np.isfinite(pts)):
        raise ValueError("points must be finite")
    if not (np.isfinite(radius) and radius > 0):
        raise ValueError(f"radius must be a finite value > 0 m, got {radius!r}")
    return _core.neighbour_pairs(pts, float(radius))

"""Particle lattices. Particles sit at the centres of cubic cells of side dx, so a body of extent
[x0, x1] x [y0, y1] holds exactly its own volume: (x1 - x0)(y1 - y0) / dx^2 particles, each of volume dx^2."""
from __future__ import annotations

import numpy as np

from . import memory


def _count(lo: float, hi: float, dx: float, axis: str) -> int:
    if not (np.isfinite(lo) and np.isfinite(hi) and hi > lo):
        raise ValueError(f"lattice: {axis} range must satisfy {axis}_min < {axis}_max, got [{lo}, {hi}]")
    if not (np.isfinite(dx) and dx > 0):
        raise ValueError(f"lattice: dx must be a finite value > 0 m, got {dx}")
    n = (hi - lo) / dx
    k = int(round(n))
    if k < 1 or abs(n - k) > 1e-6 * max(1.0, n):
        raise ValueError(f"lattice: the {axis} extent {hi - lo} m is not a whole number of dx = {dx} m")
    return k


def _axis(lo: float, hi: float, dx: float, axis: str) -> np.ndarray:
    return lo + dx * (np.arange(_count(lo, hi, dx, axis)) + 0.5)


def rectangle(x_min: float, x_max: float, y_min: float, y_max: float, dx: float) -> np.ndarray:
    """Cell-centred square lattice filling the rectangle; shape (n, 2), row-major in x then y.
    memory.InsufficientMemory if a run of that many particles would not fit."""
    memory.check(_count(x_min, x_max, dx, "x") * _count(y_min, y_max, dx, "y"), 2, dx)
    X, Y = np.meshgrid(_axis(x_min, x_max, dx, "x"), _axis(y_min, y_max, dx, "y"), indexing="ij")
    return np.column_stack([X.ravel(), Y.ravel()])


def box(x_min: float, x_max: float, y_min: float, y_max: float, z_min: float, z_max: float,
        dx: float) -> np.ndarray:
    """Cell-centred cubic lattice filling the box; shape (n, 3). memory.InsufficientMemory if a run
    of that many particles would not fit."""
    memory.check(_count(x_min, x_max, dx, "x") * _count(y_min, y_max, dx, "y") * _count(z_min, z_max, dx, "z"), 3, dx)
    X, Y, Z = np.meshgrid(_axis(x_min, x_max, dx, "x"), _axis(y_min, y_max, dx, "y"),
                          _axis(z_min, z_max, dx, "z"), indexing="ij")
    return np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])

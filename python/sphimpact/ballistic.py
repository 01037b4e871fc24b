"""Ballistic-limit analysis: the Recht-Ipson residual-velocity law and its fit.

Recht & Ipson (J. Appl. Mech. 30, 1963) write the residual velocity of a projectile that perforates
a plate as

    v_r = a (v_i^p - v_bl^p)^(1/p)    for v_i > v_bl,   v_r = 0 below,

v_i the impact velocity, v_bl the ballistic limit, a <= 1 and p >= 1 fitted (for a rigid blunt
projectile that pushes out a plug, momentum and energy balance give p = 2 and
a = m_p / (m_p + m_plug)). All velocities in m/s.

The fit (Lambert-Jonas style, least squares in v_r): for a given p the law is linear in v_i^p,
v_r^p = A v_i^p + B with A = a^p and B = -a^p v_bl^p, so A and B come from a linear fit; p is
then the one-dimensional minimiser of the residual sum of squares in v_r (a grid, then golden
section). With two perforating points p is held at 2.
"""
from __future__ import annotations

import math

import numpy as np

P_RANGE = (1.0, 8.0)    # exponents searched; the plugging value 2 lies inside
P_FIXED = 2.0           # with too few points to fit p as well


def recht_ipson(v_impact, a: float, p: float, v_bl: float) -> np.ndarray:
    """v_r = a (v_i^p - v_bl^p)^(1/p) for v_i > v_bl, else 0 (m/s)."""
    v = np.asarray(v_impact, dtype=float)
    gap = np.clip(v ** p - v_bl ** p, 0.0, None)
    return a * gap ** (1.0 / p)


def _fit_at(v_i: np.ndarray, v_r: np.ndarray, p: float) -> tuple[float, float, float] | None:
    """(a, v_bl, residual sum of squares in v_r) of the linear fit at exponent p; None when the
    fit has no positive slope or puts v_bl at or below zero."""
    x, y = v_i ** p, v_r ** p
    A, B = np.polyfit(x, y, 1)
    if not (A > 0 and B < 0):
        return None
    a, v_bl = A ** (1.0 / p), (-B / A) ** (1.0 / p)
    rss = float(np.sum((v_r - recht_ipson(v_i, a, p, v_bl)) ** 2))
    return a, v_bl, rss


def fit_recht_ipson(v_impact, v_residual) -> dict | None:
    """Fit the law to perforating runs (v_r > 0 at v_i): {a, p, v_bl, rms (m/s), points,
    p_fitted, p_at_bound}; None with fewer than two points or no admissible fit. ``p_at_bound``:
    the best p is an end of P_RANGE, i.e. the points do not follow the law's shape (residual
    velocities that do not fall towards zero near the limit)."""
    v_i = np.asarray(v_impact, dtype=float)
    v_r = np.asarray(v_residual, dtype=float)
    keep = np.isfinite(v_i) & np.isfinite(v_r) & (v_r > 0) & (v_i > 0)
    v_i, v_r = v_i[keep], v_r[keep]
    if len(v_i) < 2 or np.ptp(v_i) == 0:
        return None
    if len(v_i) == 2:
        p_best = P_FIXED
    else:
        grid = np.linspace(*P_RANGE, 57)
        scored = [(f[2], p) for p in grid if (f := _fit_at(v_i, v_r, p)) is not None]
        if not scored:
            return None
        _, p0 = min(scored)
        step = grid[1] - grid[0]
        p_best = _golden(lambda p: _score(v_i, v_r, p), max(P_RANGE[0], p0 - step), min(P_RANGE[1], p0 + step))
    fit = _fit_at(v_i, v_r, p_best)
    if fit is None:
        return None
    a, v_bl, rss = fit
    return {"a": float(a), "p": float(p_best), "v_bl": float(v_bl), "rms": math.sqrt(rss / len(v_i)), "points": int(len(v_i)),
            "p_fitted": len(v_i) > 2,
            "p_at_bound": bool(len(v_i) > 2 and min(abs(p_best - b) for b in P_RANGE) < 1e-3)}


def _score(v_i: np.ndarray, v_r: np.ndarray, p: float) -> float:
    fit = _fit_at(v_i, v_r, p)
    return math.inf if fit is None else fit[2]


def _golden(f, lo: float, hi: float, tol: float = 1e-6) -> float:
    """The minimiser of a unimodal f on [lo, hi] by golden-section search."""
    g = (math.sqrt(5.0) - 1.0) / 2.0
    c, d = hi - g * (hi - lo), lo + g * (hi - lo)
    fc, fd = f(c), f(d)
    while hi - lo > tol * max(1.0, abs(lo)):
        if fc <= fd:
            hi, d, fd = d, c, fc
            c = hi - g * (hi - lo)
            fc = f(c)
        else:
            lo, c, fc = c, d, fd
            d = lo + g * (hi - lo)
            fd = f(d)
    return 0.5 * (lo + hi)

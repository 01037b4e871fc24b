"""Where the hinges of a struck cantilever acted, read from the state the run leaves (independent of
how often the time series is sampled); shared by the SPH cases and the fibre beam model.

- Residual curvature kappa_r = kappa - M / (E I) (1/m): the curvature a section keeps once its
  moment is taken off elastically. For a section in uniaxial stress it is exact whatever its
  residual stresses (M = E I kappa - E int eps_p eta dA), so it is the permanent curvature the
  hinges left; reported in the sense of the impact (the bending the blow causes is positive).
- Section plastic work (J per metre of span); Parkes' is M0 kappa along the span.
- Interior local maxima of kappa_r smoothed over one depth H, between H from the tip (the shear zone
  under the striker) and ``hinge_root_band`` from the root, each with its prominence;
  ``arrest_position`` is xi / L of the largest one whose prominence is at least ``PROMINENCE`` of
  its height and whose height is at least ``MIN_KINK`` of the yield curvature kappa_y = M_y / (E I)
  (M_y = 2/3 M0 of the rectangle; null in summary.json when there is none). A rigid-plastic travelling hinge
  leaves kappa_r falling monotonically from the tip (Parkes), so no interior maximum; a hinge
  arrested by elastic waves leaves a kink.
- Root plastic rotation theta_p(t) = the integral of kappa_r over ``hinge_root_band`` (rad) at every
  sample, and ``root_hinge_time``: when it first reaches ``ROOT_ROTATION_FRACTION`` of Parkes'
  root rotation theta_r, interpolated between samples (a cumulative quantity, so the time converges
  as samples are added, unlike a peak-rate location). Parkes' own, ``root_hinge_time_theory``, is
  t1 plus the time his root hinge takes to turn that far.
"""
from __future__ import annotations

import math

import numpy as np

from ... import theory
from ...diagnostics import first_crossing
from .cantilever_model import effective_modulus, parkes_theory, plastic_moment

PROMINENCE = 0.25             # an arrest kink must stand this fraction of its height above its surroundings
MIN_KINK = 0.01               # ... and reach this fraction of the yield curvature (below: elastic noise)
ROOT_ROTATION_FRACTION = 0.01  # of Parkes' root rotation: the root hinge has formed


def residual_curvature(curvature, moment, p: dict) -> np.ndarray:
    """kappa - M / (E I) in the sense of the impact (1/m). ``curvature`` and ``moment`` in the
    convention of ``diagnostics.BeamSections`` and of the beam model (sagging positive, M = E I kappa
    elastically); the blow (in -y) bends the beam hogging, hence the sign."""
    EI = effective_modulus(p) * theory.rectangular_second_moment(p["b"], p["H"])
    return -(np.asarray(curvature, dtype=float) - np.asarray(moment, dtype=float) / EI)


def smooth(values: np.ndarray, spacing: float, width: float) -> np.ndarray:
    """Moving average over ``width`` (m) of values at uniform ``spacing`` (m), shrinking at the ends."""
    n = max(1, int(round(width / spacing)))
    if n % 2 == 0:
        n += 1
    box = np.ones(n)
    total = np.convolve(values, box, mode="same")
    count = np.convolve(np.ones_like(values), box, mode="same")
    return total / count


def prominence(y: np.ndarray, i: int) -> float:
    """Topographic prominence of y[i]: its height above the higher of the lowest points between it and
    the nearest higher value on either side (or the array's end)."""
    left = y[:i][::-1]
    higher = np.nonzero(left > y[i])[0]
    base_l = left[:higher[0]].min() if higher.size else (left.min() if left.size else y[i])
    right = y[i + 1:]
    higher = np.nonzero(right > y[i])[0]
    base_r = right[:higher[0]].min() if higher.size else (right.min() if right.size else y[i])
    return float(y[i] - max(base_l, base_r))


def interior_maxima(xi: np.ndarray, values: np.ndarray, lo: float, hi: float) -> list[dict]:
    """Local maxima of ``values`` at positions ``xi`` strictly inside [lo, hi], each
    {xi, value, prominence} (prominence within the range), largest value first."""
    order = np.argsort(xi)
    x, y = xi[order], values[order]
    inside = np.nonzero((x >= lo) & (x <= hi))[0]
    x, y = x[inside], y[inside]
    peaks = [k for k in range(1, len(y) - 1) if y[k] > y[k - 1] and y[k] >= y[k + 1] and y[k] > 0]
    found = [{"xi": float(x[k]), "value": float(y[k]), "prominence": prominence(y, k)} for k in peaks]
    return sorted(found, key=lambda m: -m["value"])


def yield_curvature(p: dict) -> float:
    """kappa_y = M_y / (E I), 1/m: the section's first yield, M_y = 2/3 M0 of a rectangle."""
    return 2.0 / 3.0 * plastic_moment(p) / (effective_modulus(p) * theory.rectangular_second_moment(p["b"], p["H"]))


def arrest(maxima: list[dict], kappa_y: float) -> dict | None:
    """The largest maximum at least MIN_KINK kappa_y high whose prominence is at least PROMINENCE of
    its height, or None."""
    return next((m for m in maxima if m["value"] >= MIN_KINK * kappa_y and m["prominence"] >= PROMINENCE * m["value"]),
                None)


def root_rotation(kappa_r: np.ndarray, xi: np.ndarray, spacing: float, p: dict) -> np.ndarray:
    """Plastic rotation (rad) of the root band: kappa_r integrated over the sections within
    ``hinge_root_band`` of the root; ``kappa_r`` (..., sections)."""
    band = xi >= p["L"] - p["hinge_root_band"]
    return np.sum(kappa_r[..., band], axis=-1) * spacing


def record(series: dict, p: dict, centres: np.ndarray) -> dict:
    """The record of one run from its series (``bending_curvature``, ``bending_moment``,
    ``section_plastic_work`` per sample and section at reference x ``centres``): the final residual
    curvature and plastic work along the span, the interior maxima, arrest_position, the root's
    plastic rotation in time and root_hinge_time."""
    L, H = p["L"], p["H"]
    xi = L - np.asarray(centres, dtype=float)
    spacing = float(np.mean(np.abs(np.diff(centres))))
    kr_t = residual_curvature(series["bending_curvature"], series["bending_moment"], p)
    kr = kr_t[-1]
    smoothed = smooth(kr, spacing, H)          # centres are evenly spaced and ordered
    maxima = interior_maxima(xi, smoothed, H, L - p["hinge_root_band"])
    theta = root_rotation(kr_t, xi, spacing, p)
    th = parkes_theory(p)
    kink = arrest(maxima, yield_curvature(p))
    return {"xi": xi, "residual_curvature": kr, "residual_curvature_smoothed": smoothed,
            "section_plastic_work": np.asarray(series["section_plastic_work"][-1], dtype=float),
            "interior_maxima": maxima, "arrest": kink,
            "arrest_position": kink["xi"] / L if kink else math.nan,
            "time": np.asarray(series["time"], dtype=float), "root_plastic_rotation": theta,
            "root_hinge_time": first_crossing(series["time"], theta, ROOT_ROTATION_FRACTION * th.root_rotation),
            "root_hinge_time_theory": th.root_hinge_rotation_time(ROOT_ROTATION_FRACTION * th.root_rotation)}


def figures(rec: dict) -> dict:
    """The record's figures for summary.json: arrest_position (xi / L), the kink's smoothed residual
    curvature (1/m) and prominence over it (None when there is no kink); root_hinge_time (s) and
    Parkes' like for like."""
    kink = rec["arrest"]
    return {"arrest_position": rec["arrest_position"] if kink else None,
            "arrest_curvature": kink["value"] if kink else None,
            "arrest_prominence": kink["prominence"] / kink["value"] if kink else None,
            "root_hinge_time": rec["root_hinge_time"], "root_hinge_time_theory": rec["root_hinge_time_theory"]}


def describe(arrest_position) -> str:
    """arrest_position for a one-line report."""
    return "none" if arrest_position is None else f"{arrest_position:.3f} L"


def store(path: str, rec: dict) -> None:
    """The record's profiles under /analysis/residual of results.h5 (with units)."""
    import h5py
    with h5py.File(path, "a") as f:
        g = f.require_group("analysis").require_group("residual")
        for key, unit in (("xi", "m"), ("residual_curvature", "1/m"), ("residual_curvature_smoothed", "1/m"),
                          ("section_plastic_work", "J/m"), ("root_plastic_rotation", "rad")):
            if key in g:
                del g[key]
            g.create_dataset(key, data=np.asarray(rec[key], dtype=float)).attrs["unit"] = unit
        if "interior_maxima" in g:
            del g["interior_maxima"]
        g.create_dataset("interior_maxima", data=np.array([[m["xi"], m["value"], m["prominence"]]
                                                           for m in rec["interior_maxima"]]).reshape(-1, 3))
        g.attrs["description"] = ("residual curvature kappa - M/(E I) (sense of the impact) and plastic work per "
                                  "metre along the span at the end of the run, xi from the tip; root_plastic_rotation "
                                  "at every sample of /timeseries; interior_maxima: rows (xi m, "
                                  "smoothed residual curvature 1/m, prominence 1/m), largest first")

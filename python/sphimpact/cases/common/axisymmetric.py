"""Shared pieces of the axisymmetric cases (bodies of revolution about the y axis, x = r): the
scheme check and the meridian-plane lattices. Masses and energies of these runs are per radian;
a case's summary gives whole-body values (x 2 pi) where it says so."""
from __future__ import annotations

import math

import numpy as np

from ... import lattice
from .base import ParameterError

# Whole body from per radian.
REVOLUTION = 2.0 * math.pi


def require_scheme(p: dict) -> None:
    """The axisymmetric geometry needs the total-Lagrangian scheme with gradient order 1."""
    if p["formulation"] != "total" or p["gradient_order"] != 1:
        raise ParameterError(f"formulation: an axisymmetric case needs formulation=total with gradient_order=1, got "
                             f"formulation={p['formulation']}, gradient_order={p['gradient_order']}")


def cylinder(radius: float, z_min: float, z_max: float, dx: float) -> np.ndarray:
    """A solid cylinder's meridian section: rings at r = (k + 1/2) dx < radius, z cell-centred in
    [z_min, z_max]; shape (n, 2) as (r, z)."""
    return lattice.rectangle(0.0, radius, z_min, z_max, dx)


def ball(radius: float, dx: float) -> np.ndarray:
    """A solid sphere's meridian half-disc: the rings of the cylinder r, |z| < radius whose centres
    lie inside the sphere; shape (n, 2) as (r, z)."""
    pts = cylinder(radius, -radius, radius, dx)
    return pts[np.hypot(pts[:, 0], pts[:, 1]) < radius]

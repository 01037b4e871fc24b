"""SPH smoothing kernels, evaluated by the C++ core (the same code the solver inlines).

Every kernel is W(r, h) = sigma_d / h^d w(r/h) with compact support r < support * h; ``dW`` is dW/dr.

- ``cubic_spline``: M4 B-spline (Monaghan & Lattanzio 1985), support 2h,
  sigma = 2/3, 10/(7 pi), 1/pi in 1D, 2D, 3D.
- ``wendland_c2``: Wendland C2 (Wendland 1995; Dehnen & Aly 2012), support 2h,
  1D (1 - q/2)^3 (1.5 q + 1) with sigma = 5/8; 2D/3D (1 - q/2)^4 (2 q + 1), sigma = 7/(4 pi), 21/(16 pi).
- ``quintic``: M6 spline (Morris 1996), support 3h, sigma = 1/120, 7/(478 pi), 1/(120 pi).

The names and supports are the core's kernel table (``sphimpact.names.KERNELS``).
"""
from __future__ import annotations

import numpy as np

from . import _core
from .names import KERNEL_NAMES


class Kernel:
    """A smoothing kernel of one dimension. ``W`` and ``dW`` take arrays of r (m) and h (m)."""

    def __init__(self, name: str, dim: int):
        if name not in KERNEL_NAMES:
            raise ValueError(f"kernel: unknown name {name!r} (allowed: {', '.join(KERNEL_NAMES)})")
        if dim not in (1, 2, 3):
            raise ValueError(f"kernel: dim must be 1, 2 or 3, got {dim!r}")
        self.name, self.dim = name, dim
        self.support = _core.kernel_support(name)  # in units of h

    def W(self, r, h: float) -> np.ndarray:
        """Kernel value W(r, h), 1/m^dim."""
        return _core.kernel_W(self.name, self.dim, np.asarray(r, dtype=float), float(h))

    def dW(self, r, h: float) -> np.ndarray:
        """Radial derivative dW/dr, 1/m^(dim+1)."""
        return _core.kernel_dW(self.name, self.dim, np.asarray(r, dtype=float), float(h))

    def __repr__(self) -> str:
        return f"Kernel({self.name!r}, dim={self.dim})"


def kernel(name: str, dim: int) -> Kernel:
    """The kernel called ``name`` in ``dim`` dimensions."""
    return Kernel(name, dim)

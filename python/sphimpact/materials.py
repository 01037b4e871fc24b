"""Material models. Parameters in SI units; each is validated once, at construction."""
from __future__ import annotations

import math

from . import _core


def ElasticMaterial(density: float, youngs_modulus: float, poisson_ratio: float, eos: str = "linear",
                    mg_sound_speed: float = 0.0, mg_slope: float = 0.0, mg_gamma: float = 0.0):
    """A hypoelastic solid (Jaumann rate) with an equation of state for the pressure.

    density: reference density rho0, kg/m^3 (> 0). youngs_modulus: E, Pa (> 0).
    poisson_ratio: nu, in (-1, 0.5). eos: ``"linear"`` p = K (rho/rho0 - 1), K = E / (3 (1 - 2 nu)),
    or ``"mie_gruneisen"`` with bulk sound speed ``mg_sound_speed`` (m/s; 0 means sqrt(K/rho0)),
    Hugoniot slope ``mg_slope`` and Grueneisen parameter ``mg_gamma``.
    """
    for name, value in (("density", density), ("youngs_modulus", youngs_modulus),
                        ("poisson_ratio", poisson_ratio)):
        if not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ValueError(f"{name} must be a finite number, got {value!r}")
    return _core.ElasticParameters(float(density), float(youngs_modulus), float(poisson_ratio), eos,
                                   float(mg_sound_speed), float(mg_slope), float(mg_gamma))

"""Børvik's projectile and plate, shared by ``borvik-plate`` (axisymmetric, normal impact) and
``borvik-oblique`` (3D, oblique): the measured ballistic limit, the hardened projectile's parameters
and material, its nominal mass and the plug's (SI units)."""
from __future__ import annotations

import math

from ...materials import J2Material
from .base import Parameter

_POS = dict(low=0.0, low_open=True)

# Børvik et al.: the measured ballistic limit of this plate and projectile at normal impact, m/s.
MEASURED_BALLISTIC_LIMIT = 184.5


def projectile_parameters() -> tuple:
    """The hardened Arne tool-steel projectile: density, elasticity, J2 yield and hardening."""
    return (
        Parameter("projectile_rho", 7850.0, "kg/m^3", "projectile density", **_POS),
        Parameter("projectile_E", 204e9, "Pa", "projectile Young's modulus", **_POS),
        Parameter("projectile_nu", 0.33, "", "projectile Poisson's ratio", low=-1.0, high=0.5, low_open=True,
                  high_open=True),
        Parameter("projectile_yield", 1.9e9, "Pa", "projectile J2 yield stress", **_POS),
        Parameter("projectile_hardening", 15e9, "Pa", "projectile plastic modulus", low=0.0),
    )


def projectile_material(p: dict):
    return J2Material(p["projectile_rho"], p["projectile_E"], p["projectile_nu"], yield_stress=p["projectile_yield"],
                      hardening_modulus=p["projectile_hardening"])


def projectile_mass(p: dict) -> float:
    """kg, the whole built-in projectile: rho pi D^2 L_p / 4 (every nose: their volumes are equal)."""
    return p["projectile_rho"] * math.pi * p["projectile_diameter"] ** 2 * p["projectile_length"] / 4


def nominal_plug_mass(p: dict) -> float:
    """kg, the plate's mass under the projectile's face: rho h pi D^2 / 4."""
    return p["rho"] * p["plate_thickness"] * math.pi * p["projectile_diameter"] ** 2 / 4

"""Closed-form reference solutions used by the cases and the tests (SI units)."""
from __future__ import annotations

import math

FIRST_MODE_KL = 1.875104068711961  # root of 1 + cos(kL) cosh(kL) = 0, first cantilever mode


def plate_first_mode_period(E: float, nu: float, rho: float, L: float, H: float) -> float:
    """Period (s) of the first bending mode of a clamped-free plate in plane strain (thin-plate
    theory, Gray, Monaghan & Swift 2001): omega^2 = E H^2 k^4 / (12 rho (1 - nu^2)), k L = 1.875."""
    k = FIRST_MODE_KL / L
    omega = math.sqrt(E * H**2 * k**4 / (12.0 * rho * (1.0 - nu**2)))
    return 2.0 * math.pi / omega


def bar_wave_speed(E: float, rho: float) -> float:
    """Longitudinal wave speed of a thin bar (uniaxial stress), sqrt(E / rho), m/s."""
    return math.sqrt(E / rho)


def plane_stress_wave_speed(E: float, nu: float, rho: float) -> float:
    """Dilatational wave speed of a plate in plane stress, sqrt(E / (rho (1 - nu^2))), m/s."""
    return math.sqrt(E / (rho * (1.0 - nu**2)))


def longitudinal_wave_speed(E: float, nu: float, rho: float) -> float:
    """Dilatational wave speed in 3D / plane strain, sqrt(E (1 - nu) / ((1 + nu)(1 - 2 nu) rho)), m/s."""
    return math.sqrt(E * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu) * rho))

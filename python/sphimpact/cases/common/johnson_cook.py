"""The Johnson-Cook metal of the fracture cases: its parameter table (strength, adiabatic heating,
failure, the bonds' cohesive softening) with a case's defaults, and the material built from it.

Strength Y = (A + B eps_p^n)(1 + C ln max(epsdot_p / epsdot_0, 1))(1 - T*^m); failure
eps_f = (D1 + D2 exp(D3 eta))(1 + D4 ln max(epsdot_p / epsdot_0, 1))(1 + D5 T*), the criterion
``johnson_cook`` (a bond fails on the mean damage of its ends); SI units.
"""
from __future__ import annotations

from ... import fracture as fr
from ...materials import JohnsonCookMaterial
from .base import Parameter, nonlocal_parameter

_POS = dict(low=0.0, low_open=True)


def parameters(*, a: float, b: float, n: float, c: float, reference_rate: float, m: float, melt: float,
               specific_heat: float, d: tuple, fracture_energy: float, room: float = 293.0,
               taylor_quinney: float = 0.9, bond_ends: str = "mean", nonlocal_radius: float = 0.0,
               erosion_sound_speed_ratio: float = 0.0) -> tuple:
    """The table jc_a .. erosion_sound_speed_ratio with these defaults (d: D1..D5)."""
    return (
        Parameter("jc_a", a, "Pa", "Johnson-Cook A (yield stress)", **_POS),
        Parameter("jc_b", b, "Pa", "Johnson-Cook B (hardening)", low=0.0),
        Parameter("jc_n", n, "", "Johnson-Cook n (hardening exponent)", **_POS),
        Parameter("jc_c", c, "", "Johnson-Cook C (rate sensitivity)", low=0.0),
        Parameter("jc_reference_rate", reference_rate, "1/s",
                  "Johnson-Cook reference strain rate (strength and failure)", **_POS),
        Parameter("jc_m", m, "", "Johnson-Cook m (thermal softening exponent)", **_POS),
        Parameter("melt_temperature", melt, "K", "melting temperature (0: no thermal softening)", low=0.0),
        Parameter("room_temperature", room, "K", "initial temperature", **_POS),
        Parameter("specific_heat", specific_heat, "J/(kg K)", "specific heat (0: no thermal softening)", low=0.0),
        Parameter("taylor_quinney", taylor_quinney, "", "share of plastic work turned into heat", low=0.0, high=1.0),
        Parameter("jc_d1", d[0], "", "Johnson-Cook failure D1"),
        Parameter("jc_d2", d[1], "", "Johnson-Cook failure D2"),
        Parameter("jc_d3", d[2], "", "Johnson-Cook failure D3 (triaxiality)"),
        Parameter("jc_d4", d[3], "", "Johnson-Cook failure D4 (rate)"),
        Parameter("jc_d5", d[4], "", "Johnson-Cook failure D5 (temperature)"),
        Parameter("fracture_energy", fracture_energy, "J/m^2",
                  "G_c of the bonds' cohesive softening (0: break at once)", low=0.0),
        Parameter("bond_ends", bond_ends, "", "a bond fails on the mean damage of its ends or on the larger (max: "
                  "a failed point breaks all its bonds, as an eroded element)", choices=("mean", "max")),
        nonlocal_parameter(nonlocal_radius),
        Parameter("erosion_sound_speed_ratio", erosion_sound_speed_ratio, "",
                  "a point whose sound speed passes this multiple of the material's longitudinal speed fails "
                  "(bonds cut, stress zeroed, contact only: a runaway state, as an eroded element; 0: never)",
                  low=0.0),
    )



# The perforation cases' erosion ratio: a plate particle three times its material's sound speed has a
# runaway deformation (a family near degenerate before its last bonds broke).
PLATE_EROSION_SOUND_SPEED_RATIO = 3.0


def weldox_460e(*, bond_ends: str = "mean") -> tuple:
    """The plate steel of the perforation cases, Weldox 460 E (Børvik, Hopperstad, Berstad & Langseth,
    Eur. J. Mech. A/Solids 20, 2001): density, elasticity and the Johnson-Cook table with its constants."""
    return (
        Parameter("rho", 7850.0, "kg/m^3", "plate density", **_POS),
        Parameter("E", 200e9, "Pa", "plate Young's modulus", **_POS),
        Parameter("nu", 0.33, "", "plate Poisson's ratio", low=-1.0, high=0.5, low_open=True, high_open=True),
        *parameters(a=490e6, b=807e6, n=0.73, c=0.0114, reference_rate=5e-4, m=0.94, melt=1800.0,
                    specific_heat=452.0, d=(0.0705, 1.732, -0.54, -0.015, 0.0), fracture_energy=0.0,
                    bond_ends=bond_ends, erosion_sound_speed_ratio=PLATE_EROSION_SOUND_SPEED_RATIO),
    )

def material(p: dict):
    """JohnsonCookMaterial (density rho, E, nu) with Johnson-Cook failure, from the table's values."""
    failure = fr.FailureCriterion("johnson_cook", jc_d1=p["jc_d1"], jc_d2=p["jc_d2"], jc_d3=p["jc_d3"],
                                  jc_d4=p["jc_d4"], jc_d5=p["jc_d5"], jc_reference_rate=p["jc_reference_rate"],
                                  fracture_energy=p["fracture_energy"], bond_ends=p["bond_ends"],
                                  nonlocal_radius=p["nonlocal_radius"],
                                  erosion_sound_speed_ratio=p["erosion_sound_speed_ratio"])
    return JohnsonCookMaterial(p["rho"], p["E"], p["nu"], a=p["jc_a"], b=p["jc_b"], n=p["jc_n"], c=p["jc_c"],
                               reference_rate=p["jc_reference_rate"], m=p["jc_m"],
                               room_temperature=p["room_temperature"], melt_temperature=p["melt_temperature"],
                               specific_heat=p["specific_heat"], taylor_quinney=p["taylor_quinney"],
                               failure=failure)

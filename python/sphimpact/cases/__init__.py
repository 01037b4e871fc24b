"""Runnable cases, by name. Each module defines CASE (a sphimpact.cases.common.base.Case)."""
from __future__ import annotations

from .common.base import Case, Parameter, ParameterError
from . import (borvik_oblique, borvik_plate, elastic_bar, kalthoff_winkler, oscillating_plate, parkes, parkes_beam, plastic_wave,
               plate_perforation, severance, spall, sphere_breathing, taylor_bar)

CASES: dict[str, Case] = {c.name: c for c in (oscillating_plate.CASE, elastic_bar.CASE, parkes.CASE,
                                              parkes.STEEL_CASE, parkes_beam.CASE,
                                              plastic_wave.CASE, spall.CASE, severance.CASE,
                                              kalthoff_winkler.CASE, plate_perforation.CASE,
                                              sphere_breathing.CASE, taylor_bar.CASE, borvik_plate.CASE,
                                              borvik_oblique.CASE)}


def get_case(name: str) -> Case:
    if name not in CASES:
        raise ParameterError(f"case: unknown case {name!r} (known: {', '.join(sorted(CASES))})")
    return CASES[name]


__all__ = ["CASES", "Case", "Parameter", "ParameterError", "get_case"]

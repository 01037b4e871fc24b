"""The Parkes cantilever cases (set-up in ``cantilever.py``, model and analysis in
``cantilever_model.py``, their parameter tables in ``cantilever_model.PRESETS``).

``parkes``: annealed aluminium, energy ratio ~40 and W_f/L ~ 0.09, a regime where Parkes'
rigid-plastic theory is a fair reference. ``parkes-steel``: mild steel, energy ratio ~17, the
elastic-plastic regime where elastic-plastic beam analyses report the hinge arrested near mid-span.

Both default to the total-Lagrangian formulation with hourglass_alpha = 0.1 and hourglass_yield on:
the updated-Lagrangian root hinge is not converged in aluminium (it collapses into the particle
column next to the clamp) and zig-zags from column to column in steel; the hourglass penalty scales
with E, so a full one stiffens plastic flow. Steel's lumped striker sits about the axis
(``striker_spread=axis``), nearly the point mass of the beam analyses: in that regime where the
travelling hinge is arrested depends on the striker's rotary inertia; aluminium's is spread over the
tip's depth. Measurements: docs/validation.md, sections Parkes cantilever and Elastic-plastic regime.
"""
from __future__ import annotations

from .common.cantilever import make_case
from .common.cantilever_model import PRESETS

CASE = make_case("parkes", "aluminium cantilever struck at the tip (Parkes problem); hinge travel against theory",
                 PRESETS["parkes"])

STEEL_CASE = make_case("parkes-steel",
                       "mild-steel cantilever struck at the tip: the elastic-plastic regime (hinge arrest)",
                       PRESETS["parkes-steel"])

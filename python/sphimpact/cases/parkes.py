"""The Parkes cantilever cases (set-up and analysis in ``cantilever.py``).

``parkes``: annealed aluminium, energy ratio ~40 and W_f/L ~ 0.09, a regime where Parkes'
rigid-plastic theory is a fair reference. ``parkes-steel``: mild steel, energy ratio ~17, the
elastic-plastic regime where elastic-plastic beam analyses report the hinge arrested near mid-span.
"""
from __future__ import annotations

from .cantilever import make_case, parameters

CASE = make_case(
    "parkes", "aluminium cantilever struck at the tip (Parkes problem); hinge travel against theory",
    parameters(rho=2700.0, E=70e9, nu=0.33, sigma0=35e6, L=0.1, H=0.01, b=0.01, G=0.05, V0=6.0, dx=0.001))

STEEL_CASE = make_case(
    "parkes-steel", "mild-steel cantilever struck at the tip: the elastic-plastic regime (hinge arrest)",
    parameters(rho=7850.0, E=210e9, nu=0.3, sigma0=250e6, L=0.2, H=0.01, b=0.01, G=1.0, V0=5.0, dx=0.001))

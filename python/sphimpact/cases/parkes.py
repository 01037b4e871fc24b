"""The Parkes cantilever cases (set-up and analysis in ``cantilever.py``).

``parkes``: annealed aluminium, energy ratio ~40 and W_f/L ~ 0.09, a regime where Parkes'
rigid-plastic theory is a fair reference. ``parkes-steel``: mild steel, energy ratio ~17, the
elastic-plastic regime where elastic-plastic beam analyses report the hinge arrested near mid-span.

Both default to the total-Lagrangian formulation with hourglass_alpha = 0.1. Measured: the updated-
Lagrangian aluminium case is not converged: its final tip deflection / theory went from 1.022 at
H/dx = 10 to 1.572 at H/dx = 20, the plastic hinge collapsing into the first particle column next to
the clamp. In steel at H/dx = 10 the updated-Lagrangian run developed a column-to-column zig-zag in
the root hinge, with section resultants that cannot be right for a free cantilever (axial force 7-12
kN = 0.3-0.5 sigma0 b H, shear force 5-6 kN, the root moment capped near 0.6 M0 while yielding) and
a tip deflection 1.7x Parkes'; the total-Lagrangian run keeps the root moment at M0 (1.00-1.04), the
axial force below 0.8 kN and the shear force near 0.5 kN. alpha = 0.1 rather than 1, and
hourglass_yield on: the penalty scales with E and stiffened plastic flow (aluminium case, before
hourglass_yield: W_f / theory 0.80 at alpha = 1, 0.954 at 0.1; with it 1.001 at 0.1).
"""
from __future__ import annotations

from .cantilever import make_case, parameters

CASE = make_case(
    "parkes", "aluminium cantilever struck at the tip (Parkes problem); hinge travel against theory",
    parameters(rho=2700.0, E=70e9, nu=0.33, sigma0=35e6, L=0.1, H=0.01, b=0.01, G=0.05, V0=6.0, dx=0.001,
               formulation="total", hourglass_alpha=0.1))

STEEL_CASE = make_case(
    "parkes-steel", "mild-steel cantilever struck at the tip: the elastic-plastic regime (hinge arrest)",
    parameters(rho=7850.0, E=210e9, nu=0.3, sigma0=250e6, L=0.2, H=0.01, b=0.01, G=1.0, V0=5.0, dx=0.001,
               formulation="total", hourglass_alpha=0.1))

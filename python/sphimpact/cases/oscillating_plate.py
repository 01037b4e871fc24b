"""The oscillating plate of Gray, Monaghan & Swift (2001): a clamped-free plate in plane strain,
started in its first bending mode; its period is compared with thin-plate theory.

Set-up: free length L from the clamp at x = 0 to the tip; the plate's own particles over a depth of
at least the kernel support behind x = 0 are fixed (the clamp). Initial vertical velocity, with
k = 1.875 / L and c = sqrt(K / rho) (as in the paper and in PySPH):
    v_y(x) = Vf c (M (cos kx - cosh kx) - N (sin kx - sinh kx)) / Q,
    M = sin kL + sinh kL, N = cos kL + cosh kL, Q = 2 (cos kL sinh kL - sin kL cosh kL).
"""
from __future__ import annotations

import math
import os

import numpy as np

from .. import lattice, plotting, theory
from ..kernels import kernel as _kernel
from ..materials import ElasticMaterial
from .common.base import Body, Case, Output, Parameter, Setup, numerical_parameters, require_whole_multiples
from .common.periods import crossing_period
from .common.runner import energy_error, run_case, sph_scheme

# --- 1. parameters ----------------------------------------------------------------------------------

PARAMETERS = (
    Parameter("E", 2.0e6, "Pa", "Young's modulus", low=0.0, low_open=True),
    Parameter("nu", 0.3975, "", "Poisson's ratio", low=-1.0, high=0.5, low_open=True, high_open=True),
    Parameter("rho", 1000.0, "kg/m^3", "density", low=0.0, low_open=True),
    Parameter("L", 0.2, "m", "free length", low=0.0, low_open=True),
    Parameter("H", 0.02, "m", "thickness", low=0.0, low_open=True),
    Parameter("dx", 0.002, "m", "particle spacing", low=0.0, low_open=True),
    Parameter("Vf", 0.01, "", "tip velocity factor (tip speed / c)", low=0.0, low_open=True, high=0.2),
    Parameter("t_end", 0.6, "s", "end time", low=0.0, low_open=True),
) + numerical_parameters(formulation="total", gradient_order=2)
# Total-Lagrangian by default: the plate's strains are small and the reference-configuration scheme
# has no tensile instability, so it needs no artificial stress. Quadratic-consistent reference
# gradient (gradient_order 2) by default: the linearly corrected one has a first-order error in the
# bending strain at the free surfaces, which makes the plate soft. Measurements: docs/validation.md,
# section Oscillating plate.


def mode_velocity(x: np.ndarray, L: float, Vf: float, c: float) -> np.ndarray:
    """Vertical velocity of the first cantilever mode at distance x >= 0 from the clamp."""
    kL = 1.875  # the value used by Gray et al. and PySPH
    k = kL / L
    M, N = math.sin(kL) + math.sinh(kL), math.cos(kL) + math.cosh(kL)
    Q = 2.0 * (math.cos(kL) * math.sinh(kL) - math.sin(kL) * math.cosh(kL))
    return Vf * c * (M * (np.cos(k * x) - np.cosh(k * x)) - N * (np.sin(k * x) - np.sinh(k * x))) / Q


# --- 2. particles ---------------------------------------------------------------------------------

def particles(p: dict) -> Setup:
    """The plate and its clamp (its own particles behind x = 0), started in the first mode."""
    E, nu, rho, L, H, dx = p["E"], p["nu"], p["rho"], p["L"], p["H"], p["dx"]
    require_whole_multiples(p, ("L", "H"), dx)
    support = _kernel(p["kernel"], 2).support * p["h_factor"] * dx
    n_clamp = int(math.ceil(support / dx)) + 1
    pos = lattice.rectangle(-n_clamp * dx, L, -H / 2, H / 2, dx)
    mat = ElasticMaterial(density=rho, youngs_modulus=E, poisson_ratio=nu)
    c = math.sqrt(mat.bulk_modulus / rho)
    vel = np.zeros_like(pos)
    free = pos[:, 0] > 0
    vel[free, 1] = mode_velocity(pos[free, 0], L, p["Vf"], c)
    kinds = np.where(free, 0, 1)
    tip = np.nonzero(pos[:, 0] > L - dx)[0]
    return Setup(dim=2, spacing=dx, plane="strain", bodies=[Body("plate", pos, mat, vel, kinds)],
                 info={"tip": tip})


# --- 3. scheme: runner.sph_scheme; 4. run ---------------------------------------------------------

def simulate(p: dict, sim, setup: Setup, out: Output) -> dict:
    tip = setup.info["tip"]
    y0 = sim.get("position")[tip, 1].mean()
    probes = {"tip_deflection": lambda s: s.get("position")[tip, 1].mean() - y0}
    return run_case(sim, out, p, p["t_end"], probes)


# --- 5. post-process ------------------------------------------------------------------------------

def post_process(p: dict, sim, setup: Setup, series: dict, out: Output) -> dict:
    T_theory = theory.plate_first_mode_period(p["E"], p["nu"], p["rho"], p["L"], p["H"])
    period, n_cross = crossing_period(series["time"], series["tip_deflection"], 0.05 * T_theory)
    plot(series, T_theory, os.path.join(out.out_dir, "tip_deflection.png"))
    return {
        "period": period, "period_theory": T_theory,
        "period_ratio": period / T_theory if math.isfinite(period) else math.nan,
        "zero_crossings": n_cross,
        "energy_error": energy_error(series),
        "tip_amplitude": float(np.max(np.abs(series["tip_deflection"]))),
    }


def build(p: dict):
    """The simulation of parameters p and the indices of the tip particles (particles + scheme)."""
    setup = particles(p)
    return sph_scheme(p, setup), setup.info["tip"]


def plot(series: dict, T_theory: float, path: str) -> None:
    plt = plotting.pyplot()
    fig, ax = plt.subplots(figsize=(7, 3.5))
    t = series["time"]
    ax.plot(t, 1e3 * series["tip_deflection"], label="SPH tip deflection")
    for k in range(1, int(t[-1] / T_theory) + 1):
        ax.axvline(k * T_theory, color="k", ls="--", lw=0.8, label="theory period" if k == 1 else None)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("tip deflection (mm)")
    ax.legend(loc="upper right")
    ax.set_title("Oscillating plate (Gray, Monaghan & Swift 2001)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


CASE = Case("oscillating-plate", "clamped plate in its first bending mode; period against thin-plate theory",
            PARAMETERS, particles=particles, scheme=sph_scheme, simulate=simulate, post_process=post_process)

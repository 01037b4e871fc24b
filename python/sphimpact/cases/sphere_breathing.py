"""``sphere-breathing``: the radial (breathing) vibration of a free elastic sphere (axisymmetric).

The elastic check of the axisymmetric geometry against a closed form. A solid sphere of radius a
(its meridian half-disc, r = x > 0, z = y) is started in its fundamental breathing mode: radial
velocity v(rho) = V j1(k rho) / j1(k a) along the position vector from the centre, k = xi / a, xi the
first root of (lambda + 2 mu) xi j0(xi) = 4 mu j1(xi) (theory.sphere_breathing_root; Love,
Mathematical Theory of Elasticity, sec. 195). It vibrates with period T = 2 pi a / (xi c_L). The mode
has hoop strain u / rho equal to its radial strain at the centre, so the hoop terms of the
axisymmetric scheme carry half its stiffness.

Measured: ``period`` from the zero crossings of the modal velocity q(t) = sum m (v . e_rho) j1(k rho)
/ j1(k a) (a pure mode's q is V' cos(2 pi t / T)), ``period_theory``, ``period_ratio``; ``amplitude_ratio``
q at the last crossing's half-period peak over q(0) (what the artificial viscosity took); the
energy balance (per radian; runner.energy_error) and the mass of the sphere, kg (whole body, x 2 pi).
"""
from __future__ import annotations

import math
import os

import numpy as np

from .. import plotting, theory
from ..materials import ElasticMaterial
from .common import axisymmetric
from .common.base import Body, Case, Output, Parameter, Setup, numerical_parameters, require_whole_multiples
from .common.periods import crossing_period
from .common.runner import energy_error, run_case, sph_scheme

_POS = dict(low=0.0, low_open=True)

PARAMETERS = (
    Parameter("E", 200e9, "Pa", "Young's modulus", **_POS),
    Parameter("nu", 0.3, "", "Poisson's ratio", low=-1.0, high=0.5, low_open=True, high_open=True),
    Parameter("rho", 7850.0, "kg/m^3", "density", **_POS),
    Parameter("radius", 0.05, "m", "sphere radius a", **_POS),
    Parameter("dx", 0.0025, "m", "particle spacing", **_POS),
    Parameter("surface_velocity", 0.1, "m/s", "the mode's initial radial velocity at the surface", **_POS),
    Parameter("periods", 3.0, "", "run length in breathing periods", low=1.0),
) + numerical_parameters(formulation="total", as_epsilon=0.0, frames=20)


def derive(p: dict) -> dict:
    axisymmetric.require_scheme(p)
    require_whole_multiples(p, ("radius",), p["dx"])
    return dict(p)


def period_theory(p: dict) -> float:
    return theory.sphere_breathing_period(p["E"], p["nu"], p["rho"], p["radius"])


def particles(p: dict) -> Setup:
    """The half-disc, its velocity the breathing mode's; info: each particle's mode amplitude."""
    a = p["radius"]
    pos = axisymmetric.ball(a, p["dx"])
    dist = np.hypot(pos[:, 0], pos[:, 1])
    shape = theory.sphere_breathing_shape(dist, p["nu"], a)
    vel = p["surface_velocity"] * shape[:, None] * pos / dist[:, None]
    mat = ElasticMaterial(density=p["rho"], youngs_modulus=p["E"], poisson_ratio=p["nu"])
    return Setup(dim=2, spacing=p["dx"], plane="strain", geometry="axisymmetric",
                 bodies=[Body("sphere", pos, mat, vel)], info={"shape": shape})


def modal_velocity(sim, shape: np.ndarray) -> float:
    """q = sum m (v . e_rho) phi(rho), kg m/(s rad), phi the mode's shape at the reference positions."""
    x, v, m = sim.get("position"), sim.get("velocity"), sim.get("mass")
    return float(np.sum(m * shape * (v * x).sum(axis=1) / np.hypot(x[:, 0], x[:, 1])))


def simulate(p: dict, sim, setup: Setup, out: Output) -> dict:
    shape = setup.info["shape"]
    t_end = p["periods"] * period_theory(p)
    series = max(200, int(200 * p["periods"]))
    return run_case(sim, out, p, t_end, {"modal_velocity": lambda s: modal_velocity(s, shape)}, series=series,
                    units={"modal_velocity": "kg m/(s rad)"})


def post_process(p: dict, sim, setup: Setup, series: dict, out: Output) -> dict:
    T = period_theory(p)
    t, q = series["time"], series["modal_velocity"]
    period, n_cross = crossing_period(t, q, 0.0)
    late = t > t[-1] - 0.5 * T
    plot(series, T, os.path.join(out.out_dir, "modal_velocity.png"))
    return {"period": period, "period_theory": T,
            "period_ratio": period / T if math.isfinite(period) else math.nan,
            "zero_crossings": n_cross,
            "amplitude_ratio": float(np.max(np.abs(q[late])) / abs(q[0])),
            "energy_error": energy_error(series),
            "mass": float(sim.get("mass").sum() * axisymmetric.REVOLUTION),
            "mass_exact": 4.0 / 3.0 * math.pi * p["radius"] ** 3 * p["rho"]}


def plot(series: dict, T: float, path: str) -> None:
    plt = plotting.pyplot()
    fig, ax = plt.subplots(figsize=(7, 3.5))
    t, q = series["time"], series["modal_velocity"]
    ax.plot(1e6 * t, q / q[0], label="SPH (axisymmetric)")
    ax.plot(1e6 * t, np.cos(2 * math.pi * t / T), "k--", lw=0.8, label="breathing mode, closed form")
    ax.set_xlabel("time (us)")
    ax.set_ylabel("modal velocity / initial")
    ax.legend(loc="upper right")
    ax.set_title("Free elastic sphere, fundamental radial mode")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


CASE = Case("sphere-breathing", "free elastic sphere in its breathing mode (axisymmetric); period against the "
            "closed form", PARAMETERS, derive=derive, particles=particles, scheme=sph_scheme, simulate=simulate,
            post_process=post_process)

"""A longitudinal elastic wave along a bar (a 2D strip, plane stress by default).

The left end (a few particle columns, at least the kernel support deep) is driven at a constant
velocity v0 along the bar from t = 0. The wave front is timed at two stations by the instant the
section-mean velocity reaches v0 / 2; in a thin bar the mid-amplitude point of a step front travels
at the bar speed sqrt(E / rho) (the front itself spreads by dispersion around it), so
wave_speed = (x2 - x1) / (t2 - t1) is compared with sqrt(E / rho) (plane stress) or
sqrt(E / (rho (1 - nu^2))) (plane strain: a strip, uniaxial stress in plane, no strain across depth).
"""
from __future__ import annotations

import math
import os

import numpy as np

from .. import lattice, plotting, theory
from ..kernels import kernel as _kernel
from ..materials import ElasticMaterial
from .common.base import Body, Case, Output, Parameter, Setup, numerical_parameters, require_whole_multiples
from .common.runner import energy_error, run_case, sph_scheme

# --- 1. parameters ----------------------------------------------------------------------------------

PARAMETERS = (
    Parameter("E", 70.0e9, "Pa", "Young's modulus", low=0.0, low_open=True),
    Parameter("nu", 0.33, "", "Poisson's ratio", low=-1.0, high=0.5, low_open=True, high_open=True),
    Parameter("rho", 2700.0, "kg/m^3", "density", low=0.0, low_open=True),
    Parameter("L", 0.2, "m", "bar length", low=0.0, low_open=True),
    Parameter("H", 0.01, "m", "bar width", low=0.0, low_open=True),
    Parameter("dx", 0.001, "m", "particle spacing", low=0.0, low_open=True),
    Parameter("v0", 1.0, "m/s", "driven end velocity", low=0.0, low_open=True),
    Parameter("plane", "stress", "", "2D idealisation", choices=("stress", "strain")),
    Parameter("t_end", 0.0, "s", "end time (0: 0.9 L / c_theory, before the front reaches the far end)", low=0.0),
) + numerical_parameters(formulation="updated")  # updated-Lagrangian, as docs/validation.md measured it


def arrival_time(t: np.ndarray, v: np.ndarray, level: float) -> float:
    """First time v(t) reaches `level`, linearly interpolated; NaN if it never does."""
    above = np.nonzero(v >= level)[0]
    if len(above) == 0 or above[0] == 0:
        return math.nan
    k = above[0]
    return float(t[k - 1] + (level - v[k - 1]) * (t[k] - t[k - 1]) / (v[k] - v[k - 1]))


def wave_speed_theory(p: dict) -> float:
    return (theory.bar_wave_speed(p["E"], p["rho"]) if p["plane"] == "stress"
            else theory.plane_stress_wave_speed(p["E"], p["nu"], p["rho"]))


# --- 1. parameters, derived: t_end ----------------------------------------------------------------

def derive(p: dict) -> dict:
    """t_end = 0 means 0.9 L / c (before the front reaches the far end); the lengths fill the lattice."""
    require_whole_multiples(p, ("L", "H"), p["dx"])
    return {**p, "t_end": p["t_end"] if p["t_end"] > 0 else 0.9 * p["L"] / wave_speed_theory(p)}


# --- 2. particles ---------------------------------------------------------------------------------

def particles(p: dict) -> Setup:
    """The bar, its driven end (columns at least the kernel support deep) moving at v0 along it."""
    E, nu, rho, L, H, dx = p["E"], p["nu"], p["rho"], p["L"], p["H"], p["dx"]
    support = _kernel(p["kernel"], 2).support * p["h_factor"] * dx
    n_drive = int(math.ceil(support / dx))
    pos = lattice.rectangle(-n_drive * dx, L, 0.0, H, dx)
    driven = pos[:, 0] < 0
    vel = np.zeros_like(pos)
    vel[driven, 0] = p["v0"]
    mat = ElasticMaterial(density=rho, youngs_modulus=E, poisson_ratio=nu)
    x1, x2 = 0.25 * L, 0.75 * L
    st1 = np.nonzero(np.abs(pos[:, 0] - x1) < 0.51 * dx)[0]
    st2 = np.nonzero(np.abs(pos[:, 0] - x2) < 0.51 * dx)[0]
    return Setup(dim=2, spacing=dx, plane=p["plane"], bodies=[Body("bar", pos, mat, vel, np.where(driven, 2, 0))],
                 info={"stations": (st1, st2), "x": (pos[st1, 0].mean(), pos[st2, 0].mean())})


# --- 3. scheme: runner.sph_scheme; 4. run ---------------------------------------------------------

def simulate(p: dict, sim, setup: Setup, out: Output) -> dict:
    st1, st2 = setup.info["stations"]
    probes = {"velocity_station_1": lambda s: s.get("velocity")[st1, 0].mean(),
              "velocity_station_2": lambda s: s.get("velocity")[st2, 0].mean()}
    return run_case(sim, out, p, p["t_end"], probes, series=400)


# --- 5. post-process ------------------------------------------------------------------------------

def post_process(p: dict, sim, setup: Setup, series: dict, out: Output) -> dict:
    c_theory = wave_speed_theory(p)
    x1, x2 = setup.info["x"]
    t1 = arrival_time(series["time"], series["velocity_station_1"], 0.5 * p["v0"])
    t2 = arrival_time(series["time"], series["velocity_station_2"], 0.5 * p["v0"])
    speed = (x2 - x1) / (t2 - t1) if math.isfinite(t1) and math.isfinite(t2) and t2 > t1 else math.nan
    plot(series, p["v0"], (x1, x2), c_theory, os.path.join(out.out_dir, "station_velocity.png"))
    return {"wave_speed": speed, "wave_speed_theory": c_theory,
            "wave_speed_ratio": speed / c_theory, "arrival_time_1": t1, "arrival_time_2": t2,
            "station_1": x1, "station_2": x2, "t_end_used": p["t_end"], "energy_error": energy_error(series)}


def plot(series: dict, v0: float, stations, c: float, path: str) -> None:
    plt = plotting.pyplot()
    fig, ax = plt.subplots(figsize=(7, 3.5))
    t = 1e6 * series["time"]
    for k, x in enumerate(stations, start=1):
        ax.plot(t, series[f"velocity_station_{k}"] / v0, label=f"station x = {1e3 * x:.0f} mm")
        ax.axvline(1e6 * x / c, color="k", ls="--", lw=0.8, label="x / c (theory)" if k == 1 else None)
    ax.set_xlabel("time (us)")
    ax.set_ylabel("v / v0")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


CASE = Case("elastic-bar", "longitudinal wave along a driven bar; wave speed against theory", PARAMETERS,
            derive=derive, particles=particles, scheme=sph_scheme, simulate=simulate, post_process=post_process)

"""The elastic-plastic wave in uniaxial strain: a driven boundary in a wide plane-strain slab.

The left end (columns at least the kernel support deep) is driven at v0 in +x from t = 0 into a
slab at rest. Along the centreline the strain is uniaxial until release waves from the free
lateral edges arrive (the slab is made wide enough that they do not reach the centreline stations
in the run). Theory for an elastic-perfectly-plastic J2 solid with a linear EOS:
- an elastic precursor at the longitudinal speed c_L = sqrt((K + 4/3 G) / rho), its amplitude the
  Hugoniot elastic limit sigma_HEL = (1 - nu) / (1 - 2 nu) Y;
- behind it the plastic wave at the bulk speed c_B = sqrt(K / rho) (perfect plasticity: the
  deviator stays on the yield surface, only the pressure stiffens).
Measured on the centreline: the arrival times of half the precursor amplitude (elastic front) and
of the midpoint between the HEL and the final stress (plastic front) at two stations give the two
speeds; the knee of the stress history at the far station (smallest d sigma/dt between the two
fronts) gives the HEL, as it is read from a measured wave profile. The stress mid-way between the
two fronts' arrivals is reported too (``precursor_midway``): it mixes in the plastic ramp.
"""
from __future__ import annotations

import math

import numpy as np

from .. import lattice, plotting
from ..diagnostics import first_crossing
from ..kernels import kernel as _kernel
from ..materials import J2Material
from .common.base import Body, Case, Output, Parameter, ParameterError, Setup, numerical_parameters, require_whole_multiples
from .common.runner import energy_error, run_case, sph_scheme

# --- 1. parameters ----------------------------------------------------------------------------------

PARAMETERS = (
    Parameter("rho", 2700.0, "kg/m^3", "density", low=0.0, low_open=True),
    Parameter("E", 70e9, "Pa", "Young's modulus", low=0.0, low_open=True),
    Parameter("nu", 0.33, "", "Poisson's ratio", low=-1.0, high=0.5, low_open=True, high_open=True),
    Parameter("sigma0", 300e6, "Pa", "uniaxial yield stress", low=0.0, low_open=True),
    Parameter("v0", 100.0, "m/s", "driven boundary velocity", low=0.0, low_open=True),
    Parameter("L", 0.024, "m", "slab length along the wave", low=0.0, low_open=True),
    Parameter("W", 0.05, "m", "slab width (free lateral edges)", low=0.0, low_open=True),
    Parameter("dx", 0.0002, "m", "particle spacing", low=0.0, low_open=True),
    Parameter("x1", 0.006, "m", "first station (from the driven face)", low=0.0, low_open=True),
    Parameter("x2", 0.016, "m", "second station", low=0.0, low_open=True),
) + numerical_parameters(formulation="updated")  # updated-Lagrangian, as docs/validation.md measured it


def theory(p: dict) -> dict:
    E, nu, rho, Y = p["E"], p["nu"], p["rho"], p["sigma0"]
    K, G = E / (3 * (1 - 2 * nu)), E / (2 * (1 + nu))
    return {"hel": (1 - nu) / (1 - 2 * nu) * Y, "elastic_speed": math.sqrt((K + 4 * G / 3) / rho),
            "plastic_speed": math.sqrt(K / rho)}


# --- 2. particles ---------------------------------------------------------------------------------

def particles(p: dict) -> Setup:
    """The slab, its driven face (columns at least the kernel support deep) moving at v0 into it;
    the centreline stations and the end time, before release waves spoil the uniaxial strain."""
    dx = p["dx"]
    require_whole_multiples(p, ("L", "W"), dx)
    for name in ("x1", "x2"):
        if not p[name] < p["L"]:
            raise ParameterError(f"{name}: the station must lie inside the slab, below L = {p['L']:g} m, "
                                 f"got {p[name]:g} m")
    if not p["x1"] < p["x2"]:
        raise ParameterError(f"x2: must lie beyond x1 = {p['x1']:g} m, got {p['x2']:g} m")
    th = theory(p)
    support = _kernel(p["kernel"], 2).support * p["h_factor"] * dx
    n_drive = int(math.ceil(support / dx)) + 1
    pos = lattice.rectangle(-n_drive * dx, p["L"], -p["W"] / 2, p["W"] / 2, dx)
    driven = pos[:, 0] < 0
    vel = np.zeros_like(pos)
    vel[driven, 0] = p["v0"]
    mat = J2Material(p["rho"], p["E"], p["nu"], yield_stress=p["sigma0"])
    # Stations: the centreline particles nearest x1, x2 (two rows straddle y = 0).
    centre = np.abs(pos[:, 1]) < dx
    st = {name: np.nonzero(centre & (np.abs(pos[:, 0] - p[name]) < 0.5 * dx + 1e-12))[0] for name in ("x1", "x2")}
    x_st = {k: float(pos[v, 0].mean()) for k, v in st.items()}
    # End before the plastic front reaches L or lateral release reaches the centreline at x2.
    t_end = min(0.9 * p["L"] / th["plastic_speed"] + 0.0, 0.5 * p["W"] / th["elastic_speed"])
    t_needed = x_st["x2"] / th["plastic_speed"] * 1.15
    if t_end < t_needed:
        raise ParameterError(f"W: the slab is too narrow (release waves reach the centreline before the plastic "
                             f"front passes x2); need W >= {2 * t_needed * th['elastic_speed']:.4g} m")
    return Setup(dim=2, spacing=dx, plane="strain", bodies=[Body("slab", pos, mat, vel, np.where(driven, 2, 0))],
                 info={"stations": st, "x": x_st, "t_end": t_end})


# --- 3. scheme: runner.sph_scheme; 4. run ---------------------------------------------------------

def simulate(p: dict, sim, setup: Setup, out: Output) -> dict:
    st = setup.info["stations"]

    def sxx(k):
        return lambda s: float((s.get("deviatoric_stress")[st[k], 0] - s.get("pressure")[st[k]]).mean())

    probes = {f"sigma_xx_{k}": sxx(k) for k in st}
    return run_case(sim, out, p, setup.info["t_end"], probes, series=600,
                    units={f"sigma_xx_{k}": "Pa" for k in st})


# --- 5. post-process ------------------------------------------------------------------------------

def post_process(p: dict, sim, setup: Setup, series: dict, out: Output) -> dict:
    th, x_st = theory(p), setup.info["x"]
    t = series["time"]
    # Compression is negative sigma_xx; work with the magnitude.
    s1, s2 = -series["sigma_xx_x1"], -series["sigma_xx_x2"]
    hel = th["hel"]
    final = float(s1[-1])  # behind both fronts at the near station
    te1, te2 = first_crossing(t, s1, 0.5 * hel), first_crossing(t, s2, 0.5 * hel)
    mid = 0.5 * (hel + final)
    tp1, tp2 = first_crossing(t, s1, mid), first_crossing(t, s2, mid)
    dxs = x_st["x2"] - x_st["x1"]
    c_el, c_pl = dxs / (te2 - te1), dxs / (tp2 - tp1)
    # The precursor amplitude as read from a wave profile: the knee of the two-wave structure, i.e.
    # the stress where d sigma / dt is smallest between the elastic and the plastic front at x2
    # (the fronts are smeared over a few dx, so a flat plateau is not resolved at this distance).
    d = np.gradient(s2, t)
    window = np.nonzero((t >= te2) & (t <= tp2))[0]
    knee = float(s2[window[np.argmin(d[window])]]) if len(window) else math.nan
    midway = float(np.interp(0.5 * (te2 + tp2), t, s2))
    _plot(out.out_dir, t, s1, s2, hel, x_st)
    return {
        "hel": knee, "hel_theory": hel, "hel_ratio": knee / hel, "precursor_midway": midway,
        "elastic_speed": c_el, "elastic_speed_theory": th["elastic_speed"],
        "plastic_speed": c_pl, "plastic_speed_theory": th["plastic_speed"],
        "final_stress": final, "energy_error": energy_error(series), "t_end": setup.info["t_end"],
    }


def _plot(out_dir, t, s1, s2, hel, x_st):
    import os
    plt = plotting.pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(t * 1e6, s1 / 1e6, label=f"x = {x_st['x1'] * 1e3:.1f} mm")
    ax.plot(t * 1e6, s2 / 1e6, label=f"x = {x_st['x2'] * 1e3:.1f} mm")
    ax.axhline(hel / 1e6, color="k", ls="--", lw=0.8, label="HEL (theory)")
    ax.set_xlabel("time (us)")
    ax.set_ylabel("-sigma_xx (MPa)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "stress_histories.png"), dpi=120)
    plt.close(fig)


CASE = Case("plastic-wave", "elastic precursor (HEL) and plastic wave in uniaxial strain; speeds against theory",
            PARAMETERS, particles=particles, scheme=sph_scheme, simulate=simulate, post_process=post_process)

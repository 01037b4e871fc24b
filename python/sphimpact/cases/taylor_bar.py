"""``taylor-bar``: a copper cylinder fired onto a rigid wall (Taylor test; axisymmetric).

The published test: Johnson & Cook (1983, Proc. 7th Int. Symp. on Ballistics, The Hague, 541-547),
OFHC copper, L0 = 25.4 mm, D0 = 7.62 mm, at 190 m/s on a rigid target: final length 16.21 mm and
foot (impact face) diameter 13.56 mm as measured. Their Johnson-Cook constants for OFHC copper
(A 90 MPa, B 292 MPa, n 0.31, C 0.025 with epsdot_0 = 1 1/s, m 1.09, T_melt 1356 K), rho 8960 kg/m^3,
E 124 GPa, nu 0.34, c_p 383 J/(kg K), adiabatic heating with Taylor-Quinney 0.9.

Set-up (SI; axisymmetric, total-Lagrangian; the bar's axis is the y axis, x = r): the bar's rings
r < D0 / 2, z in [0, L0], moving at ``v_impact`` in -z; the wall a block of fixed particles under
it (z < 0, r up to ``wall_radius_factor`` D0 / 2), in frictionless penalty contact with the bar,
its top row one contact distance (dx) below the bar's bottom row, so they touch with no force at
t = 0. The wall's own material is elastic steel; fixed, it only sets the contact stiffness.
With ``anvil="plane"`` the wall is a rigid plane z = 0 instead (the contact stiffness then the bar's
modulus), flat where the particles' top row is a row of bumps; its reaction is the series
``wall_reaction``. Contact friction on the wall: ``--set contact_friction_static=...``.
Artificial viscosity alpha = beta = 0.5, a value common for the Taylor bar in SPH (default 1 elsewhere),
with the Balsara switch (``viscosity_switch="balsara"``): the Monaghan term damps every approaching
pair, and in the bar's plastic flow, which is isochoric, pairs approach along one direction while they
recede along another, so unswitched it acts as a shear viscosity that copper does not have and resists
the foot's radial flow. The switch scales it by |div v| / (|div v| + |curl v| + ...), so it stays in the
impact's compression wave and fades in the flow (docs/validation.md#taylor-bar).

Measured (summary ``results``, m): ``final_length``, the top face's height above the bottom face
(the top row's highest centre plus dx / 2, less the bottom row's lowest centre minus dx / 2: in contact
the bottom face is the wall face z = 0; once the bar rebounds off the wall, as it does when it comes to
rest, a height above the wall would count its flight), and ``foot_diameter``, twice the impact face's
radius (the bottom row's outermost ring, its radius scaled by (R + dx / 2) / R: the ring's hoop
stretch carried to the edge of its cell), each with its ratio to the measured value; the largest
plastic strain and temperature rise; ``energy_error``; ``bar_mass``, kg (whole bar, x 2 pi). The
run ends once the bar's kinetic energy has fallen below ``rest_fraction`` of its initial value
(at rest but for elastic ringing), or at ``t_end``.
"""
from __future__ import annotations

import math
import os

import numpy as np

from .. import plotting
from ..materials import ElasticMaterial, JohnsonCookMaterial
from .common import axisymmetric
from .common.base import Body, Case, Output, Parameter, Setup, numerical_parameters, require_whole_multiples
from .common.runner import energy_error, run_case, sph_scheme

_POS = dict(low=0.0, low_open=True)

# Johnson & Cook (1983), OFHC copper at 190 m/s: the measured final length and foot diameter, m.
MEASURED_LENGTH = 16.21e-3
MEASURED_FOOT_DIAMETER = 13.56e-3

PARAMETERS = (
    Parameter("v_impact", 190.0, "m/s", "impact velocity (along -z)", **_POS),
    Parameter("length", 0.0254, "m", "bar length L0", **_POS),
    Parameter("diameter", 0.00762, "m", "bar diameter D0", **_POS),
    Parameter("rho", 8960.0, "kg/m^3", "density", **_POS),
    Parameter("E", 124e9, "Pa", "Young's modulus", **_POS),
    Parameter("nu", 0.34, "", "Poisson's ratio", low=-1.0, high=0.5, low_open=True, high_open=True),
    Parameter("jc_a", 90e6, "Pa", "Johnson-Cook A (yield stress)", **_POS),
    Parameter("jc_b", 292e6, "Pa", "Johnson-Cook B (hardening)", low=0.0),
    Parameter("jc_n", 0.31, "", "Johnson-Cook n (hardening exponent)", **_POS),
    Parameter("jc_c", 0.025, "", "Johnson-Cook C (rate sensitivity)", low=0.0),
    Parameter("jc_reference_rate", 1.0, "1/s", "Johnson-Cook reference strain rate", **_POS),
    Parameter("jc_m", 1.09, "", "Johnson-Cook m (thermal softening exponent)", **_POS),
    Parameter("melt_temperature", 1356.0, "K", "melting temperature (0: no thermal softening)", low=0.0),
    Parameter("room_temperature", 293.0, "K", "initial temperature", **_POS),
    Parameter("specific_heat", 383.0, "J/(kg K)", "specific heat (0: no thermal softening)", low=0.0),
    Parameter("taylor_quinney", 0.9, "", "share of plastic work turned into heat", low=0.0, high=1.0),
    Parameter("wall_radius_factor", 3.0, "", "wall radius over the bar radius", low=1.0, low_open=True),
    Parameter("anvil", "particles", "", "the wall: a block of fixed particles, or a rigid plane z = 0",
              choices=("particles", "plane")),
    Parameter("dx", 0.000254, "m", "particle spacing", **_POS),
    Parameter("rest_fraction", 0.01, "", "the run ends once the bar's kinetic energy is below this share "
              "of its initial value", low=0.0, high=1.0, low_open=True, high_open=True),
    Parameter("t_end", 0.0, "s", "longest end time (0: 1.5 L0 / v_impact)", low=0.0),
    Parameter("series", 400, "", "time-series samples over the run", low=10),
) + numerical_parameters(formulation="total", as_epsilon=0.0, hourglass_alpha=0.1, av_alpha=0.5, av_beta=0.5,
                         viscosity_switch="balsara", frames=20)

# Rows of fixed particles in the wall: deeper than one row, so no bar particle can slip between two.
WALL_ROWS = 3


def derive(p: dict) -> dict:
    axisymmetric.require_scheme(p)
    p = dict(p)
    require_whole_multiples(p, ("length",), p["dx"])
    require_whole_multiples(p, ("diameter",), p["dx"], radii=True)
    if p["t_end"] == 0.0:
        p["t_end"] = 1.5 * p["length"] / p["v_impact"]
    return p


def bar_material(p: dict):
    return JohnsonCookMaterial(p["rho"], p["E"], p["nu"], a=p["jc_a"], b=p["jc_b"], n=p["jc_n"], c=p["jc_c"],
                               reference_rate=p["jc_reference_rate"], m=p["jc_m"],
                               room_temperature=p["room_temperature"], melt_temperature=p["melt_temperature"],
                               specific_heat=p["specific_heat"], taylor_quinney=p["taylor_quinney"])


def particles(p: dict) -> Setup:
    """The bar above the wall; info: the bar's slice, its bottom and top rows."""
    dx, R0, L0 = p["dx"], p["diameter"] / 2, p["length"]
    bar = axisymmetric.cylinder(R0, 0.0, L0, dx)
    wall_r = math.ceil(p["wall_radius_factor"] * R0 / dx - 1e-9) * dx
    wall = axisymmetric.cylinder(wall_r, -WALL_ROWS * dx, 0.0, dx)
    vel = np.zeros_like(bar)
    vel[:, 1] = -p["v_impact"]
    n = len(bar)
    info = {"bar": slice(0, n), "bottom": np.nonzero(bar[:, 1] < dx)[0], "top": np.nonzero(bar[:, 1] > L0 - dx)[0]}
    bodies = [Body("bar", bar, bar_material(p), vel)]
    if p["anvil"] == "plane":  # the bottom row at r_c / 2 = dx / 2 from it: touching with no force
        return Setup(dim=2, spacing=dx, plane="strain", geometry="axisymmetric", info=info, bodies=bodies,
                     planes=[((0.0, 0.0), (0.0, 1.0))])
    steel = ElasticMaterial(7850.0, 200e9, 0.3)
    bodies.append(Body("wall", wall, steel, kinds=np.ones(len(wall), int)))
    return Setup(dim=2, spacing=dx, plane="strain", geometry="axisymmetric", info=info, bodies=bodies)


def shape(sim, setup: Setup, dx: float) -> tuple[float, float]:
    """(length, foot diameter), m, of the bar's current state (module docstring)."""
    x, X = sim.get("position"), sim.get("reference_position")
    top, bottom = setup.info["top"], setup.info["bottom"]
    length = float(x[top, 1].max()) - float(x[bottom, 1].min()) + dx
    k = bottom[np.argmax(x[bottom, 0])]
    foot = 2.0 * float(x[k, 0] * (X[k, 0] + 0.5 * dx) / X[k, 0])
    return length, foot


def simulate(p: dict, sim, setup: Setup, out: Output) -> dict:
    bar = setup.info["bar"]
    dx = p["dx"]
    ke0 = 0.5 * float(sim.get("mass")[bar].sum()) * p["v_impact"] ** 2

    def kinetic(s):
        return 0.5 * float((s.get("mass")[bar] * (s.get("velocity")[bar] ** 2).sum(axis=1)).sum())

    probes = {"bar_kinetic_energy": kinetic, "length": lambda s: shape(s, setup, dx)[0],
              "foot_diameter": lambda s: shape(s, setup, dx)[1]}
    return run_case(sim, out, p, p["t_end"], probes, series=p["series"],
                    units={"bar_kinetic_energy": "J/rad", "length": "m", "foot_diameter": "m"},
                    stop=lambda s: kinetic(s) < p["rest_fraction"] * ke0)


def post_process(p: dict, sim, setup: Setup, series: dict, out: Output) -> dict:
    bar = setup.info["bar"]
    length, foot = shape(sim, setup, p["dx"])
    eps = sim.get("plastic_strain")[bar]
    wp = sim.get("plastic_work")[bar]
    heating = p["taylor_quinney"] * wp / p["specific_heat"] if p["specific_heat"] > 0 else np.zeros_like(wp)
    plot(series, p, os.path.join(out.out_dir, "taylor_shape.png"))
    final_shape_figure(sim, setup, p, os.path.join(out.out_dir, "final_shape.png"))
    return {"final_length": length, "foot_diameter": foot,
            "final_length_measured": MEASURED_LENGTH, "foot_diameter_measured": MEASURED_FOOT_DIAMETER,
            "final_length_ratio": length / MEASURED_LENGTH, "foot_diameter_ratio": foot / MEASURED_FOOT_DIAMETER,
            "max_plastic_strain": float(eps.max()), "max_temperature_rise": float(heating.max()),
            "end_time": float(sim.time), "energy_error": energy_error(series),
            "bar_mass": float(sim.get("mass")[bar].sum() * axisymmetric.REVOLUTION)}


def plot(series: dict, p: dict, path: str) -> None:
    plt = plotting.pyplot()
    fig, ax = plt.subplots(figsize=(7, 3.5))
    t = 1e6 * series["time"]
    ax.plot(t, 1e3 * series["length"], label="length (SPH)")
    ax.plot(t, 1e3 * series["foot_diameter"], label="foot diameter (SPH)")
    ax.axhline(1e3 * MEASURED_LENGTH, color="C0", ls="--", lw=0.8, label="measured (Johnson & Cook 1983)")
    ax.axhline(1e3 * MEASURED_FOOT_DIAMETER, color="C1", ls="--", lw=0.8)
    ax.set_xlabel("time (us)")
    ax.set_ylabel("mm")
    ax.legend(loc="center right")
    ax.set_title(f"Taylor bar, OFHC copper at {p['v_impact']:g} m/s")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def final_shape_figure(sim, setup: Setup, p: dict, path: str) -> None:
    plt = plotting.pyplot()
    bar = setup.info["bar"]
    x = sim.get("position")[bar]
    fig, ax = plt.subplots(figsize=(4, 6))
    sc = ax.scatter(1e3 * x[:, 0], 1e3 * x[:, 1], c=sim.get("plastic_strain")[bar], s=4, cmap="viridis")
    ax.scatter(-1e3 * x[:, 0], 1e3 * x[:, 1], c=sim.get("plastic_strain")[bar], s=4, cmap="viridis")
    fig.colorbar(sc, ax=ax, label="equivalent plastic strain")
    ax.set_aspect("equal")
    ax.set_xlabel("r (mm)")
    ax.set_ylabel("z (mm)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


CASE = Case("taylor-bar", "OFHC copper Taylor bar on a rigid wall (axisymmetric, Johnson-Cook with adiabatic "
            "heating); final length and foot diameter against the measured test", PARAMETERS, derive=derive,
            particles=particles, scheme=sph_scheme, simulate=simulate, post_process=post_process)

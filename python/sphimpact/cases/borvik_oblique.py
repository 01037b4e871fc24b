"""``borvik-oblique``: Børvik's blunt projectile striking a 12 mm Weldox 460 E plate obliquely, in 3D.

The projectile and plate of ``borvik-plate`` (Børvik, Hopperstad, Langseth & Malo, Int. J. Impact
Eng. 28, 2003, 413-464: a blunt 20 mm diameter, 80 mm long, 197 g hardened tool-steel projectile;
the plate's Johnson-Cook strength and failure), the projectile's axis and its velocity turned by
``obliquity`` from the plate's normal (no yaw: it flies along its own axis). A body of revolution no
longer describes that, so the run is 3D; the published tests are at normal impact, so the oblique
ones here have no measurement to meet: the run gives the energy balance, the residual velocity and
the exit direction, and at ``obliquity`` 0 it is the axisymmetric case's problem in 3D.

Set-up (SI units; 3D total-Lagrangian SPH with pair damage; the plate's normal is y, the impact
along -y turned towards +x by the obliquity, in the x-y plane):
- the plate: ``plate_thickness`` h thick, y in [-h, 0], a disc on the cubic lattice, free for
  r = sqrt(x^2 + z^2) < ``span`` / 2 and clamped beyond by fixed particles over a kernel support
  (plus a spacing). The default span is 100 mm, not the test's 500 mm: the plug is sheared out
  within a few projectile diameters of the impact, and a 500 mm disc at dx = 1 mm would be 2.4
  million particles (``span`` 0.5 gives the test's frame);
- its material, Weldox 460 E, as in ``borvik-plate`` (common/johnson_cook.py), bonds failing on
  the larger damage of their ends;
- the projectile: a cylinder ``projectile_diameter`` D across and ``projectile_length`` L_p long
  on the cubic lattice (the cells whose centres lie within D / 2 of its axis), each particle's
  volume the cylinder's over their count, so that its mass is rho pi D^2 L_p / 4 exactly; hardened
  steel (J2, yield 1.9 GPa, plastic modulus ``projectile_hardening``); turned about z through the
  centre of its nose face, which is above the plate's centre, its lowest particle one contact
  distance (dx) above the plate's top row; moving at ``v_impact`` along its axis, in penalty
  contact with the plate.

Measured (summary ``results``; 3D, so masses are kg and energies J): as ``borvik-plate``
(``perforated``, ``plug_mass``, the energies, ``energy_error``, ...), with ``residual_velocity`` the
projectile's mean velocity along the line of flight (m/s), and besides ``residual_speed`` (m/s, the
magnitude of its centre-of-mass velocity), ``exit_angle`` (deg, of that velocity from the plate's
normal -y; the obliquity at the start) and ``deflection`` (deg, from the line of flight, towards the
normal when negative). The time series are those of ``borvik-plate``, whole-body.
"""
from __future__ import annotations

import math

import numpy as np

from .. import lattice, placement
from .common import borvik, johnson_cook, perforation
from .common.base import Body, Case, Output, Parameter, ParameterError, Setup, numerical_parameters, require_whole_multiples
from .common.perforation import clamp_depth, run_parameters, simulate
from .common.runner import sph_scheme

_POS = dict(low=0.0, low_open=True)
# Beyond this obliquity (deg) a blunt projectile at these speeds tends to ricochet, which the end-of-run
# rule (common/perforation.py: stopped, or through) does not decide.
MAX_OBLIQUITY = 60.0

PARAMETERS = (
    Parameter("v_impact", 300.0, "m/s", "projectile impact speed (along its axis)", **_POS),
    Parameter("obliquity", 30.0, "deg", "angle of the projectile's axis and velocity from the plate's normal "
              "(turned towards +x)", low=0.0, high=MAX_OBLIQUITY),
    Parameter("plate_thickness", 0.012, "m", "plate thickness h", **_POS),
    Parameter("span", 0.1, "m", "diameter of the free plate inside the clamp (the test's frame: 0.5)", **_POS),
    Parameter("projectile_diameter", 0.02, "m", "projectile diameter D", **_POS),
    Parameter("projectile_length", 0.08, "m", "projectile length L_p", **_POS),
    *johnson_cook.weldox_460e(bond_ends="max"),
    *borvik.projectile_parameters(),
    Parameter("plug_fraction", 0.25, "", "detached pieces count as a plug from this share of the plate's mass "
              "under the projectile's face", low=0.0, high=1.0, low_open=True),
    *run_parameters(),
) + numerical_parameters(formulation="total", hourglass_alpha=0.1, as_epsilon=0.0, frames=40)


def derive(p: dict) -> dict:
    p = dict(p)
    require_whole_multiples(p, ("plate_thickness", "projectile_length"), p["dx"])
    if p["projectile_diameter"] < 2 * p["dx"]:
        raise ParameterError(f"projectile_diameter: must be at least 2 dx = {2 * p['dx']:g} m (a cylinder on the "
                             f"lattice), got {p['projectile_diameter']:g} m")
    if p["projectile_diameter"] >= p["span"]:
        raise ParameterError(f"projectile_diameter: must be below span = {p['span']:g} m, got "
                             f"{p['projectile_diameter']:g} m")
    if p["t_end"] == 0.0:   # the default's travel along the line of flight, through the plate's slant thickness
        p["t_end"] = perforation.T_END_THICKNESSES * p["plate_thickness"] / (
            p["v_impact"] * math.cos(math.radians(p["obliquity"])))
    return p


def direction(p: dict) -> np.ndarray:
    """The line of flight, a unit vector: -y turned towards +x by the obliquity."""
    a = math.radians(p["obliquity"])
    return np.array([math.sin(a), -math.cos(a), 0.0])


def _disc(radius: float, y_min: float, y_max: float, dx: float) -> np.ndarray:
    """The cubic lattice's cells in the slab y in [y_min, y_max] whose centres lie within ``radius``
    of the y axis; ``radius`` is rounded up to whole cells for the box around them."""
    half = dx * math.ceil(radius / dx - 1e-9)
    pts = lattice.box(-half, half, y_min, y_max, -half, half, dx)
    return pts[np.hypot(pts[:, 0], pts[:, 2]) < radius]


def particles(p: dict) -> Setup:
    """The clamped plate disc and the turned projectile above its centre; info as borvik-plate's
    (common/perforation.py's probes), with the line of flight (``direction``)."""
    dx, h, D, Lp = p["dx"], p["plate_thickness"], p["projectile_diameter"], p["projectile_length"]
    n_clamp = clamp_depth(p)
    plate = _disc(p["span"] / 2 + n_clamp * dx, -h, 0.0, dx)
    kinds = np.where(np.hypot(plate[:, 0], plate[:, 2]) > p["span"] / 2, 1, 0)
    block = _disc(D / 2, 0.0, Lp, dx)    # the nose face at y = 0, the axis the y axis
    nose = block[:, 1] < dx
    volumes = np.full(len(block), math.pi * D * D / 4 * Lp / len(block))
    block = placement.rotate(block, math.radians(p["obliquity"]), axis=(0.0, 0.0, 1.0))
    block[:, 1] += dx / 2 - block[:, 1].min()
    d = direction(p)
    n_plate = len(plate)
    info = {"plate": slice(0, n_plate), "projectile": slice(n_plate, n_plate + len(block)),
            "clamp": kinds == 1, "nose": np.nonzero(nose)[0] + n_plate, "n_clamp": n_clamp,
            "nominal_plug_mass": borvik.nominal_plug_mass(p), "projectile_mass": borvik.projectile_mass(p),
            "direction": d}
    return Setup(dim=3, spacing=dx, info=info,
                 bodies=[Body("plate", plate, johnson_cook.material(p), kinds=kinds),
                         Body("projectile", block, borvik.projectile_material(p), p["v_impact"] * d,
                              volumes=volumes)])


def exit_direction(sim, setup: Setup) -> dict:
    """The projectile's centre-of-mass velocity now: its speed (m/s), its angle from the plate's
    normal -y and from the line of flight (deg; the latter negative when turned towards the normal)."""
    rows = setup.info["projectile"]
    m = sim.inertia()[rows]
    v = (m[:, None] * sim.get("velocity")[rows]).sum(axis=0) / m.sum()
    speed = float(np.linalg.norm(v))
    if speed == 0.0:
        return {"residual_speed": 0.0, "exit_angle": None, "deflection": None}
    angle = math.degrees(math.atan2(math.hypot(v[0], v[2]), -v[1]))
    d = setup.info["direction"]
    off = math.degrees(math.acos(max(-1.0, min(1.0, float(v @ d) / speed))))
    start = math.degrees(math.atan2(math.hypot(d[0], d[2]), -d[1]))
    return {"residual_speed": speed, "exit_angle": angle, "deflection": off if angle >= start else -off}


def post_process(p: dict, sim, setup: Setup, series: dict, out: Output) -> dict:
    """The summary (module docstring) and borvik-plate's figures (damage_map.png, final_state.png),
    of the particles within one spacing of the plane of flight z = 0."""
    results = {**perforation.summary(p, sim, setup, series, setup.info["projectile_mass"]),
               **exit_direction(sim, setup), "nominal_plug_mass": borvik.nominal_plug_mass(p)}
    D = p["projectile_diameter"]
    perforation.figures(p, out.out_dir, setup, results, (-2.0 * D, 3.0 * D), mass_unit="kg", depth=p["dx"])
    return results


CASE = Case("borvik-oblique",
            "Børvik's blunt 197 g projectile striking a clamped 12 mm Weldox 460 E plate at an obliquity (3D, "
            "Johnson-Cook failure); perforated or not, residual velocity and exit direction, plug, energy balance",
            PARAMETERS, derive=derive, particles=particles, scheme=sph_scheme, simulate=simulate,
            post_process=post_process, outcomes=("perforated", "time_step_collapsed"))

"""``plate-perforation``: a blunt steel projectile strikes a clamped Weldox 460 E plate (plane strain).

Set-up (SI units; 2D plane strain, total-Lagrangian SPH with pair damage; x along the plate, y
through it, the impact along -y):
- the plate: ``plate_thickness`` h thick, y in [-h, 0], free over the ``span`` x in [-span/2, span/2]
  and clamped beyond it: at each end its own particles over a kernel support (plus a spacing) are
  fixed (bonds between two fixed particles never fail, so the clamp holds);
- the plate's material, Weldox 460 E (Børvik, Hopperstad, Berstad & Langseth, Eur. J. Mech. A/Solids
  20, 2001, and Int. J. Impact Eng. 2001-2002; a parameter each): Johnson-Cook strength
  Y = (A + B eps_p^n)(1 + C ln max(epsdot_p / epsdot_0, 1))(1 - T*^m), A = 490 MPa, B = 807 MPa,
  n = 0.73, C = 0.0114, epsdot_0 = 5e-4 1/s, m = 0.94, T_melt = 1800 K, T_room = 293 K,
  c_p = 452 J/(kg K), adiabatic heating with Taylor-Quinney 0.9; rho = 7850 kg/m^3, E = 200 GPa,
  nu = 0.33; Johnson-Cook failure eps_f = (D1 + D2 exp(D3 eta))(1 + D4 ln max(epsdot_p /
  epsdot_0, 1))(1 + D5 T*), D1..D5 = 0.0705, 1.732, -0.54, -0.015, 0 (criterion ``johnson_cook``: a
  bond fails on the mean Johnson-Cook damage of its ends). ``fracture_energy`` 0 by default: a bond
  breaks at once when its ends' mean damage reaches 1, as Børvik's simulations erode an element at
  D = 1 with no further fracture energy; the ductile dissipation is the plastic work up to failure;
- the projectile: a blunt block ``projectile_diameter`` D wide and ``projectile_length`` L_p long,
  hardened steel (rho 7850 kg/m^3, E 204 GPa, nu 0.33, J2 with yield stress 1.9 GPa; 0: elastic),
  its nose row one contact distance (dx) above the plate's top row, so it touches the plate with no
  force at t = 0, moving at ``v_impact`` in -y, in penalty contact with the plate. Plane strain
  makes both a strip of unit depth: the default L_p = 80 mm is Børvik's projectile length, which
  keeps his ratio of projectile mass to the mass of the plate under its face (L_p / h) and his
  kinetic energy per unit area of the face; the mass per metre of depth is rho L_p D.
  ``projectile_outline=FILE`` replaces the block by any plane outline (the outline format of
  sphimpact.outline, m; common/projectiles.py places it): D and L_p are then its width and height,
  its mass per metre of depth rho x its area.

What plane strain cannot match: Børvik's target is axisymmetric (ballistic limit 184.5 m/s for
this projectile and plate). A disc plug is sheared around its circumference, and the target's mass
grows as r^2 from the impact. A strip plug is sheared along two lines per unit depth, and the free
span is a strip lighter than the projectile. So near the plane-strain limit the plate is dragged
along and stretched as a whole, and it tears at the clamps (Menkes & Opat's mode II). Only well
above the limit does a plug of about rho h D shear out at the projectile's edges.

Measured (summary ``results``; the per-metre quantities are per metre of depth):
- ``perforated``: at the end (i) a plug is out: pieces of the plate joined to neither clamp make up,
  together, at least ``plug_fraction`` of the plate mass under the projectile's face, rho h D. The
  pieces are counted over the intact bonds, a bond stretched past ``stretch_limit`` times its
  reference length counting as broken (the mean-of-ends criterion can leave a bond intact across an
  opened gap); debris is left out. Also (ii) the projectile's nose (the mean y of its front row)
  has passed the plate's original rear face y = -h, and (iii) the projectile still moves forward;
- ``residual_velocity``: the projectile's mean velocity along the impact (-y) at the end, m/s,
  whatever the outcome: about 0 or negative when it is stopped;
- ``plug_mass``: the mass of the pieces counted for the plug at the first sample at which (i)-(iii)
  hold, as it clears the plate, kg/m (0 if none); ``final_plug_mass`` the same pieces' mass at the
  end (the plug's edge may shed single particles in flight, which count as debris);
- ``perforation_time``: the first sample at which (i)-(iii) hold (None if never);
- ``energy_error`` (runner.energy_error), ``fracture_work``, ``plastic_work`` (the plate's and the
  projectile's), ``input_energy`` = the projectile's kinetic energy, J/m; ``broken_bond_count``,
  ``t_end``, ``end_time``, ``nose_position`` (the nose's final y, m); ``failed_particles`` (the plate's
  failed material points, below) and ``time_step_collapsed`` (below).

End of the run (``PerforationProbes.decided`` in common/perforation.py, shared with borvik-plate): at the first sample at which the projectile no longer
moves forward and no plug is out (stopped), or ``AFTER_THICKNESSES`` plate thicknesses of travel at
v_impact after (i)-(iii) first hold (the plug cleared, the residual velocity settled). At the
latest it ends at ``t_end``, by default ``T_END_THICKNESSES`` h / v_impact. A plate particle whose
deformation has run away (a family near degenerate before its last bonds broke, its sound speed
extreme) fails inside the step, as one whose bonds are all broken does: the material's
``erosion_sound_speed_ratio`` (3 times its longitudinal speed) cuts its bonds, and the core zeroes its
stress and keeps it as mass in contact only, out of the time step (fracture.py). A run whose stable
time step still collapses ends flagged ``time_step_collapsed``.
"""
from __future__ import annotations

import numpy as np

from .. import lattice
from ..materials import ElasticMaterial, J2Material
from .common import johnson_cook, perforation, projectiles
from .common.base import Body, Case, Output, Parameter, ParameterError, Setup, numerical_parameters, require_whole_multiples
from .common.perforation import clamp_depth, run_parameters, simulate
from .common.runner import sph_scheme

# --- 1. parameters ----------------------------------------------------------------------------------

_POS = dict(low=0.0, low_open=True)

PARAMETERS = (
    Parameter("v_impact", 300.0, "m/s", "projectile impact velocity (along -y)", **_POS),
    Parameter("plate_thickness", 0.012, "m", "plate thickness h", **_POS),
    Parameter("span", 0.1, "m", "free length of the plate between the clamps", **_POS),
    Parameter("projectile_diameter", 0.02, "m", "projectile width D (across the impact)", **_POS),
    Parameter("projectile_length", 0.08, "m", "projectile length L_p (along the impact)", **_POS),
    Parameter("projectile_outline", "", "", "outline file (outline format, m) of the projectile in place of the "
              "block; empty: the block"),
    # The plate: Weldox 460 E.
    *johnson_cook.weldox_460e(),
    # The projectile: hardened steel.
    Parameter("projectile_rho", 7850.0, "kg/m^3", "projectile density", **_POS),
    Parameter("projectile_E", 204e9, "Pa", "projectile Young's modulus", **_POS),
    Parameter("projectile_nu", 0.33, "", "projectile Poisson's ratio", low=-1.0, high=0.5, low_open=True,
              high_open=True),
    Parameter("projectile_yield", 1.9e9, "Pa", "projectile J2 yield stress (0: elastic)", low=0.0),
    # Analysis and run.
    Parameter("plug_fraction", 0.25, "", "detached pieces count as a plug from this share of rho h D",
              low=0.0, high=1.0, low_open=True),
    *run_parameters(),
) + numerical_parameters(formulation="total", hourglass_alpha=0.1, as_epsilon=0.0, frames=40)


def derive(p: dict) -> dict:
    """Checks (pair damage needs the total-Lagrangian scheme with gradient order 1; every length a
    whole number of dx; the projectile narrower than the span) and the default end time."""
    p = projectiles.derive_outline(dict(p), axisymmetric=False)
    if p["formulation"] != "total" or p["gradient_order"] != 1:
        raise ParameterError(f"formulation: pair damage needs formulation=total with gradient_order=1, got "
                             f"formulation={p['formulation']}, gradient_order={p['gradient_order']}")
    own = () if p["projectile_outline"] else ("projectile_diameter", "projectile_length")
    require_whole_multiples(p, ("plate_thickness", "span") + own, p["dx"])
    if p["projectile_diameter"] >= p["span"]:
        raise ParameterError(f"projectile_diameter: must be below span = {p['span']:g} m, got "
                             f"{p['projectile_diameter']:g} m")
    if p["t_end"] == 0.0:
        p["t_end"] = perforation.T_END_THICKNESSES * p["plate_thickness"] / p["v_impact"]
    return p


def plate_material(p: dict):
    """Weldox 460 E: Johnson-Cook strength and Johnson-Cook failure."""
    return johnson_cook.material(p)


def projectile_material(p: dict):
    """Hardened steel: J2 at ``projectile_yield``, or elastic when it is 0."""
    if p["projectile_yield"] == 0.0:
        return ElasticMaterial(p["projectile_rho"], p["projectile_E"], p["projectile_nu"])
    return J2Material(p["projectile_rho"], p["projectile_E"], p["projectile_nu"], yield_stress=p["projectile_yield"])


def projectile_mass(p: dict) -> float:
    """kg per metre of depth: rho L_p D."""
    return p["projectile_rho"] * p["projectile_length"] * p["projectile_diameter"]


def nominal_plug_mass(p: dict) -> float:
    """The plate's mass under the projectile's face, rho h D, kg per metre of depth."""
    return p["rho"] * p["plate_thickness"] * p["projectile_diameter"]


# --- 2. particles -----------------------------------------------------------------------------------

def particles(p: dict) -> Setup:
    """The plate with its clamped ends and the projectile above its centre; info: the plate's and the
    projectile's slices, the clamped particles, the projectile's front row."""
    dx, h, S, D, Lp = p["dx"], p["plate_thickness"], p["span"], p["projectile_diameter"], p["projectile_length"]
    n_clamp = clamp_depth(p)
    half = S / 2 + n_clamp * dx
    plate = lattice.rectangle(-half, half, -h, 0.0, dx)
    kinds = np.where(np.abs(plate[:, 0]) > S / 2, 1, 0)
    # Facing rows one contact distance (dx) apart: touching, with no force yet, at t = 0.
    shaped = projectiles.shaped(p, axisymmetric=False)
    if shaped is None:
        block, volumes, outline = lattice.rectangle(-D / 2, D / 2, 0.0, Lp, dx), None, None
        mass = projectile_mass(p)
    else:
        block, volumes, mass, outline = shaped
    vel = np.zeros_like(block)
    vel[:, 1] = -p["v_impact"]
    n_plate = len(plate)
    info = {"plate": slice(0, n_plate), "projectile": slice(n_plate, n_plate + len(block)),
            "clamp": kinds == 1, "nose": np.nonzero(block[:, 1] < dx)[0] + n_plate, "n_clamp": n_clamp,
            "nominal_plug_mass": nominal_plug_mass(p), "projectile_mass": mass}
    surfaces = {} if outline is None else {"projectile_outline": outline.polyline()}
    return Setup(dim=2, spacing=dx, plane="strain", info=info, surfaces=surfaces,
                 bodies=[Body("plate", plate, plate_material(p), kinds=kinds),
                         Body("projectile", block, projectile_material(p), vel, volumes=volumes)])


# --- 3. scheme: runner.sph_scheme; 4. run: perforation.simulate --------------------------------------

# --- 5. post-process --------------------------------------------------------------------------------

def post_process(p: dict, sim, setup: Setup, series: dict, out: Output) -> dict:
    """The summary figures (module docstring) and the figures: damage_map.png (a window around the
    impact zone), final_state.png."""
    results = perforation.summary(p, sim, setup, series, setup.info["projectile_mass"])
    D = p["projectile_diameter"]
    perforation.figures(p, out.out_dir, setup, results, (-1.5 * D, 1.5 * D))
    return results


CASE = Case("plate-perforation",
            "blunt steel projectile through a clamped Weldox 460 E plate (plane strain, Johnson-Cook failure); "
            "perforated or not, residual velocity, plug",
            PARAMETERS, derive=derive, particles=particles, scheme=sph_scheme, simulate=simulate,
            post_process=post_process, outcomes=("perforated", "time_step_collapsed"))

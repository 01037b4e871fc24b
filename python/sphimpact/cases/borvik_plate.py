"""``borvik-plate``: Børvik's blunt projectile through a 12 mm Weldox 460 E plate (axisymmetric).

The test (Børvik, Hopperstad, Langseth & Malo, Int. J. Impact Eng. 28, 2003, 413-464; Børvik et al.,
Int. J. Impact Eng. 27, 2002, 19-35): a blunt (flat-nosed) 20 mm diameter, 80 mm long hardened
Arne tool-steel projectile of 197 g strikes a 12 mm Weldox 460 E plate clamped in a circular frame
of 500 mm inner diameter, normal to it; the plate fails by shear plugging. Measured ballistic limit
184.5 m/s (plugs of 15-36 g).

Set-up (SI units; axisymmetric, total-Lagrangian SPH with pair damage; the impact axis is the y
axis, x = r, the impact along -y):
- the plate: ``plate_thickness`` h thick, y in [-h, 0], free for r < ``span`` / 2 and clamped beyond:
  its own rings over a kernel support (plus a spacing) outside the span are fixed; with ``dx_fine``
  > 0 a graded plate (lattice.graded, strips growing by 1.25 a strip): ``dx_fine`` for r within
  ``fine_width`` / 2 of the projectile's edge D / 2, through the thickness, ``dx`` away from it (the
  projectile keeps ``dx``, or with ``projectile_dx`` > 0 its own spacing: a built-in blunt projectile
  at dx_fine meets the fine band with particles of its size, where a 4:1 contrast was measured to
  blow up, docs/validation.md#graded-spacing);
- its material, Weldox 460 E, the Johnson-Cook strength and failure of ``plate-perforation``
  (plate_perforation.py; Børvik et al. 2001; adiabatic heating with Taylor-Quinney 0.9, thermal
  softening (1 - T*^m), the failure strain's temperature term D5 T*);
- the projectile: a cylinder ``projectile_diameter`` D across and ``projectile_length`` L_p long,
  hardened steel (J2 with yield stress 1.9 GPa and plastic modulus ``projectile_hardening``), its
  nose row one contact distance (dx) above the plate's top row, moving at ``v_impact`` in -y, in
  penalty contact with the plate. ``nose=hemispherical`` or ``conical`` gives it Børvik's other
  noses (their dimensions as chosen in common/projectiles.py: the same D and mass, a hemisphere of
  radius D/2 or a 90-degree cone), ``projectile_outline=FILE`` any meridian profile (the outline
  format of sphimpact.outline, m, r >= 0); then D and L_p are the profile's extent.

Measured (summary ``results``; whole-body values, the per-radian sums x 2 pi): ``perforated``,
``residual_velocity`` (m/s), ``plug_mass`` (kg, as it clears the plate) and ``final_plug_mass``, ``perforation_time``, the energies (J),
``projectile_mass`` (kg, the profile's volume x density) and ``projectile_particle_mass`` (kg, the
particles' sum) and the rest as in ``plate-perforation`` (the same PerforationProbes and end-of-run rule, common/perforation.py). The time series are
per radian (kg/rad).
"""
from __future__ import annotations

import numpy as np

from .. import lattice
from .common import axisymmetric, borvik, johnson_cook, perforation, projectiles
from .common.base import Body, Case, Output, Parameter, ParameterError, Setup, numerical_parameters, require_whole_multiples
from .common.perforation import clamp_depth, run_parameters, simulate
from .common.runner import sph_scheme

_POS = dict(low=0.0, low_open=True)

MEASURED_BALLISTIC_LIMIT = borvik.MEASURED_BALLISTIC_LIMIT

PARAMETERS = (
    Parameter("v_impact", 250.0, "m/s", "projectile impact velocity (along -y)", **_POS),
    Parameter("plate_thickness", 0.012, "m", "plate thickness h", **_POS),
    Parameter("span", 0.5, "m", "inner diameter of the clamping frame (the free span)", **_POS),
    Parameter("projectile_diameter", 0.02, "m", "projectile diameter D", **_POS),
    Parameter("projectile_length", 0.08, "m", "projectile length L_p (shaped noses: of the blunt one of their volume)",
              **_POS),
    Parameter("nose", "blunt", "", "projectile nose: Børvik's flat one, or a hemisphere or 90-degree cone of the same "
              "D and mass", choices=projectiles.NOSES),
    Parameter("projectile_outline", "", "", "meridian profile file (outline format, m, r >= 0) in place of the "
              "built-in projectile; empty: the built-in one"),
    *johnson_cook.weldox_460e(bond_ends="max"),
    *borvik.projectile_parameters(),
    Parameter("dx_fine", 0.0, "m", "graded plate: the spacing through the shear zone, r within fine_width / 2 of "
              "D / 2 and the whole thickness, growing to dx away from it (lattice.graded); 0: uniform dx",
              low=0.0),
    Parameter("fine_width", 0.004, "m", "graded plate: the width in r of the fine band centred on the projectile's "
              "edge r = D / 2", **_POS),
    Parameter("projectile_dx", 0.0, "m", "the built-in projectile's own spacing (0: dx), e.g. dx_fine so that its "
              "edge meets the plate's fine band with particles of its size", low=0.0),
    Parameter("plug_fraction", 0.25, "", "detached pieces count as a plug from this share of the plate's mass "
              "under the projectile's face", low=0.0, high=1.0, low_open=True),
    *run_parameters(),
) + numerical_parameters(formulation="total", hourglass_alpha=0.1, as_epsilon=0.0, frames=40)


def derive(p: dict) -> dict:
    axisymmetric.require_scheme(p)
    p = projectiles.derive_outline(dict(p), axisymmetric=True)
    projectiles.require_shank(p)
    own = not p["projectile_outline"]   # an outline's extent need not fill whole cells
    require_whole_multiples(p, ("plate_thickness",) + (("projectile_length",) if own else ()), p["dx"])
    require_whole_multiples(p, ("span",) + (("projectile_diameter",) if own else ()), p["dx"], radii=True)
    if p["dx_fine"] > 0.0:
        _check_graded(p)
    if p["projectile_dx"] > 0.0:
        if not own or p["nose"] != "blunt":
            raise ParameterError("projectile_dx: only for the built-in blunt projectile (0 with a nose or an outline), "
                                 f"got {p['projectile_dx']:g} m")
        if p["projectile_dx"] > p["dx"]:
            raise ParameterError(f"projectile_dx: must be at most dx = {p['dx']:g} m (0: dx), got {p['projectile_dx']:g} m")
        require_whole_multiples(p, ("projectile_length",), p["projectile_dx"])
        require_whole_multiples(p, ("projectile_diameter",), p["projectile_dx"], radii=True)
    if p["projectile_diameter"] >= p["span"]:
        raise ParameterError(f"projectile_diameter: must be below span = {p['span']:g} m, got "
                             f"{p['projectile_diameter']:g} m")
    if p["t_end"] == 0.0:
        p["t_end"] = perforation.T_END_THICKNESSES * p["plate_thickness"] / p["v_impact"]
    return p


def _check_graded(p: dict) -> None:
    """The graded plate's band: finer than dx, whole numbers of dx_fine across and through, inside the span."""
    dxf, w, r = p["dx_fine"], p["fine_width"], p["projectile_diameter"] / 2
    if dxf > p["dx"]:
        raise ParameterError(f"dx_fine: must be at most dx = {p['dx']:g} m (0: uniform), got {dxf:g} m")
    require_whole_multiples(p, ("plate_thickness", "fine_width"), dxf)
    if not (0.0 < r - w / 2 and r + w / 2 < p["span"] / 2):
        raise ParameterError(f"fine_width: the band r in D/2 -+ fine_width/2 must lie in (0, span/2), got {w:g} m")


def _plate(p: dict, r_max: float):
    """The plate's meridian, (positions, volumes, spacing): uniform at dx (volumes and spacing None),
    or with dx_fine graded across the shear zone at the projectile's edge."""
    h, dx = p["plate_thickness"], p["dx"]
    if p["dx_fine"] == 0.0:
        return axisymmetric.cylinder(r_max, -h, 0.0, dx), None, None
    r, w = p["projectile_diameter"] / 2, p["fine_width"]
    return lattice.graded(0.0, r_max, -h, 0.0, p["dx_fine"], dx, (r - w / 2, r + w / 2), axisymmetric=True)


def particles(p: dict) -> Setup:
    """The plate (clamped beyond the span) and the projectile above its centre; info as
    plate-perforation's, with the plug threshold's mass per radian."""
    dx, h, D, Lp = p["dx"], p["plate_thickness"], p["projectile_diameter"], p["projectile_length"]
    n_clamp = clamp_depth(p)
    plate, plate_volumes, plate_spacing = _plate(p, p["span"] / 2 + n_clamp * dx)
    kinds = np.where(plate[:, 0] > p["span"] / 2, 1, 0)
    shaped = projectiles.shaped(p, axisymmetric=True)
    projectile_spacing = None
    if shaped is None:
        block, volumes, outline = axisymmetric.cylinder(D / 2, 0.0, Lp, dx), None, None
        mass = borvik.projectile_mass(p)
        if p["projectile_dx"] > 0.0:  # a body of its own spacing: rings of dx_p^2 r per radian
            dxp = p["projectile_dx"]
            block = axisymmetric.cylinder(D / 2, 0.0, Lp, dxp)
            volumes, projectile_spacing = dxp * dxp * block[:, 0], np.full(len(block), dxp)
    else:
        block, volumes, mass, outline = shaped
    vel = np.zeros_like(block)
    vel[:, 1] = -p["v_impact"]
    n_plate = len(plate)
    info = {"plate": slice(0, n_plate), "projectile": slice(n_plate, n_plate + len(block)),
            "clamp": kinds == 1, "nose": np.nonzero(block[:, 1] < (p["projectile_dx"] or dx))[0] + n_plate, "n_clamp": n_clamp,
            "nominal_plug_mass": borvik.nominal_plug_mass(p) / axisymmetric.REVOLUTION, "projectile_mass": mass}
    surfaces = {} if outline is None else {"projectile_outline": outline.polyline()}
    return Setup(dim=2, spacing=dx, plane="strain", geometry="axisymmetric", info=info, surfaces=surfaces,
                 bodies=[Body("plate", plate, johnson_cook.material(p), kinds=kinds, volumes=plate_volumes,
                              spacing=plate_spacing),
                         Body("projectile", block, borvik.projectile_material(p), vel, volumes=volumes,
                              spacing=projectile_spacing)])


def post_process(p: dict, sim, setup: Setup, series: dict, out: Output) -> dict:
    """The summary (module docstring; whole-body masses and energies) and plate-perforation's figures
    (damage_map.png, final_state.png) in r and z, the plug's masses in them the whole body's."""
    whole = axisymmetric.REVOLUTION
    results = {**perforation.summary(p, sim, setup, series, setup.info["projectile_mass"], whole=whole),
               "nominal_plug_mass": borvik.nominal_plug_mass(p)}
    # Whole-body plug masses, as in the summary (the run's are per radian).
    perforation.figures(p, out.out_dir, setup, results, (0.0, 2.0 * p["projectile_diameter"]), whole=whole,
                        mass_unit="kg", axes=("r", "z"))
    return results


CASE = Case("borvik-plate",
            "Børvik's blunt 197 g projectile through a clamped 12 mm Weldox 460 E plate (axisymmetric, Johnson-Cook "
            "failure); perforated or not, residual velocity, plug", PARAMETERS, derive=derive, particles=particles,
            scheme=sph_scheme, simulate=simulate, post_process=post_process,
            outcomes=("perforated", "time_step_collapsed"))

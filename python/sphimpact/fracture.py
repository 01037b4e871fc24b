"""Failure criteria of pair damage, the bond softening law and fragments. SI units.

A criterion is chosen by name and checked once, at construction, with a one-line error naming the
parameter and its allowed range:

- ``plastic_strain``: fails where the equivalent plastic strain reaches ``failure_strain`` (-).
- ``johnson_cook``: damage D = sum d eps_p / eps_f, failing at D = 1, with
  eps_f = (D1 + D2 exp(D3 eta)) (1 + D4 ln max(epsdot_p / epsdot_0, 1)) (1 + D5 T*),
  eta = sigma_m / sigma_eq (positive in tension), ``jc_reference_rate`` epsdot_0 in 1/s
  (Johnson & Cook, Eng. Fract. Mech. 21, 1985).
- ``principal_stress``: fails where the largest principal stress reaches ``failure_stress`` (Pa).
- ``principal_strain``: fails where the largest principal engineering strain reaches ``failure_strain``.
- ``stretch``: a bond fails where its stretch (r - r0) / r0 reaches ``critical_stretch`` (brittle).

With ``nonlocal_radius`` R > 0 (m) a bond's onset reads the state averaged over the reference
neighbours within R (Pijaudier-Cabot & Bazant 1987) rather than its ends' own: the width of a
localised band, and with it the severance and ballistic limits, then follow R rather than the spacing.

After onset a bond softens from intact to broken at once, or with ``fracture_energy`` G_c (J/m^2)
so that the traction it carries falls linearly to zero over a crack opening w_c = 2 G_c a / F_onset,
a the bond's share of a crack's area and F_onset its force along itself at onset
(``cohesive_damage``): the bonds a straight crack cuts dissipate G_c per unit of its area whatever
its direction and the particle spacing (``Simulation.bonds()["work"]`` holds each bond's work).

A material point **fails** when all its bonds are broken (a family that no longer spans the plane or
space breaks its last ones), or when its sound speed runs past ``erosion_sound_speed_ratio`` times its
material's longitudinal speed (a state gone wild before its last bonds broke), its bonds then cut: inside
the step, the core zeroes its stress and pressure for good and keeps it as mass in contact only (its
momentum and kinetic energy stay in the balance; its sound speed no longer sets the time step). The
particle field ``failed`` is 1 there.

The criteria, the parameters each reads and their units are the core's table
(``sphimpact.names.FAILURE_CRITERIA``, ``sphimpact.names.FAILURE_PARAMETERS``).
"""
from __future__ import annotations

import math

import numpy as np

from . import _core
from .names import CRITERION_NAMES as CRITERIA


def FailureCriterion(criterion: str = "none", *, failure_strain: float = 0.0, failure_stress: float = 0.0,
                     critical_stretch: float = 0.0, jc_d1: float = 0.0, jc_d2: float = 0.0, jc_d3: float = 0.0,
                     jc_d4: float = 0.0, jc_d5: float = 0.0, jc_reference_rate: float = 1.0,
                     fracture_energy: float = 0.0, bond_ends: str = "mean", nonlocal_radius: float = 0.0,
                     erosion_sound_speed_ratio: float = 0.0):
    """The failure criterion named ``criterion`` (one of ``CRITERIA``) with its parameters (SI).
    ``bond_ends``: how a bond reads ``plastic_strain`` or ``johnson_cook`` of its two ends, ``"mean"``
    (default) or ``"max"`` (the more strained end: a failed material point breaks all its bonds, as
    an eroded finite element). ``nonlocal_radius`` R (m): bonds start failing on the state averaged
    over the reference neighbours within R (weights (1 - r^2/R^2)^2, normalised; total-Lagrangian,
    R >= 2 dx); 0, the local model. ``erosion_sound_speed_ratio`` (-, 0 or > 1): a material point whose
    sound speed passes this multiple of its material's longitudinal speed fails (see below); 0, never."""
    values = dict(failure_strain=failure_strain, failure_stress=failure_stress, critical_stretch=critical_stretch,
                  jc_d1=jc_d1, jc_d2=jc_d2, jc_d3=jc_d3, jc_d4=jc_d4, jc_d5=jc_d5,
                  jc_reference_rate=jc_reference_rate, fracture_energy=fracture_energy,
                  nonlocal_radius=nonlocal_radius, erosion_sound_speed_ratio=erosion_sound_speed_ratio)
    for name, value in values.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ValueError(f"{name} must be a finite number, got {value!r}")
    if criterion not in CRITERIA:
        raise ValueError(f"failure_criterion must be one of {', '.join(CRITERIA)}, got {criterion!r}")
    if bond_ends not in ("mean", "max"):
        raise ValueError(f"bond_ends must be 'mean' or 'max', got {bond_ends!r}")
    return _core.FailureParameters(criterion, **{k: float(v) for k, v in values.items()}, bond_ends=bond_ends)


triaxiality = _core.triaxiality
largest_principal = _core.largest_principal
largest_principal_strain = _core.largest_principal_strain
softening_opening = _core.softening_opening
cohesive_damage = _core.cohesive_damage


def nonlocal_average(positions, volumes, values, radius: float, bodies=None, radii=None) -> np.ndarray:
    """The nonlocal average zbar_i = sum_j w_ij z_j of ``values`` over the points within ``radius`` R
    (m) of each point, w_ij = V_j a(r_ij) / sum_k V_k a(r_ik), a(r) = (1 - r^2/R^2)^2: the operator
    whose result a body with ``nonlocal_radius`` R starts its bonds failing on (reference positions
    (n, dim) in m, volumes in m^3). ``bodies`` (one int per point) with ``radii`` (one per body)
    average each body over its own radius and never across bodies."""
    x = np.asarray(positions, dtype=float)
    n = len(x)
    body = np.zeros(n, dtype=np.int32) if bodies is None else np.asarray(bodies, dtype=np.int32)
    radii = [float(radius)] if radii is None else [float(r) for r in radii]
    return _core.nonlocal_average(x, np.asarray(volumes, dtype=float).tolist(), body.tolist(), radii,
                                  np.asarray(values, dtype=float).tolist())


def fragment_labels(n: int, pair_i, pair_j, damage) -> np.ndarray:
    """Fragment label (0, 1, ... in order of each fragment's lowest particle) of each of n particles:
    the connected components over the bonds (pair_i[b], pair_j[b]) whose damage is below 1."""
    return _core.fragment_labels(int(n), np.asarray(pair_i, dtype=np.int32).tolist(),
                                 np.asarray(pair_j, dtype=np.int32).tolist(),
                                 np.asarray(damage, dtype=float).tolist())


def broken_bond_points(sim, configuration: str = "reference") -> np.ndarray:
    """Midpoints (m) of the broken bonds (damage 1) of a total-Lagrangian run, shape (k, dim): the
    crack path, in the reference configuration (where the body started) or the current one."""
    if configuration not in ("reference", "current"):
        raise ValueError(f"configuration must be 'reference' or 'current', got {configuration!r}")
    bonds = sim.bonds()
    broken = bonds["damage"] >= 1.0
    ids = sim.get("id")
    row_of = np.empty(int(ids.max()) + 1 if len(ids) else 0, dtype=np.int64)
    row_of[ids] = np.arange(len(ids))
    x = sim.get("reference_position" if configuration == "reference" else "position")
    a, b = row_of[bonds["id_a"][broken]], row_of[bonds["id_b"][broken]]
    return 0.5 * (x[a] + x[b])

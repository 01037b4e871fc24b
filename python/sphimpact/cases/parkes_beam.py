"""``parkes-beam``: the Parkes cantilever with the fibre beam model (``sphimpact.beam``) instead of SPH.

The keys and defaults of ``parkes`` that the beam uses (material, geometry, striker mass and speed,
end time, hinge detection, series, frames; ``preset=parkes-steel`` switches every default to those
of ``parkes-steel``; keys set explicitly still win), plus the beam's own: ``elements`` (default 10
per depth H: 100 for parkes, 200 for parkes-steel), ``fibres``, ``plastic_shear``, ``kinematics``,
``shear_factor`` (stiffened shear), ``rotary_inertia_factor`` and ``striker_rotary_inertia``.
The SPH keys (dx, kernel, viscosity, hourglass, striker model, dim, ...) are not parameters of this
case. The striker is a point mass G at the tip node, starting at the common velocity of a perfectly
plastic impact with the node's own mass (impulse exactly G V0). ``plane=strain`` runs the fibres
with E / (1 - nu^2) and the von Mises plane-strain yield stress 2 sigma0 / sqrt 3 (exact for the
fully plastic moment; an approximation while the section is partly elastic).

Shear is plastic by default (``plastic_shear``: each fibre yields under sqrt(sigma^2 + 3 tau^2) = Y,
the J2 condition of the beam's stress state, as in the SPH material): with elastic shear, the
unbounded elastic shear force under the striker feeds the root early. Measurements:
docs/validation.md, section Fibre beam model.

The analysis is the SPH case's (``cantilever_model.analyse``): the hinge is the element of peak
section-averaged plastic strain rate above ``hinge_rate_threshold``, elements within H of the tip
left out; arrival, arrest and permanent deflection defined as there.

The case follows the template (common/base.py): parameters (``fibre_beam.resolve``) -> ``particles``
(the fibre discretisation: material, mesh, the tip's velocity) -> ``scheme`` (the Beam) -> ``simulate``
-> ``post_process``; the model's stages are in common/fibre_beam.py, which the SPH cantilever cases
run as their reference too.
"""
from __future__ import annotations

import dataclasses
import math
import os
import time

from ..beam import Beam
from ..results import ResultsWriter
from .common import beam_plots, hinge_record
from .common.base import Case, Output, Setup
from .common.cantilever_model import parkes_theory, store_analysis
from .common.fibre_beam import (BEAM_PARAMETERS, UNITS, advance, default_elements, figures, particles,
                                resolve, scheme, shared_parameters)


@dataclasses.dataclass
class PresetCase(Case):
    """A case whose defaults come from a preset (another case's parameter table)."""

    def resolve(self, overrides: dict | None = None) -> dict:
        overrides = dict(overrides or {})
        preset = self.parameter("preset").parse(overrides.get("preset", "parkes"))
        values = {q.name: q.default for q in self.parameters}
        values.update({q.name: q.default for q in shared_parameters(preset)})
        for key, raw in overrides.items():
            values[key] = self.parameter(key).parse(raw)
        if "elements" not in overrides:
            values["elements"] = default_elements(values)
        return values


# --- 1. parameters, 2. particles, 3. scheme: in fibre_beam; 4. run ----------------------------------

def simulate(p: dict, beam: Beam, setup: Setup, out: Output) -> dict:
    """``advance`` with results.h5 written as it goes (for ``out.max_steps`` steps when given); the
    run's wall time in ``_stats``."""
    start = time.perf_counter()
    writer = ResultsWriter(os.path.join(out.out_dir, "results.h5"), dim=2, parameters=p, units=UNITS, case=out.case)
    try:
        series = advance(beam, p, writer, frames=int(p["frames"]), max_steps=out.max_steps)
    finally:
        writer.close()
    series["_stats"] = {"wall_seconds": time.perf_counter() - start}
    return series


def post_process(p: dict, beam: Beam, setup: Setup, series: dict, out: Output) -> dict:
    a, fig = figures(p, series, beam)
    store_analysis(os.path.join(out.out_dir, "results.h5"), a, beam.element_centres)
    hinge_record.store(os.path.join(out.out_dir, "results.h5"), a["record"])
    beam_plots.plot_all(out.out_dir, series, a, p, parkes_theory(p), beam.element_centres)
    if not out.quiet:
        print(f"parkes-beam: W_f / Parkes {fig['final_tip_deflection_ratio']:.3f}, t1 / Parkes "
              f"{fig['hinge_arrival_time_ratio']:.3f}, max hinge travel {fig['max_hinge_travel']:.3f} L, "
              f"arrest (residual curvature) {hinge_record.describe(fig['arrest_position'])}, "
              f"energy error {fig['energy_error']:.1e}, {beam.step_count} steps, "
              f"{out.stats.get('wall_seconds', math.nan):.1f} s")
    return fig


CASE = PresetCase("parkes-beam",
                  "the Parkes cantilever with the fibre beam model (Timoshenko elements, fibre sections)",
                  shared_parameters("parkes") + BEAM_PARAMETERS, derive=resolve, particles=particles,
                  scheme=scheme, simulate=simulate, post_process=post_process)

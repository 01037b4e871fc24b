"""The residual record of where a cantilever's hinges acted (cases/hinge_record.py): fast checks."""
import math

import numpy as np
import pytest

from sphimpact.cases import get_case, parkes_beam
from sphimpact.cases.common import fibre_beam, hinge_record
from sphimpact.cases.common.cantilever_model import parkes_theory, resolve_defaults


def steel_beam(**over):
    q = fibre_beam.resolve(parkes_beam.CASE.resolve({"preset": "parkes-steel", **over}))
    beam = fibre_beam.build(q)
    series = fibre_beam.advance(beam, q)
    return q, beam, series


def test_parkes_own_profile_has_no_interior_maximum():
    # The rigid-plastic travelling hinge leaves a curvature falling from the tip: no kink anywhere.
    p = resolve_defaults(get_case("parkes-steel").resolve({}))
    th = parkes_theory(p)
    xi = np.linspace(0.0005, p["L"] - 0.0005, 200)
    k = hinge_record.smooth(th.curvature(xi), xi[1] - xi[0], p["H"])
    assert hinge_record.arrest(hinge_record.interior_maxima(xi, k, p["H"], p["L"] - p["H"]), 0.1) is None


@pytest.mark.parametrize("height, scale, found", [(0.5, 1.0, True), (0.05, 1.0, False), (0.5, 1e-3, False)])
def test_a_kink_is_found_where_it_is_and_a_ripple_or_noise_is_not(height, scale, found):
    # kappa_y = 1: a ripple of 5 % stands too little above its surroundings; a kink 1e-3 kappa_y
    # high is below the noise floor of an elastic run.
    L, H = 0.2, 0.01
    xi = np.linspace(0.0005, L - 0.0005, 200)
    base = 1.0 - xi / L                         # falling from the tip, like Parkes'
    kink = height * np.exp(-0.5 * ((xi - 0.45 * L) / H) ** 2)
    m = hinge_record.arrest(hinge_record.interior_maxima(xi, scale * (base + kink), H, L - H), 1.0)
    if found:
        assert m["xi"] / L == pytest.approx(0.45, abs=0.02)
    else:
        assert m is None


def test_residual_curvature_vanishes_while_the_beam_stays_elastic():
    # kappa - M / (E I) is the plastic part: nil in an elastic run, though the beam bends.
    q, beam, series = steel_beam(elastic="true", t_end="0.001", series="50")
    k = hinge_record.residual_curvature(series["bending_curvature"], series["bending_moment"], q)
    assert np.abs(series["bending_curvature"]).max() > 0.01
    # 20 fibres integrate I within 1 / n^2 = 0.25 %.
    assert np.abs(k).max() < 0.005 * np.abs(series["bending_curvature"]).max()


def test_sph_residual_curvature_vanishes_while_the_beam_stays_elastic(tmp_path):
    s = get_case("parkes").run({"dx": 0.002, "elastic": True, "t_end": 2e-4, "series": 20, "frames": 1},
                               str(tmp_path))
    import h5py
    with h5py.File(tmp_path / "results.h5") as f:
        kr = f["analysis/residual/residual_curvature"][:]
        kappa = f["timeseries/bending_curvature"][-1]
    assert np.abs(kappa).max() > 0.05
    assert np.abs(kr).max() < 0.05 * np.abs(kappa).max()
    assert s["results"]["arrest_position"] is None and math.isnan(s["results"]["root_hinge_time"])


def test_steel_beam_record_does_not_depend_on_the_sampling():
    # The record is the end state's, and the root rotation a monotone quantity interpolated between
    # samples: ten times the samples change neither (unlike the peak-rate hinge path).
    figures = []
    for n in ("100", "1000"):
        q, beam, series = steel_beam(t_end="0.001", series=n)
        figures.append(hinge_record.figures(hinge_record.record(series, q, beam.element_centres)))
    coarse, fine = figures
    assert coarse["arrest_position"] == fine["arrest_position"]
    assert 0.3 < coarse["arrest_position"] < 0.7        # the beam model's arrest near mid-span
    assert coarse["root_hinge_time"] == pytest.approx(fine["root_hinge_time"], rel=0.01)
    assert coarse["root_hinge_time"] > 1.5 * parkes_theory(q).hinge_arrival_time  # elastic waves delay it


def test_parkes_root_hinge_rotation_and_its_inverse():
    p = resolve_defaults(get_case("parkes-steel").resolve({}))
    th = parkes_theory(p)
    assert th.root_hinge_rotation(0.9 * th.hinge_arrival_time) == 0.0
    assert th.root_hinge_rotation(2 * th.response_time) == pytest.approx(th.root_rotation, rel=1e-12)
    for f in (0.01, 0.5, 1.0):
        t = th.root_hinge_rotation_time(f * th.root_rotation)
        assert th.hinge_arrival_time < t <= th.response_time * (1 + 1e-12)
        assert th.root_hinge_rotation(t) == pytest.approx(f * th.root_rotation, rel=1e-9)
    with pytest.raises(ValueError, match="theta"):
        th.root_hinge_rotation_time(2 * th.root_rotation)

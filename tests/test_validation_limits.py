"""Slow validation of the threshold searches (``make validate``), on a real dask.distributed
LocalCluster of two workers: the spall threshold velocity found by ``sphimpact limit`` against
its closed form 2 sigma_f / (rho c_L), and the severance limit of the struck cantilever at H/dx =
10 and 20. Figures: docs/validation.md#ballistic-limits."""
import json

import pytest

from sphimpact import limit as lm, sweep as sw
from sphimpact.cases import get_case
from sphimpact.cases.spall import theory

pytestmark = pytest.mark.validate


@pytest.fixture(autouse=True)
def passive_openmp(monkeypatch):
    monkeypatch.setenv("OMP_WAIT_POLICY", "passive")


def find(case, out, param, lo, hi, outcome, fixed, **kw):
    with sw.open_pool(case, str(out), workers=2, threads=1) as pool:
        doc = lm.find_limit(pool, param, lo, hi, outcome, fixed, **kw)
    print(f"{case} {fixed}: {param} limit {doc['limit']:.5g} in {doc['bracket']}, {len(doc['runs'])} runs, "
          f"{doc['wall_seconds']:.0f} s; recht_ipson {json.dumps(doc.get('recht_ipson'))}")
    for r in doc["runs"]:
        print(f"    {param} = {r['value']:.5g}: {outcome} {r['outcome']}, residual {r['residual_velocity']}")
    return doc


def test_spall_threshold_against_the_closed_form(tmp_path):
    """At the case's default spacing the limit lies within 10 % below 2 sigma_f / (rho c_L) (the
    ramped fronts of the artificial viscosity let a slightly weaker pulse reach sigma_f)."""
    case = get_case("spall")
    v_th = theory(case.derive(case.resolve()))["threshold_velocity"]
    doc = find("spall", tmp_path, "v_impact", 0.8 * v_th, 1.2 * v_th, "spalled", {"frames": 2}, tol=0.01)
    assert doc["converged"] and doc["monotone"]
    assert 0.9 * v_th <= doc["limit"] <= 1.0 * v_th * 1.005


@pytest.mark.xfail(strict=True, raises=AssertionError, reason="the severance limit falls with the spacing: 272.2 m/s at H/dx = 10, "
                   "220.4 at H/dx = 20 (21 % lower), docs/validation.md#ballistic-limits")
def test_severance_limit_agrees_between_two_spacings(tmp_path):
    """The V0 at which the striker cuts the tip off at H/dx = 10 (the search), and at H/dx = 20 within
    10 % of it: at H/dx = 20, 10 % below the H/dx = 10 bracket does not cut, 10 % above it does (two
    runs instead of a second search, which costs half an hour)."""
    coarse = find("parkes-severance", tmp_path / "dx0.001", "V0", 200.0, 300.0, "severed", {"dx": 0.001, "frames": 4},
                  tol=0.05, residual="striker_residual_velocity", fit_factors=())
    assert coarse["converged"] and coarse["monotone"]
    below, above = 0.9 * coarse["bracket"][0], 1.1 * coarse["bracket"][1]
    with sw.open_pool("parkes-severance", str(tmp_path / "dx0.0005"), workers=2, threads=1) as pool:
        runs = pool.run([(sw.run_name({"V0": v}), {"dx": 0.0005, "frames": 4, "V0": v}) for v in (below, above)])
    cut = [r["results"]["severed"] for r in runs]
    print(f"parkes-severance H/dx = 20: severed at {below:.4g} m/s: {cut[0]}; at {above:.4g} m/s: {cut[1]}")
    assert cut == [False, True]


def test_plate_perforation_limit_and_recht_ipson_agree(tmp_path):
    """The k-section limit of plate-perforation and the ballistic limit of a Recht-Ipson fit to its
    perforating runs (the search's own and four above it): within 3 %."""
    doc = find("plate-perforation", tmp_path, "v_impact", 200.0, 300.0, "perforated", {"frames": 4}, tol=0.01)
    assert doc["converged"] and doc["monotone"]
    fit = doc["recht_ipson"]
    assert fit["points"] >= 5 and not fit["p_at_bound"]
    assert abs(fit["v_bl"] - doc["limit"]) <= 0.03 * doc["limit"]

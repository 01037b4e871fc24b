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


def test_severance_limit_agrees_between_two_spacings(tmp_path):
    """The V0 at which the striker cuts the tip off, at H/dx = 10 and 20: within 10 % of each other."""
    limits = []
    for dx in (0.001, 0.0005):
        doc = find("parkes-severance", tmp_path / f"dx{dx}", "V0", 200.0, 300.0, "severed",
                   {"dx": dx, "frames": 4}, tol=0.05, residual="striker_residual_velocity", fit_factors=())
        assert doc["converged"] and doc["monotone"]
        limits.append(doc["limit"])
    assert abs(limits[0] - limits[1]) <= 0.10 * 0.5 * (limits[0] + limits[1])

"""Slow validation of borvik-plate (``make validate``) against Børvik et al.'s measured 12 mm Weldox
460 E plate: the ballistic-limit search at dx = 1 mm (12 particles through the thickness) on a
dask.distributed LocalCluster of two workers, its plugs and residual velocities, and the limit at
dx = 0.5 mm; with a nonlocal radius R = 2 mm, the limits at dx = 1 and 0.5 mm within 5 % of each other.
Figures: docs/validation.md#borvik-plate."""
import json
import math

import pytest

from sphimpact import limit as lm, sweep as sw
from sphimpact.cases import borvik_plate as bp
from sphimpact.cases.common import borvik

pytestmark = pytest.mark.validate

MEASURED = bp.MEASURED_BALLISTIC_LIMIT
# Børvik et al.: the plugs of the perforating tests weighed 15 to 36 g.
MEASURED_PLUG_RANGE = (0.015, 0.036)


@pytest.fixture(autouse=True)
def passive_openmp(monkeypatch):
    monkeypatch.setenv("OMP_WAIT_POLICY", "passive")


@pytest.fixture(scope="module")
def search(tmp_path_factory):
    out = tmp_path_factory.mktemp("borvik")
    with sw.open_pool("borvik-plate", str(out), workers=2, threads=1) as pool:
        doc = lm.find_limit(pool, "v_impact", 200.0, 350.0, "perforated", {"frames": 4}, tol=0.02)
    print(f"borvik-plate dx 1 mm: limit {doc['limit']:.5g} m/s in {doc['bracket']}, {len(doc['runs'])} runs, "
          f"{doc['wall_seconds']:.0f} s; recht_ipson {json.dumps(doc.get('recht_ipson'))}")
    for r in doc["runs"]:
        s = json.loads((out / r["directory"] / "summary.json").read_text())
        r["summary"] = s
        print(f"    v_impact = {r['value']:.5g}: perforated {r['outcome']}, residual {r['residual_velocity']:.4g} m/s, "
              f"plug {1e3 * s['results']['plug_mass']:.4g} g, wall {s['results']['wall_seconds']:.1f} s")
    return doc


def recht_ipson_of_the_test(v):
    """Recht & Ipson's closed form with Børvik's measured limit: v_r = a (v^2 - v_bl^2)^(1/2), a =
    m_p / (m_p + m_plug), the plug the plate's disc under the projectile's face."""
    p = bp.CASE.derive(bp.CASE.resolve())
    m_p, m_plug = borvik.projectile_mass(p), borvik.nominal_plug_mass(p)
    return m_p / (m_p + m_plug) * math.sqrt(max(v * v - MEASURED * MEASURED, 0.0))


def test_search_converges_and_its_recht_ipson_fit_agrees(search):
    """Monotone and converged; the Recht-Ipson fit to the perforating runs within 3 % of the
    bracket's limit; each run under the 15 minutes of the brief on this machine."""
    assert search["converged"] and search["monotone"]
    fit = search["recht_ipson"]
    assert fit["points"] >= 5 and not fit["p_at_bound"]
    assert abs(fit["v_bl"] - search["limit"]) <= 0.03 * search["limit"]
    assert max(r["summary"]["results"]["wall_seconds"] for r in search["runs"]) < 900.0


def test_plugs_weigh_what_the_tests_plugs_weighed(search):
    perforating = [r for r in search["runs"] if r["outcome"]]
    assert len(perforating) >= 5
    for r in perforating:
        assert MEASURED_PLUG_RANGE[0] <= r["summary"]["results"]["plug_mass"] <= MEASURED_PLUG_RANGE[1]


@pytest.mark.xfail(strict=True, raises=AssertionError, reason="the limit at dx = 1 mm is about 310 m/s, 68 % above "
                   "the measured 184.5 m/s (target 10 %), docs/validation.md#borvik-plate")
def test_ballistic_limit_within_10_percent_of_the_measured(search):
    assert abs(search["limit"] - MEASURED) <= 0.10 * MEASURED


@pytest.mark.xfail(strict=True, raises=AssertionError, reason="residual velocities 20-90 % below Recht-Ipson's "
                   "closed form with the measured limit (target 10 %), docs/validation.md#borvik-plate")
def test_residual_velocities_within_10_percent_of_recht_ipson_with_the_measured_limit(search):
    """The two fastest runs of the search (well above both limits)."""
    fastest = sorted((r for r in search["runs"] if r["outcome"]), key=lambda r: r["value"])[-2:]
    for r in fastest:
        expected = recht_ipson_of_the_test(r["value"])
        print(f"    v_impact = {r['value']:.5g}: residual {r['residual_velocity']:.4g}, Recht-Ipson {expected:.4g} m/s")
        assert abs(r["residual_velocity"] - expected) <= 0.10 * expected


@pytest.mark.xfail(strict=True, raises=AssertionError, reason="the limit at dx = 0.5 mm lies more than 5 % below "
                   "the dx = 1 mm one, docs/validation.md#borvik-plate")
def test_limit_at_half_the_spacing_within_5_percent(search, tmp_path):
    """At dx = 0.5 mm, 5 % below the dx = 1 mm bracket does not perforate and 5 % above it does (two
    runs instead of a second search)."""
    below, above = 0.95 * search["bracket"][0], 1.05 * search["bracket"][1]
    with sw.open_pool("borvik-plate", str(tmp_path), workers=2, threads=1) as pool:
        runs = pool.run([(sw.run_name({"v_impact": v}), {"dx": 0.0005, "frames": 4, "v_impact": v})
                         for v in (below, above)])
    through = [r["results"]["perforated"] for r in runs]
    print(f"borvik-plate dx 0.5 mm: perforated at {below:.4g} m/s: {through[0]}; at {above:.4g} m/s: {through[1]}; "
          f"wall {[round(r['results']['wall_seconds'], 1) for r in runs]} s")
    assert through == [False, True]


NONLOCAL = {"nonlocal_radius": 0.002, "frames": 4}


def test_nonlocal_limit_converges_from_1_to_half_a_millimetre(tmp_path):
    """With R = 2 mm (2 dx at 1 mm, 4 dx at 0.5 mm) the limit found at dx = 1 mm, and at dx = 0.5 mm
    5 % below it the projectile is stopped and 5 % above it perforates: the two spacings' limits
    agree within 5 % (locally they are 11 % apart, the xfail above)."""
    with sw.open_pool("borvik-plate", str(tmp_path / "coarse"), workers=2, threads=1) as pool:
        doc = lm.find_limit(pool, "v_impact", 290.0, 340.0, "perforated", NONLOCAL, tol=0.02, fit_factors=(),
                            figures=False)
    assert doc["converged"] and doc["monotone"]
    below, above = 0.95 * doc["limit"], 1.05 * doc["limit"]
    with sw.open_pool("borvik-plate", str(tmp_path / "fine"), workers=2, threads=1) as pool:
        runs = pool.run([(sw.run_name({"v_impact": v}), {**NONLOCAL, "dx": 0.0005, "v_impact": v})
                         for v in (below, above)])
    through = [r["results"]["perforated"] for r in runs]
    print(f"borvik-plate R 2 mm: limit {doc['limit']:.5g} m/s in {doc['bracket']} at dx 1 mm ({len(doc['runs'])} runs, "
          f"{doc['wall_seconds']:.0f} s); dx 0.5 mm perforated at {below:.4g} m/s: {through[0]}, at {above:.4g} m/s: "
          f"{through[1]}; energy errors {[round(r['results']['energy_error'], 4) for r in runs]}, "
          f"wall {[round(r['results']['wall_seconds'], 1) for r in runs]} s")
    assert through == [False, True]

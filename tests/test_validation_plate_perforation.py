"""Slow validation of plate-perforation (``make validate``): at the default spacing the outcome is
monotone in the impact velocity about the plane-strain ballistic limit (stopped at 200 and 225 m/s,
through at 232, 245, 260, 280 and 300), the residual velocity grows with it, the Recht-Ipson fit
(p = 2) of the perforating runs gives a limit within 3 % of the bracket's middle, and the energy
balance holds to 1 %. Figures: docs/validation.md#plate-perforation."""
import numpy as np
import pytest

from sphimpact.cases import get_case

pytestmark = pytest.mark.validate

STOPPED = (200.0, 225.0)
THROUGH = (232.0, 245.0, 260.0, 280.0, 300.0)

_runs = {}


def perforation(tmp_path_factory, v):
    if v not in _runs:
        out = tmp_path_factory.mktemp("plate")
        r = get_case("plate-perforation").run({"v_impact": v, "frames": 4}, str(out))["results"]
        _runs[v] = r
        print(f"plate-perforation v_impact {v:g} m/s: perforated {r['perforated']}, residual velocity "
              f"{r['residual_velocity']:.1f} m/s, plug {r['plug_mass']:.3g} kg/m, end {r['end_time'] * 1e6:.0f} us, "
              f"energy error {r['energy_error']:.2e}, {r['wall_seconds']:.0f} s")
    return _runs[v]


def test_outcome_is_monotone_about_the_limit(tmp_path_factory):
    runs = {v: perforation(tmp_path_factory, v) for v in STOPPED + THROUGH}
    for v in STOPPED:
        r = runs[v]
        assert r["perforated"] is False and r["plug_mass"] == 0.0
        assert r["residual_velocity"] <= 0.0              # stopped: the run ended on it
        assert not r["time_step_collapsed"]
    vr = [runs[v]["residual_velocity"] for v in THROUGH]
    for v in THROUGH:
        r = runs[v]
        assert r["perforated"] is True and 0.0 < r["residual_velocity"] < v and r["plug_mass"] > 0.0
        assert not r["time_step_collapsed"]
    assert np.all(np.diff(vr) > 0)
    for r in runs.values():
        assert r["energy_error"] < 0.01


def test_recht_ipson_limit_agrees_with_the_bracket(tmp_path_factory):
    vi = np.array(THROUGH)
    vr = np.array([perforation(tmp_path_factory, v)["residual_velocity"] for v in THROUGH])
    slope, intercept = np.polyfit(vi ** 2, vr ** 2, 1)
    v_bl = np.sqrt(-intercept / slope)
    middle = 0.5 * (max(STOPPED) + min(THROUGH))
    print(f"Recht-Ipson: a = {np.sqrt(slope):.3f}, v_bl = {v_bl:.1f} m/s; bracket middle {middle:g} m/s")
    assert v_bl == pytest.approx(middle, rel=0.03)

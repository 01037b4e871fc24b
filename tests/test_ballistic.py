"""The Recht-Ipson law and its fit (sphimpact.ballistic)."""
import json

import numpy as np
import pytest

from sphimpact import ballistic


def test_law_is_zero_below_the_limit_and_tends_to_a_v_above():
    v = np.array([100.0, 200.0, 200.0001, 1e5])
    vr = ballistic.recht_ipson(v, a=0.8, p=2.0, v_bl=200.0)
    assert vr[0] == 0.0 and vr[1] == 0.0
    assert 0 < vr[2] < 1.0
    assert vr[3] == pytest.approx(0.8 * 1e5, rel=1e-5)


@pytest.mark.parametrize("a, p, v_bl", [(0.8, 2.0, 250.0), (0.6, 3.2, 180.0), (0.95, 1.4, 400.0)])
def test_fit_recovers_the_law_from_exact_points(a, p, v_bl):
    v_i = v_bl * np.array([1.02, 1.08, 1.2, 1.4, 1.7, 2.0])
    fit = ballistic.fit_recht_ipson(v_i, ballistic.recht_ipson(v_i, a, p, v_bl))
    assert fit["p_fitted"] and fit["points"] == 6 and not fit["p_at_bound"]
    assert fit["v_bl"] == pytest.approx(v_bl, rel=1e-4)
    assert fit["a"] == pytest.approx(a, rel=1e-3)
    assert fit["p"] == pytest.approx(p, rel=1e-2)
    assert fit["rms"] < 1e-3 * v_bl


def test_fit_with_noise_keeps_the_limit_within_a_percent():
    rng = np.random.default_rng(3)
    v_i = np.linspace(310.0, 600.0, 12)
    v_r = ballistic.recht_ipson(v_i, 0.85, 2.0, 300.0) * (1 + 0.01 * rng.standard_normal(len(v_i)))
    fit = ballistic.fit_recht_ipson(v_i, v_r)
    assert fit["v_bl"] == pytest.approx(300.0, rel=0.01)


def test_fit_ignores_stopped_runs_and_holds_p_with_two_points():
    v_i = np.array([150.0, 190.0, 260.0, 320.0])
    v_r = np.array([0.0, -3.0, *ballistic.recht_ipson([260.0, 320.0], 0.7, 2.0, 200.0)])
    fit = ballistic.fit_recht_ipson(v_i, v_r)
    assert fit["points"] == 2 and not fit["p_fitted"] and fit["p"] == 2.0
    assert fit["v_bl"] == pytest.approx(200.0, rel=1e-9)
    assert ballistic.fit_recht_ipson([300.0], [100.0]) is None
    assert ballistic.fit_recht_ipson([300.0, 200.0], [0.0, 0.0]) is None


def test_points_that_do_not_fall_towards_zero_put_p_at_its_bound():
    """A residual velocity that stays near the impact velocity (the striker of a cantilever that
    slides off whether or not the tip is cut) is not a perforation curve: flagged."""
    v_i = np.array([275.0, 280.0, 290.0, 300.0])
    fit = ballistic.fit_recht_ipson(v_i, 0.9 * v_i - 2.0)
    assert fit["p_at_bound"] is True
    json.dumps(fit)  # plain Python values, for limit.json

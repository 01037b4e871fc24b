"""Slow physical validation (``make validate``): the oscillating plate's period against thin-plate
theory at H/dx = 5, 10, 20 (the case's defaults: total-Lagrangian, quadratic-consistent gradient)."""
import pytest

from sphimpact import theory
from sphimpact.cases import get_case

pytestmark = pytest.mark.validate

_results = {}


def plate_ratio(h_over_dx, tmp_path_factory):
    if h_over_dx not in _results:
        out = tmp_path_factory.mktemp(f"plate{h_over_dx}")
        T = theory.plate_first_mode_period(2e6, 0.3975, 1000.0, 0.2, 0.02)
        # Enough time for two zero crossings of the tip even when the period is 30 % long; the
        # finest run is the costly one and is shortened to what its 6 % error needs.
        t_end = (1.25 if h_over_dx >= 20 else 2.2) * T
        over = {"dx": 0.02 / h_over_dx, "t_end": t_end, "frames": 2}
        s = get_case("oscillating-plate").run(over, str(out))["results"]
        _results[h_over_dx] = s
        print(f"H/dx = {h_over_dx}: period ratio {s['period_ratio']:.4f}, energy error {s['energy_error']:.2e}")
    return _results[h_over_dx]["period_ratio"]


def test_plate_period_within_5_percent_at_h_over_dx_10(tmp_path_factory):
    # The case's defaults: total-Lagrangian with the quadratic-consistent gradient (measured figures,
    # also of the other schemes: docs/validation.md#oscillating-plate).
    assert abs(plate_ratio(10, tmp_path_factory) - 1.0) < 0.05


def test_plate_period_converges_with_resolution(tmp_path_factory):
    e5 = abs(plate_ratio(5, tmp_path_factory) - 1.0)
    e20 = abs(plate_ratio(20, tmp_path_factory) - 1.0)
    assert e20 < e5
    assert e20 < 0.05

"""Slow validation of the fracture energy (``make validate``): a notched steel strip pulled apart by
its grips, principal_stress criterion with G_c softening, at two spacings. The work the softening
bonds took per unit area of the ligament they cut against G_c (docs/validation.md#tension-test)."""
import pytest

from strips import steel, stretched_strip

pytestmark = pytest.mark.validate

SIGMA_F, GC, H = 4e8, 1e3, 0.01
LIGAMENT = 0.6 * H  # the notches take H / 5 from each edge


def fracture_energy_per_area(dx):
    """Fracture work per ligament area (J/m^2) once the strip is in two pieces, and the largest
    energy error over the run relative to the work the grips fed in."""
    sim = stretched_strip(steel("principal_stress", failure_stress=SIGMA_F, fracture_energy=GC), dx=dx, notch=True)
    e0 = sim.energies()["total"]
    error, t = 0.0, 0.0
    while t < 4e-4:
        t += 1e-6
        sim.advance_to(t)
        e = sim.energies()
        error = max(error, abs(e["total"] - e0))
        if (sim.fragments()["particles"] > 1).sum() >= 2:
            return e["fracture_work"] / LIGAMENT, error / e["external_work"]
    raise AssertionError(f"dx = {dx}: the strip did not separate by {t} s")


@pytest.fixture(scope="module")
def measured():
    return {dx: fracture_energy_per_area(dx) for dx in (0.5e-3, 0.25e-3)}


def test_the_energy_balances_through_the_crack(measured):
    for dx, (_, error) in measured.items():
        assert error < 0.01, dx


def test_the_fracture_energy_does_not_shrink_with_the_spacing(measured):
    # Without an energy scale the softening work would fall with dx (one row of bonds, each breaking
    # at a strain); with G_c it must not.
    coarse, fine = measured[0.5e-3][0], measured[0.25e-3][0]
    assert fine >= 0.9 * coarse


@pytest.mark.xfail(strict=True, raises=AssertionError,
                   reason="dissipation per crack area is about 2.6-2.9 G_c, not G_c: docs/validation.md#tension-test")
def test_the_fracture_energy_per_area_is_g_c(measured):
    for dx, (per_area, _) in measured.items():
        assert per_area == pytest.approx(GC, rel=0.10), dx

"""Slow validation of borvik-oblique (``make validate``): at normal impact, the 3D run against the
axisymmetric borvik-plate (the same problem on the meridian) at dx = 2 and 1 mm; at 30 degrees, the
oblique perforation at 2 mm (residual velocity, exit direction, energy balance) and, a strict xfail,
at 1 mm (it goes unstable).
Figures: docs/validation.md#borvik-oblique."""
import pytest

from sphimpact.cases import get_case
from sphimpact import InstabilityError

pytestmark = pytest.mark.validate

SPACINGS = ("0.002", "0.001")
# A 60 mm span: the plug is sheared within a projectile diameter of the impact, and the 3D disc stays
# at 69 000 particles at dx = 1 mm (about 10 min a run on the 2 cores).
SPAN = "0.06"
NORMAL_SPEED = "400"   # above both spacings' limits at normal impact
OBLIQUE_SPEED = "450"  # above the 2 mm limit at 30 degrees


@pytest.fixture(autouse=True)
def passive_openmp(monkeypatch):
    monkeypatch.setenv("OMP_WAIT_POLICY", "passive")


def _run(name, over, out):
    s = get_case(name).run({"span": SPAN, "frames": "4", **over}, str(out))["results"]
    print(f"{name} {over}: perforated {s['perforated']}, residual {s['residual_velocity']:.4g} m/s, plug "
          f"{1e3 * s['plug_mass']:.4g} g, energy error {100 * s['energy_error']:.3g} %, {s['n_particles']} particles, "
          f"{s['wall_seconds']:.0f} s" + (f", exit angle {s['exit_angle']:.3g} deg" if "exit_angle" in s else ""))
    return s


@pytest.fixture(scope="module")
def normal(tmp_path_factory):
    out = tmp_path_factory.mktemp("normal")
    return {dx: (_run("borvik-oblique", {"dx": dx, "v_impact": NORMAL_SPEED, "obliquity": "0"}, out / f"3d-{dx}"),
                 _run("borvik-plate", {"dx": dx, "v_impact": NORMAL_SPEED}, out / f"axi-{dx}"))
            for dx in SPACINGS}


@pytest.mark.parametrize("dx", SPACINGS)
def test_at_normal_impact_the_3d_run_gives_the_axisymmetric_residual_velocity(normal, dx):
    solid, axi = normal[dx]
    assert solid["perforated"] and axi["perforated"]
    assert solid["residual_velocity"] == pytest.approx(axi["residual_velocity"], rel=0.10)
    assert solid["exit_angle"] < 0.01          # the flight stays on the normal
    assert solid["energy_error"] < 0.01


def test_at_normal_impact_the_plugs_come_closer_as_the_spacing_halves(normal):
    gap = {dx: abs(normal[dx][0]["plug_mass"] - normal[dx][1]["plug_mass"]) for dx in SPACINGS}
    assert gap["0.001"] < gap["0.002"]


def test_the_oblique_projectile_perforates_turned_towards_the_normal_at_2_mm(tmp_path):
    s = _run("borvik-oblique", {"dx": "0.002", "v_impact": OBLIQUE_SPEED, "obliquity": "30"}, tmp_path)
    assert s["perforated"] and 0.0 < s["residual_velocity"] < float(OBLIQUE_SPEED)
    assert 20.0 < s["exit_angle"] < 30.0       # the plate's reaction turns the flight towards its normal
    assert s["energy_error"] < 0.01


@pytest.mark.xfail(strict=True, raises=InstabilityError, reason="at dx = 1 mm the 30-degree run at 450 m/s goes "
                   "unstable at 30 us (a plate particle of a degenerate family at 30 km/s), "
                   "docs/validation.md#borvik-oblique")
def test_the_oblique_run_at_1_mm_gives_the_2_mm_residual_velocity(tmp_path):
    fine = _run("borvik-oblique", {"dx": "0.001", "v_impact": OBLIQUE_SPEED, "obliquity": "30"}, tmp_path / "1")
    coarse = _run("borvik-oblique", {"dx": "0.002", "v_impact": OBLIQUE_SPEED, "obliquity": "30"}, tmp_path / "2")
    assert fine["residual_velocity"] == pytest.approx(coarse["residual_velocity"], rel=0.10)

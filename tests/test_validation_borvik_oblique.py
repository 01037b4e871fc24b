"""Slow validation of borvik-oblique (``make validate``): at normal impact, the 3D run against the
axisymmetric borvik-plate (the same problem on the meridian) at dx = 2 and 1 mm; at 30 degrees, the
oblique perforation at 2 and 1 mm (residual velocity, exit direction, energy balance) and, a strict
xfail, the residual velocity's convergence between them.
Figures: docs/validation.md#borvik-oblique."""
import pytest

from sphimpact.cases import get_case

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


@pytest.fixture(scope="module")
def oblique(tmp_path_factory):
    out = tmp_path_factory.mktemp("oblique")
    return {dx: _run("borvik-oblique", {"dx": dx, "v_impact": OBLIQUE_SPEED, "obliquity": "30"}, out / dx)
            for dx in SPACINGS}


@pytest.mark.parametrize("dx", SPACINGS)
def test_the_oblique_projectile_perforates_turned_towards_the_normal(oblique, dx):
    s = oblique[dx]
    assert s["perforated"] and 0.0 < s["residual_velocity"] < float(OBLIQUE_SPEED)
    assert 20.0 < s["exit_angle"] < 30.0       # the plate's reaction turns the flight towards its normal
    assert s["energy_error"] < 0.01


@pytest.mark.xfail(strict=True, raises=AssertionError, reason="local fracture has no length scale: the residual "
                   "velocity grows as the spacing halves, as at normal impact, docs/validation.md#borvik-oblique")
def test_the_oblique_run_at_1_mm_gives_the_2_mm_residual_velocity(oblique):
    assert oblique["0.001"]["residual_velocity"] == pytest.approx(oblique["0.002"]["residual_velocity"], rel=0.10)

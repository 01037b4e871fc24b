"""The borvik-oblique case: its set-up (Børvik's projectile turned by the obliquity, its exact mass,
the clamped disc), refusals, and short coarse runs: at obliquity 0 the axisymmetric borvik-plate's
problem in 3D, and at 30 degrees the mirror symmetry about the plane of flight and the energy balance."""
import math

import numpy as np
import pytest

from sphimpact.cases import ParameterError, borvik_oblique as bo, get_case
from sphimpact.cases.common import borvik
from sphimpact.cases.common.base import Output

CASE = get_case("borvik-oblique")
# 6 particles through the thickness and a 40 mm span: a few seconds a run.
COARSE = {"dx": "0.002", "span": "0.04", "frames": "2", "series": "20"}


def derived(**over):
    return CASE.derive(CASE.resolve(over))


def test_the_projectile_is_borviks_turned_by_the_obliquity_above_the_plate():
    p = derived(obliquity="30")
    setup = bo.particles(p)
    plate, projectile = setup.bodies
    assert setup.dim == 3 and p["formulation"] == "total"
    # its mass exactly the cylinder's, 197 g at Børvik's dimensions
    assert (projectile.volumes.sum() * p["projectile_rho"]) == pytest.approx(borvik.projectile_mass(p), rel=1e-12)
    assert borvik.projectile_mass(p) == pytest.approx(0.197, rel=0.005)
    # flying along its axis at 30 degrees from the normal -y, towards +x
    d = setup.info["direction"]
    assert math.degrees(math.acos(-d[1])) == pytest.approx(30.0) and d[0] > 0 and d[2] == 0.0
    assert np.allclose(projectile.velocities, 300.0 * d)
    x = projectile.positions
    axis_offset = x - ((x - x.mean(axis=0)) @ d)[:, None] * d - x.mean(axis=0)
    assert np.linalg.norm(axis_offset, axis=1).max() < 0.01      # within D/2 of its axis along d
    # one contact distance above the plate's top row, which is at -dx/2
    assert x[:, 1].min() == pytest.approx(p["dx"] / 2)
    assert plate.positions[:, 1].max() == pytest.approx(-p["dx"] / 2)
    # the plate: a disc, clamped beyond the span, mirror-symmetric about z = 0 as the flight is
    r = np.hypot(plate.positions[:, 0], plate.positions[:, 2])
    assert np.array_equal(setup.info["clamp"], r > p["span"] / 2)
    assert r[setup.info["clamp"]].min() > 0.05 and r.max() < 0.05 + (bo.clamp_depth(p) + 1) * p["dx"]
    z = np.sort(plate.positions[:, 2])
    assert np.allclose(z, -z[::-1], rtol=0.0, atol=1e-12)


@pytest.mark.parametrize("over,match", [
    ({"obliquity": "70"}, "obliquity: must be"),
    ({"obliquity": "-5"}, "obliquity: must be"),
    ({"dx": "0.0007"}, "plate_thickness: must be a whole number"),
    ({"projectile_diameter": "0.003", "dx": "0.002"}, "projectile_diameter: must be at least 2 dx"),
    ({"projectile_diameter": "0.2"}, "projectile_diameter: must be below span"),
])
def test_bad_values_are_refused_naming_the_parameter(over, match):
    with pytest.raises(ParameterError, match=match):
        derived(**over)


def _short_run(case, over, tmp_path):
    p = case.derive(case.resolve({**COARSE, "t_end": "8e-6", **over}))
    setup = case.particles(p)
    sim = case.scheme(p, setup)
    out = Output(case.name, str(tmp_path))
    series = case.simulate(p, sim, setup, out)
    return p, setup, sim, series


def test_at_normal_impact_it_slows_the_projectile_as_the_axisymmetric_case(tmp_path):
    # The same problem on two discretisations: a 3D cubic lattice and the axisymmetric meridian.
    _, _, _, solid = _short_run(CASE, {"obliquity": "0", "v_impact": "400"}, tmp_path / "3d")
    _, _, _, axi = _short_run(get_case("borvik-plate"), {"v_impact": "400"}, tmp_path / "axi")
    drop_3d = 400.0 - solid["projectile_velocity"][-1]
    drop_axi = 400.0 - axi["projectile_velocity"][-1]
    assert drop_axi > 5.0                                  # the plate has pushed back by then
    assert drop_3d == pytest.approx(drop_axi, rel=0.1)


def test_an_oblique_run_keeps_the_mirror_symmetry_and_its_energy(tmp_path):
    p, setup, sim, series = _short_run(CASE, {"obliquity": "30"}, tmp_path)
    rows = setup.info["projectile"]
    momentum = (sim.inertia()[rows, None] * sim.get("velocity")[rows]).sum(axis=0)
    assert abs(momentum[2]) < 1e-9 * np.linalg.norm(momentum)       # nothing pushes it out of the plane
    assert series["projectile_velocity"][-1] < 299.0
    e = series["total_energy"]
    assert np.max(np.abs(e - e[0])) < 0.005 * series["kinetic_energy"][0]
    # The plate's reaction is along its normal while it is flat: v_y falls, v_x not, so the flight
    # turns away from the normal.
    exit = bo.exit_direction(sim, setup)
    assert exit["exit_angle"] > 30.0 and exit["deflection"] > 0.0
    assert exit["residual_speed"] == pytest.approx(np.linalg.norm(momentum) / sim.inertia()[rows].sum())

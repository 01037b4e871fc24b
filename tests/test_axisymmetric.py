"""The axisymmetric geometry (bodies of revolution about y, x = r): refusals, per-radian masses,
the hoop terms of the material update, momentum, threads, checkpoints. The elastic closed form:
test_sphere_breathing.py."""
import numpy as np
import pytest

import sphimpact as si
from sphimpact import lattice
from sphimpact.cases.common import axisymmetric
from sphimpact.materials import ElasticMaterial, J2Material

STEEL = ElasticMaterial(7850.0, 200e9, 0.3)


def sim_of(dx=0.001, **opts):
    return si.Simulation(dim=2, spacing=dx, geometry="axisymmetric", formulation="total", **opts)


@pytest.mark.parametrize("kwargs,match", [
    ({"dim": 3}, "geometry axisymmetric is 2D only"),
    ({"formulation": "updated"}, "geometry axisymmetric needs formulation total"),
    ({"gradient_order": 2}, "geometry axisymmetric needs gradient_order 1"),
    ({"plane": "stress"}, "geometry axisymmetric takes no plane option"),
    ({"geometry": "spherical"}, "geometry must be one of planar, axisymmetric, got 'spherical'"),
])
def test_refused_combinations_name_the_option(kwargs, match):
    opts = {"dim": 2, "spacing": 0.001, "geometry": "axisymmetric", "formulation": "total", **kwargs}
    with pytest.raises(ValueError, match=match) as e:
        si.Simulation(**opts)
    assert "\n" not in str(e.value)


def test_rings_must_lie_off_the_axis():
    sim = sim_of()
    with pytest.raises(ValueError, match=r"positions: an axisymmetric body needs r = x > 0 m .*particle 1 at x = 0"):
        sim.add_body("b", np.array([[0.001, 0.0], [0.0, 0.0]]), STEEL)


def test_masses_are_per_radian_and_default_to_rho_dx2_r():
    dx = 0.001
    pos = axisymmetric.cylinder(0.01, 0.0, 0.004, dx)
    sim = sim_of(dx)
    sim.add_body("b", pos, STEEL)
    assert sim.geometry == "axisymmetric"
    np.testing.assert_allclose(sim.get("mass"), 7850.0 * dx**2 * pos[:, 0], rtol=1e-14)
    # the whole cylinder, 2 pi per radian: exact for rings of a lattice from the axis
    assert sim.get("mass").sum() * axisymmetric.REVOLUTION == pytest.approx(7850.0 * np.pi * 0.01**2 * 0.004)


def test_radial_stretching_puts_the_hoop_rate_in_density_and_deviator():
    """v = (rate r, 0): D = diag(rate, 0, rate) with the hoop rate; planar strain would have D_zz = 0.
    After one short step the inner particles' density is rho exp(-2 rate dt) and S_zz = S_xx = 2 G
    rate dt / 3, S_yy = -4 G rate dt / 3 (plane strain: exp(-rate dt), S_zz < 0)."""
    dx, rate, dt = 0.001, 10.0, 1e-8
    pos = lattice.rectangle(0.02, 0.04, 0.0, 0.02, dx)
    vel = np.column_stack([rate * pos[:, 0], np.zeros(len(pos))])
    G = STEEL.shear_modulus
    inner = (np.abs(pos[:, 0] - 0.03) < 0.004) & (np.abs(pos[:, 1] - 0.01) < 0.004)
    for geometry, hoop in (("axisymmetric", rate), ("planar", 0.0)):
        sim = si.Simulation(dim=2, spacing=dx, geometry=geometry, formulation="total", fixed_dt=dt, av_alpha=0.0,
                            av_beta=0.0, hourglass_alpha=0.0)
        sim.add_body("b", pos, STEEL, velocities=vel)
        sim.step()
        tr = rate + hoop
        np.testing.assert_allclose(sim.get("density")[inner], 7850.0 * np.exp(-tr * dt), rtol=1e-9)
        S = sim.get("deviatoric_stress")[inner]
        np.testing.assert_allclose(S[:, 2], 2 * G * dt * (hoop - tr / 3), rtol=1e-3)
        np.testing.assert_allclose(S[:, 1], 2 * G * dt * (-tr / 3), rtol=1e-3)


def colliding(threads=None):
    """A steel cylinder onto a free plate, both bodies of revolution, in contact."""
    dx = 0.001
    sim = sim_of(dx, hourglass_alpha=0.1)
    plate = axisymmetric.cylinder(0.02, -0.004, 0.0, dx)
    rod = axisymmetric.cylinder(0.005, 0.0, 0.01, dx)
    sim.add_body("plate", plate, J2Material(7850.0, 200e9, 0.3, yield_stress=400e6))
    sim.add_body("rod", rod, STEEL, velocities=np.tile([0.0, -200.0], (len(rod), 1)))
    return sim


def test_contact_and_stress_conserve_momentum_along_the_axis():
    sim = colliding()
    p0 = sim.linear_momentum()[1]
    sim.run(6e-6)
    assert abs(sim.get("position")[:, 1].min()) > 0.004  # the plate moved: contact acted
    assert sim.linear_momentum()[1] == pytest.approx(p0, rel=1e-10)


def test_threads_give_the_same_bits():
    states = []
    for n in (1, 2):
        si.set_num_threads(n)
        sim = colliding()
        sim.run(3e-6)
        states.append((sim.get("position"), sim.get("deviatoric_stress"), sim.get("plastic_strain")))
    si.set_num_threads(si.get_max_threads())
    for a, b in zip(*states):
        assert np.array_equal(a, b)


def test_a_checkpoint_continues_bit_for_bit(tmp_path):
    a = colliding()
    a.run(2e-6)
    a.save_checkpoint(str(tmp_path / "c.h5"))
    b = si.Simulation.load_checkpoint(str(tmp_path / "c.h5"))
    assert b.geometry == "axisymmetric"
    for s in (a, b):
        s.run(4e-6)
    assert np.array_equal(a.get("position"), b.get("position"))
    assert np.array_equal(a.get("velocity"), b.get("velocity"))

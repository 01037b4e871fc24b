"""Failed material points inside the step (cpp/sphimpact/fracture/FailedPoints.h): a point whose bonds
are all broken, or whose sound speed runs past the material's erosion_sound_speed_ratio, or (total
Lagrangian) whose remaining family no longer carries its deformation, carries no stress, no longer
sets the time step, keeps its momentum in the balance and still meets the others in contact; in
both schemes, with the same bits on any thread count."""
import numpy as np
import pytest

import sphimpact as si
from sphimpact import fracture as fr
from strips import RHO, steel

DX = 0.001


def _block(formulation, ratio=0.0, velocity=(0.0, 0.0), **options):
    """A 20 x 10 spacing steel block with a failure criterion far from reach (nothing breaks by itself)."""
    sim = si.Simulation(dim=2, spacing=DX, formulation=formulation, **options)
    x = si.lattice.rectangle(0, 20 * DX, 0, 10 * DX, DX)
    v = np.tile(np.asarray(velocity, dtype=float), (len(x), 1))
    sim.add_body("block", x, steel("principal_stress", failure_stress=1e12, erosion_sound_speed_ratio=ratio),
                 velocities=v)
    return sim, x


def _centre(x):
    return int(np.argmin(np.linalg.norm(x - x.mean(axis=0), axis=1)))


def _isolate(sim, k):
    """Cut every bond of particle id k (the user's batch)."""
    bonds = sim.bonds()
    mine = (bonds["id_a"] == k) | (bonds["id_b"] == k)
    sim.set_pair_factors(bonds["id_a"][mine], bonds["id_b"][mine], np.zeros(int(mine.sum())))
    return int(mine.sum())


@pytest.mark.parametrize("formulation", ["total", "updated"])
def test_a_point_whose_bonds_are_all_cut_fails_and_carries_no_stress(formulation):
    sim, x = _block(formulation)
    k = _centre(x)
    # A compressed block: every point has a pressure until the cut one fails.
    v = np.zeros_like(x)
    v[:, 0] = -50.0 * (x[:, 0] - x[:, 0].mean())
    sim.set("velocity", v)
    sim.step(5)
    assert not sim.get("failed").any() and abs(sim.get("pressure")[k]) > 0.0
    assert _isolate(sim, k) > 0
    sim.step(5)
    failed = sim.get("failed")
    assert failed[k] == 1.0 and failed.sum() == 1.0
    assert sim.get("pressure")[k] == 0.0 and sim.get("sound_speed")[k] == 0.0
    assert np.all(sim.get("deviatoric_stress")[k] == 0.0)
    assert np.all(sim.get("pressure")[np.arange(len(x)) != k] != 0.0)


@pytest.mark.parametrize("formulation", ["total", "updated"])
def test_a_runaway_point_fails_its_bonds_cut_and_the_time_step_recovers(formulation):
    sim, x = _block(formulation, ratio=3.0)
    sim.step(1)
    dt0 = sim.stable_dt()
    k = _centre(x)
    # A wild state: a hundredth of the density, about six times the sound speed.
    density = sim.view("density", writable=True)
    density[np.nonzero(sim.storage_ids() == k)[0]] = 0.01 * RHO
    del density
    sim.step(1)
    assert sim.get("failed")[k] == 1.0 and sim.get("failed").sum() == 1.0
    bonds = sim.bonds()
    mine = (bonds["id_a"] == k) | (bonds["id_b"] == k)
    assert np.all(bonds["damage"][mine] == 1.0) and np.all(bonds["damage"][~mine] == 0.0)
    if formulation == "total":
        # Not the sixth its sound speed would set. (In UL the volume m / rho of the wild state gives its
        # neighbours a jolt in the one step before it fails, which then sets the step.)
        sim.step(1)
        assert sim.stable_dt() >= 0.9 * dt0


@pytest.mark.parametrize("mirrored", [False, True])
def test_a_point_whose_remaining_family_jumps_its_volume_fails_with_it(mirrored):
    # The neighbours on the left of the centre point run away (erosion) and lose all their bonds. At
    # rest, the centre's remaining right-hand family gives the same F: it stays. With the left side
    # folded through it (x - X_k -> -(x - X_k) / 2 along x) its F had det about 1/4, and the right-hand
    # family alone gives about 1: a factor 4, which the rates pass would have turned into a stress
    # no material reaches; it fails with the runaway points instead.
    sim, x = _block("total", ratio=3.0)
    k = _centre(x)
    left = (x[:, 0] < x[k, 0] - 0.5 * DX) & (np.linalg.norm(x - x[k], axis=1) < 3.0 * DX)
    sim.step(1)
    ids = sim.storage_ids()
    rows = np.isin(ids, np.nonzero(left)[0])
    if mirrored:
        position = sim.view("position", writable=True)
        position[rows, 0] = x[k, 0] - 0.5 * (position[rows, 0] - x[k, 0])
        del position
    density = sim.view("density", writable=True)
    density[rows] = 0.01 * RHO
    del density
    sim.step(1)
    failed = sim.get("failed") == 1.0
    assert np.all(failed[left])
    assert failed[k] == mirrored
    if not mirrored:
        assert np.array_equal(failed, left)  # an erosion in a body at rest fails no one else


def test_without_an_erosion_ratio_a_runaway_point_stays():
    sim, x = _block("updated", ratio=0.0)
    sim.step(1)
    k = _centre(x)
    density = sim.view("density", writable=True)
    density[np.nonzero(sim.storage_ids() == k)[0]] = 0.01 * RHO
    del density
    sim.step(2)
    assert not sim.get("failed").any()


def test_a_failed_point_flies_on_and_meets_the_others_in_contact():
    # The cut point of a block at rest is given a speed toward the block's edge: it crosses no
    # cohesion but is pushed back by the contact of its broken bonds; momentum exact, energy kept (a
    # small cfl: the leapfrog's error on a single stiff penalty impact grows as (omega dt)^2).
    sim, x = _block("total", cfl=0.1)
    k = _centre(x)
    _isolate(sim, k)
    sim.step(1)
    v = sim.get("velocity")
    v[k] = (20.0, 0.0)
    sim.set("velocity", v)
    p0 = sim.linear_momentum().copy()
    e0 = sim.energies()["total"]
    sim.advance_to(sim.time + 2e-6)
    assert sim.get("failed")[k] == 1.0
    assert np.abs(sim.linear_momentum() - p0).max() < 1e-12 * abs(p0[0])
    assert sim.get("velocity")[k, 0] < 20.0  # slowed by the contact
    others = np.arange(len(x)) != k
    assert sim.get("velocity")[others, 0].sum() > 0.0  # what it lost went to the block
    e = sim.energies()
    assert abs(e["total"] - e0) < 0.01 * (0.5 * sim.get("mass")[k] * 20.0 ** 2)
    assert sim.energies()["contact"] >= 0.0


def test_failed_points_are_bit_identical_on_one_and_two_threads():
    def run(threads):
        si.set_num_threads(threads)
        try:
            sim, x = _block("total", ratio=3.0, velocity=(0.0, 0.0))
            v = np.zeros_like(x)
            v[:, 1] = 30.0 * np.sin(np.pi * x[:, 0] / (20 * DX))
            sim.set("velocity", v)
            for k in (_centre(x), 5, 130):
                _isolate(sim, k)
            sim.advance_to(3e-6)
            return {f: sim.get(f) for f in ("position", "velocity", "deviatoric_stress", "failed")}
        finally:
            si.set_num_threads(si.get_max_threads())
    a, b = run(1), run(2)
    assert a["failed"].sum() == 3.0
    for f in a:
        assert np.array_equal(a[f], b[f]), f


@pytest.mark.parametrize("ratio", [0.5, 1.0, -1.0])
def test_an_erosion_ratio_outside_its_range_is_refused_in_one_line(ratio):
    with pytest.raises(ValueError, match=r"erosion_sound_speed_ratio must be 0 \(never\) or a finite value > 1"):
        fr.FailureCriterion("plastic_strain", failure_strain=0.1, erosion_sound_speed_ratio=ratio)

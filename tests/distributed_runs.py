"""Small runs for the tests of one run over several ranks (test_distributed.py):

    python tests/distributed_runs.py RUN OUT.npz                       # serial: the reference
    mpirun -n K python -m mpi4py tests/distributed_runs.py RUN OUT.npz --distribute
    ... RUN - --checkpoint STEPS CK.h5 [--distribute]              # stop at STEPS with a checkpoint
    ... RUN OUT.npz --resume CK.h5 [--distribute]                  # continue it, on any rank count

steps RUN (RUNS below) and saves, from rank 0, every particle field (rows by id), every array of
the solver's checkpoint state and the energies, as a serial run would hold them: the test compares
the two files array by array, bit for bit. OMP_NUM_THREADS sets the threads of each rank.
"""
from __future__ import annotations

import argparse
import os
import sys

import numpy as np

import sphimpact as si


def _plate():  # a jittered elastic square in random motion: every pair of the family active
    dx = 0.01
    sim = si.Simulation(dim=2, spacing=dx, formulation="total", hourglass_alpha=1.0)
    rng = np.random.default_rng(6)
    x = si.lattice.rectangle(0, 0.5, 0, 0.5, dx)
    x = x + 0.1 * dx * rng.uniform(-1, 1, x.shape)
    rubber = si.ElasticMaterial(density=1000.0, youngs_modulus=2e6, poisson_ratio=0.3975)
    sim.add_body("b", x, rubber, velocities=0.3 * rng.standard_normal(x.shape))
    return sim


def _strip():  # a plastic strip shaken until its hourglass springs slip (per-pair state across cuts)
    dx = 0.0025
    sim = si.Simulation(dim=2, spacing=dx, formulation="total", hourglass_alpha=0.1, plane="stress")
    x = si.lattice.rectangle(0, 0.5, 0, 0.05, dx)
    rng = np.random.default_rng(7)
    v = np.zeros_like(x)
    v[:, 1] = 20.0 * np.sin(x[:, 0] * 30.0) + 2.0 * rng.standard_normal(len(x))
    mat = si.J2Material(density=2700.0, youngs_modulus=70e9, poisson_ratio=0.33, yield_stress=35e6)
    sim.add_body("s", x, mat, velocities=v)
    return sim


def _parkes():  # the default Parkes cantilever (J2, plane stress, clamp, lumped striker), set up by the case
    from sphimpact.cases import get_case
    from sphimpact.cases.common import cantilever
    p = cantilever.resolve_defaults({q.name: q.default for q in get_case("parkes").parameters})
    sim, _ = cantilever.build(p)
    return sim


def _block3d():  # a small 3D elastic block (Morton order)
    dx = 0.002
    sim = si.Simulation(dim=3, spacing=dx, formulation="total", hourglass_alpha=1.0)
    x = si.lattice.box(0, 0.024, 0, 0.024, 0, 0.02, dx)
    v = np.zeros_like(x)
    v[:, 2] = np.sin(x[:, 0] / 0.024 * np.pi)
    sim.add_body("b", x, si.ElasticMaterial(density=7850.0, youngs_modulus=210e9, poisson_ratio=0.3), velocities=v)
    return sim


def _cylinder():  # a plastic body of revolution (axisymmetric) squeezed radially: hoop terms on every rank
    dx = 0.0005
    sim = si.Simulation(dim=2, spacing=dx, formulation="total", geometry="axisymmetric", hourglass_alpha=0.1)
    x = si.lattice.rectangle(0.0, 0.01, 0.0, 0.02, dx)  # cell centres: r from dx / 2
    v = np.zeros_like(x)
    v[:, 0] = -30.0 * x[:, 0] / 0.01
    v[:, 1] = 5.0 * np.sin(x[:, 1] / 0.02 * np.pi)
    copper = si.J2Material(8960.0, 124e9, 0.34, yield_stress=9e7, hardening_modulus=3e8)
    sim.add_body("c", x, copper, velocities=v)
    return sim


def _graded():  # a graded plate (fine band, coarse ends): each particle's own h, dt the minimum over ranks
    x, vol, dx = si.lattice.graded(0.0, 0.1, 0.0, 0.02, 0.001, 0.004, (0.04, 0.06))
    sim = si.Simulation(dim=2, spacing=float(dx.min()), formulation="total", hourglass_alpha=0.1)
    v = np.zeros_like(x)
    v[:, 1] = 3.0 * np.sin(x[:, 0] / 0.1 * np.pi)
    steel = si.ElasticMaterial(density=7850.0, youngs_modulus=210e9, poisson_ratio=0.3)
    sim.add_body("g", x, steel, volumes=vol, velocities=v, spacing=dx)
    return sim


def _crack(nonlocal_radius=0.0):  # a strip with three notches pulled apart until it falls in pieces: bonds
    # soften and break across the rank cuts, families degenerate, debris and fragments meet in self-contact
    from sphimpact import fracture as fr
    dx, L, H = 0.5e-3, 0.02, 0.01
    crit = fr.FailureCriterion("principal_stress", failure_stress=3e8, fracture_energy=2e2,
                               nonlocal_radius=nonlocal_radius)
    steel = si.ElasticMaterial(density=7850.0, youngs_modulus=200e9, poisson_ratio=0.3, failure=crit)
    sim = si.Simulation(dim=2, spacing=dx, formulation="total", plane="strain")
    x = si.lattice.rectangle(0, L, 0, H, dx)
    keep = np.ones(len(x), dtype=bool)
    for k, at in enumerate((L / 3, L / 2, 2 * L / 3)):  # from below, above, below
        side = x[:, 1] < H / 4 if k % 2 == 0 else x[:, 1] > 3 * H / 4
        keep &= ~((np.abs(x[:, 0] - at) < 1.01 * dx) & side)
    x = x[keep]
    v = np.zeros_like(x)
    v[:, 0] = 3000.0 * (x[:, 0] - L / 2)
    sim.add_body("strip", x, steel, velocities=v)
    return sim


def _plate_ul():  # the jittered square, updated-Lagrangian (artificial stress, XSPH): lists rebuilt,
    # particles re-sorted and the ranges cut again as they move
    dx = 0.01
    sim = si.Simulation(dim=2, spacing=dx, formulation="updated", as_epsilon=0.3, xsph=True, xsph_epsilon=0.5)
    rng = np.random.default_rng(8)
    x = si.lattice.rectangle(0, 0.5, 0, 0.5, dx)
    x = x + 0.1 * dx * rng.uniform(-1, 1, x.shape)
    rubber = si.ElasticMaterial(density=1000.0, youngs_modulus=2e6, poisson_ratio=0.3975)
    v = 2.0 * rng.standard_normal(x.shape)
    v[:, 0] += 3.0 * np.sin(x[:, 1] / 0.5 * np.pi)  # a shear flow: the neighbourhoods change
    sim.add_body("b", x, rubber, velocities=v)
    return sim


def _blocks(formulation="updated", friction=0.0):  # two plastic blocks, one striking the other off-centre:
    # contact between bodies (with friction: its force carried from step to step, per particle)
    dx = 0.002
    sim = si.Simulation(dim=2, spacing=dx, formulation=formulation, plane="strain", viscosity_switch="balsara",
                        contact_friction_static=friction, contact_friction_kinetic=0.5 * friction)
    alu = si.J2Material(density=2700.0, youngs_modulus=70e9, poisson_ratio=0.33, yield_stress=1e8)
    a = si.lattice.rectangle(0, 0.04, 0, 0.02, dx)
    b = si.lattice.rectangle(0.01, 0.03, 0.0205, 0.0305, dx)
    sim.add_body("target", a, alu)
    v = np.zeros_like(b)
    v[:, 0] = 100.0 if friction > 0.0 else 0.0  # sliding along the face
    v[:, 1] = -300.0
    sim.add_body("striker", b, alu, velocities=v)
    return sim


# name: (set-up, steps)
RUNS = {"plate": (_plate, 150), "strip": (_strip, 150), "parkes": (_parkes, 200), "block3d": (_block3d, 40),
        "cylinder": (_cylinder, 150), "graded": (_graded, 150), "crack": (_crack, 300),
        "crack-nonlocal": (lambda: _crack(nonlocal_radius=1.25e-3), 300),  # within the family's 1.3e-3 m
        "plate-ul": (_plate_ul, 200), "blocks-ul": (_blocks, 300),
        "blocks-ul-friction": (lambda: _blocks(friction=0.3), 300),
        "blocks-friction": (lambda: _blocks("total", friction=0.3), 300)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("run", choices=sorted(RUNS))
    ap.add_argument("out")
    ap.add_argument("--distribute", action="store_true", help="spread the run over mpi4py's COMM_WORLD")
    ap.add_argument("--steps", type=int, default=None)
    ap.add_argument("--checkpoint", nargs=2, metavar=("STEPS", "PATH"), default=None,
                    help="stop after STEPS steps, writing the checkpoint PATH (rank 0's, on ranks)")
    ap.add_argument("--resume", metavar="PATH", default=None,
                    help="continue from the checkpoint PATH (written on any rank count) to the run's steps")
    args = ap.parse_args(argv)
    make, steps = RUNS[args.run]
    sim = make()
    if args.distribute:
        from mpi4py import MPI
        sim.distribute(MPI.COMM_WORLD)
    if args.resume:
        sim.restore_checkpoint(args.resume)
    if args.checkpoint:
        sim.step(int(args.checkpoint[0]) - sim.step_count)
        sim.save_checkpoint(args.checkpoint[1])  # collective on ranks
        if sim.rank == 0:
            print(f"{args.run}: checkpoint at step {sim.step_count}, ranks {sim._core.ranks}", flush=True)
        return 0
    sim.step((args.steps or steps) - sim.step_count)
    energies = sim.energies()  # collective on ranks
    sim._core.gather_for_checkpoint()  # rank 0's state complete, as a checkpoint gathers it
    if sim.rank != 0:
        return 0
    arrays = {f"field/{f}": np.asarray(sim.get(f)) for f in sim._core.field_names}
    for key, value in sim._core.save_state().items():
        arrays[f"state/{key}"] = np.frombuffer(value, dtype=np.uint8) if isinstance(value, bytes) else np.asarray(value)
    for key, value in energies.items():
        arrays[f"energy/{key}"] = np.asarray(value)
    if sim.fracturing:  # the bonds and the fragments, as a serial run labels them
        for key, value in sim.bonds().items():
            arrays[f"bonds/{key}"] = np.asarray(value)
        arrays["fragments/label"] = np.asarray(sim.fragments()["label"])
    np.savez(args.out, **arrays)
    # (exchanged: the ghosts' fields were received, which only a run cut over its ranks does)
    print(f"{args.run}: {sim.n_particles} particles, {sim.step_count} steps, ranks {sim._core.ranks}, "
          f"threads {os.environ.get('OMP_NUM_THREADS', '?')}, exchanged {sim._core.timings()['exchange'] > 0.0}",
          flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

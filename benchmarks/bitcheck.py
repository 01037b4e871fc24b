"""Bit-identity check for performance work: a change that only reorganises the computation must
leave every particle state bit for bit as it was, on 1, 2 and 3 threads.

    python benchmarks/bitcheck.py dump before.npz     # with the module before the change
    python benchmarks/bitcheck.py dump after.npz      # with the module after it
    python benchmarks/bitcheck.py compare before.npz after.npz

(The module before: `make install` at the old commit, or a copy of its python/sphimpact with the
built _core put first on sys.path under `python -S`, since the editable install's import hook
outranks PYTHONPATH.)

`dump` steps a set of runs that between them take every path of the solver's passes (two-sweep,
blocked with rings, blocked with the per-pair array, scalar and vector reference records, the
row-order copy of lower entries, orders 1 and 2, yielding hourglass springs, broken and weakened
pairs, 2D and 3D, UL and TL) and saves their final states. `compare` reports the arrays that
differ between two dumps and the runs whose states differ between thread counts; exit status 1 if
any do. A few minutes in all.
"""
from __future__ import annotations

import argparse
import collections
import os
import sys

import numpy as np

import sphimpact as si

sys.path.insert(0, os.path.dirname(__file__))
from workloads import WORKLOADS  # noqa: E402


def _strip():  # long plastic strip (sweep order, rings, scalar records), shaken until springs slip
    sim = si.Simulation(dim=2, spacing=0.0025, formulation="total", hourglass_alpha=0.1, plane="stress")
    x = si.lattice.rectangle(0, 2.0, 0, 0.1, 0.0025)
    rng = np.random.default_rng(7)
    v = np.zeros_like(x)
    v[:, 1] = 20.0 * np.sin(x[:, 0] * 30.0) + 2.0 * rng.standard_normal(len(x))
    mat = si.J2Material(density=2700.0, youngs_modulus=70e9, poisson_ratio=0.33, yield_stress=35e6)
    sim.add_body("s", x, mat, velocities=v)
    return sim


def _rubber(order: int):  # jittered square, random velocities
    sim = si.Simulation(dim=2, spacing=0.01, formulation="total", hourglass_alpha=1.0, gradient_order=order)
    rng = np.random.default_rng(6)
    x = si.lattice.rectangle(0, 1.0, 0, 1.0, 0.01)
    x = x + 0.1 * 0.01 * rng.uniform(-1, 1, x.shape)
    rubber = si.ElasticMaterial(density=1000.0, youngs_modulus=2e6, poisson_ratio=0.3975)
    sim.add_body("b", x, rubber, velocities=0.3 * rng.standard_normal(x.shape))
    return sim


def _block3d(order: int):  # compact 3D block (Morton order, per-pair array, lower-entry copy)
    sim = si.Simulation(dim=3, spacing=0.002, formulation="total", gradient_order=order, hourglass_alpha=1.0)
    x = si.lattice.box(0, 0.04, 0, 0.04, 0, 0.03, 0.002)
    v = np.zeros_like(x)
    v[:, 2] = np.sin(x[:, 0] / 0.04 * np.pi)
    sim.add_body("b", x, si.ElasticMaterial(density=7850.0, youngs_modulus=210e9, poisson_ratio=0.3), velocities=v)
    return sim


def _cut(make, x0: float, reach: float):
    """The run of make() with every pair across the line x = x0 broken (f = 0) and, just beside it,
    weakened (f = 0.5): rows with and without broken pairs in one body (ids are the add order)."""
    def run():
        sim = make()
        x = np.asarray(sim.get("position"))[np.argsort(sim.get("id"))]
        left = np.flatnonzero((x[:, 0] < x0) & (x[:, 0] > x0 - reach))
        right = np.flatnonzero((x[:, 0] >= x0) & (x[:, 0] < x0 + reach))
        for a in left:
            near = right[np.linalg.norm(x[right] - x[a], axis=1) < reach]
            for b in near:
                sim.set_pair_factor(int(a), int(b), 0.0 if x[b, 0] - x[a, 0] > 0.25 * reach else 0.5)
        return sim
    return run


def _notched_strip(formulation: str, criterion: str = "principal_stress"):
    """A small notched strip pulled apart by its grips past the onset of its crack: bonds soften,
    break, degenerate families fall away and the crack faces meet in self-contact."""
    from sphimpact import fracture as fr
    dx, L, H = 0.5e-3, 0.02, 0.005
    if criterion == "principal_stress":
        crit = fr.FailureCriterion("principal_stress", failure_stress=3e8, fracture_energy=2e2)
    else:
        crit = fr.FailureCriterion("plastic_strain", failure_strain=0.02)
    steel = si.J2Material(7850.0, 200e9, 0.3, yield_stress=2.5e8, failure=crit) if criterion != "principal_stress" \
        else si.ElasticMaterial(density=7850.0, youngs_modulus=200e9, poisson_ratio=0.3, failure=crit)
    sim = si.Simulation(dim=2, spacing=dx, formulation=formulation, plane="strain")
    x = si.lattice.rectangle(0, L, 0, H, dx)
    x = x[~((np.abs(x[:, 0] - L / 2) < 1.01 * dx) & (x[:, 1] < H / 4))]
    v = np.zeros_like(x)
    v[:, 0] = 400.0 * (x[:, 0] - L / 2)
    kinds = np.where((x[:, 0] < 2 * dx) | (x[:, 0] > L - 2 * dx), 2, 0)
    sim.add_body("strip", x, steel, velocities=v, kinds=kinds)
    return sim


def _rod_on_anvil(geometry: str):
    """A plastic rod striking an elastic anvil body: contact between bodies; axisymmetric or plane."""
    dx = 0.5e-3
    rod = si.lattice.rectangle(0.0, 0.003, 0.0005, 0.0105, dx)
    anvil = si.lattice.rectangle(0.0, 0.008, -0.003, 0.0, dx)
    copper = si.J2Material(8960.0, 124e9, 0.34, yield_stress=9e7, hardening_modulus=3e8)
    steel = si.ElasticMaterial(density=7850.0, youngs_modulus=210e9, poisson_ratio=0.3)
    sim = si.Simulation(dim=2, spacing=dx, formulation="total", plane="strain", geometry=geometry)
    sim.add_body("rod", rod, copper, velocities=np.tile([0.0, -150.0], (len(rod), 1)))
    sim.add_body("anvil", anvil, steel, kinds=np.where(anvil[:, 1] < -0.0025, "fixed", "free"))
    return sim


# name: (set-up, steps, fields)
RUNS = {
    "plate-10": (lambda: WORKLOADS["plate-10"]()[0], 200, ("position", "velocity", "internal_energy")),
    "plate-40": (lambda: WORKLOADS["plate-40"]()[0], 40, ("position", "velocity", "internal_energy")),
    "plate-100": (lambda: WORKLOADS["plate-100"]()[0], 8, ("position", "velocity", "internal_energy")),
    "parkes": (lambda: WORKLOADS["parkes"]()[0], 200, ("position", "velocity", "internal_energy", "plastic_strain")),
    "pysph-plate-tl": (lambda: WORKLOADS["pysph-plate-tl"]()[0], 100, ("position", "velocity", "internal_energy")),
    "pysph-plate-ul": (lambda: WORKLOADS["pysph-plate-ul"]()[0], 100, ("position", "velocity", "internal_energy")),
    "strip": (_strip, 60, ("position", "velocity", "internal_energy", "plastic_strain")),
    "rubber-1": (lambda: _rubber(1), 30, ("position", "velocity", "internal_energy", "viscous_heat")),
    "rubber-2": (lambda: _rubber(2), 30, ("position", "velocity", "internal_energy", "viscous_heat")),
    "block3d-1": (lambda: _block3d(1), 15, ("position", "velocity", "internal_energy")),
    "block3d-2": (lambda: _block3d(2), 15, ("position", "velocity", "internal_energy")),
    # Broken and weakened pairs: the passes' variants that read f_ij.
    "strip-cut": (_cut(_strip, 1.0, 2.6 * 0.0025), 60, ("position", "velocity", "internal_energy", "plastic_strain")),
    "rubber-2-cut": (_cut(lambda: _rubber(2), 0.5, 2.6 * 0.01), 30, ("position", "velocity", "internal_energy")),
    "block3d-1-cut": (_cut(lambda: _block3d(1), 0.02, 2.6 * 0.002), 15, ("position", "velocity", "internal_energy")),
    # Fracture evolving (TL and UL), contact between bodies, axisymmetric.
    "crack-tl": (lambda: _notched_strip("total"), 300, ("position", "velocity", "internal_energy", "damage")),
    "crack-ul": (lambda: _notched_strip("updated"), 300, ("position", "velocity", "internal_energy", "damage")),
    "ductile-tl": (lambda: _notched_strip("total", "plastic_strain"), 300,
                   ("position", "velocity", "internal_energy", "plastic_strain", "damage")),
    "rod-plane": (lambda: _rod_on_anvil("planar"), 200, ("position", "velocity", "internal_energy", "plastic_strain")),
    "rod-axisymmetric": (lambda: _rod_on_anvil("axisymmetric"), 200,
                         ("position", "velocity", "internal_energy", "plastic_strain")),
}


def dump(out: str, threads=(1, 2, 3)) -> None:
    states = {}
    initial = si.get_max_threads()
    try:
        for name, (make, steps, fields) in RUNS.items():
            for th in threads:
                si.set_num_threads(th)
                sim = make()
                sim.step(steps)
                for f in fields:
                    states[f"{name}/{th}/{f}"] = np.asarray(sim.get(f))
            print(f"{name}: {sim.n_particles} particles, {steps} steps", flush=True)
    finally:
        si.set_num_threads(initial)
    np.savez(out, **states)


def compare(a_path: str, b_path: str) -> int:
    a, b = np.load(a_path), np.load(b_path)
    differ = sorted(set(a.files) ^ set(b.files)) + [k for k in a.files if k in b.files and not np.array_equal(a[k], b[k])]
    groups = collections.defaultdict(list)
    for k in b.files:
        name, _, field = k.split("/")
        groups[(name, field)].append(k)
    threads = [f"{n}/{f}" for (n, f), ks in groups.items() if any(not np.array_equal(b[ks[0]], b[k]) for k in ks[1:])]
    print("identical" if not differ else f"{len(differ)} arrays differ: {differ[:10]}", f"({len(a.files)} arrays)")
    print("bit-identical across thread counts" if not threads else f"thread counts differ: {threads[:10]}")
    return 1 if differ or threads else 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="command", required=True)
    d = sub.add_parser("dump", help="step every run on 1, 2 and 3 threads and save the states")
    d.add_argument("out")
    c = sub.add_parser("compare", help="compare two dumps")
    c.add_argument("a")
    c.add_argument("b")
    args = ap.parse_args(argv)
    if args.command == "dump":
        dump(args.out)
        return 0
    return compare(args.a, args.b)


if __name__ == "__main__":
    sys.exit(main())

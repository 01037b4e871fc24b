"""One run over several MPI ranks (sphimpact.distributed, the core's distributed/): each rank owns a
contiguous range of the global storage order and receives its ghosts from their owners; the
results must be a serial run's bit for bit. The runs (tests/distributed_runs.py) are started by
`mpirun --oversubscribe --bind-to none -n K python -m mpi4py ...` (ranks x threads: 1x1, 1x2, 2x1,
3x1), each compared array by array with the same run stepped serially, without MPI.

Skipped, with the reason, where mpirun, mpi4py or the core's MPI build is missing (marker `mpi`).
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

from sphimpact import _core

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "distributed_runs.py")
MPIRUN = shutil.which("mpirun")


def _mpi4py_missing() -> bool:
    try:
        import mpi4py  # noqa: F401
    except ImportError:
        return True
    return False


_reason = ("mpirun not found (Debian: apt-get install openmpi-bin libopenmpi-dev)" if MPIRUN is None
           else "this build of sphimpact has no MPI (rebuild with libopenmpi-dev installed)" if not _core.has_mpi
           else "mpi4py is not installed (pip install mpi4py)" if _mpi4py_missing() else None)
pytestmark = [pytest.mark.mpi, pytest.mark.skipif(_reason is not None, reason=_reason or "")]

# Open MPI as root on loopback in a container: allowed as root, shared memory without the
# single-copy mechanism containers lack, TCP kept to lo; a waiting rank yields its core (more
# ranks than cores here: spinning ones would take the time of those computing).
MPI_ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1", "OMPI_MCA_btl": "self,vader",
           "OMPI_MCA_oob_tcp_if_include": "lo", "OMPI_MCA_btl_vader_single_copy_mechanism": "none",
           "OMPI_MCA_mpi_yield_when_idle": "1",
           "OMP_WAIT_POLICY": "passive", "OPENBLAS_NUM_THREADS": "1"}


def _env(threads: int) -> dict:
    env = {k: v for k, v in os.environ.items() if not k.startswith(("OMPI_", "PMIX_", "PMI_"))}
    env.update(MPI_ENV, OMP_NUM_THREADS=str(threads))
    return env


def mpirun(ranks: int, threads: int, args: list[str], cwd=None) -> subprocess.CompletedProcess:
    cmd = ["timeout", "300", MPIRUN, "--oversubscribe", "--bind-to", "none", "-n", str(ranks), *args]
    return subprocess.run(cmd, env=_env(threads), capture_output=True, text=True, cwd=cwd)


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    """The serial reference of each run (no MPI at all), made once."""
    cache = {}

    def get(run: str) -> str:
        if run not in cache:
            out = str(tmp_path_factory.mktemp("serial") / f"{run}.npz")
            env = {k: v for k, v in _env(1).items() if not k.startswith("OMPI_")}
            done = subprocess.run([sys.executable, SCRIPT, run, out], env=env, capture_output=True, text=True)
            assert done.returncode == 0, done.stderr
            cache[run] = out
        return cache[run]
    return get


def differing(a_path: str, b_path: str) -> list[str]:
    a, b = np.load(a_path), np.load(b_path)
    # A serial elastic run takes the fused step (ring mode); ranks take the separate passes, whose
    # bits are the same (tested in test_solver.py): only the count of fused steps says which.
    skip = {"state/tl/fused_steps"}
    keys = (set(a.files) | set(b.files)) - skip
    return sorted(k for k in keys if k not in a.files or k not in b.files or not np.array_equal(a[k], b[k]))


CONFIGS = [(1, 1), (1, 2), (2, 1), (3, 1)]


@pytest.mark.parametrize("run", ["plate", "parkes"])
@pytest.mark.parametrize("ranks,threads", CONFIGS, ids=[f"{r}x{t}" for r, t in CONFIGS])
def test_every_array_equals_the_serial_run(run, ranks, threads, serial, tmp_path):
    out = str(tmp_path / f"{run}-{ranks}x{threads}.npz")
    done = mpirun(ranks, threads, [sys.executable, "-m", "mpi4py", SCRIPT, run, out, "--distribute"])
    assert done.returncode == 0, done.stdout + done.stderr
    assert f"ranks {ranks}" in done.stdout
    assert differing(serial(run), out) == []


@pytest.mark.parametrize("run", ["strip", "block3d", "cylinder", "graded"])
def test_yielding_springs_3d_axisymmetric_and_graded_on_three_ranks_equal_the_serial_run(run, serial, tmp_path):
    """The plastic strip's hourglass springs slip (per-pair state written by both ranks of a pair
    across a cut); the 3D block's Morton order puts many ghosts on each rank; a body of revolution
    (hoop terms) and a graded body (each particle's own h, dt the minimum over ranks)."""
    out = str(tmp_path / f"{run}.npz")
    done = mpirun(3, 1, [sys.executable, "-m", "mpi4py", SCRIPT, run, out, "--distribute"])
    assert done.returncode == 0, done.stdout + done.stderr
    assert differing(serial(run), out) == []
    if run == "strip":  # the springs did slip: the per-pair state is not all zero
        assert np.any(np.load(out)["state/tl/pairs/state/hourglass_slip"] != 0.0)


def rank_cuts(run, ranks: int, block: int = 64) -> np.ndarray:
    """Partition.h's cost_cuts from a saved run: the storage order cut on blocks of 64 particles where
    the running cost (1 + the particle's bond count) is nearest to equal shares."""
    order = np.asarray(run["state/particles/id"])  # id by storage index
    index = np.empty(order.size, dtype=np.int64)
    index[order] = np.arange(order.size)
    ends = np.concatenate([index[run["bonds/id_a"]], index[run["bonds/id_b"]]])
    cost = 1.0 + np.bincount(ends, minlength=order.size)
    blocks = -(-order.size // block)
    prefix = np.concatenate([[0.0], np.cumsum([cost[b * block:(b + 1) * block].sum() for b in range(blocks)])])
    cut = [0]
    for r in range(1, ranks):
        target = prefix[blocks] * r / ranks
        k = cut[-1] + 1
        while k < blocks and prefix[k] < target:
            k += 1
        if k > cut[-1] + 1 and target - prefix[k - 1] < prefix[k] - target:
            k -= 1
        cut.append(min(k, blocks - (ranks - r)))
    cut.append(blocks)
    return np.minimum(order.size, np.asarray(cut) * block)


FRACTURE_CONFIGS = CONFIGS + [(2, 2)]


@pytest.mark.parametrize("ranks,threads", FRACTURE_CONFIGS, ids=[f"{r}x{t}" for r, t in FRACTURE_CONFIGS])
def test_a_strip_falling_in_pieces_across_the_cuts_equals_the_serial_run(ranks, threads, serial, tmp_path):
    """A notched strip pulled apart (tests/distributed_runs.py `crack`): bonds soften and break across
    every rank cut, each such pair decided by its owning rank and shipped to the other; families
    degenerate, points fail, and the strip falls in three pieces and debris meeting in self-contact.
    Every field, every pair's state (damage, onset, work, break length, f), the energies (fracture
    work by blocks), the bonds and the fragment labels equal the serial run's bit for bit. (Seen to
    fail with the shipping of pair changes switched off.)"""
    out = str(tmp_path / f"crack-{ranks}x{threads}.npz")
    done = mpirun(ranks, threads, [sys.executable, "-m", "mpi4py", SCRIPT, "crack", out, "--distribute"])
    assert done.returncode == 0, done.stdout + done.stderr
    assert f"ranks {ranks}" in done.stdout
    assert differing(serial("crack"), out) == []
    run = np.load(out)
    label, damage = run["fragments/label"], run["bonds/damage"]
    assert np.sum(np.bincount(label) > 50) == 3 and label.max() > 10  # three pieces and debris
    if ranks > 1:  # the cuts lie in the damage: broken and softening pairs across each
        cuts = rank_cuts(run, ranks)
        order = np.asarray(run["state/particles/id"])
        index = np.empty(order.size, dtype=np.int64)
        index[order] = np.arange(order.size)
        a = np.searchsorted(cuts, index[run["bonds/id_a"]], side="right")
        b = np.searchsorted(cuts, index[run["bonds/id_b"]], side="right")
        for cut in range(1, ranks):
            across = (np.minimum(a, b) == cut) & (np.maximum(a, b) == cut + 1)
            assert np.sum(across & (damage >= 1.0)) > 10
        assert np.sum((a != b) & (damage > 0.0) & (damage < 1.0)) > 0


@pytest.mark.parametrize("ranks", [2, 3])
def test_a_nonlocal_average_within_the_family_equals_the_serial_run(ranks, serial, tmp_path):
    """The strip with a nonlocal_radius inside the bond family's reach: each rank averages its own
    particles' rows (its own and its ghosts' states) and receives the ghosts' averages."""
    out = str(tmp_path / f"crack-nonlocal-{ranks}.npz")
    done = mpirun(ranks, 1, [sys.executable, "-m", "mpi4py", SCRIPT, "crack-nonlocal", out, "--distribute"])
    assert done.returncode == 0, done.stdout + done.stderr
    assert differing(serial("crack-nonlocal"), out) == []
    assert not np.array_equal(np.load(serial("crack"))["bonds/damage"], np.load(out)["bonds/damage"])  # it averaged


def _datasets(path: str) -> dict:
    import h5py
    out = {}
    with h5py.File(path) as f:
        f.visititems(lambda name, obj: out.__setitem__(name, obj[()]) if isinstance(obj, h5py.Dataset) else None)
    return out


@pytest.mark.parametrize("case,ranks,t_end", [("parkes", 2, 2e-4), ("parkes-severance", 2, 1e-4),
                                              ("parkes-severance", 3, 1e-4)])
def test_mpirun_sphimpact_run_writes_the_serial_runs_results(case, ranks, t_end, tmp_path):
    """`mpirun -n 2 python -m sphimpact run parkes`: rank 0 writes results.h5 with every frame and
    series of the serial run's, bit for bit, and the same result figures; progress from rank 0 only.
    parkes-severance: the striker body in contact with the beam (on 3 ranks the striker and the tip
    it strikes are on different ranks: the contact candidates' halo), Johnson-Cook failure with
    cohesive softening, the fragments and the severance figures."""
    args = ["run", case, "--set", "dx=0.002", "--set", f"t_end={t_end:g}", "--set", "series=20"]
    serial = subprocess.run([sys.executable, "-m", "sphimpact", *args, "--out", str(tmp_path / "serial")],
                            env={k: v for k, v in _env(1).items() if not k.startswith("OMPI_")},
                            capture_output=True, text=True)
    assert serial.returncode == 0, serial.stderr
    done = mpirun(ranks, 1, [sys.executable, "-m", "sphimpact", *args, "--out", str(tmp_path / "ranks")])
    assert done.returncode == 0, done.stdout + done.stderr
    assert done.stdout.count(f"{case}: results in") == 1  # rank 0's message only
    a, b = _datasets(str(tmp_path / "serial" / "results.h5")), _datasets(str(tmp_path / "ranks" / "results.h5"))
    assert sorted(a) == sorted(b)
    differ = [k for k in a if not np.array_equal(a[k], b[k], equal_nan=a[k].dtype.kind == "f")]
    assert differ == []
    ra = json.loads((tmp_path / "serial" / "summary.json").read_text())["results"]
    rb = json.loads((tmp_path / "ranks" / "summary.json").read_text())["results"]
    timing = {k for k in ra if "seconds" in k or "per_second" in k}
    assert {k: v for k, v in ra.items() if k not in timing} == {k: v for k, v in rb.items() if k not in timing}
    if case == "parkes-severance":  # the beam did crack
        assert ra["broken_bond_count"] > 0 and ra["fracture_work"] > 0.0


@pytest.mark.parametrize("case,what,sets", [("kalthoff-winkler", "prescribed-velocity", []),
                                            ("elastic-bar", "updated-Lagrangian", []),
                                            ("parkes-severance", "nonlocal_radius reaching past the bond family",
                                             ["--set", "nonlocal_radius=0.004"])])
def test_what_is_not_distributed_is_refused_in_one_line(case, what, sets, tmp_path):
    done = mpirun(2, 1, [sys.executable, "-m", "sphimpact", "run", case, *sets, "--out", str(tmp_path)])
    assert done.returncode == 2
    ours = [line for line in done.stderr.splitlines() if line.startswith("sphimpact:")]
    assert len(ours) == 1 and ours[0].startswith("sphimpact: rank 0: ranks > 1: ") and what in ours[0], done.stderr
    assert "is not distributed yet" in ours[0]


def test_an_error_on_one_rank_stops_every_rank_with_one_line_naming_it(tmp_path):
    """Rank 1 fails while rank 0 waits in a collective: rank 0 is stopped too (no hang), and the
    one line names rank 1."""
    script = ("import sys\nfrom sphimpact import cli, distributed\ncomm = distributed.activate()\n"
              "if comm.Get_rank() == 1:\n    cli._fail('the state is not finite', 3)\n"
              "comm.Barrier()\nprint('not reached')\n")
    done = mpirun(2, 1, [sys.executable, "-c", script])
    assert done.returncode == 3
    assert "not reached" not in done.stdout
    ours = [line for line in done.stderr.splitlines() if line.startswith("sphimpact:")]
    assert ours == ["sphimpact: rank 1: the state is not finite"]


def test_resuming_a_checkpoint_on_ranks_is_refused_in_one_line(tmp_path):
    script = (f"import sys\nsys.path.insert(0, {HERE!r})\nfrom mpi4py import MPI\nfrom distributed_runs import _plate\n"
              f"path = {str(tmp_path)!r} + f'/c{{MPI.COMM_WORLD.Get_rank()}}.h5'\n"
              "a = _plate(); a.step(2); a.save_checkpoint(path)\n"
              "b = _plate(); b.distribute(MPI.COMM_WORLD)\n"
              "try:\n    b.restore_checkpoint(path)\nexcept ValueError as e:\n    sys.stdout.write(f'refused: {e}\\n')\n")
    done = mpirun(2, 1, [sys.executable, "-m", "mpi4py", "-c", script])
    assert done.returncode == 0, done.stderr
    # (each rank refuses; their lines may interleave in mpirun's output)
    assert done.stdout.count("ranks > 1: resuming from a checkpoint is not distributed yet") == 2


def test_a_rigid_wall_and_the_body_force_are_refused_in_one_line():
    script = (f"import sys\nsys.path.insert(0, {HERE!r})\nfrom mpi4py import MPI\nimport sphimpact as si\n"
              "from distributed_runs import _plate\n"
              "for make in (lambda s: s.add_rigid_plane([0.0, -0.01], [0.0, 1.0]), None):\n"
              "    sim = _plate() if make else si.Simulation(dim=2, spacing=0.01, gravity_y=-9.81)\n"
              "    if make: make(sim)\n"
              "    else: sim.add_body('b', si.lattice.rectangle(0, 0.5, 0, 0.5, 0.01), "
              "si.ElasticMaterial(density=1000.0, youngs_modulus=2e6, poisson_ratio=0.3))\n"
              "    try:\n        sim.distribute(MPI.COMM_WORLD)\n    except ValueError as e:\n"
              "        sys.stdout.write(f'refused: {e}\\n')\n")
    done = mpirun(2, 1, [sys.executable, "-m", "mpi4py", "-c", script])
    assert done.returncode == 0, done.stderr
    assert done.stdout.count("ranks > 1: contact with rigid walls is not distributed yet") == 2
    assert done.stdout.count("ranks > 1: the body force (gravity_*) is not distributed yet") == 2


def test_the_halo_is_the_ghosts_fields_once_per_exchange():
    """halo(): the ranks own every particle once; each step a rank receives, per ghost, x and v
    after the drift and the force pass's inputs (P B0, F, rho, c, flow stress: 2 Dim + 2 Dim^2 + 3
    doubles), and a serial run owns everything with no ghosts."""
    script = (f"import sys, json\nsys.path.insert(0, {HERE!r})\nfrom mpi4py import MPI\nfrom distributed_runs import _plate\n"
              "s = _plate(); alone = s.halo()\n"
              "sim = _plate(); sim.distribute(MPI.COMM_WORLD); sim.step(2)\n"
              "before = sim.halo(); sim.step(5); after = sim.halo()\n"
              "got = MPI.COMM_WORLD.gather([before, after], root=0)\n"
              "if MPI.COMM_WORLD.Get_rank() == 0:\n"
              "    print(json.dumps({'alone': alone, 'ranks': got, 'n': sim.n_particles}))\n")
    done = mpirun(2, 1, [sys.executable, "-m", "mpi4py", "-c", script])
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout.strip().splitlines()[-1])
    assert out["alone"] == {"owned": out["n"], "ghosts": 0, "exchanged_doubles": 0}
    assert sum(before["owned"] for before, _ in out["ranks"]) == out["n"]
    for before, after in out["ranks"]:
        assert 0 < before["ghosts"] < before["owned"]
        assert after["exchanged_doubles"] - before["exchanged_doubles"] == 5 * before["ghosts"] * (2 * 2 + 2 * 4 + 3)

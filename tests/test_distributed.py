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
import re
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


@pytest.mark.parametrize("run", ["plate", "parkes", "plate-ul"])
@pytest.mark.parametrize("ranks,threads", CONFIGS, ids=[f"{r}x{t}" for r, t in CONFIGS])
def test_every_array_equals_the_serial_run(run, ranks, threads, serial, tmp_path):
    out = str(tmp_path / f"{run}-{ranks}x{threads}.npz")
    done = mpirun(ranks, threads, [sys.executable, "-m", "mpi4py", SCRIPT, run, out, "--distribute"])
    assert done.returncode == 0, done.stdout + done.stderr
    assert f"ranks {ranks}, threads {threads}, exchanged True" in done.stdout  # (one rank: a domain of one)
    assert differing(serial(run), out) == []


@pytest.mark.parametrize("run", ["strip", "block3d", "cylinder", "graded", "blocks-ul", "blocks-ul-friction"])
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


PARKES = ["run", "parkes", "--set", "dx=0.002", "--set", "t_end=2e-4", "--set", "series=20"]


def _plain_env() -> dict:
    """This process's environment without Open MPI's settings (--ranks makes its own), one thread."""
    env = {k: v for k, v in _env(1).items() if not k.startswith("OMPI_")}
    return env


def sphimpact(*args, env=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sphimpact", *args], env=env or _plain_env(), capture_output=True,
                          text=True)


@pytest.fixture(scope="module")
def serial_parkes(tmp_path_factory):
    """The small parkes run, serially: its output directory."""
    out = tmp_path_factory.mktemp("parkes") / "serial"
    done = sphimpact(*PARKES, "--quiet", "--out", str(out))
    assert done.returncode == 0, done.stderr
    return out


def assert_same_run(a, b):
    """results.h5 (every frame and series) and summary.json's figures the same, bit for bit."""
    ra, rb = _datasets(str(a / "results.h5")), _datasets(str(b / "results.h5"))
    assert sorted(ra) == sorted(rb)
    assert [k for k in ra if not np.array_equal(ra[k], rb[k], equal_nan=ra[k].dtype.kind == "f")] == []
    sa = json.loads((a / "summary.json").read_text())["results"]
    sb = json.loads((b / "summary.json").read_text())["results"]
    timing = {k for k in sa if "seconds" in k or "per_second" in k}
    assert {k: v for k, v in sa.items() if k not in timing} == {k: v for k, v in sb.items() if k not in timing}


def test_mpirun_sphimpact_run_writes_the_serial_runs_results(serial_parkes, tmp_path):
    """`mpirun -n 2 python -m sphimpact run parkes`: rank 0 writes results.h5 with every frame and
    series of the serial run's, bit for bit, and the same result figures; progress from rank 0 only."""
    done = mpirun(2, 1, [sys.executable, "-m", "sphimpact", *PARKES, "--out", str(tmp_path / "ranks")])
    assert done.returncode == 0, done.stdout + done.stderr
    assert done.stdout.count("parkes: results in") == 1  # rank 0's message only
    assert_same_run(serial_parkes, tmp_path / "ranks")


def test_mpirun_an_updated_lagrangian_case_writes_the_serial_runs_results(tmp_path):
    """The clamped plate, updated-Lagrangian with artificial stress and XSPH, on two ranks: its
    lists rebuilt and its particles re-sorted as it bends, results.h5 and the figures the serial run's."""
    args = ["run", "oscillating-plate", "--set", "formulation=updated", "--set", "gradient_order=1", "--set", "dx=0.004",
            "--set", "t_end=0.02", "--set", "frames=2", "--set", "xsph=true", "--quiet"]
    done = sphimpact(*args, "--out", str(tmp_path / "serial"))
    assert done.returncode == 0, done.stderr
    done = mpirun(2, 1, [sys.executable, "-m", "sphimpact", *args, "--out", str(tmp_path / "ranks")])
    assert done.returncode == 0, done.stdout + done.stderr
    assert_same_run(tmp_path / "serial", tmp_path / "ranks")


def test_ranks_n_starts_mpirun_itself_with_progress_and_messages_from_rank_0(serial_parkes, tmp_path):
    """`sphimpact run parkes --ranks 2`: mpirun started by sphimpact, the serial run's results; one
    progress line per tenth and one closing message (rank 0's)."""
    done = sphimpact(*PARKES, "--out", str(tmp_path / "ranks"), "--ranks", "2")
    assert done.returncode == 0, done.stdout + done.stderr
    assert done.stdout.count("parkes: results in") == 1
    progress = [line.split(" (")[0] for line in done.stderr.splitlines() if line.startswith("parkes: ")]
    assert progress and len(progress) == len(set(progress)) and "parkes: 100 %" in progress, done.stderr
    assert_same_run(serial_parkes, tmp_path / "ranks")


# `sphimpact run ...` that stops after writing its second checkpoint (every rank raises there).
CUT = ("import sys\nfrom sphimpact import cli, solver\norig = solver.Simulation.save_checkpoint\nn = [0]\n"
       "def cut(self, path, run=None):\n    orig(self, path, run)\n    n[0] += 1\n"
       "    if n[0] == 2:\n        raise RuntimeError('cut')\n"
       "solver.Simulation.save_checkpoint = cut\nsys.exit(cli.main(sys.argv[1:]))\n")


def cut_run(ranks: int, out, every: str = "40") -> None:
    done = mpirun(ranks, 1, [sys.executable, "-c", CUT, *PARKES, "--quiet", "--out", str(out), "--checkpoint-every",
                             every])
    assert done.returncode != 0 and "RuntimeError: cut" in done.stderr, done.stdout + done.stderr
    assert (out / "checkpoint.h5").exists() and not (out / "summary.json").exists()


def test_a_run_cut_on_three_ranks_resumes_on_two_to_the_uninterrupted_runs_results(serial_parkes, tmp_path):
    """A run on 3 ranks stopped after its second checkpoint, then `sphimpact run --resume DIR
    --ranks 2`: results.h5 and the figures of the serial run, whole."""
    out = tmp_path / "cut"
    cut_run(3, out)
    done = sphimpact("run", "--resume", str(out), "--quiet", "--ranks", "2")
    assert done.returncode == 0, done.stdout + done.stderr
    assert not (out / "checkpoint.h5").exists()
    assert_same_run(serial_parkes, out)


def test_an_unstable_run_on_two_ranks_stops_both_in_one_line_and_keeps_its_results(tmp_path):
    """A run that goes unstable under --ranks 2: exit status 3 (mpirun's), one line naming the rank
    and the diagnosis, and results.h5 readable with the frames and series written before."""
    out = tmp_path / "unstable"
    done = sphimpact(*PARKES, "--set", "cfl=1", "--set", "hourglass_alpha=100", "--quiet", "--out", str(out),
                     "--ranks", "2")
    assert done.returncode == 3, done.stdout + done.stderr
    ours = [line for line in done.stderr.splitlines() if line.startswith("sphimpact:")]
    assert len(ours) == 1 and re.match(r"sphimpact: rank [01]: simulation unstable at step \d+", ours[0]), done.stderr
    assert f"results so far in {out / 'results.h5'}" in ours[0]
    assert "MPI_ABORT" not in done.stderr  # (Open MPI's banner left out: mpirun -q)
    import h5py
    with h5py.File(out / "results.h5") as f:
        assert len(f["frames/times"]) >= 1 and len(f["timeseries/time"]) >= 1


@pytest.mark.parametrize("ranks", [2, 3])
def test_mpirun_parkes_severance_writes_the_serial_runs_results(ranks, tmp_path):
    """`mpirun -n 2 python -m sphimpact run parkes-severance`: the striker body in contact with the
    beam (on 3 ranks the striker and the tip it strikes are on different ranks: the contact
    candidates' halo), Johnson-Cook failure with cohesive softening, the fragments and the
    severance figures: results.h5 and summary.json the serial run's, bit for bit."""
    args = ["run", "parkes-severance", "--set", "dx=0.002", "--set", "t_end=1e-4", "--set", "series=20"]
    done = sphimpact(*args, "--quiet", "--out", str(tmp_path / "serial"))
    assert done.returncode == 0, done.stderr
    done = mpirun(ranks, 1, [sys.executable, "-m", "sphimpact", *args, "--out", str(tmp_path / "ranks")])
    assert done.returncode == 0, done.stdout + done.stderr
    assert done.stdout.count("parkes-severance: results in") == 1  # rank 0's message only
    assert_same_run(tmp_path / "serial", tmp_path / "ranks")
    figures = json.loads((tmp_path / "serial" / "summary.json").read_text())["results"]
    assert figures["broken_bond_count"] > 0 and figures["fracture_work"] > 0.0  # the beam did crack


def test_mpirun_borvik_oblique_writes_the_serial_runs_results(tmp_path):
    """`mpirun -n 2 python -m sphimpact run borvik-oblique`: the 3D oblique impact (contact between
    the bodies, Johnson-Cook damage in the plate) on two ranks, bit for bit the serial run."""
    args = ["run", "borvik-oblique", "--set", "dx=0.002", "--set", "span=0.04", "--set", "t_end=3e-5",
            "--set", "series=20", "--set", "frames=2"]
    done = sphimpact(*args, "--quiet", "--out", str(tmp_path / "serial"))
    assert done.returncode == 0, done.stderr
    done = mpirun(2, 1, [sys.executable, "-m", "sphimpact", *args, "--quiet", "--out", str(tmp_path / "ranks")])
    assert done.returncode == 0, done.stdout + done.stderr
    assert_same_run(tmp_path / "serial", tmp_path / "ranks")
    figures = json.loads((tmp_path / "serial" / "summary.json").read_text())["results"]
    assert figures["broken_bond_count"] > 0 and figures["plastic_work"] > 0.0  # the plate did yield and crack


@pytest.mark.parametrize("case,what,sets", [("kalthoff-winkler", "prescribed-velocity", []),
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


def _script(ranks: int, args: list[str]) -> subprocess.CompletedProcess:
    """distributed_runs.py on `ranks` ranks; 1: serially, without MPI."""
    if ranks == 1:
        env = {k: v for k, v in _env(1).items() if not k.startswith("OMPI_")}
        return subprocess.run([sys.executable, SCRIPT, *args], env=env, capture_output=True, text=True)
    return mpirun(ranks, 1, [sys.executable, "-m", "mpi4py", SCRIPT, *args, "--distribute"])


# (run, ranks writing the checkpoint, ranks resuming from it; 1: serially, without MPI)
RESUMES = [("plate", 3, 2), ("plate", 3, 1), ("plate", 1, 2), ("strip", 3, 2), ("parkes", 2, 3), ("crack", 3, 2),
           ("crack", 2, 1), ("plate-ul", 3, 2), ("blocks-ul", 2, 3), ("blocks-friction", 2, 3),
           ("blocks-ul-friction", 3, 2)]


@pytest.mark.parametrize("run,written,resumed", RESUMES, ids=[f"{r}-{w}to{n}" for r, w, n in RESUMES])
def test_a_checkpoint_resumes_on_another_rank_count_to_the_uninterrupted_runs_bits(run, written, resumed, serial,
                                                                                     tmp_path):
    """Stopped at step 60 with a checkpoint on one rank count, continued on another to the run's
    end: every particle field, every array of the solver's state and the energies are the
    uninterrupted serial run's (the strip's and parkes' hourglass springs have slipped by then:
    per-pair state carried across the new cuts; the cracking strip's bonds are softening and
    breaking, its pairs across the new cuts shipped and its contact candidates' ghosts made again)."""
    ck = str(tmp_path / "checkpoint.h5")
    done = _script(written, [run, "-", "--checkpoint", "60", ck])
    assert done.returncode == 0, done.stdout + done.stderr
    assert f"checkpoint at step 60, ranks {written}" in done.stdout
    out = str(tmp_path / "resumed.npz")
    done = _script(resumed, [run, out, "--resume", ck])
    assert done.returncode == 0, done.stdout + done.stderr
    assert f"ranks {resumed}" in done.stdout and f"exchanged {resumed > 1}" in done.stdout
    assert differing(serial(run), out) == []
    if run in ("strip", "parkes"):
        assert np.any(_datasets(ck)["tl/pairs/state/hourglass_slip"] != 0.0)
    if run == "crack":  # bonds part-way through softening at the checkpoint, more breaking after
        damage = _datasets(ck)["tl/bonds/damage"]
        assert np.any((damage > 0.0) & (damage < 1.0))
        assert np.sum(np.load(out)["bonds/damage"] >= 1.0) > np.sum(damage >= 1.0)


@pytest.mark.parametrize("run", ["plate", "parkes"])
def test_a_checkpoint_holds_nothing_of_the_ranks_that_wrote_it(run, tmp_path):
    """Written at the same step on 3 ranks and serially: the same datasets and attributes, bit for bit."""
    paths = [str(tmp_path / f"{n}.h5") for n in (1, 3)]
    for n, path in zip((1, 3), paths):
        done = _script(n, [run, "-", "--checkpoint", "60", path])
        assert done.returncode == 0, done.stdout + done.stderr
    a, b = _datasets(paths[0]), _datasets(paths[1])
    assert sorted(a) == sorted(b)
    assert [k for k in a if not np.array_equal(a[k], b[k])] == []
    import h5py
    with h5py.File(paths[0]) as fa, h5py.File(paths[1]) as fb:
        assert dict(fa.attrs) == dict(fb.attrs)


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


def test_the_updated_lagrangian_scheme_with_a_failure_criterion_is_refused_in_one_line():
    script = (f"import sys\nsys.path.insert(0, {HERE!r})\nfrom mpi4py import MPI\nimport sphimpact as si\n"
              "from sphimpact import fracture as fr\n"
              "crit = fr.FailureCriterion('principal_stress', failure_stress=3e8, fracture_energy=2e2)\n"
              "sim = si.Simulation(dim=2, spacing=0.01, formulation='updated')\n"
              "sim.add_body('b', si.lattice.rectangle(0, 0.1, 0, 0.1, 0.01), si.ElasticMaterial(7850.0, 2e11, 0.3, failure=crit))\n"
              "try:\n    sim.distribute(MPI.COMM_WORLD)\nexcept ValueError as e:\n"
              "    sys.stdout.write(f'refused: {e}\\n')\n")
    done = mpirun(2, 1, [sys.executable, "-m", "mpi4py", "-c", script])
    assert done.returncode == 0, done.stderr
    assert done.stdout.count("ranks > 1: a failure criterion with the updated-Lagrangian scheme is not distributed yet") == 2


def _reports_on_two_ranks(factory: str, body: str) -> dict:
    """Run `body` on 2 ranks after importing `factory` from tests/distributed_runs.py: lines that
    leave a distributed `sim` and a JSON-able `report`. Returns {'ranks': every rank's report,
    'n': the run's particle count}."""
    script = (f"import sys, json\nsys.path.insert(0, {HERE!r})\nfrom mpi4py import MPI\nfrom distributed_runs import {factory}\n"
              + body +
              "got = MPI.COMM_WORLD.gather(report, root=0)\n"
              "if MPI.COMM_WORLD.Get_rank() == 0:\n"
              "    print(json.dumps({'ranks': got, 'n': sim.n_particles}))\n")
    done = mpirun(2, 1, [sys.executable, "-m", "mpi4py", "-c", script])
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_the_halo_is_the_ghosts_fields_once_per_exchange():
    """halo(): the ranks own every particle once; each step a rank receives, per ghost, x and v
    after the drift and the force pass's inputs (P B0, F, rho, c, flow stress: 2 Dim + 2 Dim^2 + 3
    doubles), and a serial run owns everything with no ghosts."""
    out = _reports_on_two_ranks("_plate", "alone = _plate().halo()\n"
                                "sim = _plate(); sim.distribute(MPI.COMM_WORLD); sim.step(2)\n"
                                "before = sim.halo(); sim.step(5)\n"
                                "report = {'alone': alone, 'before': before, 'after': sim.halo()}\n")
    assert out["ranks"][0]["alone"] == {"owned": out["n"], "ghosts": 0, "contact_halo": 0, "exchanged_doubles": 0}
    assert sum(r["before"]["owned"] for r in out["ranks"]) == out["n"]
    for r in out["ranks"]:
        before, after = r["before"], r["after"]
        assert 0 < before["ghosts"] < before["owned"]
        assert after["exchanged_doubles"] - before["exchanged_doubles"] == 5 * before["ghosts"] * (2 * 2 + 2 * 4 + 3)


def test_the_contact_list_is_built_from_the_particles_near_each_rank_not_the_whole_run():
    """On ranks each lists its own contact rows among its halo (the other ranks' particles near its
    own): on the notched strip in self-contact (tests/distributed_runs.py `crack`, 2 ranks), from
    the list made again right after the partition (first step) and at a later rebuild (step 150),
    each rank has received some positions at the build, and fewer than half of what the other rank
    owns. (That the rows are the serial list's is what the bit-for-bit runs above check.)"""
    out = _reports_on_two_ranks("_crack", "sim = _crack(); sim.distribute(MPI.COMM_WORLD); sim.step(1)\n"
                                "first = sim.halo(); sim.step(149)\n"
                                "report = {'first': first, 'later': sim.halo()}\n")
    for r in out["ranks"]:
        for halo in (r["first"], r["later"]):
            others = out["n"] - halo["owned"]
            assert 0 < halo["contact_halo"] < others / 2, (halo, others)


def test_a_sweep_with_two_ranks_per_run_gives_the_serial_sweeps_results(tmp_path):
    """`sweep --ranks-per-run 2`: each run of a 2-point sweep started on 2 ranks by its worker; the
    same figures and results.h5 as the sweep of serial runs. (Its figures are read back from the
    run's summary.json, as a reused run's are: an unmeasured one is null there, NaN in memory.)"""
    from sphimpact import sweep as sw
    from sphimpact.cases.common.base import json_safe
    fixed, varied = {"dx": 0.002, "t_end": 2e-4, "series": 20}, {"V0": [5.0, 7.0]}
    docs = []
    for k in (1, 2):
        with sw.open_pool("parkes", str(tmp_path / f"k{k}"), workers=1, ranks_per_run=k) as pool:
            docs.append(sw.sweep(pool, varied, fixed))
    assert docs[1]["ranks_per_run"] == 2
    for a, b in zip(docs[0]["runs"], docs[1]["runs"]):
        assert a["status"] == b["status"] == "done", (a["error"], b["error"])
        timing = {k for k in a["results"] if "seconds" in k or "per_second" in k}
        assert json_safe({k: v for k, v in a["results"].items() if k not in timing}) == \
            {k: v for k, v in b["results"].items() if k not in timing}
        assert_same_run(tmp_path / "k1" / a["directory"], tmp_path / "k2" / b["directory"])


def test_a_sweep_run_on_ranks_continues_from_the_checkpoint_a_cut_one_left(serial_parkes, tmp_path):
    """A sweep's run directory holding the checkpoint of a run of its parameters cut on 3 ranks:
    the run on 2 ranks per run continues from it, to the serial run's results."""
    from sphimpact import checkpoint as ck, sweep as sw
    run_dir = tmp_path / "run"
    cut_run(3, run_dir)
    step = ck.read_step(str(run_dir / "checkpoint.h5"))
    overrides = {"dx": 0.002, "t_end": 2e-4, "series": 20}
    record = sw.execute_run("parkes", overrides, str(run_dir), None, ck.Interval(steps=40), ranks_per_run=2)
    assert record["status"] == "done", record["error"]
    assert record["resumed_from_step"] == step > 0
    assert_same_run(serial_parkes, run_dir)

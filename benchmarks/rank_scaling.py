"""One run over MPI ranks against one rank: the 3D elastic block (workloads.block_3d) stepped on 1
and on 2 ranks of one thread each, the machine's own two-core ceiling timed in the same rounds.

    python benchmarks/rank_scaling.py --n 46 --steps 20 --reps 3 --out benchmarks/rank_scaling.json

Each round: the ceiling (bench.py's parallel_ceiling program, 1 and 2 threads back to back), then
``mpirun -n 1`` and ``mpirun -n 2`` of this file's worker, one thread per rank. A worker sets the
block up, steps it WARMUP steps (the partition, the reference family and the first rates are
set-up), then times ``steps`` steps between two barriers; rank 0 reports the slowest rank's wall
time and every rank's phase times (the exchange: the ghosts' fields from their owners), ghost
count and doubles received per step. Reported: the median speed-up of the rounds (each round's 1-rank
over 2-rank seconds), the ceiling's median, the exchange's share of a step, and the bytes received
per rank per step. Run it alone on the machine: two ranks and anything else spin against each other.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
WARMUP = 3


def worker(n: int, steps: int) -> None:
    sys.path.insert(0, HERE)
    import sphimpact as si
    from sphimpact import distributed
    from workloads import block_3d
    si.set_num_threads(1)
    comm = distributed.world()
    sim, _ = block_3d(n)
    if comm is not None:
        sim.distribute(comm)
    sim.step(WARMUP)
    sim.reset_timings()
    received0 = sim.halo()["exchanged_doubles"]
    if comm is not None:
        comm.Barrier()
    t0 = time.perf_counter()
    sim.step(steps)
    if comm is not None:
        comm.Barrier()
    wall = time.perf_counter() - t0
    halo = sim.halo()
    mine = {"timings": sim.timings(), "ghosts": halo["ghosts"], "owned": halo["owned"],
            "doubles_received_per_step": (halo["exchanged_doubles"] - received0) / steps}
    ranks = comm.gather(mine, root=0) if comm is not None else [mine]
    if comm is None or comm.Get_rank() == 0:
        print(json.dumps({"particles": sim.n_particles, "steps": steps, "wall_s": wall, "ranks": ranks}))


def mpirun_command(k: int) -> list[str]:
    mpirun = shutil.which("mpirun")
    if mpirun is None:
        raise SystemExit("rank_scaling: mpirun not found (Debian: apt-get install openmpi-bin libopenmpi-dev)")
    cmd = [mpirun, "-n", str(k), "--oversubscribe", "--bind-to", "none"]
    if os.geteuid() == 0:
        cmd.append("--allow-run-as-root")
    return cmd


def run_ranks(k: int, n: int, steps: int) -> dict:
    # Open MPI on one machine as tests/test_distributed.py runs it: shared memory without the
    # single-copy mechanism containers lack, out-of-band on loopback, waiting ranks yielding.
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", OMPI_MCA_mpi_yield_when_idle="1",
               OMPI_MCA_btl="self,vader", OMPI_MCA_btl_vader_single_copy_mechanism="none",
               OMPI_MCA_oob_tcp_if_include="lo")
    cmd = mpirun_command(k) + [sys.executable, "-m", "mpi4py", os.path.abspath(__file__), "--worker",
                               "--n", str(n), "--steps", str(steps)]
    out = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=3600)
    if out.returncode != 0:
        raise SystemExit(f"rank_scaling: {k} ranks failed: {out.stderr.strip().splitlines()[-1:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=46, help="particles per edge of the block (46: 97 336)")
    ap.add_argument("--steps", type=int, default=20, help="timed steps per run")
    ap.add_argument("--reps", type=int, default=3, help="rounds")
    ap.add_argument("--out", default=None, help="JSON file for every round")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.worker:
        worker(a.n, a.steps)
        return
    sys.path.insert(0, HERE)
    from bench import build_ceiling, ceiling_rounds
    with tempfile.TemporaryDirectory() as tmp:
        ceiling_exe, why = build_ceiling(tmp)
        rounds = []
        for r in range(a.reps):
            ceiling = ceiling_rounds(ceiling_exe, rounds=1)[0][0] if ceiling_exe else None
            one, two = run_ranks(1, a.n, a.steps), run_ranks(2, a.n, a.steps)
            rounds.append({"ceiling": ceiling, "one_rank": one, "two_ranks": two,
                           "speedup": one["wall_s"] / two["wall_s"]})
            print(f"round {r}: 1 rank {one['wall_s']:.2f} s, 2 ranks {two['wall_s']:.2f} s, speed-up "
                  f"{rounds[-1]['speedup']:.2f}x, ceiling {ceiling if ceiling is None else round(ceiling, 2)}x", flush=True)
    two = [rr["two_ranks"] for rr in rounds]
    share = [max(rk["timings"]["exchange"] / rk["timings"]["total"] for rk in t["ranks"]) for t in two]
    summary = {
        "particles": rounds[0]["one_rank"]["particles"], "steps": a.steps,
        "speedup_median": statistics.median(rr["speedup"] for rr in rounds),
        "ceiling_median": statistics.median(rr["ceiling"] for rr in rounds) if ceiling_exe else None,
        "ceiling_note": why,
        "one_rank_particle_steps_per_s": statistics.median(
            rr["one_rank"]["particles"] * a.steps / rr["one_rank"]["wall_s"] for rr in rounds),
        "exchange_share_median": statistics.median(share),
        "ghosts_per_rank": [rk["ghosts"] for rk in two[0]["ranks"]],
        "owned_per_rank": [rk["owned"] for rk in two[0]["ranks"]],
        "bytes_received_per_rank_per_step": [8.0 * rk["doubles_received_per_step"] for rk in two[0]["ranks"]],
    }
    print(json.dumps(summary, indent=1))
    if a.out:
        with open(a.out, "w") as f:
            json.dump({"summary": summary, "rounds": rounds, "machine": {"cpus": os.cpu_count(),
                       "python": platform.python_version()}}, f, indent=1)


if __name__ == "__main__":
    main()

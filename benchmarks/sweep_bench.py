"""Sweep speed-up: ``python benchmarks/sweep_bench.py`` (``make bench`` runs it after bench.py).

The same grid of runs (by default 4 runs of the spall case at its default spacing) by
``sphimpact sweep`` as a user starts it, timed wall to wall (interpreter start, the
LocalCluster, the runs, its shut-down), three ways in each round, back to back: 2 workers (one
OpenMP thread each, the default on 2 cores), 1 worker with one thread (the runs one after the
other), and 1 worker with the default threads (cores / workers: all of them). Per round the
ratios of the one-worker wall times over the two-worker one; the medians reported. Writes
sweep_bench.json. Run it alone on the machine.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
CASE = "spall"
VARY = "v_impact=150,175,200,225"
SET = ("frames=4",)
LAYOUTS = {"2 workers": ["--workers", "2"],
           "1 worker, 1 thread": ["--workers", "1", "--threads-per-worker", "1"],
           "1 worker, default threads": ["--workers", "1"]}


def sweep_wall(out_dir: str, layout: list[str], case: str, vary: str, sets) -> float:
    cmd = [sys.executable, "-m", "sphimpact", "sweep", case, "--vary", vary, "--out", out_dir, "--quiet", *layout]
    for s in sets:
        cmd += ["--set", s]
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True, env=dict(os.environ, OPENBLAS_NUM_THREADS="1"))
    wall = time.perf_counter() - t0
    if r.returncode != 0:
        raise RuntimeError(f"sweep failed: {' '.join(cmd)}\n{r.stderr.strip()[-2000:]}")
    with open(os.path.join(out_dir, "sweep.json")) as f:
        doc = json.load(f)
    if doc["failed"]:
        raise RuntimeError(f"{doc['failed']} runs failed in {out_dir}")
    return wall


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--case", default=CASE)
    ap.add_argument("--vary", default=VARY)
    ap.add_argument("--set", action="append", default=None)
    ap.add_argument("--out", default=os.path.join(HERE, "sweep_bench.json"))
    args = ap.parse_args(argv)
    sets = args.set if args.set is not None else list(SET)
    walls = {name: [] for name in LAYOUTS}
    with tempfile.TemporaryDirectory() as d:
        for rep in range(args.reps):
            for k, (name, layout) in enumerate(LAYOUTS.items()):
                walls[name].append(sweep_wall(os.path.join(d, f"r{rep}-{k}"), layout, args.case, args.vary, sets))
                print(f"  round {rep + 1}: {name}: {walls[name][-1]:.2f} s", flush=True)
    two = walls["2 workers"]
    report = {"case": args.case, "vary": args.vary, "set": sets, "wall_s": walls,
              "median_wall_s": {n: statistics.median(w) for n, w in walls.items()}}
    for name in LAYOUTS:
        if name != "2 workers":
            ratios = [a / b for a, b in zip(walls[name], two)]
            report[f"{name} over 2 workers"] = {"per_round": ratios, "median": statistics.median(ratios)}
            print(f"  {name} / 2 workers: median {statistics.median(ratios):.2f} "
                  f"(rounds {min(ratios):.2f}-{max(ratios):.2f})")
    with open(args.out, "w") as f:
        json.dump(report, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())

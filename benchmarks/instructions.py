"""Instruction counts of the stepping of the benchmark workloads, under callgrind.

    python benchmarks/instructions.py --out counts.json            # the ten workloads of STEPS
    python benchmarks/instructions.py --workloads plate-10,parkes  # some of them
    python benchmarks/instructions.py compare before.json after.json [more.json ...]

Each workload (workloads.py) is set up and stepped WARMUP steps natively, and its state saved as a
checkpoint (the fracture strips' set-ups run some thousand steps: under valgrind those alone would
take minutes). A process under ``valgrind --tool=callgrind`` on one thread (OMP_NUM_THREADS=1) then
loads the checkpoint and steps WARMUP steps uninstrumented (``--instr-atstart=no``: list builds and
the reference pairs set up again, the first evaluation), after which callgrind's client requests (a
small helper built from valgrind's callgrind.h with the system's cc) switch instrumentation and
collection on for STEPS[name] steps and off after them. A checkpoint continues bit for bit as never
stopping, so these are the steps of the workload as set up. Two counts: ``instructions``, all of
those steps (the core, libm, libgomp, malloc and the Python call into them), and ``core``, those in
the sphimpact extension alone. Counts, unlike times, do not depend on what else runs on the machine,
so two builds can be compared on a shared machine; a rerun repeats ``core`` to the instruction and
``instructions`` to about 1e-4 (malloc's paths follow the heap's history). ``compare`` prints each
workload's counts in every file and their ratios to the first file's.

Another build: run this script with that build's interpreter (its editable install), e.g.
``/work/old/.venv/bin/python benchmarks/instructions.py --out old.json``; the worker processes use the
same interpreter, and the workloads are this directory's workloads.py. About ten minutes in all.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
# Measured steps per workload: some 0.2-1 M particle-steps each, the whole set in a few minutes.
STEPS = {"plate-10": 200, "plate-40": 20, "plate-100": 4, "long-plate-10": 4, "parkes": 150, "block-3d": 2,
         "fracture-strip": 80, "fracture-strip-intact": 80, "pysph-plate-ul": 150, "pysph-plate-tl": 150}
WARMUP = 2  # steps before the measured ones: the first builds the lists and the reference data
HELPER_SOURCE = r"""
#include <valgrind/callgrind.h>
void sphimpact_count_start(void) { CALLGRIND_START_INSTRUMENTATION; CALLGRIND_ZERO_STATS; CALLGRIND_TOGGLE_COLLECT; }
void sphimpact_count_stop(void) { CALLGRIND_TOGGLE_COLLECT; CALLGRIND_DUMP_STATS_AT("measured steps"); CALLGRIND_STOP_INSTRUMENTATION; }
"""


def build_helper(directory: str) -> str:
    src, lib = os.path.join(directory, "count.c"), os.path.join(directory, "count.so")
    with open(src, "w") as f:
        f.write(HELPER_SOURCE)
    subprocess.run(["cc", "-O2", "-shared", "-fPIC", "-o", lib, src], check=True)
    return lib


def prepare(name: str, checkpoint: str) -> None:
    """Natively: set up the workload, step WARMUP steps, save its state."""
    sys.path.insert(0, HERE)
    from workloads import WORKLOADS
    sim, _ = WORKLOADS[name]()
    sim.step(WARMUP)
    sim.save_checkpoint(checkpoint)


def worker(checkpoint: str, steps: int, helper: str) -> None:
    """In the process under callgrind: load, warm up uninstrumented, count the measured steps."""
    import ctypes

    import sphimpact as si
    count = ctypes.CDLL(helper)
    sim = si.Simulation.load_checkpoint(checkpoint)
    sim.step(WARMUP)
    count.sphimpact_count_start()
    sim.step(steps)
    count.sphimpact_count_stop()
    print(json.dumps({"particles": sim.n_particles}))


def core_instructions(dump: str) -> int:
    """The instructions of a callgrind dump that lie in the sphimpact extension (_core*.so)."""
    run = subprocess.run(["callgrind_annotate", "--threshold=100", "--inclusive=no", dump],
                         capture_output=True, text=True, check=True)
    total = 0
    for line in run.stdout.splitlines():
        m = re.match(r"\s*([\d,]+)\s.*\[(.*)\]\s*$", line)
        if m and os.path.basename(m.group(2)).startswith("_core"):
            total += int(m.group(1).replace(",", ""))
    return total


def measure(name: str, steps: int, helper: str, directory: str) -> dict:
    checkpoint = os.path.join(directory, f"{name}.h5")
    out = os.path.join(directory, f"{name}.callgrind")
    # The same small environment every time: its strings are copied onto the heap, whose history
    # malloc's paths follow.
    env = {"PATH": os.environ.get("PATH", "/usr/bin:/bin"), "HOME": os.environ.get("HOME", "/tmp"),
           "OMP_NUM_THREADS": "1", "OMP_WAIT_POLICY": "passive", "OPENBLAS_NUM_THREADS": "1", "PYTHONHASHSEED": "0"}
    t0 = time.perf_counter()
    subprocess.run([sys.executable, os.path.abspath(__file__), "--prepare", name, "--checkpoint", checkpoint],
                   env=env, check=True)
    cmd = ["valgrind", "--tool=callgrind", "--instr-atstart=no", "--collect-atstart=no",
           f"--callgrind-out-file={out}", sys.executable, os.path.abspath(__file__), "--worker", checkpoint,
           "--steps", str(steps), "--helper", helper]
    run = subprocess.run(cmd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if run.returncode != 0:
        raise RuntimeError(f"{name}: callgrind run failed ({run.returncode}):\n{run.stderr[-2000:]}")
    particles = json.loads(run.stdout.strip().splitlines()[-1])["particles"]
    with open(out + ".1") as f:  # the dump of the client request: the measured steps alone
        summary = next(int(line.split()[1]) for line in f if line.startswith("summary:"))
    return {"steps": steps, "particles": particles, "instructions": summary, "core": core_instructions(out + ".1"),
            "per_particle_step": summary / (steps * particles), "wall_seconds": round(wall, 1)}


def module_commit() -> str:
    """The git commit of the sphimpact being measured (its source tree), if it is in one."""
    import sphimpact
    where = os.path.dirname(os.path.abspath(sphimpact.__file__))
    run = subprocess.run(["git", "-C", where, "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
    dirty = subprocess.run(["git", "-C", where, "status", "--porcelain", "--untracked-files=no"],
                           capture_output=True, text=True).stdout.strip()
    return (run.stdout.strip() or "unknown") + ("+changes" if dirty else "")


def compare(paths: list[str]) -> None:
    runs = []
    for p in paths:
        with open(p) as f:
            runs.append(json.load(f))
    names = [n for n in runs[0]["counts"] if all(n in r["counts"] for r in runs)]
    labels = [r["commit"][:15] for r in runs]
    for key, what in (("instructions", "all instructions of the measured steps"), ("core", "those in the core")):
        print(f"{what}; ratios to {labels[0]}")
        print(f"{'workload':22s}" + "".join(f"{lab:>16s}" for lab in labels) + "".join(f"{lab:>16s}" for lab in labels[1:]))
        for n in names:
            x = [r["counts"][n][key] for r in runs]
            print(f"{n:22s}" + "".join(f"{v:16,d}" for v in x) + "".join(f"{v / x[0]:16.4f}" for v in x[1:]))
        print()


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["compare"]:
        if len(argv) < 3:
            print("usage: instructions.py compare A.json B.json [...]", file=sys.stderr)
            return 2
        compare(argv[1:])
        return 0
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--workloads", default=",".join(STEPS), help="comma-separated names (default: all ten)")
    ap.add_argument("--out", help="write the counts here (JSON)")
    ap.add_argument("--steps", type=int, help="measured steps of every workload (default: STEPS, the set's own)")
    ap.add_argument("--prepare", help=argparse.SUPPRESS)
    ap.add_argument("--checkpoint", help=argparse.SUPPRESS)
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    ap.add_argument("--helper", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.prepare:
        prepare(args.prepare, args.checkpoint)
        return 0
    if args.worker:
        worker(args.worker, args.steps, args.helper)
        return 0
    names = args.workloads.split(",")
    unknown = [n for n in names if n not in STEPS]
    if unknown:
        ap.error(f"--workloads: unknown {unknown}; known: {', '.join(STEPS)}")
    if args.steps is not None and args.steps < 1:
        ap.error(f"--steps must be a whole number >= 1, got {args.steps}")
    for tool in ("valgrind", "callgrind_annotate", "cc"):
        if shutil.which(tool) is None:
            ap.error(f"{tool} not found: install valgrind (apt-get install valgrind) and a C compiler")
    result = {"commit": module_commit(), "python": sys.executable, "machine": platform.machine(),
              "warmup_steps": WARMUP, "counts": {}}
    with tempfile.TemporaryDirectory(prefix="sphimpact-instructions-") as tmp:
        helper = build_helper(tmp)
        for n in names:
            c = measure(n, args.steps or STEPS[n], helper, tmp)
            result["counts"][n] = c
            print(f"{n:24s} {c['instructions']:16,d} instructions ({c['core']:,d} in the core), {c['steps']} steps x "
                  f"{c['particles']} particles = {c['per_particle_step']:7.1f} per particle-step ({c['wall_seconds']:.0f} s)",
                  flush=True)
    if args.out:
        with open(args.out, "w") as f:
            json.dump(result, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())

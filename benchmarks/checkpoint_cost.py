"""What a checkpoint costs: its size per particle, and the wall time to write and to read it back
against the time of one step of the same run (a ratio, measured in one go).

    python benchmarks/checkpoint_cost.py [CASE:KEY=VALUE,... ...]

Each run is set up from the case, stepped a little (so that lists, bonds and per-pair state
exist), then checkpointed three times; the medians are printed as a Markdown table.
"""
import os
import statistics
import sys
import tempfile
import time

from sphimpact.cases import get_case

DEFAULT = ("parkes-steel:", "parkes-steel:dx=0.0005", "plate-perforation:", "parkes:dim=3")


def measure(spec: str) -> dict:
    name, _, sets = spec.partition(":")
    case = get_case(name)
    over = dict(kv.split("=", 1) for kv in sets.split(",") if kv)
    p = case.derive(case.resolve(over))
    sim = case.scheme(p, case.particles(p))
    sim.step(20)
    t0 = time.perf_counter()
    sim.step(200)
    step = (time.perf_counter() - t0) / 200
    writes, reads = [], []
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "checkpoint.h5")
        for _ in range(3):
            t0 = time.perf_counter()
            sim.save_checkpoint(path)
            writes.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            sim.restore_checkpoint(path)
            reads.append(time.perf_counter() - t0)
        size = os.path.getsize(path)
    return {"run": spec.rstrip(":"), "particles": sim.n_particles, "bytes_per_particle": size / sim.n_particles,
            "write_steps": statistics.median(writes) / step, "read_steps": statistics.median(reads) / step,
            "write_s": statistics.median(writes)}


if __name__ == "__main__":
    rows = [measure(s) for s in (sys.argv[1:] or DEFAULT)]
    print("| run | particles | checkpoint per particle | write (in steps) | read back (in steps) | write |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        print(f"| `{r['run']}` | {r['particles']} | {r['bytes_per_particle'] / 1024:.2f} KiB | {r['write_steps']:.0f} "
              f"| {r['read_steps']:.0f} | {r['write_s'] * 1e3:.0f} ms |")

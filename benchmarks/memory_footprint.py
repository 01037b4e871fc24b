"""Peak resident memory of short cantilever runs at several spacings, one process each (what
``memory.BYTES_PER_PARTICLE`` is measured from; docs/performance.md, section Memory).

    python benchmarks/memory_footprint.py          # about a minute; run it alone

Prints, per run, the particles and the peak RSS, and the growth per particle between the largest two.
"""
from __future__ import annotations

import json
import subprocess
import sys

RUNS = {
    "2D": [("parkes-steel", {"dx": dx, "t_end": t, "series": 10, "frames": 1})
           for dx, t in ((0.001, 2e-4), (0.0005, 1e-4), (0.00025, 2e-5))],
    "3D": [("parkes", {"dim": 3, "dx": dx, "t_end": t, "series": 10, "frames": 1})
           for dx, t in ((0.002, 5e-5), (0.001, 1e-5))],
}

CHILD = """
import json, resource, sys, tempfile
from sphimpact.cases import get_case
case, over = sys.argv[1], json.loads(sys.argv[2])
with tempfile.TemporaryDirectory() as d:
    n = get_case(case).run(over, d)["results"]["n_particles"]
print(json.dumps({"n": n, "rss": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024}))
"""


def main() -> None:
    for dim, runs in RUNS.items():
        rows = []
        for case, over in runs:
            out = subprocess.run([sys.executable, "-c", CHILD, case, json.dumps(over)], capture_output=True, text=True,
                                 check=True).stdout.strip().splitlines()[-1]
            rows.append(json.loads(out))
            print(f"{dim} {case} dx={over['dx']}: {rows[-1]['n']} particles, peak RSS {rows[-1]['rss'] / 2**20:.0f} MiB",
                  flush=True)
        a, b = rows[-2], rows[-1]
        print(f"{dim}: {(b['rss'] - a['rss']) / (b['n'] - a['n']):.0f} bytes a particle (between the largest two)")


if __name__ == "__main__":
    main()

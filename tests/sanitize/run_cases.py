"""Short runs of every case against a sanitizer-built sphimpact._core (`make sanitize`).

    python tests/sanitize/run_cases.py --build BUILD --out DIR [--quick]

BUILD is a CMake build directory configured with the sanitizers and SPHIMPACT_BUILD_PYTHON=ON. The
package is copied to DIR/stage/sphimpact next to BUILD's _core*.so, and each run is a child
``python -m sphimpact run CASE --set ...`` with DIR/stage first on its path and scikit-build-core's
editable finder removed, so the .venv's own install is neither used nor touched. CPython is not built
with ASan, so the child gets the compiler's libasan preloaded (see preload()); leak detection is off,
as the interpreter keeps its allocations at exit on purpose. A run fails on a non-zero exit status or
on any sanitizer report in its output (kept in DIR/logs/RUN.log); every run is tried, and the exit
status is 1 if any failed.
"""
from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

# name: (case, --set values). Each case's smallest useful run: coarse dx, a short t_end (long
# enough for the fracture cases to break bonds), few frames and samples. Some cases run again for the
# code paths their defaults skip: 3D, the striker body in contact, the updated-Lagrangian damage, and
# two threads (the per-thread scratch and the thread ranges; OMP_NUM_THREADS is 1 otherwise).
RUNS = {
    "oscillating-plate": ("oscillating-plate", ["L=0.1", "dx=0.005", "t_end=0.002", "frames=2"]),
    "elastic-bar": ("elastic-bar", ["L=0.05", "dx=0.002", "t_end=3e-6", "frames=2"]),
    "parkes": ("parkes", ["dx=0.0025", "t_end=3e-5", "frames=2", "series=20"]),
    "parkes-3d": ("parkes", ["dim=3", "dx=0.0025", "t_end=5e-6", "frames=2", "series=20"]),
    "parkes-body": ("parkes", ["striker=body", "dx=0.0025", "t_end=3e-5", "frames=2", "series=20"]),
    "parkes-2-threads": ("parkes", ["threads=2", "dx=0.0025", "t_end=3e-5", "frames=2", "series=20"]),
    "parkes-steel": ("parkes-steel", ["dx=0.0025", "t_end=1.5e-5", "frames=2", "series=20"]),
    "parkes-beam": ("parkes-beam", ["fibres=6", "elements=20", "series=50", "frames=2", "t_end=0.001"]),
    "parkes-severance": ("parkes-severance", ["dx=0.002", "t_end=2e-5", "series=20", "frames=2"]),
    "parkes-severance-ul": ("parkes-severance", ["formulation=updated", "dx=0.002", "t_end=2e-5", "series=20",
                                                 "frames=2"]),
    "plastic-wave": ("plastic-wave", ["dx=0.001", "L=0.006", "W=0.012", "x1=0.002", "x2=0.004", "frames=2"]),
    "spall": ("spall", ["dx=0.0004", "t_end=2e-6", "series=20", "frames=2"]),
    "kalthoff-winkler": ("kalthoff-winkler", ["dx=0.005", "t_end=3e-5", "series=20", "frames=2"]),
    "plate-perforation": ("plate-perforation", ["dx=0.002", "span=0.04", "plate_thickness=0.004",
                                                "projectile_length=0.02", "v_impact=600", "t_end=2e-5",
                                                "series=20", "frames=2"]),
    "sphere-breathing": ("sphere-breathing", ["dx=0.01", "periods=1", "frames=2"]),
    "taylor-bar": ("taylor-bar", ["dx=0.000635", "t_end=1e-5", "series=20", "frames=2"]),
    "borvik-plate": ("borvik-plate", ["dx=0.002", "span=0.06", "v_impact=600", "t_end=2e-5", "series=20",
                                      "frames=2"]),
    "borvik-oblique": ("borvik-oblique", ["dx=0.002", "span=0.04", "v_impact=600", "t_end=5e-6", "series=20",
                                          "frames=2"]),
}
# The CI subset: each scheme once (updated- and total-Lagrangian, gradient_order 2, contact with pair
# damage, the fibre beam) and the two-thread run.
QUICK = ("oscillating-plate", "elastic-bar", "parkes-2-threads", "parkes-beam", "spall")

# The child: drop scikit-build-core's editable finder (it would serve the .venv's own _core ahead
# of PYTHONPATH), check which _core is imported, then the command line as `python -m sphimpact`.
BOOT = """\
import sys
sys.meta_path[:] = [f for f in sys.meta_path if type(f).__name__ != "ScikitBuildRedirectingFinder"]
import sphimpact._core
if not sphimpact._core.__file__.startswith({stage!r}):
    sys.exit("sanitize: imported " + sphimpact._core.__file__ + ", not the sanitizer build")
from sphimpact.cli import main
sys.exit(main(sys.argv[1:]))
"""

REPORT = re.compile(r"ERROR: AddressSanitizer|ERROR: LeakSanitizer|runtime error:|SUMMARY: \w+Sanitizer")


def preload() -> str:
    """LD_PRELOAD: the libasan of the compiler that built the module (g++ unless CXX says otherwise),
    and its libstdc++, which CPython does not load itself: without it at start-up, ASan's __cxa_throw
    interceptor finds no real __cxa_throw and the first C++ exception (ours, or matplotlib's) aborts
    the process (google/sanitizers#934)."""
    cxx = os.environ.get("CXX", "g++")
    libs = []
    for name in ("libasan.so", "libstdc++.so"):
        path = subprocess.run([cxx, f"-print-file-name={name}"], capture_output=True, text=True,
                              check=True).stdout.strip()
        if not os.path.isabs(path) or not os.path.exists(path):  # the bare name back: not found
            sys.exit(f"sanitize: {cxx} has no {name} (got {path!r})")
        libs.append(os.path.realpath(path))
    return " ".join(libs)


def stage(core: Path, out: Path) -> Path:
    """DIR/stage/sphimpact: a fresh copy of python/sphimpact with the sanitizer-built _core."""
    dest = out / "stage" / "sphimpact"
    shutil.rmtree(dest, ignore_errors=True)
    shutil.copytree(ROOT / "python" / "sphimpact", dest, ignore=shutil.ignore_patterns("__pycache__", "*.so"))
    shutil.copy2(core, dest / core.name)
    return dest.parent


def child_env(stage_dir: Path) -> dict:
    env = dict(os.environ)
    env.update({
        "LD_PRELOAD": preload(),
        "ASAN_OPTIONS": ":".join(filter(None, ["detect_leaks=0", os.environ.get("ASAN_OPTIONS")])),
        "UBSAN_OPTIONS": ":".join(filter(None, ["print_stacktrace=1:halt_on_error=1",
                                                os.environ.get("UBSAN_OPTIONS")])),
        "PYTHONPATH": str(stage_dir),
        "PYTHONDONTWRITEBYTECODE": "1",
        "OMP_NUM_THREADS": os.environ.get("OMP_NUM_THREADS", "1"),
        "OMP_WAIT_POLICY": os.environ.get("OMP_WAIT_POLICY", "passive"),
        "MPLBACKEND": "Agg",
    })
    return env


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", required=True, type=Path, help="the sanitizer build directory holding _core*.so")
    ap.add_argument("--out", required=True, type=Path, help="work directory (stage, logs, run outputs)")
    ap.add_argument("--quick", action="store_true", help=f"only {', '.join(QUICK)}")
    args = ap.parse_args()
    cores = sorted(args.build.glob("_core*.so"))
    if len(cores) != 1:
        print(f"sanitize: expected one _core*.so in {args.build}, found {len(cores)}", file=sys.stderr)
        return 1
    out = args.out.resolve()
    stage_dir = stage(cores[0].resolve(), out)
    env = child_env(stage_dir)
    boot = BOOT.format(stage=str(stage_dir))

    # Every case needs an entry in RUNS: a new case is not silently left out.
    listed = subprocess.run([sys.executable, "-c", boot, "list"], env=env, capture_output=True, text=True)
    if listed.returncode != 0:
        print(listed.stdout + listed.stderr, file=sys.stderr)
        print("sanitize: `sphimpact list` failed", file=sys.stderr)
        return 1
    cases = set(re.findall(r"^(\S+): ", listed.stdout, re.M))
    missing = sorted(cases - {c for c, _ in RUNS.values()})
    if missing:
        print(f"sanitize: no short run for {', '.join(missing)}: add one to RUNS in {__file__}", file=sys.stderr)
        return 1

    logs = out / "logs"
    for old in (logs, out / "runs"):  # no log or output of an earlier invocation left to mislead
        shutil.rmtree(old, ignore_errors=True)
    logs.mkdir(parents=True)
    names = QUICK if args.quick else tuple(RUNS)
    failed = []
    start = time.perf_counter()
    for name in names:
        case, sets = RUNS[name]
        cmd = [sys.executable, "-c", boot, "run", case, "--out", str(out / "runs" / name), "--quiet"]
        cmd += [a for s in sets for a in ("--set", s)]
        t0 = time.perf_counter()
        r = subprocess.run(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        dt = time.perf_counter() - t0
        (logs / f"{name}.log").write_text(r.stdout)
        bad = r.returncode != 0 or REPORT.search(r.stdout)
        print(f"{'FAIL' if bad else 'ok':4}  {name:20} {dt:6.1f} s", flush=True)
        if bad:
            failed.append(name)
            print(r.stdout[-20000:], file=sys.stderr)
    print(f"sanitize: {len(failed)} of {len(names)} runs failed ({', '.join(failed)})" if failed
          else f"sanitize: all {len(names)} runs clean", f"in {time.perf_counter() - start:.0f} s")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

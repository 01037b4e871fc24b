"""The command line: list, a short run writing summary.json + results.h5, and every bad input
giving exit status 2 with a one-line message (no traceback)."""
import json
import subprocess
import sys

import h5py
import pytest


def cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "sphimpact", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=300)


def test_list_names_the_cases():
    r = cli("list")
    assert r.returncode == 0
    assert "oscillating-plate" in r.stdout and "elastic-bar" in r.stdout


def test_short_plate_run_writes_summary_and_results(tmp_path):
    out = tmp_path / "plate"
    r = cli("run", "oscillating-plate", "--set", "dx=0.004", "--set", "t_end=0.02", "--set", "frames=3",
            "--out", str(out), "--quiet")
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert set(s) == {"case", "parameters", "results"} and s["case"] == "oscillating-plate"
    for key in ("period", "period_theory", "energy_error", "n_particles", "n_steps", "wall_seconds",
                "particle_steps_per_second"):
        assert key in s["results"], key
    # every parameter of the case, set or default
    from sphimpact.cases import get_case
    assert set(s["parameters"]) == {q.name for q in get_case("oscillating-plate").parameters}
    assert s["parameters"]["dx"] == 0.004 and s["parameters"]["Vf"] == 0.01 and s["results"]["n_steps"] > 0
    with h5py.File(out / "results.h5", "r") as f:
        assert len(f["frames/times"]) >= 3
        assert f["parameters"].attrs["dx"] == 0.004
        assert "tip_deflection" in f["timeseries"]
    assert (out / "results.xdmf").exists() and (out / "tip_deflection.png").exists()


@pytest.mark.parametrize("args,needle", [
    (["run", "no-such-case"], "case"),
    (["run", "oscillating-plate", "--set", "colour=red"], "colour"),
    (["run", "oscillating-plate", "--set", "dx=abc"], "dx"),
    (["run", "oscillating-plate", "--set", "dx=-0.002"], "dx"),
    (["run", "oscillating-plate", "--set", "dx=0"], "dx"),
    (["run", "oscillating-plate", "--set", "t_end=0"], "t_end"),
    (["run", "oscillating-plate", "--set", "t_end=-1"], "t_end"),
    (["run", "oscillating-plate", "--set", "E=nan"], "E"),
    (["run", "oscillating-plate", "--set", "nu=0.5"], "nu"),
    (["run", "oscillating-plate", "--set", "nu=-1.2"], "nu"),
    (["run", "oscillating-plate", "--set", "frames=2.5"], "frames"),
    (["run", "oscillating-plate", "--set", "xsph=maybe"], "xsph"),
    (["run", "oscillating-plate", "--set", "kernel=gauss"], "kernel"),
    (["run", "oscillating-plate", "--set", "H=0.021"], "H"),
    (["run", "oscillating-plate", "--set", "dx"], "KEY=VALUE"),
    (["run", "elastic-bar", "--set", "plane=membrane"], "plane"),
    (["frobnicate"], "invalid choice"),
    ([], "required"),
])
def test_bad_input_exits_2_with_one_line(args, needle, tmp_path):
    r = cli(*args, "--out", str(tmp_path / "x")) if args and args[0] == "run" else cli(*args)
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert "Traceback" not in r.stderr and needle in lines[0]

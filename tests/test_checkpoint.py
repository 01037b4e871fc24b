"""Checkpoint and restart (cpp/sphimpact/solver/Checkpoint.cpp, python/sphimpact/checkpoint.py, the run
loop's --checkpoint-every / --resume): a run continued from a checkpoint, in the same process, in a
new one, or after a kill -9 at a random moment, ends with the particle fields of the run never
stopped, bit for bit; bad checkpoints and options are refused in one line."""
import json
import os
import random
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import sphimpact as si
from sphimpact import checkpoint as ck
from sphimpact.cases import get_case
from strips import steel, stretched_strip

FIELDS = ("position", "velocity", "deviatoric_stress", "density", "internal_energy", "plastic_strain", "damage",
          "broken_bonds", "acceleration")


def same_state(a, b):
    for f in FIELDS:
        np.testing.assert_array_equal(a.get(f), b.get(f), err_msg=f)
    assert a.time == b.time and a.step_count == b.step_count
    assert a.energies() == b.energies()


def block(formulation, material, n=12, dx=0.01, options=None):
    sim = si.Simulation(dim=2, spacing=dx, formulation=formulation, **(options or {}))
    x = si.lattice.rectangle(0, n * dx, 0, n * dx / 2, dx)
    v = 0.5 * np.random.default_rng(3).standard_normal(x.shape)
    sim.add_body("block", x, material, velocities=v)
    return sim


def j2():
    return si.J2Material(density=7800.0, youngs_modulus=200e9, poisson_ratio=0.3, yield_stress=2e6)


def continued(make, before, after, tmp_path, fresh=True):
    """The run never stopped, and the same continued from a checkpoint written after ``before``
    steps (into a fresh Simulation of the same set-up, or one read from the file alone)."""
    a = make()
    a.step(before)
    path = str(tmp_path / "state.h5")
    a.save_checkpoint(path)
    a.step(after)
    if fresh:
        b = make()
        b.restore_checkpoint(path)
    else:
        b = si.Simulation.load_checkpoint(path)
    b.step(after)
    return a, b


@pytest.mark.parametrize("formulation", ["updated", "total"])
@pytest.mark.parametrize("fresh", [True, False])
def test_a_plastic_body_continues_bit_for_bit(formulation, fresh, tmp_path):
    a, b = continued(lambda: block(formulation, j2()), 150, 150, tmp_path, fresh)
    assert a.get("plastic_strain").max() > 0  # it did yield
    same_state(a, b)


@pytest.mark.parametrize("formulation", ["updated", "total"])
def test_a_balsara_switched_viscosity_continues_bit_for_bit(formulation, tmp_path):
    # The switch's per-particle factor, written by the material pass and read by the force pass,
    # travels in the checkpoint like the stress input.
    def make():
        sim = block(formulation, j2(), options=dict(viscosity_switch="balsara"))
        return sim
    a, b = continued(make, 100, 100, tmp_path, fresh=False)
    assert a.energies()["viscous_heat"] > 0
    same_state(a, b)


@pytest.mark.parametrize("formulation", ["updated", "total"])
def test_a_fracturing_strip_continues_bit_for_bit(formulation, tmp_path):
    # Checkpointed while bonds soften and break: the bonds' damage, onset state and the
    # self-contact of broken bonds carry over.
    def make():
        return stretched_strip(steel("principal_stress", failure_stress=4e8, fracture_energy=1e3), notch=True,
                               formulation=formulation, as_epsilon=0.0)
    a, b = continued(make, 1500, 1500, tmp_path)
    assert 0 < a.broken_bond_count
    assert b.broken_bond_count == a.broken_bond_count
    np.testing.assert_array_equal(a.bonds()["damage"], b.bonds()["damage"])
    same_state(a, b)


def test_contact_between_bodies_continues_bit_for_bit(tmp_path):
    def make():
        sim = si.Simulation(dim=2, spacing=0.01, formulation="total")
        x = si.lattice.rectangle(0, 0.1, 0, 0.05, 0.01)
        sim.add_body("target", x, j2())
        y = si.lattice.rectangle(0.02, 0.08, 0.06, 0.1, 0.01)
        sim.add_body("striker", y, j2(), velocities=np.tile([0.0, -20.0], (len(y), 1)))
        return sim
    a, b = continued(make, 200, 400, tmp_path)
    assert a.energies()["contact"] > 0 or a.get("velocity")[-1, 1] > -20.0  # they met
    same_state(a, b)


def test_a_checkpoint_of_another_set_up_is_refused(tmp_path):
    a = block("total", j2())
    a.step(5)
    path = str(tmp_path / "state.h5")
    a.save_checkpoint(path)
    with pytest.raises(ValueError, match="checkpoint: .* particles, this simulation has"):
        block("total", j2(), n=14).restore_checkpoint(path)
    with pytest.raises(ValueError, match="checkpoint: written with other solver options"):
        block("updated", j2()).restore_checkpoint(path)
    with open(tmp_path / "other.h5", "wb") as f:
        f.write(b"not hdf5")
    with pytest.raises(ValueError, match="is not an HDF5 file"):
        si.Simulation.load_checkpoint(str(tmp_path / "other.h5"))
    with h5py.File(tmp_path / "results.h5", "w") as f:
        f.attrs["format"] = "sphimpact-results"
    with pytest.raises(ValueError, match="is not a sphimpact checkpoint"):
        si.Simulation.load_checkpoint(str(tmp_path / "results.h5"))


def test_a_checkpoint_is_replaced_whole_and_a_stale_temporary_is_ignored(tmp_path):
    a = block("total", j2())
    path = str(tmp_path / "state.h5")
    a.step(10)
    a.save_checkpoint(path)
    with open(path + ".tmp", "wb") as f:  # what a kill during a write leaves
        f.write(b"half a checkpoint")
    a.step(10)
    a.save_checkpoint(path)  # writes over the stale temporary, then renames it over the old
    assert not os.path.exists(path + ".tmp")
    assert si.Simulation.load_checkpoint(path).step_count == 20


@pytest.mark.parametrize("text, steps, seconds", [("500", 500, None), ("30s", None, 30.0), ("5min", None, 300.0),
                                                  ("1.5h", None, 5400.0)])
def test_intervals_parse(text, steps, seconds):
    assert ck.parse_interval(text) == ck.Interval(steps=steps, seconds=seconds)


@pytest.mark.parametrize("text", ["0", "-5", "abc", "3 days", "0s", ""])
def test_bad_intervals_name_the_option(text):
    with pytest.raises(ValueError, match="--checkpoint-every: expected"):
        ck.parse_interval(text)


# --- the CLI: kill -9 at a random moment, then --resume -----------------------------------------------

def _cli(*args, **kw):
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    return subprocess.Popen([sys.executable, "-m", "sphimpact", "run", *args, "--quiet"], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def _results(path):
    with h5py.File(path) as f:
        frames = [{k: d[()] for k, d in f[f"frames/{i:06d}"].items() if isinstance(d, h5py.Dataset)}
                  for i in range(len(f["frames/times"]))]
        series = {k: d[()] for k, d in f["timeseries"].items()}
    return frames, series


def _assert_same_results(a, b):
    fa, sa = _results(os.path.join(a, "results.h5"))
    fb, sb = _results(os.path.join(b, "results.h5"))
    assert len(fa) == len(fb)
    for x, y in zip(fa, fb):
        assert x.keys() == y.keys()
        for k in x:
            np.testing.assert_array_equal(x[k], y[k], err_msg=k)
    assert sa.keys() == sb.keys()
    for k in sa:
        np.testing.assert_array_equal(sa[k], sb[k], err_msg=k)
    with open(os.path.join(a, "summary.json")) as f:
        ra = json.load(f)["results"]
    with open(os.path.join(b, "summary.json")) as f:
        rb = json.load(f)["results"]
    timing = [k for k in ra if "seconds" in k or "per_second" in k]
    assert {k: v for k, v in ra.items() if k not in timing} == {k: v for k, v in rb.items() if k not in timing}


@pytest.mark.parametrize("case, sets, every", [
    ("parkes", ["dx=0.0025", "t_end=0.004", "frames=5"], "1001"),    # plastic
    ("spall", ["frames=6"], "37"),                                      # fracturing
])
def test_a_run_killed_at_a_random_moment_resumes_to_the_same_bits(case, sets, every, tmp_path):
    args = [case] + [a for s in sets for a in ("--set", s)]
    whole = _cli(*args, "--out", str(tmp_path / "whole"))
    assert whole.communicate()[1] == "" and whole.returncode == 0
    with open(tmp_path / "whole" / "summary.json") as f:
        stepping = json.load(f)["results"]["stepping_seconds"]
    # Killed at a random moment after its first checkpoint, within the first half of the stepping
    # (not in the analysis after it): the run then has its last checkpoint to go on from.
    run = _cli(*args, "--out", str(tmp_path / "cut"), "--checkpoint-every", every)
    checkpoint = tmp_path / "cut" / "checkpoint.h5"
    while not checkpoint.exists() and run.poll() is None:
        time.sleep(0.02)
    time.sleep(random.uniform(0.0, 0.5 * stepping))
    assert run.poll() is None, "the run ended before it could be killed: make it longer"
    run.kill()
    run.communicate()
    assert checkpoint.exists()
    resumed = _cli("--resume", str(tmp_path / "cut"))
    assert resumed.communicate()[1] == "" and resumed.returncode == 0
    assert not checkpoint.exists()  # the run is complete: its checkpoint is gone
    _assert_same_results(str(tmp_path / "whole"), str(tmp_path / "cut"))


def test_plate_perforation_resumes_with_its_stop_rule_state(tmp_path):
    # The perforation case remembers when the projectile went through; a resumed run carries it
    # over (checkpointed every 40 steps, resumed from the second).
    sets = {"dx": "0.002", "span": "0.06"}
    case = get_case("plate-perforation")
    whole = case.run(sets, str(tmp_path / "whole"))["results"]
    out = str(tmp_path / "cut")
    p = case.resolve(sets)
    with pytest.MonkeyPatch.context() as mp:
        from sphimpact import solver
        saves = {"n": 0}
        original = solver.Simulation.save_checkpoint

        class Killed(Exception):
            pass

        def save_then_stop(self, path, run=None):
            original(self, path, run)
            saves["n"] += 1
            if saves["n"] == 2:
                raise Killed
        mp.setattr(solver.Simulation, "save_checkpoint", save_then_stop)
        with pytest.raises(Killed):
            case.execute(p, out, restart=ck.Restart(every=ck.Interval(steps=40)))
    resumed = case.execute(p, out, restart=ck.Restart(resume=os.path.join(out, ck.FILE_NAME)))["results"]
    timing = [k for k in whole if "seconds" in k or "per_second" in k]
    assert {k: v for k, v in whole.items() if k not in timing} == {k: v for k, v in resumed.items() if k not in timing}


@pytest.mark.parametrize("args, message", [
    (["parkes", "--checkpoint-every", "0"], "--checkpoint-every: expected"),
    (["parkes", "--checkpoint-every", "ten"], "--checkpoint-every: expected"),
    (["--resume", "/nonexistent/run"], "checkpoint: no file /nonexistent/run/checkpoint.h5"),
    (["--resume", "/nonexistent/run", "--set", "dx=0.001"], "--resume: the run keeps its parameters"),
])
def test_bad_restart_options_give_one_line_and_status_2(args, message, capsys):
    from sphimpact.cli import main
    assert main(["run", *args, "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]


@settings(max_examples=200, deadline=None)
@given(st.one_of(st.text(max_size=12), st.integers(-10, 10**9).map(str),
                 st.tuples(st.floats(allow_nan=True, allow_infinity=True), st.sampled_from(["s", "min", "h", "d", ""]))
                 .map(lambda t: f"{t[0]}{t[1]}")))
def test_any_interval_text_is_an_interval_or_one_line_naming_the_option(text):
    try:
        every = ck.parse_interval(text)
    except ValueError as e:
        assert str(e).startswith("--checkpoint-every: expected") and "\n" not in str(e)
    else:
        assert (every.steps is not None and every.steps >= 1) != (every.seconds is not None and every.seconds > 0)

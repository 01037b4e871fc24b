"""Output of a run: time-series rows buffered in memory and written in blocks (flushed
periodically and at the end, so a killed run keeps everything up to the last flush), the last state
of a run that goes unstable, and the run statistics of ``run_case``."""
import os
import select
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import sphimpact as si
from sphimpact import results
from sphimpact.cases.common import runner
from sphimpact.cases.common.base import Output

RESULTS_PY = os.path.join(os.path.dirname(results.__file__), "results.py")


def written(w) -> int:
    """Rows in the writer's file (read through its own handle: HDF5 opens a file once per process)."""
    return w._file["timeseries/time"].shape[0]


def test_buffered_rows_reach_the_file_in_blocks(tmp_path):
    path = tmp_path / "b.h5"
    with results.ResultsWriter(path, dim=2, parameters={}, buffer_rows=4) as w:
        for i in range(6):
            w.append_timeseries({"time": 0.1 * i, "m": np.arange(3.0) * i})
            assert w.n_timeseries_rows == i + 1
        assert written(w) == 4  # one block of four written, two pending
        w.write_frame(0.5, {"position": np.zeros((2, 2))})  # a frame does not wait for the rows
        assert written(w) == 4
        w.flush()
        assert written(w) == 6
        w.append_timeseries({"time": 0.6, "m": np.ones(3)})
        with pytest.raises(ValueError, match="'m'"):
            w.append_timeseries({"time": 0.7, "m": np.ones(2)})  # checked at once, not at the flush
    s = results.read_timeseries(path)  # close wrote the last row
    np.testing.assert_array_equal(s["time"], [0.1 * i for i in range(6)] + [0.6])
    np.testing.assert_array_equal(s["m"][5], [0.0, 5.0, 10.0])


def test_write_rows_writes_the_pending_rows_and_leaves_the_xdmf_to_its_schedule(tmp_path):
    path = tmp_path / "r.h5"
    with results.ResultsWriter(path, dim=2, parameters={}, buffer_rows=100, xdmf_seconds=3600.0) as w:
        w.write_frame(0.0, {"position": np.zeros((2, 2))})
        w.write_frame(0.1, {"position": np.zeros((2, 2))})
        listed = (tmp_path / "r.xdmf").read_text().count("<Time ")
        for i in range(3):
            w.append_timeseries({"time": 0.1 * i})
        assert written(w) == 0
        w.write_rows()
        assert written(w) == 3
        assert (tmp_path / "r.xdmf").read_text().count("<Time ") == listed


def test_rows_are_flushed_after_flush_seconds(tmp_path):
    path = tmp_path / "t.h5"
    with results.ResultsWriter(path, dim=2, parameters={}, buffer_rows=10**6, flush_seconds=0.05) as w:
        w.append_timeseries({"time": 0.0})
        time.sleep(0.1)
        w.append_timeseries({"time": 1.0})  # the wall-time limit has passed: both rows written
        assert written(w) == 2


def test_xdmf_rewritten_at_most_every_xdmf_seconds_and_at_close(tmp_path):
    path = tmp_path / "x.h5"
    xdmf = tmp_path / "x.xdmf"
    listed = lambda: xdmf.read_text().count("<Time ")  # noqa: E731
    with results.ResultsWriter(path, dim=2, parameters={}, xdmf_seconds=3600.0) as w:
        for i in range(3):
            w.write_frame(0.1 * i, {"position": np.zeros((2, 2))})
        assert listed() == 0  # not due yet: the XDMF lags, and lists no frame that is not there
        w.flush()
        assert listed() == 3
        w.write_frame(0.3, {"position": np.zeros((2, 2))})
        assert listed() == 3
    assert listed() == 4  # close brings it up to date
    assert len(results.read_frames(path)) == 4


_KILLED = """
import importlib.util, sys, time
spec = importlib.util.spec_from_file_location("sphimpact_results_under_test", sys.argv[1])
results = importlib.util.module_from_spec(spec)
spec.loader.exec_module(results)
w = results.ResultsWriter(sys.argv[2], dim=2, parameters={}, buffer_rows=1000)
for i in range(5):
    w.append_timeseries({"time": float(i), "e": 2.0 * i})
w.flush()
for i in range(5, 8):
    w.append_timeseries({"time": float(i), "e": 2.0 * i})  # pending when killed
print("READY", flush=True)
time.sleep(120)
"""


@pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="needs POSIX SIGKILL")
def test_killed_buffered_writer_keeps_rows_up_to_the_last_flush(tmp_path):
    path = tmp_path / "k.h5"
    with subprocess.Popen([sys.executable, "-c", _KILLED, RESULTS_PY, str(path)], stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, text=True) as proc:
        try:
            ready, _, _ = select.select([proc.stdout], [], [], 60.0)
            assert ready and proc.stdout.readline().strip() == "READY", proc.stderr.read()
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait(timeout=30)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    s = results.read_timeseries(path)
    np.testing.assert_array_equal(s["time"], np.arange(5.0))
    np.testing.assert_array_equal(s["e"], 2.0 * np.arange(5.0))


def _block(rubber, n=5, **options):
    si.set_num_threads(1)
    sim = si.Simulation(dim=2, spacing=0.01, **options)
    rng = np.random.default_rng(2)
    x = si.lattice.rectangle(0, n * 0.01, 0, n * 0.01, 0.01)
    sim.add_body("block", x, rubber, velocities=0.3 * rng.standard_normal(x.shape))
    return sim


def test_run_case_statistics_say_what_they_measure(tmp_path, rubber):
    started = time.perf_counter()
    sim = runner.make_simulation({"threads": 1}, dim=2, spacing=0.01, plane="strain")
    x = si.lattice.rectangle(0, 0.05, 0, 0.05, 0.01)
    sim.add_body("block", x, rubber, velocities=0.3 * np.random.default_rng(2).standard_normal(x.shape))
    tip = lambda s: s.get("position")[0, 1]  # noqa: E731
    out = runner.run_case(sim, Output("block", str(tmp_path), started=started), {"frames": 4}, 0.01, {"y0": tip},
                          series=20)
    st = out.pop("_stats")
    assert len(out["time"]) == 21 and out["y0"].shape == (21,)
    assert st["n_particles"] == 25 and st["n_steps"] == sim.step_count > 0
    assert 0 < st["stepping_seconds"] < st["run_loop_seconds"] <= st["wall_seconds"]
    assert 0 < st["sampling_seconds"] < st["run_loop_seconds"]
    work = st["n_particles"] * st["n_steps"]
    assert st["particle_steps_per_second"] == pytest.approx(work / st["run_loop_seconds"])
    assert st["stepping_particle_steps_per_second"] == pytest.approx(work / st["stepping_seconds"])
    s = results.read_timeseries(tmp_path / "results.h5")
    np.testing.assert_array_equal(s["time"], out["time"])
    np.testing.assert_array_equal(s["y0"], out["y0"])
    assert len(results.read_frames(tmp_path / "results.h5")) == 5  # every 5th sample and the end


def test_an_unstable_run_leaves_its_series_and_last_state(tmp_path, rubber):
    sim = _block(rubber, n=6, formulation="updated", fixed_dt=2e-4)  # unstable after a few samples
    with pytest.raises(si.InstabilityError):
        runner.run_case(sim, Output("block", str(tmp_path)), {"frames": 2}, 0.012, {}, series=20)
    s = results.read_timeseries(tmp_path / "results.h5")
    assert len(s["time"]) >= 2 and np.all(np.diff(s["time"]) > 0)
    frames = results.read_frames(tmp_path / "results.h5")
    assert frames[0][0] == 0.0
    # The state the solver stopped at (between two samples), not only the frame before it.
    assert len(frames) == 2 and frames[-1][0] == sim.time > s["time"][-1]


def test_progress_off_a_terminal_is_a_line_a_tenth(tmp_path, rubber, capsys):
    import io
    from sphimpact import progress
    stream = io.StringIO()
    bar = progress.progress_bar(1000, unit="output", desc="parkes", stream=stream)
    assert isinstance(bar, progress.LineProgress)  # a StringIO is no terminal
    for _ in range(1000):
        bar.update(1)
    bar.close()
    lines = stream.getvalue().splitlines()
    assert "\r" not in stream.getvalue() and len(lines) == 10
    assert lines[0].startswith("parkes: 10 % (100/1000 outputs)") and lines[-1].startswith("parkes: 100 %")
    # A run with its progress shown, stderr captured (not a terminal): at most ten lines, no carriage return.
    sim = _block(rubber)
    runner.run_case(sim, Output("block", str(tmp_path), quiet=False), {"frames": 2}, 0.004, {}, series=200)
    err = capsys.readouterr().err
    assert "\r" not in err and 1 <= len(err.splitlines()) <= 10 and "block: 100 % (200/200 outputs)" in err


@pytest.mark.parametrize("dim,geometry,whole", [(3, "planar", {"J": "J", "kg": "kg", "kg m/s": "kg m/s", "N": "N"}),
                                                (2, "planar", {"J": "J/m", "kg": "kg/m", "kg m/s": "kg/s", "N": "N/m"}),
                                                (2, "axisymmetric", {"J": "J/rad", "kg": "kg/rad",
                                                                     "kg m/s": "kg m/(s rad)", "N": "N/rad"})])
def test_results_label_extensive_quantities_as_the_run_holds_them(tmp_path, rubber, dim, geometry, whole):
    # 3D: whole-body values; 2D: per metre of depth; axisymmetric: per radian.
    import h5py
    opts = {"geometry": geometry, "formulation": "total"} if geometry != "planar" else {}
    sim = si.Simulation(dim=dim, spacing=0.01, **opts)
    x = si.lattice.box(0, 0.04, 0, 0.04, 0, 0.04, 0.01) if dim == 3 else si.lattice.rectangle(0, 0.04, 0, 0.04, 0.01)
    sim.add_body("block", x, rubber, velocities=np.full(x.shape, 0.1))
    runner.run_case(sim, Output("block", str(tmp_path), max_steps=2), {"frames": 1}, 1.0, {}, series=10)
    with h5py.File(tmp_path / "results.h5") as f:
        units = dict(f["units"].attrs)
    assert sim.step_count == 2
    for key, unit in runner.EXTENSIVE_UNITS.items():
        assert units[key] == whole[unit], key
    assert units["kinetic_energy"] == whole["J"] and units["mass"] == whole["kg"]
    assert units["momentum"] == whole["kg m/s"]


def test_a_parkes_run_in_3d_labels_energies_in_joules(tmp_path):
    import h5py
    from sphimpact.cases import get_case
    get_case("parkes").run({"dim": "3", "dx": "0.0025", "frames": "1", "series": "10"}, str(tmp_path), max_steps=2)
    with h5py.File(tmp_path / "results.h5") as f:
        units = dict(f["units"].attrs)
    per_metre = sorted(k for k, u in units.items() if u in ("J/m", "kg/m", "kg/s"))
    assert per_metre == ["section_plastic_work"]  # J per metre of span: a line density along the beam
    assert (units["kinetic_energy"], units["hourglass_work"], units["mass"], units["momentum"]) == (
        "J", "J", "kg", "kg m/s")

"""Output of a run: time-series rows buffered in memory and written in blocks (flushed at frames,
periodically and at the end, so a killed run keeps everything up to the last flush)."""
import os
import select
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from sphimpact import results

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
        w.write_frame(0.5, {"position": np.zeros((2, 2))})  # a frame carries the pending rows
        assert written(w) == 6
        w.append_timeseries({"time": 0.6, "m": np.ones(3)})
        with pytest.raises(ValueError, match="'m'"):
            w.append_timeseries({"time": 0.7, "m": np.ones(2)})  # checked at once, not at the flush
    s = results.read_timeseries(path)  # close wrote the last row
    np.testing.assert_array_equal(s["time"], [0.1 * i for i in range(6)] + [0.6])
    np.testing.assert_array_equal(s["m"][5], [0.0, 5.0, 10.0])


def test_rows_are_flushed_after_flush_seconds(tmp_path):
    path = tmp_path / "t.h5"
    with results.ResultsWriter(path, dim=2, parameters={}, buffer_rows=10**6, flush_seconds=0.05) as w:
        w.append_timeseries({"time": 0.0})
        time.sleep(0.1)
        w.append_timeseries({"time": 1.0})  # the wall-time limit has passed: both rows written
        assert written(w) == 2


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

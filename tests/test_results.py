"""Tests of sphimpact/results.py (HDF5 + XDMF output).

The module is loaded from its file, not through `import sphimpact`, so these tests run without the
compiled core being built.
"""

import datetime
import importlib.util
import os
import select
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import h5py
import numpy as np
import pytest

RESULTS_PY = Path(__file__).resolve().parents[1] / "python" / "sphimpact" / "results.py"


def _load_results_module():
    spec = importlib.util.spec_from_file_location("sphimpact_results_under_test", RESULTS_PY)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


results = _load_results_module()
ResultsWriter = results.ResultsWriter

PARAMETERS = {"dx": 1.0e-3, "n_steps": 200, "kernel": "wendland_c2", "artificial_stress": True, "seed": None}
UNITS = {"position": "m", "velocity": "m/s", "density": "kg/m^3", "stress": "Pa", "time": "s",
         "kinetic_energy": "J"}


def _frame(n, dim, rng):
    return {
        "position": rng.random((n, dim)),
        "velocity": rng.random((n, dim)).astype(np.float32),  # float32 in, float64 stored
        "density": rng.random(n),
        "stress": rng.random((n, 3, 3)),
        "damage_state": rng.random((n, 4)),
        "id": np.arange(n, dtype=np.int32),
        "material": np.full(n, 7, dtype=np.int64),
    }


def test_round_trip_frames_timeseries_and_attributes(tmp_path):
    path = tmp_path / "run.h5"
    rng = np.random.default_rng(0)
    written = [(0.0, _frame(10, 3, rng)), (2.5e-6, _frame(10, 3, rng))]
    with ResultsWriter(path, dim=3, parameters=PARAMETERS, units=UNITS, case="taylor_bar") as writer:
        for t, fields in written:
            writer.write_frame(t, fields)
        for i in range(4):
            writer.append_timeseries({"time": i * 1e-6, "kinetic_energy": 10.0 - i, "probe_vx": 0.5 * i})
        writer.set_summary({"final_length": 0.0231, "steps": 200, "converged": True, "note": "ok"})
        assert writer.xdmf_path == str(tmp_path / "run.xdmf")
        assert writer.n_frames == 2

    frames = results.read_frames(path)
    assert [t for t, _ in frames] == [t for t, _ in written]
    for (_, got), (_, expected) in zip(frames, written):
        assert set(got) == set(expected)
        for name, array in expected.items():
            np.testing.assert_array_equal(got[name], array)
            kind = array.dtype.kind
            assert got[name].dtype == (np.float64 if kind == "f" else array.dtype)

    series = results.read_timeseries(path)
    assert set(series) == {"time", "kinetic_energy", "probe_vx"}
    np.testing.assert_array_equal(series["time"], [0.0, 1e-6, 2e-6, 3e-6])
    np.testing.assert_array_equal(series["kinetic_energy"], [10.0, 9.0, 8.0, 7.0])

    with h5py.File(path, "r") as f:
        assert f.attrs["format"] == "sphimpact-results"
        assert f.attrs["format_version"] == 1
        assert f.attrs["dim"] == 3
        assert f.attrs["case"] == "taylor_bar"
        datetime.datetime.fromisoformat(f.attrs["created"])
        params = dict(f["parameters"].attrs)
        assert params["dx"] == 1.0e-3 and params["n_steps"] == 200
        assert params["kernel"] == "wendland_c2" and bool(params["artificial_stress"]) is True
        assert params["seed"] == "None"
        assert f["frames/000001"].attrs["time"] == 2.5e-6
        np.testing.assert_array_equal(f["frames/times"][()], [0.0, 2.5e-6])
        assert f["frames/times"].attrs["unit"] == "s"
        assert f["frames/000000/position"].attrs["unit"] == "m"
        assert f["frames/000000/stress"].attrs["unit"] == "Pa"
        assert "unit" not in f["frames/000000/id"].attrs
        assert f["timeseries/kinetic_energy"].attrs["unit"] == "J"
        assert f["timeseries/time"].maxshape == (None,) and f["timeseries/time"].chunks is not None
        assert f["timeseries/time"].dtype == np.float64
        assert f["frames/000000/position"].compression is None
        summary = dict(f["summary"].attrs)
        assert summary["final_length"] == 0.0231 and summary["steps"] == 200 and summary["note"] == "ok"


def test_frames_with_different_particle_counts(tmp_path):
    path = tmp_path / "erosion.h5"
    rng = np.random.default_rng(1)
    counts = [50, 47, 3]
    with ResultsWriter(path, dim=2, parameters={}) as writer:
        for i, n in enumerate(counts):
            writer.write_frame(i * 1e-3, {"position": rng.random((n, 2)), "pressure": rng.random(n)})
    frames = results.read_frames(path)
    assert [fields["position"].shape for _, fields in frames] == [(n, 2) for n in counts]
    assert [fields["pressure"].shape for _, fields in frames] == [(n,) for n in counts]


def _check_xdmf(xdmf_path, h5_path, dim, expected_times):
    """Parse the XDMF and check every DataItem against the HDF5 dataset it names."""
    root = ET.parse(xdmf_path).getroot()
    assert root.tag == "Xdmf" and root.get("Version") == "3.0"
    collection = root.find("Domain/Grid")
    assert collection.get("GridType") == "Collection" and collection.get("CollectionType") == "Temporal"
    grids = collection.findall("Grid")
    assert [float(g.find("Time").get("Value")) for g in grids] == expected_times
    with h5py.File(h5_path, "r") as f:
        for grid in grids:
            topology = grid.find("Topology")
            assert topology.get("TopologyType") == "Polyvertex" and topology.get("NodesPerElement") == "1"
            n = int(topology.get("NumberOfElements"))
            geometry = grid.find("Geometry")
            assert geometry.get("GeometryType") == ("XY" if dim == 2 else "XYZ")
            items = [(None, geometry.find("DataItem"))]
            items += [(a, a.find("DataItem")) for a in grid.findall("Attribute")]
            for attribute, item in items:
                file_name, dataset_path = item.text.strip().split(":", 1)
                assert item.get("Format") == "HDF"
                assert (Path(xdmf_path).parent / file_name).resolve() == Path(h5_path).resolve()
                dataset = f[dataset_path]  # KeyError if the XDMF names a dataset that does not exist
                shape = tuple(int(d) for d in item.get("Dimensions").split())
                assert shape == dataset.shape and shape[0] == n
                assert item.get("NumberType") == ("Float" if dataset.dtype.kind == "f" else "Int")
                assert int(item.get("Precision")) == dataset.dtype.itemsize
                if attribute is not None:
                    assert attribute.get("Center") == "Node"
                    assert dataset_path.endswith("/" + attribute.get("Name"))
                    expected_type = {1: "Scalar"}.get(len(shape)) or (
                        "Vector" if len(shape) == 2 and shape[1] in (2, 3) else
                        "Tensor" if shape[1:] == (3, 3) else "Matrix")
                    assert attribute.get("AttributeType") == expected_type
    return grids


@pytest.mark.parametrize("dim", [2, 3])
def test_xdmf_references_existing_datasets_after_every_frame(tmp_path, dim):
    path = tmp_path / "results.h5"
    rng = np.random.default_rng(2)
    with ResultsWriter(path, dim=dim, parameters={"dim": dim}, units=UNITS) as writer:
        assert _check_xdmf(writer.xdmf_path, path, dim, []) == []  # valid before the first frame
        times = []
        for i, n in enumerate([6, 4, 9]):
            times.append(i * 0.5e-6)
            writer.write_frame(times[-1], _frame(n, dim, rng))
            # Read while the writer is open, as ParaView would during a run.
            grids = _check_xdmf(writer.xdmf_path, path, dim, times)
        types = {a.get("Name"): a.get("AttributeType") for a in grids[0].findall("Attribute")}
        assert types == {"velocity": "Vector", "density": "Scalar", "stress": "Tensor", "damage_state": "Matrix",
                         "id": "Scalar", "material": "Scalar"}
        assert grids[0].find("Attribute[@Name='material']/DataItem").get("Precision") == "8"
        assert grids[0].find("Attribute[@Name='id']/DataItem").get("Precision") == "4"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results.h5", "results.xdmf"]  # no temp file left


@pytest.mark.parametrize("fields, name", [
    ({"density": np.ones(3)}, "position"),
    ({"position": np.zeros((3, 3))}, "position"),
    ({"position": np.zeros(3)}, "position"),
    ({"position": np.zeros((3, 2)), "velocity": np.zeros((4, 2))}, "velocity"),
    ({"position": np.zeros((3, 2)), "mass": np.float64(1.0)}, "mass"),
    ({"position": np.zeros((3, 2)), "label": np.array(["a", "b", "c"])}, "label"),
])
def test_write_frame_rejects_bad_fields(tmp_path, fields, name):
    with ResultsWriter(tmp_path / "bad.h5", dim=2, parameters={}) as writer:
        with pytest.raises(ValueError, match=f"'{name}'"):
            writer.write_frame(0.0, fields)
        assert writer.n_frames == 0
    with h5py.File(tmp_path / "bad.h5", "r") as f:
        assert list(f["frames"]) == ["times"]  # the rejected frame left nothing behind


@pytest.mark.parametrize("bad_time", [float("nan"), float("inf")])
def test_write_frame_rejects_non_finite_time(tmp_path, bad_time):
    with ResultsWriter(tmp_path / "bad.h5", dim=2, parameters={}) as writer:
        with pytest.raises(ValueError, match="finite"):
            writer.write_frame(bad_time, {"position": np.zeros((2, 2))})


def test_timeseries_rejects_missing_and_extra_keys(tmp_path):
    with ResultsWriter(tmp_path / "ts.h5", dim=3, parameters={}) as writer:
        with pytest.raises(ValueError, match="'time'"):
            writer.append_timeseries({"kinetic_energy": 1.0})
        writer.append_timeseries({"time": 0.0, "kinetic_energy": 1.0})
        with pytest.raises(ValueError, match="'kinetic_energy'"):
            writer.append_timeseries({"time": 1.0})
        with pytest.raises(ValueError, match="'internal_energy'"):
            writer.append_timeseries({"time": 1.0, "kinetic_energy": 1.0, "internal_energy": 2.0})
        writer.append_timeseries({"time": 1.0, "kinetic_energy": 0.5})
    series = results.read_timeseries(tmp_path / "ts.h5")
    np.testing.assert_array_equal(series["kinetic_energy"], [1.0, 0.5])


def test_constructor_and_closed_writer_errors(tmp_path):
    with pytest.raises(ValueError, match="dim"):
        ResultsWriter(tmp_path / "a.h5", dim=1, parameters={})
    with pytest.raises(TypeError, match="'nested'"):
        ResultsWriter(tmp_path / "b.h5", dim=2, parameters={"nested": {"a": 1}})
    writer = ResultsWriter(tmp_path / "c.h5", dim=2, parameters={})
    writer.close()
    writer.close()  # a second close is harmless
    with pytest.raises(ValueError, match="closed"):
        writer.write_frame(0.0, {"position": np.zeros((1, 2))})


_KILLED_WRITER = """
import importlib.util, sys, time
import numpy as np
spec = importlib.util.spec_from_file_location("sphimpact_results_under_test", sys.argv[1])
results = importlib.util.module_from_spec(spec)
spec.loader.exec_module(results)
writer = results.ResultsWriter(sys.argv[2], dim=3, parameters={"dx": 0.001}, units={"position": "m"})
for i in range(3):
    writer.write_frame(i * 1e-6, {"position": np.full((5 + i, 3), float(i)), "density": np.ones(5 + i)})
    writer.append_timeseries({"time": i * 1e-6, "kinetic_energy": float(i)})
print("READY", flush=True)
time.sleep(120)
"""


@pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="needs POSIX SIGKILL")
def test_file_readable_after_writer_is_killed(tmp_path):
    path = tmp_path / "killed.h5"
    with subprocess.Popen([sys.executable, "-c", _KILLED_WRITER, str(RESULTS_PY), str(path)],
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) as proc:
        try:
            deadline = time.monotonic() + 60.0
            line = ""
            while line != "READY" and time.monotonic() < deadline:
                ready, _, _ = select.select([proc.stdout], [], [], 1.0)
                if ready:
                    line = proc.stdout.readline().strip()
                    if not line and proc.poll() is not None:
                        break  # the child died before it was ready
            assert line == "READY", f"writer never got ready: {proc.stderr.read() if proc.poll() is not None else ''}"
            os.kill(proc.pid, signal.SIGKILL)  # no chance to close the file: only the flushes count
            assert proc.wait(timeout=30) == -signal.SIGKILL
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()

    with h5py.File(path, "r") as f:
        assert [k for k in f["frames"] if k != "times"] == ["000000", "000001", "000002"]
        np.testing.assert_array_equal(f["frames/times"][()], [0.0, 1e-6, 2e-6])
        assert f["frames/000002/position"].shape == (7, 3)
        np.testing.assert_array_equal(f["timeseries/kinetic_energy"][()], [0.0, 1.0, 2.0])
    frames = results.read_frames(path)
    assert len(frames) == 3 and np.all(frames[2][1]["position"] == 2.0)
    assert len(results.read_timeseries(path)["time"]) == 3
    _check_xdmf(path.with_suffix(".xdmf"), path, 3, [0.0, 1e-6, 2e-6])


def test_timeseries_holds_fixed_length_arrays(tmp_path):
    path = tmp_path / "r.h5"
    with results.ResultsWriter(path, dim=2, parameters={}, units={"bending_moment": "N m"}) as writer:
        for i in range(3):
            writer.append_timeseries({"time": 1e-3 * i, "bending_moment": np.arange(5.0) * i, "w": -i})
        with pytest.raises(ValueError, match="bending_moment"):
            writer.append_timeseries({"time": 1.0, "bending_moment": np.zeros(4), "w": 0.0})
    series = results.read_timeseries(path)
    assert series["bending_moment"].shape == (3, 5)
    np.testing.assert_array_equal(series["bending_moment"][2], np.arange(5.0) * 2)
    np.testing.assert_array_equal(series["w"], [0.0, -1.0, -2.0])

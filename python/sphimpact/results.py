"""HDF5 results files for sphimpact runs, with an XDMF companion for ParaView.

Layout of the HDF5 file (everything in SI units: m, s, kg, Pa, J, ...):

    /                       attrs: format="sphimpact-results", format_version=1, dim, case, created
    /parameters             attrs: every run parameter (None stored as the string "None")
    /units                  attrs: field name -> unit string (as given to the writer)
    /frames/times           float64 (n_frames,), output times in s
    /frames/000000/...      one dataset per particle field, first axis = particle count N;
                            group attr "time" (s), dataset attr "unit" where known
    /frames/000000/<table>/ optional per-frame tables (e.g. "fragments"), one dataset per column,
                            first axis = the table's row count; not in the XDMF
    /timeseries/<key>       float64 (n_rows,) per key, one row per append_timeseries call
    /surfaces/<name>/       optional (add_surface): vertices (k, dim) m, cells (t, 3 or 2); XDMF grids too
    /summary                attrs: scalar end-of-run results

The file is meant to survive a run killed at any moment between two writes: the writer flushes after
every frame, and rewrites the XDMF atomically (temp file + os.replace), so a reader never sees an XDMF
that points at data that is not on disk yet. Time-series rows are flushed one by one by default; with
``buffer_rows`` > 1 they are held in memory and written as one block per dataset (a resize and one
slice write each) once that many are pending, once ``flush_seconds`` of wall time have passed since
the last write, at ``write_rows()``, ``flush()`` and ``close()`` (a frame does not wait for them).
A killed run then keeps every row up to the last of those writes. Likewise with ``xdmf_seconds`` > 0 the XDMF is
rewritten at most that often (and at ``flush()`` and ``close()``): it may then list fewer frames
than the HDF5 file holds, never one that is not there. Only the default (oldest) HDF5
file format is used on purpose: the newer one marks a file "open for writing" in its superblock, and a
killed writer would then leave a file that plain h5py refuses to open without `h5clear`.

Note that HDF5 locks the file while the writer has it open; to look at a running simulation from
ParaView or h5py, set HDF5_USE_FILE_LOCKING=FALSE in the reader's environment.
"""

import datetime
import math
import os
import re
import time as _time
from pathlib import Path
import xml.etree.ElementTree as ET

import h5py
import numpy as np

FORMAT_NAME = "sphimpact-results"
FORMAT_VERSION = 1

# Field names end up in HDF5 paths and in XDMF "file:/path" references, so keep them plain.
_FIELD_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_.\-]*$")


def _attr_value(key, value):
    """Turn one parameter/summary value into something h5py stores as an attribute."""
    if value is None:
        return "None"  # HDF5 has no null; the string keeps the information visible.
    if isinstance(value, (bool, int, float, str, np.generic)):
        return value
    if isinstance(value, (list, tuple)) and all(isinstance(v, (int, float, np.generic)) for v in value):
        return np.asarray(value)  # e.g. a domain size (Lx, Ly): stored as a small 1D array
    raise TypeError(f"value of {key!r} must be a str, int, float, bool or None, got {type(value).__name__}")


def _storage_dtype(name, array):
    """Dtype a field is stored with: float64 for reals, int32/int64 for integers (and bools)."""
    kind = array.dtype.kind
    if kind == "f":
        return np.dtype(np.float64)
    if kind in "biu":
        if np.can_cast(array.dtype, np.int32):
            return np.dtype(np.int32)
        if np.can_cast(array.dtype, np.int64):
            return np.dtype(np.int64)
    raise ValueError(f"field {name!r} must hold real or integer numbers, got dtype {array.dtype}")


class ResultsWriter:
    """Writes particle frames and time series of one run to an HDF5 file plus an XDMF file.

    All quantities are expected in SI units (positions in m, times in s, stresses in Pa, energies in J);
    the `units` dict only labels them so that a reader does not have to guess.
    """

    def __init__(self, path, dim: int, parameters: dict, units: dict | None = None, case: str = "",
                 buffer_rows: int = 1, flush_seconds: float = math.inf, xdmf_seconds: float = 0.0,
                 resume_at: tuple[int, int] | None = None):
        """Create (truncate) the HDF5 file at `path`; with ``resume_at = (frames, rows)`` open the
        existing one instead and keep its first ``frames`` frames and ``rows`` time-series rows
        (what a checkpoint had written: later ones are dropped), appending from there.

        dim: spatial dimension, 2 or 3. parameters: flat dict of run parameters (str/int/float/bool/None
        values), stored as attributes of "/parameters". units: optional field name -> unit string
        (e.g. {"position": "m", "time": "s"}), used for frame fields and time-series keys alike.
        case: name of the test case, stored as a root attribute. buffer_rows: time-series rows held in
        memory before they are written as one block (1: every row written and flushed at once);
        flush_seconds: pending rows are also written once this much wall time (s) has passed since
        the last write (see the module docstring). xdmf_seconds: 0 rewrites the XDMF at every frame;
        > 0 at most once in that wall time (s), and at flush() and close(), so it may list fewer
        frames than the HDF5 file holds, never more.
        """
        if int(buffer_rows) < 1:
            raise ValueError(f"buffer_rows must be >= 1, got {buffer_rows!r}")
        if not flush_seconds > 0:
            raise ValueError(f"flush_seconds must be > 0 s, got {flush_seconds!r}")
        self._buffer_rows = int(buffer_rows)
        self._flush_seconds = float(flush_seconds)
        self._pending = []  # validated rows not yet in the file: [{key: float or 1-D array}, ...]
        self._ts_shapes = {}  # key -> shape of one row's value, fixed by the first row
        self._last_write = _time.monotonic()
        if not xdmf_seconds >= 0:
            raise ValueError(f"xdmf_seconds must be >= 0 s, got {xdmf_seconds!r}")
        self._xdmf_seconds = float(xdmf_seconds)
        self._xdmf_frames = -1  # frames listed in the XDMF on disk (-1: none written yet)
        self._last_xdmf = _time.monotonic()
        if dim not in (2, 3):
            raise ValueError(f"dim must be 2 or 3, got {dim!r}")
        self._path = Path(path)
        if self._path.suffix == ".xdmf":
            raise ValueError(f"results path {str(path)!r} must not end in .xdmf (that name is used for the XDMF file)")
        self._dim = int(dim)
        self._units = {str(k): str(v) for k, v in (units or {}).items()}
        self._frames = []  # per frame: (time, N, [(name, shape, dtype), ...]), for the XDMF
        self._ts_keys = None  # set of keys fixed by the first append_timeseries call
        self._ts_rows = 0
        self._frame_xml_cache = []  # serialised XDMF Grid of each frame written
        self._surfaces = {}  # name -> (vertex count, cell count, nodes per cell), for the XDMF
        if resume_at is not None:
            self._reopen(*resume_at)
            return

        self._file = h5py.File(self._path, "w")  # default libver: see module docstring
        f = self._file
        f.attrs["format"] = FORMAT_NAME
        f.attrs["format_version"] = FORMAT_VERSION
        f.attrs["dim"] = self._dim
        f.attrs["case"] = str(case)
        f.attrs["created"] = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
        params = f.create_group("parameters")
        for key, value in dict(parameters).items():
            params.attrs[str(key)] = _attr_value(key, value)
        units_group = f.create_group("units")
        for key, unit in self._units.items():
            units_group.attrs[key] = unit
        frames = f.create_group("frames")
        times = frames.create_dataset("times", shape=(0,), maxshape=(None,), dtype="f8", chunks=(1024,))
        times.attrs["unit"] = "s"
        f.create_group("timeseries")
        f.flush()
        # Write an empty collection now, so that a stale XDMF from an earlier run never outlives it.
        self._write_xdmf()

    def _reopen(self, frames: int, rows: int) -> None:
        """The existing file cut back to its first ``frames`` frames and ``rows`` series rows."""
        try:
            self._file = h5py.File(self._path, "r+")
        except OSError:
            raise ValueError(f"results: cannot reopen {self._path} to append to it") from None
        f = self._file
        if f.attrs.get("format") != FORMAT_NAME:
            f.close()
            raise ValueError(f"results: {self._path} is not a sphimpact results file")
        group, times = f["frames"], f["frames/times"]
        series = f["timeseries"]
        held = min((len(d) for d in series.values()), default=0)
        if len(times) < frames or held < rows:
            f.close()
            raise ValueError(f"results: {self._path} holds {len(times)} frames and {held} series rows, fewer "
                             f"than the checkpoint's {frames} and {rows}")
        for name in [n for n in group if n != "times" and int(n) >= frames]:
            del group[name]
        times.resize((frames,))
        for index in range(frames):
            g = group[f"{index:06d}"]
            fields = [(k, d.shape, d.dtype) for k, d in g.items() if isinstance(d, h5py.Dataset)]
            fields.sort(key=lambda item: item[0] != "position")
            self._frames.append((float(g.attrs["time"]), int(g.attrs["n_particles"]), fields))
        if len(series):
            for key, dset in series.items():
                dset.resize((rows,) + dset.shape[1:])
                self._ts_shapes[key] = dset.shape[1:]
            self._ts_keys = set(series)
        self._ts_rows = rows
        for name, g in f.get("surfaces", {}).items():
            self._surfaces[name] = (len(g["vertices"]), len(g["cells"]), g["cells"].shape[1])
        if "summary" in f:
            del f["summary"]  # the finished run's figures, if any: the resumed run writes its own
        f.flush()
        self._write_xdmf()

    @property
    def path(self) -> str:
        return str(self._path)

    @property
    def xdmf_path(self) -> str:
        """Path of the XDMF file: the HDF5 path with suffix ".xdmf", in the same directory."""
        return str(self._path.with_suffix(".xdmf"))

    @property
    def n_frames(self) -> int:
        return len(self._frames)

    def _check_open(self):
        if self._file is None:
            raise ValueError("this ResultsWriter is closed")

    def write_frame(self, time: float, fields: dict, tables: dict | None = None) -> None:
        """Store one output frame at `time` (s) as "/frames/NNNNNN".

        fields: name -> array with first axis N (particle count, same for all fields of the frame, may
        change between frames). "position" (m) of shape (N, dim) is required. Reals are stored as float64,
        integers as int32 or int64 (bools as int32). tables: optional name -> {column: array}, the
        columns of a table sharing their first axis (its rows, e.g. one per fragment), stored as the
        group "/frames/NNNNNN/<name>". Everything is validated before anything is written, so a
        rejected frame leaves the file unchanged.
        """
        self._check_open()
        time = float(time)
        if not math.isfinite(time):
            raise ValueError(f"frame time must be a finite number of seconds, got {time!r}")
        if "position" not in fields:
            raise ValueError(f"field 'position' is missing; it is required with shape (N, {self._dim})")
        arrays = {}
        for name, value in fields.items():
            if not isinstance(name, str) or not _FIELD_NAME.match(name):
                raise ValueError(f"field name {name!r} must be letters, digits, '_', '.' or '-'")
            array = np.asarray(value)
            arrays[name] = array.astype(_storage_dtype(name, array), copy=False)
        pos = arrays["position"]
        if pos.ndim != 2 or pos.shape[1] != self._dim:
            raise ValueError(f"field 'position' must have shape (N, {self._dim}), got shape {pos.shape}")
        n = pos.shape[0]
        for name, array in arrays.items():
            if array.ndim == 0 or array.shape[0] != n:
                raise ValueError(f"field {name!r} must have first axis N={n} like 'position', got shape {array.shape}")

        table_arrays = {}
        for tname, columns in (tables or {}).items():
            if not isinstance(tname, str) or not _FIELD_NAME.match(tname) or tname in arrays:
                raise ValueError(f"table name {tname!r} must be letters, digits, '_', '.' or '-' and not a field's")
            cols = {}
            for cname, value in dict(columns).items():
                if not isinstance(cname, str) or not _FIELD_NAME.match(cname):
                    raise ValueError(f"column name {cname!r} of table {tname!r} must be letters, digits, '_', '.' or '-'")
                array = np.asarray(value)
                cols[cname] = array.astype(_storage_dtype(cname, array), copy=False)
            rows = {a.shape[0] if a.ndim else -1 for a in cols.values()}
            if len(rows) > 1 or -1 in rows:
                raise ValueError(f"the columns of table {tname!r} must share their first axis, got shapes "
                                 f"{[a.shape for a in cols.values()]}")
            table_arrays[tname] = cols

        index = len(self._frames)
        group = self._file["frames"].create_group(f"{index:06d}")
        group.attrs["time"] = time
        group.attrs["n_particles"] = n
        for name, array in arrays.items():
            dset = group.create_dataset(name, data=array)  # no compression: output must stay cheap
            if name in self._units:
                dset.attrs["unit"] = self._units[name]
        for tname, cols in table_arrays.items():
            tgroup = group.create_group(tname)
            for cname, array in cols.items():
                dset = tgroup.create_dataset(cname, data=array)
                if cname in self._units:
                    dset.attrs["unit"] = self._units[cname]
        # The times list grows last: a frame counts as complete once its time is listed (see read_frames).
        times = self._file["frames/times"]
        times.resize((index + 1,))
        times[index] = time
        self._file.flush()
        self._frames.append((time, n, [(k, a.shape, a.dtype) for k, a in arrays.items()]))
        self._xdmf_if_due()

    def append_timeseries(self, values: dict) -> None:
        """Append one row of values (SI units), e.g. {"time": t, "kinetic_energy": ek}.

        Each key is a float64 dataset "/timeseries/<key>": shape (rows,) for a scalar, (rows, k) for a
        1-D array of k values (e.g. a bending moment at k beam sections). "time" (s) is required and
        scalar; the first call fixes the set of keys and their lengths, every later call must match.
        The row is validated at once; it reaches the file as described in the module docstring.
        """
        self._check_open()
        if "time" not in values:
            raise ValueError("time-series key 'time' is missing; every row needs the time in s")
        keys = set(values)
        if self._ts_keys is not None and keys != self._ts_keys:
            missing = sorted(self._ts_keys - keys)
            extra = sorted(keys - self._ts_keys)
            parts = ([f"missing key(s) {', '.join(map(repr, missing))}"] if missing else []) + (
                [f"unexpected key(s) {', '.join(map(repr, extra))}"] if extra else [])
            raise ValueError(f"time-series row has {' and '.join(parts)}; the first row fixed the keys")
        row = {}
        for key, value in values.items():
            if self._ts_keys is None and (not isinstance(key, str) or not key or "/" in key or key in (".", "..")):
                raise ValueError(f"time-series key {key!r} must be a non-empty string without '/'")
            arr = np.asarray(value, dtype=float)
            if arr.ndim > 1 or (key == "time" and arr.ndim != 0):
                raise ValueError(f"time-series key {key!r} must be a scalar{'' if key == 'time' else ' or a 1-D array'}")
            if self._ts_keys is not None and arr.shape != self._ts_shapes[key]:
                raise ValueError(f"time-series key {key!r} has shape {arr.shape}; the first row fixed "
                                 f"{self._ts_shapes[key]}")
            row[key] = arr
        row["time"] = float(row["time"])
        if not math.isfinite(row["time"]):
            raise ValueError(f"time-series key 'time' must be finite, got {row['time']!r}")

        if self._ts_keys is None:
            group = self._file["timeseries"]
            for key in row:
                shape = np.shape(row[key])
                dset = group.create_dataset(key, shape=(0,) + shape, maxshape=(None,) + shape, dtype="f8",
                                            chunks=(max(1, 1024 // max(1, int(np.prod(shape)))),) + shape)
                unit = self._units.get(key, "s" if key == "time" else None)  # time is always in s
                if unit is not None:
                    dset.attrs["unit"] = unit
                self._ts_shapes[key] = shape
            self._ts_keys = keys
        self._pending.append(row)
        if (len(self._pending) >= self._buffer_rows
                or _time.monotonic() - self._last_write >= self._flush_seconds):
            self._write_pending()
            self._file.flush()
            self._xdmf_if_due()

    def _xdmf_if_due(self) -> None:
        """Rewrite the XDMF if it misses frames and xdmf_seconds (0: always) have passed."""
        if self._xdmf_frames != len(self._frames) and (
                self._xdmf_seconds <= 0 or _time.monotonic() - self._last_xdmf >= self._xdmf_seconds):
            self._write_xdmf()

    @property
    def n_timeseries_rows(self) -> int:
        """Rows appended so far (written or still pending)."""
        return self._ts_rows + len(self._pending)

    def write_rows(self) -> None:
        """Write the pending time-series rows and flush the file; the XDMF keeps its schedule."""
        self._check_open()
        if self._pending:
            self._write_pending()
            self._file.flush()

    def flush(self) -> None:
        """Write the pending time-series rows and flush the file to disk."""
        self._check_open()
        self._write_pending()
        self._file.flush()
        if self._xdmf_frames != len(self._frames):
            self._write_xdmf()

    def _write_pending(self) -> None:
        """The pending rows as one block per dataset (no flush: the caller's)."""
        self._last_write = _time.monotonic()
        if not self._pending:
            return
        group = self._file["timeseries"]
        start, count = self._ts_rows, len(self._pending)
        for key in self._ts_keys:
            block = np.array([r[key] for r in self._pending], dtype=float)
            dset = group[key]
            dset.resize((start + count,) + dset.shape[1:])
            dset[start:start + count] = block
        self._ts_rows += count
        self._pending = []

    def add_surface(self, name: str, vertices, cells) -> None:
        """Store a surface (a body's mesh or outline: vertices (k, dim) m; cells (t, 3) triangles or
        (t, 2) segments, vertex indices) under "/surfaces/<name>" and list it in the XDMF as a grid of
        its own beside the particles', so ParaView shows both. It stays where it was given."""
        self._check_open()
        v, c = np.asarray(vertices, dtype=float), np.asarray(cells, dtype=np.int64)
        if not (_FIELD_NAME.match(str(name)) and v.ndim == 2 and v.shape[1] == self._dim and c.ndim == 2
                and c.shape[1] in (2, 3) and len(c) and 0 <= c.min() and c.max() < len(v)):
            raise ValueError(f"surface {name!r}: expected a plain name, (k, {self._dim}) vertices and (t, 3) or (t, 2) "
                             f"cells indexing them, got {v.shape} and {c.shape}")
        if name in self._file.get("surfaces", {}):
            del self._file["surfaces"][name]
        self._file.create_dataset(f"surfaces/{name}/vertices", data=v).attrs["unit"] = "m"
        self._file.create_dataset(f"surfaces/{name}/cells", data=c)
        self._file.flush()
        self._surfaces[name] = (len(v), len(c), c.shape[1])
        self._write_xdmf()

    def _surface_xml(self) -> str:
        """The XDMF grids of the surfaces, serialised."""
        text = ""
        for name, (k, t, nodes) in self._surfaces.items():
            grid = ET.Element("Grid", Name=f"surface_{name}", GridType="Uniform")
            for tag, dims, kind, what in (("Topology", f"{t} {nodes}", "Int", "cells"),
                                          ("Geometry", f"{k} {self._dim}", "Float", "vertices")):
                attrs = ({"TopologyType": "Triangle" if nodes == 3 else "Polyline", "NumberOfElements": str(t),
                          "NodesPerElement": str(nodes)} if tag == "Topology"
                         else {"GeometryType": "XY" if self._dim == 2 else "XYZ"})
                item = ET.SubElement(ET.SubElement(grid, tag, **attrs), "DataItem", Dimensions=dims, NumberType=kind,
                                     Precision="8", Format="HDF")
                item.text = f"{self._path.name}:/surfaces/{name}/{what}"
            ET.indent(grid, level=2)
            text += "    " + ET.tostring(grid, encoding="unicode").rstrip() + "\n"
        return text

    def set_summary(self, summary: dict) -> None:
        """Store scalar results of the run (numbers, strings, bools; SI units) as attributes of "/summary".
        Calling it again adds to / overwrites earlier entries."""
        self._check_open()
        group = self._file.require_group("summary")
        for key, value in summary.items():
            group.attrs[str(key)] = _attr_value(key, value)
        self._file.flush()

    def close(self) -> None:
        """Write the pending time-series rows, flush and close the HDF5 file; calling it again does
        nothing."""
        if self._file is not None:
            f = self._file
            try:
                self._write_pending()
            finally:
                self._file = None
                f.flush()
                f.close()
            if self._xdmf_frames != len(self._frames):
                self._write_xdmf()

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        self.close()

    def _frame_xml(self, index: int) -> str:
        """The XDMF Grid element of frame ``index``, serialised and indented for its depth."""
        time, n, fields = self._frames[index]
        h5_name = self._path.name  # the XDMF sits next to the HDF5 file, so a bare name is relative
        grid = ET.Element("Grid", Name=f"frame_{index:06d}", GridType="Uniform")
        ET.SubElement(grid, "Time", Value=repr(time))
        ET.SubElement(grid, "Topology", TopologyType="Polyvertex", NumberOfElements=str(n), NodesPerElement="1")
        for name, shape, dtype in fields:
            if name == "position":
                parent = ET.SubElement(grid, "Geometry", GeometryType="XY" if self._dim == 2 else "XYZ")
            else:
                parent = ET.SubElement(grid, "Attribute", Name=name, Center="Node",
                                       AttributeType=_attribute_type(shape))
            item = ET.SubElement(parent, "DataItem", Dimensions=" ".join(map(str, shape)),
                                 NumberType="Float" if dtype.kind == "f" else "Int",
                                 Precision=str(dtype.itemsize), Format="HDF")
            item.text = f"{h5_name}:/frames/{index:06d}/{name}"
        ET.indent(grid, level=3)
        return "      " + ET.tostring(grid, encoding="unicode").rstrip() + "\n"

    def _write_xdmf(self):
        """Rewrite the whole XDMF file from the in-memory frame list, atomically. Each frame's
        element is serialised once (frames do not change) and the file assembled from those."""
        while len(self._frame_xml_cache) < len(self._frames):
            self._frame_xml_cache.append(self._frame_xml(len(self._frame_xml_cache)))
        head = ('<?xml version="1.0" encoding="utf-8"?>\n<Xdmf Version="3.0">\n  <Domain>\n'
                '    <Grid Name="particles" GridType="Collection" CollectionType="Temporal"')
        tail = self._surface_xml() + "  </Domain>\n</Xdmf>\n"
        if self._frames:
            text = head + ">\n" + "".join(self._frame_xml_cache) + "    </Grid>\n" + tail
        else:
            text = head + " />\n" + tail
        tmp = self.xdmf_path + ".tmp"
        with open(tmp, "w", encoding="utf-8") as out:
            out.write(text)
        os.replace(tmp, self.xdmf_path)  # readers see either the old or the new file, never half of one
        self._xdmf_frames = len(self._frames)
        self._last_xdmf = _time.monotonic()


def _attribute_type(shape):
    """XDMF AttributeType for a per-particle array of this shape. ParaView takes the number of
    components from Dimensions anyway; the type only marks scalars/vectors/tensors as such."""
    if len(shape) == 1:
        return "Scalar"
    if len(shape) == 2 and shape[1] in (2, 3):
        return "Vector"
    if shape[1:] == (3, 3):
        return "Tensor"
    return "Matrix"


def read_frames(path) -> list:
    """Load every complete frame of a results file as [(time in s, {field name: array}), ...], in order;
    a frame's tables come as {table name: {column: array}} under their names.

    Only frames listed in "/frames/times" are returned, so a frame half-written by a killed run is skipped.
    """
    frames = []
    with h5py.File(path, "r") as f:
        group = f["frames"]
        for index, time in enumerate(group["times"][()]):
            frame = group[f"{index:06d}"]
            data = {}
            for name, item in frame.items():
                data[name] = {c: d[()] for c, d in item.items()} if isinstance(item, h5py.Group) else item[()]
            frames.append((float(time), data))
    return frames


def read_timeseries(path) -> dict:
    """Load all time series of a results file as {key: float64 array}; empty dict if none were written.

    Should a killed run have left one row only partly appended, all series are cut to the rows they share.
    """
    with h5py.File(path, "r") as f:
        series = {key: dset[()] for key, dset in f["timeseries"].items()}
    rows = min((len(v) for v in series.values()), default=0)
    return {key: values[:rows] for key, values in series.items()}

"""Sweeps: many runs of one case on dask.distributed, each in its own directory.

``Pool`` is the one code path for every sweep and threshold search (``sphimpact.limit``): a
LocalCluster of ``workers`` worker processes started here by default, or an existing cluster
reached at ``scheduler`` (a ``dask-scheduler`` address: the same code then runs on many machines;
the output directory must be on a file system the workers share). Each worker runs one case at a
time with OpenMP threads = the cores of its machine / the workers on that machine (or
``threads_per_worker``); since the core gives bit-identical results at any thread count, a run's
results do not depend on where, or next to what, it ran.

A run is its case's parameters: the ``--set`` values and the varied ones. Its directory is named
after the varied values (``v_impact=250``) and holds ``request.json`` (the parameters asked for),
then the case's usual output, ``summary.json`` last. A run whose directory has a summary.json and the
same request.json (compared as resolved values, so a default given explicitly is the same run) is
finished: a sweep started again reuses it (a killed sweep resumes where it stopped). A run that
raises is recorded as ``failed`` with its error (its directory keeps ``error.txt``) and does not stop
the others; a restarted sweep tries it again.

Checkpoints (``checkpoint_every``, the CLI's ``--checkpoint-every``): each run writes its
``checkpoint.h5`` at that interval (``sphimpact.checkpoint``); a run that did not finish (its worker
killed, the sweep stopped) and left one is continued from it when the sweep is started again, bit
for bit as if never stopped (``resumed_from_step`` in its record). A checkpoint of other parameters,
or one this build cannot read, is removed and the run starts over (``restarted`` says why).

One ``--out`` holds one search's runs: a directory this search would write that holds a request of
other parameters, or a sweep.json / limit.json written with other fixed values, is refused in one
line naming the parameter (``check_sweep``, ``check_runs``) before any run starts, so two searches
with different ``--set`` never overwrite each other.

``DIR/sweep.json`` (``sweep``): the case, the varied values, the fixed ones, and one record per run
in grid order (``name``, ``directory``, ``parameters``, ``status`` ``done``/``failed``, ``reused``,
``resumed_from_step``, ``results`` (summary.json's) or ``error``); rewritten after every run that ends.
"""
from __future__ import annotations

import itertools
import json
import logging
import os
import re
import subprocess
import time
import traceback
from contextlib import contextmanager

from . import checkpoint as ck
from .cases import ParameterError, get_case
from .cases.common.base import json_safe, spelled

# Parameters that do not change a run's results (so they are not part of its identity).
NOT_IDENTITY = ("threads",)


def run_name(varied: dict) -> str:
    """A run's directory name from its varied values, ``key=value`` joined by ``,`` (file-safe)."""
    text = ",".join(f"{k}={spelled(v)}" for k, v in varied.items()) or "run"
    return "".join(ch if ch.isalnum() or ch in "=,.+-_" else "_" for ch in text)


def parse_values(case, spec: str) -> tuple[str, list]:
    """``KEY=V1,V2,...`` or ``KEY=START:STOP:COUNT`` (COUNT evenly spaced values, both ends
    included) into the key and its checked values; ParameterError (one line) otherwise."""
    if "=" not in spec:
        raise ParameterError(f"--vary: expected KEY=V1,V2,... or KEY=START:STOP:COUNT, got {spec!r}")
    key, raw = (s.strip() for s in spec.split("=", 1))
    par = case.parameter(key)
    if raw.count(":") == 2 and par.type in (int, float):
        start, stop, count = raw.split(":")
        try:
            n = int(count)
        except ValueError:
            raise ParameterError(f"--vary {key}: COUNT must be an integer >= 2, got {count!r}") from None
        if n < 2:
            raise ParameterError(f"--vary {key}: COUNT must be an integer >= 2, got {count!r}")
        a, b = par.parse(start), par.parse(stop)
        items = [a + (b - a) * j / (n - 1) for j in range(n)]
        if par.type is int:
            items = sorted(set(round(v) for v in items))
    else:
        items = [s.strip() for s in raw.split(",") if s.strip()]
    if not items:
        raise ParameterError(f"--vary {key}: no values given")
    values = [par.parse(v) for v in items]
    if len(set(values)) != len(values):
        raise ParameterError(f"--vary {key}: values repeat: {raw}")
    return key, values


def grid(varied: dict[str, list]) -> list[dict]:
    """Every combination of the varied values, the last key fastest."""
    keys = list(varied)
    return [dict(zip(keys, combo)) for combo in itertools.product(*(varied[k] for k in keys))]


def write_json(path: str, data: dict) -> None:
    """Write atomically (a temporary file renamed over the old), so a killed sweep leaves the last
    complete version."""
    tmp = f"{path}.tmp{os.getpid()}"
    with open(tmp, "w") as f:
        json.dump(json_safe(data), f, indent=2, sort_keys=True, allow_nan=False)
    os.replace(tmp, path)


def _identity(parameters: dict) -> dict:
    return {k: v for k, v in parameters.items() if k not in NOT_IDENTITY}


def read_json(path: str) -> dict | None:
    """The JSON object in the file at path, or None (missing, unreadable, not an object)."""
    try:
        with open(path) as f:
            data = json.load(f)
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def difference(case, ours: dict, theirs: dict, free=()) -> tuple | None:
    """The first parameter, other than ``free`` and NOT_IDENTITY, whose value differs between two
    runs' overrides once each is resolved against the case's defaults: (key, ours, theirs), or None.
    An override of theirs the case refuses (another case's parameter) is a difference, ours None."""
    mine, other = case.resolve(ours), case.resolve()
    for key, value in theirs.items():
        try:
            other[key] = case.parameter(key).parse(value)
        except ParameterError:
            return key, mine.get(key), value
    for key, value in mine.items():
        if key not in free and key not in NOT_IDENTITY and other[key] != value:
            return key, value, other[key]
    return None


def refuse_difference(case, ours: dict, theirs: dict, free, where: str) -> None:
    """ParameterError (one line, naming the parameter) if the runs at ``where`` were asked with other
    values than ours (``difference``)."""
    diff = difference(case, ours, theirs, free)
    if diff is not None:
        key, mine, other = diff
        mine = "not a parameter of this case" if mine is None else spelled(mine)
        raise ParameterError(f"{key}: {mine} in this search, {spelled(other)} in the runs already in {where} "
                             f"(another search); give another --out")


def check_runs(case, out_dir: str, requests: list[tuple[str, dict]]) -> None:
    """ParameterError (one line) if a run directory a request would write already holds a run of
    other parameters (its request.json), before any run starts; nothing is changed."""
    for name, parameters in requests:
        asked = read_json(os.path.join(out_dir, name, "request.json"))
        if asked is not None:
            refuse_difference(case, parameters, asked, (), os.path.join(out_dir, name))


def check_record(case, path: str, fixed: dict, free=(), expect: dict | None = None) -> None:
    """ParameterError (one line) if the search record at ``path`` (sweep.json, limit.json) is of
    another case, of other ``expect`` settings (e.g. the searched parameter), or was run with other
    fixed values outside ``free`` and the keys it varied itself."""
    doc = read_json(path)
    if doc is None:
        return
    if doc.get("case") != case.name:
        raise ParameterError(f"case: {path} is a search of case {doc.get('case')!r}, not {case.name!r}; "
                             f"give another --out")
    for key, value in (expect or {}).items():
        if doc.get(key) != value:
            raise ParameterError(f"--{key}: {path} is a search of {key} {doc.get(key)!r}, not {value!r}; "
                                 f"give another --out")
    theirs_free = set(doc.get("vary") or ()) | ({doc["param"]} if doc.get("param") else set())
    refuse_difference(case, fixed, doc.get("set") or {}, set(free) | theirs_free, path)


def sweep_requests(varied: dict[str, list], fixed: dict) -> list[tuple[str, dict]]:
    """The sweep's runs in grid order: (directory name, parameters)."""
    return [(run_name(point), {**fixed, **point}) for point in grid(varied)]


def check_sweep(case_name: str, out_dir: str, varied: dict[str, list], fixed: dict | None = None) -> None:
    """A sweep of these values may write to out_dir: ParameterError (one line) if its sweep.json or
    a run directory it would write belongs to another search (module docstring)."""
    case = get_case(case_name)
    fixed = dict(fixed or {})
    check_record(case, os.path.join(out_dir, "sweep.json"), fixed, free=set(varied))
    check_runs(case, out_dir, sweep_requests(varied, fixed))


def finished(run_dir: str, parameters: dict, case) -> dict | None:
    """The summary of a finished run of these parameters of ``case`` in run_dir, else None (the
    requests compared as resolved values)."""
    asked = read_json(os.path.join(run_dir, "request.json"))
    summary = read_json(os.path.join(run_dir, "summary.json"))
    if asked is None or summary is None:
        return None
    try:
        return summary if difference(case, parameters, asked) is None else None
    except ParameterError:
        return None


def _restart(case, params: dict, run_dir: str, every) -> tuple:
    """(Restart or None, step resumed from or None, why a checkpoint was not used or None): the
    run's checkpoint.h5 continued if it is of these parameters and readable, else removed."""
    path = os.path.join(run_dir, ck.FILE_NAME)
    if not os.path.isfile(path):
        return (ck.Restart(every=every) if every is not None else None), None, None
    try:
        run = ck.read_run(path)
        saved = run.get("params") or {}
        if run.get("case") != case.name or difference(case, params, saved) is not None:
            raise ValueError(f"checkpoint: {path} is of other parameters")
        if every is None and run.get("every"):
            every = ck.parse_interval(run["every"])  # checkpoints go on as the run was started
        step = ck.read_step(path)
    except (ValueError, KeyError, OSError) as e:  # not a checkpoint of this run: start over
        os.remove(path)
        return (ck.Restart(every=every) if every is not None else None), None, str(e)
    return ck.Restart(every=every, resume=path), step, None


def _execute(case, params: dict, overrides: dict, run_dir: str, restart, ranks: int) -> dict:
    """The run's summary: in this process, or with ``ranks`` > 1 on that many MPI ranks
    (``mpirun -n ranks python -m sphimpact run``, launch.py), whose summary.json is then read back."""
    if ranks <= 1:
        return case.execute(params, run_dir, quiet=True, restart=restart)
    from . import launch
    if restart is not None and restart.resume is not None:
        args = ["run", "--resume", run_dir]  # (the checkpoint keeps the parameters)
    else:
        sets = [a for k, v in overrides.items() for a in ("--set", f"{k}={spelled(v)}")]
        args = ["run", case.name, "--out", run_dir] + sets
    if restart is not None and restart.every is not None:
        args += ["--checkpoint-every", str(restart.every)]
    done = launch.run_captured(ranks, args + ["--quiet"])
    if done.returncode != 0:
        lines = [line for line in done.stderr.splitlines() if line.startswith("sphimpact:")] or done.stderr.splitlines()
        message = re.sub(r"^sphimpact: (rank \d+: )?(error: )?", "", lines[-1] if lines else "")
        if message.startswith("checkpoint:"):  # the core refused the checkpoint: execute_run starts over
            raise ValueError(message)
        raise RuntimeError(f"{message} (on {ranks} ranks, mpirun's exit status {done.returncode})")
    summary = read_json(os.path.join(run_dir, "summary.json"))
    if summary is None:
        raise RuntimeError(f"the run on {ranks} ranks wrote no summary.json in {run_dir}")
    return summary


def execute_run(case_name: str, parameters: dict, run_dir: str, threads_by_worker: dict | None = None,
                every=None, ranks_per_run: int = 1) -> dict:
    """One run, on a worker: the case with ``parameters`` (overrides of its defaults) in run_dir,
    writing checkpoints at ``every`` (a ``checkpoint.Interval``; None: none) and continued from the
    checkpoint an unfinished run left there; on ``ranks_per_run`` MPI ranks (each with the
    worker's threads / ranks_per_run, at least 1). Returns its record; an exception becomes a
    ``failed`` record (and error.txt)."""
    started = time.perf_counter()
    os.makedirs(run_dir, exist_ok=True)
    for stale in ("summary.json", "error.txt"):
        if os.path.exists(os.path.join(run_dir, stale)):
            os.remove(os.path.join(run_dir, stale))
    write_json(os.path.join(run_dir, "request.json"), _identity(parameters))
    overrides = dict(parameters)
    threads = _threads_here(threads_by_worker)
    if threads and ranks_per_run > 1:
        threads = max(1, threads // ranks_per_run)  # the worker's share of cores, split among its ranks
    if threads and "threads" not in overrides:
        overrides["threads"] = threads
    record = {"status": "done", "results": None, "error": None, "threads": threads, "resumed_from_step": None,
              "restarted": None, "checkpoint_every": str(every) if every is not None else None}
    try:
        case = get_case(case_name)
        params = case.resolve(overrides)
        restart, record["resumed_from_step"], record["restarted"] = _restart(case, params, run_dir, every)
        try:
            summary = _execute(case, params, overrides, run_dir, restart, ranks_per_run)
        except ValueError as e:
            if restart is None or restart.resume is None or not str(e).startswith("checkpoint:"):
                raise
            # The core refused the checkpoint (another build's format, another set-up): start over.
            os.remove(restart.resume)
            record.update(resumed_from_step=None, restarted=str(e))
            summary = _execute(case, params, overrides, run_dir,
                               ck.Restart(every=restart.every) if restart.every else None, ranks_per_run)
        record["results"] = summary["results"]
    except Exception as e:  # the run's own failure: recorded, the sweep goes on
        record.update(status="failed", error=f"{type(e).__name__}: {e}")
        with open(os.path.join(run_dir, "error.txt"), "w") as f:
            f.write(traceback.format_exc())
    record["run_seconds"] = time.perf_counter() - started
    return record


def _threads_here(threads_by_worker: dict | None) -> int:
    if not threads_by_worker:
        return 0
    try:
        from distributed import get_worker
        return int(threads_by_worker.get(get_worker().address, 0))
    except (ImportError, ValueError):
        return 0


class Pool:
    """Runs of one case on a dask.distributed cluster (``open_pool`` makes one). ``run`` takes run
    requests ``(name, parameters)`` and returns their records in the same order."""

    def __init__(self, client, case_name: str, out_dir: str, threads_by_worker: dict, progress: bool = False,
                 checkpoint_every=None, ranks_per_run: int = 1):
        self.client, self.case_name, self.out_dir = client, case_name, out_dir
        self.ranks_per_run = ranks_per_run  # MPI ranks each run is started on (1: in the worker itself)
        self.threads_by_worker = threads_by_worker
        self.checkpoint_every = checkpoint_every  # a checkpoint.Interval handed to every run, or None
        self.progress = progress
        self.bar = None

    @property
    def workers(self) -> int:
        return len(self.threads_by_worker)

    def start_progress(self, total: int, desc: str = "runs") -> None:
        if self.progress:
            from .progress import progress_bar
            self.bar = progress_bar(total, desc=desc, unit="run")

    def grow_progress(self, total: int) -> None:
        if self.bar is not None and total > self.bar.total:
            self.bar.total = total
            self.bar.refresh()

    def close_progress(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None

    def run(self, requests: list[tuple[str, dict]], on_record=None) -> list[dict]:
        """Each request's record, finished runs reused, unfinished ones continued from their
        checkpoint. ``on_record(i, record)`` is called as each one ends (reused ones first).
        ParameterError (one line), before any run, if a request's directory holds a run of other
        parameters."""
        from distributed import as_completed
        case = get_case(self.case_name)
        check_runs(case, self.out_dir, requests)
        records: list[dict | None] = [None] * len(requests)
        pending = {}
        for i, (name, parameters) in enumerate(requests):
            run_dir = os.path.join(self.out_dir, name)
            base = {"name": name, "directory": os.path.relpath(run_dir, self.out_dir), "parameters": parameters}
            summary = finished(run_dir, parameters, case)
            if summary is not None:
                records[i] = {**base, "status": "done", "reused": True, "results": summary["results"],
                              "error": None, "resumed_from_step": None}
                self._ended(i, records[i], on_record)
                continue
            future = self.client.submit(execute_run, self.case_name, parameters, run_dir, self.threads_by_worker,
                                        self.checkpoint_every, self.ranks_per_run, pure=False,
                                        key=f"sphimpact-{name}-{time.time_ns()}")
            pending[future] = (i, base)
        for future in as_completed(list(pending)):
            i, base = pending[future]
            try:
                result = future.result()
            except Exception as e:  # the worker itself died (killed, out of memory): the sweep goes on
                result = {"status": "failed", "results": None, "error": f"worker lost: {type(e).__name__}: {e}"}
            records[i] = {**base, "reused": False, **result}
            self._ended(i, records[i], on_record)
        return records

    def _ended(self, i: int, record: dict, on_record) -> None:
        if self.bar is not None:
            self.bar.update(1)
        if on_record is not None:
            on_record(i, record)


def _local_cluster(workers: int, memory_limit):
    from distributed import LocalCluster
    # The scheduler's HTTP server (health and metrics; no dashboard) on a free local port: its default,
    # 8787, is taken by any other cluster on the machine, another sweep's included.
    return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address="127.0.0.1:0",
                        scheduler_kwargs={"dashboard": False}, silence_logs=logging.ERROR,
                        memory_limit=memory_limit)


def threads_per_worker(client, fixed: int | None = None) -> dict:
    """OpenMP threads for each worker address: ``fixed``, or its machine's cores / the workers on
    that machine (at least 1)."""
    workers = client.scheduler_info()["workers"]
    if fixed:
        return {addr: int(fixed) for addr in workers}
    cores = client.run(os.cpu_count)
    per_host: dict[str, int] = {}
    for info in workers.values():
        per_host[info["host"]] = per_host.get(info["host"], 0) + 1
    return {addr: max(1, (cores.get(addr) or 1) // per_host[info["host"]]) for addr, info in workers.items()}


def checkpoint_interval(value):
    """A run's checkpoint interval from ``--checkpoint-every``'s text (or an Interval, or None);
    ParameterError (one line naming the option) for a bad one."""
    if value is None or isinstance(value, ck.Interval):
        return value
    try:
        return ck.parse_interval(value)
    except ValueError as e:
        raise ParameterError(str(e)) from None


@contextmanager
def open_pool(case_name: str, out_dir: str, workers: int | None = None, scheduler: str | None = None,
              threads: int | None = None, progress: bool = False, memory_limit="auto", checkpoint_every=None,
              ranks_per_run: int = 1):
    """A Pool on a LocalCluster of ``workers`` processes (default: the machine's cores / ranks_per_run),
    or on the cluster at ``scheduler``; closed (the LocalCluster shut down) on exit. ``checkpoint_every``:
    each run's checkpoint interval (``checkpoint.parse_interval``'s text or an ``Interval``; None: none).
    ``ranks_per_run``: each run on that many MPI ranks of its worker's machine (an integer >= 1)."""
    from .launch import parse_ranks
    ranks_per_run = parse_ranks(ranks_per_run, "--ranks-per-run")
    from distributed import Client
    get_case(case_name)
    every = checkpoint_interval(checkpoint_every)
    os.makedirs(out_dir, exist_ok=True)
    cluster = None
    if scheduler:
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError, ValueError) as e:
            raise ParameterError(f"--scheduler: cannot connect to {scheduler}: {e}") from None
    else:
        n = workers or max(1, (os.cpu_count() or 1) // ranks_per_run)
        cluster = _local_cluster(n, memory_limit)
        client = Client(cluster)
    try:
        if not client.scheduler_info()["workers"]:
            client.wait_for_workers(1, timeout=60)
        yield Pool(client, case_name, out_dir, threads_per_worker(client, threads), progress, every, ranks_per_run)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def sweep(pool: Pool, varied: dict[str, list], fixed: dict | None = None) -> dict:
    """Run the grid of ``varied`` values (each with the ``fixed`` ones) on the pool; returns what
    DIR/sweep.json holds (written after every run)."""
    fixed = dict(fixed or {})
    case = get_case(pool.case_name)
    requests = sweep_requests(varied, fixed)
    for _, parameters in requests:
        case.resolve(parameters)  # every value checked before anything runs
    check_sweep(case.name, pool.out_dir, varied, fixed)
    started = time.perf_counter()
    every = pool.checkpoint_every
    doc = {"case": pool.case_name, "vary": varied, "set": fixed, "workers": pool.workers,
           "checkpoint_every": str(every) if every is not None else None,
           "threads_per_worker": sorted(set(pool.threads_by_worker.values())), "ranks_per_run": pool.ranks_per_run,
           "runs": [None] * len(requests)}
    path = os.path.join(pool.out_dir, "sweep.json")

    def on_record(i: int, record: dict) -> None:
        doc["runs"][i] = record
        doc["wall_seconds"] = time.perf_counter() - started
        write_json(path, {**doc, "runs": [r for r in doc["runs"] if r is not None]})

    pool.start_progress(len(requests))
    try:
        pool.run(requests, on_record)
    finally:
        pool.close_progress()
    doc["wall_seconds"] = time.perf_counter() - started
    doc["failed"] = sum(r["status"] == "failed" for r in doc["runs"])
    write_json(path, doc)
    return doc

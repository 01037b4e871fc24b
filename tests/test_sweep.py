"""Sweeps and threshold searches on a real dask.distributed LocalCluster (sphimpact.sweep,
sphimpact.limit), on the spall case at a coarse spacing (about a second a run), whose threshold
velocity has a closed form: 2 sigma_f / (rho c_L)."""
import json
import os
import signal
import subprocess
import sys
import time

import pytest

from sphimpact import limit as lm, sweep as sw
from sphimpact.cases import ParameterError, get_case
from sphimpact.cases.spall import theory

COARSE = {"dx": 0.0005, "frames": 2}


@pytest.fixture(autouse=True)
def passive_openmp(monkeypatch):
    """Workers inherit this: OpenMP threads that wait without spinning, so that a two-thread run
    next to other work on a small machine is not slowed many times over."""
    monkeypatch.setenv("OMP_WAIT_POLICY", "passive")
TIMING = ("seconds", "per_second")


def load(path) -> dict:
    with open(path) as f:
        return json.load(f)


def physics(results: dict) -> str:
    """The results without the wall-time figures, as text (NaN equal to NaN)."""
    return json.dumps({k: v for k, v in results.items() if not any(t in k for t in TIMING)}, sort_keys=True)


def test_run_names_and_values():
    case = get_case("spall")
    assert sw.run_name({"v_impact": 150.0, "dx": 0.0005}) == "v_impact=150,dx=0.0005"
    assert sw.parse_values(case, "v_impact=100,150") == ("v_impact", [100.0, 150.0])
    assert sw.parse_values(case, "v_impact=100:200:3") == ("v_impact", [100.0, 150.0, 200.0])
    assert sw.grid({"a": [1, 2], "b": [3, 4]}) == [{"a": 1, "b": 3}, {"a": 1, "b": 4}, {"a": 2, "b": 3},
                                                   {"a": 2, "b": 4}]
    for spec, msg in (("v_impact", "expected KEY="), ("speed=1,2", "speed: unknown parameter"),
                      ("v_impact=-5,10", "v_impact: must be > 0"), ("v_impact=1:2:1", "COUNT"),
                      ("v_impact=10,10", "repeat")):
        with pytest.raises(ParameterError, match=msg):
            sw.parse_values(case, spec)


def test_sweep_records_every_run_and_a_failure_does_not_stop_it(tmp_path):
    out = str(tmp_path)
    # width=0.002 is refused by the case's own set-up (too narrow): that run fails, the others go on.
    with sw.open_pool("spall", out, workers=2) as pool:
        doc = sw.sweep(pool, {"v_impact": [100.0, 140.0], "width": [0.002, 0.0]}, COARSE)
    runs = {r["name"]: r for r in doc["runs"]}
    assert list(runs) == ["v_impact=100,width=0.002", "v_impact=100,width=0", "v_impact=140,width=0.002",
                          "v_impact=140,width=0"]
    assert doc["failed"] == 2
    for name, r in runs.items():
        if "width=0.002" in name:
            assert r["status"] == "failed" and "width: too narrow" in r["error"]
            assert os.path.exists(os.path.join(out, name, "error.txt"))
        else:
            assert r["status"] == "done" and r["results"]["energy_error"] < 0.01
            assert os.path.exists(os.path.join(out, name, "summary.json"))
    assert not runs["v_impact=100,width=0"]["results"]["spalled"]
    assert runs["v_impact=140,width=0"]["results"]["spalled"]
    on_disk = load(os.path.join(out, "sweep.json"))
    assert [r["status"] for r in on_disk["runs"]] == [r["status"] for r in doc["runs"]]


def test_results_do_not_depend_on_the_workers(tmp_path):
    """One worker (two OpenMP threads a run) and two (one each): the same figures, to the bit."""
    docs = []
    for n in (1, 2):
        with sw.open_pool("spall", str(tmp_path / f"w{n}"), workers=n) as pool:
            assert pool.workers == n and set(pool.threads_by_worker.values()) == {max(1, os.cpu_count() // n)}
            docs.append(sw.sweep(pool, {"v_impact": [110.0, 130.0, 150.0]}, COARSE))
    for a, b in zip(*(d["runs"] for d in docs)):
        assert physics(a["results"]) == physics(b["results"])


def test_limit_brackets_the_spall_threshold_with_one_and_two_workers(tmp_path):
    """The same k: the same values run and the same limit with one or two workers; the limit near
    the 1D elastic threshold (the coarse spacing's ramped fronts put it some 10 % low)."""
    docs = []
    for n in (1, 2):
        with sw.open_pool("spall", str(tmp_path / f"w{n}"), workers=n, threads=1) as pool:
            docs.append(lm.find_limit(pool, "v_impact", 80.0, 160.0, "spalled", COARSE, tol=0.02, k=2))
    a, b = docs
    assert [r["value"] for r in a["runs"]] == [r["value"] for r in b["runs"]]
    assert a["limit"] == b["limit"] and a["bracket"] == b["bracket"]
    assert a["converged"] and a["monotone"] and a["bracket"][1] - a["bracket"][0] <= 0.02 * a["limit"]
    v_th = theory(get_case("spall").derive(get_case("spall").resolve({**COARSE, "v_impact": 100.0})))[
        "threshold_velocity"]
    assert 0.8 * v_th < a["limit"] < 1.05 * v_th
    assert "recht_ipson" not in a                       # spall reports no residual velocity
    assert os.path.exists(tmp_path / "w1" / "limit_outcome.png")
    on_disk = load(tmp_path / "w2" / "limit.json")
    assert on_disk["limit"] == b["limit"] and on_disk["complete"]


def test_limit_refuses_a_key_that_is_not_true_false_before_any_run(tmp_path):
    allowed = r"\(allowed: spalled, separated\)"
    with sw.open_pool("spall", str(tmp_path), workers=1, threads=1) as pool:
        with pytest.raises(ParameterError, match="--outcome: 'spall_time' is not a true/false summary key of case "
                                                 "'spall' " + allowed):
            lm.find_limit(pool, "v_impact", 100.0, 150.0, "spall_time", COARSE)
        with pytest.raises(ParameterError, match="--outcome: 'perforated' is not a true/false .*" + allowed):
            lm.find_limit(pool, "v_impact", 100.0, 150.0, "perforated", COARSE)
        with pytest.raises(ParameterError, match="--param: kernel is not a numeric"):
            lm.find_limit(pool, "kernel", 100.0, 150.0, "spalled", COARSE)
    assert os.listdir(tmp_path) == []  # no run was started, no limit.json written


def test_cli_limit_refuses_a_mistyped_outcome_before_any_run(tmp_path):
    started = time.perf_counter()
    proc = _cli("limit", "spall", "--param", "v_impact", "--lo", "100", "--hi", "150", "--outcome", "spaled",
                "--workers", "1", "--out", str(tmp_path / "limit"))
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 2 and len(err.strip().splitlines()) == 1
    assert "--outcome: 'spaled' is not a true/false summary key of case 'spall' (allowed: spalled, separated)" in err
    assert not (tmp_path / "limit").exists() and time.perf_counter() - started < 30  # no cluster, no run


def _cli(*args, **kw):
    env = {**os.environ, "OMP_WAIT_POLICY": "passive"}
    return subprocess.Popen([sys.executable, "-m", "sphimpact", *args], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kw)


def test_a_killed_sweep_resumes_without_redoing_finished_runs(tmp_path):
    out = str(tmp_path / "sweep")
    args = ["sweep", "spall", "--vary", "v_impact=100:160:6", "--set", "dx=0.0005", "--set", "frames=2",
            "--workers", "1", "--threads-per-worker", "1", "--out", out, "--quiet"]
    proc = _cli(*args, start_new_session=True)
    done = []
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(done) < 2:
        time.sleep(0.2)
        try:
            done = [r for r in load(os.path.join(out, "sweep.json"))["runs"] if r["status"] == "done"]
        except (OSError, ValueError):
            pass
    os.killpg(proc.pid, signal.SIGKILL)  # the CLI, its scheduler and its worker, mid-sweep
    proc.communicate()
    assert 2 <= len(done) < 6
    stamps = {r["name"]: os.path.getmtime(os.path.join(out, r["name"], "summary.json")) for r in done}
    proc = _cli(*args)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    doc = load(os.path.join(out, "sweep.json"))
    assert len(doc["runs"]) == 6 and all(r["status"] == "done" for r in doc["runs"])
    reused = {r["name"] for r in doc["runs"] if r["reused"]}
    assert set(stamps) <= reused
    for name, stamp in stamps.items():
        assert os.path.getmtime(os.path.join(out, name, "summary.json")) == stamp


@pytest.mark.parametrize("args, message", [
    (["sweep", "spall", "--vary", "v_impact=1,2", "--workers", "0"], "--workers: must be an integer >= 1"),
    (["sweep", "spall", "--vary", "v_impact=1,2", "--set", "v_impact=3"], "--vary: v_impact is also given"),
    (["sweep", "spall", "--vary", "nonsense=1"], "nonsense: unknown parameter"),
    (["sweep", "nocase", "--vary", "v_impact=1"], "case: unknown case"),
    (["limit", "spall", "--param", "v_impact", "--lo", "200", "--hi", "100", "--outcome", "spalled"],
     "--lo: must be below --hi"),
    (["limit", "spall", "--param", "v_impact", "--lo", "-1", "--hi", "100", "--outcome", "spalled"],
     "--lo: v_impact: must be > 0"),
    (["limit", "spall", "--param", "v_impact", "--lo", "1", "--hi", "100", "--outcome", "spalled", "--tol", "2"],
     "--tol: must be in"),
    (["limit", "spall", "--param", "v_impact", "--lo", "1", "--hi", "100", "--outcome", "spalled",
      "--scheduler", "tcp://127.0.0.1:1", "--quiet"], "--scheduler: cannot connect"),
])
def test_cli_bad_input_is_one_line_and_status_2(args, message, tmp_path):
    proc = _cli(*args, "--out", str(tmp_path))
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 2, err
    assert message in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_cli_limit_without_a_flip_exits_4(tmp_path):
    proc = _cli("limit", "spall", "--param", "v_impact", "--lo", "10", "--hi", "20", "--outcome", "spalled",
                "--max-widen", "0", "--set", "dx=0.0005", "--set", "frames=2", "--workers", "1",
                "--threads-per-worker", "1", "--quiet",
                "--out", str(tmp_path))
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 4 and "outcome the same" in err and len(err.strip().splitlines()) == 1

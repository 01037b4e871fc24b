"""The benchmark script (benchmarks/bench.py) keeps working: a tiny run writes a complete bench.json,
and the PySPH comparison is skipped with a message when PySPH is absent."""
import json
import os
import statistics
import sys


BENCH = os.path.join(os.path.dirname(__file__), os.pardir, "benchmarks")
sys.path.insert(0, BENCH)
import bench  # noqa: E402


def test_tiny_run_writes_every_figure(tmp_path, capsys):
    out = tmp_path / "bench.json"
    rc = bench.main(["--workloads", "plate-10,pysph-plate-tl", "--threads", "1,2", "--reps", "2", "--steps", "20",
                     "--no-pysph", "--no-period", "--no-cli", "--out", str(out)])
    assert rc == 0
    d = json.loads(out.read_text())
    assert {r["workload"] for r in d["results"]} == {"plate-10", "pysph-plate-tl"}
    for r in d["results"]:
        assert r["particles"] == {"plate-10": 1040, "pysph-plate-tl": 1593}[r["workload"]]
        assert r["particle_steps_per_s"] > 0 and len(r["particle_steps_per_s_all"]) == 2
        assert 0.0 <= r["neighbour_search_share"] <= 1.0
        assert 0 < r["peak_memory_per_particle_B"] < 20_000
        assert r["simulated_s_per_wall_s"] > 0
    assert set(d["two_thread_speedup"]) == {"plate-10", "pysph-plate-tl"}
    assert set(d["machine_ceiling_two_thread_speedup"]) == {"plate-10", "pysph-plate-tl"}
    for r in d["results"]:
        if r["threads"] == 2:
            assert len(r["machine_ceiling_speedup_all"]) == 2 and r["speedup_best_rounds"] > 0
        else:  # the probe's one-thread time in the same rounds, beside the workload's repetitions
            assert len(r["machine_probe_one_thread_s_all"]) == 2 and min(r["machine_probe_one_thread_s_all"]) > 0
    assert d["machine"]["cpus"] >= 1
    assert "plate-10" in capsys.readouterr().out  # the table


def test_plate_cost_spread_is_also_timed_round_robin(tmp_path):
    out = tmp_path / "bench.json"
    rc = bench.main(["--workloads", "plate-10,plate-20", "--threads", "1", "--reps", "3", "--steps", "10",
                     "--no-pysph", "--no-period", "--no-ceiling", "--no-cli", "--out", str(out)])
    assert rc == 0
    d = json.loads(out.read_text())
    s = d["cost_spread_interleaved"]
    assert s["workloads"] == ["plate-10", "plate-20"]
    rates = s["particle_steps_per_s_all"]
    assert all(len(rates[n]) == 3 and min(rates[n]) > 0 for n in s["workloads"])
    per_round = [max(rates[n][r] for n in rates) / min(rates[n][r] for n in rates) for r in range(3)]
    assert s["plate_max_over_min_per_round"] == per_round and all(x >= 1.0 for x in per_round)
    assert s["plate_max_over_min"] == sorted(per_round)[1]
    assert "long_plate_10_over_plate_10" not in s  # only with long-plate-10 among the workloads


def test_command_line_runs_are_timed_wall_to_wall(tmp_path, capsys):
    out = tmp_path / "bench.json"
    rc = bench.main(["--workloads", "plate-10", "--threads", "1", "--reps", "2", "--steps", "10", "--no-pysph",
                     "--no-period", "--no-ceiling", "--no-spread", "--cli-t-end", "0.001", "--cli-dx", "default,0.004",
                     "--out", str(out)])
    assert rc == 0
    cli = json.loads(out.read_text())["command_line"]
    assert cli["command"][:5] == ["python", "-m", "sphimpact", "run", "oscillating-plate"] and cli["threads"] == 1
    ref, coarse = cli["runs"]["default"], cli["runs"]["0.004"]
    assert ref["particles"] == 1040 and coarse["particles"] < ref["particles"]
    for r in (ref, coarse):
        assert r["steps"] > 0 and len(r["wall_s_all"]) == 2
        assert r["particle_steps_per_s"] == statistics.median(r["particle_steps_per_s_all"])
        # Wall to wall holds the run's own stepping and more (start-up, output, the figure).
        assert all(0 < s < w for s, w in zip(r["stepping_s_all"], r["wall_s_all"]))
    assert len(coarse["cost_per_particle_step_over_default_dx_all"]) == 2
    assert coarse["cost_per_particle_step_over_default_dx"] > 0
    assert "command line, dx default" in capsys.readouterr().out


def test_pysph_absent_is_a_message_not_a_failure(monkeypatch):
    monkeypatch.setattr(bench, "PYSPH_PYTHON", "/nonexistent/python3")
    assert "not found" in bench.pysph_available()


def test_unknown_workload_is_a_one_line_error(capsys):
    assert bench.main(["--workloads", "nope"]) == 2
    assert "unknown workload" in capsys.readouterr().err


def test_pysph_particles_are_pysph_s_count():
    from workloads import pysph_particles
    plate, wall = pysph_particles()
    assert (len(plate), len(wall)) == (1386, 207)  # what PySPH's example reports


def test_machine_ceiling_is_measured_beside_the_two_thread_figures(tmp_path):
    exe, why = bench.build_ceiling(str(tmp_path))
    assert why is None, why
    rounds = bench.ceiling_rounds(exe, rounds=2)  # (two-thread speed-up, one-thread seconds) per round
    assert len(rounds) == 2 and all(0.5 < s < 4.0 for s, _ in rounds)  # two cores: about 2, never 4
    assert all(t > 0.0 for _, t in rounds)


def test_ceiling_without_a_compiler_is_a_message(tmp_path, monkeypatch):
    monkeypatch.setenv("CXX", "/nonexistent/g++")
    exe, why = bench.build_ceiling(str(tmp_path))
    assert exe is None and "no C++ compiler" in why


def test_bitcheck_compare_finds_changed_bits_and_thread_differences(tmp_path, capsys):
    import numpy as np
    import bitcheck
    x = np.linspace(0.0, 1.0, 7)
    same = {"run/1/position": x, "run/2/position": x.copy()}
    np.savez(tmp_path / "a.npz", **same)
    np.savez(tmp_path / "b.npz", **same)
    assert bitcheck.compare(str(tmp_path / "a.npz"), str(tmp_path / "b.npz")) == 0
    y = x.copy()
    y[3] = np.nextafter(y[3], 2.0)  # one bit of one value
    np.savez(tmp_path / "c.npz", **{"run/1/position": y, "run/2/position": y})
    assert bitcheck.compare(str(tmp_path / "a.npz"), str(tmp_path / "c.npz")) == 1
    np.savez(tmp_path / "d.npz", **{"run/1/position": x, "run/2/position": y})
    assert bitcheck.compare(str(tmp_path / "a.npz"), str(tmp_path / "d.npz")) == 1
    out = capsys.readouterr().out
    assert "thread counts differ: ['run/position']" in out

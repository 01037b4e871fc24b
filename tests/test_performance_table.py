"""benchmarks/performance_table.py: the table of docs/performance.md is generated from bench.json.
A small synthetic bench.json gives the expected rows, and the committed docs/performance.md block is
exactly what the script makes of the committed benchmarks/bench.json (so the doc cannot go stale)."""
import json
import os
import sys

import pytest

ROOT = os.path.join(os.path.dirname(__file__), os.pardir)
sys.path.insert(0, os.path.join(ROOT, "benchmarks"))
import performance_table as pt  # noqa: E402

SYNTHETIC = {
    "machine": {"cpus": 2, "model_name": "Test CPU", "python": "3.11.0", "commit": "0000000"},
    "results": [
        {"workload": "plate-10", "note": "oscillating plate, H/dx = 10", "threads": 1, "particles": 1040,
         "particle_steps_per_s": 3.0e6, "particle_steps_per_s_all": [2.5e6, 3.0e6, 3.25e6],
         "simulated_s_per_wall_s": 0.0412, "peak_memory_per_particle_B": 1500.4,
         "machine_probe_one_thread_s_all": [0.25, 0.30, 0.26]},
        {"workload": "plate-10", "note": "oscillating plate, H/dx = 10", "threads": 2, "particles": 1040,
         "particle_steps_per_s": 5.4e6, "particle_steps_per_s_all": [4.5e6, 5.4e6, 6.0e6],
         "simulated_s_per_wall_s": 0.074, "peak_memory_per_particle_B": 1500.4,
         "speedup_over_first_thread_count": 1.8, "speedup_best_rounds": 1.846, "machine_ceiling_speedup": 1.99},
        # A workload the script has no label for, with figures missing: its note, and "-".
        {"workload": "new-thing", "note": "something new", "threads": 1, "particles": 100400,
         "particle_steps_per_s": 4.5e5},
    ],
    "pysph": [
        {"workload": "pysph-own", "threads": 1, "particles": 1593, "particle_steps_per_s": 2.0e5,
         "simulated_s_per_wall_s": 0.00125},
        {"workload": "pysph-own", "threads": 2, "particles": 1593, "particle_steps_per_s": 3.5e5,
         "simulated_s_per_wall_s": 0.0022},
    ],
    "ratios": {"step rate vs PySPH, identical case and scheme, 1 thread(s)": 6.0,
               "simulated time per wall s vs PySPH, same particles, our defaults, 1 thread(s)": 18.04},
    "plate_cost_per_particle_step_max_over_min": 1.2345,
    "long_plate_10_cost_over_plate_10": None,
    "cost_spread_interleaved": {"plate_max_over_min": 1.3},
    "period_on_pysph_particles": None,
    "command_line": {"command": ["python", "-m", "sphimpact", "run", "oscillating-plate"], "runs": {
        "default": {"particles": 1040, "steps": 1000, "wall_s": 1.56, "particle_steps_per_s": 6.67e5,
                    "stepping_share_of_wall": 0.274},
        "0.0005": {"particles": 16160, "steps": 4000, "wall_s": 31.0, "particle_steps_per_s": 2.09e6,
                   "cost_per_particle_step_over_default_dx": 0.319}}},
}


def test_synthetic_bench_gives_the_expected_rows():
    rows = pt.workload_rows(SYNTHETIC)
    assert [r["workload"] for r in rows] == ["plate-10", "new-thing", "pysph-own"]
    plate, new, pysph = rows
    assert plate == {"workload": "plate-10", "label": pt.LABELS["plate-10"], "particles": "1 040",
                     "one_thread": "3.00 [2.50-3.25]", "two_threads": "5.40",
                     "speedup": "1.80x (1.85x; 1.99x)", "simulated_per_wall": "0.041", "memory": "1500"}
    assert new == {"workload": "new-thing", "label": "something new", "particles": "100 400",
                   "one_thread": "0.450", "two_threads": "-", "speedup": "-", "simulated_per_wall": "-",
                   "memory": "-"}
    # PySPH's own run: one timing per thread count, the speed-up the ratio of the two.
    assert pysph["one_thread"] == "0.200" and pysph["two_threads"] == "0.350"
    assert pysph["speedup"] == "1.75x" and pysph["simulated_per_wall"] == "0.0013" and pysph["memory"] == "-"


def test_synthetic_bench_markdown_block():
    md = pt.markdown(SYNTHETIC)
    lines = md.splitlines()
    assert pt.HEADER in lines and pt.RULE in lines
    table = [line for line in lines if line.startswith("| ") and line != pt.HEADER]
    assert table[0] == (f"| {pt.LABELS['plate-10']} | 1 040 | 3.00 [2.50-3.25] | 5.40 | 1.80x (1.85x; 1.99x) "
                        "| 0.041 | 1500 |")
    assert table[1] == "| something new | 100 400 | 0.450 | - | - | - | - |"
    assert "**18.0x** PySPH's simulated time per wall second" in md and "6.0x PySPH's step rate" in md
    assert "2 threads:" not in md                      # no two-thread ratios in this bench.json
    assert "slowest over fastest: 1.23 (separate processes), 1.30 (round-robin" in md
    assert "0.250-0.300 s, median 0.260 s" in md
    assert "Machine: 2 CPUs, Test CPU, Python 3.11.0." in md
    assert ("(`python -m sphimpact run oscillating-plate`), wall to wall in a fresh process, median of its "
            "rounds: dx default: 1 040 particles, 1000 steps, 1.56 s, 0.667 M particle-steps/s, stepping 27 % "
            "of the wall time; dx 0.0005: 16 160 particles, 4000 steps, 31.00 s, 2.09 M particle-steps/s, "
            "cost per particle-step 0.32 x the default dx's.") in md
    assert "0000000" not in md                         # no commit hashes in the docs


def test_replace_block_keeps_the_rest_of_the_document():
    doc = f"# Title\n\nbefore\n{pt.MARK_START}\nold table\n{pt.MARK_END}\nafter\n"
    new = pt.replace_block(doc, "NEW")
    assert new == f"# Title\n\nbefore\n{pt.MARK_START}\nNEW\n{pt.MARK_END}\nafter\n"
    assert pt.replace_block(new, "NEW") == new
    with pytest.raises(ValueError):
        pt.replace_block("no markers here", "NEW")


def test_main_writes_and_checks_a_doc(tmp_path):
    bench = tmp_path / "bench.json"
    bench.write_text(json.dumps(SYNTHETIC))
    doc = tmp_path / "perf.md"
    doc.write_text(f"intro\n{pt.MARK_START}\nstale\n{pt.MARK_END}\n")
    assert pt.main(["--bench", str(bench), "--doc", str(doc), "--check"]) == 1
    assert pt.main(["--bench", str(bench), "--doc", str(doc)]) == 0
    assert pt.main(["--bench", str(bench), "--doc", str(doc), "--check"]) == 0
    assert doc.read_text().startswith("intro\n") and "something new" in doc.read_text()


def test_committed_performance_doc_is_what_the_committed_bench_json_gives():
    with open(pt.DEFAULT_BENCH) as f:
        block = pt.markdown(json.load(f))
    with open(pt.DEFAULT_DOC) as f:
        doc = f.read()
    assert pt.replace_block(doc, block) == doc, (
        "docs/performance.md's bench table is stale: run python benchmarks/performance_table.py")

"""The instruction-count script (benchmarks/instructions.py) keeps working: its workloads exist, a
short callgrind run counts the measured steps alone, and compare prints the ratios."""
import json
import os
import shutil
import sys

import pytest

BENCH = os.path.join(os.path.dirname(__file__), os.pardir, "benchmarks")
sys.path.insert(0, BENCH)
import instructions  # noqa: E402
from workloads import WORKLOADS  # noqa: E402


def test_the_ten_workloads_exist():
    assert len(instructions.STEPS) == 10
    assert set(instructions.STEPS) <= set(WORKLOADS)
    assert all(n >= 1 for n in instructions.STEPS.values())


def test_bad_arguments_are_refused_in_one_line(capsys):
    for argv in (["--workloads", "plate-7"], ["--steps", "0"]):
        with pytest.raises(SystemExit) as e:
            instructions.main(argv)
        assert e.value.code == 2
    err = capsys.readouterr().err
    assert "--workloads: unknown ['plate-7']" in err and "--steps must be a whole number >= 1, got 0" in err


@pytest.mark.skipif(not all(shutil.which(t) for t in ("valgrind", "callgrind_annotate", "cc")),
                    reason="valgrind or a C compiler is not installed")
def test_counts_the_measured_steps_alone(tmp_path, capsys):
    out = tmp_path / "counts.json"
    assert instructions.main(["--workloads", "plate-10", "--steps", "3", "--out", str(out)]) == 0
    c = json.loads(out.read_text())["counts"]["plate-10"]
    assert c["steps"] == 3 and c["particles"] == 1040
    assert 0 < c["core"] <= c["instructions"]
    # A plate-10 particle-step is a few thousand instructions: the set-up and the warm-up (list
    # builds, reference pairs, the checkpoint's load) would be many times that per measured step.
    assert 1000 < c["per_particle_step"] < 20000
    capsys.readouterr()
    assert instructions.main(["compare", str(out), str(out)]) == 0
    table = capsys.readouterr().out
    assert "plate-10" in table and "1.0000" in table

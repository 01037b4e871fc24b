"""Every ```python block of README.md runs as written, saved as a script and run with ``python``, each
in a fresh directory (what a reader who copies one gets; the sweep's dask workers import the script
again, so it must guard its main part)."""
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
BLOCKS = re.findall(r"^```python\n(.*?)^```", README.read_text(), re.S | re.M)


def test_the_readme_has_its_python_examples():
    assert len(BLOCKS) >= 5
    assert any("open_pool" in b for b in BLOCKS) and any("FailureCriterion" in b for b in BLOCKS)


@pytest.mark.parametrize("k", range(len(BLOCKS)))
def test_readme_example_runs_as_a_script(k, tmp_path):
    script = tmp_path / f"example_{k}.py"
    script.write_text(BLOCKS[k])
    env = {**os.environ, "OMP_NUM_THREADS": "1", "OMP_WAIT_POLICY": "passive", "MPLBACKEND": "Agg"}
    proc = subprocess.run([sys.executable, str(script)], cwd=tmp_path, env=env, capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, f"README example {k}:\n{BLOCKS[k]}\n{proc.stderr[-3000:]}"
    assert proc.stdout.strip(), "every example prints what it computed"
    assert "Traceback" not in proc.stderr

"""Notebooks are tests too: each percent-format script runs (short) as a script and as a notebook."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("*.py"))


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_runs_as_script(path, tmp_path):
    env = dict(os.environ, SPHIMPACT_NOTEBOOK_SHORT="1", SPHIMPACT_NOTEBOOK_OUT=str(tmp_path))
    r = subprocess.run([sys.executable, str(path)], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_runs_as_notebook(path, tmp_path, monkeypatch):
    jupytext = pytest.importorskip("jupytext")
    nbclient = pytest.importorskip("nbclient")
    monkeypatch.setenv("SPHIMPACT_NOTEBOOK_SHORT", "1")
    monkeypatch.setenv("SPHIMPACT_NOTEBOOK_OUT", str(tmp_path))
    nb = jupytext.read(path)
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    client = nbclient.NotebookClient(nb, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}})
    client.execute()
    assert (tmp_path / f"{path.stem}_notebook.png").exists()

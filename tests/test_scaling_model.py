"""The weak-scaling model (benchmarks/scaling_model.py): its terms are the ones its text states,
from figures in rank_scaling.py's format."""
from __future__ import annotations

import json
import os
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "benchmarks"))
import scaling_model  # noqa: E402


def _measured(tmp_path):
    summary = {"particles": 27000, "speedup_median": 1.7, "ceiling_median": 1.9, "exchange_share_median": 0.04,
               "one_rank_particle_steps_per_s": 3e5, "ghosts_per_rank": [2100, 2300],
               "bytes_received_per_rank_per_step": [8 * 27 * 2100, 8 * 27 * 2300]}
    path = tmp_path / "r.json"
    path.write_text(json.dumps({"summary": summary}))
    return scaling_model.measured_figures(str(path))


def test_measured_figures_are_per_face_particle_and_per_ghost(tmp_path):
    m = _measured(tmp_path)
    assert m["ghost_depth"] == pytest.approx(2200 / 30 ** 2)
    assert m["doubles_per_ghost_per_step"] == pytest.approx(27.0)


def test_the_model_adds_compute_halo_and_the_tree_of_partials_that_grows_with_log_ranks(tmp_path):
    m = _measured(tmp_path)
    n = 1e5
    small, large = (scaling_model.model(m, n, r, 4000.0) for r in (32, 2048))
    assert small["compute_s"] == large["compute_s"] == pytest.approx(n / 3e5)
    assert small["halo_bytes"] == pytest.approx(8 * 27 * 6 * n ** (2 / 3) * m["ghost_depth"])
    # 2 log2 P buffers of the tree over the whole run's blocks: 5 and 11 hops, 17 and 23 levels.
    assert small["partial_bytes"] == pytest.approx(2 * 5 * 8 * (3 + (2 * 17 + 2) * 3))
    assert large["partial_bytes"] == pytest.approx(2 * 11 * 8 * (3 + (2 * 23 + 2) * 3))
    assert 0 < large["efficiency"] < small["efficiency"] < 1
    assert large["memory_bytes"] == pytest.approx(4000.0 * n * 2048)  # every rank holds the whole run

"""The memory guard (memory.py): a run that would not fit is refused before allocating."""
import pytest

from sphimpact import lattice, memory


def test_a_lattice_beyond_the_limit_is_refused_naming_dx(monkeypatch):
    monkeypatch.setenv("SPHIMPACT_MEMORY_LIMIT", str(memory.predicted_bytes(999, 2)))
    with pytest.raises(memory.InsufficientMemory, match=r"^dx: 1e\+03 particles at dx = 0.001 m need about"):
        lattice.rectangle(0.0, 0.1, 0.0, 0.01, 0.001)            # 1000 particles
    assert lattice.rectangle(0.0, 0.1, 0.0, 0.009, 0.001).shape == (900, 2)   # 900 fit


def test_within_the_limit_the_lattice_is_built(monkeypatch):
    monkeypatch.setenv("SPHIMPACT_MEMORY_LIMIT", str(memory.predicted_bytes(1000, 3)))
    assert lattice.box(0, 0.01, 0, 0.01, 0, 0.01, 0.001).shape == (1000, 3)
    with pytest.raises(memory.InsufficientMemory, match="dx"):
        lattice.box(0, 0.011, 0, 0.01, 0, 0.01, 0.001)             # 1100 particles


def test_the_free_memory_is_read_and_a_bad_limit_names_itself(monkeypatch):
    monkeypatch.delenv("SPHIMPACT_MEMORY_LIMIT", raising=False)
    free = memory.available_bytes()
    assert free is None or free > 0
    monkeypatch.setenv("SPHIMPACT_MEMORY_LIMIT", "lots")
    with pytest.raises(memory.InsufficientMemory, match="SPHIMPACT_MEMORY_LIMIT"):
        memory.available_bytes()

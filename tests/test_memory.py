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


def test_a_body_of_arrays_beyond_the_limit_is_refused_naming_positions(monkeypatch):
    import sphimpact as si
    x = lattice.rectangle(0, 0.5, 0, 0.5, 0.01)  # 2500 particles, made before the limit is set
    monkeypatch.setenv("SPHIMPACT_MEMORY_LIMIT", str(memory.predicted_bytes(1000, 2)))
    sim = si.Simulation(dim=2, spacing=0.01)
    rubber = si.ElasticMaterial(density=1000.0, youngs_modulus=1e6, poisson_ratio=0.3)
    with pytest.raises(memory.InsufficientMemory, match=r"^positions: a body of 2.5e\+03 particles needs about"):
        sim.add_body("big", x, rubber)
    assert sim.n_particles == 0  # nothing allocated
    sim.add_body("small", x[:900], rubber)
    assert sim.n_particles == 900

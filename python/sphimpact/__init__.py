"""sphimpact: smoothed-particle hydrodynamics for transient elastic-plastic solid dynamics and impact.

SI units throughout (m, kg, s, Pa, J). In 2D, masses, forces and energies are per metre of depth.

Quick start::

    import sphimpact as si
    mat = si.ElasticMaterial(density=1000.0, youngs_modulus=2e6, poisson_ratio=0.3975)
    sim = si.Simulation(dim=2, spacing=0.002, plane="strain")
    sim.add_body("plate", si.lattice.rectangle(0.0, 0.2, 0.0, 0.02, 0.002), mat)
    sim.run(0.01)
"""
from ._core import InstabilityError
from .kernels import Kernel, kernel
from .neighbours import neighbour_pairs
from .materials import ElasticMaterial, J2Material, JohnsonCookMaterial
from .solver import Simulation, Body, set_num_threads, get_max_threads
from . import beam, diagnostics, lattice, theory

__version__ = "0.1.0"

__all__ = [
    "Kernel", "kernel", "neighbour_pairs", "ElasticMaterial", "J2Material", "JohnsonCookMaterial",
    "Simulation", "Body", "InstabilityError",
    "set_num_threads", "get_max_threads", "beam", "diagnostics", "lattice", "theory", "__version__",
]

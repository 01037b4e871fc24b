"""A plane cantilever of Timoshenko beam elements with fibre sections (explicit dynamics, SI units).

The C++ core is ``cpp/sphimpact/beam/FibreBeam.h``: two-node elements with one integration point,
co-rotational (default; large rigid rotations, small strains) or linear kinematics; each section a
stack of ``fibres`` layers through the depth H, fibre strain eps0 - z kappa, fibre stress from the
uniaxial form of the J2 laws of the SPH materials (perfectly plastic, linear hardening, Cowper-
Symonds, Johnson-Cook; ``Strength.h``); shear elastic, Q = (5/6) G A gamma, or (``plastic_shear``)
carried by the fibres in the yield condition sqrt(sigma^2 + 3 tau^2) = Y. Node 0 (x = 0) is clamped;
a point mass may sit at the tip node. Lumped mass rho A l0 / 2 and rotary inertia rho I l0 / 2 per
element end; central differences at ``safety`` (default 0.8) times a Gershgorin upper bound of the
stable step. Energies in J (the beam has its width b; no per-metre quantities here).
"""
from __future__ import annotations

import numpy as np

from . import _core

NODE_FIELDS = ("x", "z", "theta", "vx", "vz", "omega", "reference_x")
ELEMENT_FIELDS = ("axial_force", "bending_moment", "shear_force", "axial_strain", "curvature", "shear_strain",
                  "section_plastic_strain", "section_plastic_work")
FIBRE_FIELDS = ("fibre_stress", "fibre_shear_stress", "fibre_plastic_strain")


class Beam:
    """A cantilever along +x from the clamped root (x = 0) to the tip (x = length).

    length, width (b, out of plane), depth (H, in plane): m. material: a sphimpact material
    (``ElasticMaterial``, ``J2Material``, ``JohnsonCookMaterial``): density, E and the strength law
    of its fibres (its equation of state is not used). shear_modulus: Pa (None: E / (2 (1 + nu))).
    elements >= 1, fibres >= 2 (even: the fully plastic moment sigma0 b H^2 / 4 is then exact).
    shear_factor multiplies the shear stiffness (large values: the Euler-Bernoulli limit).
    kinematics: ``"corotational"`` or ``"linear"``. tip_mass: kg; tip_rotary_inertia: kg m^2, the
    striker's own rotary inertia at the tip node (0: a point mass). rotary_inertia_factor scales the
    beam's lumped rotary inertia. safety: time step over the stable bound, in (0, 1]. damping: mass-
    proportional damping, 1/s (dynamic relaxation; 0 for dynamics).
    """

    def __init__(self, length: float, width: float, depth: float, material, elements: int = 100, fibres: int = 20,
                 shear_modulus: float | None = None, youngs_modulus: float | None = None,
                 shear_factor: float = 1.0, plastic_shear: bool = False, kinematics: str = "corotational",
                 tip_mass: float = 0.0, rotary_inertia_factor: float = 1.0, safety: float = 0.8,
                 damping: float = 0.0, tip_rotary_inertia: float = 0.0):
        for name, v in (("elements", elements), ("fibres", fibres)):
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
                raise ValueError(f"{name} must be an integer, got {v!r}")
        E = material.youngs_modulus if youngs_modulus is None else youngs_modulus
        G = material.shear_modulus if shear_modulus is None else shear_modulus
        self._b = _core.FibreBeam(float(length), float(width), float(depth), material.density, float(E), float(G),
                                  material.strength, int(elements), int(fibres), shear_factor=float(shear_factor),
                                  plastic_shear=bool(plastic_shear), kinematics=kinematics,
                                  tip_mass=float(tip_mass), rotary_inertia_factor=float(rotary_inertia_factor),
                                  safety=float(safety), damping=float(damping),
                                  tip_rotary_inertia=float(tip_rotary_inertia))
        self.length, self.width, self.depth = float(length), float(width), float(depth)

    n_nodes = property(lambda self: self._b.n_nodes)
    n_elements = property(lambda self: self._b.n_elements)
    n_fibres = property(lambda self: self._b.n_fibres)
    time = property(lambda self: self._b.time, doc="s")
    stable_dt = property(lambda self: self._b.stable_dt, doc="the fixed time step, s")
    step_count = property(lambda self: self._b.step_count)

    @property
    def element_centres(self) -> np.ndarray:
        """Reference x of the element midpoints (the integration points), m."""
        x = self._b.get("reference_x")
        return 0.5 * (x[1:] + x[:-1])

    def set_velocities(self, vx=None, vz=None, omega=None) -> None:
        """Nodal velocities (m/s, m/s, rad/s); None = zero. The clamp (node 0) stays at rest."""
        z = np.zeros(self.n_nodes)
        self._b.set_velocities(z if vx is None else vx, z if vz is None else vz, z if omega is None else omega)

    def set_nodal_load(self, node: int, fx: float = 0.0, fz: float = 0.0, moment: float = 0.0) -> None:
        """A constant load (N, N, N m) at a node; its work is the external work."""
        self._b.set_nodal_load(int(node), float(fx), float(fz), float(moment))

    def advance(self, t: float) -> None:
        """Step to the time nearest t on the fixed step (within dt / 2)."""
        self._b.advance(float(t))

    def energies(self) -> dict:
        """kinetic, elastic, plastic_work, external_work, damping_work and total (conserved), J."""
        return self._b.energies()

    def get(self, name: str) -> np.ndarray:
        """A copy of a node field (NODE_FIELDS, length n_nodes), element field (ELEMENT_FIELDS,
        n_elements) or fibre field (FIBRE_FIELDS, shape (n_elements, n_fibres)); ``fibre_z``."""
        v = self._b.get(name)
        return v.reshape(self.n_elements, self.n_fibres) if name in FIBRE_FIELDS else v

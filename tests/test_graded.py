"""Graded spacing in total-Lagrangian bodies: each particle its own spacing dx_i and smoothing length
h_factor dx_i, pairs at the mean of their two (lattice.graded, Simulation.add_body(spacing=...))."""
import numpy as np
import pytest

import sphimpact as si
from sphimpact import fracture, lattice

STEEL = dict(density=7850.0, youngs_modulus=210e9, poisson_ratio=0.3)


def _plate(dx_fine=0.001, dx_coarse=0.004, **kw):
    """A 2D plate 0.1 x 0.02 m, fine in x within [0.04, 0.06], coarse beyond."""
    return lattice.graded(0.0, 0.1, 0.0, 0.02, dx_fine, dx_coarse, (0.04, 0.06), **kw)


def _sim(x, vol, dx, material=None, velocities=None, **options):
    opts = dict(spacing=float(dx.min()), formulation="total", hourglass_alpha=0.1)
    opts.update(options)
    sim = si.Simulation(dim=2, **opts)
    sim.add_body("b", x, material or si.ElasticMaterial(**STEEL), volumes=vol, velocities=velocities, spacing=dx)
    return sim


# --- the lattice ------------------------------------------------------------------------------

def test_graded_lattice_fills_the_rectangle_fine_in_the_band_with_a_smooth_transition():
    x, vol, dx = _plate()
    assert np.isclose(vol.sum(), 0.1 * 0.02, rtol=1e-12)  # m^2 per metre: the rectangle's area
    band = (x[:, 0] > 0.04) & (x[:, 0] < 0.06)
    assert np.allclose(dx[band], 0.001, rtol=1e-12)
    far = (x[:, 0] < 0.01) | (x[:, 0] > 0.09)
    assert np.all(np.abs(dx[far] / 0.004 - 1.0) < 0.1)
    columns = np.unique(x[:, 0])
    widths = np.array([dx[x[:, 0] == c].max() for c in columns])  # one strip per column
    steps = widths[1:] / widths[:-1]
    assert np.max(np.maximum(steps, 1 / steps)) < lattice.GRADED_RATIO * 1.1


def test_graded_lattice_uniform_is_the_rectangle_and_axisymmetric_volumes_are_per_radian():
    x, vol, dx = lattice.graded(0.0, 0.01, 0.0, 0.004, 0.001, 0.001, (0.004, 0.006))
    ref = lattice.rectangle(0.0, 0.01, 0.0, 0.004, 0.001)
    assert np.allclose(np.sort(x, axis=0), np.sort(ref, axis=0), atol=1e-15)
    x, vol, dx = lattice.graded(0.0, 0.03, -0.012, 0.0, 0.00025, 0.001, (0.008, 0.012), axisymmetric=True)
    assert np.isclose(vol.sum(), 0.5 * 0.03 ** 2 * 0.012, rtol=1e-12)  # int r dr dz per radian
    x, vol, dx = lattice.graded(0.0, 0.02, 0.0, 0.1, 0.001, 0.004, (0.04, 0.06), axis="y")
    assert np.allclose(dx[(x[:, 1] > 0.04) & (x[:, 1] < 0.06)], 0.001)


@pytest.mark.parametrize("kw, match", [
    (dict(ratio=1.6), "ratio"), (dict(dx_coarse=0.0005), "dx_coarse"), (dict(axis="z"), "axis"),
])
def test_graded_lattice_refuses_bad_parameters(kw, match):
    args = dict(dx_fine=0.001, dx_coarse=0.004)
    args.update({k: v for k, v in kw.items() if k in args})
    with pytest.raises(ValueError, match=match):
        lattice.graded(0.0, 0.1, 0.0, 0.02, args["dx_fine"], args["dx_coarse"], (0.04, 0.06),
                       **{k: v for k, v in kw.items() if k not in args})


def test_a_graded_body_needs_total_lagrangian_and_order_one():
    x, vol, dx = _plate()
    for options, match in ((dict(formulation="updated"), "formulation"), (dict(gradient_order=2), "gradient_order")):
        sim = si.Simulation(dim=2, spacing=0.001, **options)
        with pytest.raises(ValueError, match=match):
            sim.add_body("b", x, si.ElasticMaterial(**STEEL), volumes=vol, spacing=dx)
    sim = si.Simulation(dim=2, spacing=0.001, formulation="total")
    with pytest.raises(ValueError, match="spacings"):
        sim.add_body("b", x, si.ElasticMaterial(**STEEL), volumes=vol, spacing=np.where(dx > 0.002, 0.0, dx))


# --- consistency: the patch test across the transition ------------------------------------------

def _deformation_gradient(x, vol, dx, displaced):
    sim = _sim(x, vol, dx)
    ids = np.argsort(sim.get("id"))
    sim.set("position", displaced)
    sim._core.refresh()  # one rate evaluation at dt = 0: F from the reference pairs
    return sim.get("deformation_gradient")[ids].reshape(-1, 2, 2)


def test_patch_test_linear_field_gives_F_exactly_at_every_particle_across_the_transition():
    x, vol, dx = _plate()
    A = np.array([[1.01, 0.003], [-0.002, 0.995]])
    F = _deformation_gradient(x, vol, dx, x @ A.T + np.array([1e-3, -2e-3]))
    err = np.abs(F - A).max(axis=(1, 2))
    transition = (dx > 0.0011) & (dx < 0.0037)
    assert transition.sum() > 20  # the test covers the transition strips
    assert err.max() < 1e-12, err.max()


def test_quadratic_field_gradient_error_shrinks_with_the_spacing():
    """u_x = c X^2: dF_xx/dX is constant, so the corrected gradient's error is the lattice's
    asymmetry times h: halving every spacing (fine, coarse and transition) halves it."""
    c = 0.5

    def worst(scale):
        x, vol, dx = lattice.graded(0.0, 0.1, 0.0, 0.02, 0.001 * scale, 0.004 * scale, (0.04, 0.06))
        F = _deformation_gradient(x, vol, dx, x + np.column_stack([c * x[:, 0] ** 2, 0 * x[:, 0]]))
        err = np.abs(F[:, 0, 0] - (1 + 2 * c * x[:, 0]))
        inside = (x[:, 0] > 0.02) & (x[:, 0] < 0.08) & (x[:, 1] > 0.006) & (x[:, 1] < 0.014)
        return err[inside].max()

    coarse, fine = worst(1.0), worst(0.5)
    assert fine < 0.6 * coarse, (coarse, fine)


# --- dynamics -------------------------------------------------------------------------------------

def _random_velocity_run(threads, steps=60, dx_override=None):
    x, vol, dx = _plate()
    rng = np.random.default_rng(3)
    v = 5.0 * rng.standard_normal(x.shape)
    sim = _sim(x, vol, dx if dx_override is None else dx_override, velocities=v)
    si.set_num_threads(threads)
    try:
        p0 = sim.linear_momentum()
        sim.step(steps)
    finally:
        si.set_num_threads(1)
    return sim, p0, v, x


def test_momentum_exact_and_bit_identical_on_one_and_two_threads():
    sim1, p0, v, x = _random_velocity_run(1)
    sim2, _, _, _ = _random_velocity_run(2)
    m = sim1.inertia()
    scale = (m[:, None] * np.abs(v)).sum()
    assert np.abs(sim1.linear_momentum() - p0).max() < 1e-12 * scale
    for f in ("position", "velocity", "deviatoric_stress", "internal_energy"):
        assert np.array_equal(sim1.get(f), sim2.get(f)), f


def test_uniform_body_through_the_graded_path_is_bit_identical_to_the_ordinary_one():
    dx = 0.002
    x = lattice.rectangle(0.0, 0.1, 0.0, 0.02, dx)
    rng = np.random.default_rng(4)
    v = 5.0 * rng.standard_normal(x.shape)
    runs = []
    for spacing in (None, np.full(len(x), dx)):
        sim = si.Simulation(dim=2, spacing=dx, formulation="total", hourglass_alpha=0.1, viscosity_switch="balsara")
        sim.add_body("b", x, si.J2Material(yield_stress=300e6, **STEEL), velocities=v, spacing=spacing)
        sim.step(80)
        runs.append(sim)
    for f in ("position", "velocity", "deviatoric_stress", "internal_energy", "plastic_strain"):
        assert np.array_equal(runs[0].get(f), runs[1].get(f)), f
    assert runs[0].time == runs[1].time


def test_time_step_from_each_particles_own_smoothing_length():
    x, vol, dx = _plate()
    sim = _sim(x, vol, dx, cfl=0.3)
    c = si.ElasticMaterial(**STEEL).longitudinal_speed
    assert np.isclose(sim.stable_dt(), 0.3 * 1.2 * 0.001 / c, rtol=1e-9)  # the fine band's h sets it
    uniform = _sim(x, vol, np.full(len(x), 0.004), cfl=0.3)
    assert np.isclose(uniform.stable_dt(), 4 * sim.stable_dt(), rtol=1e-9)


def _bar_wave(dx_fine=0.0025, dx_coarse=0.005):
    """A bar 1 m x 0.02 m, coarse (5 mm) for x < 0.5, fine (2.5 mm) beyond, Poisson's ratio 0 (a 1D
    wave: no lateral strain); a velocity pulse at x0 = 0.3 m splits into two halves of amplitude
    v0 / 2. Returns the probes' mean v_x in time at x = 0.4 m (incident, then what the transition
    reflects, before the left end's echo arrives) and at 0.7 m (transmitted), and the energy drift."""
    mat = si.ElasticMaterial(density=2700.0, youngs_modulus=70e9, poisson_ratio=0.0)
    c = mat.longitudinal_speed
    x, vol, dx = lattice.graded(0.0, 1.0, 0.0, 0.02, dx_fine, dx_coarse, (0.5, 1.0))
    v0, x0, sigma = 1.0, 0.3, 0.025
    v = np.zeros_like(x)
    v[:, 0] = v0 * np.exp(-0.5 * ((x[:, 0] - x0) / sigma) ** 2)
    sim = _sim(x, vol, dx, material=mat, velocities=v, hourglass_alpha=0.0)
    xs = sim.get("reference_position")[:, 0]
    near = {name: np.abs(xs - at) < 0.006 for name, at in (("probe", 0.4), ("far", 0.7))}
    e0 = sim.energies()
    times, probe, far = [], [], []
    while sim.time < 0.55 / c:
        sim.advance_to(min(sim.time + 0.005 / c, 0.55 / c))
        vx = sim.get("velocity")[:, 0]
        times.append(sim.time * c)  # m travelled by the wave
        probe.append(vx[near["probe"]].mean())
        far.append(vx[near["far"]].mean())
    e1 = sim.energies()
    drift = abs(e1["total"] - e0["total"]) / e0["kinetic"]
    t = np.array(times)
    incident = np.max(np.array(probe)[(t > 0.05) & (t < 0.15)])
    reflected = np.abs(np.array(probe)[(t > 0.22) & (t < 0.55)]).max()  # the transition at 0.5 m, 0.1 m away
    transmitted = np.max(np.array(far)[(t > 0.35) & (t < 0.45)])
    return incident, reflected, transmitted, drift


def test_a_wave_crosses_the_transition_with_small_reflection_and_energy_conserved():
    incident, reflected, transmitted, drift = _bar_wave()
    assert 0.4 < incident < 0.52  # half of v0 = 1 m/s, less the viscosity's damping over 0.1 m
    assert reflected < 0.05 * incident, (reflected, incident)
    assert drift < 0.01, drift
    # What arrives beyond it is what a uniform bar carries as far: the viscosity damps a pulse more
    # on a coarser lattice, so the graded bar's share lies between the coarse bar's and the fine one's.
    shares = [t / i for i, _, t, _ in (_bar_wave(0.005, 0.005), _bar_wave(0.0025, 0.0025))]
    assert shares[0] <= transmitted / incident <= shares[1], (shares, transmitted / incident)


# --- the cases ------------------------------------------------------------------------------------

def _setup(name, **overrides):
    from sphimpact.cases import get_case
    case = get_case(name)
    p = case.derive(case.resolve(overrides))
    return p, case.particles(p)


def test_borvik_plate_graded_is_fine_through_the_shear_zone_and_uniform_by_default():
    p, setup = _setup("borvik-plate")
    plate = setup.bodies[0]
    assert plate.spacing is None and plate.volumes is None  # the uniform lattice, as before
    p, setup = _setup("borvik-plate", dx_fine=0.0005, fine_width=0.004)
    plate = setup.bodies[0]
    r, z = plate.positions[:, 0], plate.positions[:, 1]
    r_max = p["span"] / 2 + setup.info["n_clamp"] * p["dx"]
    assert np.isclose(plate.volumes.sum(), 0.5 * r_max ** 2 * p["plate_thickness"], rtol=1e-12)  # per radian
    band = np.abs(r - 0.01) < 0.002
    assert np.allclose(plate.spacing[band], 0.0005) and z[band].min() < -0.0115 and z[band].max() > -0.0005
    assert np.all(np.abs(plate.spacing[r > 0.03] / 0.001 - 1.0) < 0.1)
    assert setup.bodies[1].spacing is None  # the projectile keeps dx


@pytest.mark.parametrize("overrides, match", [
    (dict(dx_fine=0.002), "dx_fine"), (dict(dx_fine=0.0005, fine_width=0.0042), "fine_width"),
    (dict(dx_fine=0.0005, fine_width=0.03), "fine_width"),
])
def test_borvik_plate_refuses_a_bad_band(overrides, match):
    from sphimpact.cases import ParameterError
    with pytest.raises(ParameterError, match=match):
        _setup("borvik-plate", **overrides)


def test_borvik_plate_projectile_of_its_own_spacing_keeps_its_mass_and_meets_the_band_at_its_size():
    p, setup = _setup("borvik-plate", dx_fine=0.00025, projectile_dx=0.00025)
    projectile = setup.bodies[1]
    assert np.all(projectile.spacing == 0.00025)
    # Rings of dx_p^2 r per radian fill the cylinder: its mass is the shape's.
    mass = p["projectile_rho"] * projectile.volumes.sum() * 2 * np.pi
    assert mass == pytest.approx(setup.info["projectile_mass"], rel=1e-12)
    nose = projectile.positions[setup.info["nose"] - setup.info["projectile"].start]
    assert np.allclose(nose[:, 1], 0.000125) and len(nose) == 40  # the face row, 40 rings across D / 2


@pytest.mark.parametrize("overrides, match", [
    (dict(projectile_dx=0.002), "projectile_dx: must be at most dx"),
    (dict(projectile_dx=0.0003), "projectile_length"),
    (dict(projectile_dx=0.0005, nose="conical"), "projectile_dx: only for the built-in blunt projectile"),
])
def test_borvik_plate_refuses_a_bad_projectile_spacing(overrides, match):
    from sphimpact.cases import ParameterError
    with pytest.raises(ParameterError, match=match):
        _setup("borvik-plate", **overrides)


def test_parkes_severance_graded_is_fine_under_the_striker():
    p, setup = _setup("parkes-severance")
    assert setup.bodies[0].spacing is None
    p, setup = _setup("parkes-severance", dx_fine=0.0005, fine_width=0.005)
    beam = setup.bodies[0]
    x = beam.positions[:, 0]
    edge = p["L"] - p["striker_length"]
    assert np.allclose(beam.spacing[x > edge - 0.005], 0.0005)
    assert np.all(beam.spacing[x < 0.05] > 0.0009)
    assert setup.info["beam"] == slice(0, len(x)) and setup.info["striker"].start == len(x)
    assert np.array_equal(np.asarray(beam.kinds) == 1, x < 0)  # the clamp behind the root
    from sphimpact.cases import ParameterError
    with pytest.raises(ParameterError, match="dx_fine"):
        _setup("parkes-severance", dx_fine=0.002)


def _impact():
    """The graded plate struck by a uniform block (dx 2 mm) over its fine band:
    contact at each pair's mean spacing, then through the transition."""
    x, vol, dx = _plate()
    sim = _sim(x, vol, dx, material=si.J2Material(yield_stress=300e6, **STEEL))
    # Its bottom row 1.5 mm above the plate's top one, the pair's contact distance: touching, no force yet.
    block = lattice.rectangle(0.045, 0.055, 0.02, 0.03, 0.002)
    sim.add_body("block", block, si.ElasticMaterial(**STEEL), velocities=(0.0, -50.0), spacing=0.002)
    return sim


def test_graded_bodies_in_contact_keep_momentum_and_resume_from_a_checkpoint_bit_for_bit(tmp_path):
    ref = _impact()
    p0 = ref.linear_momentum()
    ref.step(60)
    m = ref.inertia()
    assert np.abs(ref.linear_momentum() - p0).max() < 1e-12 * (m * 50.0).sum()
    assert ref.energies()["kinetic"] < 0.999 * 0.5 * (m[ref.body("block").begin:] * 50.0 ** 2).sum()  # they met
    sim = _impact()
    sim.step(30)
    sim.save_checkpoint(str(tmp_path / "c.h5"))
    resumed = si.Simulation.load_checkpoint(str(tmp_path / "c.h5"))
    resumed.step(30)
    for f in ("position", "velocity", "deviatoric_stress", "spacing"):
        assert np.array_equal(resumed.get(f), ref.get(f)), f


def test_a_fracturing_graded_body_is_not_taken_for_a_collapsing_one():
    """The contact list's row check counts against the finest lattice: a fine band four times
    finer than the options' spacing holds four squared times the neighbours within a radius."""
    x, vol, dx = _plate()
    failing = si.J2Material(yield_stress=300e6, failure=fracture.FailureCriterion("plastic_strain", failure_strain=0.5),
                            **STEEL)
    sim = si.Simulation(dim=2, spacing=0.004, formulation="total", hourglass_alpha=0.1)
    sim.add_body("b", x, failing, volumes=vol, spacing=dx, velocities=(0.0, 1.0))
    sim.step(5)
    assert sim.time > 0.0


def test_a_graded_body_takes_a_nonlocal_radius_of_two_of_its_finest_spacings():
    """R is measured against the body's finest spacing (where its cracks run), not the options' coarse one."""
    x, vol, dx = _plate()  # fine 1 mm, coarse 4 mm

    def material(radius):
        return si.J2Material(yield_stress=300e6, **STEEL, failure=fracture.FailureCriterion(
            "plastic_strain", failure_strain=0.5, nonlocal_radius=radius))
    sim = si.Simulation(dim=2, spacing=0.004, formulation="total", hourglass_alpha=0.1)
    sim.add_body("b", x, material(0.002), volumes=vol, spacing=dx)  # 2 fine spacings, half a coarse one
    sim.step(2)
    sim = si.Simulation(dim=2, spacing=0.004, formulation="total", hourglass_alpha=0.1)
    with pytest.raises(ValueError, match=r"nonlocal_radius R = 0\.0019.* must be at least 2 dx = 0\.002.*finest"):
        sim.add_body("b", x, material(0.0019), volumes=vol, spacing=dx)

"""The perforation cases' projectiles (cases/common/projectiles.py): borvik-plate's noses
(blunt, hemispherical, conical), its default blunt projectile exactly as before, and
``projectile_outline=FILE`` in borvik-plate and plate-perforation; masses against the profile's
volume x density; short runs of each."""
import math
import os
import subprocess
import sys

import h5py
import numpy as np
import pytest

from sphimpact import lattice, mesh
from sphimpact.cases import ParameterError, borvik_plate as bp, get_case
from sphimpact.cases.common import axisymmetric, borvik, projectiles
from sphimpact.cases.common.runner import sph_scheme
from sphimpact.outline import Outline, read_outline, write_outline

BORVIK = get_case("borvik-plate")
PLATE = get_case("plate-perforation")
# 5 rings across the projectile's radius, a few steps a run: the set-up and the masses, not the outcome.
COARSE = {"dx": "0.002", "frames": "1", "series": "10", "span": "0.1"}


def derived(case, **over):
    return case.derive(case.resolve(over))


def today_blunt_setup(p):
    """borvik_plate.particles as it was before noses and outlines: the reference of bit-identity."""
    dx, h, D, Lp = p["dx"], p["plate_thickness"], p["projectile_diameter"], p["projectile_length"]
    plate = axisymmetric.cylinder(p["span"] / 2 + bp.clamp_depth(p) * dx, -h, 0.0, dx)
    block = axisymmetric.cylinder(D / 2, 0.0, Lp, dx)
    vel = np.zeros_like(block)
    vel[:, 1] = -p["v_impact"]
    return plate, np.where(plate[:, 0] > p["span"] / 2, 1, 0), block, vel


def test_the_default_blunt_projectile_is_todays_bit_for_bit():
    p = derived(BORVIK, **COARSE)
    assert p["nose"] == "blunt" and p["projectile_outline"] == ""
    setup = bp.particles(p)
    plate, kinds, block, vel = today_blunt_setup(p)
    assert [b.name for b in setup.bodies] == ["plate", "projectile"]
    assert np.array_equal(setup.bodies[0].positions, plate) and np.array_equal(setup.bodies[0].kinds, kinds)
    assert np.array_equal(setup.bodies[1].positions, block) and np.array_equal(setup.bodies[1].velocities, vel)
    assert setup.bodies[1].volumes is None and setup.info["projectile_mass"] == borvik.projectile_mass(p)
    # A few steps of the case's scheme against the same bodies added as before: the same bits.
    sim = sph_scheme(p, setup)
    ref = sph_scheme(p, type(setup)(dim=2, spacing=p["dx"], geometry="axisymmetric",
                                    bodies=[type(setup.bodies[0])("plate", plate, setup.bodies[0].material, kinds=kinds),
                                            type(setup.bodies[0])("projectile", block, setup.bodies[1].material, vel)]))
    sim.step(5)
    ref.step(5)
    for field in ("position", "velocity", "mass", "density", "deviatoric_stress", "internal_energy"):
        assert np.array_equal(sim.get(field), ref.get(field)), field


@pytest.mark.parametrize("nose,length", [("hemispherical", 0.08 + 0.01 / 3), ("conical", 0.08 + 0.02 / 3)])
def test_shaped_noses_weigh_what_the_blunt_one_does(nose, length):
    p = derived(BORVIK, nose=nose)
    shape = projectiles.nose_profile(nose, p["projectile_diameter"], p["projectile_length"])
    assert shape.bounds[1][1] == pytest.approx(length, rel=1e-12)
    volume = 2 * math.pi * shape.revolved_volume
    assert p["projectile_rho"] * volume == pytest.approx(borvik.projectile_mass(p), rel=2e-5)   # Børvik's 197 g
    assert borvik.projectile_mass(p) == pytest.approx(0.197, rel=0.005)
    setup = bp.particles(p)
    block, vol = setup.bodies[1].positions, setup.bodies[1].volumes
    assert setup.info["projectile_mass"] == pytest.approx(p["projectile_rho"] * volume, rel=1e-12)
    assert 2 * math.pi * p["projectile_rho"] * vol.sum() == pytest.approx(setup.info["projectile_mass"], rel=1e-10)
    # The rings alone (dx^2 r each) hold the profile's volume within 1 % at 10 rings across the radius.
    assert 2 * math.pi * (p["dx"]**2 * block[:, 0]).sum() == pytest.approx(volume, rel=0.01)
    # On the plate's lattice, its nose row one contact distance above the plate's top row.
    cells = block / p["dx"] - 0.5
    assert np.abs(cells - np.round(cells)).max() < 1e-9 and block[:, 1].min() == pytest.approx(p["dx"] / 2)
    assert len(setup.info["nose"]) >= 1 and np.all(block[setup.info["nose"] - len(setup.bodies[0].positions), 1] < p["dx"])
    # Narrower than the blunt face at its tip: the nose row holds fewer rings than the blunt one's 10.
    assert len(setup.info["nose"]) < 10


@pytest.mark.parametrize("nose", projectiles.NOSES)
def test_a_short_run_of_each_nose_reports_its_mass(nose, tmp_path):
    # At dx = 1 mm: at 2 mm the cone's lone tip ring, taking the whole contact, lets the energy
    # balance drift by a few per cent of the input (docs/validation.md, Borvik plate).
    summary = BORVIK.run({**COARSE, "dx": "0.001", "nose": nose}, str(tmp_path / nose), max_steps=30)
    r = summary["results"]
    assert summary["parameters"]["nose"] == nose and r["n_steps"] == 30
    assert r["projectile_mass"] == pytest.approx(0.197, rel=0.005)
    assert r["projectile_particle_mass"] == pytest.approx(r["projectile_mass"], rel=1e-9)
    assert r["input_energy"] == pytest.approx(0.5 * r["projectile_mass"] * 250.0**2)
    assert not r["perforated"] and abs(r["energy_error"]) < 0.01
    # A shaped nose's profile is written beside the particles (results.h5 and its XDMF), where they start.
    with h5py.File(tmp_path / nose / "results.h5") as f:
        assert ("surfaces" in f) == (nose != "blunt")
        if nose != "blunt":
            outline = f["surfaces/projectile_outline/vertices"][()]
            assert outline[:, 1].min() == pytest.approx(0.0, abs=0.002) and outline[:, 0].max() == pytest.approx(0.01)
            assert "surface_projectile_outline" in (tmp_path / nose / "results.xdmf").read_text()


def test_an_outline_file_of_the_blunt_profile_gives_the_blunt_projectile(tmp_path):
    p = derived(BORVIK, **COARSE)
    path = tmp_path / "blunt.csv"
    write_outline(str(path), Outline.of([(0, 0), (0.01, 0), (0.01, 0.08), (0, 0.08)]))
    q = derived(BORVIK, **COARSE, projectile_outline=str(path))
    assert q["projectile_outline"] == str(path) and (q["projectile_diameter"], q["projectile_length"]) == (0.02, 0.08)
    setup = bp.particles(q)
    assert np.array_equal(setup.bodies[1].positions, bp.particles(p).bodies[1].positions)
    assert np.allclose(setup.bodies[1].volumes, p["dx"]**2 * setup.bodies[1].positions[:, 0], rtol=1e-12, atol=0)
    assert setup.info["projectile_mass"] == pytest.approx(borvik.projectile_mass(p), rel=1e-12)


def test_the_shipped_ogive_profile_runs_as_a_projectile_outline(tmp_path):
    summary = BORVIK.run({**COARSE, "projectile_outline": mesh.OGIVE_PROFILE}, str(tmp_path), max_steps=20)
    r, q = summary["results"], summary["parameters"]
    assert r["projectile_mass"] == pytest.approx(0.197, rel=0.002)
    assert r["projectile_particle_mass"] == pytest.approx(r["projectile_mass"], rel=1e-9)
    assert q["projectile_diameter"] == pytest.approx(0.02) and q["projectile_length"] > 0.09


def test_plate_perforation_takes_a_plane_outline(tmp_path):
    path = tmp_path / "wedge.csv"
    # A wedge-nosed block, 20 mm wide: its area 20 x 70 mm plus the 20 x 10 mm nose's half.
    path.write_text("-0.01, 0.01\n0, 0\n0.01, 0.01\n0.01, 0.08\n-0.01, 0.08\n")
    p = derived(PLATE, **COARSE, projectile_outline=str(path))
    setup = PLATE.particles(p)
    area = 0.02 * 0.07 + 0.5 * 0.02 * 0.01
    assert setup.info["projectile_mass"] == pytest.approx(7850.0 * area, rel=1e-12)
    assert setup.bodies[1].volumes.sum() == pytest.approx(area, rel=1e-12)
    assert setup.bodies[1].positions[:, 1].min() == pytest.approx(p["dx"] / 2)
    r = PLATE.run({**COARSE, "projectile_outline": str(path)}, str(tmp_path / "run"), max_steps=20)["results"]
    assert r["projectile_particle_mass"] == pytest.approx(7850.0 * area, rel=1e-9)
    # Without an outline, the block as before.
    block = PLATE.particles(derived(PLATE, **COARSE)).bodies[1]
    assert block.volumes is None and np.array_equal(block.positions, lattice.rectangle(-0.01, 0.01, 0.0, 0.08, 0.002))


def test_bad_projectile_choices_are_refused_naming_the_parameter(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("-0.001, 0\n0.01, 0\n0.01, 0.02\n")
    cases = [
        ({"nose": "ogive"}, "nose: must be one of blunt, hemispherical, conical"),
        ({"nose": "hemispherical", "projectile_length": "0.006"},
         "projectile_length: with nose=hemispherical must exceed 0.333 D = 0.00666667 m"),
        ({"projectile_outline": str(tmp_path / "missing.csv")}, r"projectile_outline: .*missing.csv: no such outline file"),
        ({"projectile_outline": str(bad)}, r"projectile_outline: .*bad.csv: the meridian profile .* needs r = x >= 0"),
        ({"projectile_outline": mesh.OGIVE_PROFILE, "nose": "conical"}, "nose: a projectile_outline replaces"),
    ]
    for over, match in cases:
        with pytest.raises(ParameterError, match=match):
            derived(BORVIK, **over)
    proc = subprocess.run([sys.executable, "-m", "sphimpact", "run", "borvik-plate", "--set",
                           f"projectile_outline={tmp_path / 'missing.csv'}", "--out", str(tmp_path / "cli")],
                          capture_output=True, text=True, env={**os.environ, "OMP_NUM_THREADS": "1"})
    assert proc.returncode == 2 and "projectile_outline:" in proc.stderr and "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    # The profile read back in m is what the case fills.
    assert read_outline(mesh.OGIVE_PROFILE).bounds[0][0] == 0.0

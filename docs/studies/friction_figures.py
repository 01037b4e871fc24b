"""The figures of docs/validation.md (Friction and rigid planes), from the set-ups of
tests/test_friction.py (its helpers, imported), printed one line a check:

    python docs/studies/friction_figures.py checks   # slide to rest, incline, two blocks, bounce (~10 s)
    python docs/studies/friction_figures.py ground   # the slide on a surface of particles (~5 s)
    python docs/studies/friction_figures.py strip    # a copper strip on the plane and on its mirror image (~2 min)
"""
from __future__ import annotations

import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "tests"))
import sphimpact as si  # noqa: E402
import test_friction as tf  # noqa: E402


def slide(dx, mu=0.4, v0=2.0, g=100.0):
    sim = tf.block_on_plane(dx, 1e6, (0.0, -g), contact_friction_static=mu, contact_friction_kinetic=mu)
    v = sim.get("velocity")
    v[:, 0] = v0
    sim.set("velocity", v)
    x0, e0, worst, t0 = tf.mean_position(sim)[0], sim.energies(), 0.0, sim.time
    while tf.mean_velocity(sim)[0] > 1e-4:
        sim.run(sim.time + 0.001)
        worst = max(worst, abs(sim.energies()["total"] - e0["total"]))
    d, exact, e = tf.mean_position(sim)[0] - x0, v0**2 / (2 * mu * g), sim.energies()
    print(f"slide dx={dx}: distance {d * 1e3:.3f} mm vs {exact * 1e3:.3f} mm ({d / exact:.4f}); "
          f"friction work / KE0 {(e['friction_work'] - e0['friction_work']) / e0['kinetic']:.4f}; "
          f"balance {worst / e0['kinetic']:.2e}")


def checks():
    for dx in (0.01, 0.005):
        slide(dx)
    for tan, decay in ((0.35, 2.0), (0.45, 2.0), (0.45, 100.0), (0.55, 100.0), (0.6, 100.0)):
        vh, v, a = tf.incline(tan, decay)
        print(f"incline tan {tan} decay {decay} s/m: v {vh:.4f} m/s at 25 ms, {v:.4f} m/s at 50 ms, "
              f"acceleration {(v - vh) / 0.025:.3f} m/s^2 (kinetic {a:.3f})")
    for tan in (0.35, 0.45):  # a ten times stiffer block, the default decay
        vh, v, a = tf.incline(tan, 100.0, E=1e8)
        print(f"incline E = 100 MPa, tan {tan} decay 100 s/m: v {vh:.4f} m/s at 25 ms, {v:.4f} m/s at 50 ms, "
              f"acceleration {(v - vh) / 0.025:.3f} m/s^2 (kinetic {a:.3f})")
    s, f = tf.two_blocks(0.5), tf.two_blocks(0.0)
    m = s.get("mass")[s.body("upper").begin:s.body("upper").end].sum()
    p0 = m * np.array([3.0, -1.0])
    total = tf.body_momentum(s, "lower") + tf.body_momentum(s, "upper")
    print(f"two blocks: |P - P0| / |P0|_1 {np.abs(total - p0).max() / np.abs(p0).sum():.2e}; lower block's x "
          f"momentum {tf.body_momentum(s, 'lower')[0]:.3f} (frictionless {tf.body_momentum(f, 'lower')[0]:.3f}) of "
          f"{p0[0]:.3f}; balance {abs(s.energies()['total'] - s.start_energy) / (5 * m):.2e}")
    for mu in (0.0, 0.3):
        dx = 0.01
        sim = si.Simulation(dim=2, spacing=dx, contact_friction_static=mu, contact_friction_kinetic=mu)
        block = si.lattice.rectangle(0.0, 0.1, 0.0, 0.1, dx) + [0.0, 0.5 * dx]
        sim.add_rigid_plane([0.0, 0.0], [0.0, 1.0])
        sim.add_body("block", block, si.ElasticMaterial(youngs_modulus=1e6, **tf.SOFT), velocities=[1.0, -2.0])
        p0 = tf.body_momentum(sim, "block")
        sim.step()
        e0, k0 = sim.energies()["total"], 0.5 * sim.get("mass").sum() * 5.0
        sim.run(0.02)
        dp, impulse = tf.body_momentum(sim, "block") - p0, sim.wall_impulses()[0]
        print(f"bounce mu={mu}: impulse + dp {np.abs(dp + impulse).max() / np.abs(dp).max():.1e} of dp; "
              f"balance {abs(sim.energies()['total'] - e0) / k0:.2e}")


def ground(mu=0.4, v0=2.0, g=100.0, H=0.1):
    """The slide on a fixed layer of particles (contact distance factor cdf), and without friction."""
    for cdf, mu_ in ((1.0, mu), (1.2, mu), (1.5, mu), (1.0, 0.0)):
        dx = 0.01
        sim = si.Simulation(dim=2, spacing=dx, contact_friction_static=mu_, contact_friction_kinetic=mu_,
                            gravity_y=-g, contact_distance_factor=cdf)
        soft = si.ElasticMaterial(youngs_modulus=1e6, **tf.SOFT)
        floor = si.lattice.rectangle(-0.05, 0.45, -3 * dx, 0.0, dx)
        block = si.lattice.rectangle(0.0, 0.1, 0.0, H, dx)
        block[:, 1] += (cdf * (1 - 1000 * g * H / 1e6) - 1.0) * dx  # one partner below at equilibrium
        sim.add_body("floor", floor, soft, kinds="fixed")
        sim.add_body("block", block, soft)
        sel = slice(len(floor), None)
        for _ in range(40):
            sim.run(sim.time + 0.0005)
            sim.set("velocity", np.zeros((sim.n_particles, 2)))
        v = sim.get("velocity")
        v[sel, 0] = v0
        sim.set("velocity", v)
        m = sim.get("mass")[sel]
        x0, t0 = (m * sim.get("position")[sel, 0]).sum() / m.sum(), sim.time
        sim.run(t0 + 0.01)
        decel = (v0 - (m * sim.get("velocity")[sel, 0]).sum() / m.sum()) / 0.01 / g
        while (m * sim.get("velocity")[sel, 0]).sum() / m.sum() > 1e-3 and sim.time < t0 + 0.3:
            sim.run(sim.time + 0.002)
        d = (m * sim.get("position")[sel, 0]).sum() / m.sum() - x0
        ratio = f"distance / (v^2 / (2 mu g)) {d / (v0**2 / (2 * mu_ * g)):.3f}" if mu_ else "frictionless"
        print(f"on particles, r_c = {cdf} dx, mu {mu_}: {ratio}; deceleration over the first 10 ms {decel:.3f} g")


def strip():
    """A plane-strain copper strip of the Taylor bar's section at 190 m/s: on the plane, and meeting
    its mirror image (particle contact, no plane); energy drift and width."""
    from sphimpact.cases import get_case
    from sphimpact.cases import taylor_bar as tb
    case = get_case("taylor-bar")
    p = case.derive(case.resolve({}))
    dx = p["dx"]
    bar = si.lattice.rectangle(-p["diameter"] / 2, p["diameter"] / 2, 0, p["length"], dx)
    for mirror in (False, True):
        sim = si.Simulation(dim=2, spacing=dx, hourglass_alpha=0.1, av_alpha=0.5, av_beta=0.5,
                            viscosity_switch="balsara")
        sim.add_body("bar", bar, tb.bar_material(p), velocities=[0, -190.0])
        if mirror:
            sim.add_body("mirror", bar * [1.0, -1.0], tb.bar_material(p), velocities=[0, 190.0])
        else:
            sim.add_rigid_plane([0, 0], [0, 1])
        sim.step()
        e0, k0 = sim.energies()["total"], sim.energies()["kinetic"]
        for t in np.arange(10e-6, 61e-6, 10e-6):
            sim.run(t)
            x = sim.get("position")
            print(f"{'mirror' if mirror else 'plane'} {t * 1e6:.0f} us: energy drift "
                  f"{(sim.energies()['total'] - e0) / k0:+.4f} of KE0, width {np.ptp(x[:, 0]) * 1e3:.2f} mm")


if __name__ == "__main__":
    {"checks": checks, "ground": ground, "strip": strip}[sys.argv[1] if len(sys.argv) > 1 else "checks"]()

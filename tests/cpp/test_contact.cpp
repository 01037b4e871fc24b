// Penalty contact between bodies: the pair law, and two blocks colliding head-on.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sphimpact/solver/Simulation.h"

using namespace sphimpact;

TEST(PenaltyContact, ForceIsMinusTheDerivativeOfThePotential) {
  PenaltyContact c{2e9, 1e-3, 1e-3};
  for (double r : {0.1e-3, 0.5e-3, 0.9e-3, 0.999e-3}) {
    const double e = 1e-9;
    const double dUdr = (c.potential(r + e) - c.potential(r - e)) / (2 * e);
    EXPECT_NEAR(c.force(r), -dUdr, 1e-6 * c.force(r));
  }
  EXPECT_EQ(c.force(1e-3), 0.0);
  EXPECT_EQ(c.potential(2e-3), 0.0);
}

TEST(PenaltyContact, AShortenedSpringKeepsItsStiffnessAndItsPotential) {
  // A broken bond's contact from its break length 0.01 r_c, with the stiffness over r_c / 2.
  PenaltyContact c{2e9, 1e-3, 1e-5, 0.5e-3};
  for (double r : {0.1e-5, 0.5e-5, 0.9e-5}) {
    const double e = 1e-11;
    const double dUdr = (c.potential(r + e) - c.potential(r - e)) / (2 * e);
    EXPECT_NEAR(c.force(r), -dUdr, 1e-6 * c.force(r));
    EXPECT_NEAR(c.force(r), 2e9 * 1e-3 * (1e-5 - r) / 0.5e-3, 1e-9 * c.force(r));  // k A / l per metre
  }
  EXPECT_EQ(c.force(1e-5), 0.0);
  EXPECT_EQ(c.potential(1e-5), 0.0);
  EXPECT_EQ(c.stiffness_over(), 0.5e-3);
  EXPECT_EQ((PenaltyContact{2e9, 1e-3, 1e-3}.stiffness_over()), 1e-3);
}

TEST(Friction, StickBranchIsViscousSlipIsCoulombAndTheForceIsContinuousAndBounded) {
  const Friction f{0.5, 0.3, 100.0, 0.5};
  const double normal = 40.0, k = 2e6, m = 0.1;
  const double c = 2.0 * 0.5 * std::sqrt(k * m);
  const double s_stick = 0.5 * normal / c;
  EXPECT_DOUBLE_EQ(f.factor(normal, k, m, 0.5 * s_stick), c);  // stick: F = c s
  // At s* both branches give mu_s F_n; beyond, mu falls towards mu_k, never above mu_s F_n.
  EXPECT_NEAR(f.factor(normal, k, m, s_stick * (1 + 1e-12)) * s_stick, 0.5 * normal, 1e-9 * normal);
  for (double s : {1.01 * s_stick, 2 * s_stick, s_stick + 0.01, s_stick + 1.0}) {
    const double force = f.factor(normal, k, m, s) * s;
    EXPECT_LE(force, 0.5 * normal);
    EXPECT_GE(force, 0.3 * normal);
  }
  EXPECT_NEAR(f.factor(normal, k, m, s_stick + 1.0) * (s_stick + 1.0), 0.3 * normal, 1e-12 * normal);
  EXPECT_FALSE(Friction{}.active());
}

namespace {
// Two square elastic blocks, one at rest, one moving at v towards it along x.
Simulation<2> collision(double v) {
  SolverOptions o;
  o.spacing = 1e-3;
  o.as_epsilon = 0.0;
  o.plane = PlaneKind::Stress;
  o.formulation = Formulation::UpdatedLagrangian;
  Simulation<2> sim(o);
  MaterialParameters m;
  m.density = 7850; m.youngs_modulus = 210e9; m.poisson_ratio = 0.3;
  const int n = 8;
  for (int b = 0; b < 2; ++b) {
    std::vector<double> x, vel;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        x.push_back((i + 0.5) * 1e-3 + b * (n * 1e-3 + 0.2e-3));  // facing particles 1.2 dx apart
        x.push_back((j + 0.5) * 1e-3);
        vel.push_back(b == 0 ? v : 0.0);
        vel.push_back(0.0);
      }
    sim.add_body(b == 0 ? "striker" : "target", n * n, x.data(), nullptr, vel.data(), nullptr, m);
  }
  return sim;
}
double body_momentum(const Simulation<2>& sim, int body) {
  const auto& p = sim.particles();
  double s = 0;
  for (std::size_t i = 0; i < p.n; ++i)
    if (p.body[i] == body) s += (p.mass[i] + p.added_mass[i]) * p.velocity[i];
  return s;
}
}  // namespace

TEST(PenaltyContact, HeadOnCollisionConservesMomentumAndEnergyAndKeepsBodiesApart) {
  auto sim = collision(20.0);
  const double p0 = body_momentum(sim, 0) + body_momentum(sim, 1);
  sim.refresh();
  const double e0 = sim.energies().total();
  double min_gap = 1.0, max_contact = 0.0;
  const auto& p = sim.particles();
  for (int k = 0; k < 600; ++k) {
    sim.step();
    max_contact = std::max(max_contact, sim.energies().contact);
    for (std::size_t i = 0; i < p.n; ++i)
      for (std::size_t j = 0; j < p.n; ++j)
        if (p.body[i] == 0 && p.body[j] == 1)
          min_gap = std::min(min_gap, std::hypot(p.position[i] - p.position[j],
                                                 p.position[p.n + i] - p.position[p.n + j]));
  }
  const double p1 = body_momentum(sim, 0) + body_momentum(sim, 1);
  EXPECT_NEAR(p1, p0, 1e-12 * std::abs(p0));               // contact forces are equal and opposite
  EXPECT_GT(max_contact, 0.0);                              // the bodies did touch
  EXPECT_GT(body_momentum(sim, 1), 0.5 * p0);               // and the target was pushed
  EXPECT_GT(min_gap, 0.3e-3);                               // without passing through each other
  EXPECT_NEAR(sim.energies().total(), e0, 0.02 * e0);       // contact springs store, not create, energy
}

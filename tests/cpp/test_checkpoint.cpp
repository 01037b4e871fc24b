// Checkpoints of the solver (Checkpoint.cpp): a run continued from its saved state, in a simulation
// set up again or made from the state alone, takes the same steps bit for bit as the run never
// stopped, in both schemes, with plasticity and with bonds breaking; a state of another set-up or
// format is refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <random>
#include <vector>

#include "sphimpact/solver/Simulation.h"

using namespace sphimpact;

namespace {

MaterialParameters plastic_breaking(bool breaks) {
  MaterialParameters m;
  m.density = 7800; m.youngs_modulus = 200e9; m.poisson_ratio = 0.3;
  m.strength.kind = StrengthKind::J2;
  m.strength.yield_stress = 5e6;
  if (breaks) {
    m.failure.kind = FailureKind::Stretch;
    m.failure.critical_stretch = 2e-4;
  }
  return m;
}

// A jittered block with random velocities: it yields everywhere, and with breaks its bonds fail.
std::unique_ptr<Simulation<2>> body(Formulation form, bool breaks) {
  SolverOptions o;
  o.spacing = 0.01;
  o.as_epsilon = 0.0;
  o.formulation = form;
  auto sim = std::make_unique<Simulation<2>>(o);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  std::normal_distribution<double> g(0.0, 2.0);
  std::vector<double> x, v;
  for (int j = 0; j < 10; ++j)
    for (int i = 0; i < 16; ++i) {
      x.push_back((i + 0.5 + u(rng)) * 0.01);
      x.push_back((j + 0.5 + u(rng)) * 0.01);
      v.push_back(g(rng));
      v.push_back(g(rng));
    }
  sim->add_body("block", x.size() / 2, x.data(), nullptr, v.data(), nullptr, plastic_breaking(breaks));
  return sim;
}

void expect_same(const Simulation<2>& a, const Simulation<2>& b) {
  const ParticleStore<2>&p = a.particles(), &q = b.particles();
  ASSERT_EQ(p.n, q.n);
  EXPECT_EQ(p.id, q.id);
  EXPECT_EQ(p.position, q.position);
  EXPECT_EQ(p.velocity, q.velocity);
  EXPECT_EQ(p.deviatoric_stress, q.deviatoric_stress);
  EXPECT_EQ(p.plastic_strain, q.plastic_strain);
  EXPECT_EQ(p.damage, q.damage);
  EXPECT_EQ(a.time(), b.time());
  EXPECT_EQ(a.step_count(), b.step_count());
  EXPECT_EQ(a.broken_bond_count(), b.broken_bond_count());
  EXPECT_EQ(a.energies().total(), b.energies().total());
}

struct Scheme {
  Formulation form;
  bool breaks;
};

class Continued : public ::testing::TestWithParam<Scheme> {};

TEST_P(Continued, FromASavedStateTakesTheSameSteps) {
  const Scheme r = GetParam();
  auto whole = body(r.form, r.breaks);
  whole->steps(40);
  const SolverState state = whole->save_state();
  whole->steps(40);
  auto again = body(r.form, r.breaks);  // set up again, then the state read into it
  again->load_state(state);
  again->steps(40);
  auto alone = Simulation<2>::from_state(state);  // from the state alone
  alone->steps(40);
  EXPECT_GT(*std::max_element(whole->particles().plastic_strain.begin(), whole->particles().plastic_strain.end()), 0.0);
  if (r.breaks) {
    EXPECT_GT(whole->broken_bond_count(), 0u);
  }
  expect_same(*whole, *again);
  expect_same(*whole, *alone);
}

INSTANTIATE_TEST_SUITE_P(Checkpoint, Continued,
                         ::testing::Values(Scheme{Formulation::UpdatedLagrangian, false}, Scheme{Formulation::UpdatedLagrangian, true},
                                           Scheme{Formulation::TotalLagrangian, false}, Scheme{Formulation::TotalLagrangian, true}),
                         [](const ::testing::TestParamInfo<Scheme>& info) {
                           return std::string(info.param.form == Formulation::TotalLagrangian ? "Total" : "Updated") +
                                  (info.param.breaks ? "Breaking" : "Plastic");
                         });

TEST(Checkpoint, AStateOfAnotherSetUpOrFormatIsRefused) {
  auto a = body(Formulation::TotalLagrangian, false);
  a->steps(3);
  SolverState state = a->save_state();
  auto updated = body(Formulation::UpdatedLagrangian, false);
  EXPECT_THROW(updated->load_state(state), std::invalid_argument);
  SolverState other = state;
  other.integers["format"] = {0};
  EXPECT_THROW(Simulation<2>::from_state(other), std::invalid_argument);
  SolverState short_of = state;
  short_of.reals["particles/velocity"].pop_back();
  auto b = body(Formulation::TotalLagrangian, false);
  EXPECT_THROW(b->load_state(short_of), std::invalid_argument);
  Simulation<3> three(SolverOptions{a->options()});
  EXPECT_THROW(three.load_state(state), std::invalid_argument);
}

}  // namespace

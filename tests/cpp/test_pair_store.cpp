// The reference-pair store: the numbering of unordered pairs and find(i, j), f_ij and the copies
// derived from it, and the per-pair state arrays; and the store a total-Lagrangian run sets up.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sphimpact/solver/total_lagrangian/PairStore.h"
#include "sphimpact/solver/Simulation.h"

using namespace sphimpact;

namespace {

// An n x n lattice of spacing dx, component-major (x[c * N + i]).
std::vector<double> lattice(int n, double dx) {
  const std::size_t N = static_cast<std::size_t>(n * n);
  std::vector<double> X(2 * N);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const std::size_t k = static_cast<std::size_t>(j * n + i);
      X[k] = i * dx;
      X[N + k] = j * dx;
    }
  return X;
}

struct Built {
  std::vector<double> X;
  std::vector<std::int32_t> body;
  std::vector<std::int64_t> ids;
  PairStore<2> store;
};

Built build(int n = 8, double dx = 0.01, double radius = 0.025) {
  Built b;
  b.X = lattice(n, dx);
  const std::size_t N = b.X.size() / 2;
  b.body.assign(N, 0);
  for (std::size_t i = 0; i < N; ++i) b.ids.push_back(static_cast<std::int64_t>(i));
  b.store.build(b.X, N, radius, b.body.data());
  return b;
}

}  // namespace

TEST(PairStore, EveryEntryKnowsItsPairAndFindAgrees) {
  Built b = build();
  const PairStore<2>& s = b.store;
  EXPECT_EQ(s.entries(), 2 * s.pairs());
  std::vector<int> seen(s.pairs(), 0);
  for (std::size_t i = 0; i < s.particles(); ++i) {
    for (std::size_t q = s.begin(i); q < s.end(i); ++q) {
      const std::size_t j = s.list().index[q];
      EXPECT_EQ(q >= s.split(i), j > i);  // lower entries first, then the owned ones
      const std::size_t u = s.entry_pairs()[q];
      EXPECT_EQ(s.find(i, j), u);
      EXPECT_EQ(s.find(j, i), u);
      ++seen[u];
    }
  }
  for (int k : seen) EXPECT_EQ(k, 2);  // each pair from both ends
  EXPECT_EQ(s.find(0, 0), PairStore<2>::npos);
  EXPECT_EQ(s.find(0, s.particles() - 1), PairStore<2>::npos);  // opposite corners: not bonded
}

TEST(PairStore, FactorsReachRecordsFlagsAndTheLowerCopy) {
  Built b = build();
  PairStore<2>& s = b.store;
  s.allocate_records(PairStore<2>::kScalarRecord);
  s.enable_lower_copy(false);
  PairFactors factors;
  factors.set(10, 11, 0.0);
  factors.set(10, 18, 0.5);
  s.set_factors(factors, b.ids.data());
  std::vector<double> f;
  s.read_factors(f);
  ASSERT_EQ(f.size(), s.pairs());
  for (std::size_t u = 0; u < s.pairs(); ++u) {
    const double want = u == s.find(10, 11) ? 0.0 : u == s.find(10, 18) ? 0.5 : 1.0;
    EXPECT_EQ(f[u], want);
  }
  EXPECT_FALSE(s.all_unit());
  EXPECT_EQ(s.unit_rows()[10], 0);
  EXPECT_EQ(s.unit_rows()[11], 0);
  EXPECT_EQ(s.unit_rows()[0], 1);
  // The row-order copy of lower entries carries the same f (its last slot).
  ASSERT_TRUE(s.has_lower_copy());
  for (std::size_t i = 0; i < s.particles(); ++i) {
    const double* low = s.lower(i);
    for (std::size_t q = s.begin(i); q < s.split(i); ++q, low += 2) EXPECT_EQ(low[1], f[s.entry_pairs()[q]]);
  }
  // Back to intact: every copy follows.
  s.set_factors(PairFactors{}, b.ids.data());
  EXPECT_TRUE(s.all_unit());
  EXPECT_EQ(s.lower(11)[1], 1.0);
}

TEST(PairStore, StateArraysReadAndWriteInBulk) {
  Built b = build();
  PairStore<2>& s = b.store;
  EXPECT_EQ(s.state(PairState::HourglassSlip), nullptr);  // not allocated
  s.allocate_state(PairState::HourglassSlip, true);
  ASSERT_NE(s.state(PairState::HourglassSlip), nullptr);
  std::vector<double> values(s.pairs());
  for (std::size_t u = 0; u < values.size(); ++u) values[u] = 0.001 * static_cast<double>(u);
  s.write_state(PairState::HourglassSlip, values.data());
  std::vector<double> back;
  s.read_state(PairState::HourglassSlip, back);
  EXPECT_EQ(back, values);
  EXPECT_EQ(s.state(PairState::HourglassSlip)[s.find(3, 4)], values[s.find(4, 3)]);
}

TEST(PairStore, TotalLagrangianRunSetsUpItsStore) {
  SolverOptions o;
  o.spacing = 0.01;
  o.formulation = Formulation::TotalLagrangian;
  Simulation<2> sim(o);
  const std::vector<double> X = lattice(10, 0.01);
  const std::size_t N = X.size() / 2;
  std::vector<double> x(2 * N);  // row-major for add_body
  for (std::size_t i = 0; i < N; ++i) { x[2 * i] = X[i]; x[2 * i + 1] = X[N + i]; }
  MaterialParameters m;
  m.density = 1000; m.youngs_modulus = 2e6; m.poisson_ratio = 0.3975;
  sim.add_body("b", N, x.data(), nullptr, nullptr, nullptr, m);
  sim.set_pair_factor(0, 1, 0.25);
  sim.refresh();
  const PairStore<2>& s = sim.scheme<TotalLagrangian<2>>()->pairs();
  EXPECT_EQ(s.particles(), N);
  EXPECT_EQ(sim.pair_count(), s.entries());
  // Ids 0 and 1 are neighbours; their storage indices follow the re-sort.
  const auto& id = sim.particles().id;
  std::size_t a = N, b = N;
  for (std::size_t i = 0; i < N; ++i) {
    if (id[i] == 0) a = i;
    if (id[i] == 1) b = i;
  }
  const std::size_t u = s.find(a, b);
  ASSERT_NE(u, PairStore<2>::npos);
  std::vector<double> f;
  s.read_factors(f);
  EXPECT_EQ(f[u], 0.25);
}

TEST(PairStore, OnePairsFactorAndItsRefreshFollowTheRows) {
  Built b = build();
  PairStore<2>& s = b.store;
  s.allocate_records(PairStore<2>::kVectorRecord);
  s.refresh_factors();
  ASSERT_TRUE(s.all_unit());
  const std::size_t u = s.find(9, 10);
  s.set_factor(u, 0.25);
  EXPECT_EQ(s.factor(u), 0.25);
  s.refresh_factors();
  EXPECT_FALSE(s.all_unit());
  for (std::size_t i = 0; i < s.particles(); ++i) EXPECT_EQ(s.unit_rows()[i] == 0, i == 9 || i == 10) << i;
}

TEST(PairStore, WithDamageAFactorFromOutsideIsDamageThatNeverDecreases) {
  Built b = build();
  PairStore<2>& s = b.store;
  s.allocate_records(PairStore<2>::kVectorRecord);
  std::vector<double> D(s.pairs(), 0.0);  // the bonds' damage, by pair number
  const std::size_t u = s.find(3, 4), w = s.find(20, 21);
  D[u] = 0.6;  // damage of the run
  PairFactors factors;
  factors.set(b.ids[20], b.ids[21], 0.5);  // a cut from outside
  factors.set(b.ids[3], b.ids[4], 0.9);    // weaker than the run's damage: the damage stays
  s.set_factors(factors, b.ids.data(), D.data());
  EXPECT_DOUBLE_EQ(D[u], 0.6);
  EXPECT_DOUBLE_EQ(s.factor(u), 0.4);
  EXPECT_DOUBLE_EQ(D[w], 0.5);
  EXPECT_DOUBLE_EQ(s.factor(w), 0.5);
  EXPECT_EQ(s.unit_rows()[3], 0);
  EXPECT_EQ(s.unit_rows()[21], 0);
  EXPECT_EQ(s.unit_rows()[40], 1);
}

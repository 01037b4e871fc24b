// The cell list against brute force: random, clustered, 2D and 3D, with and without groups.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "sphimpact/neighbours/CellList.h"
#include "sphimpact/fracture/PairFactors.h"
#include "sphimpact/neighbours/SpatialOrder.h"

using namespace sphimpact;

namespace {

template <int Dim>
void compare(const std::vector<double>& x, std::size_t n, double radius, const std::int32_t* group,
             GroupMode mode = GroupMode::Same) {
  NeighbourList list;
  build_neighbour_list<Dim>(x.data(), n, radius, group, mode, list);
  std::set<std::pair<std::size_t, std::size_t>> got, want;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t q = list.offset[i]; q < list.offset[i + 1]; ++q) got.insert({i, list.index[q]});
  EXPECT_EQ(got.size(), list.size()) << "duplicate neighbours";
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) {
      if (i == j || (group && ((group[i] == group[j]) != (mode == GroupMode::Same)))) continue;
      double d2 = 0;
      for (int c = 0; c < Dim; ++c) { const double d = x[c * n + i] - x[c * n + j]; d2 += d * d; }
      if (d2 < radius * radius) want.insert({i, j});
    }
  EXPECT_EQ(got, want);
}

template <int Dim>
std::vector<double> random_points(std::size_t n, bool clustered, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 0.02);
  std::vector<double> x(Dim * n);
  std::vector<std::array<double, 3>> centres(4);
  for (auto& c : centres) for (double& v : c) v = u(rng);
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < Dim; ++c)
      x[c * n + i] = clustered ? centres[i % 4][c] + g(rng) : u(rng);
  return x;
}

}  // namespace

TEST(CellList, Random2D) { compare<2>(random_points<2>(800, false, 1), 800, 0.07, nullptr); }
TEST(CellList, Clustered2D) { compare<2>(random_points<2>(800, true, 2), 800, 0.03, nullptr); }
TEST(CellList, Random3D) { compare<3>(random_points<3>(700, false, 3), 700, 0.15, nullptr); }
TEST(CellList, Clustered3D) { compare<3>(random_points<3>(700, true, 4), 700, 0.02, nullptr); }
TEST(CellList, Groups) {
  const std::size_t n = 600;
  auto x = random_points<2>(n, false, 5);
  std::vector<std::int32_t> g(n);
  for (std::size_t i = 0; i < n; ++i) g[i] = static_cast<std::int32_t>(i % 3);
  compare<2>(x, n, 0.08, g.data());
  compare<2>(x, n, 0.08, g.data(), GroupMode::Different);  // contact pairs: other bodies only
}
TEST(CellList, WidelySpreadPointsStayCorrect) {
  // Two far-apart clumps: the grid would be huge; the builder enlarges cells instead.
  const std::size_t n = 200;
  auto x = random_points<2>(n, true, 6);
  for (std::size_t i = 0; i < n / 2; ++i) x[i] += 1e6;
  compare<2>(x, n, 0.03, nullptr);
}
TEST(CellList, RejectsNonFinite) {
  std::vector<double> x = {0.0, NAN, 0.0, 0.0};
  NeighbourList list;
  EXPECT_THROW(build_neighbour_list<2>(x.data(), 2, 0.1, nullptr, GroupMode::Same, list), std::runtime_error);
}

TEST(PairFactors, StoredByIdAndExpanded) {
  PairFactors f;
  f.set(3, 7, 0.25);
  EXPECT_DOUBLE_EQ(f.get(7, 3), 0.25);
  EXPECT_DOUBLE_EQ(f.get(3, 8), 1.0);
  f.set(7, 3, 1.0);  // back to intact: forgotten
  EXPECT_EQ(f.size(), 0u);
  EXPECT_THROW(f.set(1, 2, 1.5), std::invalid_argument);
}

TEST(PairFactors, ExpandingOverAListNeverBuiltFillsNothing) {
  // A total-Lagrangian run has no current-configuration list; a factor set mid-run expanded over
  // it once read offsets that did not exist (a crash in Simulation::set_pair_factor).
  PairFactors f;
  f.set(0, 1, 0.0);
  const std::int64_t ids[2] = {0, 1};
  std::vector<double> per_entry{0.5};
  f.expand(NeighbourList{}, ids, per_entry);
  EXPECT_TRUE(per_entry.empty());
}

TEST(SpatialOrder, MortonCodesInterleaveTheCellBits) {
  const std::uint64_t a[2] = {0b11, 0b00}, b[2] = {0b00, 0b11}, c[3] = {1, 1, 1}, d[3] = {0, 0, 2};
  EXPECT_EQ(morton_code<2>(a), 0b0101u);
  EXPECT_EQ(morton_code<2>(b), 0b1010u);
  EXPECT_EQ(morton_code<3>(c), 0b111u);
  EXPECT_EQ(morton_code<3>(d), 0b100000u);
}
TEST(SpatialOrder, IsAPermutationKeepingGroupsContiguousAndNeighboursClose) {
  const std::size_t n = 400;
  auto x = random_points<2>(n, false, 9);
  std::vector<std::int32_t> g(n);
  for (std::size_t i = 0; i < n; ++i) g[i] = i < 150 ? 0 : 1;  // two bodies, contiguous ranges
  const auto order = spatial_order<2>(x.data(), n, 0.01, g.data());
  std::vector<std::uint32_t> sorted(order);
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t k = 0; k < n; ++k) ASSERT_EQ(sorted[k], k);
  for (std::size_t k = 0; k < n; ++k) EXPECT_EQ(g[order[k]], k < 150 ? 0 : 1);  // ranges unchanged
  // Locality: consecutive particles in the new order are much closer than in the random input.
  auto mean_step = [&](auto idx) {
    double s = 0.0;
    for (std::size_t k = 151; k < n; ++k) {
      const std::size_t i = idx(k - 1), j = idx(k);
      s += std::hypot(x[i] - x[j], x[n + i] - x[n + j]);
    }
    return s / (n - 151);
  };
  EXPECT_LT(mean_step([&](std::size_t k) { return order[k]; }),
            0.3 * mean_step([](std::size_t k) { return k; }));
}

// The sweep order of a long strip: lexicographic along its long axis, so every neighbour of a
// particle lies within a couple of cross-sections in storage (the Morton order of the same strip
// has wider seams), and the reach estimate bounds what the neighbour list finds.
TEST(SweepOrder, LongStripHasShortReachAndTheEstimateBoundsIt) {
  const std::size_t nx = 200, ny = 8, n = nx * ny;
  const double dx = 0.01, support = 2.6 * dx;
  std::vector<double> x(2 * n);
  std::vector<std::size_t> shuffled(n);
  for (std::size_t k = 0; k < n; ++k) shuffled[k] = k;
  std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937(3));
  for (std::size_t k = 0; k < n; ++k) {  // the strip along y (so the long axis is not simply x)
    const std::size_t p = shuffled[k];
    x[k] = dx * static_cast<double>(p % ny);
    x[n + k] = dx * static_cast<double>(p / ny);
  }
  const SweepOrder s = sweep_order<2>(x.data(), n, 0.5 * dx, support, nullptr);
  std::vector<std::uint32_t> sorted(s.order);
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t k = 0; k < n; ++k) ASSERT_EQ(sorted[k], k);
  for (std::size_t k = 1; k < n; ++k) EXPECT_LE(x[n + s.order[k - 1]], x[n + s.order[k]]);  // along the long axis
  // Estimate: n (support + cell) / (extent + cell) = 1600 * 0.031 / 1.995 = 24.9 -> 25.
  EXPECT_EQ(s.reach, 25u);
  auto reach_of = [&](const std::vector<std::uint32_t>& order) {
    std::vector<double> y(2 * n);
    for (std::size_t k = 0; k < n; ++k) { y[k] = x[order[k]]; y[n + k] = x[n + order[k]]; }
    NeighbourList list;
    build_neighbour_list<2>(y.data(), n, support, nullptr, GroupMode::Same, list);
    std::size_t r = 0;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t q = list.offset[i]; q < list.offset[i + 1]; ++q)
        r = std::max<std::size_t>(r, list.index[q] > i ? list.index[q] - i : i - list.index[q]);
    return r;
  };
  const std::size_t sweep_reach = reach_of(s.order);
  EXPECT_EQ(sweep_reach, 2 * ny + 1);  // two rows along, one across: (r, c) to (r + 2, c + 1)
  EXPECT_LE(sweep_reach, s.reach);
  // Morton order's seams: 39 here, on a strip only 8 wide (12 800 on the 101-wide plate).
  EXPECT_GT(reach_of(spatial_order<2>(x.data(), n, 0.5 * dx, nullptr)), 2 * sweep_reach);
}

TEST(SweepOrder, KeepsGroupsContiguousEachAlongItsOwnLongAxis) {
  const std::size_t n = 300;
  std::vector<double> x(2 * n);
  std::vector<std::int32_t> g(n);
  for (std::size_t k = 0; k < n; ++k) {  // group 0: a strip along x; group 1: a strip along y
    g[k] = k % 3 == 0 ? 1 : 0;
    const double t = 0.01 * static_cast<double>(k), w = 0.001 * static_cast<double>(k % 5);
    x[k] = g[k] == 0 ? t : 5.0 + w;
    x[n + k] = g[k] == 0 ? w : t;
  }
  const SweepOrder s = sweep_order<2>(x.data(), n, 0.005, 0.02, g.data());
  std::size_t k = 0;
  for (; k < n && g[s.order[k]] == 0; ++k) if (k > 0) { EXPECT_LE(x[s.order[k - 1]], x[s.order[k]]); }
  const std::size_t first1 = k;
  EXPECT_EQ(first1, 200u);
  for (; k < n; ++k) {
    EXPECT_EQ(g[s.order[k]], 1);
    if (k > first1) {
      EXPECT_LE(x[n + s.order[k - 1]], x[n + s.order[k]]);
    }
  }
}

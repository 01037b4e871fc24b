// The decomposition's pure parts (distributed/Partition.h, BlockSums.h), without MPI: where the
// ranks' ranges are cut, who sends whom which particles and which pairs, and the block sums every
// rank count shares (the fixed tree over the blocks, merged from any cuts), and the contact halo
// (each rank's candidate rows listed among the particles near it, as the serial list has them).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "sphimpact/distributed/BlockSums.h"
#include "sphimpact/distributed/Partition.h"

using namespace sphimpact;
using namespace sphimpact::distributed;

namespace {

// A chain of n particles, each bonded to those within `reach` places: both directions of each pair.
NeighbourList chain(std::size_t n, std::size_t reach) {
  NeighbourList f;
  f.offset.push_back(0);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i > reach ? i - reach : 0; j < std::min(n, i + reach + 1); ++j)
      if (j != i) f.index.push_back(static_cast<std::uint32_t>(j));
    f.offset.push_back(f.index.size());
  }
  return f;
}

// What rank r's m-th neighbour expects to receive from r (its list in r's slot): what r must send.
const std::vector<std::uint32_t>& expected_from(const std::vector<GhostPlan>& plans, int r, std::size_t m) {
  const GhostPlan& other = plans[static_cast<std::size_t>(plans[static_cast<std::size_t>(r)].neighbours[m])];
  std::size_t back = 0;
  while (other.neighbours[back] != r) ++back;
  return other.recv[back];
}

}  // namespace

TEST(Partition, CutsFallOnBlockBoundariesAndBalanceTheCost) {
  std::vector<double> cost(1000, 1.0);
  for (std::size_t i = 600; i < 1000; ++i) cost[i] = 3.0;  // a costly zone (plastic, say) at the end
  const std::vector<std::size_t> cuts = cost_cuts(cost, 3);
  ASSERT_EQ(cuts.size(), 4u);
  EXPECT_EQ(cuts.front(), 0u);
  EXPECT_EQ(cuts.back(), 1000u);
  double total = 0.0;
  for (double c : cost) total += c;
  for (std::size_t r = 0; r < 3; ++r) {
    EXPECT_LT(cuts[r], cuts[r + 1]);
    if (r > 0) {
      EXPECT_EQ(cuts[r] % kBlock, 0u);
    }
    double share = 0.0;
    for (std::size_t i = cuts[r]; i < cuts[r + 1]; ++i) share += cost[i];
    EXPECT_LT(std::abs(share - total / 3.0), 3.0 * kBlock) << "rank " << r;  // within one block's cost
  }
}

TEST(Partition, EveryRankGetsABlockAndTooManyRanksAreRefused) {
  const std::vector<std::size_t> cuts = cost_cuts(std::vector<double>(3 * kBlock, 1.0), 3);
  EXPECT_EQ(cuts, (std::vector<std::size_t>{0, kBlock, 2 * kBlock, 3 * kBlock}));
  try {
    cost_cuts(std::vector<double>(kBlock + 1, 1.0), 3);
    FAIL() << "three ranks for two blocks";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ranks must be at most"), std::string::npos);
  }
}

TEST(Partition, WhatOneRankSendsIsWhatTheOtherExpects) {
  const std::size_t n = 400, reach = 3;
  const NeighbourList f = chain(n, reach);
  const std::vector<std::size_t> cuts = {0, 128, 256, 400};
  std::vector<GhostPlan> plans;
  for (int r = 0; r < 3; ++r) plans.push_back(ghost_plan(f, cuts, r));
  EXPECT_EQ(plans[0].neighbours, std::vector<int>{1});
  EXPECT_EQ(plans[1].neighbours, (std::vector<int>{0, 2}));
  // Rank 1's ghosts from rank 0 are exactly the partners of its particles below 128.
  EXPECT_EQ(plans[1].recv[0], (std::vector<std::uint32_t>{125, 126, 127}));
  EXPECT_EQ(plans[1].send[0], (std::vector<std::uint32_t>{128, 129, 130}));
  for (int r = 0; r < 3; ++r)
    for (std::size_t m = 0; m < plans[r].neighbours.size(); ++m) {
      EXPECT_EQ(plans[r].send[m], expected_from(plans, r, m));
      for (std::uint32_t j : plans[r].recv[m]) EXPECT_EQ(owner_of(cuts, j), plans[r].neighbours[m]);
    }
}

TEST(Partition, EachPairAcrossACutIsShippedByItsOwnersRankToItsPartnersAlone) {
  const std::size_t n = 400, reach = 3;
  const NeighbourList f = chain(n, reach);
  const std::vector<std::size_t> cuts = {0, 128, 256, 400};
  std::vector<std::uint32_t> owner, partner;  // pairs numbered by owner (the lower end), as PairStore's
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t q = f.offset[i]; q < f.offset[i + 1]; ++q)
      if (f.index[q] > i) {
        owner.push_back(static_cast<std::uint32_t>(i));
        partner.push_back(f.index[q]);
      }
  std::vector<GhostPlan> plans;
  for (int r = 0; r < 3; ++r) plans.push_back(pair_plan(owner, partner, cuts, r, ghost_plan(f, cuts, r).neighbours));
  // Across the cut at 128: the pairs (125..127, 128..130) with their ends at most 3 apart, owned by rank 0.
  std::vector<std::uint32_t> across;
  for (std::size_t u = 0; u < owner.size(); ++u)
    if (owner[u] < 128 && partner[u] >= 128) across.push_back(static_cast<std::uint32_t>(u));
  ASSERT_EQ(across.size(), 6u);
  EXPECT_EQ(plans[0].send[0], across);  // rank 0's one neighbour is rank 1
  EXPECT_TRUE(plans[0].recv[0].empty());  // rank 1 owns none of them
  EXPECT_EQ(plans[1].recv[0], across);
  EXPECT_TRUE(plans[1].send[0].empty());
  std::size_t shipped = 0;
  for (int r = 0; r < 3; ++r)
    for (std::size_t m = 0; m < plans[r].neighbours.size(); ++m) {
      EXPECT_EQ(plans[r].send[m], expected_from(plans, r, m));
      for (std::uint32_t u : plans[r].send[m]) {
        EXPECT_EQ(owner_of(cuts, owner[u]), r);
        EXPECT_EQ(owner_of(cuts, partner[u]), plans[r].neighbours[m]);
      }
      shipped += plans[r].send[m].size();
    }
  EXPECT_EQ(shipped, 12u);  // every pair across either cut, once
}

TEST(Partition, TheForcePassRowsCoverEveryPairOfTheRangeOnceAndOnlyInteriorOnesNeedNoGhost) {
  const std::size_t n = 60, reach = 3, a = 20, b = 40;
  const NeighbourList f = chain(n, reach);
  std::vector<std::size_t> split(n);  // each row's owned part: its partners above it
  for (std::size_t i = 0; i < n; ++i) {
    split[i] = f.offset[i];
    while (split[i] < f.offset[i + 1] && f.index[split[i]] < i) ++split[i];
  }
  const ForceRows rows = force_rows(f, split, a, b, reach);
  // The pairs each row's pass computes: its whole owned part for a row of the range, the part
  // inside [a, b) for a ghost's row below it. Every pair with an end in [a, b) exactly once.
  std::vector<int> computed(n * n, 0);
  auto computes = [&](std::uint32_t i, bool needs_no_ghost) {
    for (std::size_t q = split[i]; q < f.offset[i + 1]; ++q) {
      const std::size_t j = f.index[q];
      if (i < a && (j < a || j >= b)) continue;
      ++computed[i * n + j];
      if (needs_no_ghost) {
        EXPECT_TRUE(i >= a && j < b) << "interior row " << i << " reads ghost " << j;
      }
    }
  };
  for (std::uint32_t i : rows.interior) computes(i, true);
  bool ghost_seen = false;
  for (std::uint32_t i : rows.boundary) {
    computes(i, false);
    bool reads_ghost = i < a;
    for (std::size_t q = split[i]; q < f.offset[i + 1]; ++q) reads_ghost = reads_ghost || f.index[q] >= b;
    EXPECT_TRUE(reads_ghost) << "boundary row " << i << " reads no ghost";
    ghost_seen = ghost_seen || i < a;
  }
  EXPECT_TRUE(ghost_seen);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < std::min(n, i + reach + 1); ++j) {
      const bool in_range = (i >= a && i < b) || (j >= a && j < b);
      EXPECT_EQ(computed[i * n + j], in_range ? 1 : 0) << "pair " << i << "-" << j;
    }
  EXPECT_EQ(rows.interior.size(), b - a - reach);  // the last `reach` rows reach beyond b
  EXPECT_EQ(rows.boundary.size(), 2 * reach);
}

namespace {

// Two bodies side by side along x, optionally with a far outlier (which widens the serial grid's
// cells): n points ordered along x, as the storage order's curve keeps ranks compact. group: as the
// contact build's, every particle its own in the first (fracturing) body, -1 in the second.
template <int Dim>
std::vector<double> two_bodies(std::size_t n, std::vector<std::int32_t>& group, bool outlier) {
  std::mt19937 rng(11 + Dim);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<std::array<double, Dim>> p(n);
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < Dim; ++c) p[i][c] = c == 0 ? 4.0 * u(rng) : u(rng);
  if (outlier) p[n / 2][0] = 1e3;
  std::sort(p.begin(), p.end());
  std::vector<double> x(Dim * n);
  group.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int c = 0; c < Dim; ++c) x[c * n + i] = p[i][c];
    group[i] = p[i][0] < 2.0 ? static_cast<std::int32_t>(i) : -1;
  }
  return x;
}

// Each rank's rows, listed among its halo on the whole run's grid, against the serial list: the
// same entries in the same order. The ranks' plans are completed as Domain::set_route_from_sends does,
// each rank's recv from a neighbour being what that neighbour sends it.
template <int Dim>
void halo_rows_are_serial(bool outlier) {
  const std::size_t n = 900;
  std::vector<std::int32_t> group;
  const std::vector<double> x = two_bodies<Dim>(n, group, outlier);
  const double radius = 0.12;
  NeighbourList serial;
  build_neighbour_list<Dim>(x.data(), n, radius, group.data(), GroupMode::Different, serial);
  ASSERT_GT(serial.size(), 0u);
  const std::vector<std::size_t> cuts = {0, 300, 450, 640, n};
  const int R = static_cast<int>(cuts.size()) - 1;
  // The bodies' ranges (the first body is x < 2), and each rank's box of each (empty: none there).
  const std::size_t k = static_cast<std::size_t>(std::count_if(group.begin(), group.end(), [](std::int32_t g) { return g >= 0; }));
  const std::size_t bodies[3] = {0, k, n};
  ASSERT_TRUE(k > 300 && k < 640) << "a rank holds both bodies";
  std::vector<double> boxes(2 * 2 * Dim * R);
  std::array<double, Dim> lo, hi, glo, ghi;
  glo.fill(1e300);
  ghi.fill(-1e300);
  for (int r = 0; r < R; ++r)
    for (std::size_t body = 0; body < 2; ++body) {
      const std::size_t b0 = std::clamp(bodies[body], cuts[r], cuts[r + 1]);
      bounding_box<Dim>(x.data(), n, b0, std::clamp(bodies[body + 1], b0, cuts[r + 1]), lo, hi);
      for (int c = 0; c < Dim; ++c) {
        boxes[(2 * r + body) * 2 * Dim + c] = lo[c];
        boxes[(2 * r + body) * 2 * Dim + Dim + c] = hi[c];
        glo[c] = std::min(glo[c], lo[c]);
        ghi[c] = std::max(ghi[c], hi[c]);
      }
    }
  std::vector<GhostPlan> plans;
  for (int r = 0; r < R; ++r) plans.push_back(halo_sends<Dim>(x.data(), n, boxes, 2, cuts[r], cuts[r + 1], r, radius * 1.000001));
  std::size_t largest_halo = 0;
  for (int r = 0; r < R; ++r) {
    SearchScope<Dim> scope;
    for (std::size_t i = cuts[r]; i < cuts[r + 1]; ++i) scope.points.push_back(static_cast<std::uint32_t>(i));
    const GhostPlan& mine = plans[static_cast<std::size_t>(r)];
    std::size_t halo = 0;
    for (std::size_t m = 0; m < mine.neighbours.size(); ++m) {
      const GhostPlan& other = plans[static_cast<std::size_t>(mine.neighbours[m])];
      const auto back = std::find(other.neighbours.begin(), other.neighbours.end(), r);
      ASSERT_NE(back, other.neighbours.end()) << "rank " << mine.neighbours[m] << " does not name rank " << r;
      const std::vector<std::uint32_t>& sent = other.send[static_cast<std::size_t>(back - other.neighbours.begin())];
      scope.points.insert(scope.points.end(), sent.begin(), sent.end());
      halo += sent.size();
    }
    largest_halo = std::max(largest_halo, halo);
    std::sort(scope.points.begin(), scope.points.end());
    NeighbourList rows;
    build_neighbour_rows<Dim>(x.data(), n, cell_grid<Dim>(glo, ghi, radius, n), radius, scope.points.data(),
                              scope.points.size(), cuts[r], cuts[r + 1], group.data(), GroupMode::Different, rows);
    for (std::size_t i = 0; i < n; ++i) {
      const bool own = i >= cuts[r] && i < cuts[r + 1];
      const std::vector<std::uint32_t> want(serial.index.begin() + static_cast<std::ptrdiff_t>(serial.offset[i]),
                                            serial.index.begin() + static_cast<std::ptrdiff_t>(serial.offset[i + 1]));
      const std::vector<std::uint32_t> got(rows.index.begin() + static_cast<std::ptrdiff_t>(rows.offset[i]),
                                           rows.index.begin() + static_cast<std::ptrdiff_t>(rows.offset[i + 1]));
      if (own) {
        EXPECT_EQ(got, want) << "rank " << r << ", row " << i;
      } else {
        EXPECT_TRUE(got.empty()) << "rank " << r << " lists row " << i << " it does not own";
      }
    }
  }
  EXPECT_LT(largest_halo, n / 5);  // the halo is the particles near a rank, not the whole run
}

}  // namespace

TEST(ContactHalo, EachRanksRowsAmongItsHaloAreTheSerialRowsInTheirOrder2D) { halo_rows_are_serial<2>(false); }
TEST(ContactHalo, EachRanksRowsAmongItsHaloAreTheSerialRowsInTheirOrder3D) { halo_rows_are_serial<3>(false); }
TEST(ContactHalo, SoOnTheWidenedCellsOfASpreadRun) { halo_rows_are_serial<2>(true); }

namespace {

// The tree written out as its definition: node (l, m) is its children's sum, or its left child
// where the right one starts past the last block; leaves are the blocks' partials.
double tree_node(const std::vector<double>& part, std::size_t l, std::size_t m) {
  if (l == 0) return part[m];
  const double left = tree_node(part, l - 1, 2 * m);
  return ((2 * m + 1) << (l - 1)) < part.size() ? left + tree_node(part, l - 1, 2 * m + 1) : left;
}

double tree_sum(const std::vector<double>& part) {
  std::size_t root = 0;
  while ((std::size_t{1} << root) < part.size()) ++root;
  return part.empty() ? 0.0 : tree_node(part, root, 0);
}

// Values spread over eight decades with both signs: any change of the order of addition shows.
std::vector<double> spread_values(std::size_t n) {
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = std::sin(0.37 * static_cast<double>(i)) * std::pow(10.0, (i % 9) - 4.0);
  return v;
}

// One rank's tree: the blocks of [b0, b1) of values v (K = 2: v and 3 v).
PartialTree rank_tree(const std::vector<double>& v, std::size_t b0, std::size_t b1) {
  PartialTree t;
  t.reset(2, block_count(v.size()));
  for (std::size_t b = b0; b < b1; ++b) {
    double part[2] = {0.0, 0.0};
    for (std::size_t i = b * kBlock; i < std::min(v.size(), (b + 1) * kBlock); ++i) {
      part[0] += v[i];
      part[1] += 3.0 * v[i];
    }
    t.push_block(b, part);
  }
  return t;
}

}  // namespace

TEST(BlockSums, TheSerialSumIsTheFixedTreeOverTheBlocksEachInIndexOrder) {
  for (std::size_t n : {std::size_t{1}, kBlock, 3 * kBlock + 17, 37 * kBlock + 5, 64 * kBlock}) {
    const std::vector<double> v = spread_values(n);
    BlockReduction sum;
    double total[2];
    sum.sum(nullptr, n, 2, [&](std::size_t i, double* s) { s[0] += v[i]; s[1] += 2.0 * v[i]; }, total);
    std::vector<double> part(block_count(n), 0.0);  // each block in index order
    for (std::size_t i = 0; i < n; ++i) part[i / kBlock] += v[i];
    EXPECT_EQ(total[0], tree_sum(part)) << n << " particles";
    EXPECT_EQ(total[1], 2.0 * tree_sum(part)) << n << " particles";  // doubling is exact
  }
  double none = 1.0;
  BlockReduction().sum(nullptr, 0, 1, [](std::size_t, double*) {}, &none);
  EXPECT_EQ(none, 0.0);
}

TEST(BlockSums, AnyCutsMergedInAnyGroupingGiveTheSerialBits) {
  const std::size_t n = 37 * kBlock + 5, blocks = block_count(n);  // 38 blocks: no power of two
  const std::vector<double> v = spread_values(n);
  double serial[2];
  PartialTree whole = rank_tree(v, 0, blocks);
  whole.total(serial);
  std::vector<double> part(blocks, 0.0);
  for (std::size_t i = 0; i < n; ++i) part[i / kBlock] += v[i];
  ASSERT_EQ(serial[0], tree_sum(part));
  // Cuts: one rank a block, uneven ranges, an empty range, cuts on and off the tree's nodes.
  const std::vector<std::vector<std::size_t>> cut_sets = {
      {0, 19, 38}, {0, 1, 2, 3, 38}, {0, 5, 5, 22, 31, 38}, {0, 13, 26, 37, 38}, {0, 0, 38, 38}};
  for (const std::vector<std::size_t>& cuts : cut_sets) {
    std::vector<PartialTree> ranks;
    for (std::size_t r = 0; r + 1 < cuts.size(); ++r) ranks.push_back(rank_tree(v, cuts[r], cuts[r + 1]));
    // In rank order from the left, from the right (each rank's tree merged into the next one's
    // buffer, as an MPI reduction does), in pairs of neighbours level by level, and from the left
    // with the operands passed the other way round.
    std::vector<PartialTree> left = ranks, right = ranks, pairs = ranks, swapped = ranks;
    for (std::size_t r = 1; r < ranks.size(); ++r) PartialTree::merge(left[r - 1].data(), left[r].data());
    for (std::size_t r = ranks.size() - 1; r > 0; --r) {
      PartialTree::merge(right[r - 1].data(), right[r].data());
      right[r - 1] = right[r];
    }
    while (pairs.size() > 1) {
      std::vector<PartialTree> next;
      for (std::size_t r = 0; r < pairs.size(); r += 2) {
        if (r + 1 < pairs.size()) PartialTree::merge(pairs[r].data(), pairs[r + 1].data());
        next.push_back(pairs[std::min(r + 1, pairs.size() - 1)]);
      }
      pairs = next;
    }
    for (std::size_t r = 1; r < ranks.size(); ++r) {
      PartialTree::merge(swapped[r].data(), swapped[r - 1].data());
      swapped[r] = swapped[r - 1];
    }
    for (PartialTree* t : {&left.back(), &right.front(), &pairs.front(), &swapped.back()}) {
      double got[2];
      t->total(got);
      EXPECT_EQ(got[0], serial[0]);
      EXPECT_EQ(got[1], serial[1]);
    }
  }
}

TEST(BlockSums, ATreeMissingBlocksIsAnErrorNotAWrongSum) {
  const std::vector<double> v = spread_values(10 * kBlock);
  PartialTree t = rank_tree(v, 0, 7);
  double got[2];
  EXPECT_THROW(t.total(got), std::logic_error);
}

TEST(BlockSums, TheWidestRangeOfADeepTreeFitsItsBuffer) {
  // [1, 1024) of 1025 blocks: two nodes on nearly every level of an 11-level tree.
  const std::size_t n = 1025 * kBlock;
  const std::vector<double> v = spread_values(n);
  double serial[2], got[2];
  rank_tree(v, 0, 1025).total(serial);
  std::vector<PartialTree> ranks = {rank_tree(v, 0, 1), rank_tree(v, 1, 1024), rank_tree(v, 1024, 1025)};
  PartialTree::merge(ranks[0].data(), ranks[1].data());
  PartialTree::merge(ranks[1].data(), ranks[2].data());
  ranks[2].total(got);
  EXPECT_EQ(got[0], serial[0]);
  EXPECT_EQ(got[1], serial[1]);
}

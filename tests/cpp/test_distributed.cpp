// The decomposition's pure parts (distributed/Partition.h, BlockSums.h), without MPI: where the
// ranks' ranges are cut, who sends whom which particles and which pairs, and the block sums every
// rank count shares.
#include <gtest/gtest.h>

#include <cmath>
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
    if (r > 0) EXPECT_EQ(cuts[r] % kBlock, 0u);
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

TEST(BlockSums, TheSameBitsWhateverTheCutsAndTheBlocksInOrder) {
  const std::size_t n = 3 * kBlock + 17;  // a last block that is not full
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = std::sin(0.37 * static_cast<double>(i)) * std::pow(10.0, (i % 7) - 3.0);
  BlockReduction sum;
  double total[2];
  sum.sum(nullptr, n, 2, [&](std::size_t i, double* s) { s[0] += v[i]; s[1] += 2.0 * v[i]; }, total);
  double expected = 0.0;
  for (std::size_t b = 0; b * kBlock < n; ++b) {  // each block in index order, the blocks in order
    double part = 0.0;
    for (std::size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i) part += v[i];
    expected += part;
  }
  EXPECT_EQ(total[0], expected);
  EXPECT_EQ(total[1], 2.0 * expected);  // doubling is exact
}

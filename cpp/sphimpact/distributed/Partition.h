#pragma once
// The decomposition itself, pure functions of the reference family (internal to the solver; no MPI,
// so the serial tests check it): where the ranks' ranges are cut, who owns a particle, and which
// particles each pair of ranks must send each other.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "sphimpact/distributed/BlockSums.h"
#include "sphimpact/neighbours/CellList.h"

namespace sphimpact::distributed {

using ::sphimpact::GhostPlan;

/// The ranks' range starts (ranks + 1 values, the last n): the global order cut on block
/// boundaries where the running cost (cost[i] per particle) comes nearest to equal shares, each
/// rank at least one block.
inline std::vector<std::size_t> cost_cuts(const std::vector<double>& cost, int ranks) {
  const std::size_t n = cost.size(), B = block_count(n), R = static_cast<std::size_t>(ranks);
  if (R > B)
    throw std::invalid_argument("ranks must be at most the run's blocks of " + std::to_string(kBlock) +
                                " particles (" + std::to_string(B) + "), got " + std::to_string(R));
  std::vector<double> prefix(B + 1, 0.0);
  for (std::size_t b = 0; b < B; ++b) {
    double s = 0.0;
    for (std::size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i) s += cost[i];
    prefix[b + 1] = prefix[b] + s;
  }
  std::vector<std::size_t> block_cut(R + 1, 0);
  block_cut[R] = B;
  for (std::size_t r = 1; r < R; ++r) {
    const double target = prefix[B] * static_cast<double>(r) / static_cast<double>(R);
    std::size_t k = block_cut[r - 1] + 1;
    while (k < B && prefix[k] < target) ++k;
    if (k > block_cut[r - 1] + 1 && target - prefix[k - 1] < prefix[k] - target) --k;
    block_cut[r] = std::min(k, B - (R - r));  // leave a block for each rank after
  }
  std::vector<std::size_t> cuts(R + 1);
  for (std::size_t r = 0; r <= R; ++r) cuts[r] = std::min(n, block_cut[r] * kBlock);
  return cuts;
}

/// The rank whose range holds particle i.
inline int owner_of(const std::vector<std::size_t>& cuts, std::size_t i) {
  return static_cast<int>(std::upper_bound(cuts.begin(), cuts.end(), i) - cuts.begin()) - 1;
}

/// Who exchanges what with rank `rank` (GhostPlan, Domain.h): the ranks it shares pairs with
/// (ascending), and per such rank the particles it sends (its own with a partner there) and
/// receives (its ghosts: the partners of its particles owned there), each ascending. The family
/// (or the contact candidates) is symmetric, so what one rank sends is exactly what the other
/// expects to receive, in the same order.
inline GhostPlan ghost_plan(const NeighbourList& family, const std::vector<std::size_t>& cuts, int rank) {
  const std::size_t b = cuts[static_cast<std::size_t>(rank)], e = cuts[static_cast<std::size_t>(rank) + 1];
  const std::size_t R = cuts.size() - 1;
  std::vector<std::vector<std::uint32_t>> send(R), recv(R);
  for (std::size_t i = b; i < e; ++i)
    for (std::size_t q = family.offset[i]; q < family.offset[i + 1]; ++q) {
      const std::size_t j = family.index[q];
      if (j >= b && j < e) continue;
      const std::size_t s = static_cast<std::size_t>(owner_of(cuts, j));
      recv[s].push_back(static_cast<std::uint32_t>(j));
      if (send[s].empty() || send[s].back() != i) send[s].push_back(static_cast<std::uint32_t>(i));
    }
  GhostPlan plan;
  for (std::size_t s = 0; s < R; ++s) {
    if (recv[s].empty()) continue;
    std::sort(recv[s].begin(), recv[s].end());
    recv[s].erase(std::unique(recv[s].begin(), recv[s].end()), recv[s].end());
    plan.neighbours.push_back(static_cast<int>(s));
    plan.send.push_back(std::move(send[s]));
    plan.recv.push_back(std::move(recv[s]));
  }
  return plan;
}

/// The contact halo's sending side for rank `rank` (a GhostPlan whose recv lists its neighbours'
/// sends fill in, Domain::set_route_from_sends). boxes: every rank's `per_rank` boxes of its own particles'
/// current positions (lo then hi, 2 Dim values a box; a box with lo > hi holds nothing), rank by
/// rank. The neighbours are the ranks with a box within `radius` of one of this rank's, and each is
/// sent this rank's particles in [b, e) within `radius` of one of its boxes (ascending). A particle
/// within radius of another rank's particle is within radius of that particle's box, so every
/// candidate pair across a cut has both ends in the other's halo; a point's gap to a box is never
/// smaller than its own box's, so whoever is sent to is a neighbour.
template <int Dim>
GhostPlan halo_sends(const double* x, std::size_t n, const std::vector<double>& boxes, std::size_t per_rank,
                     std::size_t b, std::size_t e, int rank, double radius) {
  const std::size_t W = 2 * Dim, R = boxes.size() / (W * per_rank), me = static_cast<std::size_t>(rank);
  const double r2 = radius * radius;
  // The squared gap between box [lo, hi] and the box at `box`; r2 (never near) if either is empty.
  auto gap2 = [r2](const double* lo, const double* hi, const double* box) {
    double d2 = 0.0;
    for (int c = 0; c < Dim; ++c) {
      if (box[c] > box[Dim + c] || lo[c] > hi[c]) return r2;
      const double g = std::max({0.0, box[c] - hi[c], lo[c] - box[Dim + c]});
      d2 += g * g;
    }
    return d2;
  };
  GhostPlan plan;
  for (std::size_t r = 0; r < R; ++r) {
    if (r == me) continue;
    const double* theirs = &boxes[r * per_rank * W];
    bool near = false;
    for (std::size_t k = 0; k < per_rank && !near; ++k) {
      const double* mine = &boxes[(me * per_rank + k) * W];
      for (std::size_t q = 0; q < per_rank && !near; ++q) near = gap2(mine, mine + Dim, theirs + q * W) < r2;
    }
    if (!near) continue;
    std::vector<std::uint32_t> send;
    for (std::size_t i = b; i < e; ++i) {
      double p[Dim];
      for (int c = 0; c < Dim; ++c) p[c] = x[c * n + i];
      bool in = false;
      for (std::size_t q = 0; q < per_rank && !in; ++q) in = gap2(p, p, theirs + q * W) < r2;
      if (in) send.push_back(static_cast<std::uint32_t>(i));
    }
    plan.neighbours.push_back(static_cast<int>(r));
    plan.send.push_back(std::move(send));
  }
  plan.recv.resize(plan.neighbours.size());
  return plan;
}

/// The pairs across a cut, numbered u with ends owner[u] < partner[u]: each is owned by its owner's
/// rank, which decides its changes and sends them to its partner's rank (ascending pair numbers on
/// both sides). neighbours: the ranks this one exchanges with, in the family plan's order.
inline GhostPlan pair_plan(const std::vector<std::uint32_t>& owner, const std::vector<std::uint32_t>& partner,
                           const std::vector<std::size_t>& cuts, int rank, const std::vector<int>& neighbours) {
  GhostPlan plan;
  plan.neighbours = neighbours;
  plan.send.resize(neighbours.size());
  plan.recv.resize(neighbours.size());
  auto slot = [&](int r) {
    return static_cast<std::size_t>(std::lower_bound(neighbours.begin(), neighbours.end(), r) - neighbours.begin());
  };
  for (std::size_t u = 0; u < owner.size(); ++u) {
    const int a = owner_of(cuts, owner[u]), b = owner_of(cuts, partner[u]);
    if (a == b) continue;
    if (a == rank) plan.send[slot(b)].push_back(static_cast<std::uint32_t>(u));
    else if (b == rank) plan.recv[slot(a)].push_back(static_cast<std::uint32_t>(u));
  }
  return plan;
}

/// The rows of a rank's total-Lagrangian force pass over [a, b), in two lists of ascending rows:
/// `interior`, its own rows whose pairs (the owned part of the row, split[i] to the row's end,
/// ascending in j) all have their other end on this rank, which need no ghost's inputs; `boundary`,
/// the rows below a within `reach` that own a pair with an end in [a, b) (a ghost's row, computed
/// here as its owner computes it), then its own rows with a partner at or beyond b. Together they
/// are every row the rank computes pairs of, each once.
struct ForceRows {
  std::vector<std::uint32_t> interior, boundary;
};

inline ForceRows force_rows(const NeighbourList& list, const std::vector<std::size_t>& split, std::size_t a,
                            std::size_t b, std::size_t reach) {
  ForceRows rows;
  for (std::size_t i = a > reach ? a - reach : 0; i < a; ++i) {
    const auto row0 = list.index.begin() + static_cast<std::ptrdiff_t>(split[i]);
    const auto row1 = list.index.begin() + static_cast<std::ptrdiff_t>(list.offset[i + 1]);
    const auto lo = std::lower_bound(row0, row1, static_cast<std::uint32_t>(a));
    if (lo != row1 && *lo < b) rows.boundary.push_back(static_cast<std::uint32_t>(i));
  }
  for (std::size_t i = a; i < b; ++i) {  // the owned entries ascend in j: the last tells
    const bool ghost = list.offset[i + 1] > split[i] && list.index[list.offset[i + 1] - 1] >= b;
    (ghost ? rows.boundary : rows.interior).push_back(static_cast<std::uint32_t>(i));
  }
  return rows;
}

}  // namespace sphimpact::distributed

// The total-Lagrangian force pass's loop policies: which thread computes which pairs (PairForce.h)
// when, where the per-pair records live, and when each particle gathers them. While the records
// fit in a core's cache (small bodies), one sweep computes every pair and a second gathers them.
// Beyond, the pass is blocked so that a record is gathered while it is still in cache: each thread
// takes a contiguous range [a, b) and, block by block, computes the pairs its particles own and
// then gathers them. A gather needs every pair (j, i) with j < i: j in the same range was computed
// in j's block, which comes first; j in an earlier thread's range was computed up front, before
// the barrier. With the per-pair array (pair_out_) that is done by the owner's thread (the pairs a
// range owns whose other end lies beyond it); with rings (ring_size_ > 0) by the gathering thread
// itself, into its own ring, while the owner's thread computes them again in its blocks for its
// own gathers. In every policy each pair is computed by the same arithmetic whoever computes it,
// and each particle gathers in its fixed order: the results are bit-identical between them and
// for any number of threads.
#include <algorithm>
#include <exception>

#include "sphimpact/distributed/Domain.h"
#include "sphimpact/distributed/Partition.h"
#include "sphimpact/solver/total_lagrangian/PairForce.h"
#include "sphimpact/parallel/ThreadRange.h"
#include "sphimpact/solver/total_lagrangian/TotalLagrangian.h"

namespace sphimpact {
using namespace detail;

// The force pass's pair storage: the whole pair_out_ array, or per-thread rings. A block's
// gathers read pair numbers from the smallest lower-neighbour pair of its first particles up to
// the last pair its own particles own; with blocks of at most kForceBlock particles that span is
// at most W = max_i (first pair owned by i + kForceBlock - first pair of i's lowest neighbour), so
// a ring of more than W records is never overwritten before it is read. The sweep order of long
// bodies keeps W small; Morton order of a compact body does not, and that body keeps pair_out_.
template <int Dim>
void TotalLagrangian<Dim>::ring_setup(std::size_t U, bool distributed) {
  const NeighbourList& list = pairs_.list();
  const std::vector<std::size_t>& split = pairs_.splits();
  const std::vector<std::uint32_t>& pair_of = pairs_.entry_pairs();
  const std::size_t N = pairs_.particles();
  std::vector<std::size_t> pair_begin(N + 1, 0);  // i owns pairs [pair_begin[i], pair_begin[i + 1])
  for (std::size_t i = 0; i < N; ++i) pair_begin[i + 1] = pair_begin[i] + (list.offset[i + 1] - split[i]);
  std::size_t window = 0;
  ref_reach_ = 0;
  rows_begin_ = rows_end_ = 0;  // a rank's force rows are listed again from this layout
  for (std::size_t i = 0; i < N; ++i) {
    const bool lower = list.offset[i] < split[i];
    const std::size_t first = lower ? pair_of[list.offset[i]] : pair_begin[i];
    if (lower) ref_reach_ = std::max<std::size_t>(ref_reach_, i - list.index[list.offset[i]]);
    window = std::max<std::size_t>(window, pair_begin[std::min(i + kForceBlock, N)] - first);
  }
  std::size_t ring = 1;
  while (ring <= window) ring <<= 1;
  const bool blocked = pairs_beyond_cache(U);
  ring_size_ = !distributed && blocked && ring * kPairRecord * sizeof(double) <= kRingBytes ? ring : 0;
  pair_ring_.clear();
  pair_out_.assign(ring_size_ ? 0 : static_cast<std::size_t>(kPairRecord) * U, 0.0);
}

template <int Dim>
void TotalLagrangian<Dim>::reserve_rings() {
  const std::size_t size = max_threads() * ring_size_ * kPairRecord;
  if (ring_size_ > 0 && pair_ring_.size() < size) pair_ring_.assign(size, 0.0);
}

template <int Dim>
void TotalLagrangian<Dim>::forces(SolverContext<Dim>& c, double dt) {
  with_kernel<Dim>(c.opt.kernel, [&](auto kernel) {
    with_geometry<Dim>(c.opt.geometry, [&](auto geometry) {
      PhaseTimer timer(c.times.forces);
      const PairForce<Dim, decltype(kernel), decltype(geometry)> eval(c, *this, kernel, geometry, dt);
      if (c.domain) distributed_sweeps(c, eval);
      else force_sweeps(c, eval);
    });
  });
}

template <int Dim>
template <class Eval>
void TotalLagrangian<Dim>::force_sweeps(SolverContext<Dim>& c, const Eval& eval) {
  const std::size_t N = c.p.n;
  const NeighbourList& list = pairs_.list();
  const std::vector<std::size_t>& split = pairs_.splits();
  const bool blocked = ring_size_ > 0 || pairs_beyond_cache(pair_out_.size() / kPairRecord);
  reserve_rings();
  // The two sweeps of small bodies are shared out with stealing (ThreadRange.h): each pair's
  // record and each particle's gather are the same whichever thread computes them, and on a
  // shared machine one core is often slower than the other for a while.
  if (!blocked) {
    c.particle_loop.reset(0, N, max_threads());
    c.gather_loop.reset(0, N, max_threads());
  }
  constexpr std::size_t kChunk = SolverContext<Dim>::kStealChunk;
#pragma omp parallel
  {
    const auto [a, b] = thread_range(N);
    if (!blocked) {
      const std::size_t all = ~std::size_t{0};
      c.particle_loop.run(kChunk, [&](std::size_t i0, std::size_t i1) {
        for (std::size_t i = i0; i < i1; ++i) eval.owner_pairs(i, split[i], list.offset[i + 1], pair_out_.data(), all, true);
      });
#pragma omp barrier
      c.gather_loop.run(kChunk, [&](std::size_t i0, std::size_t i1) {
        for (std::size_t i = i0; i < i1; ++i) eval.gather(i, pair_out_.data(), all);
      });
    } else if (ring_size_ > 0) {
      double* const ring = pair_ring_.data() + thread_index() * ring_size_ * kPairRecord;
      const std::size_t mask = ring_size_ - 1;
      eval.lower_pairs(a, b, ref_reach_, ring, mask);
#pragma omp barrier
      for (std::size_t k0 = a; k0 < b; k0 += kForceBlock) {
        const std::size_t k1 = std::min(k0 + kForceBlock, b);
        for (std::size_t i = k0; i < k1; ++i) eval.owner_pairs(i, split[i], list.offset[i + 1], ring, mask, true);
        for (std::size_t i = k0; i < k1; ++i) eval.gather(i, ring, mask);
      }
    } else {
      const std::size_t all = ~std::size_t{0};
      // Owned entries are ascending in j: those with j >= b are a suffix of the owned part of a row.
      auto range_end = [&, b = b](std::size_t i) {
        std::size_t q = list.offset[i + 1];
        while (q > split[i] && list.index[q - 1] >= b) --q;
        return q;
      };
      for (std::size_t i = a; i < b; ++i) eval.owner_pairs(i, range_end(i), list.offset[i + 1], pair_out_.data(), all, true);
#pragma omp barrier
      for (std::size_t k0 = a; k0 < b; k0 += kForceBlock) {
        const std::size_t k1 = std::min(k0 + kForceBlock, b);
        for (std::size_t i = k0; i < k1; ++i) eval.owner_pairs(i, split[i], range_end(i), pair_out_.data(), all, true);
        for (std::size_t i = k0; i < k1; ++i) eval.gather(i, pair_out_.data(), all);
      }
    }
  }  // omp parallel
}

// A rank's force pass (c.domain): every pair with an end in its range [a, b), into pair_out_, then
// the gathers of [a, b). A pair whose owner (its lower end) lies on a rank below is computed here
// too, the owner's way, from the ghosts' inputs: both ranks then gather the same record bits. Each
// rank keeps its own copy of the pairs' hourglass slip, and both write the same value into theirs;
// within a rank each pair is computed once, so storing it races with nothing. The ghosts' inputs
// arrive during the pass (begin_inputs): the rows that read no ghost come first, the main thread
// letting the exchange advance between its chunks and ending it after them (it writes the ghosts
// only, which those rows never read); the rows that read ghosts follow the barrier. Which rows go
// first changes no record, so neither the split nor the timing of the exchange changes a bit.
template <int Dim>
template <class Eval>
void TotalLagrangian<Dim>::distributed_sweeps(SolverContext<Dim>& c, const Eval& eval) {
  const NeighbourList& list = pairs_.list();
  const std::vector<std::size_t>& split = pairs_.splits();
  const std::size_t a = c.owned_begin(), b = c.owned_end();
  if (rows_begin_ != a || rows_end_ != b) {  // the range's rows, once (Partition.h)
    rows_ = distributed::force_rows(list, split, a, b, ref_reach_);
    rows_begin_ = a;
    rows_end_ = b;
  }
  const std::size_t all = ~std::size_t{0};
  double* const out = pair_out_.data();
  const std::uint32_t* const interior = rows_.interior.data();
  const std::uint32_t* const boundary = rows_.boundary.data();
  const std::int64_t n_boundary = static_cast<std::int64_t>(rows_.boundary.size());
  Domain* const domain = c.domain;
  c.particle_loop.reset(0, rows_.interior.size(), max_threads());
  c.gather_loop.reset(a, b, max_threads());
  constexpr std::size_t kChunk = SolverContext<Dim>::kStealChunk;
  std::exception_ptr failure;  // of the exchange, raised after the region
  const bool pending = inputs_pending_;  // (a pass again after damage has its inputs already)
  inputs_pending_ = false;
#pragma omp parallel
  {
    const bool main = thread_index() == 0 && pending;
    bool arrived = false;
    c.particle_loop.run(kChunk, [&](std::size_t k0, std::size_t k1) {
      for (std::size_t k = k0; k < k1; ++k) {
        const std::size_t i = interior[k];
        eval.owner_pairs(i, split[i], list.offset[i + 1], out, all, true);
      }
      if (main && !arrived) {
        try { arrived = domain->progress_exchange(kInputChannel); } catch (...) { failure = std::current_exception(); arrived = true; }
      }
    });
    if (main && !failure) {
      try {
        PhaseTimer timer(c.times.exchange);
        domain->end_exchange(kInputChannel);
      } catch (...) { failure = std::current_exception(); }
    }
#pragma omp barrier
#pragma omp for schedule(static)
    for (std::int64_t k = 0; k < n_boundary; ++k) {
      const std::size_t i = boundary[k];
      if (i >= a) {
        eval.owner_pairs(i, split[i], list.offset[i + 1], out, all, true);
        continue;
      }
      const auto first = list.index.begin();
      const auto row0 = first + static_cast<std::ptrdiff_t>(split[i]);
      const auto row1 = first + static_cast<std::ptrdiff_t>(list.offset[i + 1]);
      const auto lo = std::lower_bound(row0, row1, static_cast<std::uint32_t>(a));
      const auto hi = std::lower_bound(lo, row1, static_cast<std::uint32_t>(b));
      eval.owner_pairs(i, static_cast<std::size_t>(lo - first), static_cast<std::size_t>(hi - first), out, all, true);
    }
    c.gather_loop.run(kChunk, [&](std::size_t i0, std::size_t i1) {
      for (std::size_t i = i0; i < i1; ++i) eval.gather(i, out, all);
    });
  }  // omp parallel
  if (failure) std::rethrow_exception(failure);
}

template void TotalLagrangian<2>::ring_setup(std::size_t, bool);
template void TotalLagrangian<3>::ring_setup(std::size_t, bool);
template void TotalLagrangian<2>::reserve_rings();
template void TotalLagrangian<3>::reserve_rings();
template void TotalLagrangian<2>::forces(SolverContext<2>&, double);
template void TotalLagrangian<3>::forces(SolverContext<3>&, double);

}  // namespace sphimpact

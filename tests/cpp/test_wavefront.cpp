// The fused step's schedule (solver/Wavefront.h) against its contract, with stages that check what
// they read instead of computing physics: a chain of n particles whose every pair within `reach`
// interacts, each pair numbered by its owner (the lower index) and kept in the calling thread's
// ring as TotalLagrangian.cpp keeps them. Every stage call takes a ticket from one global counter,
// so "before" and "after" are the order in which the threads really ran. The threads are made to
// run at very different speeds (one spins at every stage), so that a missing barrier shows.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "sphimpact/parallel/Wavefront.h"

#ifdef _OPENMP
#include <omp.h>
#endif

using sphimpact::detail::thread_index;
using sphimpact::detail::wavefront_step;
using sphimpact::detail::wavefront_zones;

namespace {

struct Chain {
  std::size_t n, reach, block, ring_size;
  std::vector<std::size_t> pair_begin;  // i owns pairs [pair_begin[i], pair_begin[i + 1])
  // Per particle, the ticket of each event (0: not yet), and the last ticket that read its state
  // (v, x) before it was closed.
  std::unique_ptr<std::atomic<long>[]> opened, rated, gathered, closed, last_read;
  std::unique_ptr<std::atomic<int>[]> opens, rates, gathers, closes;  // how many times
  std::atomic<long> ticket{0};
  std::atomic<int> errors{0};
  std::string first_error;
  std::vector<std::vector<std::size_t>> rings;

  Chain(std::size_t n_, std::size_t reach_, std::size_t block_, std::size_t threads)
      : n(n_), reach(reach_), block(block_), pair_begin(n_ + 1, 0) {
    for (std::size_t i = 0; i < n; ++i) pair_begin[i + 1] = pair_begin[i] + std::min(reach, n - 1 - i);
    // The ring's window, as tl_ring_setup measures it.
    std::size_t window = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t first = i > 0 ? pair(i > reach ? i - reach : 0, i) : pair_begin[i];
      window = std::max(window, pair_begin[std::min(i + block, n)] - first);
    }
    ring_size = 1;
    while (ring_size <= window) ring_size <<= 1;
    rings.assign(threads, std::vector<std::size_t>(ring_size, ~std::size_t{0}));
    for (auto* a : {&opened, &rated, &gathered, &closed, &last_read}) {
      a->reset(new std::atomic<long>[n]);
      for (std::size_t i = 0; i < n; ++i) (*a)[i] = 0;
    }
    for (auto* a : {&opens, &rates, &gathers, &closes}) {
      a->reset(new std::atomic<int>[n]);
      for (std::size_t i = 0; i < n; ++i) (*a)[i] = 0;
    }
  }
  std::size_t pair(std::size_t o, std::size_t k) const { return pair_begin[o] + (k - o - 1); }  // o < k
  std::size_t lo(std::size_t i) const { return i > reach ? i - reach : 0; }
  std::size_t hi(std::size_t i) const { return std::min(i + reach + 1, n); }  // one past
  void fail(const std::string& what) {
    if (errors++ == 0) {
#pragma omp critical
      first_error = what;
    }
  }
  // Reading particle j's position: it must be opened (the closing kick leaves x alone).
  void read_position(std::size_t j, const char* who, std::size_t i) {
    if (opened[j] == 0) fail(std::string(who) + " of " + std::to_string(i) + " read unopened " + std::to_string(j));
  }
  // Reading its velocity (and its rated state, if asked): opened, rated, and not yet closed.
  void read(std::size_t j, long t, bool need_rated, const char* who, std::size_t i) {
    read_position(j, who, i);
    if (need_rated && rated[j] == 0) fail(std::string(who) + " of " + std::to_string(i) + " read unrated " + std::to_string(j));
    if (closed[j] != 0) fail(std::string(who) + " of " + std::to_string(i) + " read closed " + std::to_string(j));
    long prev = last_read[j];
    while (prev < t && !last_read[j].compare_exchange_weak(prev, t)) {
    }
  }
  void compute_pair(std::size_t o, std::size_t k, long t, const char* who) {  // o < k, into this thread's ring
    read(o, t, true, who, o);
    read(k, t, true, who, o);
    const std::size_t u = pair(o, k);
    rings[thread_index()][u & (ring_size - 1)] = u;
  }
};

void slow_down(std::size_t slow_thread) {
  if (thread_index() != slow_thread) return;
  volatile double x = 0.0;
  for (int k = 0; k < 20000; ++k) x = x + 1.0;
}

void run(Chain& c, std::size_t threads, std::size_t slow_thread) {
  // A stage over [i0, i1): each particle's work under a ticket of its own.
  auto over = [&](std::size_t i0, std::size_t i1, const auto& work) {
    slow_down(slow_thread);
    for (std::size_t i = i0; i < i1; ++i) work(i, ++c.ticket);
  };
  auto mark = [](std::atomic<long>& stamp, std::atomic<int>& count, long t) {
    stamp = t;
    ++count;
  };
  auto open = [&](std::size_t i0, std::size_t i1) {
    over(i0, i1, [&](std::size_t i, long t) {
      if (c.last_read[i] != 0) c.fail("opened " + std::to_string(i) + " after it was read");
      mark(c.opened[i], c.opens[i], t);
    });
  };
  auto rate = [&](std::size_t i0, std::size_t i1) {
    over(i0, i1, [&](std::size_t i, long t) {
      for (std::size_t j = c.lo(i); j < c.hi(i); ++j) c.read(j, t, false, "rate", i);
      mark(c.rated[i], c.rates[i], t);
    });
  };
  auto own = [&](std::size_t i0, std::size_t i1) {
    over(i0, i1, [&](std::size_t i, long t) {
      for (std::size_t j = i + 1; j < c.hi(i); ++j) c.compute_pair(i, j, t, "own");
    });
  };
  auto lower = [&](std::size_t a, std::size_t b) {  // owners [a - reach, a), other ends in [a, b)
    over(c.lo(a), a, [&](std::size_t o, long t) {
      for (std::size_t k = std::max(o + 1, a); k < std::min(c.hi(o), b); ++k) c.compute_pair(o, k, t, "lower");
    });
  };
  auto gather = [&](std::size_t i0, std::size_t i1) {
    const auto& ring = c.rings[thread_index()];
    over(i0, i1, [&](std::size_t i, long t) {
      for (std::size_t j = c.lo(i); j < c.hi(i); ++j) {
        if (j == i) continue;
        const std::size_t u = j < i ? c.pair(j, i) : c.pair(i, j);
        if (ring[u & (c.ring_size - 1)] != u)
          c.fail("gather of " + std::to_string(i) + " missed pair with " + std::to_string(j));
        c.read_position(j, "gather", i);
      }
      mark(c.gathered[i], c.gathers[i], t);
    });
  };
  auto close = [&](std::size_t i0, std::size_t i1) {
    over(i0, i1, [&](std::size_t i, long t) {
      if (c.gathered[i] == 0) c.fail("closed " + std::to_string(i) + " before its gather");
      mark(c.closed[i], c.closes[i], t);
    });
  };
#pragma omp parallel num_threads(static_cast<int>(threads))
  wavefront_step(c.n, c.reach, c.block, open, rate, own, lower, gather, close);
}

}  // namespace

TEST(Wavefront, ZonesPartitionEachRange) {
  for (std::size_t n : {1, 10, 1000})
    for (std::size_t reach : {1, 7, 400})
      for (std::size_t a : {std::size_t{0}, n / 3})
        for (std::size_t b : {n / 2, n}) {
          if (b < a) continue;
          const auto z = wavefront_zones(a, b, n, reach);
          for (auto [x, y] : {std::pair{z.open_lo, z.open_hi}, {z.gather_lo, z.gather_hi}, {z.close_lo, z.close_hi}}) {
            EXPECT_LE(a, x);
            EXPECT_LE(x, y);
            EXPECT_LE(y, b);
          }
          EXPECT_LE(a, z.own_hi);
          EXPECT_LE(z.own_hi, b);
          if (b < n && z.own_hi > a) {  // B's rows read only its own range's rated state
            EXPECT_LE(z.own_hi + reach, b);
          }
          if (z.gather_lo < z.gather_hi) {  // B gathers only rows it owned
            EXPECT_LE(z.gather_hi, z.own_hi);
          }
          if (z.close_lo < z.close_hi) {  // B closes only what it gathered
            EXPECT_LE(z.gather_lo, z.close_lo);
            EXPECT_LE(z.close_hi, z.gather_hi);
          }
        }
}

// Every event once, in an order that respects every read, for ranges far larger than the reach
// and for ranges smaller than it (zones overlapping), on 1 to 4 threads, either thread slow.
TEST(Wavefront, StepRespectsEveryDependency) {
  struct Case {
    std::size_t n, reach, block;
  };
  const Case cases[] = {{1, 1, 4},     {2, 1, 4},      {37, 3, 4},     {300, 40, 16},   {1000, 130, 256},
                        {1000, 600, 64}, {5000, 130, 256}, {5000, 300, 256}, {4400, 290, 256}, {300, 1, 1}};
  for (const Case& k : cases)
    for (std::size_t threads : {1, 2, 3, 4})
      for (std::size_t slow : {std::size_t{0}, threads - 1}) {
        Chain c(k.n, k.reach, k.block, threads);
        run(c, threads, slow);
        const std::string where = "n " + std::to_string(k.n) + ", reach " + std::to_string(k.reach) + ", block " +
                                  std::to_string(k.block) + ", " + std::to_string(threads) + " threads, slow " +
                                  std::to_string(slow);
        ASSERT_EQ(c.errors.load(), 0) << where << ": " << c.first_error;
        for (std::size_t i = 0; i < k.n; ++i) {
          ASSERT_EQ(c.opens[i].load(), 1) << where << ", particle " << i;
          ASSERT_EQ(c.rates[i].load(), 1) << where << ", particle " << i;
          ASSERT_EQ(c.gathers[i].load(), 1) << where << ", particle " << i;
          ASSERT_EQ(c.closes[i].load(), 1) << where << ", particle " << i;
          ASSERT_LT(c.last_read[i].load(), c.closed[i].load()) << where << ": particle " << i << " read after it was closed";
        }
      }
}

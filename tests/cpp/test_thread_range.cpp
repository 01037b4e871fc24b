// Thread shares (solver/ThreadRange.h): the even split covers its items once in ascending
// contiguous ranges, and the stealing loop runs every item exactly once, whatever the region's
// size, with a slow thread's unstarted work taken over by the others.
#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>
#include <memory>
#include <utility>
#include <vector>

#include "sphimpact/parallel/ThreadRange.h"

#ifdef _OPENMP
#include <omp.h>
#endif

using sphimpact::detail::StealingLoop;
using sphimpact::detail::thread_index;
using sphimpact::detail::thread_range;

TEST(ThreadRange, EvenSplitCoversEveryItemOnce) {
  for (int threads : {1, 2, 3, 7})
    for (std::size_t n : {0, 1, 2, 1000, 1001}) {
      std::vector<std::pair<std::size_t, std::size_t>> r(static_cast<std::size_t>(threads));
#pragma omp parallel num_threads(threads)
      r[thread_index()] = thread_range(n);
#ifndef _OPENMP
      r.resize(1);
#endif
      EXPECT_EQ(r.front().first, 0u);
      EXPECT_EQ(r.back().second, n);
      for (std::size_t t = 1; t < r.size(); ++t) {
        EXPECT_EQ(r[t].first, r[t - 1].second);
        EXPECT_LE(r[t].second - r[t].first, n / r.size() + 1);
      }
    }
}

namespace {

// Runs a stealing loop over [b0, b1), set up for `planned` threads, in a region of `threads`;
// thread `slow` sleeps in its first chunk. Returns how often each item ran and by which thread.
struct Outcome {
  std::vector<int> runs;
  std::vector<int> by;
};
Outcome steal(std::size_t b0, std::size_t b1, std::size_t planned, int threads, std::size_t chunk, int slow) {
  StealingLoop loop;
  std::unique_ptr<std::atomic<int>[]> runs(new std::atomic<int>[b1]);
  std::vector<int> by(b1, -1);
  for (std::size_t i = 0; i < b1; ++i) runs[i] = 0;
  loop.reset(b0, b1, planned);
#pragma omp parallel num_threads(threads)
  {
    bool first = true;
    loop.run(chunk, [&](std::size_t i0, std::size_t i1) {
      if (first && static_cast<int>(thread_index()) == slow) {
        volatile double x = 0.0;  // long enough for the others to finish everything else
        for (int k = 0; k < 20000000; ++k) x = x + 1.0;
      }
      first = false;
      for (std::size_t i = i0; i < i1; ++i) {
        ++runs[i];
        by[i] = static_cast<int>(thread_index());
      }
    });
  }
  Outcome o{std::vector<int>(b1), by};
  for (std::size_t i = 0; i < b1; ++i) o.runs[i] = runs[i];
  return o;
}

}  // namespace

TEST(ThreadRange, StealingLoopRunsEveryItemOnce) {
  for (std::size_t n : {0, 1, 15, 16, 17, 1593})
    for (std::size_t b0 : {std::size_t{0}, std::size_t{3}})
      for (int threads : {1, 2, 3})
        for (std::size_t planned : {std::size_t{1}, std::size_t{2}, std::size_t{4}})
          for (std::size_t chunk : {std::size_t{1}, std::size_t{16}}) {
            if (b0 > n) continue;
            const Outcome o = steal(b0, n, planned, threads, chunk, -1);
            for (std::size_t i = 0; i < n; ++i)
              ASSERT_EQ(o.runs[i], i < b0 ? 0 : 1) << "item " << i << " of [" << b0 << ", " << n << "), " << threads
                                                    << " threads, planned " << planned << ", chunk " << chunk;
          }
}

#ifdef _OPENMP
// Thread 1 stalls in its first chunk: thread 0 takes over the rest of thread 1's share.
TEST(ThreadRange, StealingLoopHandsASlowThreadsShareToTheOthers) {
  const std::size_t n = 4000, chunk = 16;
  const Outcome o = steal(0, n, 2, 2, chunk, 1);
  std::size_t by_zero_in_second_half = 0;
  for (std::size_t i = n / 2; i < n; ++i) {
    ASSERT_EQ(o.runs[i], 1);
    by_zero_in_second_half += o.by[i] == 0;
  }
  EXPECT_GE(by_zero_in_second_half, n / 2 - 4 * chunk);  // all but the stalled thread's few chunks
  for (std::size_t i = 0; i < n / 2; ++i) EXPECT_EQ(o.by[i], 0);  // its own share it keeps
}
#endif

#pragma once
// The contiguous share of n items that the calling thread takes inside an OpenMP parallel region:
// thread t of T gets [n t / T, n (t + 1) / T), the split of schedule(static) for equal items. For
// passes that sequence work within a thread's range themselves (blocked loops) instead of an
// `omp for`. Outside a parallel region, or built without OpenMP, the one thread gets [0, n).
// And StealingLoop: the same shares, with what a thread leaves unstarted taken over by the others.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <memory>
#include <utility>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace sphimpact::detail {

// The calling thread's number in its parallel region (0 outside one or without OpenMP).
inline std::size_t thread_index() {
#ifdef _OPENMP
  return static_cast<std::size_t>(omp_get_thread_num());
#else
  return 0;
#endif
}

// The most threads a parallel region started here can have (for per-thread scratch space).
inline std::size_t max_threads() {
#ifdef _OPENMP
  return static_cast<std::size_t>(omp_get_max_threads());
#else
  return 1;
#endif
}

inline std::pair<std::size_t, std::size_t> thread_range(std::size_t n) {
#ifdef _OPENMP
  const std::size_t T = static_cast<std::size_t>(omp_get_num_threads());
#else
  const std::size_t T = 1;
#endif
  const std::size_t t = thread_index();
  return {n * t / T, n * (t + 1) / T};
}

// A loop over items [b0, b1) whose items are independent (the result of each is the same
// whichever thread computes it), shared out with stealing: each thread starts on thread_range's
// share and takes it chunk by chunk; a thread that runs out takes the remaining chunks of the
// others'. So a thread the machine slows down (another tenant on its core) or a share that costs
// more (a plastic zone) holds the others back by at most a chunk, while each thread still works
// mostly on the particles it had the step before. Which thread runs an item never changes the
// results. Set up serially with reset() before the parallel region (the region's start is the
// synchronisation), then every thread calls run() once.
class StealingLoop {
 public:
  void reset(std::size_t b0, std::size_t b1, std::size_t threads) {
    if (threads > capacity_) {
      cursors_.reset(new Cursor[threads]);
      capacity_ = threads;
    }
    threads_ = threads;
    const std::size_t n = b1 - b0;
    for (std::size_t t = 0; t < threads; ++t) {
      cursors_[t].next.store(b0 + n * t / threads, std::memory_order_relaxed);
      cursors_[t].end = b0 + n * (t + 1) / threads;
    }
  }
  // body(i0, i1) over chunks of at most `chunk` items: the calling thread's own share first, then
  // the others' in turn. A thread beyond the reset's count only takes over, so every item runs
  // once whatever the region's size.
  template <class Body>
  void run(std::size_t chunk, const Body& body) {
    const std::size_t self = thread_index();
    for (std::size_t k = 0; k < threads_; ++k) {
      Cursor& c = cursors_[(self + k) % threads_];
      for (;;) {
        const std::size_t i0 = c.next.fetch_add(chunk, std::memory_order_relaxed);
        if (i0 >= c.end) break;
        body(i0, std::min(i0 + chunk, c.end));
      }
    }
  }

 private:
  struct alignas(64) Cursor {  // one cache line each: a thread's own claims stay in its core
    std::atomic<std::size_t> next{0};
    std::size_t end = 0;
  };
  std::unique_ptr<Cursor[]> cursors_;
  std::size_t capacity_ = 0, threads_ = 0;
};

}  // namespace sphimpact::detail

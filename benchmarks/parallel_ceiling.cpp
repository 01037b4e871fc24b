// The machine's own ceiling for the two-thread speed-up: an embarrassingly parallel, compute-bound
// OpenMP loop (no shared writes, no memory traffic, equal work per thread), timed on 1 and 2 threads
// back to back in each round like the workloads. On a quiet two-core machine it gives 2.0x; on a
// shared virtual machine (other tenants, hypervisor scheduling) less, and no code can beat it.
// Built and run by bench.py with the system's C++ compiler: g++ -O2 -fopenmp.
// Output: one line of JSON, {"seconds": {"1": [...], "2": [...]}}.
#include <omp.h>

#include <cstdio>
#include <cstdlib>
#include <vector>

// Eight independent multiply-add chains per thread: the loop is bound by arithmetic, as the SPH
// pair loops at small particle counts are, and the result is printed so the work cannot be elided.
static double chains(long n) {
  double s = 0.0;
#pragma omp parallel for schedule(static) reduction(+ : s)
  for (long i = 0; i < n; ++i) {
    double a[8];
    for (int k = 0; k < 8; ++k) a[k] = 1e-9 * static_cast<double>(i + k);
    for (int r = 0; r < 16; ++r)
      for (int k = 0; k < 8; ++k) a[k] = a[k] * 0.999999 + 1e-7;
    for (int k = 0; k < 8; ++k) s += a[k];
  }
  return s;
}

int main(int argc, char** argv) {
  const int rounds = argc > 1 ? std::atoi(argv[1]) : 5;
  const long n = argc > 2 ? std::atol(argv[2]) : 4000000L;
  std::vector<double> t1, t2;
  double sink = chains(n / 10);  // warm-up: thread pool, frequency
  for (int r = 0; r < rounds; ++r)
    for (int threads = 1; threads <= 2; ++threads) {
      omp_set_num_threads(threads);
      const double t0 = omp_get_wtime();
      sink += chains(n);
      (threads == 1 ? t1 : t2).push_back(omp_get_wtime() - t0);
    }
  std::printf("{\"checksum\": %.17g, \"seconds\": {\"1\": [", sink);
  for (std::size_t k = 0; k < t1.size(); ++k) std::printf("%s%.6f", k ? ", " : "", t1[k]);
  std::printf("], \"2\": [");
  for (std::size_t k = 0; k < t2.size(); ++k) std::printf("%s%.6f", k ? ", " : "", t2[k]);
  std::printf("]}}\n");
  return 0;
}

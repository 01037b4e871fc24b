#pragma once
// The schedule of the fused total-Lagrangian step (TotalLagrangian::fused_advance): one parallel
// region runs the whole kick-drift-kick step as a wavefront over each thread's contiguous range,
// so that a stretch of particles is opened (kick + drift), rated (F, L, material update), forced
// (pair forces, gathered) and closed (kick) while its data are still in cache: one sweep over
// memory per step instead of four.
//
// It applies where every pair's two indices lie within `reach` of each other (a long body in sweep
// order, TLForcePass.cpp's ring mode). The stages, each called by one thread for a range of
// its own particles, and what each reads of other particles (j within reach of i):
//   open(i0, i1)      kick and drift of [i0, i1): reads only its own particles;
//   rate(i0, i1)      F, L, material update: x_j and v_j of opened, not yet closed j;
//   own(i0, i1)       the pairs [i0, i1) own, into the calling thread's ring: the rated state and
//                     v_j of j > i, not yet closed;
//   lower(a, b)       the pairs owned below a whose other end is in [a, b), into the ring (the same);
//   gather(i0, i1)    each particle's pairs from the ring (those owned by j < i computed since the
//                     ring's window began: in this block or the ones before it, or by lower);
//   close(i0, i1)     the closing kick: changes v_i, so only once nothing more reads it.
// Within a range the fronts keep their order: opened >= rated + reach, rated >= owned + reach,
// closed <= owned. Near another thread's range the data are the other thread's, so:
//   A  open the zones within reach of each end;                           barrier
//   B  the wavefront over the range: rate all of it, own rows up to reach before its end, gather
//      from reach past its start (lower pairs need the other thread's rated state) and close from
//      2 reach past its start to 2 reach before its end (C reads v there again);  barrier
//   C1 the two end zones' pairs (computed again: the ring has moved on) and gathers;  barrier
//   C2 close the end zones.
// Every particle's stages run by the same arithmetic in the same order of its own data as in the
// four separate passes, so the results are bit-identical to them and across thread counts.
// With one thread the zones are empty and it is a single sweep.
#include <algorithm>
#include <cstddef>

#include "sphimpact/parallel/ThreadRange.h"

namespace sphimpact::detail {

// The zones of thread range [a, b) of n particles (bounds: [a, x) and [y, b) are the zones).
struct WavefrontZones {
  std::size_t a = 0, b = 0;
  std::size_t open_lo = 0, open_hi = 0;    // A opens [a, open_lo) and [open_hi, b); B the rest
  std::size_t own_hi = 0;                  // B computes the pairs of rows [a, own_hi)
  std::size_t gather_lo = 0, gather_hi = 0;  // B gathers [gather_lo, gather_hi); C1 the rest
  std::size_t close_lo = 0, close_hi = 0;  // B closes [close_lo, close_hi); C2 the rest
};

inline WavefrontZones wavefront_zones(std::size_t a, std::size_t b, std::size_t n, std::size_t reach) {
  WavefrontZones z;
  z.a = a;
  z.b = b;
  // k reaches in from each end that has another thread's range beyond it (clamped to the range).
  auto from_start = [&](std::size_t k) { return a > 0 ? std::min(a + k * reach, b) : a; };
  auto from_end = [&](std::size_t k, std::size_t lo) {
    return b < n ? std::max(b > k * reach ? b - k * reach : 0, lo) : b;
  };
  z.open_lo = from_start(1);
  z.open_hi = from_end(1, z.open_lo);
  z.own_hi = from_end(1, a);  // beyond, a row's pairs read the next range's rated state
  z.gather_lo = from_start(1);
  z.gather_hi = from_end(1, z.gather_lo);  // within [a, own_hi) unless empty (= gather_lo)
  z.close_lo = from_start(2);
  z.close_hi = from_end(2, z.close_lo);
  return z;
}

// Runs one step's stages on the calling thread's range; every thread of the parallel region must
// call it (it holds three barriers). block: particles per own-and-gather block (the ring's window
// is sized for it).
template <class Open, class Rate, class Own, class Lower, class Gather, class Close>
void wavefront_step(std::size_t n, std::size_t reach, std::size_t block, const Open& open, const Rate& rate,
                    const Own& own, const Lower& lower, const Gather& gather, const Close& close) {
  const auto [a, b] = thread_range(n);
  const WavefrontZones z = wavefront_zones(a, b, n, reach);
  auto each = [](std::size_t lo, std::size_t hi, const auto& stage) {
    if (lo < hi) stage(lo, hi);
  };
  // A
  each(a, z.open_lo, open);
  each(z.open_hi, b, open);
#pragma omp barrier
  // B
  std::size_t opened = z.open_lo, rated = a;
  auto rate_to = [&](std::size_t target) {  // rate [rated, target), opening ahead as needed
    while (rated < target) {
      const std::size_t r1 = std::min(rated + block, target);
      const std::size_t need = std::min(r1 + reach, z.open_hi);
      if (opened < need) {
        open(opened, need);
        opened = need;
      }
      rate(rated, r1);
      rated = r1;
    }
  };
  for (std::size_t k0 = a; k0 < z.own_hi; k0 += block) {
    const std::size_t k1 = std::min(k0 + block, z.own_hi);
    rate_to(std::min(k1 + reach, b));
    own(k0, k1);
    each(std::max(k0, z.gather_lo), std::min(k1, z.gather_hi), gather);
    each(std::max(k0, z.close_lo), std::min(k1, z.close_hi), close);
  }
  rate_to(b);
#pragma omp barrier
  // C1: the end zones' gathers, with the pairs they read computed again (in ring order: lower
  // ones first, then rows ascending in blocks).
  const bool low = a < z.gather_lo, high = z.gather_hi < b;
  auto rows = [&](std::size_t o0, std::size_t o1) {
    for (std::size_t k0 = o0; k0 < o1; k0 += block) {
      const std::size_t k1 = std::min(k0 + block, o1);
      own(k0, k1);
      each(k0, std::min(k1, z.gather_lo), gather);
      each(std::max(k0, z.gather_hi), k1, gather);
    }
  };
  // The high zone's gathers read pairs owned from reach before it. Only rows not closed in B are
  // computed again: [a, gather_lo) and [high_rows, b) (their v and their neighbours' still the
  // half-step ones); when the two meet they are one sequence, the lower pairs first.
  const std::size_t high_rows = std::max(z.gather_hi > reach ? z.gather_hi - reach : 0, a);
  if (low) lower(a, b);
  if (low && high && high_rows <= z.gather_lo) {
    rows(a, b);
  } else {
    if (low) rows(a, z.gather_lo);
    if (high) rows(high_rows, b);
  }
#pragma omp barrier
  // C2
  each(a, z.close_lo, close);
  each(z.close_hi, b, close);
}

}  // namespace sphimpact::detail

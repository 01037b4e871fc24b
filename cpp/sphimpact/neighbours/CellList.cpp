#include "sphimpact/neighbours/CellList.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace sphimpact {

template <int Dim>
void build_neighbour_list(const double* x, std::size_t n, double radius, const std::int32_t* group,
                          GroupMode mode,
                          NeighbourList& out) {
  if (!(radius > 0.0) || !std::isfinite(radius))
    throw std::invalid_argument("neighbour radius must be a finite value > 0");
  out.offset.assign(n + 1, 0);
  out.index.clear();
  if (n == 0) return;

  // Bounding box and grid. If the points are spread so widely that a grid of `radius` cells would
  // hold far more cells than points (an exploding run), cells are enlarged: still correct, since
  // a cell only has to be at least `radius` wide.
  std::array<double, Dim> lo, hi;
  for (int c = 0; c < Dim; ++c) {
    lo[c] = std::numeric_limits<double>::infinity();
    hi[c] = -lo[c];
    const double* xc = x + c * n;
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(xc[i])) throw std::runtime_error("neighbour search: non-finite position");
      lo[c] = std::min(lo[c], xc[i]);
      hi[c] = std::max(hi[c], xc[i]);
    }
  }
  double cell = radius;
  std::array<std::int64_t, Dim> dims;
  for (;;) {
    std::int64_t total = 1;
    for (int c = 0; c < Dim; ++c) {
      dims[c] = static_cast<std::int64_t>((hi[c] - lo[c]) / cell) + 1;
      total *= dims[c];
    }
    if (total <= static_cast<std::int64_t>(4 * n + 64)) break;
    cell *= 1.5;
  }
  std::int64_t ncell = 1;
  for (int c = 0; c < Dim; ++c) ncell *= dims[c];

  // Counting sort of the points by cell (stable: keeps index order inside a cell).
  std::vector<std::int64_t> cell_of(n);
  std::vector<std::size_t> start(static_cast<std::size_t>(ncell) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    std::int64_t id = 0;
    for (int c = Dim - 1; c >= 0; --c) {
      std::int64_t k = static_cast<std::int64_t>((x[c * n + i] - lo[c]) / cell);
      k = std::min<std::int64_t>(std::max<std::int64_t>(k, 0), dims[c] - 1);
      id = id * dims[c] + k;
    }
    cell_of[i] = id;
    ++start[id + 1];
  }
  for (std::int64_t k = 0; k < ncell; ++k) start[k + 1] += start[k];
  std::vector<std::uint32_t> sorted(n);
  {
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) sorted[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
  }

  const double r2 = radius * radius;
  // Visit the 3^Dim cells around particle i in a fixed order and call f(j) for each neighbour.
  auto for_each_neighbour = [&](std::size_t i, auto&& f) {
    std::array<std::int64_t, Dim> k;
    std::int64_t rest = cell_of[i];
    for (int c = 0; c < Dim; ++c) { k[c] = rest % dims[c]; rest /= dims[c]; }
    std::array<int, Dim> o;
    o.fill(-1);
    for (;;) {
      bool inside = true;
      std::int64_t id = 0;
      for (int c = Dim - 1; c >= 0; --c) {
        const std::int64_t kc = k[c] + o[c];
        if (kc < 0 || kc >= dims[c]) { inside = false; break; }
        id = id * dims[c] + kc;
      }
      if (inside) {
        for (std::size_t s = start[id]; s < start[id + 1]; ++s) {
          const std::uint32_t j = sorted[s];
          if (j == i) continue;
          if (group && ((group[j] == group[i]) != (mode == GroupMode::Same))) continue;
          double d2 = 0.0;
          for (int c = 0; c < Dim; ++c) { const double d = x[c * n + i] - x[c * n + j]; d2 += d * d; }
          if (d2 < r2) f(j);
        }
      }
      int c = 0;
      while (c < Dim && o[c] == 1) { o[c] = -1; ++c; }
      if (c == Dim) break;
      ++o[c];
    }
  };

  // Two passes (count, then fill) so that the parallel fill writes disjoint, precomputed ranges.
  const std::int64_t nn = static_cast<std::int64_t>(n);
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < nn; ++i) {
    std::size_t cnt = 0;
    for_each_neighbour(static_cast<std::size_t>(i), [&](std::uint32_t) { ++cnt; });
    out.offset[i + 1] = cnt;
  }
  for (std::size_t i = 0; i < n; ++i) out.offset[i + 1] += out.offset[i];
  out.index.resize(out.offset[n]);
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < nn; ++i) {
    std::size_t p = out.offset[i];
    for_each_neighbour(static_cast<std::size_t>(i), [&](std::uint32_t j) { out.index[p++] = j; });
  }
}

template void build_neighbour_list<1>(const double*, std::size_t, double, const std::int32_t*, GroupMode,
                                          NeighbourList&);
template void build_neighbour_list<2>(const double*, std::size_t, double, const std::int32_t*, GroupMode,
                                          NeighbourList&);
template void build_neighbour_list<3>(const double*, std::size_t, double, const std::int32_t*, GroupMode,
                                          NeighbourList&);

}  // namespace sphimpact

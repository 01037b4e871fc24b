#include "sphimpact/neighbours/CellList.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace sphimpact {

namespace {
void check_radius(double radius) {
  if (!(radius > 0.0) || !std::isfinite(radius))
    throw std::invalid_argument("neighbour radius must be a finite value > 0");
}
}  // namespace

template <int Dim>
void bounding_box(const double* x, std::size_t n, std::size_t begin, std::size_t end, std::array<double, Dim>& lo,
                  std::array<double, Dim>& hi) {
  for (int c = 0; c < Dim; ++c) {
    lo[c] = std::numeric_limits<double>::infinity();
    hi[c] = -lo[c];
    const double* xc = x + c * n;
    for (std::size_t i = begin; i < end; ++i) {
      if (!std::isfinite(xc[i])) throw std::runtime_error("neighbour search: non-finite position");
      lo[c] = std::min(lo[c], xc[i]);
      hi[c] = std::max(hi[c], xc[i]);
    }
  }
}

template <int Dim>
CellGrid<Dim> cell_grid(const std::array<double, Dim>& lo, const std::array<double, Dim>& hi, double radius,
                        std::size_t n) {
  check_radius(radius);
  CellGrid<Dim> g{lo, radius, {}};
  for (;;) {
    std::int64_t total = 1;
    for (int c = 0; c < Dim; ++c) {
      g.dims[c] = static_cast<std::int64_t>((hi[c] - lo[c]) / g.cell) + 1;
      total *= g.dims[c];
    }
    if (total <= static_cast<std::int64_t>(4 * n + 64)) return g;
    g.cell *= 1.5;
  }
}

namespace {

// The search of rows [row_begin, row_end) among points[0 .. count), or with `all` among every point.
template <int Dim>
void search(const double* x, std::size_t n, const CellGrid<Dim>& grid, double radius, bool all,
            const std::uint32_t* points, std::size_t count, std::size_t row_begin, std::size_t row_end,
            const std::int32_t* group, GroupMode mode, NeighbourList& out) {
  check_radius(radius);
  out.offset.assign(n + 1, 0);
  out.index.clear();
  const std::size_t m = all ? n : count;
  if (m == 0) return;
  auto point = [all, points](std::size_t s) { return all ? s : static_cast<std::size_t>(points[s]); };

  // Each point's cell along each axis on the grid, clamped into it.
  const double cell = grid.cell;
  auto axis_cell = [&](std::size_t i, int c) {
    const std::int64_t k = static_cast<std::int64_t>((x[c * n + i] - grid.lo[c]) / cell);
    return std::min<std::int64_t>(std::max<std::int64_t>(k, 0), grid.dims[c] - 1);
  };
  // The cells searched: the grid's, or with a subset of points only the block of cells they fall
  // in (a neighbour cell outside it holds none of them), numbered from its corner.
  std::array<std::int64_t, Dim> first, dims;
  for (int c = 0; c < Dim; ++c) {
    first[c] = 0;
    dims[c] = grid.dims[c];
  }
  if (!all) {
    std::array<std::int64_t, Dim> last;
    for (int c = 0; c < Dim; ++c) {
      first[c] = grid.dims[c] - 1;
      last[c] = 0;
    }
    for (std::size_t s = 0; s < m; ++s)
      for (int c = 0; c < Dim; ++c) {
        const std::int64_t k = axis_cell(point(s), c);
        first[c] = std::min(first[c], k);
        last[c] = std::max(last[c], k);
      }
    for (int c = 0; c < Dim; ++c) dims[c] = last[c] - first[c] + 1;
  }
  std::int64_t ncell = 1;
  for (int c = 0; c < Dim; ++c) ncell *= dims[c];

  // Counting sort of the points by cell (stable: keeps index order inside a cell).
  std::vector<std::int64_t> cell_of(n);
  std::vector<std::size_t> start(static_cast<std::size_t>(ncell) + 1, 0);
  for (std::size_t s = 0; s < m; ++s) {
    const std::size_t i = point(s);
    std::int64_t id = 0;
    for (int c = Dim - 1; c >= 0; --c) id = id * dims[c] + (axis_cell(i, c) - first[c]);
    cell_of[i] = id;
    ++start[id + 1];
  }
  for (std::int64_t k = 0; k < ncell; ++k) start[k + 1] += start[k];
  std::vector<std::uint32_t> sorted(m);
  {
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (std::size_t s = 0; s < m; ++s) {
      const std::size_t i = point(s);
      sorted[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
    }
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
  const std::int64_t r0 = static_cast<std::int64_t>(row_begin), r1 = static_cast<std::int64_t>(row_end);
#pragma omp parallel for schedule(static)
  for (std::int64_t i = r0; i < r1; ++i) {
    std::size_t cnt = 0;
    for_each_neighbour(static_cast<std::size_t>(i), [&](std::uint32_t) { ++cnt; });
    out.offset[i + 1] = cnt;
  }
  for (std::size_t i = 0; i < n; ++i) out.offset[i + 1] += out.offset[i];
  out.index.resize(out.offset[n]);
#pragma omp parallel for schedule(static)
  for (std::int64_t i = r0; i < r1; ++i) {
    std::size_t p = out.offset[i];
    for_each_neighbour(static_cast<std::size_t>(i), [&](std::uint32_t j) { out.index[p++] = j; });
  }
}

}  // namespace

template <int Dim>
void build_neighbour_rows(const double* x, std::size_t n, const CellGrid<Dim>& grid, double radius,
                          const std::uint32_t* points, std::size_t count, std::size_t row_begin,
                          std::size_t row_end, const std::int32_t* group, GroupMode mode, NeighbourList& out) {
  search<Dim>(x, n, grid, radius, false, points, count, row_begin, row_end, group, mode, out);
}

template <int Dim>
void build_neighbour_list(const double* x, std::size_t n, double radius, const std::int32_t* group,
                          GroupMode mode, NeighbourList& out) {
  check_radius(radius);
  if (n == 0) {
    out.offset.assign(1, 0);
    out.index.clear();
    return;
  }
  std::array<double, Dim> lo, hi;
  bounding_box<Dim>(x, n, 0, n, lo, hi);
  search<Dim>(x, n, cell_grid<Dim>(lo, hi, radius, n), radius, true, nullptr, 0, 0, n, group, mode, out);
}

#define SPHIMPACT_CELL_LIST(D)                                                                                    \
  template void bounding_box<D>(const double*, std::size_t, std::size_t, std::size_t, std::array<double, D>&,     \
                                std::array<double, D>&);                                                         \
  template CellGrid<D> cell_grid<D>(const std::array<double, D>&, const std::array<double, D>&, double,          \
                                    std::size_t);                                                                \
  template void build_neighbour_rows<D>(const double*, std::size_t, const CellGrid<D>&, double,                  \
                                        const std::uint32_t*, std::size_t, std::size_t, std::size_t,             \
                                        const std::int32_t*, GroupMode, NeighbourList&);                         \
  template void build_neighbour_list<D>(const double*, std::size_t, double, const std::int32_t*, GroupMode,      \
                                        NeighbourList&);
SPHIMPACT_CELL_LIST(1)
SPHIMPACT_CELL_LIST(2)
SPHIMPACT_CELL_LIST(3)
#undef SPHIMPACT_CELL_LIST

}  // namespace sphimpact

#pragma once
// A cache-friendly order of particles: sorted by the Morton (Z-order) index of their cell in a grid
// of the given cell size, so particles that are neighbours in space are mostly neighbours in memory
// in every direction (a row-major lattice is local along its rows only, and a shuffled input is
// local nowhere). Groups (bodies) stay contiguous and in their original order; ties keep
// the input order, so the result is deterministic.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace sphimpact {

namespace detail {
// Spread the low bits of v so that there are (Dim - 1) zero bits between consecutive ones.
inline std::uint64_t spread_bits_2d(std::uint64_t v) {  // 32 bits -> even bits of 64
  v &= 0xFFFFFFFFull;
  v = (v | (v << 16)) & 0x0000FFFF0000FFFFull;
  v = (v | (v << 8)) & 0x00FF00FF00FF00FFull;
  v = (v | (v << 4)) & 0x0F0F0F0F0F0F0F0Full;
  v = (v | (v << 2)) & 0x3333333333333333ull;
  v = (v | (v << 1)) & 0x5555555555555555ull;
  return v;
}
inline std::uint64_t spread_bits_3d(std::uint64_t v) {  // 21 bits -> every third bit of 63
  v &= 0x1FFFFFull;
  v = (v | (v << 32)) & 0x1F00000000FFFFull;
  v = (v | (v << 16)) & 0x1F0000FF0000FFull;
  v = (v | (v << 8)) & 0x100F00F00F00F00Full;
  v = (v | (v << 4)) & 0x10C30C30C30C30C3ull;
  v = (v | (v << 2)) & 0x1249249249249249ull;
  return v;
}
}  // namespace detail

/// Morton code of a cell with non-negative integer coordinates c (2D: 32 bits each, 3D: 21 bits each).
template <int Dim>
std::uint64_t morton_code(const std::uint64_t* c) {
  if constexpr (Dim == 2) return detail::spread_bits_2d(c[0]) | (detail::spread_bits_2d(c[1]) << 1);
  else return detail::spread_bits_3d(c[0]) | (detail::spread_bits_3d(c[1]) << 1) | (detail::spread_bits_3d(c[2]) << 2);
}

/// The permutation (new index k holds old index order[k]) that sorts n points (component-major
/// coordinates x[c * n + i]) by group, then by the Morton code of their cell of size `cell`, then by
/// their input index.
template <int Dim>
std::vector<std::uint32_t> spatial_order(const double* x, std::size_t n, double cell, const std::int32_t* group) {
  double lo[Dim];
  for (int a = 0; a < Dim; ++a) {
    lo[a] = n ? x[a * n] : 0.0;
    for (std::size_t i = 0; i < n; ++i) lo[a] = std::min(lo[a], x[a * n + i]);
  }
  const double limit = Dim == 2 ? 4294967295.0 : 2097151.0;  // cell coordinates beyond this share a code
  struct Key {
    std::int32_t group;
    std::uint64_t code;
    std::uint32_t index;
  };
  std::vector<Key> keys(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t c[Dim];
    for (int a = 0; a < Dim; ++a)
      c[a] = static_cast<std::uint64_t>(std::min(std::floor((x[a * n + i] - lo[a]) / cell), limit));
    keys[i] = Key{group ? group[i] : 0, morton_code<Dim>(c), static_cast<std::uint32_t>(i)};
  }
  std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) {
    if (a.group != b.group) return a.group < b.group;
    if (a.code != b.code) return a.code < b.code;
    return a.index < b.index;
  });
  std::vector<std::uint32_t> order(n);
  for (std::size_t k = 0; k < n; ++k) order[k] = keys[k].index;
  return order;
}

/// A sweep order: each group sorted lexicographically by its cells of size `cell`, longest extent
/// first (the next longest second, ...), then by input index. A sweep along a long body in this
/// order meets every neighbour of a particle within a short distance in storage: about
/// (support / cell + 1) cross-sections of cells, whatever the body's length (Morton order has
/// seams where neighbours lie up to a quarter of the body apart). `reach` is that estimate for the
/// support radius `support`: the largest over groups of n_g (support + cell) / (extent + cell).
struct SweepOrder {
  std::vector<std::uint32_t> order;
  std::size_t reach = 0;
};

template <int Dim>
SweepOrder sweep_order(const double* x, std::size_t n, double cell, double support, const std::int32_t* group) {
  std::int32_t n_groups = 0;
  for (std::size_t i = 0; i < n; ++i) n_groups = std::max(n_groups, (group ? group[i] : 0) + 1);
  // Per group: the bounding box, its size, and the axes by decreasing extent.
  std::vector<double> lo(static_cast<std::size_t>(n_groups) * Dim, 0.0), hi(lo);
  std::vector<std::size_t> count(static_cast<std::size_t>(n_groups), 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t g = static_cast<std::size_t>(group ? group[i] : 0);
    for (int a = 0; a < Dim; ++a) {
      const double v = x[a * n + i];
      double& l = lo[g * Dim + a];
      double& h = hi[g * Dim + a];
      if (count[g] == 0 || v < l) l = v;
      if (count[g] == 0 || v > h) h = v;
    }
    ++count[g];
  }
  SweepOrder result;
  std::vector<int> axes(static_cast<std::size_t>(n_groups) * Dim);
  for (std::size_t g = 0; g < count.size(); ++g) {
    int* ax = &axes[g * Dim];
    for (int a = 0; a < Dim; ++a) ax[a] = a;
    std::stable_sort(ax, ax + Dim, [&](int a, int b) { return hi[g * Dim + a] - lo[g * Dim + a] > hi[g * Dim + b] - lo[g * Dim + b]; });
    const double extent = hi[g * Dim + ax[0]] - lo[g * Dim + ax[0]];
    const double cross = static_cast<double>(count[g]) * (support + cell) / (extent + cell);
    result.reach = std::max(result.reach, static_cast<std::size_t>(std::ceil(cross)));
  }
  struct Key {
    std::int32_t group;
    std::uint32_t c[Dim];
    std::uint32_t index;
  };
  std::vector<Key> keys(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t g = group ? group[i] : 0;
    Key k;
    k.group = g;
    k.index = static_cast<std::uint32_t>(i);
    for (int a = 0; a < Dim; ++a) {
      const int ax = axes[static_cast<std::size_t>(g) * Dim + a];
      k.c[a] = static_cast<std::uint32_t>(std::min(std::floor((x[ax * n + i] - lo[static_cast<std::size_t>(g) * Dim + ax]) / cell), 4294967295.0));
    }
    keys[i] = k;
  }
  std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) {
    if (a.group != b.group) return a.group < b.group;
    for (int d = 0; d < Dim; ++d)
      if (a.c[d] != b.c[d]) return a.c[d] < b.c[d];
    return a.index < b.index;
  });
  result.order.resize(n);
  for (std::size_t k = 0; k < n; ++k) result.order[k] = keys[k].index;
  return result;
}

}  // namespace sphimpact

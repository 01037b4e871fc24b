#pragma once
// Cell-list neighbour search: particles are counting-sorted into a uniform grid of cells at least
// `radius` wide, so every neighbour of a particle lies in its own or an adjacent cell. The result is
// a compact (CSR) full neighbour list: each particle owns the contiguous run of its neighbours, so
// every particle's sums are gathered by one thread in a fixed order (bit-identical across threads).
// A row's order depends only on the grid (its origin and cell width) and the indices, never on which
// other points were searched: so a rank that searches its own rows among the points near it, on the
// grid of the whole run, lists exactly the rows a serial search of every point lists.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace sphimpact {

/// Compressed neighbour list: the neighbours of i are index[offset[i] .. offset[i+1]).
struct NeighbourList {
  std::vector<std::size_t> offset;    // n + 1 entries
  std::vector<std::uint32_t> index;   // neighbour indices, ascending cell order then index order
  std::size_t size() const { return index.size(); }
};

/// Which pairs a group filter keeps: equal groups (SPH sums inside a body) or different groups
/// (contact between bodies).
enum class GroupMode { Same, Different };

/// The cells of a search: from lo, `cell` wide (m), dims along each axis.
template <int Dim>
struct CellGrid {
  std::array<double, Dim> lo;
  double cell;
  std::array<std::int64_t, Dim> dims;
};

/// Where a partial search looks (build_neighbour_rows): the whole search's grid, the points searched
/// (ascending) and the rows listed.
template <int Dim>
struct SearchScope {
  CellGrid<Dim> grid;
  std::vector<std::uint32_t> points;
  std::size_t row_begin = 0, row_end = 0;
};

/// The smallest and largest coordinate along each axis of points [begin, end) (component-major
/// coordinates x[c * n + i]); none: lo = +inf > hi = -inf. A non-finite coordinate is an error.
template <int Dim>
void bounding_box(const double* x, std::size_t n, std::size_t begin, std::size_t end, std::array<double, Dim>& lo,
                  std::array<double, Dim>& hi);

/// The grid of a search of n points in the box [lo, hi] at `radius`: cells `radius` wide, enlarged
/// when the points are spread so widely that the grid would hold far more cells than points (an
/// exploding run; still correct, since a cell only has to be at least `radius` wide).
template <int Dim>
CellGrid<Dim> cell_grid(const std::array<double, Dim>& lo, const std::array<double, Dim>& hi, double radius,
                        std::size_t n);

/// Build the full neighbour list of n points (component-major coordinates, x[c * n + i]) with every
/// pair closer than `radius` (strictly), excluding i itself. If `group` is given, only points with
/// equal (GroupMode::Same) or different (GroupMode::Different) group values are neighbours.
/// Deterministic for any number of OpenMP threads.
template <int Dim>
void build_neighbour_list(const double* x, std::size_t n, double radius, const std::int32_t* group,
                          GroupMode mode, NeighbourList& out);

/// The rows [row_begin, row_end) of that list searched among points[0 .. count) only (ascending
/// indices, holding those rows) on a given grid (which must hold every point), the other rows
/// empty: equal to the full list's rows when the points hold every neighbour of those rows and the
/// grid is the full search's (cell_grid over all n points' box).
template <int Dim>
void build_neighbour_rows(const double* x, std::size_t n, const CellGrid<Dim>& grid, double radius,
                          const std::uint32_t* points, std::size_t count, std::size_t row_begin,
                          std::size_t row_end, const std::int32_t* group, GroupMode mode, NeighbourList& out);

}  // namespace sphimpact

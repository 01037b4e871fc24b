#pragma once
// Cell-list neighbour search: particles are counting-sorted into a uniform grid of cells at least
// `radius` wide, so every neighbour of a particle lies in its own or an adjacent cell. The result is
// a compact (CSR) full neighbour list: each particle owns the contiguous run of its neighbours, so
// every particle's sums are gathered by one thread in a fixed order (bit-identical across threads).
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

/// Build the full neighbour list of n points (component-major coordinates, x[c * n + i]) with every
/// pair closer than `radius` (strictly), excluding i itself. If `group` is given, only points with
/// equal (GroupMode::Same) or different (GroupMode::Different) group values are neighbours.
/// Deterministic for any number of OpenMP threads.
template <int Dim>
void build_neighbour_list(const double* x, std::size_t n, double radius, const std::int32_t* group,
                          GroupMode mode, NeighbourList& out);

}  // namespace sphimpact

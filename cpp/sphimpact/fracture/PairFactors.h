#pragma once
// Per-pair scalar storage that survives neighbour-list rebuilds: the damage factor f_ij in [0, 1]
// that scales every pair term (1 = intact, 0 = broken). Only pairs with f != 1 are remembered, keyed
// by the stable particle ids (not indices), so reordering or rebuilding never loses or mixes them.
#include <cstdint>
#include <stdexcept>
#include <unordered_map>
#include <vector>

#include "sphimpact/neighbours/CellList.h"

namespace sphimpact {

class PairFactors {
 public:
  static std::uint64_t key(std::int64_t a, std::int64_t b) {
    if (a > b) std::swap(a, b);
    return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint64_t>(b);
  }
  void set(std::int64_t a, std::int64_t b, double f) {
    if (!(f >= 0.0 && f <= 1.0)) throw std::invalid_argument("pair factor must lie in [0, 1]");
    if (f == 1.0) stored_.erase(key(a, b));
    else stored_[key(a, b)] = f;
  }
  double get(std::int64_t a, std::int64_t b) const {
    const auto it = stored_.find(key(a, b));
    return it == stored_.end() ? 1.0 : it->second;
  }
  std::size_t size() const { return stored_.size(); }
  /// f(id_a, id_b, factor) for every remembered pair (in no particular order).
  template <class F>
  void for_each(F&& f) const {
    for (const auto& [k, v] : stored_) f(static_cast<std::int64_t>(k >> 32), static_cast<std::int64_t>(k & 0xffffffffu), v);
  }

  /// Fill `per_entry` (aligned with list.index) with the factor of every listed pair.
  void expand(const NeighbourList& list, const std::int64_t* ids, std::vector<double>& per_entry) const {
    per_entry.assign(list.size(), 1.0);
    // A list never built (total-Lagrangian runs keep no current-configuration SPH list) has no
    // offsets at all: nothing to fill, where offset.size() - 1 would wrap around.
    if (stored_.empty() || list.offset.empty()) return;
    const std::size_t n = list.offset.size() - 1;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t p = list.offset[i]; p < list.offset[i + 1]; ++p)
        per_entry[p] = get(ids[i], ids[list.index[p]]);
  }

 private:
  std::unordered_map<std::uint64_t, double> stored_;
};

}  // namespace sphimpact

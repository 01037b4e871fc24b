#pragma once
// The total-Lagrangian reference-pair store: the bond family (each particle's neighbours in the
// reference configuration, fixed for the run), the numbering of its unordered pairs, one record of
// reference data per pair, and per-pair state that evolves in a run. Every copy derived from the
// records (the unit-row flags, the row-order copy of lower entries) is refreshed here, by the
// functions that change what it copies.
//
// Layout. Row i lists its neighbours in ascending index: the lower ones (j < i) from begin(i), then
// the ones it owns (j > i) from split(i) to end(i). Each unordered pair {i, j} is numbered once,
// u in the order of the owners' entries, and every entry knows its pair (pair_of). The record of
// pair u, record_length() doubles at records() + u * record_length(): the gradient's slots, then
// W_0 / |X_ij|^2 at hg_slot() and f_ij at f_slot(). With kScalarRecord the gradient is the one
// scalar s of grad_0 W_ij = s X_ij (X_ij = X_owner - X_other), rebuilt at each use by the product
// the set-up stored it from; with kVectorRecord it is Dim slots: grad_0 W_ij at the owner, or
// gradient_order 2's omega_ij of the owner's end, whose other end omega_ji is in omega_back().
#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sphimpact/neighbours/CellList.h"
#include "sphimpact/fracture/PairFactors.h"
#include "sphimpact/solver/SolverState.h"

namespace sphimpact {

/// Per-pair arrays that evolve in a run, one double per pair each, allocated only when used.
enum class PairState : int {
  HourglassSlip = 0,  // hourglass_yield: the slipped part of the pair's hourglass strain
  Count
};

template <int Dim>
class PairStore {
 public:
  using Vec = Eigen::Matrix<double, Dim, 1>;
  static constexpr std::size_t kScalarRecord = 3, kVectorRecord = Dim + 2;
  static constexpr std::size_t npos = ~std::size_t{0};

  // --- Building (once per run) ---
  /// The bond family of n particles at reference positions X (component-major) within radius, same
  /// body only: rows sorted, split into lower and owned entries, pairs numbered. Clears the records,
  /// the derived copies and every per-pair state. Graded (h: each particle's smoothing length, else
  /// null): radius is the largest support, and a pair stays only within its own support, support
  /// (h_i + h_j) / 2, where its kernel is non-zero.
  void build(const std::vector<double>& X, std::size_t n, double radius, const std::int32_t* body,
             const double* h = nullptr, double support = 0.0);
  /// Zeroed records of this length (kScalarRecord or kVectorRecord), every f_ij 1.
  void allocate_records(std::size_t length);
  /// Allocate (zeroed) or release a per-pair state array.
  void allocate_state(PairState s, bool on) { state_[index(s)].assign(on ? pairs_ : 0, 0.0); }
  /// From now on keep the row-order copy of lower entries (lower()), built here and refreshed with
  /// f_ij: (s, f) with scalar records, (omega_ji, f) with quadratic ones.
  void enable_lower_copy(bool quadratic);

  // --- The bond family ---
  std::size_t particles() const { return split_.size(); }
  std::size_t entries() const { return list_.size(); }  // both ends' entries: 2 per pair
  std::size_t pairs() const { return pairs_; }
  const NeighbourList& list() const { return list_; }
  std::size_t begin(std::size_t i) const { return list_.offset[i]; }
  std::size_t split(std::size_t i) const { return split_[i]; }
  std::size_t end(std::size_t i) const { return list_.offset[i + 1]; }
  const std::vector<std::size_t>& splits() const { return split_; }
  const std::vector<std::uint32_t>& entry_pairs() const { return entry_pair_; }  // u of each entry
  /// The pair number of particles i and j (storage indices), or npos if they are not bonded.
  std::size_t find(std::size_t i, std::size_t j) const;

  // --- Reference records ---
  std::size_t record_length() const { return record_; }
  bool scalar_records() const { return record_ == kScalarRecord; }
  std::size_t hg_slot() const { return record_ - 2; }
  std::size_t f_slot() const { return record_ - 1; }
  double* records() { return records_.data(); }
  const double* records() const { return records_.data(); }
  std::vector<double>& omega_back() { return omega_back_; }
  const std::vector<double>& omega_back() const { return omega_back_; }
  /// grad_0 W of pair u = (i, j) as seen from i; the owner (lower index) sees +g. X: reference
  /// positions. Before order 2's weights overwrite them, its records hold g itself.
  Vec gradient(const std::vector<double>& X, std::size_t i, std::size_t j, std::size_t u) const {
    Vec g;
    const double sign = j > i ? 1.0 : -1.0;
    const double* rec = &records_[u * record_];
    if (scalar_records()) {
      const Vec Xok = owner_separation(X, std::min(i, j), std::max(i, j));
      for (int a = 0; a < Dim; ++a) g(a) = sign * (rec[0] * Xok(a));
    } else {
      for (int a = 0; a < Dim; ++a) g(a) = sign * rec[a];
    }
    return g;
  }
  /// X_o - X_k of a pair, owner o first: the vector grad_0 W_ok = s X_ok is rebuilt from.
  Vec owner_separation(const std::vector<double>& X, std::size_t o, std::size_t k) const {
    const std::size_t n = particles();
    Vec d;
    for (int a = 0; a < Dim; ++a) d(a) = X[a * n + o] - X[a * n + k];
    return d;
  }

  // --- f_ij, the damage factor of each pair (1 intact, 0 broken) ---
  /// Every pair's f_ij from the id-keyed store (ids: particle id by storage index); refreshes the
  /// unit-row flags and the lower-entry copy. With damage (the bonds' D by pair number, or null), a
  /// factor from outside is damage 1 - f on top of what the run broke: D never decreases, f = 1 - D.
  void set_factors(const PairFactors& factors, const std::int64_t* ids, double* damage = nullptr);
  /// f_ij of every pair, by pair number.
  void read_factors(std::vector<double>& out) const;
  /// f_ij of pair u alone; refresh_factors() must follow before the passes read the derived copies.
  double factor(std::size_t u) const { return records_[u * record_ + f_slot()]; }
  void set_factor(std::size_t u, double f) { records_[u * record_ + f_slot()] = f; }
  /// The unit-row flags and the lower-entry copy, after set_factor() calls.
  void refresh_factors();
  /// The same when f_ij only fell below 1 in the flagged rows (damage: f never rises again).
  void rows_not_unit(const std::vector<std::uint8_t>& rows);
  /// Per particle: 1 if every f_ij of its pairs is 1 (the passes then read no f: x 1 is exact).
  const std::vector<std::uint8_t>& unit_rows() const { return unit_; }
  bool all_unit() const { return all_unit_; }  // no pair of the run broken or weakened

  // --- Row-order copy of the lower entries' reference data (empty unless enabled) ---
  bool has_lower_copy() const { return !lower_.empty(); }
  /// Row i's lower entries' data, lower_length() doubles each, in row order.
  const double* lower(std::size_t i) const { return &lower_[lower_begin_[i] * lower_length_]; }

  // --- Per-pair state ---
  /// The array of state s (one double per pair), or nullptr if it is not allocated.
  double* state(PairState s) { return state_[index(s)].empty() ? nullptr : state_[index(s)].data(); }
  const double* state_values(PairState s) const {
    return state_[index(s)].empty() ? nullptr : state_[index(s)].data();
  }
  /// Bulk read and write of state s by pair number (write: pairs() values; it allocates the
  /// array if it was not, which switches on what the passes do with it).
  void read_state(PairState s, std::vector<double>& out) const { out = state_[index(s)]; }
  /// The records and every allocated state under prefix (Checkpoint.cpp); load_state needs the
  /// same family built and refreshes the copies derived from f_ij.
  void save_state(SolverState& s, const std::string& prefix) const;
  void load_state(const SolverState& s, const std::string& prefix);
  void write_state(PairState s, const double* values) {
    std::vector<double>& a = state_[index(s)];
    a.assign(values, values + pairs_);
  }

 private:
  static std::size_t index(PairState s) { return static_cast<std::size_t>(s); }
  void prune_to_pair_support(const std::vector<double>& X, std::size_t n, const double* h, double support);
  void refresh_lower_copy();

  NeighbourList list_;                  // rows sorted by index; entries >= split_[i] are owned by i
  std::vector<std::size_t> split_;
  std::vector<std::uint32_t> entry_pair_;
  std::size_t pairs_ = 0;
  // One record per pair, so that one read brings all of a pair's reference data.
  std::vector<double> records_;
  std::size_t record_ = kVectorRecord;
  std::vector<double> omega_back_;      // gradient_order 2: omega_ji of the other end, Dim per pair
  std::vector<std::uint8_t> unit_;
  bool all_unit_ = true;
  bool lower_copy_ = false, lower_quadratic_ = false;
  std::size_t lower_length_ = 2;
  std::vector<double> lower_;
  std::vector<std::size_t> lower_begin_;
  std::array<std::vector<double>, static_cast<std::size_t>(PairState::Count)> state_;
};

}  // namespace sphimpact

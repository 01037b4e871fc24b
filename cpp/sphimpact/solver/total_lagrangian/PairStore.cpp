#include "sphimpact/solver/total_lagrangian/PairStore.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sphimpact {

template <int Dim>
void PairStore<Dim>::build(const std::vector<double>& X, std::size_t n, double radius, const std::int32_t* body,
                           const double* h, double support) {
  const std::int64_t NN = static_cast<std::int64_t>(n);
  build_neighbour_list<Dim>(X.data(), n, radius, body, GroupMode::Same, list_);
  if (h) prune_to_pair_support(X, n, h, support);
  // Each particle's neighbours in ascending index: the lower ones (j < i) first, then the ones it
  // owns (j > i) from split_[i] on, so the pair loops need no branch on j < i (in Morton order
  // that test is a coin toss to the branch predictor) and read their neighbours in memory order.
  const std::size_t P = list_.size();
  split_.assign(n, 0);
  auto row_begin = [&](std::size_t i) { return list_.index.begin() + static_cast<std::ptrdiff_t>(list_.offset[i]); };
  auto row_end = [&](std::size_t i) { return list_.index.begin() + static_cast<std::ptrdiff_t>(list_.offset[i + 1]); };
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < NN; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    std::sort(row_begin(i), row_end(i));
    split_[i] = static_cast<std::size_t>(std::upper_bound(row_begin(i), row_end(i), static_cast<std::uint32_t>(i)) -
                                         list_.index.begin());
  }
  // Number the unordered pairs: u in the order of the owners' entries.
  entry_pair_.assign(P, 0);
  std::size_t U = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t q = split_[i]; q < list_.offset[i + 1]; ++q) entry_pair_[q] = static_cast<std::uint32_t>(U++);
  if (U > 0xFFFFFFFFull) throw std::runtime_error("more than 2^32 particle pairs");
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < NN; ++ii) {  // the higher index's entry points to the owner's pair
    const std::size_t i = static_cast<std::size_t>(ii);
    for (std::size_t q = list_.offset[i]; q < split_[i]; ++q) {
      const std::size_t j = list_.index[q];
      const auto it = std::lower_bound(row_begin(j), row_end(j), static_cast<std::uint32_t>(i));
      entry_pair_[q] = entry_pair_[static_cast<std::size_t>(it - list_.index.begin())];
    }
  }
  pairs_ = U;
  records_.clear();
  omega_back_.clear();
  unit_.assign(n, 1);
  all_unit_ = true;
  lower_copy_ = false;
  lower_.clear();
  lower_begin_.clear();
  for (std::vector<double>& s : state_) s.clear();
}

// Graded: the list was found with the largest support; keep only the pairs inside their own,
// |X_ij| < support h_ij with h_ij = (h_i + h_j) / 2. The test is symmetric (the same bits from
// either end), so both entries of a pair stay or go together and the family stays symmetric.
template <int Dim>
void PairStore<Dim>::prune_to_pair_support(const std::vector<double>& X, std::size_t n, const double* h, double support) {
  std::size_t out = 0, q0 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t q1 = list_.offset[i + 1];
    for (std::size_t q = q0; q < q1; ++q) {
      const std::size_t j = list_.index[q];
      double r2 = 0.0;
      for (int a = 0; a < Dim; ++a) {
        const double d = X[a * n + i] - X[a * n + j];
        r2 += d * d;
      }
      const double reach = support * (0.5 * (h[i] + h[j]));
      if (r2 < reach * reach) list_.index[out++] = list_.index[q];  // the list's own test, at this radius
    }
    q0 = q1;
    list_.offset[i + 1] = out;
  }
  list_.index.resize(out);
}

template <int Dim>
void PairStore<Dim>::allocate_records(std::size_t length) {
  record_ = length;
  records_.assign(record_ * pairs_, 0.0);
  for (std::size_t u = 0; u < pairs_; ++u) records_[u * record_ + f_slot()] = 1.0;
}

template <int Dim>
std::size_t PairStore<Dim>::find(std::size_t i, std::size_t j) const {
  const std::size_t n = particles();
  if (i == j || i >= n || j >= n) return npos;
  const std::size_t o = std::min(i, j), k = std::max(i, j);
  const auto first = list_.index.begin();
  const auto row0 = first + static_cast<std::ptrdiff_t>(split_[o]);
  const auto row1 = first + static_cast<std::ptrdiff_t>(list_.offset[o + 1]);
  const auto it = std::lower_bound(row0, row1, static_cast<std::uint32_t>(k));
  if (it == row1 || *it != k) return npos;
  return entry_pair_[static_cast<std::size_t>(it - first)];
}

template <int Dim>
void PairStore<Dim>::set_factors(const PairFactors& factors, const std::int64_t* ids, double* D) {
  const std::size_t N = particles();
  for (std::size_t u = 0; u * record_ < records_.size(); ++u) records_[u * record_ + f_slot()] = 1.0;
  if (factors.size() > 0)
    for (std::size_t i = 0; i < N; ++i)
      for (std::size_t q = split_[i]; q < list_.offset[i + 1]; ++q)
        records_[entry_pair_[q] * record_ + f_slot()] = factors.get(ids[i], ids[list_.index[q]]);
  if (D)
    for (std::size_t u = 0; u < pairs_; ++u) {
      double& f = records_[u * record_ + f_slot()];
      D[u] = std::max(D[u], 1.0 - f);
      f = 1.0 - D[u];
    }
  refresh_factors();  // the unit-row flags and the copies follow f
}

template <int Dim>
void PairStore<Dim>::refresh_factors() {
  const std::size_t N = particles();
  unit_.assign(N, 1);
  for (std::size_t i = 0; i < N; ++i)
    for (std::size_t q = split_[i]; q < list_.offset[i + 1]; ++q)
      if (records_[entry_pair_[q] * record_ + f_slot()] != 1.0) unit_[i] = unit_[list_.index[q]] = 0;
  all_unit_ = std::find(unit_.begin(), unit_.end(), 0) == unit_.end();
  if (lower_copy_) refresh_lower_copy();
}

template <int Dim>
void PairStore<Dim>::rows_not_unit(const std::vector<std::uint8_t>& rows) {
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (rows[i]) unit_[i] = 0;
  all_unit_ = all_unit_ && std::find(rows.begin(), rows.end(), std::uint8_t{1}) == rows.end();
  if (lower_copy_) refresh_lower_copy();
}

template <int Dim>
void PairStore<Dim>::read_factors(std::vector<double>& out) const {
  out.assign(pairs_, 1.0);
  if (records_.empty()) return;
  for (std::size_t u = 0; u < pairs_; ++u) out[u] = records_[u * record_ + f_slot()];
}

template <int Dim>
void PairStore<Dim>::enable_lower_copy(bool quadratic) {
  lower_copy_ = true;
  lower_quadratic_ = quadratic;
  refresh_lower_copy();
}

// A compact body in Morton order: a particle's lower neighbours own pairs whose numbers lie up to
// a quarter of the body back, so in the gather of F each lower entry's record would be a cache
// miss. The gather's copy of what it needs of them, in its row order.
template <int Dim>
void PairStore<Dim>::refresh_lower_copy() {
  const std::size_t N = particles();
  const bool quadratic = lower_quadratic_;
  const std::size_t len = quadratic ? Dim + 1 : 2;
  lower_length_ = len;
  lower_begin_.assign(N, 0);
  std::size_t l = 0;
  for (std::size_t i = 0; i < N; ++i) {
    lower_begin_[i] = l;
    l += split_[i] - list_.offset[i];
  }
  lower_.assign(len * l, 0.0);
  const std::int64_t NN = static_cast<std::int64_t>(N);
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < NN; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    double* out = &lower_[len * lower_begin_[i]];
    for (std::size_t q = list_.offset[i]; q < split_[i]; ++q, out += len) {
      const std::size_t u = entry_pair_[q];
      const double* rec = &records_[u * record_];
      if (quadratic) {
        for (int a = 0; a < Dim; ++a) out[a] = omega_back_[u * Dim + a];
      } else {
        out[0] = rec[0];
      }
      out[len - 1] = rec[f_slot()];
    }
  }
}

namespace {
// A checkpoint's name of each per-pair state.
const char* const kPairStateNames[] = {"hourglass_slip"};
static_assert(sizeof(kPairStateNames) / sizeof(kPairStateNames[0]) == static_cast<std::size_t>(PairState::Count),
              "one name per pair state");
}  // namespace

// A checkpoint's part: the records (reference data and f_ij) and the per-pair state.

template <int Dim>
void PairStore<Dim>::save_state(SolverState& s, const std::string& prefix) const {
  s.put(prefix + "records", records_);
  s.put(prefix + "omega_back", omega_back_);
  for (int k = 0; k < static_cast<int>(PairState::Count); ++k)
    if (!state_[k].empty()) s.put(prefix + "state/" + kPairStateNames[k], state_[k]);
}

template <int Dim>
void PairStore<Dim>::load_state(const SolverState& s, const std::string& prefix) {
  detail::restore(records_, s.real(prefix + "records", records_.size()));
  detail::restore(omega_back_, s.real(prefix + "omega_back", omega_back_.size()));
  for (int k = 0; k < static_cast<int>(PairState::Count); ++k) {
    const std::string key = prefix + "state/" + kPairStateNames[k];
    if (state_[k].empty() != !s.has(key))
      throw std::invalid_argument("checkpoint: pair state '" + key + "' does not match this run's set-up");
    if (!state_[k].empty()) detail::restore(state_[k], s.real(key, pairs_));
  }
  refresh_factors();
}

template class PairStore<2>;
template class PairStore<3>;

}  // namespace sphimpact

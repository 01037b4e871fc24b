// The total-Lagrangian scheme's part of a checkpoint (SolverState.h): what a step reads from the
// last one. The pair family is derived again from the reference positions in the saved storage
// order (as the original set-up did), then the saved records and per-pair state go over it.
#include "sphimpact/solver/total_lagrangian/TotalLagrangian.h"

#include "sphimpact/distributed/Domain.h"

namespace sphimpact {

template <int Dim>
void TotalLagrangian<Dim>::save_state(SolverState& s) const {
  s.put_count("tl/ready", ready_ ? 1 : 0);
  s.put_count("tl/fallbacks", static_cast<std::int64_t>(fallbacks_));
  if (!ready_) return;
  pairs_.save_state(s, "tl/pairs/");
  bonds_.save_state(s, "tl/bonds/");
  s.put("tl/ref_volume", ref_volume_);
  s.put("tl/hourglass_force", hg_force_);
  s.put("tl/hourglass_power", hg_power_);
  s.put("tl/hourglass_work", hg_work_);
  s.put_count("tl/fused_steps", static_cast<std::int64_t>(n_fused_steps_));
}

template <int Dim>
void TotalLagrangian<Dim>::load_state(SolverContext<Dim>& c, const SolverState& s, const PairFactors& factors) {
  invalidate();
  if (s.count("tl/ready")) {
    setup(c, factors);
    pairs_.load_state(s, "tl/pairs/");
    bonds_.load_state(s, "tl/bonds/");
    detail::restore(ref_volume_, s.real("tl/ref_volume", ref_volume_.size()));
    detail::restore(hg_force_, s.real("tl/hourglass_force", hg_force_.size()));
    detail::restore(hg_power_, s.real("tl/hourglass_power", hg_power_.size()));
    hg_work_ = s.scalar("tl/hourglass_work");
    n_fused_steps_ = static_cast<std::size_t>(s.count("tl/fused_steps"));
  }
  fallbacks_ = static_cast<std::size_t>(s.count("tl/fallbacks"));
}

template <int Dim>
void TotalLagrangian<Dim>::gather(SolverContext<Dim>& c, bool everyone) {
  if (!ready_ || !c.domain) return;
  const std::vector<std::size_t>& cuts = c.domain->cuts();
  const std::size_t N = c.p.n;
  for (int a = 0; a < Dim; ++a) c.domain->gather(hg_force_.data() + static_cast<std::size_t>(a) * N, 1, cuts, everyone);
  c.domain->gather(hg_power_.data(), 1, cuts, everyone);
  // Pairs are numbered by owner (PairStore::build), so a rank's pairs are one range.
  std::vector<std::size_t> pair_cuts(cuts.size(), 0);
  std::size_t u = 0, r = 0;
  for (std::size_t i = 0; i <= N; ++i) {
    while (r < cuts.size() && cuts[r] == i) pair_cuts[r++] = u;
    if (i < N) u += pairs_.end(i) - pairs_.split(i);
  }
  for (int k = 0; k < static_cast<int>(PairState::Count); ++k)
    if (double* state = pairs_.state(static_cast<PairState>(k))) c.domain->gather(state, 1, pair_cuts, everyone);
  if (!bonds_.fracturing()) return;
  // The bonds each rank owns, and their f_ij (the fragments and the checkpoint read them): a rank's
  // copy of the pairs it computes is its own or was shipped to it, and stays as it is.
  for (std::vector<double>* b : {&bonds_.damage, &bonds_.onset_length, &bonds_.onset_traction, &bonds_.softening_width,
                                 &bonds_.work, &bonds_.break_length})
    c.domain->gather(b->data(), 1, pair_cuts, everyone);
  pairs_.read_factors(gathered_factors_);
  c.domain->gather(gathered_factors_.data(), 1, pair_cuts, everyone);
  if (everyone || c.domain->rank() == 0)
    for (std::size_t k = 0; k < gathered_factors_.size(); ++k) pairs_.set_factor(k, gathered_factors_[k]);
}

template <int Dim>
void TotalLagrangian<Dim>::bond_list(const SolverContext<Dim>& c, std::vector<std::int64_t>& id_a,
                                     std::vector<std::int64_t>& id_b, std::vector<double>& damage) const {
  id_a.clear(); id_b.clear(); damage.clear();
  if (!ready_) return;
  id_a.resize(pairs_.pairs()); id_b.resize(pairs_.pairs());
  for (std::size_t i = 0; i < pairs_.particles(); ++i)
    for (std::size_t q = pairs_.split(i); q < pairs_.end(i); ++q) {
      const std::size_t u = pairs_.entry_pairs()[q];
      id_a[u] = c.p.id[i];
      id_b[u] = c.p.id[pairs_.list().index[q]];
    }
  std::vector<double> f;
  pairs_.read_factors(f);
  damage.resize(f.size());
  for (std::size_t u = 0; u < f.size(); ++u) damage[u] = 1.0 - f[u];
}

#define SPHIMPACT_TL_STATE(D)                                                                         \
  template void TotalLagrangian<D>::save_state(SolverState&) const;                                  \
  template void TotalLagrangian<D>::gather(SolverContext<D>&, bool);                                    \
  template void TotalLagrangian<D>::load_state(SolverContext<D>&, const SolverState&, const PairFactors&); \
  template void TotalLagrangian<D>::bond_list(const SolverContext<D>&, std::vector<std::int64_t>&,   \
                                              std::vector<std::int64_t>&, std::vector<double>&) const;
SPHIMPACT_TL_STATE(2)
SPHIMPACT_TL_STATE(3)
#undef SPHIMPACT_TL_STATE

}  // namespace sphimpact

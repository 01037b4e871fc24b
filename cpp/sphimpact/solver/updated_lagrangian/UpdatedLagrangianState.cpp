// The updated-Lagrangian scheme's part of a checkpoint (SolverState.h): the forces of the last
// evaluation, the work accumulators, the start-of-step volumes and the bonds (which pairs, and
// their state). The list itself is built again by rebuild_saved_lists.
#include "sphimpact/solver/updated_lagrangian/UpdatedLagrangian.h"

namespace sphimpact {

template <int Dim>
void UpdatedLagrangian<Dim>::save_state(SolverState& s) const {
  s.put("ul/artificial_stress_force", art_force_);
  s.put("ul/artificial_stress_power", as_power_);
  s.put("ul/volume", volume_);
  s.put("ul/artificial_stress_work", as_work_);
  s.put_count("ul/fallbacks", static_cast<std::int64_t>(fallbacks_));
  s.put_count("ul/bonds_started", bonds_started_ ? 1 : 0);
  s.put_int("ul/bonds/id_a", bond_ends_.id_a);
  s.put_int("ul/bonds/id_b", bond_ends_.id_b);
  s.put("ul/bonds/length", bond_ends_.length);
  bonds_.save_state(s, "ul/bonds/");
}

template <int Dim>
void UpdatedLagrangian<Dim>::load_state(SolverContext<Dim>& c, const SolverState& s, const PairFactors&) {
  detail::restore(art_force_, s.real("ul/artificial_stress_force", art_force_.size()));
  detail::restore(as_power_, s.real("ul/artificial_stress_power", as_power_.size()));
  detail::restore(volume_, s.real("ul/volume", volume_.size()));
  as_work_ = s.scalar("ul/artificial_stress_work");
  fallbacks_ = static_cast<std::size_t>(s.count("ul/fallbacks"));
  bonds_started_ = s.count("ul/bonds_started") != 0;
  bond_ends_ = BondEnds{};
  bond_ends_.id_a = s.integer("ul/bonds/id_a");
  const std::size_t B = bond_ends_.id_a.size();
  bond_ends_.id_b = s.integer("ul/bonds/id_b", B);
  bond_ends_.length = s.real("ul/bonds/length", B);
  for (std::size_t b = 0; b < B; ++b)
    bond_ends_.index.emplace(PairFactors::key(bond_ends_.id_a[b], bond_ends_.id_b[b]), static_cast<std::uint32_t>(b));
  bonds_.start(s.count("ul/bonds/fracturing") != 0, B, c.p.n);
  bonds_.load_state(s, "ul/bonds/");
}

template void UpdatedLagrangian<2>::save_state(SolverState&) const;
template void UpdatedLagrangian<3>::save_state(SolverState&) const;
template void UpdatedLagrangian<2>::load_state(SolverContext<2>&, const SolverState&, const PairFactors&);
template void UpdatedLagrangian<3>::load_state(SolverContext<3>&, const SolverState&, const PairFactors&);

}  // namespace sphimpact

// The total-Lagrangian scheme's pair damage on several ranks (Domain.h; TotalLagrangianDamage.cpp
// is the pass itself). Each pair has one owning rank, the rank of its owner (its lower end): that
// rank alone decides the pair's changes, and ships the pair's state to the rank of its other end
// whenever it may have changed (Route::Pairs, ascending pair numbers). What a bond reads of a ghost
// end (its end-of-step velocity, stress, plastic strain, Johnson-Cook damage and indicator bound)
// comes from that end's owner. A degenerate family is found by its particle's rank, and its bonds
// are broken by their owners, which read that particle's mark as a ghost's: the serial cascade's
// rounds in the same order, so the same pairs break with the same lengths. No MPI here.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "sphimpact/distributed/Domain.h"
#include "sphimpact/distributed/Partition.h"
#include "sphimpact/solver/FieldAccess.h"
#include "sphimpact/solver/total_lagrangian/TotalLagrangian.h"

namespace sphimpact {
using namespace detail;

template <int Dim>
void TotalLagrangian<Dim>::partitioned(SolverContext<Dim>& c) {
  if (!bonds_.fracturing()) return;
  const NeighbourList& list = pairs_.list();
  const std::size_t N = c.p.n, P = pairs_.pairs();
  pair_owner_.assign(P, 0);
  pair_partner_.assign(P, 0);
  for (std::size_t i = 0; i < N; ++i)
    for (std::size_t q = pairs_.split(i); q < list.offset[i + 1]; ++q) {
      pair_owner_[pairs_.entry_pairs()[q]] = static_cast<std::uint32_t>(i);
      pair_partner_[pairs_.entry_pairs()[q]] = list.index[q];
    }
  GhostPlan plan = distributed::pair_plan(pair_owner_, pair_partner_, c.domain->cuts(), c.domain->rank(),
                                          c.domain->plan(Route::Family).neighbours);
  shipped_.clear();
  received_.clear();
  for (const std::vector<std::uint32_t>& s : plan.send) shipped_.insert(shipped_.end(), s.begin(), s.end());
  for (const std::vector<std::uint32_t>& r : plan.recv) received_.insert(received_.end(), r.begin(), r.end());
  c.domain->set_route(Route::Pairs, std::move(plan), P);
  ship_changed_.assign(P, 0.0);
  received_damage_.assign(received_.size(), 0.0);
  marks_.assign(N, 0.0);
  if (!nonlocal_.active()) return;
  // A nonlocal average reads its whole row: every member must be this rank's or a ghost (a radius
  // within the family's reach), else the run is refused on every rank alike.
  std::vector<std::uint8_t> held(N, 0);
  bool outside = false;
  for (std::size_t i = c.owned_begin(); i < c.owned_end(); ++i) {
    held[i] = 1;
    for (std::size_t q = list.offset[i]; q < list.offset[i + 1]; ++q) held[list.index[q]] = 1;
  }
  for (std::size_t i = c.owned_begin(); i < c.owned_end() && !outside; ++i)
    for (std::size_t k = 0; k < nonlocal_.average.row_size(i) && !outside; ++k) outside = !held[nonlocal_.average.row_index(i)[k]];
  if (any_rank(c, outside))
    throw std::invalid_argument("ranks > 1: a nonlocal_radius reaching past the bond family (at most the kernel support, " +
                                std::to_string(c.support_radius()) + " m) is not distributed yet");
}

template <int Dim>
void TotalLagrangian<Dim>::exchange_fracture_inputs(SolverContext<Dim>& c) {
  PhaseTimer timer(c.times.exchange);
  ParticleStore<Dim>& p = c.p;
  FieldRef fields[] = {{p.velocity.data(), Dim},       {p.deviatoric_stress.data(), ParticleStore<Dim>::kSym},
                       {p.pressure.data(), 1},         {p.plastic_strain.data(), 1},
                       {p.johnson_cook_damage.data(), 1}, {bonds_.point_indicator.data(), 1}};
  c.domain->exchange(2, fields, 6);
  for (std::size_t k = 0; k < received_.size(); ++k) received_damage_[k] = bonds_.damage[received_[k]];
}

template <int Dim>
void TotalLagrangian<Dim>::ship_pairs(SolverContext<Dim>& c, bool whole) {
  PhaseTimer timer(c.times.exchange);
  for (const std::uint32_t u : shipped_) ship_changed_[u] = bonds_.changed[u];
  FieldRef fields[] = {{bonds_.damage.data(), 1},
                       {bonds_.break_length.data(), 1},
                       {pairs_.records() + pairs_.f_slot(), 1, pairs_.record_length()},
                       {ship_changed_.data(), 1},
                       {bonds_.onset_length.data(), 1},
                       {bonds_.onset_traction.data(), 1},
                       {bonds_.softening_width.data(), 1},
                       {bonds_.work.data(), 1}};
  // A break changes damage, length, f and the flag only; the bond pass all of them (whole).
  c.domain->exchange_route(Route::Pairs, whole ? 0 : 1, fields, whole ? 8 : 4);
  for (const std::uint32_t u : received_) bonds_.changed[u] = ship_changed_[u] != 0.0 ? 1 : 0;
}

// Particle i's mark (own and ghosts') breaks every bond of it: each rank breaks the pairs it owns
// with a marked end, the length as the serial break_row has it (|x_i - x_j| is the same bits from
// either end), then ships them.
template <int Dim>
void TotalLagrangian<Dim>::break_marked_rows(SolverContext<Dim>& c, const std::vector<double>& marked) {
  ParticleStore<Dim>& p = c.p;
  const std::size_t N = p.n;
  const NeighbourList& list = pairs_.list();
  for (std::size_t i = c.owned_begin(); i < c.owned_end(); ++i)
    for (std::size_t q = pairs_.split(i); q < list.offset[i + 1]; ++q) {
      const std::size_t u = pairs_.entry_pairs()[q], j = list.index[q];
      if ((marked[i] == 0.0 && marked[j] == 0.0) || bonds_.damage[u] >= 1.0) continue;
      bonds_.damage[u] = 1.0;
      bonds_.break_length[u] = (load_vec<Dim>(p.position, N, i) - load_vec<Dim>(p.position, N, j)).norm();
      pairs_.set_factor(u, 0.0);
      bonds_.changed[u] = 1;
    }
}

// break_degenerate_families (BondLaw.h) over ranks: each round every rank flags its own rows with
// a changed bond whose family is degenerate (storing their B0, as the serial round does), the
// flags go to the ghosts, the owners break the flagged rows' pairs and ship them; rounds go on
// while any rank flagged a row.
template <int Dim>
void TotalLagrangian<Dim>::break_degenerate_on_ranks(SolverContext<Dim>& c) {
  const NeighbourList& list = pairs_.list();
  const std::vector<std::uint32_t>& pair_of = pairs_.entry_pairs();
  const std::int64_t LO = static_cast<std::int64_t>(c.owned_begin()), HI = static_cast<std::int64_t>(c.owned_end());
  for (;;) {
    bool any = false;
#pragma omp parallel for schedule(static) reduction(|| : any)
    for (std::int64_t ii = LO; ii < HI; ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      marks_[i] = 0.0;
      bool changed_row = false;
      for (std::size_t q = list.offset[i]; q < list.offset[i + 1] && !changed_row; ++q) changed_row = bonds_.changed[pair_of[q]];
      if (!changed_row) continue;
      row_changed_[i] = 1;
      if (changed_family_degenerate(c, i)) {
        marks_[i] = 1.0;
        any = true;
      }
    }
    bonds_.clear_changed();
    if (!any_rank(c, any)) return;
    {
      PhaseTimer timer(c.times.exchange);
      FieldRef marks[] = {{marks_.data(), 1}};
      c.domain->exchange(3, marks, 1);
    }
    break_marked_rows(c, marks_);
    ship_pairs(c, false);
  }
}

// The rows on this rank's copy that a received pair weakened this pass: its ghost owner's row too,
// whose unit-row flag the force pass reads where it computes that pair.
template <int Dim>
void TotalLagrangian<Dim>::mark_received_rows(std::vector<std::uint8_t>& rows) const {
  for (std::size_t k = 0; k < received_.size(); ++k)
    if (bonds_.damage[received_[k]] != received_damage_[k]) {
      rows[pair_owner_[received_[k]]] = 1;
      rows[pair_partner_[received_[k]]] = 1;
    }
}

template <int Dim>
bool TotalLagrangian<Dim>::any_rank(SolverContext<Dim>& c, bool mine) const {
  double v = mine ? 1.0 : 0.0;
  c.domain->max(&v, 1);
  return v != 0.0;
}

#define SPHIMPACT_TL_RANKS(D)                                                                        \
  template void TotalLagrangian<D>::partitioned(SolverContext<D>&);                                  \
  template void TotalLagrangian<D>::exchange_fracture_inputs(SolverContext<D>&);                     \
  template void TotalLagrangian<D>::ship_pairs(SolverContext<D>&, bool);                             \
  template void TotalLagrangian<D>::break_marked_rows(SolverContext<D>&, const std::vector<double>&); \
  template void TotalLagrangian<D>::break_degenerate_on_ranks(SolverContext<D>&);                    \
  template void TotalLagrangian<D>::mark_received_rows(std::vector<std::uint8_t>&) const;            \
  template bool TotalLagrangian<D>::any_rank(SolverContext<D>&, bool) const;
SPHIMPACT_TL_RANKS(2)
SPHIMPACT_TL_RANKS(3)
#undef SPHIMPACT_TL_RANKS

}  // namespace sphimpact

#pragma once
// The updated-Lagrangian scheme (internal to the solver; the formulas are in Simulation.h's
// header comment): its current-configuration neighbour list with the damage factor of each entry,
// the start-of-step volumes and the artificial stress's force and work. Simulation owns one and
// hands it the shared SolverContext.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sphimpact/neighbours/CellList.h"
#include "sphimpact/neighbours/PairFactors.h"
#include "sphimpact/solver/SolverContext.h"

namespace sphimpact {

template <int Dim>
class UpdatedLagrangian {
 public:
  /// Per-particle state for the current particles (after particles were added).
  void allocate(SolverContext<Dim>& c) {
    const std::size_t N = c.p.n;
    c.art_stress.assign(static_cast<std::size_t>(Dim * Dim) * N, 0.0);
    volume_.assign(N, 0.0);
    art_force_.assign(static_cast<std::size_t>(Dim) * N, 0.0);
    as_power_.assign(N, 0.0);
  }
  /// The SPH list of pairs within radius (support + skin), same body only.
  void build_list(const SolverContext<Dim>& c, double radius) {
    build_neighbour_list<Dim>(c.p.position.data(), c.p.n, radius, c.p.body.data(), GroupMode::Same, list_);
  }
  /// f_ij of every list entry from the id-keyed store (nothing to do while no list was built).
  void expand_factors(const PairFactors& factors, const std::int64_t* ids) { factors.expand(list_, ids, pair_f_); }
  /// The state carried from one step to the next moves with its particles (a re-sort).
  void permute(const SolverContext<Dim>& c, const std::vector<std::uint32_t>& order) {
    std::vector<double> tmp;
    if (!art_force_.empty()) c.p.permute_field(art_force_, Dim, order, tmp);  // the old force of the next work
    if (!volume_.empty()) c.p.permute_field(volume_, 1, order, tmp);  // stored by the opening kick before the rebuild
  }
  // Particle i's volume at the start of the step, m / rho.
  void store_volume(const SolverContext<Dim>& c, std::size_t i) { volume_[i] = c.p.mass[i] / c.p.density[i]; }
  /// Pass 1 with the material update, pass 2, and the artificial stress's work of one evaluation;
  /// returns the kernel-correction fallbacks.
  std::size_t evaluate(SolverContext<Dim>& c, double dt);

  const NeighbourList& list() const { return list_; }
  double artificial_stress_work() const { return as_work_; }

 private:
  template <class K> std::size_t rates(SolverContext<Dim>& c, const K& kernel, double dt);   // pass 1 + material update
  template <class K> void forces(SolverContext<Dim>& c, const K& kernel, double dt);  // pass 2

  NeighbourList list_;
  std::vector<double> pair_f_;     // damage factor per list entry
  std::vector<double> art_force_;  // per particle Dim: artificial-stress force, last evaluation
  std::vector<double> as_power_;   // per particle: its artificial-stress work integrand (force pass)
  std::vector<double> volume_;     // per particle: m / rho at the start of the step (both passes)
  double as_work_ = 0.0;
};

}  // namespace sphimpact

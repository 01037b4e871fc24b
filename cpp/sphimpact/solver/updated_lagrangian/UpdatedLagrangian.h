#pragma once
// The updated-Lagrangian scheme (internal to the solver; the formulas are in Simulation.h's
// header comment): its current-configuration neighbour list with the damage factor of each entry,
// the start-of-step volumes and the artificial stress's force and work. Simulation owns one and
// hands it the shared SolverContext.
#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "sphimpact/neighbours/CellList.h"
#include "sphimpact/fracture/PairFactors.h"
#include "sphimpact/solver/SolverContext.h"
#include "sphimpact/solver/SolverState.h"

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
  /// f_ij of every list entry from the id-keyed store (nothing to do while no list was built); in
  /// a fracturing run 1 - D of the entry's bond, 0 for a pair that is no bond (UpdatedLagrangianDamage.cpp).
  void expand_factors(SolverContext<Dim>& c, const PairFactors& factors);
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
  /// The carried state for a checkpoint (Checkpoint.cpp): forces of the last evaluation, work
  /// accumulators, the bonds; the list is built again by the caller.
  void save_state(SolverState& s) const;
  void load_state(const SolverContext<Dim>& c, const SolverState& s);

  // --- Failure criteria (UpdatedLagrangianDamage.cpp) ---
  /// The bonds: each fracturing body's neighbour pairs within the kernel support now (call once,
  /// with the first list), by id pair; a pair cut from outside starts with damage 1 - f.
  void start_bonds(const SolverContext<Dim>& c, const PairFactors& factors);
  bool fracturing() const { return fracturing_; }
  bool bonds_started() const { return bonds_started_; }
  /// As TotalLagrangian::damage, over the bonds in the current list; returns whether any changed.
  bool damage(SolverContext<Dim>& c, double dt);
  /// After bonds changed: the rates (B, tau B; no time passes) and the forces again with the new f.
  void reforce(SolverContext<Dim>& c);
  /// A factor set from outside on a bond: damage 1 - f on it (never decreasing).
  void merge_factor(SolverContext<Dim>& c, std::int64_t id_a, std::int64_t id_b, double f);
  /// The bond index of a pair of particles (storage indices), or npos.
  std::size_t bond_of(const SolverContext<Dim>& c, std::size_t i, std::size_t j) const;
  static constexpr std::size_t npos = ~std::size_t{0};
  const std::vector<std::int64_t>& bond_ids_a() const { return bonds_.id_a; }
  const std::vector<std::int64_t>& bond_ids_b() const { return bonds_.id_b; }
  const std::vector<double>& bond_damage() const { return bonds_.damage; }
  const std::vector<double>& bond_break_length() const { return bonds_.break_length; }
  double fracture_work() const { return fracture_work_; }
  std::size_t broken_bonds() const { return n_broken_; }

 private:
  template <class K> std::size_t rates(SolverContext<Dim>& c, const K& kernel, double dt);   // pass 1 + material update
  template <class K> void forces(SolverContext<Dim>& c, const K& kernel, double dt);  // pass 2

  void damage_outputs(SolverContext<Dim>& c);  // per particle: largest D and broken bonds
  void set_bond(std::size_t q, std::size_t b, double d);  // D of bond b (entry q of its owner) into both entries

  // The bonds of the fracturing bodies: by id pair their index; per bond its ends' ids, its length
  // at the start (m) and its state (as the total-Lagrangian PairState arrays).
  struct Bonds {
    std::unordered_map<std::uint64_t, std::uint32_t> index;
    std::vector<std::int64_t> id_a, id_b;
    std::vector<double> length, damage, onset_length, onset_traction, break_length;
  };

  NeighbourList list_;
  std::vector<double> pair_f_;     // damage factor per list entry
  Bonds bonds_;
  bool fracturing_ = false, bonds_started_ = false;
  std::vector<std::int64_t> entry_bond_;  // per list entry its bond, or -1
  std::vector<std::uint8_t> bond_changed_, degenerate_;
  std::vector<double> point_indicator_, fracture_power_;
  double fracture_work_ = 0.0;
  std::size_t n_broken_ = 0;
  std::vector<double> art_force_;  // per particle Dim: artificial-stress force, last evaluation
  std::vector<double> as_power_;   // per particle: its artificial-stress work integrand (force pass)
  std::vector<double> volume_;     // per particle: m / rho at the start of the step (both passes)
  double as_work_ = 0.0;
};

}  // namespace sphimpact

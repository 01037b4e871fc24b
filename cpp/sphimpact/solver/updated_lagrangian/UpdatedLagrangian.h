#pragma once
// The updated-Lagrangian scheme (internal to the solver), in the variationally consistent form of
// Bonet & Lok (1999):
//   velocity gradient  L_i = sum_j f_ij V_j (v_j - v_i) (x) G_ij,  G_ij = B_i grad_i W_ij,
//   B_i = [ sum_j f_ij V_j (x_j - x_i) (x) grad_i W_ij ]^-1   (identity when correction is off),
//   internal force     F_i = sum_j f_ij V_i V_j (tau_i B_i + tau_j B_j) grad_i W_ij
//                             + f_ij m_i m_j ((R_i + R_j) phi_ij^n - Pi_ij I) grad_i W_ij,
//   internal energy    m_i de_i/dt = V_i tau_i : D_i + viscous heating,
// with tau = (current / initial thickness) sigma (plane stress; 1 otherwise). Because the force is
// minus the derivative of the stress power with respect to the velocities, sum F.v + sum m de/dt = 0
// exactly: energy is conserved up to time integration, linear momentum exactly, and angular
// momentum exactly where the correction holds (the artificial stress is not central and breaks it
// at the discretisation level only). The artificial stress's work is tracked as work fed in.
// Its state: its current-configuration neighbour list with the damage factor of each entry,
// the start-of-step volumes and the artificial stress's force and work. Simulation owns one and
// hands it the shared SolverContext.
//
// The scheme interface: what Simulation asks of either scheme (this one and TotalLagrangian),
// which it holds one of, chosen once when it is made (a std::variant: one dispatch per call of a
// whole pass, none per particle or pair):
//   kName, kHasDeformationGradient, kStepVolumes (store_volume in the opening kick),
//   kReordersAtRebuild, kSweepOrder, kFusedStep (fusable / fused_advance / fused_step_count);
//   particles_added, keeps_current_list, orders_storage_now, permute, store_volume;
//   current_list, build_lists (at each rebuild), prepare (before an evaluation), evaluate, damage,
//   reforce; bonds, bond_of, bond_list, tracks_bonds, set_pair_factors; pair_count,
//   correction_fallbacks, add_energies; save_state, load_state, rebuild_saved_lists,
//   restore_after_lists (the checkpoint).
#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "sphimpact/distributed/BlockSums.h"
#include "sphimpact/neighbours/CellList.h"
#include "sphimpact/fracture/Bonds.h"
#include "sphimpact/fracture/PairFactors.h"
#include "sphimpact/solver/Energies.h"
#include "sphimpact/solver/SolverContext.h"
#include "sphimpact/solver/SolverState.h"

namespace sphimpact {

template <int Dim>
class UpdatedLagrangian {
 public:
  // --- The scheme interface (above) ---
  static constexpr const char* kName = "updated";
  static constexpr bool kHasDeformationGradient = false;
  static constexpr bool kStepVolumes = true;        // V = m / rho of the step, stored by the opening kick
  static constexpr bool kReordersAtRebuild = true;  // storage re-sorted as the particles move
  static constexpr bool kSweepOrder = false;
  static constexpr bool kFusedStep = false;
  void particles_added(SolverContext<Dim>& c) { allocate(c); }
  bool keeps_current_list(const SolverContext<Dim>&) const { return true; }  // its sums use it
  bool orders_storage_now() const { return false; }  // at each rebuild instead
  const NeighbourList* current_list() const { return &list_; }
  /// At each rebuild: the SPH list of pairs within radius (support + skin), the bonds at the
  /// first, the factors of its entries.
  void build_lists(SolverContext<Dim>& c, const PairFactors& factors, double radius) {
    build_list(c, radius);
    if (!bonds_started_) start_bonds(c, factors);
    expand_factors(c, factors);
  }
  bool prepare(SolverContext<Dim>&, const PairFactors&) { return false; }  // nothing beyond the list
  std::size_t correction_fallbacks() const { return fallbacks_; }  // of the last evaluation
  std::size_t pair_count() const { return list_.size(); }
  /// Every bond: its ends' ids and damage.
  void bond_list(const SolverContext<Dim>&, std::vector<std::int64_t>& id_a, std::vector<std::int64_t>& id_b,
                 std::vector<double>& damage) const {
    id_a = bond_ends_.id_a;
    id_b = bond_ends_.id_b;
    damage = bonds_.damage;
  }
  bool tracks_bonds() const { return bonds_.fracturing(); }  // an intact run keeps no bonds
  /// Factors f[k] of the pairs (id_a[k], id_b[k]) set from outside (already in factors); returns
  /// whether the forces must be evaluated again (they are, at the next step's rates, from the
  /// list expanded once).
  bool set_pair_factors(SolverContext<Dim>& c, const PairFactors& factors, const std::int64_t* id_a,
                        const std::int64_t* id_b, const double* f, std::size_t n, bool list_valid) {
    if (!list_valid) return false;
    if (bonds_.fracturing())
      for (std::size_t k = 0; k < n; ++k) merge_factor(c, id_a[k], id_b[k], f[k]);
    expand_factors(c, factors);
    return false;
  }
  void add_energies(Energies& e) const {
    e.artificial_stress_work = as_work_;
    e.fracture_work = bonds_.fracture_work();
  }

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
  /// The step's volumes (per particle): on ranks the ghosts' travel with their positions.
  double* volumes() { return volume_.data(); }
  /// On ranks: each rank's particles of the carried state into rank 0's arrays (everyone: into
  /// every rank's), as Simulation::gather does for the particle fields.
  void gather(SolverContext<Dim>& c, bool everyone);
  /// Pass 1 with the material update, pass 2, and the artificial stress's work of one evaluation.
  void evaluate(SolverContext<Dim>& c, double dt);

  const NeighbourList& list() const { return list_; }
  double artificial_stress_work() const { return as_work_; }
  /// The carried state for a checkpoint (UpdatedLagrangianState.cpp): forces of the last
  /// evaluation, work accumulators, the bonds. The list is built again (rebuild_saved_lists, at the
  /// positions of its last build), and what that derives is replaced by the saved state after it.
  void save_state(SolverState& s) const;
  void load_state(SolverContext<Dim>& c, const SolverState& s, const PairFactors& factors);
  void rebuild_saved_lists(SolverContext<Dim>& c, const PairFactors& factors, double radius) {
    build_list(c, radius);
    expand_factors(c, factors);
  }
  void restore_after_lists(SolverContext<Dim>& c, const SolverState& s) { load_state(c, s, PairFactors{}); }

  // --- Failure criteria (UpdatedLagrangianDamage.cpp) ---
  /// The bonds: each fracturing body's neighbour pairs within the kernel support now (call once,
  /// with the first list), by id pair; a pair cut from outside starts with damage 1 - f.
  void start_bonds(const SolverContext<Dim>& c, const PairFactors& factors);
  bool fracturing() const { return bonds_.fracturing(); }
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
  const std::vector<std::int64_t>& bond_ids_a() const { return bond_ends_.id_a; }
  const std::vector<std::int64_t>& bond_ids_b() const { return bond_ends_.id_b; }
  /// The bonds (by bond index) and the damage pass's bookkeeping.
  const Bonds& bonds() const { return bonds_; }

 private:
  template <class K> std::size_t rates(SolverContext<Dim>& c, const K& kernel, double dt);   // pass 1 + material update
  template <class K> void forces(SolverContext<Dim>& c, const K& kernel, double dt);  // pass 2
  void exchange_inputs(SolverContext<Dim>& c);  // on ranks: what pass 2 reads of the ghosts, from pass 1
  static constexpr int kInputChannel = 1;       // its exchange's buffers (0: the drift's)

  void damage_outputs(SolverContext<Dim>& c);  // per particle: largest D and broken bonds
  void set_bond(std::size_t q, std::size_t b, double d);  // D of bond b (entry q of its owner) into both entries

  // Which pairs the bonds of the fracturing bodies are: by id pair their index; per bond its ends'
  // ids and its length at the start (m). Their state is in bonds_, by the same index.
  struct BondEnds {
    std::unordered_map<std::uint64_t, std::uint32_t> index;
    std::vector<std::int64_t> id_a, id_b;
    std::vector<double> length;
  };

  NeighbourList list_;
  std::vector<double> pair_f_;     // damage factor per list entry
  BondEnds bond_ends_;
  Bonds bonds_;
  bool bonds_started_ = false;
  std::vector<std::int64_t> entry_bond_;  // per list entry its bond, or -1
  std::vector<double> art_force_;  // per particle Dim: artificial-stress force, last evaluation
  std::vector<double> as_power_;   // per particle: its artificial-stress work integrand (force pass)
  std::vector<double> volume_;     // per particle: m / rho at the start of the step (both passes)
  double as_work_ = 0.0;
  distributed::BlockReduction as_sum_;  // the artificial stress's power summed over blocks
  std::size_t fallbacks_ = 0;
};

}  // namespace sphimpact

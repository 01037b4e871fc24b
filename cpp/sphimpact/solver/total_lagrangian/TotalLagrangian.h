#pragma once
// The total-Lagrangian scheme (internal to the solver; the formulas are in TotalLagrangian.cpp):
// its reference-pair store, the per-particle reference volumes, the hourglass bookkeeping and the
// force pass's pair buffers. Simulation owns one and hands it the shared SolverContext.
//
// Where things are:
//   TotalLagrangian.cpp  set-up (reference records, B0), evaluation, hourglass work
//   TotalLagrangianDamage.cpp         pair damage of failure criteria, once per step
//   QuadraticWeights.cpp gradient_order 2's weights omega
//   TLGradient.h         per particle F, Fdot and L (the rates pass's gather)
//   PairForce.h          the pair physics (stress, viscosity, hourglass) and each particle's gather
//   TLForcePass.cpp      the force pass's loop policies: two sweeps, blocked with rings or a buffer
//   TLFusedStep.cpp      the whole step as one wavefront (Wavefront.h)
#include <Eigen/Dense>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sphimpact/distributed/BlockSums.h"
#include "sphimpact/distributed/Partition.h"
#include "sphimpact/fracture/Bonds.h"
#include "sphimpact/fracture/NonlocalFailure.h"
#include "sphimpact/fracture/PairFactors.h"
#include "sphimpact/solver/Energies.h"
#include "sphimpact/solver/Integrator.h"
#include "sphimpact/solver/total_lagrangian/PairStore.h"
#include "sphimpact/solver/SolverContext.h"
#include "sphimpact/solver/SolverState.h"

namespace sphimpact {
struct FieldRef;  // distributed/Domain.h
}

namespace sphimpact {

// The scheme interface (what Simulation asks of either scheme) is listed in
// updated_lagrangian/UpdatedLagrangian.h; this class gives the same members.
template <int Dim>
class TotalLagrangian {
 public:
  // --- The scheme interface ---
  static constexpr const char* kName = "total";
  static constexpr bool kHasDeformationGradient = true;  // F per particle (principal_strain needs it)
  static constexpr bool kStepVolumes = false;            // sums over reference volumes: none to store per step
  static constexpr bool kReordersAtRebuild = false;      // storage order fixed once, before set-up
  static constexpr bool kSweepOrder = true;              // a long body takes the sweep order
  static constexpr bool kFusedStep = true;               // has fused_advance
  void particles_added(SolverContext<Dim>&) { invalidate(); }
  /// The run is spread over ranks: the set-up keeps the per-pair array (no rings), which the
  /// ranks' force pass fills (distributed_sweeps).
  void set_distributed() { distributed_ = true; invalidate(); }
  /// Whether the run needs a current-configuration list: only for contact (between bodies, or a
  /// fracturing body's broken bonds); a single intact body has none.
  bool keeps_current_list(const SolverContext<Dim>& c) const { return c.bodies.size() != 1 || c.fracturing(); }
  /// Whether storage must be put in order now: once, before the reference family is built.
  bool orders_storage_now() const { return !ready_; }
  void permute(const SolverContext<Dim>&, const std::vector<std::uint32_t>&) {}
  void store_volume(const SolverContext<Dim>&, std::size_t) {}
  const NeighbourList* current_list() const { return nullptr; }  // no SPH list in the current configuration
  void build_lists(SolverContext<Dim>&, const PairFactors&, double) {}
  /// Set up before the first evaluation (or after particles were added); true if it did now.
  bool prepare(SolverContext<Dim>& c, const PairFactors& factors) {
    if (ready_) return false;
    fallbacks_ += setup(c, factors);
    return true;
  }
  std::size_t correction_fallbacks() const { return fallbacks_; }  // of the quadratic fits' set-ups
  std::size_t pair_count() const { return pairs_.entries(); }
  /// Bond number of the pair of storage indices (i, j), or npos.
  std::size_t bond_of(const SolverContext<Dim>&, std::size_t i, std::size_t j) const {
    return ready_ ? pairs_.find(i, j) : npos;
  }
  static constexpr std::size_t npos = PairStore<Dim>::npos;
  /// Every bond: its ends' ids and damage (1 - f_ij: also cuts set from outside in an intact run).
  void bond_list(const SolverContext<Dim>& c, std::vector<std::int64_t>& id_a, std::vector<std::int64_t>& id_b,
                 std::vector<double>& damage) const;
  bool tracks_bonds() const { return true; }  // the reference pairs are bonds in any run
  /// Factors set from outside (already in factors): every reference pair's f and B0 from the store
  /// in one pass; returns whether the forces must be evaluated again.
  bool set_pair_factors(SolverContext<Dim>& c, const PairFactors& factors, const std::int64_t*, const std::int64_t*,
                        const double*, std::size_t, bool) {
    if (!ready_) return false;
    set_factors(c, factors);
    return true;
  }
  void add_energies(Energies& e) const {
    e.hourglass_work = hg_work_;
    e.fracture_work = bonds_.fracture_work();
  }

  // The per-step pair output, kPairRecord doubles per pair: the force on the owner (Dim), the
  // hourglass coefficient at kHg, the viscous heat at kF.
  static constexpr int kPairRecord = Dim + 2, kHg = Dim, kF = Dim + 1;
  // Above this size of the pair output the force pass is blocked for cache reuse (about a core's L2).
  static constexpr std::size_t kPairCacheBytes = std::size_t{2} << 20;
  // Blocked, and when every gather's records lie within a window of pair numbers that fits this,
  // each thread keeps its pairs' records in its own ring (pair u in slot u mod ring_size_) instead
  // of pair_out_: a record then lives only until both its ends have gathered it, and never goes
  // to memory and back.
  static constexpr std::size_t kRingBytes = std::size_t{1} << 20;
  static constexpr std::size_t kForceBlock = 256;  // particles per block of the blocked force pass
  // Whether that many pairs' records exceed kPairCacheBytes: the force pass is then blocked, and
  // order 1 keeps the scalar reference records.
  static bool pairs_beyond_cache(std::size_t pairs) { return pairs * kPairRecord * sizeof(double) > kPairCacheBytes; }

  /// Reference list, records, B0 (and order 2's weights) of the current particles; returns the
  /// kernel-correction fallbacks of the quadratic fit.
  std::size_t setup(SolverContext<Dim>& c, const PairFactors& factors);
  bool ready() const { return ready_; }
  void invalidate() { ready_ = false; }  // particles were added: set up again before the next pass
  /// Rates (F, L, material update), forces and the hourglass work of one evaluation.
  void evaluate(SolverContext<Dim>& c, double dt);
  /// Whether the whole step may run as fused_advance: ring mode and an elastic body (a plastic
  /// body's hourglass slips need the separate passes' barrier between reads and writes).
  bool fusable(const SolverContext<Dim>& c) const {
    return c.opt.fused_step && ready_ && ring_size_ > 0 && !c.bodies.front().material.strength.plastic() && !bonds_.fracturing() &&
           !c.opt.axisymmetric() && !c.graded();  // graded: its stages keep the one h
  }
  /// One kick-drift-kick step of a single body as one wavefront (TLFusedStep.cpp).
  detail::MotionStats fused_advance(SolverContext<Dim>& c, double dt);
  /// f_ij of every reference pair from the id-keyed store. Mid-run, order 1's B0 follows (as it
  /// does damage); order 2's weights keep the factors of the set-up (they replace the gradients).
  void set_factors(SolverContext<Dim>& c, const PairFactors& factors);

  /// Failure criteria: the bonds' damage from the state at the end of a step of dt (TotalLagrangianDamage.cpp):
  /// onset, cohesive softening, f_ij = 1 - D_ij with B0 recomputed where bonds changed, and the
  /// work the softening bonds took. Nothing when no body has a criterion.
  /// Returns whether any bond changed; then reforce() must follow before the next step.
  bool damage(SolverContext<Dim>& c, double dt);
  /// After bonds changed: F and P B0 of the particles whose bonds changed and the forces again
  /// with the new f_ij, so that the next opening kick pushes with the forces whose transpose the
  /// next stress power is: without it each break would put the step's pair power out of balance.
  void reforce(SolverContext<Dim>& c);
  /// The bonds (by pair number) and the damage pass's bookkeeping.
  const Bonds& bonds() const { return bonds_; }

  const PairStore<Dim>& pairs() const { return pairs_; }
  PairStore<Dim>& pairs() { return pairs_; }
  double hourglass_work() const { return hg_work_; }
  /// The carried state for a checkpoint (TotalLagrangianState.cpp); load_state derives the family
  /// again by a setup() of the particles in their saved order, then reads the saved data over it.
  void save_state(SolverState& s) const;
  void load_state(SolverContext<Dim>& c, const SolverState& s, const PairFactors& factors);
  void rebuild_saved_lists(SolverContext<Dim>&, const PairFactors&, double) {}  // none to rebuild
  void restore_after_lists(SolverContext<Dim>&, const SolverState&) {}
  std::size_t fused_step_count() const { return n_fused_steps_; }
  /// On ranks: rank 0's copy (every rank's, with everyone) of the carried state made complete:
  /// hourglass force and power of each rank's particles, the per-pair state of the pairs each owns.
  void gather(SolverContext<Dim>& c, bool everyone);
  /// On ranks, once partitioned: the route of the pairs across cuts (distributed/TotalLagrangianRanks.cpp).
  void partitioned(SolverContext<Dim>& c);

 private:
  std::size_t quadratic_weights(SolverContext<Dim>& c);  // gradient_order 2: omega; returns the linear fallbacks
  // The force pass's pair storage: pair_out_ or rings (never on ranks: their pass takes pair_out_).
  void ring_setup(std::size_t pairs, bool distributed);
  void reserve_rings();                // ring mode: ring_size_ records per thread, once per thread count
  void rates(SolverContext<Dim>& c, double dt);
  void forces(SolverContext<Dim>& c, double dt);  // TLForcePass.cpp
  void hourglass_work(SolverContext<Dim>& c, double dt);  // hg_power_ summed into hg_work_
  void exchange_inputs(SolverContext<Dim>& c);  // on ranks: the ghosts' force-pass inputs
  void begin_inputs(SolverContext<Dim>& c);     // ... begun, ended by distributed_sweeps
  static int input_fields(SolverContext<Dim>& c, FieldRef* fields);  // what they are (at most 6)
  static constexpr int kInputChannel = 1;
  // On ranks: pairs with an end in this rank's range, then its particles' gathers (TLForcePass.cpp).
  template <class Eval> void distributed_sweeps(SolverContext<Dim>& c, const Eval& eval);
  // B0_i of particle i's family weighted by f_ij (identity when the correction is off or its
  // matrix is degenerate); det: the determinant of the uninverted matrix.
  Eigen::Matrix<double, Dim, Dim> correction_of(const SolverContext<Dim>& c, std::size_t i, double& det) const;
  // Particle i's family changed: stores its new B0 and says whether it must break its remaining
  // bonds: it keeps one, but the family no longer spans (det K at most correction_threshold^Dim) or
  // no longer carries the point's deformation (with order-1 gradients: det F from the remaining
  // bonds off det F before the change by more than a factor kFamilyJumpLimit). The rates of a
  // point whose F jumps come from that F's inverse: a stress no material reaches, in one step.
  bool changed_family_degenerate(SolverContext<Dim>& c, std::size_t i) const;
  static constexpr double kFamilyJumpLimit = 2.0;
  void build_family(const SolverContext<Dim>& c);    // the reference pairs (graded: each within its own support)
  void graded_records(const SolverContext<Dim>& c);  // a graded body's records, at each pair's mean h
  void start_damage(SolverContext<Dim>& c);  // set-up: per-pair damage state, D = 1 - f of cut pairs
  // On ranks (distributed/TotalLagrangianRanks.cpp): what a bond reads of its ghost end, from its
  // owner; each owned pair across a cut shipped to the other end's rank with its changed flag
  // (whole: its onset state and work too); the bonds of marked particles broken by each pair's
  // owner; a degenerate family's break decided by its particle's rank; the rows a received pair
  // weakened; whether any rank says true.
  void exchange_fracture_inputs(SolverContext<Dim>& c);
  void ship_pairs(SolverContext<Dim>& c, bool whole);
  void break_marked_rows(SolverContext<Dim>& c, const std::vector<double>& marked);
  void break_degenerate_on_ranks(SolverContext<Dim>& c);
  void mark_received_rows(std::vector<std::uint8_t>& rows) const;
  bool any_rank(SolverContext<Dim>& c, bool mine) const;
  void start_cut_contacts(SolverContext<Dim>& c);  // cut pairs without a break length: the length now
  // Per particle (those flagged in rows, or all): largest D and broken bonds; the broken count.
  void damage_outputs(SolverContext<Dim>& c, const std::vector<std::uint8_t>* rows = nullptr);
  // then(gradient): gradient(i) stores particle i's F and L (TLGradient.h).
  template <class Then> void with_gradient(SolverContext<Dim>& c, const Then& then) const;
  // The force pass's loop policies (TLForcePass.cpp), given the pair evaluator (PairForce.h).
  template <class Eval> void force_sweeps(SolverContext<Dim>& c, const Eval& eval);
  template <int, class, class> friend struct PairForce;

  PairStore<Dim> pairs_;
  std::vector<double> ref_volume_;  // per particle V_0 (axisymmetric: the reference area A, V_0 = R A)
  // Ring mode (kRingBytes): the ring size in records (a power of two; 0: no ring, pair_out_
  // instead), the farthest back a particle's lower neighbour lies (in index), and the rings,
  // ring_size_ records per thread.
  std::size_t ring_size_ = 0, ref_reach_ = 0;
  // On ranks: the force pass's rows that read no ghost and those that do (distributed_sweeps).
  distributed::ForceRows rows_;
  std::size_t rows_begin_ = 0, rows_end_ = 0;  // the range they are of (0, 0: none yet)
  bool inputs_pending_ = false;                 // begin_inputs was called, the force pass ends it
  std::vector<double> pair_out_, pair_ring_;
  // Per particle: the hourglass force of the last evaluation (Dim), and v . (f_hg^n + f_hg^{n+1})
  // with the half-step v, the integrand of the step's trapezoidal hourglass work, both written by
  // the force pass's gather (which reads the old force just before replacing it).
  std::vector<double> hg_force_, hg_power_;
  double hg_work_ = 0.0;
  distributed::BlockReduction hg_sum_;  // the hourglass power's sum over blocks
  bool ready_ = false, distributed_ = false;
  std::size_t n_fused_steps_ = 0, fallbacks_ = 0;
  // Failure criteria: the bonds (one per reference pair), and per particle whether a bond of its
  // row changed this step (B0 and the forces are computed again there).
  Bonds bonds_;
  std::vector<std::uint8_t> row_changed_;
  detail::NonlocalFailure<Dim> nonlocal_;  // bodies with a nonlocal_radius: their averaged state
  distributed::BlockReduction fracture_sum_;  // the cohesive power's sum over blocks
  // On ranks: each pair's ends (owner first), the pairs this rank ships and receives, their changed
  // flags as shipped, the received pairs' damage at the start of the pass, and a particle mark.
  std::vector<std::uint32_t> pair_owner_, pair_partner_, shipped_, received_;
  std::vector<double> ship_changed_, received_damage_, marks_, gathered_factors_;
};

}  // namespace sphimpact

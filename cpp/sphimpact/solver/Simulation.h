#pragma once
// Updated-Lagrangian SPH for elastic solids (Libersky & Petschek 1991; Gray, Monaghan & Swift 2001),
// in the variationally consistent form of Bonet & Lok (1999):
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
//
// Time integration (second order, one rate evaluation per step; kick-drift-kick):
//   v^{n+1/2} = v^n + dt/2 a^n;  x^{n+1} = x^n + dt (v^{n+1/2} + xsph);  rebuild neighbours if needed;
//   pass 1 at x^{n+1}, v^{n+1/2}: B, L -> rho, S, e advanced by dt (stress power trapezoidal);
//   pass 2 at x^{n+1}: forces, viscous heat -> a^{n+1};  v^{n+1} = v^{n+1/2} + dt/2 a^{n+1}.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "sphimpact/contact/PenaltyContact.h"
#include "sphimpact/materials/MaterialUpdate.h"
#include "sphimpact/neighbours/CellList.h"
#include "sphimpact/neighbours/PairFactors.h"
#include "sphimpact/neighbours/SpatialOrder.h"
#include "sphimpact/particles/ParticleStore.h"
#include "sphimpact/solver/Options.h"
#include "sphimpact/solver/PhaseTimes.h"
#include "sphimpact/solver/ThreadRange.h"

namespace sphimpact {

/// A body: a contiguous range of particles with one material. SPH sums never cross bodies
/// (separate continua; contact between bodies is its own term).
struct Body {
  std::string name;
  std::size_t begin = 0, end = 0;
  MaterialParameters material;
};

/// Global energies (J; in 2D J per metre of depth).
struct Energies {
  double kinetic = 0.0;
  double internal = 0.0;        // sum m e: stored elastic energy + all heat
  double viscous_heat = 0.0;    // part of internal from artificial viscosity
  double plastic_work = 0.0;    // part of internal dissipated by plastic flow
  double artificial_stress_work = 0.0;  // work done by the artificial-stress forces (numerical)
  double external_work = 0.0;   // work done on the system by prescribed-velocity particles
  double contact = 0.0;         // energy stored in the contact springs between bodies
  double hourglass_work = 0.0;  // work done by the total-Lagrangian hourglass forces (numerical)
  /// Conserved: kinetic + internal + contact - work fed in (prescribed particles, numerical forces).
  double total() const {
    return kinetic + internal + contact - external_work - artificial_stress_work - hourglass_work;
  }
};

/// Thrown when the run goes unstable; the message says where and when.
struct InstabilityError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

template <int Dim>
class Simulation {
 public:
  explicit Simulation(const SolverOptions& options);

  /// Add a body of n particles. positions, velocities: row-major n x Dim (velocities may be null:
  /// at rest); volumes: n values in m^Dim (null: spacing^Dim each); kinds: n ParticleKind values
  /// (null: all free). Prescribed-velocity particles keep their initial velocity. Returns its index.
  int add_body(const std::string& name, std::size_t n, const double* positions, const double* volumes,
               const double* velocities, const std::int32_t* kinds, const MaterialParameters& material);

  void step();                                      // one step, automatic or fixed dt
  void steps(std::size_t count) { for (std::size_t k = 0; k < count; ++k) step(); }
  /// Step until time() reaches t_end (the last step is shortened to land on it) or max_steps.
  std::size_t advance_to(double t_end, std::size_t max_steps);
  double stable_dt();                               // the dt the next step would take

  Energies energies() const;
  double time() const { return time_; }
  double last_dt() const { return last_dt_; }
  std::size_t step_count() const { return n_steps_; }
  std::size_t rebuild_count() const { return n_rebuilds_; }
  std::size_t reorder_count() const { return n_reorders_; }
  std::size_t fused_step_count() const { return n_fused_steps_; }  // steps run by tl_fused_advance
  std::size_t correction_fallbacks() const { return n_fallbacks_; }
  /// Pairs in the neighbour list the SPH sums use (the reference list in total-Lagrangian runs).
  std::size_t pair_count() const { return total_lagrangian() ? ref_list_.size() : list_.size(); }
  std::size_t contact_candidate_count() const { return contact_list_.size(); }
  /// Wall time per phase since the start (or the last reset_timings()).
  const PhaseTimes& timings() const { return times_; }
  void reset_timings() { times_ = PhaseTimes{}; }
  const SolverOptions& options() const { return opt_; }
  const std::vector<Body>& bodies() const { return bodies_; }
  ParticleStore<Dim>& particles() { return p_; }
  const ParticleStore<Dim>& particles() const { return p_; }
  const NeighbourList& neighbours() const { return list_; }

  /// Damage factor of the pair of particles with these ids (1 intact, 0 broken).
  void set_pair_factor(std::int64_t id_a, std::int64_t id_b, double f);
  double pair_factor(std::int64_t id_a, std::int64_t id_b) const { return factors_.get(id_a, id_b); }
  /// Rebuild the neighbour list now (normally done when particles moved more than skin / 2).
  void rebuild_neighbours();
  /// Call after particle fields were written from outside: the next step rebuilds neighbours and
  /// re-evaluates the rates before moving.
  void state_modified() { initialised_ = false; list_valid_ = false; motion_valid_ = false; }
  /// Recompute pressure, sound speed, correction and accelerations of the current state (after
  /// fields were changed from outside, e.g. an initial stress); time does not advance.
  void refresh();

 private:
  template <class K> void rates(const K& kernel, double dt);   // pass 1 + material update
  template <class K> void forces(const K& kernel, double dt);  // pass 2
  // Per-particle velocity gradient (the formulation's gather) and constitutive update in one loop
  // (MaterialPass.h); returns the number of kernel-correction fallbacks.
  template <class Gradient> std::size_t update_materials(double dt, const Gradient& gradient);
  // The same per body and per particle, run by sweep(body, point) (MaterialPass.h).
  template <class Gradient, class Sweep> std::size_t material_pass(double dt, const Gradient& gradient, const Sweep& sweep);
  // Total-Lagrangian variant (TotalLagrangian.cpp): reference neighbours and corrected gradients
  // once, then per step F, L = Fdot F^-1, the material update, P = J tau F^-T, and the forces.
  void tl_setup();
  void tl_ring_setup(std::size_t pairs);
  void tl_evaluate(double dt);
  void tl_hourglass_work(double dt);  // hg_power_ summed into hg_work_
  void tl_rates(double dt);
  template <class Then> void tl_with_gradient(const Then& then);  // then(gradient): tl_rates' gather of F
  template <class K> void tl_forces(const K& kernel, double dt);
  template <class K, class Then> void tl_with_pair_stages(const K& kernel, double dt, const Then& then);
  template <class Owner, class Lower, class Gather>
  void tl_force_sweeps(const Owner& owner_pairs, const Lower& lower_pairs, const Gather& gather_pairs);
  void tl_reserve_rings();  // ring mode: ring_size_ records per thread, once per thread count
  void tl_pair_factors();  // f_ij of every reference pair from factors_
  void tl_lower_records();  // lower_ref_ (compact bodies blocked without rings)
  std::size_t tl_quadratic_weights();  // gradient_order 2: omega; returns the linear fallbacks
  /// grad_0 W of the reference pair (i, j) as seen from i; the owner (lower index) sees +g.
  /// Before tl_quadratic_weights overwrites them, order 2's records hold g itself.
  Eigen::Matrix<double, Dim, 1> ref_gradient(std::size_t i, std::size_t j, std::size_t u) const {
    Eigen::Matrix<double, Dim, 1> g;
    const double sign = j > i ? 1.0 : -1.0;
    const double* rec = &pair_ref_[u * ref_record_];
    if (scalar_records()) {
      const std::size_t o = std::min(i, j), k = std::max(i, j);
      const Eigen::Matrix<double, Dim, 1> Xok = owner_separation(o, k);
      for (int a = 0; a < Dim; ++a) g(a) = sign * (rec[0] * Xok(a));
    } else {
      for (int a = 0; a < Dim; ++a) g(a) = sign * rec[a];
    }
    return g;
  }
  /// X_o - X_k of a reference pair, owner o first: the vector grad_0 W_ok = s X_ok is rebuilt from.
  Eigen::Matrix<double, Dim, 1> owner_separation(std::size_t o, std::size_t k) const {
    Eigen::Matrix<double, Dim, 1> d;
    for (int a = 0; a < Dim; ++a) d(a) = p_.reference_position[a * p_.n + o] - p_.reference_position[a * p_.n + k];
    return d;
  }
  bool total_lagrangian() const { return opt_.formulation == Formulation::TotalLagrangian; }
  // A current-configuration list to keep up to date as particles move: the SPH list (updated-
  // Lagrangian) or the contact list (several bodies). A single total-Lagrangian body has neither.
  bool keeps_current_list() const { return !(total_lagrangian() && bodies_.size() == 1); }
  void reorder_particles();  // re-sort storage along a space-filling curve (options: reorder)
  void contact_forces();    // adds the penalty contact between bodies to force and acceleration
  PenaltyContact contact_law() const;
  void evaluate(double dt);
  void advance(double dt);  // one kick-drift-kick step of exactly dt
  double checked_dt();      // stable_dt(), stopping with a diagnosis if it collapsed
  void maybe_rebuild();
  void rebuild_if_moved(double max2);  // rebuild when the largest squared displacement reaches (skin / 2)^2
  // Squared distance particle i has moved since the list was built (the skin check's measure).
  double displacement2(std::size_t i) const {
    const std::size_t N = p_.n;
    double d2 = 0.0;
    for (int a = 0; a < Dim; ++a) {
      const double d = p_.position[a * N + i] - x_at_build_[a * N + i];
      d2 += d * d;
    }
    return d2;
  }
  // Particle i's volume at the start of the step, m / rho (updated-Lagrangian).
  void store_volume(std::size_t i) { volume_[i] = p_.mass[i] / p_.density[i]; }
  double support_radius() const {  // kernel support, m
    return with_kernel<Dim>(opt_.kernel, [](auto k) { return k.support(); }) * opt_.h();
  }
  void check_finite(const char* where) const;
  // What the time step needs from the motion: max (c + |v|), max |a|^2, max |v| / (speed_limit c),
  // and whether all of it was finite.
  struct MotionStats {
    double max_signal_speed = 0.0, max_acceleration2 = 0.0, max_speed_ratio = 0.0;
    bool finite = true;
  };
  MotionStats measure_motion() const;
  // Particle i's contribution to the MotionStats maxima (inside a max-reduction loop).
  void measure_point(std::size_t i, double limit, double& smax, double& amax, double& over, bool& finite) const {
    const std::size_t N = p_.n;
    double v2 = 0.0, a2 = 0.0;
    for (int a = 0; a < Dim; ++a) {
      v2 += p_.velocity[a * N + i] * p_.velocity[a * N + i];
      a2 += p_.acceleration[a * N + i] * p_.acceleration[a * N + i];
    }
    const double v = std::sqrt(v2), c = p_.sound_speed[i];
    finite = finite && std::isfinite(v + c) && std::isfinite(a2);
    smax = std::max(smax, c + v);
    amax = std::max(amax, a2);
    over = std::max(over, v / (limit * c));
  }
  // Half a step's kick of particle i (free: v += half a; fixed: v = 0; prescribed: v = v_prescribed).
  void kick_point(std::size_t i, double half) {
    const std::size_t N = p_.n;
    const int k = p_.kind[i];
    for (int a = 0; a < Dim; ++a) {
      double& v = p_.velocity[a * N + i];
      if (k == static_cast<int>(ParticleKind::Free)) v += half * p_.acceleration[a * N + i];
      else if (k == static_cast<int>(ParticleKind::Fixed)) v = 0.0;
      else v = p_.prescribed_velocity[a * N + i];
    }
  }
  // The opening kick and the drift x += dt (v + xsph) of particle i.
  void open_point(std::size_t i, double half, double dt) {
    const std::size_t N = p_.n;
    kick_point(i, half);
    if (p_.kind[i] == static_cast<int>(ParticleKind::Fixed)) return;
    for (int a = 0; a < Dim; ++a) p_.position[a * N + i] += dt * (p_.velocity[a * N + i] + p_.xsph_velocity[a * N + i]);
  }
  // Whether advance(dt) may run as tl_fused_advance: a single elastic total-Lagrangian body in ring
  // mode (every pair within ref_reach_ in index), nothing summed over other bodies or prescribed
  // particles, and a real step.
  // (An elastic single body also has no hourglass slips, which plastic bodies alone keep.)
  bool tl_fusable(double dt) const {
    return opt_.fused_step && !keeps_current_list() && tl_ready_ && list_valid_ && ring_size_ > 0 && !has_prescribed_ && dt > 0.0 &&
           !bodies_.front().material.strength.plastic();
  }
  // gradient_order 2 folds B0 into its weights and stores B0 = I (tl_quadratic_weights): the
  // material pass neither reads nor multiplies it, and the fused step does not prefetch it.
  bool tl_identity_correction() const { return total_lagrangian() && opt_.gradient_order == 2; }
  void tl_fused_advance(double dt);
  MotionStats motion_;
  bool motion_valid_ = false;
  bool has_prescribed_ = false;  // any prescribed-velocity particle (their power is summed each step)

  SolverOptions opt_;
  ParticleStore<Dim> p_;
  std::vector<Body> bodies_;
  NeighbourList list_;
  NeighbourList contact_list_;        // pairs of particles of different bodies within r_c + skin
  double contact_energy_ = 0.0;       // sum of the contact pair potentials, last evaluation
  std::vector<double> contact_pot_;   // per particle: its half of the contact potentials
  std::vector<double> pair_f_;        // damage factor per list entry
  PairFactors factors_;
  std::vector<double> x_at_build_;    // positions when the list was built
  std::vector<double> tau_B_;         // per particle Dim*Dim: tau_i B_i (pass 2 input)
  std::vector<double> art_stress_;    // per particle Dim*Dim: R_i (already divided by rho^2)
  std::vector<double> art_force_;    // per particle Dim: artificial-stress force, last evaluation
  std::vector<double> as_power_;     // per particle: its artificial-stress work integrand (force pass)
  std::vector<double> volume_;        // per particle: m / rho at the start of the step (both passes)
  std::vector<double> prescribed_power_;  // per particle: -F.v of prescribed particles, last evaluation
  // Total-Lagrangian reference data (fixed for the run): neighbours within the support in the
  // reference configuration; for every list entry the number u of its unordered pair; per pair
  // grad_0 W at the lower index, W_0 / |X_ij|^2 (hourglass) and f_ij; per particle V_0.
  // Per pair, each step: the force on the lower index, its hourglass coefficient, the viscous heat.
  NeighbourList ref_list_;          // rows sorted by index; entries >= ref_split_[i] are owned by i
  std::vector<std::size_t> ref_split_;
  std::vector<std::uint32_t> ref_entry_pair_;
  // Per pair, one record (one read brings all of a pair's data; on a 64 000-particle plate the
  // separate arrays made the step memory-bound):
  //   pair_ref_, ref_record_ doubles, fixed for the run: the gradient's slots, then
  //              W_0 / |X_ij|^2 at ref_hg(), f_ij at ref_f(). gradient_order 1: one slot, the
  //              scalar s = W'(|X_ij|) / |X_ij| of grad_0 W_ij = s X_ij, which the passes rebuild
  //              from the reference positions by the same product as the set-up (the same bits,
  //              Dim - 1 doubles a pair fewer to stream: 3 instead of 5 in 3D); order 2: omega of
  //              the owner's end, Dim slots (not parallel to X_ij).
  //   pair_out_: kPairRecord doubles per step: force on the owner (Dim), hourglass coefficient at
  //              kHg, viscous heat at kF
  static constexpr int kPairRecord = Dim + 2, kHg = Dim, kF = Dim + 1;
  // Reference record lengths: with the scalar s, or with Dim gradient slots. The hot loops
  // branch once per particle on the layout and index with these constants.
  static constexpr std::size_t kScalarRecord = 3, kVectorRecord = Dim + 2;
  std::size_t ref_record_ = kVectorRecord;
  bool scalar_records() const { return ref_record_ == kScalarRecord; }  // else Dim slots: grad_0 W or omega
  std::size_t ref_hg() const { return ref_record_ - 2; }
  std::size_t ref_f() const { return ref_record_ - 1; }
  // Above this size of pair_out_ the force pass is blocked for cache reuse (about a core's L2).
  static constexpr std::size_t kPairCacheBytes = std::size_t{2} << 20;
  // Whether that many pairs' records (kPairRecord doubles each) exceed it: the force pass is then
  // blocked, and order 1 keeps the scalar reference records.
  static bool pairs_beyond_cache(std::size_t pairs) { return pairs * kPairRecord * sizeof(double) > kPairCacheBytes; }
  // Blocked, and when every gather's records lie within a window of pair numbers that fits this,
  // each thread keeps its pairs' records in its own ring (pair u in slot u mod ring_size_) instead
  // of pair_out_: at 1e5 particles pair_out_ is ~30 MB, and each record then went to memory and
  // back every step (read for ownership, write-back) although it lives only until both its ends
  // have gathered it.
  static constexpr std::size_t kRingBytes = std::size_t{1} << 20;
  static constexpr std::size_t kForceBlock = 256;  // particles per block of the blocked force pass
  // Particles per claim of the stealing loops (ThreadRange.h): a few microseconds of work, so that
  // the claims' atomic additions cost nothing and the last one leaves little to wait for.
  static constexpr std::size_t kStealChunk = 16;
  detail::StealingLoop particle_loop_;  // its cursors (scratch, reset by each pass that uses it)
  detail::StealingLoop gather_loop_;    // a second loop's, for a region that runs two in turn
  // The sweep order (reorder_particles) is taken up to this reach: the data of that many particles,
  // about 1 kB each in 2D (3 kB in 3D) with their pair records, stays well within a 2 MiB L2.
  static constexpr std::size_t kSweepReach = Dim == 2 ? 1024 : 384;
  std::vector<double> pair_ref_, pair_out_, ref_volume_;
  // Per particle: 1 if every f_ij of its reference pairs is 1 (no pair broken or weakened). The
  // force pass then takes, row by row, its variant that reads no f (x 1 is exact: the same bits);
  // without the f loads, products and the f = 0 test it is 10 % faster on the plates (154 against
  // 139 ns per particle-step at H/dx 10, 197 against 180 at 100). The gather of F asks once per
  // pass (ref_all_unit_, every row unit): a per-row variant there kept g++ from inlining it.
  std::vector<std::uint8_t> ref_unit_;
  bool ref_all_unit_ = true;
  // Ring mode (kRingBytes): the ring size in records (a power of two; 0: no ring, pair_out_
  // instead), the farthest back a particle's lower neighbour lies (in index), and the rings,
  // ring_size_ records per thread.
  std::size_t ring_size_ = 0, ref_reach_ = 0;
  std::vector<double> pair_ring_;
  // gradient_order 2: the reference gradient weights omega (V_0 of the other particle included,
  // f_ij not; F_i = sum_j f (x_j - x_i) (x) omega_ij) replace grad_0 W in pair_ref_'s first Dim
  // slots for the owner's end; the other end's omega_ji is here, Dim doubles per pair.
  std::vector<double> pair_omega_back_;
  // Compact bodies blocked without rings (tl_lower_records): for the gather of F, the data of the
  // lower entries' pairs copied in row order, row i's from ref_lower_begin_[i] on: (s, f) with
  // the scalar records, (omega_ji, f) with order 2's. Empty otherwise.
  std::vector<double> lower_ref_;
  std::vector<std::size_t> ref_lower_begin_;
  // Per particle: the hourglass force of the last evaluation (Dim), and v . (f_hg^n + f_hg^{n+1})
  // with the half-step v, the integrand of the step's trapezoidal hourglass work, both written by
  // the force pass's gather (which reads the old force just before replacing it).
  std::vector<double> hg_force_, hg_power_;
  // hourglass_yield: per pair the slipped part of its hourglass strain (empty without plastic bodies)
  std::vector<double> hg_slip_;
  double hg_work_ = 0.0;
  PhaseTimes times_;
  bool tl_ready_ = false;
  bool initialised_ = false;
  bool list_valid_ = false;
  double time_ = 0.0, last_dt_ = 0.0, external_work_ = 0.0, as_work_ = 0.0;
  double first_dt_ = 0.0;
  std::size_t n_steps_ = 0, n_rebuilds_ = 0, n_fallbacks_ = 0, n_reorders_ = 0, n_fused_steps_ = 0;
};

}  // namespace sphimpact

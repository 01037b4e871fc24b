#pragma once
// The driver of a run: bodies, neighbour-list upkeep and storage order, the time step and its
// checks, kick-drift-kick integration and the energy balance, over one scheme chosen when the
// simulation is made: total-Lagrangian SPH, the default (total_lagrangian/TotalLagrangian.h), or
// updated-Lagrangian SPH (updated_lagrangian/UpdatedLagrangian.h; Libersky &
// Petschek 1991, Gray, Monaghan & Swift 2001, in the variationally consistent form of Bonet & Lok
// 1999). Either scheme's force is
// minus the derivative of its stress power with respect to the velocities, so sum F.v + sum m de/dt
// = 0 exactly: energy is conserved up to time integration, linear momentum exactly.
//
// Time integration (second order, one rate evaluation per step; kick-drift-kick):
//   v^{n+1/2} = v^n + dt/2 a^n;  x^{n+1} = x^n + dt (v^{n+1/2} + xsph);  rebuild neighbours if needed;
//   the scheme's rates at x^{n+1}, v^{n+1/2} (gradient, material update: rho, S, e advanced by dt),
//   its forces at x^{n+1} -> a^{n+1};  v^{n+1} = v^{n+1/2} + dt/2 a^{n+1};  then the bonds' damage.
//
// The contact pass is contact/BodyContact.cpp, the bonds fracture/Bonds.h.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "sphimpact/neighbours/CellList.h"
#include "sphimpact/fracture/PairFactors.h"
#include "sphimpact/particles/ParticleStore.h"
#include "sphimpact/contact/BodyContact.h"
#include "sphimpact/distributed/BlockSums.h"
#include "sphimpact/distributed/Domain.h"
#include "sphimpact/solver/Integrator.h"
#include "sphimpact/solver/Energies.h"
#include "sphimpact/solver/Options.h"
#include "sphimpact/solver/PhaseTimes.h"
#include "sphimpact/solver/SolverContext.h"
#include "sphimpact/solver/SolverState.h"
#include "sphimpact/solver/total_lagrangian/TotalLagrangian.h"
#include "sphimpact/solver/updated_lagrangian/UpdatedLagrangian.h"

namespace sphimpact {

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
  /// (null: all free); spacings: n values in m (null: the options' spacing), a graded body's own
  /// spacing per particle, h_i = h_factor spacing_i, and its default volume spacing_i^Dim.
  /// Prescribed-velocity particles keep their initial velocity. Returns its index.
  int add_body(const std::string& name, std::size_t n, const double* positions, const double* volumes,
               const double* velocities, const std::int32_t* kinds, const MaterialParameters& material,
               const double* spacings = nullptr);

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
  std::size_t fused_step_count() const;  // steps run by the fused total-Lagrangian step
  std::size_t correction_fallbacks() const {
    return std::visit([](const auto& s) { return s.correction_fallbacks(); }, scheme_);
  }
  /// Pairs in the neighbour list the SPH sums use (the reference list in total-Lagrangian runs).
  std::size_t pair_count() const { return std::visit([](const auto& s) { return s.pair_count(); }, scheme_); }
  std::size_t contact_candidate_count() const { return contact_.candidates(); }
  /// A rigid plane through point (m, now) with the outward normal (Dim components each), fixed or
  /// translating at velocity (m/s, Dim components; nullptr: fixed), or with a mass (kg; 2D kg/m,
  /// axisymmetric kg/rad) a free rigid body starting at that velocity, driven by its reaction; in
  /// penalty contact (and friction) with every particle; returns its index.
  std::size_t add_rigid_plane(const double* point, const double* normal, const double* velocity = nullptr,
                              double mass = 0.0) {
    initialised_ = false;  // the next step's forces include it
    contact_.move_walls_to(time_);
    return contact_.add_plane(c_, point, normal, velocity, mass);
  }
  /// A rigid triangulated surface (3D; contact/RigidSurface.h), where given now, fixed or at a
  /// velocity, in the same contact as a plane's; returns its wall index (planes and surfaces share
  /// the numbering, in the order added).
  std::size_t add_rigid_surface(std::vector<double> vertices, std::vector<std::int64_t> faces,
                                const double* velocity = nullptr, double mass = 0.0) {
    initialised_ = false;
    contact_.move_walls_to(time_);
    return contact_.add_surface(c_, std::move(vertices), std::move(faces), velocity, mass);
  }
  /// A rigid polyline (2D; BodyContact::add_polyline): points x y m, open or closed, the particles
  /// on the right of each segment, fixed or at a velocity; returns its wall index.
  std::size_t add_rigid_polyline(const std::vector<double>& points, bool closed, const double* velocity = nullptr,
                                 double mass = 0.0) {
    initialised_ = false;
    contact_.move_walls_to(time_);
    return contact_.add_polyline(c_, points, closed, velocity, mass);
  }
  /// Wall w's velocity (m/s, Dim components) and its displacement since it was added (m).
  const double* wall_velocity(std::size_t w) const { return contact_.walls()[w].velocity; }
  const double* wall_shift(std::size_t w) const { return contact_.walls()[w].shift; }
  std::size_t rigid_wall_count() const { return contact_.walls().size(); }
  /// Force of the particles on wall w (N; 2D N/m, axisymmetric N/rad) and its time integral (N s).
  const double* wall_reaction(std::size_t w) const { return contact_.reaction(w); }
  const double* wall_impulse(std::size_t w) const { return contact_.impulse(w); }
  /// Wall time per phase since the start (or the last reset_timings()).
  const PhaseTimes& timings() const { return c_.times; }
  void reset_timings() { c_.times = PhaseTimes{}; }
  const SolverOptions& options() const { return c_.opt; }
  const std::vector<Body>& bodies() const { return c_.bodies; }
  ParticleStore<Dim>& particles() { return c_.p; }
  const ParticleStore<Dim>& particles() const { return c_.p; }
  /// The run's scheme if it is an S (UpdatedLagrangian<Dim> or TotalLagrangian<Dim>), else null:
  /// for tests and tools that look at a scheme's own data (the reference pairs of a TL run).
  template <class S>
  const S* scheme() const { return std::get_if<S>(&scheme_); }

  /// Bonds of a fracturing total-Lagrangian run: particle ids of each reference pair's ends (by
  /// pair number), the pair's damage D (0 intact, 1 broken), and how many are broken.
  void bonds(std::vector<std::int64_t>& id_a, std::vector<std::int64_t>& id_b, std::vector<double>& damage) const;
  std::size_t broken_bond_count() const { return std::visit([](const auto& s) { return s.bonds().broken(); }, scheme_); }
  /// The cohesive work each bond has taken (J; per metre of depth in 2D, per radian for a body of
  /// revolution), in the order of bonds(); empty when no body has a failure criterion.
  const std::vector<double>& bond_work() const {
    return std::visit([](const auto& s) -> const std::vector<double>& { return s.bonds().work; }, scheme_);
  }
  /// Fragment label of every particle (storage order): the components over the reference pairs
  /// with D = 1 - f_ij below 1, numbered by lowest index (bodies share no pair: never one fragment).
  std::vector<int> fragment_labels() const;

  /// Damage factor of the pair of particles with these ids (1 intact, 0 broken).
  void set_pair_factor(std::int64_t id_a, std::int64_t id_b, double f);
  /// Many at once: f[k] for the pair (id_a[k], id_b[k]); one expansion and one B0 pass for all.
  void set_pair_factors(std::size_t n, const std::int64_t* id_a, const std::int64_t* id_b, const double* f);
  double pair_factor(std::int64_t id_a, std::int64_t id_b) const { return factors_.get(id_a, id_b); }
  /// Rebuild the neighbour list now (normally done when particles moved more than skin / 2).
  void rebuild_neighbours();
  /// Call after particle fields were written from outside: the next step rebuilds neighbours and
  /// re-evaluates the rates before moving.
  void state_modified() { initialised_ = false; list_valid_ = false; motion_valid_ = false; }
  /// Recompute pressure, sound speed, correction and accelerations of the current state (after
  /// fields were changed from outside, e.g. an initial stress); time does not advance.
  void refresh();
  /// What the first step sets up (lists, bonds, the first evaluation), now if not done yet: for
  /// queries of the bonds and fragments before the first step.
  void set_up() { if (!initialised_) refresh(); }

  /// The complete state of the run (Checkpoint.cpp): every particle field in storage order, the
  /// schemes' per-pair and per-particle state, the bonds, the integrator's accumulators and counters.
  SolverState save_state() const;
  /// Continue from a saved state, bit for bit: this simulation must hold the bodies it was saved
  /// with (the same names and particle counts, as added before the first step).
  void load_state(const SolverState& s);
  /// Spread this run over the ranks of d (distributed/Domain.h): before the first step, on every
  /// rank, with the same bodies. The partition is made at the set-up; what is not distributed
  /// yet is refused in one line (check_distributable).
  void distribute(std::shared_ptr<Domain> d);
  bool distributed() const { return domain_ != nullptr; }
  int rank() const { return domain_ ? domain_->rank() : 0; }
  int ranks() const { return domain_ ? domain_->ranks() : 1; }
  /// The run over ranks (null in a serial run): its range, cuts and halo.
  const Domain* domain() const { return domain_.get(); }
  /// Rank 0's arrays (every rank's, with everyone) made complete from each rank's own particles
  /// and pairs, so that what it writes equals a serial run's, and what every rank reads of the
  /// state at an output time is the same. Collective; nothing in a serial run.
  void gather(bool everyone);
  /// gather(false) and what only a checkpoint holds besides (the positions at the last contact-list
  /// build), before rank 0 saves the state. Collective; nothing in a serial run.
  void gather_for_checkpoint();

  /// A simulation made from a saved state alone (options, bodies and materials from it).
  static std::unique_ptr<Simulation> from_state(const SolverState& s);

 private:
  using Scheme = std::variant<UpdatedLagrangian<Dim>, TotalLagrangian<Dim>>;
  static Scheme make_scheme(const SolverOptions& options);
  // f(scheme): the one dispatch on the scheme, per call of a pass (never per particle or pair).
  template <class F>
  decltype(auto) with_scheme(F&& f) { return std::visit(std::forward<F>(f), scheme_); }
  template <class F>
  decltype(auto) with_scheme(F&& f) const { return std::visit(std::forward<F>(f), scheme_); }
  static void check_layout(const SolverState& s);  // the checkpoint's format and this build's agree
  // A current-configuration list to keep up to date as particles move: the SPH list (updated-
  // Lagrangian) or the contact list (several bodies). A single total-Lagrangian body has neither.
  // A fracturing body needs one too: its broken bonds keep a compression-only contact.
  bool keeps_current_list() const { return with_scheme([&](const auto& s) { return s.keeps_current_list(c_); }); }
  void reorder_particles();  // re-sort storage along a space-filling curve (options: reorder)
  void evaluate(double dt);
  void advance(double dt);  // one kick-drift-kick step of exactly dt
  double checked_dt();      // stable_dt(), stopping with a diagnosis if it collapsed
  void maybe_rebuild();
  void rebuild_if_moved(double max2);  // rebuild when the largest squared displacement reaches (skin / 2)^2
  // Squared distance particle i has moved since the list was built (the skin check's measure).
  double displacement2(std::size_t i) const {
    const std::size_t N = c_.p.n;
    double d2 = 0.0;
    for (int a = 0; a < Dim; ++a) {
      const double d = c_.p.position[a * N + i] - x_at_build_[a * N + i];
      d2 += d * d;
    }
    return d2;
  }
  void check_finite(const char* where) const;
  void check_distributable() const;  // one line for what ranks > 1 do not take yet
  void partition_ranks(const NeighbourList& family);  // at the set-up: cuts, ghosts, the rank's range
  void exchange_motion();            // on ranks: the ghosts' x and v after the drift
  void exchange_contact();           // on ranks: the contact candidates' x and v from their owners
  void build_contact(double skin);   // the contact candidates (on ranks: its own rows, among its halo)
  void contact_route();              // on ranks: the contact ghosts, for the list just built
  // On ranks: every rank's box of its own particles of each body (rank-major, 2 Dim doubles each),
  // and the whole run's box around them in lo, hi.
  std::vector<double> rank_body_boxes(std::array<double, Dim>& lo, std::array<double, Dim>& hi) const;
  void reduce_motion(detail::MotionStats& m) const;  // on ranks: every rank's maxima (exact)
  double graded_dt() const;  // stable_dt of a graded body: each particle's own h
  // The diagnoses' words: "simulation unstable at step n, t = ... s", and a particle with its
  // index, id, body and position.
  std::string unstable_at() const;
  std::string particle(std::size_t i) const;
  // A list row longer than kNeighbourGrowth times a lattice particle's count within the list's
  // radius (m) stops the run.
  void check_neighbour_counts(const NeighbourList& list, const char* which, double radius) const;
  static constexpr double kNeighbourGrowth = 4.0;
  // Contact with the scheme's bonds (a fracturing body's self-contact), and the build's lookup.
  void apply_contact(double dt);  // and the body force; dt > 0 adds the step's friction and gravity work
  void apply_gravity(double dt);
  std::function<std::size_t(std::size_t, std::size_t)> bond_lookup() const;
  detail::MotionStats measure_motion() const;
  // The prescribed particles' power -F.v, per particle: into prescribed_power_, returning the sums
  // of the old and the new (the trapezoidal external work).
  void prescribed_power(double& power_old, double& power_new);
  // Whether advance(dt) may run as the scheme's fused step (total-Lagrangian: a single elastic body
  // in ring mode, TotalLagrangian::fusable): nothing summed over other bodies or prescribed
  // particles, a body force or rigid planes, and a real step.
  template <class S>
  bool fusable(const S& s, double dt) const {
    if constexpr (S::kFusedStep)
      return !domain_ && !s.keeps_current_list(c_) && list_valid_ && !has_prescribed_ && !c_.opt.has_gravity() &&
             contact_.walls().empty() && dt > 0.0 && s.fusable(c_);
    else
      return false;
  }

  SolverContext<Dim> c_;  // options, particles, bodies, stress inputs, timers
  std::shared_ptr<Domain> domain_;  // a run over ranks (c_.domain points to it); null otherwise
  mutable distributed::BlockReduction energy_sum_;  // energies(): the per-particle sums by blocks
  Scheme scheme_;         // the run's scheme (updated- or total-Lagrangian), fixed when it is made
  BodyContact<Dim> contact_;
  PairFactors factors_;        // f_ij by id pair: the source the schemes' per-pair copies follow
  std::vector<double> x_at_build_;        // positions when the current list was built
  std::vector<double> prescribed_power_;  // per particle: -F.v of prescribed particles, last evaluation
  detail::MotionStats motion_;
  bool motion_valid_ = false;
  bool has_prescribed_ = false;  // any prescribed-velocity particle (their power is summed each step)
  // The sweep order (reorder_particles) is taken up to this reach (in particles), so that the
  // data of that many particles with their pair records stays well within a core's L2.
  static constexpr std::size_t kSweepReach = Dim == 2 ? 1024 : 384;
  bool initialised_ = false;
  bool list_valid_ = false;
  double time_ = 0.0, last_dt_ = 0.0, external_work_ = 0.0;
  double gravity_work_ = 0.0;  // work of the body force since the start (apply_gravity)
  double first_dt_ = 0.0;
  std::size_t n_steps_ = 0, n_rebuilds_ = 0, n_reorders_ = 0;
};

}  // namespace sphimpact

// The driver of a run: bodies, neighbour-list upkeep and storage order, the time step and its
// checks, kick-drift-kick integration and the energy balance. The passes are the scheme's own
// (UpdatedLagrangian or TotalLagrangian, held in scheme_) and the contact pass's (BodyContact).
#include "sphimpact/solver/Simulation.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <type_traits>

#include "sphimpact/fracture/Fragments.h"
#include "sphimpact/geometry/Geometry.h"
#include "sphimpact/neighbours/SpatialOrder.h"
#include "sphimpact/solver/Integrator.h"
#include "sphimpact/parallel/ThreadRange.h"

namespace sphimpact {
using namespace detail;

template <int Dim>
typename Simulation<Dim>::Scheme Simulation<Dim>::make_scheme(const SolverOptions& options) {
  if (options.formulation == Formulation::TotalLagrangian) return Scheme(std::in_place_type<TotalLagrangian<Dim>>);
  return Scheme(std::in_place_type<UpdatedLagrangian<Dim>>);
}

template <int Dim>
Simulation<Dim>::Simulation(const SolverOptions& options) : scheme_(make_scheme(options)) {
  static_assert(Dim == 2 || Dim == 3, "the solver is 2D or 3D");
  c_.opt = options;
  c_.opt.validate();
  if (Dim == 3 && c_.opt.axisymmetric())
    throw std::invalid_argument("geometry axisymmetric is 2D only (the meridian plane r-z), got a 3D simulation");
  if (Dim == 2 && c_.opt.gravity_z != 0.0)
    throw std::invalid_argument("gravity_z must be 0 in a 2D simulation, got " + OptionInfo::format(c_.opt.gravity_z));
}

template <int Dim>
std::size_t Simulation<Dim>::fused_step_count() const {
  return with_scheme([](const auto& s) -> std::size_t {
    if constexpr (std::decay_t<decltype(s)>::kFusedStep) return s.fused_step_count();
    else return 0;
  });
}

template <int Dim>
int Simulation<Dim>::add_body(const std::string& name, std::size_t n, const double* positions,
                              const double* volumes, const double* velocities,
                              const std::int32_t* kinds, const MaterialParameters& material,
                              const double* spacings) {
  material.validate();
  if (spacings) {  // a graded body: each particle's own spacing and smoothing length
    if (!c_.total_lagrangian())
      throw std::invalid_argument("body '" + name + "': a per-particle spacing (graded body) needs formulation 'total'");
    if (c_.opt.gradient_order != 1)
      throw std::invalid_argument("body '" + name + "': a per-particle spacing (graded body) needs gradient_order 1, got " +
                                  std::to_string(c_.opt.gradient_order));
    for (std::size_t k = 0; k < n; ++k)
      if (!(spacings[k] > 0.0) || !std::isfinite(spacings[k]))
        throw std::invalid_argument("body '" + name + "': spacings must be finite values > 0 m");
  }
  const bool has_F = with_scheme([](const auto& s) { return std::decay_t<decltype(s)>::kHasDeformationGradient; });
  if (material.failure.kind == FailureKind::PrincipalStrain && !has_F)
    throw std::invalid_argument("body '" + name + "': failure criterion principal_strain needs formulation 'total' "
                                "(the updated-Lagrangian scheme has no deformation gradient), got 'updated'");
  if (material.failure.active() && c_.opt.gradient_order != 1)
    throw std::invalid_argument("body '" + name + "': a failure criterion needs gradient_order 1, got " +
                                std::to_string(c_.opt.gradient_order));
  const double R = material.failure.active() ? material.failure.nonlocal_radius : 0.0;
  if (R > 0.0 && !has_F)
    throw std::invalid_argument("body '" + name + "': nonlocal_radius needs formulation 'total' (its weights are "
                                "fixed on the reference configuration), got 'updated'");
  // A graded body is measured by its finest spacing, where its cracks are meant to run (where it is
  // coarser than R / 2 the average is nearly the local state).
  const double finest = spacings ? *std::min_element(spacings, spacings + n) : c_.opt.spacing;
  if (R > 0.0 && R < 2.0 * finest)
    throw std::invalid_argument("body '" + name + "': nonlocal_radius R = " + std::to_string(R) +
                                " m must be at least 2 dx = " + std::to_string(2.0 * finest) +
                                " m (dx the body's finest spacing; the average needs neighbours; R = 0 is the local model)");
  if (n == 0) throw std::invalid_argument("body '" + name + "' has no particles");
  for (std::size_t i = 0; i < n * Dim; ++i)
    if (!std::isfinite(positions[i])) throw std::invalid_argument("positions must be finite");
  // A body of revolution's rings lie off the axis: r = x > 0 (their hoop stretch is r / R).
  const bool axisymmetric = c_.axisymmetric();
  if (axisymmetric)
    for (std::size_t k = 0; k < n; ++k)
      if (!(positions[k * Dim] > 0.0))
        throw std::invalid_argument("positions: an axisymmetric body needs r = x > 0 m for every particle (body '" +
                                    name + "', particle " + std::to_string(k) + " at x = " +
                                    std::to_string(positions[k * Dim]) + " m)");
  if (volumes)
    for (std::size_t i = 0; i < n; ++i)
      if (!(volumes[i] > 0.0) || !std::isfinite(volumes[i]))
        throw std::invalid_argument(axisymmetric ? "volumes must be finite values > 0 m^3 per radian"
                                                 : "volumes must be finite values > 0 m^" + std::to_string(Dim));
  if (velocities)
    for (std::size_t i = 0; i < n * Dim; ++i)
      if (!std::isfinite(velocities[i])) throw std::invalid_argument("velocities must be finite");
  if (kinds)
    for (std::size_t i = 0; i < n; ++i)
      if (kinds[i] < 0 || kinds[i] > 2)
        throw std::invalid_argument("kinds must be 0 (free), 1 (fixed) or 2 (prescribed velocity)");

  const std::size_t old = c_.p.n;
  c_.p.append(n);
  const std::size_t N = c_.p.n;
  const int b = static_cast<int>(c_.bodies.size());
  const double vol0 = std::pow(c_.opt.spacing, Dim);
  const double c0 = material.longitudinal_speed();
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = old + k;
    for (int a = 0; a < Dim; ++a) {
      c_.p.position[a * N + i] = c_.p.reference_position[a * N + i] = positions[k * Dim + a];
      const double v = velocities ? velocities[k * Dim + a] : 0.0;
      c_.p.velocity[a * N + i] = v;
      c_.p.prescribed_velocity[a * N + i] = v;
    }
    c_.p.density[i] = material.density;
    // Axisymmetric: per radian, the default volume dx^2 r of a ring of one spacing square.
    const double r = positions[k * Dim];
    const double v0 = spacings ? std::pow(spacings[k], Dim) : vol0;  // a graded particle's own cell
    c_.p.mass[i] = material.density *
                   (volumes ? volumes[k] : with_geometry<Dim>(c_.opt.geometry, [&](auto g) { return g.volume(v0, r); }));
    c_.p.spacing[i] = spacings ? spacings[k] : 0.0;
    c_.p.thickness_ratio[i] = 1.0;
    c_.p.sound_speed[i] = c0;
    c_.p.kind[i] = kinds ? kinds[k] : 0;
    if (c_.p.kind[i] == static_cast<int>(ParticleKind::PrescribedVelocity)) has_prescribed_ = true;
    if (c_.p.kind[i] == static_cast<int>(ParticleKind::Fixed))
      for (int a = 0; a < Dim; ++a) c_.p.velocity[a * N + i] = 0.0;
    c_.p.body[i] = b;
    for (int a = 0; a < Dim; ++a) c_.p.correction[(a * Dim + a) * N + i] = 1.0;
  }
  c_.bodies.push_back(Body{name, old, N, material});
  c_.tau_B.assign(static_cast<std::size_t>(Dim * Dim) * N, 0.0);
  c_.visc_factor.assign(c_.opt.balsara() ? N : 0, 0.0);
  prescribed_power_.assign(N, 0.0);
  with_scheme([&](auto& s) { s.particles_added(c_); });  // its per-particle state, or a set-up again
  initialised_ = false;
  list_valid_ = false;
  return b;
}

template <int Dim>
void Simulation<Dim>::set_pair_factor(std::int64_t id_a, std::int64_t id_b, double f) {
  set_pair_factors(1, &id_a, &id_b, &f);
}

template <int Dim>
void Simulation<Dim>::set_pair_factors(std::size_t n, const std::int64_t* id_a, const std::int64_t* id_b,
                                       const double* f) {
  for (std::size_t k = 0; k < n; ++k)  // all checked before any is set: a bad entry changes nothing
    if (!(f[k] >= 0.0 && f[k] <= 1.0))
      throw std::invalid_argument("pair factor must lie in [0, 1], got " + std::to_string(f[k]) + " (entry " +
                                  std::to_string(k) + ")");
  for (std::size_t k = 0; k < n; ++k) factors_.set(id_a[k], id_b[k], f[k]);
  // Where the scheme's forces hold the old f, the next step's opening kick needs them again.
  if (with_scheme([&](auto& s) { return s.set_pair_factors(c_, factors_, id_a, id_b, f, n, list_valid_); }))
    initialised_ = false;
}

template <int Dim>
std::function<std::size_t(std::size_t, std::size_t)> Simulation<Dim>::bond_lookup() const {
  if (!c_.fracturing()) return {};
  return with_scheme([this](const auto& s) -> std::function<std::size_t(std::size_t, std::size_t)> {
    using S = std::decay_t<decltype(s)>;
    return [this, &s](std::size_t i, std::size_t j) {
      const std::size_t b = s.bond_of(c_, i, j);
      return b == S::npos ? BodyContact<Dim>::kNoBond : b;
    };
  });
}

template <int Dim>
void Simulation<Dim>::apply_contact(double dt) {
  if (c_.domain && keeps_current_list()) exchange_contact();  // on ranks: the candidates' x and v
  with_scheme([&](const auto& s) { contact_.apply(c_, s.bonds().damage_values(), s.bonds().break_length_values(), dt); });
  if (c_.opt.has_gravity()) apply_gravity(dt);
}

// The body force (m + added mass) g on every particle (fixed and prescribed ones too: what holds
// them also holds their weight, and that work is in external_work). Its work over the step,
// dt g . sum m v at the half-step velocity, is the drift's m g . dx: summed serially, in index order.
template <int Dim>
void Simulation<Dim>::apply_gravity(double dt) {
  const double g[3] = {c_.opt.gravity_x, c_.opt.gravity_y, c_.opt.gravity_z};
  ParticleStore<Dim>& p = c_.p;
  const std::size_t N = p.n;
  const std::int64_t NN = static_cast<std::int64_t>(N);
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < NN; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    const double inertia = p.mass[i] + p.added_mass[i];
    for (int a = 0; a < Dim; ++a) {
      p.force[a * N + i] += inertia * g[a];
      p.acceleration[a * N + i] += g[a];
    }
  }
  if (!(dt > 0.0)) return;
  double power = 0.0;
  for (std::size_t i = 0; i < N; ++i) {
    const double inertia = p.mass[i] + p.added_mass[i];
    for (int a = 0; a < Dim; ++a) power += inertia * g[a] * p.velocity[a * N + i];
  }
  gravity_work_ += dt * power;
}

template <int Dim>
void Simulation<Dim>::bonds(std::vector<std::int64_t>& id_a, std::vector<std::int64_t>& id_b,
                            std::vector<double>& damage) const {
  with_scheme([&](const auto& s) { s.bond_list(c_, id_a, id_b, damage); });
}

template <int Dim>
std::vector<int> Simulation<Dim>::fragment_labels() const {
  const std::size_t N = c_.p.n;
  if (!with_scheme([](const auto& s) { return s.tracks_bonds(); })) {  // no bonds kept: each body is one piece
    std::vector<int> label(N), of_body(c_.bodies.size(), -1);
    int next = 0;
    for (std::size_t i = 0; i < N; ++i) {
      int& l = of_body[static_cast<std::size_t>(c_.p.body[i])];
      if (l < 0) l = next++;
      label[i] = l;
    }
    return label;
  }
  std::vector<std::int64_t> a, b;
  std::vector<double> d;
  bonds(a, b, d);
  std::vector<int> row(static_cast<std::size_t>(c_.p.next_id), -1);
  for (std::size_t i = 0; i < N; ++i) row[static_cast<std::size_t>(c_.p.id[i])] = static_cast<int>(i);
  std::vector<int> pi(a.size()), pj(b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    pi[k] = row[static_cast<std::size_t>(a[k])];
    pj[k] = row[static_cast<std::size_t>(b[k])];
  }
  return sphimpact::fragment_labels(static_cast<int>(N), pi, pj, d);
}

template <int Dim>
void Simulation<Dim>::reorder_particles() {
  if (!c_.opt.reorder || c_.p.pins > 0 || c_.p.n < 2) return;
  // Total-Lagrangian: the order is fixed for the run. A long body gets the sweep order, in which
  // every neighbour of a particle lies within `reach` places in storage, so a pass finds them all
  // in cache; Morton order has seams where neighbours lie up to a quarter of the body apart. A
  // compact body (a block in 3D: any order's reach grows like its cross-section) keeps Morton.
  std::vector<std::uint32_t> order;
  if (with_scheme([](const auto& s) { return std::decay_t<decltype(s)>::kSweepOrder; })) {
    SweepOrder sweep = sweep_order<Dim>(c_.p.position.data(), c_.p.n, 0.5 * c_.opt.spacing, c_.support_radius(), c_.p.body.data());
    if (sweep.reach <= kSweepReach) order = std::move(sweep.order);
  }
  if (order.empty()) order = spatial_order<Dim>(c_.p.position.data(), c_.p.n, 0.5 * c_.opt.spacing, c_.p.body.data());
  bool identity = true;
  for (std::size_t k = 0; k < order.size() && identity; ++k) identity = order[k] == k;
  if (identity) return;
  c_.p.permute(order);
  // Solver state carried from one step to the next moves with its particles; everything else is
  // recomputed before it is read.
  with_scheme([&](auto& s) { s.permute(c_, order); });
  std::vector<double> tmp;
  c_.p.permute_field(prescribed_power_, 1, order, tmp);
  contact_.permute(c_.p, order);
  list_valid_ = false;  // the lists hold indices
  ++n_reorders_;
}

template <int Dim>
void Simulation<Dim>::rebuild_neighbours() {
  PhaseTimer timer(c_.times.neighbour_search);
  const double radius = c_.support_radius();
  // Updated-Lagrangian: re-sort as the particles move, then build the SPH list (and at the first,
  // the bonds). Total-Lagrangian: the reference list holds indices for the whole run (the order was
  // fixed once, in refresh() before its set-up), and its sums need no current-configuration list:
  // only the contact list below.
  // On ranks the re-sort moves particles from one rank's range to another's: every rank first
  // gathers the whole state, sorts it as a serial run would, lists every row, and the ranges are
  // cut again on the new list (its rows' sizes the cost, its pairs across the cuts the ghosts).
  with_scheme([&](auto& s) {
    constexpr bool kReorders = std::decay_t<decltype(s)>::kReordersAtRebuild;
    if constexpr (kReorders) {
      if (c_.domain) gather(true);
      reorder_particles();
    }
    s.build_lists(c_, factors_, radius * (1.0 + c_.opt.skin_factor));
    if (const NeighbourList* list = s.current_list()) check_neighbour_counts(*list, "SPH", radius * (1.0 + c_.opt.skin_factor));
    if constexpr (kReorders)
      if (domain_) partition_ranks(*s.current_list());
  });
  // Contact candidates: other bodies within r_c plus the same skin (rebuilt on the same trigger).
  build_contact(c_.opt.skin_factor * radius);
  check_neighbour_counts(contact_.list(), "contact",
                         std::max(c_.opt.contact_distance_factor * c_.opt.spacing, radius) + c_.opt.skin_factor * radius);
  // The displacement check of maybe_rebuild() needs the positions at the build (if it runs at all).
  if (keeps_current_list()) x_at_build_ = c_.p.position;
  list_valid_ = true;
  ++n_rebuilds_;
}

template <int Dim>
void Simulation<Dim>::maybe_rebuild() {
  if (!list_valid_) { rebuild_neighbours(); return; }
  if (!keeps_current_list()) return;
  double max2 = 0.0;
  {
    PhaseTimer timer(c_.times.neighbour_search);  // the displacement check is part of the search's cost
    // On ranks its own particles (the others' positions here may be older), then the MAX over ranks.
    const std::int64_t LO = static_cast<std::int64_t>(c_.owned_begin()), HI = static_cast<std::int64_t>(c_.owned_end());
#pragma omp parallel for schedule(static) reduction(max : max2)
    for (std::int64_t i = LO; i < HI; ++i) max2 = std::max(max2, displacement2(static_cast<std::size_t>(i)));
  }
  rebuild_if_moved(max2);
}

template <int Dim>
void Simulation<Dim>::rebuild_if_moved(double max2) {
  const double half_skin = 0.5 * c_.opt.skin_factor * c_.support_radius();
  if (c_.domain) c_.domain->max(&max2, 1);  // on ranks: every rank rebuilds at the same step
  if (!(max2 < half_skin * half_skin)) rebuild_neighbours();
}

template <int Dim>
MotionStats Simulation<Dim>::measure_motion() const {
  const std::int64_t LO = static_cast<std::int64_t>(c_.owned_begin()), HI = static_cast<std::int64_t>(c_.owned_end());
  double smax = 0.0, amax = 0.0, over = 0.0;
  bool finite = true;
  const double limit = c_.opt.speed_limit;
#pragma omp parallel for schedule(static) reduction(max : smax, amax, over) reduction(&& : finite)
  for (std::int64_t i = LO; i < HI; ++i) measure_point(c_.p, static_cast<std::size_t>(i), limit, smax, amax, over, finite);
  MotionStats m{smax, amax, over, finite};
  if (c_.domain) reduce_motion(m);
  return m;
}

template <int Dim>
void Simulation<Dim>::prescribed_power(double& power_old, double& power_new) {
  const std::size_t N = c_.p.n;
  for (std::size_t i = 0; i < N; ++i) {  // a serial scan of every particle: callers skip it when there are none
    if (c_.p.kind[i] != static_cast<int>(ParticleKind::PrescribedVelocity)) continue;
    double pw = 0.0;
    for (int a = 0; a < Dim; ++a) pw -= c_.p.force[a * N + i] * c_.p.velocity[a * N + i];
    power_old += prescribed_power_[i];
    power_new += pw;
    prescribed_power_[i] = pw;
  }
}

template <int Dim>
void Simulation<Dim>::evaluate(double dt) {
  with_scheme([&](auto& s) {
    const bool set_up_now = s.prepare(c_, factors_);
    bool partitioned_now = false;
    if constexpr (std::is_same_v<std::decay_t<decltype(s)>, TotalLagrangian<Dim>>)
      if (set_up_now && domain_) {
        partition_ranks(s.pairs().list());  // on the fixed reference family
        partitioned_now = true;
      }
    // The contact candidates were listed before the bonds existed, and on ranks before the
    // partition (every row on every rank): list them again, with the bonds, each rank its own rows.
    if (set_up_now && (s.bonds().fracturing() || (partitioned_now && keeps_current_list())))
      build_contact(c_.opt.skin_factor * c_.support_radius());
    s.evaluate(c_, dt);
  });
  apply_contact(dt);
  // Prescribed particles: power fed in by whatever keeps their velocity, -F.v (trapezoidal).
  double power_new = 0.0, power_old = 0.0;
  if (has_prescribed_) prescribed_power(power_old, power_new);
  external_work_ += 0.5 * dt * (power_old + power_new);
}

template <int Dim>
void Simulation<Dim>::refresh() {
  if (c_.p.n == 0) throw std::runtime_error("the simulation has no particles; add a body first");
  if (with_scheme([](const auto& s) { return s.orders_storage_now(); })) {
    // The reference list built next keeps its indices for the whole run: fix the order now.
    PhaseTimer timer(c_.times.neighbour_search);
    c_.refresh_spacing();  // a graded body's largest support, which the sweep order's reach is measured with
    reorder_particles();
  }
  c_.refresh_spacing();  // per-particle h of a graded body, in the order just fixed
  maybe_rebuild();
  with_scheme([&](auto& s) {
    if constexpr (std::decay_t<decltype(s)>::kStepVolumes) {
      const std::int64_t NN = static_cast<std::int64_t>(c_.p.n);
#pragma omp parallel for schedule(static)
      for (std::int64_t ii = 0; ii < NN; ++ii) s.store_volume(c_, static_cast<std::size_t>(ii));
    }
  });
  // Stored tau of the start of the next step must match the state: one dt = 0 evaluation.
  contact_.move_walls_to(time_);
  evaluate(0.0);
  motion_valid_ = false;  // new accelerations
  initialised_ = true;
}

template <int Dim>
void Simulation<Dim>::step() {
  if (!initialised_) refresh();
  PhaseTimer timer(c_.times.total);
  advance(checked_dt());
}

template <int Dim>
void Simulation<Dim>::advance(double dt) {
  contact_.advance_walls_to(time_ + dt);  // where the drift takes the particles (free walls: kick and drift)
  with_scheme([&](auto& s) {
    using S = std::decay_t<decltype(s)>;
    if constexpr (S::kFusedStep) {
      if (fusable(s, dt)) {
        motion_ = s.fused_advance(c_, dt);  // the same step as one wavefront over memory (TLFusedStep.cpp)
        return;
      }
    }
    // A rank moves its own particles only (the whole store without one).
    const std::int64_t LO = static_cast<std::int64_t>(c_.owned_begin()), HI = static_cast<std::int64_t>(c_.owned_end());
    const double half = 0.5 * dt;
    // Opening kick and drift in one loop, which on the way stores the step's volumes (updated-
    // Lagrangian: density is not changed before the material pass) and measures the skin check's
    // largest displacement: one thread-team start and one pass over memory for the three.
    const bool check = list_valid_ && s.keeps_current_list(c_);
    double max2 = 0.0;
#pragma omp parallel for schedule(static) reduction(max : max2)
    for (std::int64_t ii = LO; ii < HI; ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      open_point(c_.p, i, half, dt);
      if constexpr (S::kStepVolumes) s.store_volume(c_, i);
      if (check) max2 = std::max(max2, displacement2(i));
    }
    if (c_.domain) exchange_motion();
    if (!list_valid_) rebuild_neighbours();  // (a rebuild's re-sort carries the volumes along)
    else if (check) rebuild_if_moved(max2);
    evaluate(dt);
    // Closing kick, measuring on the way what the next time step needs (as measure_motion does).
    // Over the rank's range as it is now: an updated-Lagrangian rebuild above cuts the ranges again.
    double smax = 0.0, amax = 0.0, over = 0.0;
    bool finite = true;
    const double limit = c_.opt.speed_limit;
    const std::int64_t LO1 = static_cast<std::int64_t>(c_.owned_begin()), HI1 = static_cast<std::int64_t>(c_.owned_end());
#pragma omp parallel for schedule(static) reduction(max : smax, amax, over) reduction(&& : finite)
    for (std::int64_t ii = LO1; ii < HI1; ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      kick_point(c_.p, i, half);
      measure_point(c_.p, i, limit, smax, amax, over, finite);
    }
    motion_ = MotionStats{smax, amax, over, finite};
    if (c_.domain) reduce_motion(motion_);
  });
  motion_valid_ = true;
  // Failure criteria: damage from the state at the end of the step (nothing otherwise), then the
  // forces of the changed bonds for the next opening kick.
  if (with_scheme([&](auto& s) {
        if (!s.damage(c_, dt)) return false;
        s.reforce(c_);
        return true;
      })) {
    apply_contact(0.0);  // the forces again, no work: the step's was counted with the forces it used
    double power_old = 0.0, power_new = 0.0;  // the power of the forces the next step starts with (trapezoidal work)
    if (has_prescribed_) prescribed_power(power_old, power_new);
    motion_valid_ = false;  // new accelerations
  }
  time_ += dt;
  last_dt_ = dt;
  ++n_steps_;
}

template <int Dim>
std::size_t Simulation<Dim>::advance_to(double t_end, std::size_t max_steps) {
  if (!std::isfinite(t_end)) throw std::invalid_argument("t_end must be finite");
  if (!initialised_) refresh();
  std::size_t k = 0;
  PhaseTimer timer(c_.times.total);
  while (time_ < t_end && k < max_steps) {
    const double dt = checked_dt();
    const double remaining = t_end - time_;
    if (remaining <= dt) {
      // Land exactly on t_end (output times); a round-off sliver is not worth a step.
      if (remaining > 1e-9 * dt) { advance(remaining); ++k; }
      time_ = t_end;
      break;
    }
    advance(dt);
    ++k;
  }
  return k;
}

template <int Dim>
Energies Simulation<Dim>::energies() const {
  Energies e;
  const std::size_t N = c_.p.n;
  const ParticleStore<Dim>& p = c_.p;
  // Fixed blocks up a fixed tree (distributed/BlockSums.h): the same bits on any ranks (collective there).
  double sum[4];
  energy_sum_.sum(c_.domain, N, 4, [&](std::size_t i, double* s) {
    double v2 = 0.0;
    for (int a = 0; a < Dim; ++a) v2 += p.velocity[a * N + i] * p.velocity[a * N + i];
    s[0] += 0.5 * (p.mass[i] + p.added_mass[i]) * v2;
    s[1] += p.mass[i] * p.internal_energy[i];
    s[2] += p.mass[i] * p.viscous_heat[i];
    s[3] += p.mass[i] * p.plastic_work[i];
  }, sum);
  e.kinetic = sum[0], e.internal = sum[1];
  e.viscous_heat = sum[2], e.plastic_work = sum[3];
  with_scheme([&](const auto& s) { s.add_energies(e); });
  e.contact = contact_.energy();
  e.friction_work = contact_.friction_work();
  e.gravity_work = gravity_work_;
  e.wall_work = contact_.wall_work();
  e.wall_kinetic = contact_.wall_kinetic();
  e.external_work = external_work_;
  return e;
}

template class Simulation<2>;
template class Simulation<3>;

}  // namespace sphimpact

#include "sphimpact/solver/Simulation.h"
#include "sphimpact/solver/FieldAccess.h"
#include "sphimpact/solver/MaterialPass.h"
#include "sphimpact/solver/ThreadRange.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace sphimpact {
using namespace detail;


template <int Dim>
Simulation<Dim>::Simulation(const SolverOptions& options) : opt_(options) {
  static_assert(Dim == 2 || Dim == 3, "the solver is 2D or 3D");
  opt_.validate();
}

template <int Dim>
int Simulation<Dim>::add_body(const std::string& name, std::size_t n, const double* positions,
                              const double* volumes, const double* velocities,
                              const std::int32_t* kinds, const MaterialParameters& material) {
  material.validate();
  if (n == 0) throw std::invalid_argument("body '" + name + "' has no particles");
  for (std::size_t i = 0; i < n * Dim; ++i)
    if (!std::isfinite(positions[i])) throw std::invalid_argument("positions must be finite");
  if (volumes)
    for (std::size_t i = 0; i < n; ++i)
      if (!(volumes[i] > 0.0) || !std::isfinite(volumes[i]))
        throw std::invalid_argument("volumes must be finite values > 0 m^" + std::to_string(Dim));
  if (velocities)
    for (std::size_t i = 0; i < n * Dim; ++i)
      if (!std::isfinite(velocities[i])) throw std::invalid_argument("velocities must be finite");
  if (kinds)
    for (std::size_t i = 0; i < n; ++i)
      if (kinds[i] < 0 || kinds[i] > 2)
        throw std::invalid_argument("kinds must be 0 (free), 1 (fixed) or 2 (prescribed velocity)");

  const std::size_t old = p_.n;
  p_.append(n);
  const std::size_t N = p_.n;
  const int b = static_cast<int>(bodies_.size());
  const double vol0 = std::pow(opt_.spacing, Dim);
  const double c0 = material.longitudinal_speed();
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = old + k;
    for (int a = 0; a < Dim; ++a) {
      p_.position[a * N + i] = p_.reference_position[a * N + i] = positions[k * Dim + a];
      const double v = velocities ? velocities[k * Dim + a] : 0.0;
      p_.velocity[a * N + i] = v;
      p_.prescribed_velocity[a * N + i] = v;
    }
    p_.density[i] = material.density;
    p_.mass[i] = material.density * (volumes ? volumes[k] : vol0);
    p_.thickness_ratio[i] = 1.0;
    p_.sound_speed[i] = c0;
    p_.kind[i] = kinds ? kinds[k] : 0;
    if (p_.kind[i] == static_cast<int>(ParticleKind::PrescribedVelocity)) has_prescribed_ = true;
    if (p_.kind[i] == static_cast<int>(ParticleKind::Fixed))
      for (int a = 0; a < Dim; ++a) p_.velocity[a * N + i] = 0.0;
    p_.body[i] = b;
    for (int a = 0; a < Dim; ++a) p_.correction[(a * Dim + a) * N + i] = 1.0;
  }
  bodies_.push_back(Body{name, old, N, material});
  tau_B_.assign(static_cast<std::size_t>(Dim * Dim) * N, 0.0);
  prescribed_power_.assign(N, 0.0);
  if (!total_lagrangian()) {  // updated-Lagrangian state only: no memory for it in a TL run
    art_stress_.assign(static_cast<std::size_t>(Dim * Dim) * N, 0.0);
    volume_.assign(N, 0.0);
    art_force_.assign(static_cast<std::size_t>(Dim) * N, 0.0);
    as_power_.assign(N, 0.0);
  }
  initialised_ = false;
  list_valid_ = false;
  tl_ready_ = false;
  return b;
}

template <int Dim>
void Simulation<Dim>::set_pair_factor(std::int64_t id_a, std::int64_t id_b, double f) {
  factors_.set(id_a, id_b, f);
  if (list_valid_) factors_.expand(list_, p_.id.data(), pair_f_);
  if (tl_ready_) tl_pair_factors();
}

template <int Dim>
void Simulation<Dim>::reorder_particles() {
  if (!opt_.reorder || p_.pins > 0 || p_.n < 2) return;
  // Total-Lagrangian: the order is fixed for the run. A long body gets the sweep order, in which
  // every neighbour of a particle lies within `reach` places in storage, so a pass finds them all
  // in cache; Morton order has seams where neighbours lie up to a quarter of the body apart (on the
  // plate at H/dx = 100: reach 12 800 against 200). A compact body (a block in 3D: any order's
  // reach grows like its cross-section) keeps the Morton order.
  std::vector<std::uint32_t> order;
  if (total_lagrangian()) {
    SweepOrder sweep = sweep_order<Dim>(p_.position.data(), p_.n, 0.5 * opt_.spacing, support_radius(), p_.body.data());
    if (sweep.reach <= kSweepReach) order = std::move(sweep.order);
  }
  if (order.empty()) order = spatial_order<Dim>(p_.position.data(), p_.n, 0.5 * opt_.spacing, p_.body.data());
  bool identity = true;
  for (std::size_t k = 0; k < order.size() && identity; ++k) identity = order[k] == k;
  if (identity) return;
  p_.permute(order);
  // Solver state carried from one step to the next moves with its particles; everything else is
  // recomputed before it is read.
  std::vector<double> tmp;
  if (!art_force_.empty()) p_.permute_field(art_force_, Dim, order, tmp);  // the old force of the next work
  if (!volume_.empty()) p_.permute_field(volume_, 1, order, tmp);  // stored by the opening kick before the rebuild
  p_.permute_field(prescribed_power_, 1, order, tmp);
  list_valid_ = false;  // the lists hold indices
  ++n_reorders_;
}

template <int Dim>
void Simulation<Dim>::rebuild_neighbours() {
  PhaseTimer timer(times_.neighbour_search);
  const double radius = support_radius();
  // Updated-Lagrangian: re-sort as the particles move, then build the SPH list. Total-Lagrangian:
  // the reference list holds indices for the whole run (the order was fixed once, in refresh()
  // before tl_setup), and its sums need no current-configuration list: only the contact list below.
  if (!total_lagrangian()) {
    reorder_particles();
    build_neighbour_list<Dim>(p_.position.data(), p_.n, radius * (1.0 + opt_.skin_factor),
                              p_.body.data(), GroupMode::Same, list_);
  }
  // Contact candidates: other bodies within r_c plus the same skin (rebuilt on the same trigger).
  if (bodies_.size() > 1)
    build_neighbour_list<Dim>(p_.position.data(), p_.n, contact_law().distance + opt_.skin_factor * radius,
                              p_.body.data(), GroupMode::Different, contact_list_);
  else
    contact_list_ = NeighbourList{std::vector<std::size_t>(p_.n + 1, 0), {}};
  factors_.expand(list_, p_.id.data(), pair_f_);
  // The displacement check of maybe_rebuild() needs the positions at the build (if it runs at all).
  if (keeps_current_list()) x_at_build_ = p_.position;
  list_valid_ = true;
  ++n_rebuilds_;
}

template <int Dim>
void Simulation<Dim>::maybe_rebuild() {
  if (!list_valid_) { rebuild_neighbours(); return; }
  if (!keeps_current_list()) return;
  double max2 = 0.0;
  {
    PhaseTimer timer(times_.neighbour_search);  // the displacement check is part of the search's cost
    const std::int64_t N = static_cast<std::int64_t>(p_.n);
#pragma omp parallel for schedule(static) reduction(max : max2)
    for (std::int64_t i = 0; i < N; ++i) max2 = std::max(max2, displacement2(static_cast<std::size_t>(i)));
  }
  rebuild_if_moved(max2);
}

template <int Dim>
void Simulation<Dim>::rebuild_if_moved(double max2) {
  const double half_skin = 0.5 * opt_.skin_factor * support_radius();
  if (!(max2 < half_skin * half_skin)) rebuild_neighbours();
}

template <int Dim>
typename Simulation<Dim>::MotionStats Simulation<Dim>::measure_motion() const {
  const std::int64_t N = static_cast<std::int64_t>(p_.n);
  double smax = 0.0, amax = 0.0, over = 0.0;
  bool finite = true;
  const double limit = opt_.speed_limit;
#pragma omp parallel for schedule(static) reduction(max : smax, amax, over) reduction(&& : finite)
  for (std::int64_t i = 0; i < N; ++i) measure_point(static_cast<std::size_t>(i), limit, smax, amax, over, finite);
  return MotionStats{smax, amax, over, finite};
}

template <int Dim>
double Simulation<Dim>::stable_dt() {
  // The closing kick of a step measures the motion on the way (one loop less per step); anything
  // that changes the state since then invalidates it.
  if (!motion_valid_) motion_ = measure_motion();
  const std::int64_t N = static_cast<std::int64_t>(p_.n);
  const double smax = motion_.max_signal_speed, amax = motion_.max_acceleration2, over = motion_.max_speed_ratio;
  const bool finite = motion_.finite;
  const double limit = opt_.speed_limit;
  if (!finite) check_finite("time-step estimate");
  if (over > 1.0) {
    // A particle faster than speed_limit x its sound speed is a blow-up, not physics of this code.
    for (std::int64_t i = 0; i < N; ++i) {
      double v2 = 0.0;
      for (int a = 0; a < Dim; ++a) v2 += p_.velocity[a * N + i] * p_.velocity[a * N + i];
      if (std::sqrt(v2) > limit * p_.sound_speed[i]) {
        std::ostringstream s;
        s << "simulation unstable at step " << n_steps_ << ", t = " << time_ << " s: particle " << i
          << " (id " << p_.id[i] << ", body '" << bodies_[p_.body[i]].name << "') moves at " << std::sqrt(v2)
          << " m/s, more than speed_limit = " << limit << " times its sound speed " << p_.sound_speed[i]
          << " m/s; last dt = " << last_dt_ << " s. Try a smaller cfl or fixed_dt.";
        throw InstabilityError(s.str());
      }
    }
  }
  if (opt_.fixed_dt > 0.0) return opt_.fixed_dt;
  const double h = opt_.h();
  double dt = smax > 0.0 ? opt_.cfl * h / smax : std::numeric_limits<double>::infinity();
  if (amax > 0.0) dt = std::min(dt, 0.25 * std::sqrt(h / std::sqrt(amax)));
  return dt;
}

template <int Dim>
void Simulation<Dim>::check_finite(const char* where) const {
  const std::size_t N = p_.n;
  auto report = [&](std::size_t i, const char* field) {
    std::ostringstream s;
    s << "simulation unstable at step " << n_steps_ << ", t = " << time_ << " s (" << where
      << "): particle " << i << " (id " << p_.id[i] << ", body '" << bodies_[p_.body[i]].name
      << "') has a non-finite " << field << "; last dt = " << last_dt_
      << " s. Try a smaller cfl, more artificial viscosity, or check the set-up.";
    throw InstabilityError(s.str());
  };
  for (std::size_t i = 0; i < N; ++i) {
    for (int a = 0; a < Dim; ++a) {
      if (!std::isfinite(p_.position[a * N + i])) report(i, "position");
      if (!std::isfinite(p_.velocity[a * N + i])) report(i, "velocity");
      if (!std::isfinite(p_.acceleration[a * N + i])) report(i, "acceleration");
    }
    if (!std::isfinite(p_.density[i]) || !(p_.density[i] > 0.0)) report(i, "or non-positive density");
    if (!std::isfinite(p_.pressure[i])) report(i, "pressure");
    if (!std::isfinite(p_.sound_speed[i])) report(i, "sound speed");
  }
}

// Pass 1, fused with the material update (MaterialPass.h): per particle the kernel-correction
// matrix, velocity gradient and XSPH term, then density, deviatoric stress, thickness, stress power.
// With dt = 0 it only refreshes. The gather reads start-of-step data only (positions, velocities,
// the stored volumes), never what the update writes, so gather and update share one loop.
template <int Dim>
template <class K>
void Simulation<Dim>::rates(const K& kernel, double dt) {
  const std::size_t N = p_.n;
  const double h = opt_.h();
  const double rs2 = std::pow(K::support() * h, 2);
  const double min_det = std::pow(opt_.correction_threshold, Dim);
  PhaseTimer timer(times_.rates);
  // volume_ holds this step's volumes, V = m / rho at its start (stored by the opening kick, or by
  // refresh): pass 2 must use the very same ones, or the force is no longer the exact transpose of
  // the gradient (momentum and energy would drift).

  auto gradient = [&](std::size_t i) -> std::size_t {
    const Vec<Dim> xi = load_vec<Dim>(p_.position, N, i);
    const Vec<Dim> vi = load_vec<Dim>(p_.velocity, N, i);
    Mat<Dim> Km = Mat<Dim>::Zero(), Lraw = Mat<Dim>::Zero();
    Vec<Dim> xsph = Vec<Dim>::Zero();
    const double rhoi = p_.mass[i] / volume_[i];  // start-of-step density (the update overwrites it)
    for (std::size_t q = list_.offset[i]; q < list_.offset[i + 1]; ++q) {
      const std::size_t j = list_.index[q];
      const Vec<Dim> xji = load_vec<Dim>(p_.position, N, j) - xi;
      const double r2 = xji.squaredNorm();
      if (r2 >= rs2 || r2 == 0.0) continue;
      const double r = std::sqrt(r2);
      const double f = pair_f_[q];
      const double Vj = f * volume_[j];
      const Vec<Dim> gradW = (-kernel.dW(r, h) / r) * xji;  // grad_i W_ij
      const Vec<Dim> vji = load_vec<Dim>(p_.velocity, N, j) - vi;
      Km.noalias() += (Vj * xji) * gradW.transpose();
      Lraw.noalias() += (Vj * vji) * gradW.transpose();
      if (opt_.xsph)
        xsph += (f * p_.mass[j] / (0.5 * (rhoi + p_.mass[j] / volume_[j])) * kernel.W(r, h)) * vji;
    }
    Mat<Dim> B = Mat<Dim>::Identity();
    std::size_t fallback = 0;
    if (opt_.kernel_correction) {
      const double det = Km.determinant();
      if (std::isfinite(det) && det > min_det) B = Km.inverse();
      else fallback = 1;
    }
    store_mat<Dim>(p_.correction, N, i, B);
    store_mat<Dim>(p_.velocity_gradient, N, i, Lraw * B);
    for (int a = 0; a < Dim; ++a) p_.xsph_velocity[a * N + i] = opt_.xsph_epsilon * xsph(a);
    return fallback;
  };
  n_fallbacks_ = update_materials(dt, gradient);
}

// Pass 2: internal forces, accelerations, viscous heating and artificial-stress work.
template <int Dim>
template <class K>
void Simulation<Dim>::forces(const K& kernel, double dt) {
  const std::size_t N = p_.n;
  const double h = opt_.h();
  const double rs2 = std::pow(K::support() * h, 2);
  const double eta2 = opt_.av_eta * opt_.av_eta * h * h;
  const double alpha = opt_.av_alpha, beta = opt_.av_beta;
  const bool art = opt_.as_epsilon > 0.0;
  const double inv_wdx = 1.0 / kernel.W(opt_.spacing, h);
  const double nexp = opt_.as_exponent;
  PhaseTimer timer(times_.forces);
  // Each particle gathers its own force: shared out with stealing (ThreadRange.h).
  particle_loop_.reset(0, N, max_threads());
#pragma omp parallel
  particle_loop_.run(kStealChunk, [&](std::size_t i0, std::size_t i1) {
    for (std::size_t i = i0; i < i1; ++i) {
      const Vec<Dim> xi = load_vec<Dim>(p_.position, N, i);
      const Vec<Dim> vi = load_vec<Dim>(p_.velocity, N, i);
      const Mat<Dim> Pi = load_mat<Dim>(tau_B_, N, i);
      const Mat<Dim> Ri = load_mat<Dim>(art_stress_, N, i);
      const double Vi = volume_[i];
      const double rhoi = p_.density[i], ci = p_.sound_speed[i];
      Vec<Dim> Fstress = Vec<Dim>::Zero(), Fvisc = Vec<Dim>::Zero(), Fart = Vec<Dim>::Zero();
      double visc = 0.0;
      for (std::size_t q = list_.offset[i]; q < list_.offset[i + 1]; ++q) {
        const std::size_t j = list_.index[q];
        const Vec<Dim> xij = xi - load_vec<Dim>(p_.position, N, j);
        const double r2 = xij.squaredNorm();
        if (r2 >= rs2 || r2 == 0.0) continue;
        const double r = std::sqrt(r2);
        const double f = pair_f_[q];
        const Vec<Dim> gradW = (f * kernel.dW(r, h) / r) * xij;  // f_ij grad_i W_ij
        const double Vj = volume_[j];
        Fstress.noalias() += Vj * ((Pi + load_mat<Dim>(tau_B_, N, j)) * gradW);
        // Monaghan artificial viscosity, acting only between approaching particles.
        const Vec<Dim> vij = vi - load_vec<Dim>(p_.velocity, N, j);
        const double PI = monaghan_viscosity(vij.dot(xij), r2, h, eta2, alpha, beta, ci, p_.sound_speed[j], rhoi,
                                             p_.density[j]);
        const double mj = p_.mass[j];
        Fvisc.noalias() -= (mj * PI) * gradW;
        visc += 0.5 * mj * PI * vij.dot(gradW);
        if (art) {
          const double w = kernel.W(r, h) * inv_wdx;
          const double phi = nexp == 4.0 ? (w * w) * (w * w) : std::pow(w, nexp);  // 4: the usual n, no libm pow
          Fart.noalias() += (mj * phi) * ((Ri + load_mat<Dim>(art_stress_, N, j)) * gradW);
        }
      }
      const double mi = p_.mass[i];
      const Vec<Dim> F = Vi * Fstress + mi * (Fvisc + Fart);
      const double inertia = mi + p_.added_mass[i];  // a lumped mass rides on the particle
      // The artificial stress's work integrand v . (f_old + f_new), formed as the new force
      // replaces the old (v is still the half-step velocity: the closing kick comes after).
      double as_power = 0.0;
      for (int a = 0; a < Dim; ++a) {
        p_.force[a * N + i] = F(a);
        p_.acceleration[a * N + i] = F(a) / inertia;
        as_power += p_.velocity[a * N + i] * (art_force_[a * N + i] + mi * Fart(a));
        art_force_[a * N + i] = mi * Fart(a);
      }
      as_power_[i] = as_power;
      if (dt > 0.0) {
        p_.internal_energy[i] += dt * visc;
        p_.viscous_heat[i] += dt * visc;
      }
    }
  });
}

template <int Dim>
PenaltyContact Simulation<Dim>::contact_law() const {
  PenaltyContact c;
  c.modulus = opt_.contact_modulus;
  if (c.modulus == 0.0)
    for (const Body& b : bodies_) c.modulus = std::max(c.modulus, b.material.youngs_modulus);
  c.area = std::pow(opt_.spacing, Dim - 1);
  c.distance = opt_.contact_distance_factor * opt_.spacing;
  return c;
}

// Penalty contact between bodies, gathered per particle over its contact candidates (each pair is
// seen from both sides, so the forces are equal and opposite to round-off and thread-independent).
template <int Dim>
void Simulation<Dim>::contact_forces() {
  contact_energy_ = 0.0;
  if (contact_list_.size() == 0) return;
  PhaseTimer timer(times_.forces);
  const PenaltyContact law = contact_law();
  const std::size_t N = p_.n;
  const std::int64_t NN = static_cast<std::int64_t>(N);
  std::vector<double>& pot = contact_pot_;
  pot.assign(N, 0.0);
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < NN; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    const Vec<Dim> xi = load_vec<Dim>(p_.position, N, i);
    Vec<Dim> F = Vec<Dim>::Zero();
    double u = 0.0;
    for (std::size_t q = contact_list_.offset[i]; q < contact_list_.offset[i + 1]; ++q) {
      const std::size_t j = contact_list_.index[q];
      const Vec<Dim> xij = xi - load_vec<Dim>(p_.position, N, j);
      const double r = xij.norm();
      if (r >= law.distance || r == 0.0) continue;
      F += (law.force(r) / r) * xij;
      u += 0.5 * law.potential(r);  // half: the pair is met again from j
    }
    if (u == 0.0) continue;
    const double inertia = p_.mass[i] + p_.added_mass[i];
    for (int a = 0; a < Dim; ++a) {
      p_.force[a * N + i] += F(a);
      p_.acceleration[a * N + i] += F(a) / inertia;
    }
    pot[i] = u;
  }
  for (std::size_t i = 0; i < N; ++i) contact_energy_ += pot[i];  // serial: thread-independent sum
}

template <int Dim>
void Simulation<Dim>::evaluate(double dt) {
  if (total_lagrangian()) {
    tl_evaluate(dt);
  } else {
    with_kernel<Dim>(opt_.kernel, [&](auto k) {
      rates(k, dt);
      forces(k, dt);
    });
  }
  contact_forces();
  // Prescribed particles: power fed in by whatever keeps their velocity, -F.v (trapezoidal).
  const std::size_t N = p_.n;
  double power_new = 0.0, power_old = 0.0;
  if (has_prescribed_) {  // a serial scan of every particle: skipped when there are none
    for (std::size_t i = 0; i < N; ++i) {
      if (p_.kind[i] != static_cast<int>(ParticleKind::PrescribedVelocity)) continue;
      double pw = 0.0;
      for (int a = 0; a < Dim; ++a) pw -= p_.force[a * N + i] * p_.velocity[a * N + i];
      power_old += prescribed_power_[i];
      power_new += pw;
      prescribed_power_[i] = pw;
    }
  }
  external_work_ += 0.5 * dt * (power_old + power_new);
  // Work of the artificial stress, a numerical force that derives from no stored energy: tracked
  // apart from the internal energy, trapezoidal in the force (the kicks use a^n and a^{n+1}) with
  // the half-step velocity, 0.5 dt sum v . (f_old + f_new). The force pass forms each particle's
  // integrand; summed here in a fixed order (fixed_order_sum), so thread-independent. (The sum
  // over two Dim-component arrays and the copy of the force to an old one were a serial stretch of
  // the step.)
  if (opt_.as_epsilon > 0.0 && !total_lagrangian() && dt > 0.0)
    as_work_ += 0.5 * dt * fixed_order_sum(as_power_.data(), as_power_.size());
}

template <int Dim>
void Simulation<Dim>::refresh() {
  if (p_.n == 0) throw std::runtime_error("the simulation has no particles; add a body first");
  if (total_lagrangian() && !tl_ready_) {
    // The reference list built next keeps its indices for the whole run: fix the order now.
    PhaseTimer timer(times_.neighbour_search);
    reorder_particles();
  }
  maybe_rebuild();
  if (!total_lagrangian()) {
    const std::int64_t NN = static_cast<std::int64_t>(p_.n);
#pragma omp parallel for schedule(static)
    for (std::int64_t ii = 0; ii < NN; ++ii) store_volume(static_cast<std::size_t>(ii));
  }
  // Stored tau of the start of the next step must match the state: one dt = 0 evaluation.
  evaluate(0.0);
  motion_valid_ = false;  // new accelerations
  initialised_ = true;
}

template <int Dim>
void Simulation<Dim>::step() {
  if (!initialised_) refresh();
  PhaseTimer timer(times_.total);
  advance(checked_dt());
}

template <int Dim>
double Simulation<Dim>::checked_dt() {
  const double dt = stable_dt();
  if (!(dt > 0.0) || !std::isfinite(dt)) check_finite("time step");
  if (opt_.fixed_dt == 0.0) {
    if (first_dt_ == 0.0) first_dt_ = dt;
    if (dt < 1e-6 * first_dt_) {
      std::ostringstream s;
      s << "simulation unstable at step " << n_steps_ << ", t = " << time_ << " s: the stable time step "
        << dt << " s collapsed below 1e-6 of the first (" << first_dt_ << " s)";
      throw InstabilityError(s.str());
    }
  }
  return dt;
}

template <int Dim>
void Simulation<Dim>::advance(double dt) {
  if (tl_fusable(dt)) {
    tl_fused_advance(dt);  // the same step as one wavefront over memory (TotalLagrangian.cpp)
  } else {
    const std::int64_t NN = static_cast<std::int64_t>(p_.n);
    const double half = 0.5 * dt;
    // Opening kick and drift in one loop, which on the way stores the step's volumes (updated-
    // Lagrangian: density is not changed before the material pass) and measures the skin check's
    // largest displacement: one thread-team start and one pass over memory for the three.
    const bool volumes = !total_lagrangian();
    const bool check = list_valid_ && keeps_current_list();
    double max2 = 0.0;
#pragma omp parallel for schedule(static) reduction(max : max2)
    for (std::int64_t ii = 0; ii < NN; ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      open_point(i, half, dt);
      if (volumes) store_volume(i);
      if (check) max2 = std::max(max2, displacement2(i));
    }
    if (!list_valid_) rebuild_neighbours();  // (a rebuild's re-sort carries the volumes along)
    else if (check) rebuild_if_moved(max2);
    evaluate(dt);
    // Closing kick, measuring on the way what the next time step needs (as measure_motion does).
    double smax = 0.0, amax = 0.0, over = 0.0;
    bool finite = true;
    const double limit = opt_.speed_limit;
#pragma omp parallel for schedule(static) reduction(max : smax, amax, over) reduction(&& : finite)
    for (std::int64_t ii = 0; ii < NN; ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      kick_point(i, half);
      measure_point(i, limit, smax, amax, over, finite);
    }
    motion_ = MotionStats{smax, amax, over, finite};
  }
  motion_valid_ = true;
  time_ += dt;
  last_dt_ = dt;
  ++n_steps_;
}

template <int Dim>
std::size_t Simulation<Dim>::advance_to(double t_end, std::size_t max_steps) {
  if (!std::isfinite(t_end)) throw std::invalid_argument("t_end must be finite");
  if (!initialised_) refresh();
  std::size_t k = 0;
  PhaseTimer timer(times_.total);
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
  const std::size_t N = p_.n;
  for (std::size_t i = 0; i < N; ++i) {
    double v2 = 0.0;
    for (int a = 0; a < Dim; ++a) v2 += p_.velocity[a * N + i] * p_.velocity[a * N + i];
    e.kinetic += 0.5 * (p_.mass[i] + p_.added_mass[i]) * v2;
    e.internal += p_.mass[i] * p_.internal_energy[i];
    e.viscous_heat += p_.mass[i] * p_.viscous_heat[i];
    e.plastic_work += p_.mass[i] * p_.plastic_work[i];
  }
  e.artificial_stress_work = as_work_;
  e.contact = contact_energy_;
  e.hourglass_work = hg_work_;
  e.external_work = external_work_;
  return e;
}

template class Simulation<2>;
template class Simulation<3>;

}  // namespace sphimpact

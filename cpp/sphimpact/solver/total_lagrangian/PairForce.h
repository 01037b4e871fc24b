#pragma once
// The total-Lagrangian pair force, written once (internal to the solver): PairForce::owner_pairs
// computes the pairs a particle owns, each into a per-pair record (stress, viscosity, hourglass);
// PairForce::gather sums a particle's pair records into its force, acceleration, hourglass power
// and viscous heat. The loop policies (TLForcePass.cpp, TLFusedStep.cpp) decide which pairs and
// particles are taken when and where the records live; each pair is computed by the same
// arithmetic and each particle gathers in its fixed order whatever the policy, so the results
// are the same bits under every policy and thread count.
//
// The geometry G (Geometry.h) is a type: a planar run's pairs carry no axisymmetric branch. A body
// of revolution (Axisymmetric): ref_volume_ holds the reference area A (V0 = R A per radian) and
// tau_B_ holds R P B0, so the stress term is the planar one as written; the hourglass spring takes
// the pair's mean reference radius and the viscosity the mean current radius (masses are per
// radian), and each particle's gather adds its hoop force, -A P_hoop along r with
// P_hoop = det(F) sigma_hoop (the transpose of Fdot_hoop = v_r / R).
//
// Both stages are forced inline (SPHIMPACT_INLINE) into each policy's loops: left to g++ they
// stayed out of line, one call per particle with every constant read through the closure.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <type_traits>

#include "sphimpact/geometry/Geometry.h"
#include "sphimpact/solver/FieldAccess.h"
#include "sphimpact/solver/total_lagrangian/TotalLagrangian.h"

namespace sphimpact {

template <int Dim, class K, class G>
struct PairForce {
  using Vec = detail::Vec<Dim>;
  using Mat = detail::Mat<Dim>;
  static constexpr std::size_t kScalarRecord = PairStore<Dim>::kScalarRecord, kVectorRecord = PairStore<Dim>::kVectorRecord;
  static constexpr int kPairRecord = TotalLagrangian<Dim>::kPairRecord, kHg = TotalLagrangian<Dim>::kHg,
                       kF = TotalLagrangian<Dim>::kF;

  PairForce(SolverContext<Dim>& c, TotalLagrangian<Dim>& tl, const K& kernel_, G, double dt_)
      : p(c.p), tau_B_(c.tau_B), bodies_(c.bodies), pairs(tl.pairs_), list(tl.pairs_.list()),
        split(tl.pairs_.splits()), pair_of(tl.pairs_.entry_pairs()), records(tl.pairs_.records()),
        omega_back(tl.pairs_.omega_back().data()), unit_rows(tl.pairs_.unit_rows()), ref_volume_(tl.ref_volume_),
        hg_force_(tl.hg_force_), hg_power_(tl.hg_power_), kernel(kernel_), N(c.p.n), h(c.opt.h()),
        rs2(std::pow(K::support() * h, 2)), eta2(c.opt.av_eta * c.opt.av_eta * h * h), alpha(c.opt.av_alpha),
        beta(c.opt.av_beta), hg(c.opt.hourglass_alpha), quadratic(c.opt.gradient_order == 2),
        slip(tl.pairs_.state(PairState::HourglassSlip)), visc_factor(c.visc_factor.empty() ? nullptr : c.visc_factor.data()),
        h_of(c.graded() ? c.h_of.data() : nullptr), eta_sq(c.opt.av_eta * c.opt.av_eta), dt(dt_) {}

  // 1. Each pair once, by its owner i < j, for the owner's entries [q0, q1): the force on i (j gets
  //    minus it), the hourglass part's coefficient c (force c x_ij on i) and the viscous heating
  //    per unit of the other's mass, into the pair's record out_base[(u & mask) kPairRecord ...]
  //    (the whole per-pair array with mask ~0, or a thread's ring). A pair met twice (ring mode:
  //    the pairs across a thread boundary, by each side) is computed by the same arithmetic both
  //    times; only the owner's side (store_slip) writes its hourglass slip, which both read
  //    before either writes (the policy's barrier).
  //    S: the reference record length; kUnit: every f_ij of row i is 1 (none read, none multiplied);
  //    kGraded: the viscosity takes the pair's mean smoothing length (a uniform run reads no h_i).
  template <std::size_t S, bool kUnit, bool kGraded>
  SPHIMPACT_INLINE void owner_pairs_of(std::size_t i, std::size_t q0, std::size_t q1, double* out_base,
                                       std::size_t mask, bool store_slip) const {
    if (q0 == q1) return;
    const Vec xi = detail::load_vec<Dim>(p.position, N, i), vi = detail::load_vec<Dim>(p.velocity, N, i);
    const Vec Xi = detail::load_vec<Dim>(p.reference_position, N, i);
    const Mat PBi = detail::load_mat<Dim>(tau_B_, N, i);
    const Mat Fi = detail::load_mat<Dim>(p.deformation_gradient, N, i);
    const double V0i = ref_volume_[i], mi = p.mass[i], rhoi = p.density[i], ci = p.sound_speed[i];
    const double Ei = bodies_[p.body[i]].material.youngs_modulus;
    const double hg_scale = 0.5 * hg * V0i * Ei;
    // Only the yielding springs need these: no extra load or division per particle otherwise.
    const double flow_i = slip ? p.flow_stress[i] : 0.0, inv_E = slip ? 1.0 / Ei : 0.0;
    for (std::size_t q = q0; q < q1; ++q) {
      const std::size_t j = list.index[q];
      const std::size_t u = pair_of[q];
      const double* rec = &records[u * S];
      const double f = kUnit ? 1.0 : rec[S - 1];
      const Vec xij = xi - detail::load_vec<Dim>(p.position, N, j);
      const double r2 = xij.squaredNorm();
      Vec force = Vec::Zero();
      double c_hg = 0.0, heat = 0.0;
      if (f != 0.0 && r2 != 0.0) {
        const double V0j = ref_volume_[j];
        const Vec Xij = Xi - detail::load_vec<Dim>(p.reference_position, N, j);
        if (S == kVectorRecord && quadratic) {  // f (V0_i P_i omega_ij - V0_j P_j omega_ji); tau_B_ holds P (B = I)
          const double* back = &omega_back[u * Dim];
          Vec wi, wj;
          for (int a = 0; a < Dim; ++a) { wi(a) = f * rec[a]; wj(a) = f * back[a]; }
          force.noalias() = V0i * (PBi * wi) - V0j * (detail::load_mat<Dim>(tau_B_, N, j) * wj);
        } else {  // grad_0 W_ij stored, or rebuilt as s X_ij by the set-up's product
          Vec g;
          if constexpr (S == kScalarRecord)
            for (int a = 0; a < Dim; ++a) g(a) = f * (rec[0] * Xij(a));
          else
            for (int a = 0; a < Dim; ++a) g(a) = f * rec[a];
          force.noalias() = (V0i * V0j) * ((PBi + detail::load_mat<Dim>(tau_B_, N, j)) * g);
        }
        const double r = std::sqrt(r2), inv_r = 1.0 / r;  // the pair's one division for r
        // Hourglass: deviation of the pair from the mean affine map of its two ends,
        // delta / r = eps . x_ij / r^2.
        if (hg > 0.0) {
          const Vec eps = (Fi + detail::load_mat<Dim>(p.deformation_gradient, N, j)) * Xij - 2.0 * xij;
          double d = eps.dot(xij);  // d / r^2 = the pair's hourglass strain e, about 2 delta / r
          if (slip) {
            // Elastic-plastic pair spring: |e - s| stays within twice the yield strain of the mean
            // flow stress (0 in elastic bodies: no cap); the excess slips into s, the pair's state.
            const double e_y = (flow_i + p.flow_stress[j]) * inv_E;
            if (e_y > 0.0) {
              const double e = d * (inv_r * inv_r);
              double s = slip[u];
              if (e - s > e_y) {
                s = e - e_y;
                if (store_slip) slip[u] = s;
              } else if (e - s < -e_y) {
                s = e + e_y;
                if (store_slip) slip[u] = s;
              }
              if (s != 0.0) d = (e - s) * r2;
            }
          }
          c_hg = hg_scale * f * V0j * rec[S - 2] * d * (inv_r * inv_r);
          c_hg *= G::pair_radius(Xi(0), p.reference_position[j]);
        }
        // Monaghan viscosity on the current geometry, between approaching particles in the support
        // (evaluated for every pair: Pi = 0 for receding ones, cheaper than a branch on it).
        double c_visc = 0.0;
        double h_ij = h, rs2_ij = rs2, eta2_ij = eta2;
        if constexpr (kGraded) {
          h_ij = 0.5 * (h_of[i] + h_of[j]);  // symmetric, so the viscous pair force stays antisymmetric
          rs2_ij = (K::support() * h_ij) * (K::support() * h_ij);
          eta2_ij = eta_sq * h_ij * h_ij;
        }
        if (r2 < rs2_ij) {
          const Vec vij = vi - detail::load_vec<Dim>(p.velocity, N, j);
          double PI = detail::monaghan_viscosity(vij.dot(xij), r2, h_ij, eta2_ij, alpha, beta, ci, p.sound_speed[j],
                                                 rhoi, p.density[j]);
          if (visc_factor) PI *= 0.5 * (visc_factor[i] + visc_factor[j]);  // Balsara: symmetric, so still antisymmetric
          double gw = f * kernel.dW(r, h_ij) * inv_r;  // f grad W = gw x_ij
          gw /= G::pair_radius(xi(0), p.position[j]);
          c_visc = -mi * p.mass[j] * PI * gw;
          heat = 0.5 * PI * gw * vij.dot(xij);
        }
        force.noalias() += (c_hg + c_visc) * xij;
      }
      double* out = &out_base[(u & mask) * kPairRecord];
      for (int a = 0; a < Dim; ++a) out[a] = force(a);
      out[kHg] = c_hg;
      out[kF] = heat;
    }
  }
  void owner_pairs(std::size_t i, std::size_t q0, std::size_t q1, double* out_base, std::size_t mask,
                   bool store_slip) const {
    const bool unit = unit_rows[i];
    if (h_of)
      owner_pairs_graded(i, q0, q1, out_base, mask, store_slip, unit);
    else if (pairs.record_length() == kScalarRecord && unit)
      owner_pairs_of<kScalarRecord, true, false>(i, q0, q1, out_base, mask, store_slip);
    else if (pairs.record_length() == kScalarRecord)
      owner_pairs_of<kScalarRecord, false, false>(i, q0, q1, out_base, mask, store_slip);
    else if (unit)
      owner_pairs_of<kVectorRecord, true, false>(i, q0, q1, out_base, mask, store_slip);
    else
      owner_pairs_of<kVectorRecord, false, false>(i, q0, q1, out_base, mask, store_slip);
  }
  // A graded body's variants, apart so that the uniform ones above stay as they were inlined.
  void owner_pairs_graded(std::size_t i, std::size_t q0, std::size_t q1, double* out_base, std::size_t mask,
                          bool store_slip, bool unit) const {
    if (pairs.record_length() == kScalarRecord && unit)
      owner_pairs_of<kScalarRecord, true, true>(i, q0, q1, out_base, mask, store_slip);
    else if (pairs.record_length() == kScalarRecord)
      owner_pairs_of<kScalarRecord, false, true>(i, q0, q1, out_base, mask, store_slip);
    else if (unit)
      owner_pairs_of<kVectorRecord, true, true>(i, q0, q1, out_base, mask, store_slip);
    else
      owner_pairs_of<kVectorRecord, false, true>(i, q0, q1, out_base, mask, store_slip);
  }
  // The pairs of all of i's owned entries.
  void owner_pairs(std::size_t i, double* out_base, std::size_t mask, bool store_slip) const {
    owner_pairs(i, split[i], list.offset[i + 1], out_base, mask, store_slip);
  }

  // The pairs owned below a whose other end is in [a, b): owners within reach of a, their entries
  // j in [a, b) a contiguous stretch of the ascending owned part of the row (ring mode's up-front
  // pairs; no slip stored).
  void lower_pairs(std::size_t a, std::size_t b, std::size_t reach, double* ring, std::size_t mask) const {
    const auto first = list.index.begin();
    for (std::size_t i = a > reach ? a - reach : 0; i < a; ++i) {
      const auto row0 = first + static_cast<std::ptrdiff_t>(split[i]);
      const auto row1 = first + static_cast<std::ptrdiff_t>(list.offset[i + 1]);
      const auto lo = std::lower_bound(row0, row1, static_cast<std::uint32_t>(a));
      const auto hi = std::lower_bound(lo, row1, static_cast<std::uint32_t>(b));
      if (lo != hi) owner_pairs(i, static_cast<std::size_t>(lo - first), static_cast<std::size_t>(hi - first), ring, mask, false);
    }
  }

  // 2. Particle i gathers its pairs in its own neighbour order.
  SPHIMPACT_INLINE void gather(std::size_t i, const double* out_base, std::size_t mask) const {
    const Vec xi = detail::load_vec<Dim>(p.position, N, i);
    Vec F = Vec::Zero(), Fh = Vec::Zero();
    double visc = 0.0;
    auto sum = [&](std::size_t q0, std::size_t q1, double sign) {
      for (std::size_t q = q0; q < q1; ++q) {
        const std::size_t j = list.index[q];
        const std::size_t u = pair_of[q];
        const double* out = &out_base[(u & mask) * kPairRecord];
        for (int a = 0; a < Dim; ++a) F(a) += sign * out[a];
        Fh.noalias() += out[kHg] * (xi - detail::load_vec<Dim>(p.position, N, j));
        visc += p.mass[j] * out[kF];
      }
    };
    sum(list.offset[i], split[i], -1.0);  // pairs owned by lower neighbours: minus their force
    sum(split[i], list.offset[i + 1], 1.0);
    G::hoop_force(F, p, i, ref_volume_[i]);
    const double inertia = p.mass[i] + p.added_mass[i];
    double hg_power = 0.0;  // v is still the half-step velocity: the closing kick comes after
    for (int a = 0; a < Dim; ++a) {
      p.force[a * N + i] = F(a);
      p.acceleration[a * N + i] = F(a) / inertia;
      hg_power += p.velocity[a * N + i] * (hg_force_[a * N + i] + Fh(a));
      hg_force_[a * N + i] = Fh(a);
    }
    hg_power_[i] = hg_power;
    if (dt > 0.0) {
      p.internal_energy[i] += dt * visc;
      p.viscous_heat[i] += dt * visc;
    }
  }

  ParticleStore<Dim>& p;
  const std::vector<double>& tau_B_;
  const std::vector<Body>& bodies_;
  const PairStore<Dim>& pairs;
  const NeighbourList& list;
  const std::vector<std::size_t>& split;
  const std::vector<std::uint32_t>& pair_of;
  const double* const records;
  const double* const omega_back;
  const std::vector<std::uint8_t>& unit_rows;
  const std::vector<double>& ref_volume_;
  std::vector<double>& hg_force_;
  std::vector<double>& hg_power_;
  const K& kernel;
  const std::size_t N;
  const double h, rs2, eta2, alpha, beta, hg;
  const bool quadratic;
  double* const slip;  // hourglass_yield, plastic bodies; nullptr otherwise
  const double* const visc_factor;  // viscosity_switch balsara; nullptr otherwise
  const double* const h_of;  // graded: each particle's smoothing length; nullptr otherwise
  const double eta_sq;
  const double dt;
};

}  // namespace sphimpact

// Total-Lagrangian SPH (Vignjevic, Reveles & Campbell 2006; Ganzenmueller 2015): neighbours,
// kernel gradients and their correction are taken once in the reference configuration X,
//   F_i    = sum_j f_ij V0_j (x_j - x_i) (x) G0_ij,     G0_ij = grad_0 W(X_i - X_j) B0_i,
//   Fdot_i = sum_j f_ij V0_j (v_j - v_i) (x) G0_ij,     L_i = Fdot_i F_i^-1,
//   B0_i   = [ sum_j f_ij V0_j (X_j - X_i) (x) grad_0 W_ij ]^-1,
// the same material update as the updated-Lagrangian solver (Jaumann rate from L, J2 return,
// EOS), then the first Piola-Kirchhoff stress P = J tau F^-T and the force
//   f_i = sum_j f_ij V0_i V0_j (P_i B0_i + P_j B0_j) grad_0 W_ij  + viscosity + hourglass,
// the exact transpose of Fdot (so sum f.v = -sum V0 P : Fdot: energy and momentum as in UL).
// Hourglass control (Ganzenmueller 2015): the pair's deviation from the affine map F,
//   delta_ij = ((F_i + F_j) X_ij - 2 x_ij) . x_ij / |x_ij|,
//   f_i += alpha/2 sum_j V0_i V0_j W0_ij / |X_ij|^2 E delta_ij x_ij / |x_ij|,
// a central pair force (momentum exact) whose work is tracked as numerical work. A spring of
// stiffness E also resists a plastic hinge's real non-affine deformation, which the flow stress
// does not scale, and takes a share of the impact energy from it. So in elastic-plastic bodies
// (hourglass_yield) each pair's spring yields: with the pair strain e = delta / |x_ij| (x 2) its
// elastic part e - s stays within 2 (flow stress) / E and the excess slips into s, kept per pair
// (PairState::HourglassSlip). Elastic bodies, and pairs that never slipped, are unchanged.
//
// Pairs (PairStore.h): each unordered pair is numbered once and its reference data kept once.
// Every pair force is antisymmetric (stress, viscosity and hourglass all are), so the force pass
// computes each pair once (PairForce.h) and every particle gathers its pairs in its fixed
// neighbour order (TLForcePass.cpp): half the pair arithmetic, and bit-identical for any number
// of threads (no particle is written by two threads, no sum depends on the schedule).
// There is no tensile instability in this frame, so the artificial stress is not applied.
//
// Axisymmetric (a body of revolution about y, particles rings at radius r = x in the meridian
// plane; per radian, V0 = R A with A the meridian-plane area, m = rho0 R A): the meridian-plane
// F, Fdot and B0 are the planar sums with A in place of V0, and the hoop stretch F_hoop = r / R
// completes F (J = det(F) r / R). The virtual work sum_i R_i A_i P_i : dF_i gives
//   f_i = sum_j f_ij A_i A_j (R_i P_i B0_i + R_j P_j B0_j) grad_0 W_ij  -  A_i P_hoop,i e_r,
// P_hoop = J sigma_hoop / F_hoop = det(F) sigma_hoop: the planar pair force with R P B0 as the
// stress input (MaterialPass.h), plus a hoop force per particle (PairForce.h). The material update
// gets L_hoop = v_r / r. Particles lie off the axis (r > 0, by default at half a spacing and up):
// the corrected gradient is first-order consistent there from one side, and neither the hoop
// stretch nor its rate is singular. The force, the transpose of that one-sided Fdot, treats the
// axis as a free surface: within a kernel support of it a uniform sigma_rr is not quite in
// equilibrium. Images of the rings across the axis were tried and left out: kept as the exact
// transpose they make that worse, and as the odd extension of r P (which removes it) they give up
// the exact energy balance and axial momentum (docs/validation.md#axisymmetric-geometry).
// The geometry is a compile-time policy (geometry/Geometry.h: Planar, Axisymmetric) chosen once per
// pass, so a planar run's loops carry none of these terms.
#include "sphimpact/solver/total_lagrangian/TotalLagrangian.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "sphimpact/distributed/Domain.h"
#include "sphimpact/geometry/Geometry.h"
#include "sphimpact/solver/FieldAccess.h"
#include "sphimpact/solver/MaterialPass.h"
#include "sphimpact/solver/total_lagrangian/TLGradient.h"

namespace sphimpact {
using namespace detail;

template <int Dim>
std::size_t TotalLagrangian<Dim>::setup(SolverContext<Dim>& c, const PairFactors& factors) {
  ParticleStore<Dim>& p = c.p;
  const std::size_t N = p.n;
  const std::int64_t NN = static_cast<std::int64_t>(N);
  PhaseTimer timer(c.times.neighbour_search);  // the reference list and its per-pair data, once
  build_family(c);
  const std::size_t U = pairs_.pairs();
  ref_volume_.assign(N, 0.0);
  with_geometry<Dim>(c.opt.geometry, [&](auto geometry) {
    for (const Body& b : c.bodies)
      for (std::size_t i = b.begin; i < b.end; ++i)
        ref_volume_[i] = geometry.reference_volume(p.mass[i] / b.material.density, p.reference_position[i]);
  });
  // Order 2's omega needs Dim slots. Order 1 keeps grad_0 W as Dim doubles too while the records
  // fit in a core's cache, where rebuilding s X_ij at every use costs more than the bytes it
  // saves; beyond, it keeps the scalar s (less memory to stream per pair).
  const bool scalar = c.opt.gradient_order == 1 && pairs_beyond_cache(U);
  pairs_.allocate_records(scalar ? PairStore<Dim>::kScalarRecord : PairStore<Dim>::kVectorRecord);
  pairs_.set_factors(factors, p.id.data());
  start_damage(c);
  ring_setup(U, distributed_);
  bool plastic = false;
  for (const Body& b : c.bodies) plastic = plastic || b.material.strength.plastic();
  pairs_.allocate_state(PairState::HourglassSlip, c.opt.hourglass_yield && c.opt.hourglass_alpha > 0.0 && plastic);
  hg_force_.assign(static_cast<std::size_t>(Dim) * N, 0.0);
  hg_power_.assign(N, 0.0);
  const double h = c.opt.h();
  const NeighbourList& list = pairs_.list();
  const std::vector<std::uint32_t>& pair_of = pairs_.entry_pairs();
  double* const records = pairs_.records();
  const std::size_t S = pairs_.record_length(), hg_slot = pairs_.hg_slot();
  with_kernel<Dim>(c.opt.kernel, [&](auto kernel) {
#pragma omp parallel for schedule(static)
    for (std::int64_t ii = 0; ii < NN; ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      const Vec<Dim> Xi = load_vec<Dim>(p.reference_position, N, i);
      for (std::size_t q = pairs_.split(i); q < list.offset[i + 1]; ++q) {
        const std::size_t j = list.index[q];
        const std::size_t u = pair_of[q];
        const Vec<Dim> Xij = Xi - load_vec<Dim>(p.reference_position, N, j);
        const double R = Xij.norm();
        const double sr = kernel.dW(R, h) / R;  // grad_0 of W_ij at i: sr X_ij
        double* rec = &records[u * S];
        if (scalar) {
          rec[0] = sr;
        } else {
          const Vec<Dim> g = sr * Xij;
          for (int a = 0; a < Dim; ++a) rec[a] = g(a);
        }
        rec[hg_slot] = kernel.W(R, h) / (R * R);
      }
    }
  });
  if (c.graded()) graded_records(c);  // before B0, which is made of them
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < NN; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    double det = 0.0;
    store_mat<Dim>(p.correction, N, i, correction_of(c, i, det));
  }
  std::size_t fallbacks = 0;
  if (c.opt.gradient_order == 2) fallbacks = quadratic_weights(c);
  // Blocked without rings (pair_out_ exists and exceeds the cache): the gather of F reads the
  // lower entries' data from the store's row-order copy.
  if (pairs_beyond_cache(pair_out_.size() / kPairRecord)) pairs_.enable_lower_copy(c.opt.gradient_order == 2);
  ready_ = true;
  return fallbacks;
}

// The bond family: every pair within the support (graded: within its own, PairStore::build).
// Out of line, like graded_records, so that the set-up's loops compile as they do without them.
template <int Dim>
SPHIMPACT_NOINLINE void TotalLagrangian<Dim>::build_family(const SolverContext<Dim>& c) {
  const double support = with_kernel<Dim>(c.opt.kernel, [](auto k) { return k.support(); });
  pairs_.build(c.p.reference_position, c.p.n, c.support_radius(), c.p.body.data(), c.graded() ? c.h_of.data() : nullptr,
               support);
}

// A graded body's reference records, again with each pair's kernel at the mean smoothing length
// h_ij = (h_i + h_j) / 2: W_ij = W_ji, so every pair force stays antisymmetric (momentum exact),
// and B0 from these gradients restores first-order consistency at each particle.
template <int Dim>
SPHIMPACT_NOINLINE void TotalLagrangian<Dim>::graded_records(const SolverContext<Dim>& c) {
  const ParticleStore<Dim>& p = c.p;
  const std::size_t N = p.n;
  const std::int64_t NN = static_cast<std::int64_t>(N);
  const NeighbourList& list = pairs_.list();
  const std::vector<std::uint32_t>& pair_of = pairs_.entry_pairs();
  double* const records = pairs_.records();
  const std::size_t S = pairs_.record_length(), hg_slot = pairs_.hg_slot();
  const bool scalar = pairs_.scalar_records();
  const double* const h = c.h_of.data();
  with_kernel<Dim>(c.opt.kernel, [&](auto kernel) {
#pragma omp parallel for schedule(static)
    for (std::int64_t ii = 0; ii < NN; ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      const Vec<Dim> Xi = load_vec<Dim>(p.reference_position, N, i);
      for (std::size_t q = pairs_.split(i); q < list.offset[i + 1]; ++q) {
        const std::size_t j = list.index[q];
        const Vec<Dim> Xij = Xi - load_vec<Dim>(p.reference_position, N, j);
        const double R = Xij.norm(), hij = 0.5 * (h[i] + h[j]);
        const double sr = kernel.dW(R, hij) / R;
        double* rec = &records[pair_of[q] * S];
        if (scalar) {
          rec[0] = sr;
        } else {
          const Vec<Dim> g = sr * Xij;
          for (int a = 0; a < Dim; ++a) rec[a] = g(a);
        }
        rec[hg_slot] = kernel.W(R, hij) / (R * R);
      }
    }
  });
}

template <int Dim>
Mat<Dim> TotalLagrangian<Dim>::correction_of(const SolverContext<Dim>& c, std::size_t i, double& det) const {
  const ParticleStore<Dim>& p = c.p;
  const std::size_t N = p.n;
  const NeighbourList& list = pairs_.list();
  const std::vector<std::uint32_t>& pair_of = pairs_.entry_pairs();
  const Vec<Dim> Xi = load_vec<Dim>(p.reference_position, N, i);
  Mat<Dim> K = Mat<Dim>::Zero();
  for (std::size_t q = list.offset[i]; q < list.offset[i + 1]; ++q) {
    const std::size_t j = list.index[q];
    const Vec<Dim> g = pairs_.gradient(p.reference_position, i, j, pair_of[q]);
    const Vec<Dim> Xij = Xi - load_vec<Dim>(p.reference_position, N, j);
    K.noalias() -= (pairs_.factor(pair_of[q]) * ref_volume_[j] * Xij) * g.transpose();  // (X_j - X_i) (x) g
  }
  det = K.determinant();
  if (c.opt.kernel_correction && std::isfinite(det) && det > std::pow(c.opt.correction_threshold, Dim)) return K.inverse();
  return Mat<Dim>::Identity();
}

template <int Dim>
bool TotalLagrangian<Dim>::changed_family_degenerate(SolverContext<Dim>& c, std::size_t i) const {
  ParticleStore<Dim>& p = c.p;
  const std::size_t N = p.n;
  const NeighbourList& list = pairs_.list();
  const std::vector<std::uint32_t>& pair_of = pairs_.entry_pairs();
  double det = 0.0;
  const Mat<Dim> B = correction_of(c, i, det);
  store_mat<Dim>(p.correction, N, i, B);
  bool intact = false;  // any bond left?
  for (std::size_t q = list.offset[i]; q < list.offset[i + 1] && !intact; ++q) intact = bonds_.damage[pair_of[q]] < 1.0;
  if (!intact) return false;
  if (!(std::isfinite(det) && det > std::pow(c.opt.correction_threshold, Dim))) return true;
  if (c.opt.gradient_order != 1) return false;
  // F of the remaining family, as the rates pass gathers it (TLGradient.h), against the stored one.
  const Vec<Dim> xi = load_vec<Dim>(p.position, N, i);
  Mat<Dim> F = Mat<Dim>::Zero();
  for (std::size_t q = list.offset[i]; q < list.offset[i + 1]; ++q) {
    const std::size_t j = list.index[q];
    const Vec<Dim> g = pairs_.gradient(p.reference_position, i, j, pair_of[q]);
    F.noalias() += (pairs_.factor(pair_of[q]) * ref_volume_[j] * (load_vec<Dim>(p.position, N, j) - xi)) * g.transpose();
  }
  const double J_new = (F * B).determinant(), J_old = load_mat<Dim>(p.deformation_gradient, N, i).determinant();
  const double ratio = J_new / J_old;
  return !(std::isfinite(ratio) && ratio > 1.0 / kFamilyJumpLimit && ratio < kFamilyJumpLimit);
}

template <int Dim>
void TotalLagrangian<Dim>::set_factors(SolverContext<Dim>& c, const PairFactors& factors) {
  pairs_.set_factors(factors, c.p.id.data(), bonds_.fracturing() ? bonds_.damage.data() : nullptr);
  const std::size_t N = c.p.n;
  const std::int64_t NN = static_cast<std::int64_t>(N);
  if (c.opt.gradient_order == 1) {
#pragma omp parallel for schedule(static)
    for (std::int64_t ii = 0; ii < NN; ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      double det = 0.0;
      store_mat<Dim>(c.p.correction, N, i, correction_of(c, i, det));
    }
  }
  if (bonds_.fracturing()) {
    start_cut_contacts(c);
    damage_outputs(c);
  }
}

// F, Fdot and L = Fdot F^-1 of each particle, fused with its material update (MaterialPass.h).
template <int Dim>
void TotalLagrangian<Dim>::rates(SolverContext<Dim>& c, double dt) {
  PhaseTimer timer(c.times.rates);
  with_geometry<Dim>(c.opt.geometry, [&](auto geometry) {
    with_gradient(c, [&](const auto& gradient) { update_materials(c, dt, geometry, gradient); });
  });
}

template <int Dim>
void TotalLagrangian<Dim>::evaluate(SolverContext<Dim>& c, double dt) {
  rates(c, dt);  // gradients are stored per pair: no kernel evaluation here
  // On ranks the ghosts' inputs are on their way while the force pass computes the pairs that need
  // none (distributed_sweeps ends the exchange).
  if (c.domain) begin_inputs(c);
  forces(c, dt);
  hourglass_work(c, dt);
}

// Work of the hourglass forces, trapezoidal in the force with the half-step velocity (as for the
// artificial stress of the UL solver): the gathers' per-particle integrands summed serially, in
// fixed blocks combined up a fixed tree (distributed/BlockSums.h), so independent of threads and
// of ranks (each sums its own blocks).
template <int Dim>
void TotalLagrangian<Dim>::hourglass_work(SolverContext<Dim>& c, double dt) {
  if (!(dt > 0.0)) return;
  double power = 0.0;
  const double* const hp = hg_power_.data();
  hg_sum_.sum(c.domain, hg_power_.size(), 1, [hp](std::size_t i, double* s) { s[0] += hp[i]; }, &power);
  hg_work_ += 0.5 * dt * power;
}

// A rank's ghosts: what the force pass reads of a bond partner, from the partner's owner, once
// the material pass has written it there.
template <int Dim>
int TotalLagrangian<Dim>::input_fields(SolverContext<Dim>& c, FieldRef* fields) {
  ParticleStore<Dim>& p = c.p;
  const FieldRef all[] = {{c.tau_B.data(), Dim * Dim}, {p.deformation_gradient.data(), Dim * Dim}, {p.density.data(), 1},
                          {p.sound_speed.data(), 1},   {p.flow_stress.data(), 1},                  {c.visc_factor.data(), 1}};
  const int count = c.visc_factor.empty() ? 5 : 6;
  std::copy(all, all + count, fields);
  return count;
}

template <int Dim>
void TotalLagrangian<Dim>::exchange_inputs(SolverContext<Dim>& c) {
  PhaseTimer timer(c.times.exchange);
  FieldRef fields[6];
  c.domain->exchange(kInputChannel, fields, input_fields(c, fields));
}

template <int Dim>
void TotalLagrangian<Dim>::begin_inputs(SolverContext<Dim>& c) {
  PhaseTimer timer(c.times.exchange);
  FieldRef fields[6];
  c.domain->begin_exchange(kInputChannel, fields, input_fields(c, fields));
  inputs_pending_ = true;
}

template class TotalLagrangian<2>;
template class TotalLagrangian<3>;

}  // namespace sphimpact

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
// a central pair force (momentum exact) whose work is tracked as numerical work.
// There is no tensile instability in this frame, so the artificial stress is not applied.
#include <Eigen/Dense>
#include <cmath>

#include "sphimpact/solver/FieldAccess.h"
#include "sphimpact/solver/Simulation.h"

namespace sphimpact {
using namespace detail;

template <int Dim>
void Simulation<Dim>::tl_setup() {
  const std::size_t N = p_.n;
  const std::int64_t NN = static_cast<std::int64_t>(N);
  const double radius = support_radius();
  build_neighbour_list<Dim>(p_.reference_position.data(), N, radius, p_.body.data(), GroupMode::Same, ref_list_);
  factors_.expand(ref_list_, p_.id.data(), ref_f_);
  const std::size_t P = ref_list_.size();
  ref_grad_.assign(static_cast<std::size_t>(Dim) * P, 0.0);
  ref_w_.assign(P, 0.0);
  ref_volume_.assign(N, 0.0);
  for (const Body& b : bodies_)
    for (std::size_t i = b.begin; i < b.end; ++i) ref_volume_[i] = p_.mass[i] / b.material.density;
  hg_force_.assign(static_cast<std::size_t>(Dim) * N, 0.0);
  hg_force_old_.assign(static_cast<std::size_t>(Dim) * N, 0.0);
  const double h = opt_.h();
  const double min_det = std::pow(opt_.correction_threshold, Dim);
  with_kernel<Dim>(opt_.kernel, [&](auto kernel) {
#pragma omp parallel for schedule(static)
    for (std::int64_t ii = 0; ii < NN; ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      const Vec<Dim> Xi = load_vec<Dim>(p_.reference_position, N, i);
      Mat<Dim> K = Mat<Dim>::Zero();
      for (std::size_t q = ref_list_.offset[i]; q < ref_list_.offset[i + 1]; ++q) {
        const std::size_t j = ref_list_.index[q];
        const Vec<Dim> Xij = Xi - load_vec<Dim>(p_.reference_position, N, j);
        const double R = Xij.norm();
        const Vec<Dim> g = (kernel.dW(R, h) / R) * Xij;  // grad_0 of W_ij at i
        for (int a = 0; a < Dim; ++a) ref_grad_[q * Dim + a] = g(a);
        ref_w_[q] = kernel.W(R, h);
        K.noalias() -= (ref_f_[q] * ref_volume_[j] * Xij) * g.transpose();  // (X_j - X_i) (x) g
      }
      Mat<Dim> B = Mat<Dim>::Identity();
      if (opt_.kernel_correction) {
        const double det = K.determinant();
        if (std::isfinite(det) && det > min_det) B = K.inverse();
      }
      store_mat<Dim>(p_.correction, N, i, B);
    }
  });
  tl_ready_ = true;
}

template <int Dim>
void Simulation<Dim>::tl_rates(double dt) {
  const std::size_t N = p_.n;
  const std::int64_t NN = static_cast<std::int64_t>(N);
  // Volumes used by the material update's stress power: V = V0 J (m / rho with rho = rho0 / J).
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < NN; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    const Vec<Dim> xi = load_vec<Dim>(p_.position, N, i), vi = load_vec<Dim>(p_.velocity, N, i);
    Mat<Dim> F = Mat<Dim>::Zero(), Fd = Mat<Dim>::Zero();
    for (std::size_t q = ref_list_.offset[i]; q < ref_list_.offset[i + 1]; ++q) {
      const std::size_t j = ref_list_.index[q];
      Vec<Dim> g;
      for (int a = 0; a < Dim; ++a) g(a) = ref_grad_[q * Dim + a];
      const double Vj = ref_f_[q] * ref_volume_[j];
      F.noalias() += (Vj * (load_vec<Dim>(p_.position, N, j) - xi)) * g.transpose();
      Fd.noalias() += (Vj * (load_vec<Dim>(p_.velocity, N, j) - vi)) * g.transpose();
    }
    const Mat<Dim> B = load_mat<Dim>(p_.correction, N, i);
    F = F * B;
    Fd = Fd * B;
    store_mat<Dim>(p_.deformation_gradient, N, i, F);
    const double J = F.determinant();
    // An inverted or collapsed neighbourhood has no velocity gradient: leave L = 0 there (the
    // finite-state check reports the blow-up if it persists).
    const Mat<Dim> L = (std::isfinite(J) && J > 1e-12) ? Mat<Dim>(Fd * F.inverse()) : Mat<Dim>::Zero();
    store_mat<Dim>(p_.velocity_gradient, N, i, L);
  }
  update_materials(dt);
  // Pass-2 input: P B0 = J tau F^-T B0 (tau_old_ now holds this step's tau).
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < NN; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    const Mat<Dim> F = load_mat<Dim>(p_.deformation_gradient, N, i);
    const double J = F.determinant();
    const Mat<Dim> PB = (std::isfinite(J) && J > 1e-12)
        ? Mat<Dim>(J * load_mat<Dim>(tau_old_, N, i) * F.inverse().transpose() * load_mat<Dim>(p_.correction, N, i))
        : Mat<Dim>::Zero();
    store_mat<Dim>(tau_B_, N, i, PB);
  }
}

template <int Dim>
template <class K>
void Simulation<Dim>::tl_forces(const K& kernel, double dt) {
  const std::size_t N = p_.n;
  const std::int64_t NN = static_cast<std::int64_t>(N);
  const double h = opt_.h();
  const double rs2 = std::pow(K::support() * h, 2);
  const double eta2 = opt_.av_eta * opt_.av_eta * h * h;
  const double alpha = opt_.av_alpha, beta = opt_.av_beta, hg = opt_.hourglass_alpha;
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < NN; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    const Vec<Dim> xi = load_vec<Dim>(p_.position, N, i), vi = load_vec<Dim>(p_.velocity, N, i);
    const Vec<Dim> Xi = load_vec<Dim>(p_.reference_position, N, i);
    const Mat<Dim> PBi = load_mat<Dim>(tau_B_, N, i);
    const Mat<Dim> Fi = load_mat<Dim>(p_.deformation_gradient, N, i);
    const double V0i = ref_volume_[i], rhoi = p_.density[i], ci = p_.sound_speed[i];
    const double E = bodies_[p_.body[i]].material.youngs_modulus;
    Vec<Dim> Fs = Vec<Dim>::Zero(), Fv = Vec<Dim>::Zero(), Fh = Vec<Dim>::Zero();
    double visc = 0.0;
    for (std::size_t q = ref_list_.offset[i]; q < ref_list_.offset[i + 1]; ++q) {
      const std::size_t j = ref_list_.index[q];
      const double f = ref_f_[q];
      if (f == 0.0) continue;
      Vec<Dim> g;
      for (int a = 0; a < Dim; ++a) g(a) = f * ref_grad_[q * Dim + a];
      const double V0j = ref_volume_[j];
      Fs.noalias() += V0j * ((PBi + load_mat<Dim>(tau_B_, N, j)) * g);
      const Vec<Dim> xij = xi - load_vec<Dim>(p_.position, N, j);
      const double r2 = xij.squaredNorm();
      if (r2 == 0.0) continue;
      const double r = std::sqrt(r2);
      // Hourglass: deviation of the pair from the mean affine map of its two ends.
      if (hg > 0.0) {
        const Vec<Dim> Xij = Xi - load_vec<Dim>(p_.reference_position, N, j);
        const Vec<Dim> eps = (Fi + load_mat<Dim>(p_.deformation_gradient, N, j)) * Xij - 2.0 * xij;
        const double delta = eps.dot(xij) / r;
        Fh.noalias() += (0.5 * hg * f * V0i * V0j * ref_w_[q] / Xij.squaredNorm() * E * delta / r) * xij;
      }
      // Monaghan viscosity on the current geometry, between approaching particles in the support.
      if (r2 >= rs2) continue;
      const Vec<Dim> vij = vi - load_vec<Dim>(p_.velocity, N, j);
      const double PI = monaghan_viscosity(vij.dot(xij), r2, h, eta2, alpha, beta, ci, p_.sound_speed[j], rhoi,
                                           p_.density[j]);
      if (PI != 0.0) {
        const Vec<Dim> gw = (f * kernel.dW(r, h) / r) * xij;
        const double mj = p_.mass[j];
        Fv.noalias() -= (mj * PI) * gw;
        visc += 0.5 * mj * PI * vij.dot(gw);
      }
    }
    const double mi = p_.mass[i];
    const Vec<Dim> F = V0i * Fs + mi * Fv + Fh;
    const double inertia = mi + p_.added_mass[i];
    for (int a = 0; a < Dim; ++a) {
      p_.force[a * N + i] = F(a);
      p_.acceleration[a * N + i] = F(a) / inertia;
      hg_force_[a * N + i] = Fh(a);
    }
    if (dt > 0.0) {
      p_.internal_energy[i] += dt * visc;
      p_.viscous_heat[i] += dt * visc;
    }
  }
}

template <int Dim>
void Simulation<Dim>::tl_evaluate(double dt) {
  if (!tl_ready_) tl_setup();
  tl_rates(dt);  // gradients are stored per pair: no kernel evaluation here
  with_kernel<Dim>(opt_.kernel, [&](auto k) { tl_forces(k, dt); });
  // Work of the hourglass forces, trapezoidal in the force with the half-step velocity (as for
  // the artificial stress of the UL solver).
  if (dt > 0.0) hg_work_ += trapezoid_work<Dim>(p_.velocity, hg_force_old_, hg_force_, p_.n, dt);
  hg_force_old_ = hg_force_;
}

// The rest of Simulation<Dim> is instantiated in Simulation.cpp; the member templates above are
// instantiated through tl_evaluate.
template void Simulation<2>::tl_setup();
template void Simulation<3>::tl_setup();
template void Simulation<2>::tl_evaluate(double);
template void Simulation<3>::tl_evaluate(double);

}  // namespace sphimpact

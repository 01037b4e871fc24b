// The updated-Lagrangian passes (formulas in Simulation.h): pass 1 fused with the material
// update, pass 2 the forces, each particle gathering over its current neighbours.
#include "sphimpact/solver/updated_lagrangian/UpdatedLagrangian.h"

#include <Eigen/Dense>
#include <cmath>

#include "sphimpact/distributed/Domain.h"
#include "sphimpact/solver/FieldAccess.h"
#include "sphimpact/solver/MaterialPass.h"
#include "sphimpact/parallel/ThreadRange.h"

namespace sphimpact {
using namespace detail;

template <int Dim>
void UpdatedLagrangian<Dim>::evaluate(SolverContext<Dim>& c, double dt) {
  with_kernel<Dim>(c.opt.kernel, [&](auto k) {
    fallbacks_ = rates(c, k, dt);
    if (c.domain) exchange_inputs(c);
    forces(c, k, dt);
  });
  // Work of the artificial stress, a numerical force that derives from no stored energy: tracked
  // apart from the internal energy, trapezoidal in the force (the kicks use a^n and a^{n+1}) with
  // the half-step velocity, 0.5 dt sum v . (f_old + f_new). The force pass forms each particle's
  // integrand; summed here over fixed blocks (BlockSums.h), so the same on any threads and ranks.
  if (c.opt.as_epsilon > 0.0 && dt > 0.0) {
    const double* const power = as_power_.data();
    double total = 0.0;
    as_sum_.sum(c.domain, as_power_.size(), 1, [power](std::size_t i, double* s) { s[0] += power[i]; }, &total);
    as_work_ += 0.5 * dt * total;
  }
}

// A rank's ghosts: what pass 2 reads of a neighbour owned elsewhere, once pass 1 has written it
// there (its position, velocity and volume came with the drift's exchange).
template <int Dim>
void UpdatedLagrangian<Dim>::exchange_inputs(SolverContext<Dim>& c) {
  PhaseTimer timer(c.times.exchange);
  ParticleStore<Dim>& p = c.p;
  FieldRef fields[5] = {{c.tau_B.data(), Dim * Dim}, {p.density.data(), 1}, {p.sound_speed.data(), 1}};
  int count = 3;
  if (c.opt.as_epsilon > 0.0) fields[count++] = {c.art_stress.data(), Dim * Dim};
  if (!c.visc_factor.empty()) fields[count++] = {c.visc_factor.data(), 1};
  c.domain->exchange(kInputChannel, fields, count);
}

template <int Dim>
void UpdatedLagrangian<Dim>::gather(SolverContext<Dim>& c, bool everyone) {
  if (!c.domain) return;
  const std::vector<std::size_t>& cuts = c.domain->cuts();
  const std::size_t N = c.p.n;
  for (int a = 0; a < Dim; ++a) c.domain->gather(art_force_.data() + static_cast<std::size_t>(a) * N, 1, cuts, everyone);
  c.domain->gather(as_power_.data(), 1, cuts, everyone);
  c.domain->gather(volume_.data(), 1, cuts, everyone);
}

// Pass 1, fused with the material update (MaterialPass.h): per particle the kernel-correction
// matrix, velocity gradient and XSPH term, then density, deviatoric stress, thickness, stress power.
// With dt = 0 it only refreshes. The gather reads start-of-step data only (positions, velocities,
// the stored volumes), never what the update writes, so gather and update share one loop.
template <int Dim>
template <class K>
std::size_t UpdatedLagrangian<Dim>::rates(SolverContext<Dim>& c, const K& kernel, double dt) {
  ParticleStore<Dim>& p = c.p;
  const SolverOptions& opt = c.opt;
  const std::size_t N = p.n;
  const double h = opt.h();
  const double rs2 = std::pow(K::support() * h, 2);
  const double min_det = std::pow(opt.correction_threshold, Dim);
  PhaseTimer timer(c.times.rates);
  // volume_ holds this step's volumes, V = m / rho at its start (stored by the opening kick, or by
  // refresh): pass 2 must use the very same ones, or the force is no longer the exact transpose of
  // the gradient (momentum and energy would drift).

  auto gradient = [&](std::size_t i) -> std::size_t {
    const Vec<Dim> xi = load_vec<Dim>(p.position, N, i);
    const Vec<Dim> vi = load_vec<Dim>(p.velocity, N, i);
    Mat<Dim> Km = Mat<Dim>::Zero(), Lraw = Mat<Dim>::Zero();
    Vec<Dim> xsph = Vec<Dim>::Zero();
    const double rhoi = p.mass[i] / volume_[i];  // start-of-step density (the update overwrites it)
    for (std::size_t q = list_.offset[i]; q < list_.offset[i + 1]; ++q) {
      const std::size_t j = list_.index[q];
      const Vec<Dim> xji = load_vec<Dim>(p.position, N, j) - xi;
      const double r2 = xji.squaredNorm();
      if (r2 >= rs2 || r2 == 0.0) continue;
      const double r = std::sqrt(r2);
      const double f = pair_f_[q];
      const double Vj = f * volume_[j];
      const Vec<Dim> gradW = (-kernel.dW(r, h) / r) * xji;  // grad_i W_ij
      const Vec<Dim> vji = load_vec<Dim>(p.velocity, N, j) - vi;
      Km.noalias() += (Vj * xji) * gradW.transpose();
      Lraw.noalias() += (Vj * vji) * gradW.transpose();
      if (opt.xsph)
        xsph += (f * p.mass[j] / (0.5 * (rhoi + p.mass[j] / volume_[j])) * kernel.W(r, h)) * vji;
    }
    Mat<Dim> B = Mat<Dim>::Identity();
    std::size_t fallback = 0;
    if (opt.kernel_correction) {
      const double det = Km.determinant();
      if (std::isfinite(det) && det > min_det) B = Km.inverse();
      else fallback = 1;
    }
    store_mat<Dim>(p.correction, N, i, B);
    store_mat<Dim>(p.velocity_gradient, N, i, Lraw * B);
    for (int a = 0; a < Dim; ++a) p.xsph_velocity[a * N + i] = opt.xsph_epsilon * xsph(a);
    return fallback;
  };
  return update_materials(c, dt, Planar{}, gradient);  // the options refuse an updated-Lagrangian body of revolution
}

// Pass 2: internal forces, accelerations, viscous heating and artificial-stress work.
template <int Dim>
template <class K>
void UpdatedLagrangian<Dim>::forces(SolverContext<Dim>& c, const K& kernel, double dt) {
  ParticleStore<Dim>& p = c.p;
  const SolverOptions& opt = c.opt;
  const std::vector<double>& tau_B = c.tau_B;
  const std::vector<double>& art_stress = c.art_stress;
  const std::size_t N = p.n;
  const double h = opt.h();
  const double rs2 = std::pow(K::support() * h, 2);
  const double eta2 = opt.av_eta * opt.av_eta * h * h;
  const double alpha = opt.av_alpha, beta = opt.av_beta;
  const double* const visc_factor = c.visc_factor.empty() ? nullptr : c.visc_factor.data();  // Balsara
  const bool art = opt.as_epsilon > 0.0;
  const double inv_wdx = 1.0 / kernel.W(opt.spacing, h);
  const double nexp = opt.as_exponent;
  PhaseTimer timer(c.times.forces);
  // Each particle gathers its own force (on ranks its own particles): shared out with stealing (ThreadRange.h).
  c.particle_loop.reset(c.owned_begin(), c.owned_end(), max_threads());
#pragma omp parallel
  c.particle_loop.run(SolverContext<Dim>::kStealChunk, [&](std::size_t i0, std::size_t i1) {
    for (std::size_t i = i0; i < i1; ++i) {
      const Vec<Dim> xi = load_vec<Dim>(p.position, N, i);
      const Vec<Dim> vi = load_vec<Dim>(p.velocity, N, i);
      const Mat<Dim> Pi = load_mat<Dim>(tau_B, N, i);
      const Mat<Dim> Ri = load_mat<Dim>(art_stress, N, i);
      const double Vi = volume_[i];
      const double rhoi = p.density[i], ci = p.sound_speed[i];
      Vec<Dim> Fstress = Vec<Dim>::Zero(), Fvisc = Vec<Dim>::Zero(), Fart = Vec<Dim>::Zero();
      double visc = 0.0;
      for (std::size_t q = list_.offset[i]; q < list_.offset[i + 1]; ++q) {
        const std::size_t j = list_.index[q];
        const Vec<Dim> xij = xi - load_vec<Dim>(p.position, N, j);
        const double r2 = xij.squaredNorm();
        if (r2 >= rs2 || r2 == 0.0) continue;
        const double r = std::sqrt(r2);
        const double f = pair_f_[q];
        const Vec<Dim> gradW = (f * kernel.dW(r, h) / r) * xij;  // f_ij grad_i W_ij
        const double Vj = volume_[j];
        Fstress.noalias() += Vj * ((Pi + load_mat<Dim>(tau_B, N, j)) * gradW);
        // Monaghan artificial viscosity, acting only between approaching particles.
        const Vec<Dim> vij = vi - load_vec<Dim>(p.velocity, N, j);
        double PI = monaghan_viscosity(vij.dot(xij), r2, h, eta2, alpha, beta, ci, p.sound_speed[j], rhoi,
                                       p.density[j]);
        if (visc_factor) PI *= 0.5 * (visc_factor[i] + visc_factor[j]);
        const double mj = p.mass[j];
        Fvisc.noalias() -= (mj * PI) * gradW;
        visc += 0.5 * mj * PI * vij.dot(gradW);
        if (art) {
          const double w = kernel.W(r, h) * inv_wdx;
          const double phi = nexp == 4.0 ? (w * w) * (w * w) : std::pow(w, nexp);  // 4: the usual n, no libm pow
          Fart.noalias() += (mj * phi) * ((Ri + load_mat<Dim>(art_stress, N, j)) * gradW);
        }
      }
      const double mi = p.mass[i];
      const Vec<Dim> F = Vi * Fstress + mi * (Fvisc + Fart);
      const double inertia = mi + p.added_mass[i];  // a lumped mass rides on the particle
      // The artificial stress's work integrand v . (f_old + f_new), formed as the new force
      // replaces the old (v is still the half-step velocity: the closing kick comes after).
      double as_power = 0.0;
      for (int a = 0; a < Dim; ++a) {
        p.force[a * N + i] = F(a);
        p.acceleration[a * N + i] = F(a) / inertia;
        as_power += p.velocity[a * N + i] * (art_force_[a * N + i] + mi * Fart(a));
        art_force_[a * N + i] = mi * Fart(a);
      }
      as_power_[i] = as_power;
      if (dt > 0.0) {
        p.internal_energy[i] += dt * visc;
        p.viscous_heat[i] += dt * visc;
      }
    }
  });
}

// After bonds changed (UpdatedLagrangianDamage.cpp): the passes again, no time passing.
template <int Dim>
void UpdatedLagrangian<Dim>::reforce(SolverContext<Dim>& c) {
  const std::int64_t NN = static_cast<std::int64_t>(c.p.n);
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < NN; ++ii) store_volume(c, static_cast<std::size_t>(ii));  // the next step's
  with_kernel<Dim>(c.opt.kernel, [&](auto k) {
    rates(c, k, 0.0);
    forces(c, k, 0.0);
  });
}

template class UpdatedLagrangian<2>;
template class UpdatedLagrangian<3>;

}  // namespace sphimpact

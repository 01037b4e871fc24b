#include "sphimpact/beam/FibreBeam.h"
#include "sphimpact/materials/ParameterChecks.h"

#include <algorithm>

namespace sphimpact {

void BeamParameters::validate() const {
  auto bad = [](const std::string& what) { throw std::invalid_argument(what); };
  const auto pos = require_positive;
  pos(length, "length", "m");
  pos(width, "width", "m");
  pos(depth, "depth", "m");
  pos(density, "density", "kg/m^3");
  pos(youngs_modulus, "youngs_modulus", "Pa");
  pos(shear_modulus, "shear_modulus", "Pa");
  pos(shear_factor, "shear_factor", "(dimensionless)");
  pos(rotary_inertia_factor, "rotary_inertia_factor", "(dimensionless)");
  if (elements < 1) bad("elements must be an integer >= 1, got " + std::to_string(elements));
  if (fibres < 2) bad("fibres must be an integer >= 2, got " + std::to_string(fibres));
  require_nonnegative(tip_mass, "tip_mass", "kg");
  require_nonnegative(tip_rotary_inertia, "tip_rotary_inertia", "kg m^2");
  if (!(safety > 0.0 && safety <= 1.0)) bad("safety must lie in (0, 1], got " + std::to_string(safety));
  require_nonnegative(damping, "damping", "1/s");
  strength.validate();
}

FibreBeam::FibreBeam(const BeamParameters& p) : p_(p) {
  p_.validate();
  n_el_ = p_.elements;
  const int nn = n_el_ + 1, nf = p_.fibres;
  layout_ = FibreLayout(p_.width, p_.depth, nf);
  l0_ = p_.length / n_el_;
  area_ = p_.width * p_.depth;
  inertia_ = p_.width * p_.depth * p_.depth * p_.depth / 12.0;
  shear_modulus_ = p_.shear_factor * p_.shear_modulus;
  shear_stiffness_ = kRectangleShearFactor * shear_modulus_ * area_;
  for (auto* v : {&x0_, &x_, &z_, &th_, &vx_, &vz_, &om_, &ax_, &az_, &al_, &fx_, &fz_, &fm_, &ext_x_, &ext_z_,
                  &ext_m_, &mass_, &rot_inertia_})
    v->assign(nn, 0.0);
  for (auto* v : {&eps0_, &kap_, &gam_, &N_, &M_, &Q_}) v->assign(n_el_, 0.0);
  for (auto* v : {&sig_, &tau_, &ep_, &wp_}) v->assign(static_cast<size_t>(n_el_) * nf, 0.0);
  for (int i = 0; i < nn; ++i) x0_[i] = x_[i] = i * l0_;
  for (int e = 0; e < n_el_; ++e) {
    for (int i : {e, e + 1}) {
      mass_[i] += 0.5 * p_.density * area_ * l0_;
      rot_inertia_[i] += 0.5 * p_.rotary_inertia_factor * p_.density * inertia_ * l0_;
    }
  }
  mass_[n_el_] += p_.tip_mass;
  rot_inertia_[n_el_] += p_.tip_rotary_inertia;
  dt_ = stable_time_step();
}

double FibreBeam::stable_time_step() const {
  // Element stiffness of the linear elastic element (dofs u1 w1 t1 u2 w2 t2): axial EA/l0, bending
  // EI/l0 on the rotations, shear l0 kGA g g^T with g = (-1/l0, -1/2, 1/l0, -1/2) on (w1 t1 w2 t2).
  // The fibres' EA and EI are the discrete sums (what the update uses).
  double EA = 0.0, EI = 0.0;
  for (int f = 0; f < layout_.size(); ++f) {
    EA += p_.youngs_modulus * layout_.area[f];
    EI += p_.youngs_modulus * layout_.area[f] * layout_.z[f] * layout_.z[f];
  }
  const double ka = EA / l0_, kb = EI / l0_, ks = shear_stiffness_ * l0_;
  const double g[4] = {-1.0 / l0_, -0.5, 1.0 / l0_, -0.5};
  double Ke[6][6] = {};
  const int ax[2] = {0, 3};
  for (int a = 0; a < 2; ++a)
    for (int c = 0; c < 2; ++c) Ke[ax[a]][ax[c]] += (a == c ? ka : -ka);
  const int rt[2] = {2, 5};
  for (int a = 0; a < 2; ++a)
    for (int c = 0; c < 2; ++c) Ke[rt[a]][rt[c]] += (a == c ? kb : -kb);
  const int sh[4] = {1, 2, 4, 5};
  for (int a = 0; a < 4; ++a)
    for (int c = 0; c < 4; ++c) Ke[sh[a]][sh[c]] += ks * g[a] * g[c];
  // Gershgorin on D^-1/2 K D^-1/2 (D the lumped mass): lambda_max <= max row sum of |entries|.
  // Summing element rows in absolute value bounds the assembled row sum from above too.
  std::vector<double> row(3 * (n_el_ + 1), 0.0);
  auto m = [&](int dof) { return dof % 3 == 2 ? rot_inertia_[dof / 3] : mass_[dof / 3]; };
  for (int e = 0; e < n_el_; ++e)
    for (int a = 0; a < 6; ++a)
      for (int c = 0; c < 6; ++c) {
        const int A = 3 * e + a, C = 3 * e + c;
        row[A] += std::abs(Ke[a][c]) / std::sqrt(m(A) * m(C));
      }
  double lam = 0.0;
  for (int A = 3; A < static_cast<int>(row.size()); ++A) lam = std::max(lam, row[A]);  // node 0 is clamped
  return p_.safety * 2.0 / std::sqrt(lam);
}

void FibreBeam::set_velocities(const std::vector<double>& vx, const std::vector<double>& vz,
                               const std::vector<double>& omega) {
  const size_t nn = n_nodes();
  if (vx.size() != nn || vz.size() != nn || omega.size() != nn)
    throw std::invalid_argument("velocities must have one value per node (" + std::to_string(nn) + ")");
  vx_ = vx; vz_ = vz; om_ = omega;
  vx_[0] = vz_[0] = om_[0] = 0.0;  // the clamp
}

void FibreBeam::set_nodal_load(int node, double fx, double fz, double moment) {
  if (node < 0 || node > n_el_)
    throw std::invalid_argument("node must lie in [0, " + std::to_string(n_el_) + "], got " + std::to_string(node));
  ext_x_[node] = fx; ext_z_[node] = fz; ext_m_[node] = moment;
}

void FibreBeam::internal_forces(double dt) {
  const int nf = layout_.size();
  const bool corot = p_.kinematics == Kinematics::Corotational;
  const double E = p_.youngs_modulus, Gs = shear_modulus_;
  std::fill(fx_.begin(), fx_.end(), 0.0);
  std::fill(fz_.begin(), fz_.end(), 0.0);
  std::fill(fm_.begin(), fm_.end(), 0.0);
  for (int e = 0; e < n_el_; ++e) {
    const int i = e, j = e + 1;
    const double dx = x_[j] - x_[i], dz = z_[j] - z_[i];
    double eps0, gamma;
    double dl[4], db[4];  // d(l) and d(beta) with respect to (x_i, z_i, x_j, z_j)
    if (corot) {
      const double l = std::hypot(dx, dz), c = dx / l, s = dz / l;
      const double beta = std::atan2(dz, dx);
      eps0 = (l - l0_) / l0_;
      gamma = beta - 0.5 * (th_[i] + th_[j]);
      dl[0] = -c; dl[1] = -s; dl[2] = c; dl[3] = s;
      db[0] = s / l; db[1] = -c / l; db[2] = -s / l; db[3] = c / l;
    } else {
      eps0 = (dx - l0_) / l0_;
      gamma = dz / l0_ - 0.5 * (th_[i] + th_[j]);
      dl[0] = -1.0; dl[1] = 0.0; dl[2] = 1.0; dl[3] = 0.0;
      db[0] = 0.0; db[1] = -1.0 / l0_; db[2] = 0.0; db[3] = 1.0 / l0_;
    }
    const double kappa = (th_[j] - th_[i]) / l0_;
    const double de = eps0 - eps0_[e], dk = kappa - kap_[e], dg = gamma - gam_[e];
    eps0_[e] = eps0; kap_[e] = kappa; gam_[e] = gamma;
    double N = 0.0, M = 0.0, Q = 0.0;
    for (int f = 0; f < nf; ++f) {
      const size_t k = static_cast<size_t>(e) * nf + f;
      const double zf = layout_.z[f], Af = layout_.area[f];
      const double dgf = p_.plastic_shear ? layout_.phi[f] * dg : 0.0;
      const FibreUpdate u = fibre_update(p_.strength, E, Gs, sig_[k], tau_[k], de - zf * dk, dgf, ep_[k], wp_[k], dt);
      sig_[k] = u.sigma; tau_[k] = u.tau;
      ep_[k] += u.plastic_increment;
      wp_[k] += u.plastic_work / p_.density;
      N += u.sigma * Af;
      M -= zf * u.sigma * Af;
      Q += layout_.phi[f] * u.tau * Af;
    }
    if (!p_.plastic_shear) Q = shear_stiffness_ * gamma;
    N_[e] = N; M_[e] = M; Q_[e] = Q;
    // f = N dl/dq + M l0 dkappa/dq + Q l0 dgamma/dq
    const double qa = Q * l0_;
    fx_[i] += N * dl[0] + qa * db[0];
    fz_[i] += N * dl[1] + qa * db[1];
    fx_[j] += N * dl[2] + qa * db[2];
    fz_[j] += N * dl[3] + qa * db[3];
    fm_[i] += -M - 0.5 * qa;
    fm_[j] += M - 0.5 * qa;
  }
}

void FibreBeam::accelerations() {
  for (int i = 1; i <= n_el_; ++i) {
    ax_[i] = (ext_x_[i] - fx_[i]) / mass_[i];
    az_[i] = (ext_z_[i] - fz_[i]) / mass_[i];
    al_[i] = (ext_m_[i] - fm_[i]) / rot_inertia_[i];
  }
  ax_[0] = az_[0] = al_[0] = 0.0;
}

void FibreBeam::advance(double t_target) {
  if (steps_ == 0 && time_ == 0.0) {  // forces of the initial state (at rest: zero)
    internal_forces(0.0);
    accelerations();
  }
  const double c = p_.damping;
  // Fixed steps, the last one ending within dt / 2 of t_target: shortening a step to land on t
  // would change dt every call, and a product of leapfrog maps of different steps near the
  // stability limit can grow (the energy then drifts where fixed steps conserve it).
  const double dt = dt_, h = 0.5 * dt;
  while (time_ + 0.5 * dt <= t_target) {
    double ext = 0.0;
    for (int i = 1; i <= n_el_; ++i) {
      // Kick (damping implicit in the half step, so it only removes energy), then drift.
      vx_[i] = (vx_[i] + h * ax_[i]) / (1.0 + h * c);
      vz_[i] = (vz_[i] + h * az_[i]) / (1.0 + h * c);
      om_[i] = (om_[i] + h * al_[i]) / (1.0 + h * c);
      if (c > 0.0)
        damping_work_ += c * dt * (mass_[i] * (vx_[i] * vx_[i] + vz_[i] * vz_[i]) + rot_inertia_[i] * om_[i] * om_[i]);
      x_[i] += dt * vx_[i];
      z_[i] += dt * vz_[i];
      th_[i] += dt * om_[i];
      ext += dt * (ext_x_[i] * vx_[i] + ext_z_[i] * vz_[i] + ext_m_[i] * om_[i]);  // constant loads
    }
    external_work_ += ext;
    internal_forces(dt);
    accelerations();
    for (int i = 1; i <= n_el_; ++i) {
      vx_[i] = (vx_[i] + h * ax_[i]) / (1.0 + h * c);
      vz_[i] = (vz_[i] + h * az_[i]) / (1.0 + h * c);
      om_[i] = (om_[i] + h * al_[i]) / (1.0 + h * c);
    }
    time_ += dt;
    ++steps_;
    if (!std::isfinite(z_[n_el_]) || !std::isfinite(th_[n_el_]))
      throw std::runtime_error("beam: non-finite tip state at t = " + std::to_string(time_) + " s");
  }
}

BeamEnergies FibreBeam::energies() const {
  BeamEnergies en;
  for (int i = 0; i <= n_el_; ++i)
    en.kinetic += 0.5 * (mass_[i] * (vx_[i] * vx_[i] + vz_[i] * vz_[i]) + rot_inertia_[i] * om_[i] * om_[i]);
  const int nf = layout_.size();
  const double E = p_.youngs_modulus, Gs = shear_modulus_;
  for (int e = 0; e < n_el_; ++e) {
    double u = 0.0, w = 0.0;
    for (int f = 0; f < nf; ++f) {
      const size_t k = static_cast<size_t>(e) * nf + f;
      u += layout_.area[f] * (0.5 * sig_[k] * sig_[k] / E + 0.5 * tau_[k] * tau_[k] / Gs);
      w += layout_.area[f] * wp_[k];
    }
    if (!p_.plastic_shear) u += 0.5 * shear_stiffness_ * gam_[e] * gam_[e];
    en.elastic += u * l0_;
    en.plastic_work += w * p_.density * l0_;
  }
  en.external_work = external_work_;
  en.damping_work = damping_work_;
  return en;
}

std::vector<double> FibreBeam::section_plastic_strain() const {
  const int nf = layout_.size();
  std::vector<double> out(n_el_, 0.0);
  for (int e = 0; e < n_el_; ++e) {
    double s = 0.0;
    for (int f = 0; f < nf; ++f) s += layout_.area[f] * ep_[static_cast<size_t>(e) * nf + f];
    out[e] = s / area_;
  }
  return out;
}

std::vector<double> FibreBeam::section_plastic_work() const {
  const int nf = layout_.size();
  std::vector<double> out(n_el_, 0.0);
  for (int e = 0; e < n_el_; ++e) {
    double w = 0.0;
    for (int f = 0; f < nf; ++f) w += layout_.area[f] * wp_[static_cast<size_t>(e) * nf + f];
    out[e] = w * p_.density;
  }
  return out;
}

}  // namespace sphimpact

#pragma once
// Hypoelastic material law (Jaumann rate) for updated-Lagrangian SPH, as a pure function of one
// material point:
//   dS/dt = 2 G (D - tr(D)/3 I) + Omega S - S Omega,   p = p(rho, e) from the equation of state.
// D = sym(L), Omega = skew(L), L = grad v. In 2D plane strain D_zz = 0 and S_zz is kept; in plane
// stress D_zz is solved for so that sigma_zz = -p + S_zz = 0 at the end of the step (Newton on
// the step's own update, so no drift accumulates).
#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>
#include <string>

#include "sphimpact/materials/EquationOfState.h"

namespace sphimpact {

enum class PlaneKind { Strain, Stress };
enum class EosKind { Linear, MieGruneisen };

/// Elastic constants (SI). Validated once at set-up: every error names the parameter and range.
struct ElasticParameters {
  double density = 0.0;        // kg/m^3, reference density rho0
  double youngs_modulus = 0.0; // Pa
  double poisson_ratio = 0.0;  // -
  EosKind eos = EosKind::Linear;
  double mg_sound_speed = 0.0; // m/s, Mie-Grueneisen C (0: use the bulk sound speed sqrt(K/rho0))
  double mg_slope = 0.0;       // Mie-Grueneisen S
  double mg_gamma = 0.0;       // Mie-Grueneisen Gamma0

  double shear_modulus() const { return youngs_modulus / (2.0 * (1.0 + poisson_ratio)); }
  double bulk_modulus() const { return youngs_modulus / (3.0 * (1.0 - 2.0 * poisson_ratio)); }
  /// Longitudinal (dilatational) wave speed in 3D / plane strain, m/s.
  double longitudinal_speed() const {
    return std::sqrt((bulk_modulus() + 4.0 / 3.0 * shear_modulus()) / density);
  }

  void validate() const {
    auto bad = [](const std::string& what) { throw std::invalid_argument(what); };
    if (!(density > 0.0) || !std::isfinite(density))
      bad("density must be a finite value > 0 kg/m^3, got " + std::to_string(density));
    if (!(youngs_modulus > 0.0) || !std::isfinite(youngs_modulus))
      bad("youngs_modulus must be a finite value > 0 Pa, got " + std::to_string(youngs_modulus));
    if (!(poisson_ratio > -1.0 && poisson_ratio < 0.5))
      bad("poisson_ratio must lie in (-1, 0.5), got " + std::to_string(poisson_ratio));
    if (eos == EosKind::MieGruneisen && !(mg_sound_speed >= 0.0 && std::isfinite(mg_slope) &&
                                          std::isfinite(mg_gamma)))
      bad("Mie-Grueneisen parameters must be finite with sound speed >= 0 m/s");
  }
};

/// The state of one material point that the law updates in place.
struct MaterialPoint {
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();  // deviatoric stress, Pa
  double density = 0.0;         // SPH (in-plane) density, kg/m^3
  double thickness_ratio = 1.0; // plane stress out-of-plane stretch
  double internal_energy = 0.0; // J/kg
};

/// What the update returns besides the new state.
struct MaterialResponse {
  double pressure = 0.0;     // Pa
  double sound_speed = 0.0;  // m/s
  double d_zz = 0.0;         // 1/s, out-of-plane strain rate (plane stress)
};

/// Advance one material point by dt under the velocity gradient L (3x3; in 2D the z row and
/// column are zero on input). Pure: depends on nothing but its arguments.
template <class Eos>
MaterialResponse hypoelastic_update(const ElasticParameters& mat, const Eos& eos, int dim,
                                    PlaneKind plane, const Eigen::Matrix3d& L, double dt,
                                    MaterialPoint& mp) {
  const double G = mat.shear_modulus();
  Eigen::Matrix3d D = 0.5 * (L + L.transpose());
  const Eigen::Matrix3d W = 0.5 * (L - L.transpose());
  const Eigen::Matrix3d S0 = mp.S;
  const double rho_n = mp.density, lz_n = mp.thickness_ratio;

  // In-plane (SPH) density follows the in-plane dilatation; true density also sees d_zz.
  const double tr_plane = dim == 2 ? D(0, 0) + D(1, 1) : D.trace();
  const double rho = rho_n * std::exp(-dt * tr_plane);

  auto stress_at = [&](double dzz, Eigen::Matrix3d& S, double& lz, double& p) {
    Eigen::Matrix3d Dd = D;
    if (dim == 2) Dd(2, 2) = dzz;
    const Eigen::Matrix3d dev = Dd - Dd.trace() / 3.0 * Eigen::Matrix3d::Identity();
    S = S0 + dt * (2.0 * G * dev + W * S0 - S0 * W);
    lz = lz_n * std::exp(dt * dzz);
    p = eos.pressure(rho / lz, mp.internal_energy);
  };

  MaterialResponse out;
  Eigen::Matrix3d S;
  double lz = lz_n, p = 0.0;
  if (dim == 2 && plane == PlaneKind::Stress) {
    // Newton on g(dzz) = sigma_zz = -p + S_zz; start from the elastic guess -nu/(1-nu) tr.
    const double nu = mat.poisson_ratio;
    double dzz = -nu / (1.0 - nu) * tr_plane;
    for (int it = 0; it < 8; ++it) {
      stress_at(dzz, S, lz, p);
      const double g = -p + S(2, 2);
      const double rho_t = rho / lz;
      const double dg = eos.dp_drho(rho_t, mp.internal_energy) * dt * rho_t + 4.0 / 3.0 * G * dt;
      const double step = g / dg;
      dzz -= step;
      if (std::abs(step) * dt < 1e-15) break;
    }
    stress_at(dzz, S, lz, p);
    out.d_zz = dzz;
  } else {
    stress_at(0.0, S, lz, p);
  }
  // Keep S exactly deviatoric (round-off and the rotation term preserve it only approximately).
  S -= S.trace() / 3.0 * Eigen::Matrix3d::Identity();
  mp.S = S;
  mp.density = rho;
  mp.thickness_ratio = lz;
  out.pressure = p;
  const double rho_t = rho / lz;
  const double K_eff = std::max(eos.dp_drho(rho_t, mp.internal_energy) * rho_t, 0.0);
  out.sound_speed = std::sqrt((K_eff + 4.0 / 3.0 * G) / rho_t);
  return out;
}

/// Call f with the equation-of-state value type of a material (resolved once per body, so the
/// particle loop inside f is compiled for that EOS).
template <class F>
decltype(auto) with_eos(const ElasticParameters& m, F&& f) {
  if (m.eos == EosKind::MieGruneisen) {
    const double C = m.mg_sound_speed > 0.0 ? m.mg_sound_speed : std::sqrt(m.bulk_modulus() / m.density);
    return f(MieGruneisenEos{m.density, C, m.mg_slope, m.mg_gamma});
  }
  return f(LinearEos{m.density, m.bulk_modulus()});
}

}  // namespace sphimpact

#pragma once
// The constitutive update of one material point for updated-Lagrangian SPH, as a pure function:
//   trial deviator (Jaumann rate)  S* = S + dt (2 G (D - tr(D)/3 I) + Omega S - S Omega),
//   radial return of S* onto the yield surface (Strength.h; no-op for an elastic body),
//   pressure p = p(rho, e) from the equation of state.
// D = sym(L), Omega = skew(L), L = grad v. In 2D plane strain D_zz = 0 and S_zz is kept. In plane
// stress D_zz is solved for so that sigma_zz = -p + S_zz = 0 holds at the end of the step *after*
// the return mapping (a local Newton/secant iteration on D_zz around the whole update), so plastic
// flow cannot leave an out-of-plane stress behind and no drift accumulates. Axisymmetric: zz is
// the hoop direction and L_zz = v_r / r comes with L; it enters D, the deviator and the density.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#include "sphimpact/materials/Material.h"

namespace sphimpact {

/// The state of one material point that the law updates in place.
struct MaterialPoint {
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();  // deviatoric stress, Pa
  double density = 0.0;         // SPH (in-plane) density, kg/m^3
  double thickness_ratio = 1.0; // plane stress out-of-plane stretch
  double internal_energy = 0.0; // J/kg
  double plastic_strain = 0.0;  // equivalent plastic strain eps_p, -
  double plastic_work = 0.0;    // specific plastic work w_p, J/kg
  double plastic_strain_rate = 0.0;  // d eps_p / dt over the last step, 1/s
};

/// What the update returns besides the new state.
struct MaterialResponse {
  double pressure = 0.0;     // Pa
  double sound_speed = 0.0;  // m/s
  double d_zz = 0.0;         // 1/s, out-of-plane strain rate (plane stress)
  double flow_stress = 0.0;  // Pa, current yield stress (0 for an elastic body)
};

/// The thickness ratio after a step of out-of-plane strain rate dzz from lz_n (plane strain and 3D,
/// dzz = 0: no libm call).
inline double thickness_after(double lz_n, double dt, double dzz) { return dzz == 0.0 ? lz_n : lz_n * std::exp(dt * dzz); }

/// The plane-stress solve's floor on |sigma_zz| (Pa): the rounding of sigma_zz itself, 8 ulps of
/// the moduli at density rho (kg/m^3) and specific internal energy e (J/kg), shear modulus G (Pa).
template <class Eos>
double plane_stress_rounding_floor(const Eos& eos, double rho, double e, double G) {
  return 8.0 * std::numeric_limits<double>::epsilon() * (eos.dp_drho(rho, e) * rho + G);
}

/// The out-of-plane strain rate that makes sigma_zz vanish after an elastic plane-stress step:
/// g(dzz) = S_zz - p is S_zz linear in dzz (the deviatoric rate) and p at the thickness lz_n e^(dt
/// dzz), solved by Newton on these scalars alone from the small-strain elastic guess
/// -nu/(1-nu) tr_plane until |g| <= tol. A point that stays elastic then needs one full update,
/// whose sigma_zz is this g up to rounding; a yielding one goes on from here.
template <class Eos>
double elastic_plane_stress_rate(const Eos& eos, double G, double nu, double dt, double rho, double lz_n, double energy,
                                 double szz_start, double tr_plane, double tol) {
  const double c = 2.0 * G * dt / 3.0;
  const double guess = -nu / (1.0 - nu) * tr_plane;
  double x = guess;
  for (int it = 0; it < 4; ++it) {
    const double rho_t = rho / thickness_after(lz_n, dt, x);
    const double g = szz_start + c * (2.0 * x - tr_plane) - eos.pressure(rho_t, energy);
    if (!(std::abs(g) > tol)) break;
    const double slope = 2.0 * c + eos.dp_drho(rho_t, energy) * dt * rho_t;
    if (!(slope > 0.0)) break;
    x -= g / slope;
  }
  return std::isfinite(x) ? x : guess;
}

/// Advance one material point by dt under the velocity gradient L (3x3; in 2D the z row and
/// column are zero on input but for L_zz = v_r / r of an axisymmetric body). Pure: depends on nothing but its arguments.
/// This form takes whether zz is a body of revolution's hoop direction at compile time
/// (std::true_type with plane PlaneKind::Axisymmetric, else std::false_type), so that the solver's
/// material pass, which knows its geometry as a type (Geometry.h), carries no hoop branch in a planar run.
template <class Eos, bool kHoop>
MaterialResponse material_update(const MaterialParameters& mat, const Eos& eos, int dim, PlaneKind plane,
                                 const Eigen::Matrix3d& L, double dt, MaterialPoint& mp, std::bool_constant<kHoop>) {
  const double G = mat.shear_modulus();
  const StrengthParameters& str = mat.strength;
  const Eigen::Matrix3d D = 0.5 * (L + L.transpose());
  const Eigen::Matrix3d W = 0.5 * (L - L.transpose());
  const Eigen::Matrix3d S0 = mp.S;
  const double rho_n = mp.density, lz_n = mp.thickness_ratio;

  // In-plane (SPH) density follows the in-plane dilatation; true density also sees d_zz. A body of
  // revolution's density is the true one: it sees the hoop rate.
  // kHoop first: without it hoop is a constant expression, which the lambda below uses without a capture.
  const bool hoop = kHoop && dim == 2;
  const double tr_plane = dim == 2 && !hoop ? D(0, 0) + D(1, 1) : D.trace();
  const double rho = rho_n * std::exp(-dt * tr_plane);

  struct Trial {
    Eigen::Matrix3d S;
    double lz, p;
    ReturnResult ret;
  };
  auto update_at = [&](double dzz) {
    Trial t;
    Eigen::Matrix3d Dd = D;
    if (dim == 2 && !hoop) Dd(2, 2) = dzz;
    const Eigen::Matrix3d dev = Dd - Dd.trace() / 3.0 * Eigen::Matrix3d::Identity();
    t.S = S0 + dt * (2.0 * G * dev + W * S0 - S0 * W);
    t.S -= t.S.trace() / 3.0 * Eigen::Matrix3d::Identity();  // exactly deviatoric before the return
    t.ret = radial_return(str, G, dt, mp.plastic_strain, mp.plastic_work, t.S);
    t.lz = thickness_after(lz_n, dt, dzz);
    t.p = eos.pressure(rho / t.lz, mp.internal_energy);
    return t;
  };

  MaterialResponse out;
  Trial t;
  if (dim == 2 && plane == PlaneKind::Stress) {
    // g(dzz) = sigma_zz = -p + S_zz grows with dzz. Newton with the elastic slope while elastic,
    // the secant slope once the return is active (plastic flow lowers the slope), bisection
    // whenever a step would leave the bracket found so far.
    // The tolerance is relative to the stresses, with a floor at the rounding of g itself (a few
    // ulps of the moduli): below that floor the residual is noise, and chasing it took tens of
    // updates per point at small strain rates with no effect on sigma_zz beyond that noise.
    const double noise = plane_stress_rounding_floor(eos, rho, mp.internal_energy, G);
    double x = elastic_plane_stress_rate(eos, G, mat.poisson_ratio, dt, rho, lz_n, mp.internal_energy,
                                         S0(2, 2) - S0.trace() / 3.0, tr_plane, noise);
    t = update_at(x);
    double g = -t.p + t.S(2, 2);
    double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
    const double scale = std::abs(t.p) + von_mises(t.S) + von_mises(S0) + 1.0;
    const double tol = std::max(1e-12 * scale, noise);
    for (int it = 0; it < 60 && std::abs(g) > tol; ++it) {
      if (g < 0.0) lo = x; else hi = x;
      const double rho_t = rho / t.lz;
      const double slope_el = eos.dp_drho(rho_t, mp.internal_energy) * dt * rho_t + 4.0 / 3.0 * G * dt;
      double slope = slope_el;
      if (t.ret.plastic_increment > 0.0) {
        const double e = 1e-6 * (std::abs(x) + std::abs(tr_plane) + 1e-3 / std::max(dt, 1e-300));
        const Trial t2 = update_at(x + e);
        const double s = (-t2.p + t2.S(2, 2) - g) / e;
        if (s > 0.0) slope = s;
      }
      double next = x - g / slope;
      if (std::isfinite(lo) && std::isfinite(hi) && !(next > lo && next < hi)) next = 0.5 * (lo + hi);
      if (next == x) break;
      x = next;
      t = update_at(x);
      g = -t.p + t.S(2, 2);
    }
    out.d_zz = x;
  } else {
    t = update_at(0.0);
  }
  const double dp = t.ret.plastic_increment;
  const double rho_t = rho / t.lz;
  mp.S = t.S;
  mp.density = rho;
  mp.thickness_ratio = t.lz;
  if (dp > 0.0) mp.plastic_work += t.ret.flow_stress * dp / rho_t;  // sigma_eq d eps_p per unit mass
  mp.plastic_strain += dp;
  mp.plastic_strain_rate = dt > 0.0 ? dp / dt : 0.0;
  out.pressure = t.p;
  out.flow_stress = t.ret.flow_stress;
  const double K_eff = std::max(eos.dp_drho(rho_t, mp.internal_energy) * rho_t, 0.0);
  out.sound_speed = std::sqrt((K_eff + 4.0 / 3.0 * G) / rho_t);
  return out;
}

/// The same with the hoop direction read from plane at run time (PlaneKind::Axisymmetric in 2D).
template <class Eos>
MaterialResponse material_update(const MaterialParameters& mat, const Eos& eos, int dim, PlaneKind plane,
                                 const Eigen::Matrix3d& L, double dt, MaterialPoint& mp) {
  if (dim == 2 && plane == PlaneKind::Axisymmetric)
    return material_update(mat, eos, dim, plane, L, dt, mp, std::true_type{});
  return material_update(mat, eos, dim, plane, L, dt, mp, std::false_type{});
}

}  // namespace sphimpact

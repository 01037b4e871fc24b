#pragma once
// A rectangular beam section (width b, depth H) resolved by fibres (layers) through the depth, and
// the fibre law: uniaxial stress sigma with, optionally, a shear stress tau in the same fibre, under
// the J2 yield condition of that stress state, sqrt(sigma^2 + 3 tau^2) <= Y, with Y the flow stress
// of Strength.h (perfectly plastic, linear hardening, Cowper-Symonds, Johnson-Cook) at the fibre's
// equivalent plastic strain, its rate and its specific plastic work.
//
// Section kinematics (z up from the centroid, positive curvature = concave up, so the top fibres
// shorten): fibre strain eps_f = eps0 - z_f kappa; the fibre shear strain gamma_f = phi_f gamma, with
// phi_f proportional to the elastic parabola (1 - 4 z^2 / H^2) and scaled so that
// sum phi_f^2 A_f = k_s A (k_s = 5/6): the elastic shear stiffness of the section is then k_s G A
// whatever the number of fibres. Resultants are the work conjugates of (eps0, kappa, gamma):
// N = sum sigma_f A_f, M = -sum z_f sigma_f A_f, Q = sum phi_f tau_f A_f.
//
// Fibres sit at the midpoints of n equal layers: sum |z_f| A_f = b H^2 / 4 exactly (for even n), so
// the fully plastic moment is M0 = sigma0 b H^2 / 4 for any even n; the elastic bending stiffness is
// E b H^3 / 12 (1 - 1/n^2) (midpoint rule), the quadrature error of the fibre model.
#include <cmath>
#include <vector>

#include "sphimpact/materials/Strength.h"

namespace sphimpact {

/// Shear correction factor of a rectangular section (Timoshenko).
inline constexpr double kRectangleShearFactor = 5.0 / 6.0;

/// Geometry of the fibres of one rectangular section. Values, no state.
struct FibreLayout {
  std::vector<double> z;     // m, fibre heights from the centroid
  std::vector<double> area;  // m^2, fibre areas
  std::vector<double> phi;   // -, shear-strain shape factor of each fibre

  FibreLayout() = default;
  FibreLayout(double width, double depth, int n) : z(n), area(n), phi(n) {
    const double dz = depth / n;
    double s2 = 0.0;
    for (int f = 0; f < n; ++f) {
      z[f] = -0.5 * depth + (f + 0.5) * dz;
      area[f] = width * dz;
      phi[f] = 1.0 - 4.0 * z[f] * z[f] / (depth * depth);
      s2 += phi[f] * phi[f] * area[f];
    }
    const double scale = std::sqrt(kRectangleShearFactor * width * depth / s2);
    for (double& p : phi) p *= scale;
  }
  int size() const { return static_cast<int>(z.size()); }
  double second_moment() const {  // sum z^2 A: the fibre model's I
    double s = 0.0;
    for (int f = 0; f < size(); ++f) s += z[f] * z[f] * area[f];
    return s;
  }
};

/// The new state of one fibre after a strain increment.
struct FibreUpdate {
  double sigma = 0.0, tau = 0.0;      // Pa
  double plastic_increment = 0.0;     // d eps_p (equivalent)
  double plastic_work = 0.0;          // J/m^3 dissipated over the step
};

/// Elastic predictor and return onto sqrt(sigma^2 + 3 tau^2) = Y. Associated flow in the (sigma,
/// tau) plane gives sigma = sigma* / (1 + E dp / Y), tau = tau* / (1 + 3 G dp / Y); the consistency
/// condition is a scalar equation in dp, solved by bisection-safeguarded Newton. With tau = 0 it
/// reduces to the uniaxial return |sigma*| - E dp = Y(eps_p + dp). Pure.
inline FibreUpdate fibre_update(const StrengthParameters& s, double E, double G, double sigma, double tau,
                                double d_eps, double d_gamma, double eps_p, double w_p, double dt) {
  FibreUpdate out;
  const double st = sigma + E * d_eps, tt = tau + G * d_gamma;
  out.sigma = st;
  out.tau = tt;
  if (!s.plastic()) return out;
  const double inv_dt = dt > 0.0 ? 1.0 / dt : 0.0;
  auto Y = [&](double dp) { return flow_stress(s, eps_p + dp, dp * inv_dt, w_p); };
  const double y0 = Y(0.0);
  const double q_trial = std::sqrt(st * st + 3.0 * tt * tt);
  if (q_trial <= y0) return out;
  // g(dp) = q(dp) - Y(dp), q(dp) = sqrt((st / (1 + E dp / Y))^2 + 3 (tt / (1 + 3 G dp / Y))^2): g(0) > 0
  // and g falls with dp; the uniaxial (tau = 0) answer with the smaller modulus bounds it above.
  auto g = [&](double dp) {
    const double y = Y(dp);
    const double a = st / (1.0 + E * dp / y), c = tt / (1.0 + 3.0 * G * dp / y);
    return std::sqrt(a * a + 3.0 * c * c) - y;
  };
  double lo = 0.0, hi = q_trial / std::min(E, 3.0 * G);
  double dp = (q_trial - y0) / (tt == 0.0 ? E : std::min(E, 3.0 * G));
  if (!(dp > lo && dp < hi)) dp = 0.5 * (lo + hi);
  const double tol = 1e-13 * q_trial;
  for (int it = 0; it < 80; ++it) {
    const double gv = g(dp);
    if (std::abs(gv) <= tol) break;
    if (gv > 0.0) lo = dp; else hi = dp;
    const double e = 1e-7 * std::max(dp, 1e-14);
    const double slope = (g(dp + e) - gv) / e;
    double next = slope < 0.0 ? dp - gv / slope : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (hi - lo <= 1e-15 * hi) { dp = next; break; }
    dp = next;
  }
  const double y = Y(dp);
  out.sigma = st / (1.0 + E * dp / y);
  out.tau = tt / (1.0 + 3.0 * G * dp / y);
  out.plastic_increment = dp;
  // Plastic strain increments dp (sigma / Y, 3 tau / Y) at the end stress, and the work on them at
  // the step's mean stress: the same trapezoidal rule as the beam's internal work, so the total
  // work of a fibre is split exactly into (elastic energy change) + (plastic work).
  out.plastic_work = 0.5 * ((sigma + out.sigma) * out.sigma + 3.0 * (tau + out.tau) * out.tau) * dp / y;
  return out;
}

}  // namespace sphimpact

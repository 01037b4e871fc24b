#pragma once
// Strength models (J2 / von Mises plasticity) as pure functions of one material point.
//
// Flow stress laws (all stresses Pa, plastic strain rates 1/s):
//   perfectly plastic / linear isotropic hardening:  Y = (sigma0 + H eps_p) * R(epsdot_p)
//     optional Cowper-Symonds rate factor R = 1 + (epsdot_p / D)^(1/q)  (D = 0: rate independent)
//   Johnson-Cook:  Y = (A + B eps_p^n) (1 + C ln max(epsdot_p / epsdot_0, 1)) (1 - T*^m),
//     T* = (T - T_room) / (T_melt - T_room) clamped to [0, 1], T = T_room + beta w_p / c_p
//     (adiabatic heating by the fraction beta, Taylor-Quinney, of the specific plastic work w_p).
//
// Return mapping: radial return of the Jaumann-rate trial deviator onto the yield surface,
//   sigma_eq(S*) = sqrt(3/2 S*:S*),  f(dp) = sigma_eq* - 3 G dp - Y(eps_p + dp, dp / dt) = 0,
// solved for the plastic strain increment dp by a bracketed Newton iteration (the rate laws make
// Y depend on dp itself, so the one-shot formula of perfect plasticity is only the first guess).
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "sphimpact/materials/ParameterChecks.h"

namespace sphimpact {

enum class StrengthKind { Elastic, J2, JohnsonCook };

/// Parameters of the strength model (SI). Validated once at set-up: errors name the parameter.
struct StrengthParameters {
  StrengthKind kind = StrengthKind::Elastic;
  double yield_stress = 0.0;       // Pa, sigma0 (J2) or A (Johnson-Cook)
  double hardening_modulus = 0.0;  // Pa, H = dY/d eps_p (J2, linear isotropic)
  double cs_d = 0.0;               // 1/s, Cowper-Symonds D (0: rate independent)
  double cs_q = 0.0;               // -, Cowper-Symonds q
  double jc_b = 0.0, jc_n = 1.0, jc_c = 0.0;  // Pa, -, -
  double jc_reference_rate = 1.0;  // 1/s, epsdot_0
  double jc_m = 1.0;               // thermal softening exponent
  double room_temperature = 293.0; // K
  double melt_temperature = 0.0;   // K (0: no thermal softening)
  double specific_heat = 0.0;      // J/(kg K) (0: no thermal softening)
  double taylor_quinney = 0.9;     // fraction of plastic work turned into heat

  bool plastic() const { return kind != StrengthKind::Elastic; }
  /// v(name, member) for every member: the one list a checkpoint writes and reads by name.
  template <class V>
  void for_each_field(V&& v) {
    v("kind", kind); v("yield_stress", yield_stress); v("hardening_modulus", hardening_modulus);
    v("cowper_symonds_d", cs_d); v("cowper_symonds_q", cs_q); v("jc_b", jc_b); v("jc_n", jc_n); v("jc_c", jc_c);
    v("jc_reference_rate", jc_reference_rate); v("jc_m", jc_m); v("room_temperature", room_temperature);
    v("melt_temperature", melt_temperature); v("specific_heat", specific_heat); v("taylor_quinney", taylor_quinney);
  }

  void validate() const {
    auto bad = [](const std::string& what) { throw std::invalid_argument(what); };
    const auto pos = require_positive;
    const auto nonneg = require_nonnegative;
    if (kind == StrengthKind::Elastic) return;
    pos(yield_stress, "yield_stress", "Pa");
    if (kind == StrengthKind::J2) {
      nonneg(hardening_modulus, "hardening_modulus", "Pa");
      nonneg(cs_d, "cowper_symonds_d", "1/s");
      if (cs_d > 0.0) pos(cs_q, "cowper_symonds_q", "(dimensionless)");
    } else {
      nonneg(jc_b, "jc_b", "Pa");
      pos(jc_n, "jc_n", "(dimensionless)");
      nonneg(jc_c, "jc_c", "(dimensionless)");
      pos(jc_reference_rate, "jc_reference_rate", "1/s");
      pos(jc_m, "jc_m", "(dimensionless)");
      pos(room_temperature, "room_temperature", "K");
      nonneg(specific_heat, "specific_heat", "J/(kg K)");
      if (melt_temperature != 0.0 && !(melt_temperature > room_temperature))
        bad("melt_temperature must exceed room_temperature (or be 0: no softening), got " +
            std::to_string(melt_temperature) + " K");
      if (!(taylor_quinney >= 0.0 && taylor_quinney <= 1.0))
        bad("taylor_quinney must lie in [0, 1], got " + std::to_string(taylor_quinney));
    }
  }
};

/// Homologous temperature T* = (T - T_room) / (T_melt - T_room) in [0, 1], with the temperature
/// rise of adiabatic heating T = T_room + beta w_p / c_p (w_p specific plastic work, J/kg); 0 when
/// the strength has no melt temperature or specific heat.
inline double homologous_temperature(const StrengthParameters& s, double w_p) {
  if (!(s.melt_temperature > 0.0 && s.specific_heat > 0.0)) return 0.0;
  const double T = s.room_temperature + s.taylor_quinney * w_p / s.specific_heat;
  return std::clamp((T - s.room_temperature) / (s.melt_temperature - s.room_temperature), 0.0, 1.0);
}

/// Flow stress Y (Pa) at equivalent plastic strain eps_p, its rate (1/s) and specific plastic
/// work w_p (J/kg, for Johnson-Cook adiabatic heating).
inline double flow_stress(const StrengthParameters& s, double eps_p, double rate, double w_p) {
  if (s.kind == StrengthKind::J2) {
    double y = s.yield_stress + s.hardening_modulus * eps_p;
    if (s.cs_d > 0.0 && rate > 0.0) y *= 1.0 + std::pow(rate / s.cs_d, 1.0 / s.cs_q);
    return y;
  }
  if (s.kind == StrengthKind::JohnsonCook) {
    double y = s.yield_stress + (eps_p > 0.0 ? s.jc_b * std::pow(eps_p, s.jc_n) : 0.0);
    if (s.jc_c > 0.0) y *= 1.0 + s.jc_c * std::log(std::max(rate / s.jc_reference_rate, 1.0));
    if (s.melt_temperature > 0.0 && s.specific_heat > 0.0) y *= 1.0 - std::pow(homologous_temperature(s, w_p), s.jc_m);
    return y;
  }
  return std::numeric_limits<double>::infinity();
}

/// von Mises equivalent stress of a deviator, Pa.
inline double von_mises(const Eigen::Matrix3d& S) { return std::sqrt(1.5 * S.cwiseProduct(S).sum()); }

/// Result of one radial return.
struct ReturnResult {
  double plastic_increment = 0.0;  // d eps_p over the step
  double flow_stress = 0.0;        // Y at the end of the step, Pa
};

/// Radial return of the trial deviator S (in place) for shear modulus G over dt, from plastic
/// strain eps_p and specific plastic work w_p. Pure.
inline ReturnResult radial_return(const StrengthParameters& s, double G, double dt, double eps_p, double w_p,
                                  Eigen::Matrix3d& S) {
  ReturnResult out;
  if (!s.plastic()) return out;
  const double q_trial = von_mises(S);
  const double inv_dt = dt > 0.0 ? 1.0 / dt : 0.0;
  auto Y = [&](double dp) { return flow_stress(s, eps_p + dp, dp * inv_dt, w_p); };
  const double y0 = Y(0.0);
  if (q_trial <= y0) {
    out.flow_stress = y0;
    return out;
  }
  // f(dp) = q_trial - 3 G dp - Y(dp) decreases (Y grows with dp for hardening and rate laws;
  // thermal softening can make Y fall, but never faster than 3G in any sane material), f(0) > 0,
  // and f(q_trial / 3G) <= 0 because Y >= 0: a bracket [lo, hi] exists. Newton with a numerical
  // slope, falling back to bisection when a step leaves the bracket.
  double lo = 0.0, hi = q_trial / (3.0 * G);
  double dp = (q_trial - y0) / (3.0 * G + std::max(s.hardening_modulus, 0.0));
  dp = std::min(dp, hi);
  const double tol = 1e-13 * q_trial;
  for (int it = 0; it < 60; ++it) {
    const double f = q_trial - 3.0 * G * dp - Y(dp);
    if (std::abs(f) <= tol) break;
    if (f > 0.0) lo = dp; else hi = dp;
    const double e = 1e-7 * std::max(dp, 1e-12);
    const double slope = (-3.0 * G * e - (Y(dp + e) - Y(dp))) / e;
    double next = slope < 0.0 ? dp - f / slope : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (hi - lo <= 1e-15 * std::max(hi, 1e-30)) { dp = next; break; }
    dp = next;
  }
  const double y = Y(dp);
  S *= y / q_trial;  // radial: same direction, on the surface sigma_eq = Y
  out.plastic_increment = dp;
  out.flow_stress = y;
  return out;
}

}  // namespace sphimpact

#pragma once
// Coulomb friction of a penalty contact (particles of two bodies, the faces of a broken bond, a
// particle on a rigid wall): a regularised stick-slip law. With v_t the tangential velocity of i
// relative to its partner and s = |v_t|, the tangential force on i is F_t = -f(s) v_t / s,
//   f(s) = c s                              for s <= s* = mu_s F_n / c  (stick),
//   f(s) = mu(s - s*) F_n                   for s >  s*                 (slip),
//   mu(w) = mu_k + (mu_s - mu_k) exp(-d w),
// F_n >= 0 the pair's normal (penalty) force, mu_s and mu_k the static and kinetic coefficients and
// d (s/m) the decay of mu with slip speed (LS-DYNA's exponential decay, its DC). f is continuous
// (c s* = mu_s F_n) and never above mu_s F_n: Coulomb's bound.
// The stick branch is a viscous damper: a true stick needs a tangential spring per pair, carried
// across list rebuilds; the damper lets a stuck pair creep at s = |F_t| / c <= s* instead, with
//   c = 2 zeta sqrt(k_n m_ij),   k_n = k A / r_c (the pair's normal spring),
//   m_ij = m_i m_j / (m_i + m_j) (m_i for a rigid wall),
// zeta the fraction of critical damping of the normal spring: a stuck pair's relative tangential
// motion decays at the rate 2 zeta omega_n, which the time step (resolving omega_n already) keeps
// stable for zeta up to about 1 per partner. Slip is counted from s*, not from 0, so that the creep
// of a stuck pair does not lower its coefficient: a load up to mu_s F_n holds whatever the creep.
// The force is odd in v_t and f symmetric in i and j, so the pairs exchange tangential momentum
// exactly; and F_t . v_t <= 0: friction only dissipates, at the rate -F_t . v_t.
#include <algorithm>
#include <cmath>

namespace sphimpact {

struct Friction {
  double mu_static = 0.0;   // mu_s, the coefficient at rest (dimensionless)
  double mu_kinetic = 0.0;  // mu_k, the coefficient at fast slip, <= mu_s
  double decay = 0.0;       // d, s/m
  double damping = 0.0;     // zeta, of the normal spring's critical damping
  bool active() const { return mu_static > 0.0; }
  /// mu at a slip speed w (m/s) beyond the stick branch's.
  double coefficient(double w) const { return mu_kinetic + (mu_static - mu_kinetic) * std::exp(-decay * w); }
  /// f(s) / s >= 0, so that F_t = -(f / s) v_t, for normal force F_n (N; 2D N/m), normal stiffness
  /// k_n (N/m; 2D N/m^2), the pair's reduced mass m (kg; 2D kg/m) and slip speed s > 0 (m/s).
  double factor(double normal, double stiffness, double mass, double s) const {
    const double c = 2.0 * damping * std::sqrt(stiffness * mass);
    const double stick = mu_static * normal;  // c s*
    if (c * s <= stick) return c;
    return coefficient(s - stick / c) * normal / s;
  }
};

}  // namespace sphimpact

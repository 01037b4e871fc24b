#pragma once
// Coulomb friction of a penalty contact (particles of two bodies, the faces of a broken bond, a
// particle on a rigid wall): a regularised stick-slip law. With v_t the tangential velocity of i
// relative to its partner and s = |v_t|, the tangential force on i is
//   F_t = -min(c s, mu(s) F_n) v_t / s,      mu(s) = mu_k + (mu_s - mu_k) exp(-d s),
// F_n >= 0 the pair's normal (penalty) force, mu_s and mu_k the static and kinetic coefficients and
// d (s/m) the decay of mu with slip speed (LS-DYNA's exponential decay, its DC).
// Sliding (c s >= mu F_n) it is Coulomb's law, mu F_n against the slip. The stick branch is a
// viscous damper: a true stick needs a tangential spring per pair, carried across list rebuilds;
// the damper lets a stuck pair creep at s = |F_t| / c instead, which the coefficient
//   c = 2 zeta sqrt(k_n m_ij),   k_n = k A / r_c (the pair's normal spring),
//   m_ij = m_i m_j / (m_i + m_j) (m_i for a rigid wall)
// keeps small: a stuck pair's relative tangential motion decays at the rate 2 zeta omega_n, zeta
// the fraction of critical damping of the normal spring, whose frequency omega_n the time step
// already resolves (so the explicit damper is stable for zeta up to about 1 per partner).
// The force is odd in v_t and its factor symmetric in i and j: the pairs exchange tangential
// momentum exactly; and F_t . v_t <= 0, so friction only dissipates, at the rate -F_t . v_t.
#include <algorithm>
#include <cmath>

namespace sphimpact {

struct Friction {
  double mu_static = 0.0;   // mu_s, the coefficient at rest (dimensionless)
  double mu_kinetic = 0.0;  // mu_k, the coefficient at fast slip, <= mu_s
  double decay = 0.0;       // d, s/m
  double damping = 0.0;     // zeta, of the normal spring's critical damping
  bool active() const { return mu_static > 0.0; }
  /// mu at slip speed s (m/s).
  double coefficient(double s) const { return mu_kinetic + (mu_static - mu_kinetic) * std::exp(-decay * s); }
  /// f >= 0 with F_t = -f v_t, for normal force F_n (N; 2D N/m), normal stiffness k_n (N/m; 2D
  /// N/m^2), the pair's reduced mass m (kg; 2D kg/m) and slip speed s > 0.
  double factor(double normal, double stiffness, double mass, double s) const {
    return std::min(2.0 * damping * std::sqrt(stiffness * mass), coefficient(s) * normal / s);
  }
};

}  // namespace sphimpact

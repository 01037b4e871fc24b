#pragma once
// Material parameters of a solid body: elastic constants, equation of state and strength model.
// The update of one material point by these parameters is in MaterialUpdate.h.
#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>
#include <string>

#include "sphimpact/fracture/FailureCriteria.h"
#include "sphimpact/materials/EquationOfState.h"
#include "sphimpact/materials/ParameterChecks.h"
#include "sphimpact/materials/Strength.h"

namespace sphimpact {

// The 2D kinds of the material update. Axisymmetric: the zz slot is the hoop direction, its rate
// L_zz = v_r / r given with L, and the density is the true one (mass per radian / volume per radian).
enum class PlaneKind { Strain, Stress, Axisymmetric };
enum class EosKind { Linear, MieGruneisen };

/// Material of a body (SI): elastic constants, EOS and strength. Validated once at set-up: every
/// error names the parameter and its allowed range.
struct MaterialParameters {
  double density = 0.0;        // kg/m^3, reference density rho0
  double youngs_modulus = 0.0; // Pa
  double poisson_ratio = 0.0;  // -
  EosKind eos = EosKind::Linear;
  double mg_sound_speed = 0.0; // m/s, Mie-Grueneisen C (0: use the bulk sound speed sqrt(K/rho0))
  double mg_slope = 0.0;       // Mie-Grueneisen S
  double mg_gamma = 0.0;       // Mie-Grueneisen Gamma0
  StrengthParameters strength; // elastic (default), J2 or Johnson-Cook
  FailureParameters failure;   // pair damage: none (default) or a criterion by name

  /// v(name, member) for every member, the strength's and the failure criterion's under their
  /// prefixes: the one list a checkpoint writes and reads by name.
  template <class V>
  void for_each_field(V&& v) {
    v("density", density); v("youngs_modulus", youngs_modulus); v("poisson_ratio", poisson_ratio); v("eos", eos);
    v("mg_sound_speed", mg_sound_speed); v("mg_slope", mg_slope); v("mg_gamma", mg_gamma);
    strength.for_each_field([&](const char* name, auto& x) { v((std::string("strength/") + name).c_str(), x); });
    failure.for_each_field([&](const char* name, auto& x) { v((std::string("failure/") + name).c_str(), x); });
  }

  double shear_modulus() const { return youngs_modulus / (2.0 * (1.0 + poisson_ratio)); }
  double bulk_modulus() const { return youngs_modulus / (3.0 * (1.0 - 2.0 * poisson_ratio)); }
  /// Longitudinal (dilatational) wave speed in 3D / plane strain, m/s.
  double longitudinal_speed() const {
    return std::sqrt((bulk_modulus() + 4.0 / 3.0 * shear_modulus()) / density);
  }

  void validate() const {
    auto bad = [](const std::string& what) { throw std::invalid_argument(what); };
    require_positive(density, "density", "kg/m^3");
    require_positive(youngs_modulus, "youngs_modulus", "Pa");
    if (!(poisson_ratio > -1.0 && poisson_ratio < 0.5))
      bad("poisson_ratio must lie in (-1, 0.5), got " + std::to_string(poisson_ratio));
    if (eos == EosKind::MieGruneisen && !(mg_sound_speed >= 0.0 && std::isfinite(mg_slope) &&
                                          std::isfinite(mg_gamma)))
      bad("Mie-Grueneisen parameters must be finite with sound speed >= 0 m/s");
    strength.validate();
    failure.validate();
  }
};

/// Call f with the equation-of-state value type of a material (resolved once per body, so the
/// particle loop inside f is compiled for that EOS).
template <class F>
decltype(auto) with_eos(const MaterialParameters& m, F&& f) {
  if (m.eos == EosKind::MieGruneisen) {
    const double C = m.mg_sound_speed > 0.0 ? m.mg_sound_speed : std::sqrt(m.bulk_modulus() / m.density);
    return f(MieGruneisenEos{m.density, C, m.mg_slope, m.mg_gamma});
  }
  return f(LinearEos{m.density, m.bulk_modulus()});
}

}  // namespace sphimpact

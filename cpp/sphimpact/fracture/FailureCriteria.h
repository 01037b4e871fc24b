#pragma once
// Failure criteria of pair damage, as pure laws of one material point or one bond.
//
// A criterion gives a failure indicator psi >= 0 that reaches 1 at the onset of failure:
//   plastic_strain     psi = eps_p / eps_f
//   johnson_cook       psi = D = sum d eps_p / eps_f(eta, epsdot_p, T*)   (a state, accumulated)
//                      eps_f = (D1 + D2 exp(D3 eta)) (1 + D4 ln max(epsdot_p / epsdot_0, 1)) (1 + D5 T*)
//                      eta = sigma_m / sigma_eq, positive in tension (sigma_m = -p)
//   principal_stress   psi = sigma_1 / sigma_f       (largest principal Cauchy stress)
//   principal_strain   psi = eps_1 / eps_f           (largest principal engineering strain, stretch - 1)
//   stretch            psi = s / s_c, s = r / r0 - 1 (a bond's own stretch; brittle)
// After onset a bond softens from f = 1 to f = 0: at once, or, with a fracture energy G_c, so that
// the traction it carries falls linearly to 0 over a crack opening w_c. A bond of unit area would
// take w_c = 2 G_c / t_onset (softening_opening, t_onset the traction at onset); in a run each bond
// takes its share of a crack's area (BondLaw.h's bond_softening_width, Bonds::set_crack_areas), so
// that the bonds a straight crack cuts dissipate G_c per unit area whatever its direction and the
// particle spacing.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "sphimpact/materials/ParameterChecks.h"

namespace sphimpact {

enum class FailureKind { None, PlasticStrain, JohnsonCook, PrincipalStress, PrincipalStrain, Stretch };

/// One row per criterion: its name (the binding's keyword, `fracture.CRITERIA` and the case tables'
/// choices are made from it), the FailureParameters members it reads by their keyword names, and a
/// one-line description. Adding a criterion: a FailureKind entry, a row here, its check in
/// `FailureParameters::validate` and its indicator below.
struct FailureCriterionInfo {
  FailureKind kind;
  const char* name;
  const char* parameters;  // keyword names, space-separated
  const char* doc;
};

inline constexpr FailureCriterionInfo failure_criterion_table[] = {
    {FailureKind::None, "none", "", "no failure"},
    {FailureKind::PlasticStrain, "plastic_strain", "failure_strain fracture_energy bond_ends nonlocal_radius erosion_sound_speed_ratio",
     "fails where the equivalent plastic strain reaches failure_strain"},
    {FailureKind::JohnsonCook, "johnson_cook", "jc_d1 jc_d2 jc_d3 jc_d4 jc_d5 jc_reference_rate fracture_energy bond_ends nonlocal_radius erosion_sound_speed_ratio",
     "Johnson-Cook damage D = sum d eps_p / eps_f(triaxiality, rate, T*) fails at 1"},
    {FailureKind::PrincipalStress, "principal_stress", "failure_stress fracture_energy nonlocal_radius erosion_sound_speed_ratio",
     "fails where the largest principal stress reaches failure_stress"},
    {FailureKind::PrincipalStrain, "principal_strain", "failure_strain fracture_energy nonlocal_radius erosion_sound_speed_ratio",
     "fails where the largest principal engineering strain reaches failure_strain"},
    {FailureKind::Stretch, "stretch", "critical_stretch fracture_energy erosion_sound_speed_ratio",
     "a bond fails where its own stretch (r - r0) / r0 reaches critical_stretch (brittle)"},
};

/// The parameters the criteria read, by keyword: SI unit ("" for dimensionless) and meaning.
struct FailureParameterInfo {
  const char* name;
  const char* unit;
  const char* doc;
};

inline constexpr FailureParameterInfo failure_parameter_table[] = {
    {"failure_strain", "", "eps_f of plastic_strain and principal_strain"},
    {"failure_stress", "Pa", "sigma_f of principal_stress"},
    {"critical_stretch", "", "s_c of stretch"},
    {"jc_d1", "", "Johnson-Cook failure D1"},
    {"jc_d2", "", "Johnson-Cook failure D2"},
    {"jc_d3", "", "Johnson-Cook failure D3 (triaxiality)"},
    {"jc_d4", "", "Johnson-Cook failure D4 (rate)"},
    {"jc_d5", "", "Johnson-Cook failure D5 (temperature)"},
    {"jc_reference_rate", "1/s", "epsdot_0 of Johnson-Cook failure"},
    {"fracture_energy", "J/m^2", "G_c of the bonds' cohesive softening (0: break at once)"},
    {"bond_ends", "", "how a bond reads a state criterion: 'mean' of its ends or 'max' (the more strained end)"},
    {"nonlocal_radius", "m", "R of the nonlocal average of the state a bond's onset reads (0: local; at least 2 dx)"},
    {"erosion_sound_speed_ratio", "", "a point whose sound speed passes this multiple of its material's fails (0: never; > 1)"},
};

inline const char* failure_kind_name(FailureKind k) {
  for (const FailureCriterionInfo& c : failure_criterion_table)
    if (c.kind == k) return c.name;
  return "none";
}

/// The criterion named `name` ("none" for no failure); a one-line error listing the names otherwise.
inline FailureKind failure_kind_from_name(const std::string& name) {
  std::string allowed;
  for (const FailureCriterionInfo& c : failure_criterion_table) {
    if (name == c.name) return c.kind;
    allowed += (allowed.empty() ? "" : ", ") + std::string(c.name);
  }
  throw std::invalid_argument("failure_criterion must be one of " + allowed + ", got '" + name + "'");
}

/// Parameters of a body's failure criterion (SI). Validated once at set-up: errors name the parameter.
struct FailureParameters {
  FailureKind kind = FailureKind::None;
  double failure_strain = 0.0;     // -, eps_f of plastic_strain and principal_strain
  double failure_stress = 0.0;     // Pa, sigma_f of principal_stress
  double critical_stretch = 0.0;   // -, s_c of stretch
  double jc_d1 = 0.0, jc_d2 = 0.0, jc_d3 = 0.0, jc_d4 = 0.0, jc_d5 = 0.0;  // -, Johnson-Cook D1..D5
  double jc_reference_rate = 1.0;  // 1/s, epsdot_0 of Johnson-Cook failure
  double fracture_energy = 0.0;    // J/m^2, G_c: 0 breaks a bond at once at onset
  // How a bond reads a state criterion (plastic_strain, johnson_cook) of its two ends: false, their
  // mean; true, the more strained end (a material point that failed breaks all its bonds, as a
  // finite-element code erodes a failed element; a one-particle band then separates).
  bool bond_max_end = false;
  // m, R of the nonlocal average (NonlocalAverage.h) of the state that starts a bond failing: a
  // material length that keeps a localising band from thinning with the spacing. 0: local.
  double nonlocal_radius = 0.0;
  // -, a material point whose sound speed exceeds this multiple of its material's longitudinal
  // speed has a runaway state (a family near degenerate before its last bonds broke): it fails, as
  // a finite-element code erodes a distorted element that would stall the time step. 0: never.
  double erosion_sound_speed_ratio = 0.0;

  bool active() const { return kind != FailureKind::None; }
  /// v(name, member) for every member: the one list a checkpoint writes and reads by name.
  template <class V>
  void for_each_field(V&& v) {
    v("kind", kind); v("failure_strain", failure_strain); v("failure_stress", failure_stress);
    v("critical_stretch", critical_stretch); v("jc_d1", jc_d1); v("jc_d2", jc_d2); v("jc_d3", jc_d3);
    v("jc_d4", jc_d4); v("jc_d5", jc_d5); v("jc_reference_rate", jc_reference_rate);
    v("fracture_energy", fracture_energy); v("bond_max_end", bond_max_end); v("nonlocal_radius", nonlocal_radius);
    v("erosion_sound_speed_ratio", erosion_sound_speed_ratio);
  }
  bool state_criterion() const { return kind == FailureKind::PlasticStrain || kind == FailureKind::JohnsonCook; }

  void validate() const {
    switch (kind) {
      case FailureKind::None: return;
      case FailureKind::PlasticStrain:
      case FailureKind::PrincipalStrain: require_positive(failure_strain, "failure_strain", "(dimensionless)"); break;
      case FailureKind::PrincipalStress: require_positive(failure_stress, "failure_stress", "Pa"); break;
      case FailureKind::Stretch: require_positive(critical_stretch, "critical_stretch", "(dimensionless)"); break;
      case FailureKind::JohnsonCook:
        for (double d : {jc_d1, jc_d2, jc_d3, jc_d4, jc_d5})
          if (!std::isfinite(d)) throw std::invalid_argument("jc_d1..jc_d5 must be finite");
        if (!(jc_d1 + jc_d2 > 0.0))
          throw std::invalid_argument("jc_d1 + jc_d2 (the failure strain at zero triaxiality) must be > 0, got " +
                                      std::to_string(jc_d1 + jc_d2));
        require_positive(jc_reference_rate, "jc_reference_rate", "1/s");
        break;
    }
    require_nonnegative(fracture_energy, "fracture_energy", "J/m^2");
    require_nonnegative(nonlocal_radius, "nonlocal_radius", "m");
    if (!(erosion_sound_speed_ratio == 0.0 || (erosion_sound_speed_ratio > 1.0 && std::isfinite(erosion_sound_speed_ratio))))
      throw std::invalid_argument("erosion_sound_speed_ratio must be 0 (never) or a finite value > 1, got " +
                                  std::to_string(erosion_sound_speed_ratio));
    if (nonlocal_radius > 0.0 && kind == FailureKind::Stretch)
      throw std::invalid_argument("nonlocal_radius needs a criterion of the material point's state (not stretch, a "
                                  "bond's own), got " + std::to_string(nonlocal_radius) + " m");
    if (bond_max_end && !state_criterion())
      throw std::invalid_argument("bond_ends 'max' needs criterion plastic_strain or johnson_cook, got " +
                                  std::string(failure_kind_name(kind)));
  }
};

/// Largest eigenvalue of a symmetric 3x3 tensor (a principal stress or strain). A tensor with no
/// in-plane-to-zz coupling (every 2D state) takes the closed form of its 2x2 block and zz.
inline double largest_principal(const Eigen::Matrix3d& symmetric) {
  const Eigen::Matrix3d& a = symmetric;
  if (a(0, 2) == 0.0 && a(1, 2) == 0.0) {
    const double mean = 0.5 * (a(0, 0) + a(1, 1)), half = 0.5 * (a(0, 0) - a(1, 1));
    return std::max(mean + std::sqrt(half * half + a(0, 1) * a(0, 1)), a(2, 2));
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(symmetric, Eigen::EigenvaluesOnly);
  return es.eigenvalues()(2);
}

/// Cauchy stress from the deviator S and the pressure p (positive in compression).
inline Eigen::Matrix3d cauchy_stress(const Eigen::Matrix3d& S, double p) {
  return S - p * Eigen::Matrix3d::Identity();
}

/// Stress triaxiality eta = sigma_m / sigma_eq, positive in tension; 0 where sigma_eq = 0 (no
/// plastic flow there, so Johnson-Cook damage does not grow whatever eta would be).
inline double triaxiality(const Eigen::Matrix3d& S, double p) {
  const double q = std::sqrt(1.5 * S.cwiseProduct(S).sum());
  return q > 0.0 ? -p / q : 0.0;
}

/// Largest principal engineering strain of a deformation gradient F: sqrt(largest eig(F^T F)) - 1.
inline double largest_principal_strain(const Eigen::Matrix3d& F) {
  return std::sqrt(std::max(largest_principal(F.transpose() * F), 0.0)) - 1.0;
}

/// A bond's stretch (r - r0) / r0 from its current and reference lengths.
inline double bond_stretch(double r, double r0) { return r / r0 - 1.0; }

/// Johnson-Cook failure strain at triaxiality eta, plastic strain rate (1/s) and homologous
/// temperature T* in [0, 1]; the rate term is floored at the reference rate as in the strength law.
inline double johnson_cook_failure_strain(const FailureParameters& f, double eta, double plastic_rate,
                                          double homologous_temperature) {
  const double rate_term = 1.0 + f.jc_d4 * std::log(std::max(plastic_rate / f.jc_reference_rate, 1.0));
  return (f.jc_d1 + f.jc_d2 * std::exp(f.jc_d3 * eta)) * rate_term * (1.0 + f.jc_d5 * homologous_temperature);
}

/// Johnson-Cook damage increment d eps_p / eps_f; a non-positive eps_f (outside the fit) fails at once.
inline double johnson_cook_damage_increment(const FailureParameters& f, double plastic_increment, double eta,
                                            double plastic_rate, double homologous_temperature) {
  if (!(plastic_increment > 0.0)) return 0.0;
  const double eps_f = johnson_cook_failure_strain(f, eta, plastic_rate, homologous_temperature);
  return eps_f > 0.0 ? plastic_increment / eps_f : 1.0;
}

/// The state of one material point that the particle criteria read.
struct FailurePoint {
  double plastic_strain = 0.0;          // eps_p
  double johnson_cook_damage = 0.0;     // D accumulated so far
  double largest_principal_stress = 0.0;  // Pa
  double largest_principal_strain = 0.0;  // -
};

/// Failure indicator psi of a material point (1 at onset); 0 for the bond-level stretch criterion.
inline double failure_indicator(const FailureParameters& f, const FailurePoint& s) {
  switch (f.kind) {
    case FailureKind::PlasticStrain: return s.plastic_strain / f.failure_strain;
    case FailureKind::JohnsonCook: return s.johnson_cook_damage;
    case FailureKind::PrincipalStress: return s.largest_principal_stress / f.failure_stress;
    case FailureKind::PrincipalStrain: return s.largest_principal_strain / f.failure_strain;
    case FailureKind::Stretch:
    case FailureKind::None: break;
  }
  return 0.0;
}

/// Crack opening (m) over which a bond softens linearly to full damage so that the work per unit
/// crack area is G_c, from the traction at onset (Pa); 0 (break at once) without G_c.
inline double softening_opening(double fracture_energy, double onset_traction) {
  return fracture_energy > 0.0 && onset_traction > 0.0 ? 2.0 * fracture_energy / onset_traction : 0.0;
}

/// Failure indicator of a bond: the point criteria on the mean state of its two ends (a pair law,
/// not either end's), the stretch criterion on the bond's own stretch.
inline double bond_failure_indicator(const FailureParameters& f, const FailurePoint& mean_state, double stretch) {
  return f.kind == FailureKind::Stretch ? stretch / f.critical_stretch : failure_indicator(f, mean_state);
}

/// Damage of a softening bond, never below its previous value. The bond's traction (1 - D) t follows
/// the linear cohesive law t_c(w) = t_0 (1 - w / w_c) of its opening w since onset, where t is the
/// traction the intact bond would carry now (the mean stress of its ends along it) and t_0 that at
/// onset: D = 1 - t_c / t where t exceeds t_c, 1 once w reaches w_c. Without a softening width
/// (no G_c, or no tension at onset) the bond breaks at once.
inline double cohesive_damage(double previous, double opening, double softening_width, double onset_traction,
                              double traction) {
  if (!(softening_width > 0.0) || opening >= softening_width) return 1.0;
  const double tc = onset_traction * (1.0 - std::max(opening, 0.0) / softening_width);
  const double d = traction > tc ? 1.0 - tc / traction : 0.0;
  return std::max(previous, std::clamp(d, 0.0, 1.0));
}

}  // namespace sphimpact

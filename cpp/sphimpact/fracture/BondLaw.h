#pragma once
// One bond's damage in a step, shared by both schemes' damage passes (TotalLagrangianDamage.cpp, UpdatedLagrangianDamage.cpp;
// internal to the solver): the per-particle inputs (Johnson-Cook damage, the indicator bound) and
// the bond's onset and cohesive softening. How a criterion reads a bond:
//   principal_stress  the normal stress n . sigma n of the mean Cauchy stress of its two ends along
//                     the current bond (its largest over directions is the point law's sigma_1);
//   principal_strain  the stretch of their mean deformation gradient along the reference bond
//                     (likewise the largest principal stretch; total-Lagrangian only, which has F);
//   plastic_strain, johnson_cook  the mean of its two ends (bond_max_end: the larger);
//   stretch           its own stretch r / R - 1.
// After onset: the cohesive law of FailureCriteria.h on the bond's opening since onset and its
// current normal traction, over an opening set at onset so that the bond dissipates G_c times its
// share of a crack's area (Bonds::set_crack_areas) whatever its direction and the spacing. D never
// decreases.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "sphimpact/fracture/FailureCriteria.h"
#include "sphimpact/fracture/NonlocalFailure.h"
#include "sphimpact/solver/FieldAccess.h"
#include "sphimpact/solver/SolverContext.h"

namespace sphimpact::detail {

// Cauchy stress of particle i as a 3x3 tensor (S - p I).
template <int Dim>
Eigen::Matrix3d cauchy_of(const ParticleStore<Dim>& p, std::size_t i) {
  return cauchy_stress(load_sym<Dim>(p.deviatoric_stress, p.n, i), p.pressure[i]);
}

// Deformation gradient of particle i as a 3x3 tensor (F_zz = 1 in 2D).
template <int Dim>
Eigen::Matrix3d deformation_of(const ParticleStore<Dim>& p, std::size_t i) {
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  F.topLeftCorner<Dim, Dim>() = load_mat<Dim>(p.deformation_gradient, p.n, i);
  return F;
}

// Per particle of a body with a criterion: Johnson-Cook damage advanced by the step's plastic
// strain, and the particle's own indicator, whose mean over a bond's two ends bounds the bond's
// (the largest principal stress and the largest stretch of F are convex), so that a bond whose
// ends are both far from failure costs a comparison.
template <int Dim>
void particle_failure_inputs(SolverContext<Dim>& c, double dt, std::vector<double>& indicator) {
  ParticleStore<Dim>& p = c.p;
  const std::int64_t LO = static_cast<std::int64_t>(c.owned_begin()), HI = static_cast<std::int64_t>(c.owned_end());
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = LO; ii < HI; ++ii) {  // on ranks: its own particles
    const std::size_t i = static_cast<std::size_t>(ii);
    const MaterialParameters& m = c.bodies[p.body[i]].material;
    const FailureParameters& f = m.failure;
    if (!f.active()) continue;
    if (f.kind == FailureKind::JohnsonCook) {
      const double rate = p.plastic_strain_rate[i];
      const double eta = triaxiality(load_sym<Dim>(p.deviatoric_stress, p.n, i), p.pressure[i]);
      p.johnson_cook_damage[i] += johnson_cook_damage_increment(
          f, rate * dt, eta, rate, homologous_temperature(m.strength, p.plastic_work[i]));
    }
    FailurePoint s;
    s.plastic_strain = p.plastic_strain[i];
    s.johnson_cook_damage = p.johnson_cook_damage[i];
    if (f.kind == FailureKind::PrincipalStress) s.largest_principal_stress = largest_principal(cauchy_of(p, i));
    if (f.kind == FailureKind::PrincipalStrain) s.largest_principal_strain = largest_principal_strain(deformation_of(p, i));
    indicator[i] = failure_indicator(f, s);
  }
}

/// The evolving state of one bond (its entries in the scheme's per-bond arrays).
struct BondState {
  double& damage;          // D
  double& onset_length;    // m, the bond's length at onset (0 before)
  double& onset_traction;  // Pa, its normal traction at onset
  double& softening_width; // m, the opening over which it softens to broken (0: breaks at once)
  double crack_area;       // m^2, its share of a crack's area (Bonds::set_crack_areas)
};

// The opening (m) over which a bond softens so that it dissipates G_c times its crack area a:
// with its force along itself falling linearly from F_onset (N; per metre of depth in 2D, per
// radian for a body of revolution), its work is F_onset w / 2. 0 (break at once) without G_c or
// without tension at onset.
inline double bond_softening_width(double fracture_energy, double crack_area, double onset_traction,
                                   double onset_force) {
  return fracture_energy > 0.0 && onset_traction > 0.0 && onset_force > 0.0
             ? 2.0 * fracture_energy * crack_area / onset_force : 0.0;
}

// Whether bond (i, j) may fail at all: a bond between two particles whose motion is imposed (fixed
// or prescribed: a grip) never does, their strain being the boundary condition's.
template <int Dim>
bool bond_can_fail(const ParticleStore<Dim>& p, std::size_t i, std::size_t j) {
  return p.kind[i] == static_cast<int>(ParticleKind::Free) || p.kind[j] == static_cast<int>(ParticleKind::Free);
}

// Whether a bond not yet at onset can reach it this step: a comparison, before anything of the
// bond is loaded (most bonds of a body are far from failure at most steps).
inline bool bond_may_fail(const FailureParameters& f, bool softening, double indicator_i, double indicator_j) {
  if (f.bond_max_end) return softening || std::max(indicator_i, indicator_j) >= 1.0;
  return softening || f.kind == FailureKind::Stretch || 0.5 * (indicator_i + indicator_j) >= 1.0;
}

// The bond's damage after the step (>= its damage before; unchanged before onset), for a bond that
// bond_may_fail. xij = x_i - x_j, R its reference length, Xij = X_i - X_j (principal_strain only).
// Sets the onset state where the bond reaches its criterion: onset_force() gives the magnitude of
// the pair's stress force along the bond (N), which sets its softening width (bond_softening_width).
// nonlocal: the averaged state that a body with a nonlocal_radius reads for the onset (null:
// local); the softening after onset follows the bond's own traction either way.
template <int Dim, class OnsetForce>
double bond_damage(const FailureParameters& f, const ParticleStore<Dim>& p, std::size_t i, std::size_t j,
                   const Vec<Dim>& xij, double R, const Vec<Dim>& Xij, BondState s, const OnsetForce& onset_force,
                   const NonlocalFailure<Dim>* nonlocal = nullptr) {
  const bool softening = s.onset_length > 0.0;
  const double r = xij.norm();
  const Eigen::Matrix3d sigma = 0.5 * (cauchy_of(p, i) + cauchy_of(p, j));
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  if (r > 0.0) n.head<Dim>() = xij / r;
  const double traction = n.dot(sigma * n);
  if (!softening) {
    // The state the onset reads: the ends' own, or their averages where the body has a nonlocal radius.
    const bool averaged = nonlocal && nonlocal->averages(i);
    FailurePoint mean;
    if (averaged) {
      const double zi = nonlocal->state[i], zj = nonlocal->state[j];
      mean.plastic_strain = mean.johnson_cook_damage = f.bond_max_end ? std::max(zi, zj) : 0.5 * (zi + zj);
    } else if (f.bond_max_end) {
      mean.plastic_strain = std::max(p.plastic_strain[i], p.plastic_strain[j]);
      mean.johnson_cook_damage = std::max(p.johnson_cook_damage[i], p.johnson_cook_damage[j]);
    } else {
      mean.plastic_strain = 0.5 * (p.plastic_strain[i] + p.plastic_strain[j]);
      mean.johnson_cook_damage = 0.5 * (p.johnson_cook_damage[i] + p.johnson_cook_damage[j]);
    }
    mean.largest_principal_stress = averaged && f.kind == FailureKind::PrincipalStress
                                        ? n.dot((0.5 * (nonlocal->tensor[i] + nonlocal->tensor[j])) * n)
                                        : traction;
    if (f.kind == FailureKind::PrincipalStrain) {
      Eigen::Vector3d N0 = Eigen::Vector3d::Zero();
      N0.head<Dim>() = Xij / Xij.norm();
      const Eigen::Matrix3d Fi = averaged ? nonlocal->tensor[i] : deformation_of(p, i);
      const Eigen::Matrix3d Fj = averaged ? nonlocal->tensor[j] : deformation_of(p, j);
      mean.largest_principal_strain = (0.5 * (Fi + Fj) * N0).norm() - 1.0;
    }
    if (bond_failure_indicator(f, mean, bond_stretch(r, R)) < 1.0) return s.damage;
    s.onset_length = r;
    s.onset_traction = std::max(traction, 0.0);
    // onset_force() only where the width needs it (it loads the pair's stress inputs and gradient).
    s.softening_width = f.fracture_energy > 0.0 && s.onset_traction > 0.0
                            ? bond_softening_width(f.fracture_energy, s.crack_area, s.onset_traction, onset_force())
                            : 0.0;
  }
  return cohesive_damage(s.damage, r - s.onset_length, s.softening_width, s.onset_traction, traction);
}

// Breaks the remaining bonds of every particle whose family no longer spans the plane (or space),
// which cannot give a gradient: serially, in index order, and again while the bonds so broken leave
// their other ends' families degenerate in turn. changed_row(i): whether a bond of particle i
// changed since the last check (the scheme's per-bond flags, cleared by clear_changed() after each
// round); degenerate(i): whether i, with a changed bond, is degenerate (it may keep what it
// computes, e.g. B0); break_row(i): break i's remaining bonds, flagging them changed.
template <class ChangedRow, class Degenerate, class ClearChanged, class BreakRow>
void break_degenerate_families(std::size_t n, std::vector<std::uint8_t>& flags, const ChangedRow& changed_row,
                               const Degenerate& degenerate, const ClearChanged& clear_changed,
                               const BreakRow& break_row) {
  flags.assign(n, 0);
  const std::int64_t NN = static_cast<std::int64_t>(n);
  for (bool again = true; again;) {
    bool any = false;
#pragma omp parallel for schedule(static) reduction(|| : any)
    for (std::int64_t ii = 0; ii < NN; ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      if (changed_row(i) && degenerate(i)) {
        flags[i] = 1;
        any = true;
      }
    }
    clear_changed();
    again = any;
    for (std::size_t i = 0; i < n && any; ++i)
      if (flags[i]) {
        flags[i] = 0;
        break_row(i);
      }
  }
}

}  // namespace sphimpact::detail

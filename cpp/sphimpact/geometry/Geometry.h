#pragma once
// The geometry of a run as a compile-time policy, as the kernel (Kernels.h) and the reference
// record length are: Planar (a 2D body per metre of depth, or a 3D body) or Axisymmetric (a 2D
// body of revolution about y, its particles rings at r = x > 0 in the meridian plane, everything
// per radian; the formulas are in TotalLagrangian.cpp). The passes take the policy as a type, chosen
// once per pass by with_geometry, so a planar run's loops carry no axisymmetric branch: Planar's
// radii are the constant 1 and its hoop terms do nothing, which the compiler removes (x * 1 and
// x / 1 are exact, so the planar arithmetic is the same bits as without the policy).
// Internal to the solver.
#include <Eigen/Dense>
#include <cstddef>

#include "sphimpact/particles/ParticleStore.h"
#include "sphimpact/solver/FieldAccess.h"
#include "sphimpact/solver/Options.h"

namespace sphimpact {

struct Planar {
  static constexpr Geometry kind = Geometry::Planar;
  static constexpr bool kHoop = false;  // the material update's zz slot is out of plane (MaterialUpdate.h)
  /// The volume of a particle of the default lattice cell (dx^Dim) at radius r: the cell.
  static double volume(double cell, double /*r*/) { return cell; }
  /// What the TL pair sums weight a particle of volume V at reference radius R by: V.
  static double reference_volume(double volume, double /*R*/) { return volume; }
  /// The factor of the TL stress input J tau F^-T B0 of particle i: 1.
  template <int Dim>
  static double piola_radius(const ParticleStore<Dim>& /*p*/, std::size_t /*i*/) { return 1.0; }
  /// The radius a pair's hourglass spring (reference) or viscosity (current) is taken at: 1.
  static double pair_radius(double /*ri*/, double /*rj*/) { return 1.0; }
  /// The arc over which two particles in contact meet: 1 (per metre of depth, or in 3D).
  static double contact_arc(double /*ri*/, double /*rj*/) { return 1.0; }
  /// The material update's 2D kind: the run's plane strain or plane stress.
  static PlaneKind material_plane(PlaneKind plane) { return plane; }
  /// No hoop rate, hoop power or hoop force.
  template <int Dim>
  static void hoop_rate(Eigen::Matrix3d& /*L*/, const ParticleStore<Dim>& /*p*/, std::size_t /*i*/) {}
  static void hoop_power(double& /*power*/, double /*tau_old*/, double /*S_new*/, double /*p_new*/, double /*L_hoop*/) {}
  template <int Dim>
  static void hoop_force(detail::Vec<Dim>& /*F*/, const ParticleStore<Dim>& /*p*/, std::size_t /*i*/, double /*A*/) {}
};

struct Axisymmetric {
  static constexpr Geometry kind = Geometry::Axisymmetric;
  static constexpr bool kHoop = true;  // the material update's zz slot is the hoop direction
  /// Per radian: a ring of the default lattice cell dx^2 at radius r, r dx^2.
  static double volume(double cell, double r) { return cell * r; }
  /// The meridian-plane area A = V0 / R (V0 per radian): the R comes back in the stress input R P B0.
  static double reference_volume(double volume, double R) { return volume / R; }
  /// The stress input is R P B0 with R J = r det(F) of the meridian-plane F: the current radius r.
  template <int Dim>
  static double piola_radius(const ParticleStore<Dim>& p, std::size_t i) {
    static_assert(Dim == 2, "a body of revolution is 2D (the meridian plane)");
    return p.position[i];  // r: component 0 of particle i
  }
  /// A pair's hourglass spring takes the mean reference radius, its viscosity the mean current one
  /// (masses are per radian).
  static double pair_radius(double ri, double rj) { return 0.5 * (ri + rj); }
  /// The rings' contact per radian acts over the arc of their mean radius.
  static double contact_arc(double ri, double rj) { return 0.5 * (ri + rj); }
  /// The hoop rate takes the zz slot of the material update.
  static PlaneKind material_plane(PlaneKind /*plane*/) { return PlaneKind::Axisymmetric; }
  /// L_zz = v_r / r. A particle whose family no longer gives a deformation gradient (debris of
  /// fracture) has no hoop force either: its state stays frozen, as in plane strain, or its ring
  /// would store work that no force did.
  template <int Dim>
  static void hoop_rate(Eigen::Matrix3d& L, const ParticleStore<Dim>& p, std::size_t i) {
    static_assert(Dim == 2, "a body of revolution is 2D (the meridian plane)");
    if (detail::usable_jacobian(detail::load_mat<Dim>(p.deformation_gradient, p.n, i).determinant()))
      L(2, 2) = p.velocity[i] / p.position[i];
  }
  /// The hoop part of the stress power, trapezoidal in the hoop stress: tau_old at the start of the
  /// step, S_new - p_new at its end (thickness_ratio is 1).
  static void hoop_power(double& power, double tau_old, double S_new, double p_new, double L_hoop) {
    power += 0.5 * (tau_old + S_new - p_new) * L_hoop;
  }
  /// -A P_hoop along r with P_hoop = det(F) sigma_hoop, the transpose of Fdot_hoop = v_r / R (A the
  /// reference area); none on debris (no usable F).
  template <int Dim>
  static void hoop_force(detail::Vec<Dim>& F, const ParticleStore<Dim>& p, std::size_t i, double A) {
    static_assert(Dim == 2, "a body of revolution is 2D (the meridian plane)");
    const std::size_t N = p.n;
    const double det = detail::load_mat<Dim>(p.deformation_gradient, N, i).determinant();
    if (detail::usable_jacobian(det)) F(0) -= A * det * (p.deviatoric_stress[2 * N + i] - p.pressure[i]);
  }
};

/// f(Planar{}) or f(Axisymmetric{}) for the run's geometry: the run-time option as a compile-time
/// type, once per pass. 3D is always planar (the options refuse a 3D body of revolution), so no
/// 3D axisymmetric code is compiled.
template <int Dim, class F>
decltype(auto) with_geometry(Geometry kind, F&& f) {
  if constexpr (Dim == 2)
    if (kind == Geometry::Axisymmetric) return f(Axisymmetric{});
  return f(Planar{});
}

}  // namespace sphimpact

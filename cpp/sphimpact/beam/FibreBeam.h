#pragma once
// A plane cantilever of Timoshenko beam elements with fibre sections, explicit dynamics. SI units.
//
// Mesh: n two-node elements of length l0 = L / n along +x from the clamped root (node 0) to the
// tip (node n). Nodal degrees of freedom: position (x, z) and section rotation theta (counter-
// clockwise). One integration point per element (its midpoint): axial strain eps0, curvature
// kappa = (theta_2 - theta_1) / l0 and shear strain gamma, each constant over the element; one point
// integrates the shear exactly for a linear element without locking and leaves no spurious mode
// (3 strains for the 3 deformation modes of a 6-dof element).
//
// Kinematics (``Kinematics``):
//   Corotational (default): the chord of the element, length l and angle beta, carries the rigid
//     rotation; eps0 = (l - l0) / l0, gamma = beta - (theta_1 + theta_2) / 2. Exact for arbitrarily
//     large rigid rotations (chord angle |beta| < pi), small strains.
//   Linear: small displacements, eps0 = (u_2 - u_1) / l0, gamma = (w_2 - w_1) / l0 - (theta_1 +
//     theta_2) / 2 (the kinematics of Parkes' theory).
// Internal forces are the exact gradient of the strain energy increment: f = N dl/dq + M dkappa/dq
// l0 + Q dgamma/dq l0 (N, M, Q the section resultants, FibreSection.h), so an elastic beam conserves
// energy up to the time-integration error.
//
// Mass: lumped, rho A l0 / 2 per node end (plus the tip mass at the tip node), rotary inertia
// rho I l0 / 2 (times ``rotary_inertia_factor``). Time stepping: central differences in kick-drift-
// kick form, dt = safety * 2 / omega_max with omega_max^2 bounded above by Gershgorin's theorem on
// M^-1/2 K M^-1/2 of the linearised elastic stiffness at the reference state (plastic flow only
// lowers the stiffness). Optional mass-proportional damping c (1/s) for dynamic relaxation.
//
// Storage: structure of arrays, sized once in the constructor; a step allocates nothing.
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "sphimpact/beam/FibreSection.h"
#include "sphimpact/materials/Strength.h"

namespace sphimpact {

enum class Kinematics { Corotational, Linear };

/// Parameters of the beam (SI). Validated once: errors name the parameter and its allowed range.
struct BeamParameters {
  double length = 0.0, width = 0.0, depth = 0.0;  // m: L, b (out of plane), H (in plane)
  double density = 0.0;                           // kg/m^3
  double youngs_modulus = 0.0;                    // Pa
  double shear_modulus = 0.0;                     // Pa (G of the shear law)
  StrengthParameters strength;                    // fibre flow stress (elastic, J2, Johnson-Cook)
  int elements = 0;                               // >= 1
  int fibres = 0;                                 // >= 2
  double shear_factor = 1.0;    // multiplies k_s G A (large: Euler-Bernoulli limit)
  bool plastic_shear = false;   // shear stress in the fibres' yield condition (else elastic shear)
  Kinematics kinematics = Kinematics::Corotational;
  double tip_mass = 0.0;               // kg, a point mass at the tip node
  double tip_rotary_inertia = 0.0;     // kg m^2, the striker's rotary inertia at the tip node
  double rotary_inertia_factor = 1.0;  // multiplies rho I l0 / 2
  double safety = 0.8;                 // time step / stable limit
  double damping = 0.0;                // 1/s, mass-proportional damping (dynamic relaxation)

  void validate() const;
};

/// Energies of the beam, J. total = kinetic + elastic + plastic + damping - external is conserved
/// up to the time-integration error.
struct BeamEnergies {
  double kinetic = 0.0, elastic = 0.0, plastic_work = 0.0, external_work = 0.0, damping_work = 0.0;
  double total() const { return kinetic + elastic + plastic_work + damping_work - external_work; }
};

class FibreBeam {
 public:
  explicit FibreBeam(const BeamParameters& p);

  const BeamParameters& parameters() const { return p_; }
  int n_nodes() const { return n_el_ + 1; }
  int n_elements() const { return n_el_; }
  int n_fibres() const { return layout_.size(); }
  const FibreLayout& layout() const { return layout_; }
  double time() const { return time_; }
  double stable_dt() const { return dt_; }
  long step_count() const { return steps_; }

  /// Nodal velocities (vx, vz, omega; node 0, the clamp, stays at rest). Sizes n_nodes.
  void set_velocities(const std::vector<double>& vx, const std::vector<double>& vz, const std::vector<double>& omega);
  /// A constant external nodal load (N, N, N m) at one node; its work enters external_work.
  void set_nodal_load(int node, double fx, double fz, double moment);
  /// Step to the time nearest t reachable with the fixed stable step (|time - t| <= dt / 2).
  void advance(double t);

  BeamEnergies energies() const;

  // Read access (SoA): nodes
  const std::vector<double>& x() const { return x_; }
  const std::vector<double>& z() const { return z_; }
  const std::vector<double>& theta() const { return th_; }
  const std::vector<double>& vx() const { return vx_; }
  const std::vector<double>& vz() const { return vz_; }
  const std::vector<double>& omega() const { return om_; }
  const std::vector<double>& reference_x() const { return x0_; }
  // elements
  const std::vector<double>& axial_force() const { return N_; }
  const std::vector<double>& bending_moment() const { return M_; }
  const std::vector<double>& shear_force() const { return Q_; }
  const std::vector<double>& axial_strain() const { return eps0_; }
  const std::vector<double>& curvature() const { return kap_; }
  const std::vector<double>& shear_strain() const { return gam_; }
  std::vector<double> section_plastic_strain() const;  // mean eps_p over the section's area
  std::vector<double> section_plastic_work() const;    // J per metre of span dissipated in the section
  // fibres (element-major: [e * n_fibres + f])
  const std::vector<double>& fibre_stress() const { return sig_; }
  const std::vector<double>& fibre_shear_stress() const { return tau_; }
  const std::vector<double>& fibre_plastic_strain() const { return ep_; }

 private:
  void internal_forces(double dt);  // strains -> fibre update -> resultants -> nodal forces
  void accelerations();
  double stable_time_step() const;

  BeamParameters p_;
  FibreLayout layout_;
  int n_el_ = 0;
  double l0_ = 0.0, area_ = 0.0, inertia_ = 0.0, shear_stiffness_ = 0.0, shear_modulus_ = 0.0;
  double time_ = 0.0, dt_ = 0.0;
  long steps_ = 0;
  // nodes
  std::vector<double> x0_, x_, z_, th_, vx_, vz_, om_, ax_, az_, al_, fx_, fz_, fm_;
  std::vector<double> ext_x_, ext_z_, ext_m_, mass_, rot_inertia_;
  // elements
  std::vector<double> eps0_, kap_, gam_, N_, M_, Q_;
  // fibres
  std::vector<double> sig_, tau_, ep_, wp_;
  double external_work_ = 0.0, damping_work_ = 0.0;
};

}  // namespace sphimpact

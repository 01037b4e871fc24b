#pragma once
// The bonds of a fracturing run (internal to the solver), one component shared by both schemes:
// the per-bond state that the bond law evolves (damage D, onset length and traction, the length at
// which the bond broke) and the damage pass's bookkeeping (bonds changed this step, degenerate
// families, each particle's failure indicator and cohesive power, the fracture work, the broken
// count). The schemes number the bonds their own way (total-Lagrangian: the reference pair number;
// updated-Lagrangian: the bond index of its id-pair table) and keep f_ij = 1 - D_ij in their hot-loop
// copies (pair records, list entries); what differs between their damage passes is only the
// kinematics: which pairs a row holds and how a pair's gradient is formed.
#include <Eigen/Dense>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "sphimpact/fracture/BondLaw.h"
#include "sphimpact/solver/FieldAccess.h"
#include "sphimpact/solver/SolverState.h"

namespace sphimpact {

class Bonds {
 public:
  /// Zeroed state for this many bonds and particles; with fracturing false, no bonds at all.
  void start(bool fracturing, std::size_t bonds, std::size_t particles) {
    fracturing_ = fracturing;
    const std::size_t B = fracturing ? bonds : 0, N = fracturing ? particles : 0;
    damage.assign(B, 0.0);
    onset_length.assign(B, 0.0);
    onset_traction.assign(B, 0.0);
    softening_width.assign(B, 0.0);
    crack_area.assign(B, 0.0);
    work.assign(B, 0.0);
    break_length.assign(B, 0.0);
    changed.assign(B, 0);
    point_indicator.assign(N, 0.0);
    fracture_power.assign(N, 0.0);
    degenerate.clear();
    fracture_work_ = 0.0;
    broken_ = 0;
  }
  bool fracturing() const { return fracturing_; }
  std::size_t size() const { return damage.size(); }
  /// Bond b's evolving state, as the bond law takes it.
  detail::BondState state(std::size_t b) {
    return detail::BondState{damage[b], onset_length[b], onset_traction[b], softening_width[b], crack_area[b]};
  }
  /// The crack area a_b of each bond (m^2; per metre of depth in 2D, per radian for a body of
  /// revolution), so that the bonds crossing a straight crack of any direction dissipate G_c per
  /// unit of its area when each dissipates G_c a_b. A bond X_ij crosses a plane of normal n from
  /// the slab of thickness |X_ij . n| on its owner's side, so the energy per area of the bonds of
  /// a family is (1 / 2 V_i) sum_j |X_ij . n| E_ij; with <|X . n|> = c |X| over directions (c = 2/pi
  /// in the plane, 1/2 in space) and E_ij = G_c a_ij, a_ij = (e_i + e_j) / 2, e_i = 2 V_i / (c
  /// sum_k |X_ik|), it is G_c for a crack of the average direction. volume(i): V_i; ends(b, i, j)
  /// gives bond b's ends; length(b): its reference length.
  template <int Dim, class Ends, class Volume, class Length>
  void set_crack_areas(std::size_t particles, const Ends& ends, const Volume& volume, const Length& length) {
    constexpr double kMeanCosine = Dim == 2 ? 0.63661977236758134 : 0.5;  // 2/pi, 1/2
    std::vector<double> reach(particles, 0.0);
    for (std::size_t b = 0; b < size(); ++b) {
      std::size_t i = 0, j = 0;
      ends(b, i, j);
      reach[i] += kMeanCosine * length(b);
      reach[j] += kMeanCosine * length(b);
    }
    for (std::size_t b = 0; b < size(); ++b) {
      std::size_t i = 0, j = 0;
      ends(b, i, j);
      crack_area[b] = volume(i) / reach[i] + volume(j) / reach[j];  // (e_i + e_j) / 2
    }
  }
  void clear_changed() { std::fill(changed.begin(), changed.end(), std::uint8_t{0}); }
  /// The step's cohesive work: fracture_power summed in a fixed order (the same bits on any threads).
  void add_fracture_work(double dt) { fracture_work_ += dt * detail::fixed_order_sum(fracture_power.data(), fracture_power.size()); }
  /// The same, with fracture_power's sum given (total-Lagrangian: over fixed blocks, BlockSums.h).
  void add_fracture_work(double dt, double power) { fracture_work_ += dt * power; }
  double fracture_work() const { return fracture_work_; }  // J (2D: J/m; axisymmetric: J/rad)
  std::size_t broken() const { return broken_; }            // bonds with D = 1
  void set_broken(std::size_t n) { broken_ = n; }
  /// The damage and break-length arrays for the contact of broken bonds (null: no bonds).
  const double* damage_values() const { return fracturing_ ? damage.data() : nullptr; }
  const double* break_length_values() const { return fracturing_ ? break_length.data() : nullptr; }

  /// The power the stress force of a bond takes from its ends while it opens: its work is the
  /// cohesive (fracture) work. weight: the pair's volumes (and factor, where g carries none); g: its
  /// gradient; vij = v_i - v_j. The pair's force is weight (P_i + P_j) g, as in the force pass.
  template <int Dim>
  static double cohesive_power(double weight, const Eigen::Matrix<double, Dim, Dim>& Pi,
                               const Eigen::Matrix<double, Dim, Dim>& Pj, const Eigen::Matrix<double, Dim, 1>& g,
                               const Eigen::Matrix<double, Dim, 1>& vij) {
    const Eigen::Matrix<double, Dim, 1> force = weight * ((Pi + Pj) * g);
    return -force.dot(vij);
  }

  /// Its state in a checkpoint, under prefix (the bookkeeping of one step is not carried).
  void save_state(SolverState& s, const std::string& prefix) const {
    s.put_count(prefix + "fracturing", fracturing_ ? 1 : 0);
    s.put(prefix + "damage", damage);
    s.put(prefix + "onset_length", onset_length);
    s.put(prefix + "onset_traction", onset_traction);
    s.put(prefix + "softening_width", softening_width);
    s.put(prefix + "crack_area", crack_area);
    s.put(prefix + "work", work);
    s.put(prefix + "break_length", break_length);
    s.put(prefix + "fracture_work", fracture_work_);
    s.put_count(prefix + "broken", static_cast<std::int64_t>(broken_));
  }
  /// Read back over a start() of the same bonds and particles.
  void load_state(const SolverState& s, const std::string& prefix) {
    if ((s.count(prefix + "fracturing") != 0) != fracturing_)
      throw std::invalid_argument("checkpoint: '" + prefix + "fracturing' does not match this run's set-up");
    const std::size_t B = size();
    damage = s.real(prefix + "damage", B);
    onset_length = s.real(prefix + "onset_length", B);
    onset_traction = s.real(prefix + "onset_traction", B);
    softening_width = s.real(prefix + "softening_width", B);
    crack_area = s.real(prefix + "crack_area", B);
    work = s.real(prefix + "work", B);
    break_length = s.real(prefix + "break_length", B);
    fracture_work_ = s.scalar(prefix + "fracture_work");
    broken_ = static_cast<std::size_t>(s.count(prefix + "broken"));
  }

  // Per bond (the scheme's numbering): damage; length (m) and normal traction (Pa) at onset; the
  // opening (m) over which it softens to broken, set at onset; its crack area (m^2,
  // set_crack_areas); the cohesive work it has taken (J); its length when it broke (m).
  std::vector<double> damage, onset_length, onset_traction, softening_width, crack_area, work, break_length;
  std::vector<std::uint8_t> changed;  // its damage changed this step
  // Per particle: the family was found degenerate (scratch of break_degenerate_families), the upper
  // bound of its bonds' indicators, and the cohesive power of the bonds it owns.
  std::vector<std::uint8_t> degenerate;
  std::vector<double> point_indicator, fracture_power;

 private:
  bool fracturing_ = false;
  double fracture_work_ = 0.0;
  std::size_t broken_ = 0;
};

}  // namespace sphimpact

#pragma once
// Penalty contact between bodies (internal to the solver): the candidate list of pairs of
// particles of different bodies and the pass that adds the pair law of PenaltyContact.h to the
// forces. Each pair is seen from both sides, so the forces are equal and opposite to round-off
// and thread-independent. A fracturing body is in contact with itself too, between particles no
// longer bonded (broken bonds and pairs that were never neighbours): the law pushes apart and
// never pulls, so crack faces neither pass through each other nor glue back together.
#include <cstddef>
#include <functional>
#include <vector>

#include "sphimpact/contact/PenaltyContact.h"
#include "sphimpact/neighbours/CellList.h"
#include "sphimpact/solver/SolverContext.h"

namespace sphimpact {

template <int Dim>
class BodyContact {
 public:
  /// The pair law of these bodies (the stiffest body's modulus unless the options give one).
  PenaltyContact law(const SolverContext<Dim>& c) const;
  /// Candidates: other bodies' particles within the contact distance plus skin, and a fracturing
  /// body's own (none with one body that does not fracture). bond_of(i, j): the scheme's bond
  /// index of a same-body pair, or kNoBond (asked once per candidate here, not per step).
  void build(const SolverContext<Dim>& c, double skin, const std::function<std::size_t(std::size_t, std::size_t)>& bond_of);
  /// Adds the contact forces to force and acceleration and sums the stored contact energy. damage,
  /// break_length: the scheme's per-bond arrays (a bond with D < 1 holds its pair, which is not in
  /// contact; a broken one's contact starts at its length when it broke), or nullptr.
  void apply(SolverContext<Dim>& c, const double* damage, const double* break_length);
  static constexpr std::size_t kNoBond = ~std::size_t{0};
  double energy() const { return energy_; }
  std::size_t candidates() const { return list_.size(); }
  const NeighbourList& list() const { return list_; }

 private:
  // apply's loop over the candidates in the geometry G (Geometry.h: the contact arc of a pair).
  template <class G>
  void apply_pairs(SolverContext<Dim>& c, const double* damage, const double* break_length, PenaltyContact law, G);

  NeighbourList list_;       // pairs of particles of different bodies (or a fracturing one) within r_c + skin
  std::vector<std::int32_t> group_;  // the candidates' grouping: the body, or each particle its own
  std::vector<std::size_t> candidate_bond_;  // per candidate entry its bond, or kNoBond
  double energy_ = 0.0;      // sum of the contact pair potentials, last evaluation
  std::vector<double> pot_;  // per particle: its half of the contact potentials
};

}  // namespace sphimpact

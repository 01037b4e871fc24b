#pragma once
// Penalty contact between bodies (internal to the solver): the candidate list of pairs of
// particles of different bodies and the pass that adds the pair law of PenaltyContact.h to the
// forces. Each pair is seen from both sides, so the forces are equal and opposite to round-off
// and thread-independent.
#include <cstddef>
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
  /// Candidates: other bodies' particles within the contact distance plus skin (none with one body).
  void build(const SolverContext<Dim>& c, double skin);
  /// Adds the contact forces to force and acceleration and sums the stored contact energy.
  void apply(SolverContext<Dim>& c);
  double energy() const { return energy_; }
  std::size_t candidates() const { return list_.size(); }

 private:
  NeighbourList list_;       // pairs of particles of different bodies within r_c + skin
  double energy_ = 0.0;      // sum of the contact pair potentials, last evaluation
  std::vector<double> pot_;  // per particle: its half of the contact potentials
};

}  // namespace sphimpact

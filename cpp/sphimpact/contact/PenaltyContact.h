#pragma once
// Penalty contact between particles of different bodies (SPH sums never cross bodies, so without
// it bodies would pass through each other). A pair closer than the contact distance r_c repels
// along the line of centres with a linear spring,
//   F(r) = k A (1 - r / r_c),   potential U(r) = k A r_c (1 - r / r_c)^2 / 2,   0 <= r < r_c,
// k the contact modulus (Pa), A = dx^(Dim-1) the area a particle presents (2D: per metre depth).
// Central and derived from a potential: contact conserves linear and angular momentum exactly and
// energy up to time integration (U is reported as stored contact energy). The pair stiffness
// k A / r_c ~ E dx^(Dim-2) gives a contact frequency ~ c / dx, inside the CFL step.
#include <cmath>

namespace sphimpact {

struct PenaltyContact {
  double modulus = 0.0;   // k, Pa
  double area = 0.0;      // A, m^(Dim-1)
  double distance = 0.0;  // r_c, m
  // 0: the law above. Else the spring starts at `distance` with the stiffness k A / stiffness_length,
  //   F(r) = k A (r_c - r) / l,   U(r) = k A (r_c - r)^2 / (2 l):
  // a broken bond's contact, which starts at its break length, keeps a bounded stiffness so
  // that its frequency stays inside the step however short the bond was when it broke.
  double stiffness_length = 0.0;
  /// Repulsive force magnitude at separation r (0 beyond r_c), N (2D: N/m).
  double force(double r) const {
    if (r >= distance) return 0.0;
    return stiffness_length > 0.0 ? modulus * area * (distance - r) / stiffness_length
                                  : modulus * area * (1.0 - r / distance);
  }
  /// Stored energy of a pair at separation r, J (2D: J/m).
  double potential(double r) const {
    if (r >= distance) return 0.0;
    if (stiffness_length > 0.0) return 0.5 * modulus * area * (distance - r) * (distance - r) / stiffness_length;
    const double g = 1.0 - r / distance;
    return 0.5 * modulus * area * distance * g * g;
  }
  /// The length the pair stiffness k A / l is taken over, m.
  double stiffness_over() const { return stiffness_length > 0.0 ? stiffness_length : distance; }
};

}  // namespace sphimpact

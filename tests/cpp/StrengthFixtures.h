#pragma once
// Strength-law parameters used by several C++ test files.
#include "sphimpact/materials/Strength.h"

namespace sphimpact::test {

/// J2 with yield stress y (Pa) and linear hardening modulus H (Pa; 0 = perfectly plastic).
inline StrengthParameters j2(double y, double H = 0.0) {
  StrengthParameters s;
  s.kind = StrengthKind::J2; s.yield_stress = y; s.hardening_modulus = H;
  return s;
}

}  // namespace sphimpact::test

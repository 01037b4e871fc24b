#pragma once
// One-line parameter checks shared by the validate() of materials, strength laws and the beam model:
// the message names the parameter, its allowed range with the unit, and the value given.
#include <cmath>
#include <stdexcept>
#include <string>

namespace sphimpact {

inline void require_positive(double v, const char* name, const char* unit) {
  if (!(v > 0.0) || !std::isfinite(v))
    throw std::invalid_argument(std::string(name) + " must be a finite value > 0 " + unit + ", got " + std::to_string(v));
}

inline void require_nonnegative(double v, const char* name, const char* unit) {
  if (!(v >= 0.0) || !std::isfinite(v))
    throw std::invalid_argument(std::string(name) + " must be a finite value >= 0 " + unit + ", got " + std::to_string(v));
}

}  // namespace sphimpact

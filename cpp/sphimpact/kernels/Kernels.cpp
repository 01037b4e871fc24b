#include "sphimpact/kernels/Kernels.h"

#include <stdexcept>

namespace sphimpact {

KernelKind kernel_kind_from_name(const std::string& name) {
  if (name == "cubic_spline") return KernelKind::CubicSpline;
  if (name == "wendland_c2") return KernelKind::WendlandC2;
  if (name == "quintic") return KernelKind::Quintic;
  throw std::invalid_argument("kernel: unknown name '" + name +
                              "' (allowed: cubic_spline, wendland_c2, quintic)");
}

const char* kernel_name(KernelKind kind) {
  switch (kind) {
    case KernelKind::CubicSpline: return "cubic_spline";
    case KernelKind::WendlandC2: return "wendland_c2";
    default: return "quintic";
  }
}

}  // namespace sphimpact

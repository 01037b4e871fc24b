#include "sphimpact/kernels/Kernels.h"

#include <stdexcept>

namespace sphimpact {

KernelKind kernel_kind_from_name(const std::string& name) {
  std::string allowed;
  for (const KernelInfo& k : kernel_table) {
    if (name == k.name) return k.kind;
    allowed += (allowed.empty() ? "" : ", ") + std::string(k.name);
  }
  throw std::invalid_argument("kernel: unknown name '" + name + "' (allowed: " + allowed + ")");
}

const char* kernel_name(KernelKind kind) {
  for (const KernelInfo& k : kernel_table)
    if (k.kind == kind) return k.name;
  throw std::invalid_argument("kernel: no name for kind " + std::to_string(static_cast<int>(kind)));
}

}  // namespace sphimpact

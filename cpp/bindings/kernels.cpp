// Vectorised kernel evaluation for Python (tests, post-processing); the solver never calls these.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "sphimpact/kernels/Kernels.h"

namespace py = pybind11;
using namespace sphimpact;

namespace {

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

template <class F>
decltype(auto) dispatch(const std::string& name, int dim, F&& f) {
  const KernelKind kind = kernel_kind_from_name(name);
  switch (dim) {
    case 1: return with_kernel<1>(kind, f);
    case 2: return with_kernel<2>(kind, f);
    case 3: return with_kernel<3>(kind, f);
    default: throw std::invalid_argument("kernel: dim must be 1, 2 or 3, got " + std::to_string(dim));
  }
}

py::array_t<double> evaluate(const std::string& name, int dim, DoubleArray r, double h, bool derivative) {
  if (!(h > 0.0)) throw std::invalid_argument("kernel: h must be > 0 m");
  py::array_t<double> out(r.request().shape);
  const double* in = r.data();
  double* o = out.mutable_data();
  const py::ssize_t n = r.size();
  dispatch(name, dim, [&](auto k) {
    for (py::ssize_t i = 0; i < n; ++i) o[i] = derivative ? k.dW(in[i], h) : k.W(in[i], h);
    return 0;
  });
  return out;
}

}  // namespace

void bind_kernels(py::module_& m) {
  m.def("kernel_W", [](const std::string& name, int dim, DoubleArray r, double h) {
    return evaluate(name, dim, r, h, false);
  }, py::arg("name"), py::arg("dim"), py::arg("r"), py::arg("h"));
  m.def("kernel_dW", [](const std::string& name, int dim, DoubleArray r, double h) {
    return evaluate(name, dim, r, h, true);
  }, py::arg("name"), py::arg("dim"), py::arg("r"), py::arg("h"));
  m.def("kernel_support", [](const std::string& name) {
    return dispatch(name, 2, [](auto k) { return k.support(); });
  }, py::arg("name"), "support radius in units of h");
  m.def("kernel_table", []() {
    py::list out;
    for (const KernelInfo& k : kernel_table) {
      py::dict d;
      d["name"] = k.name; d["support"] = k.support; d["doc"] = k.doc;
      out.append(d);
    }
    return out;
  }, "The kernels: name, support radius in units of h, one-line doc.");
}

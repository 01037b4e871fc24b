// Neighbour search for Python: every pair (i, j), i < j, closer than a radius.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <vector>

#include "sphimpact/neighbours/CellList.h"

namespace py = pybind11;
using namespace sphimpact;

namespace {

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

template <int Dim>
std::vector<std::int64_t> pairs(const double* rowmajor, std::size_t n, double radius) {
  std::vector<double> x(n * Dim);  // to component-major
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < Dim; ++c) x[c * n + i] = rowmajor[i * Dim + c];
  NeighbourList list;
  {
    py::gil_scoped_release release;
    build_neighbour_list<Dim>(x.data(), n, radius, nullptr, GroupMode::Same, list);
  }
  std::vector<std::int64_t> out;
  out.reserve(list.size());
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t q = list.offset[i]; q < list.offset[i + 1]; ++q)
      if (list.index[q] > i) { out.push_back(static_cast<std::int64_t>(i)); out.push_back(list.index[q]); }
  return out;
}

}  // namespace

void bind_neighbours(py::module_& m) {
  m.def("neighbour_pairs", [](DoubleArray points, double radius) {
    if (points.ndim() != 2 || points.shape(1) < 1 || points.shape(1) > 3)
      throw std::invalid_argument("points must have shape (n, d) with d = 1, 2 or 3");
    if (!(radius > 0.0)) throw std::invalid_argument("radius must be > 0");
    const std::size_t n = static_cast<std::size_t>(points.shape(0));
    const int d = static_cast<int>(points.shape(1));
    std::vector<std::int64_t> v = d == 1 ? pairs<1>(points.data(), n, radius)
                                : d == 2 ? pairs<2>(points.data(), n, radius)
                                         : pairs<3>(points.data(), n, radius);
    auto* heap = new std::vector<std::int64_t>(std::move(v));
    py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<std::int64_t>*>(p); });
    const py::ssize_t count = static_cast<py::ssize_t>(heap->size() / 2);
    return py::array_t<std::int64_t>({count, py::ssize_t{2}}, heap->data(), owner);
  }, py::arg("points"), py::arg("radius"));
}

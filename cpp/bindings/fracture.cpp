// Failure criteria, the bond softening law and fragments, bound for set-up and for tests.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "sphimpact/fracture/FailureCriteria.h"
#include "sphimpact/fracture/Fragments.h"
#include "sphimpact/fracture/NonlocalAverage.h"

namespace py = pybind11;
using namespace sphimpact;

namespace {

// The average zbar of values z over the nonlocal rows of points X (n x dim), as a run builds them.
template <int Dim>
py::array_t<double> nonlocal_average_of(const py::array_t<double, py::array::c_style | py::array::forcecast>& X,
                                        const std::vector<double>& volume, const std::vector<std::int32_t>& body,
                                        const std::vector<double>& radius, const std::vector<double>& z) {
  const std::size_t n = static_cast<std::size_t>(X.shape(0));
  if (volume.size() != n || body.size() != n || z.size() != n)
    throw std::invalid_argument("volumes, bodies and values must have one entry per point");
  for (std::int32_t b : body)
    if (b < 0 || static_cast<std::size_t>(b) >= radius.size())
      throw std::invalid_argument("bodies must index radii (0 .. " + std::to_string(radius.size()) + " - 1)");
  for (double R : radius)
    if (!(R >= 0.0) || !std::isfinite(R)) throw std::invalid_argument("radii must be finite values >= 0 m");
  std::vector<double> Xc(static_cast<std::size_t>(Dim) * n);
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < Dim; ++a) Xc[a * n + i] = X.at(i, a);
  NonlocalAverage<Dim> avg;
  avg.setup(Xc, n, volume.data(), body.data(), radius);
  py::array_t<double> out(static_cast<py::ssize_t>(n));
  auto o = out.mutable_unchecked<1>();
  for (std::size_t i = 0; i < n; ++i) o(i) = avg.averages(i) ? avg.average(z.data(), i) : z[i];
  return out;
}

}  // namespace

void bind_fracture(py::module_& m) {
  py::class_<FailureParameters>(m, "FailureParameters")
      .def(py::init([](const std::string& criterion, double failure_strain, double failure_stress,
                       double critical_stretch, double d1, double d2, double d3, double d4, double d5,
                       double jc_reference_rate, double fracture_energy, const std::string& bond_ends,
                       double nonlocal_radius, double erosion_sound_speed_ratio) {
             FailureParameters f;
             f.kind = failure_kind_from_name(criterion);
             f.failure_strain = failure_strain;
             f.failure_stress = failure_stress;
             f.critical_stretch = critical_stretch;
             f.jc_d1 = d1; f.jc_d2 = d2; f.jc_d3 = d3; f.jc_d4 = d4; f.jc_d5 = d5;
             f.jc_reference_rate = jc_reference_rate;
             f.fracture_energy = fracture_energy;
             if (bond_ends != "mean" && bond_ends != "max")
               throw std::invalid_argument("bond_ends must be 'mean' or 'max', got '" + bond_ends + "'");
             f.bond_max_end = bond_ends == "max";
             f.nonlocal_radius = nonlocal_radius;
             f.erosion_sound_speed_ratio = erosion_sound_speed_ratio;
             f.validate();
             return f;
           }),
           py::arg("criterion") = "none", py::arg("failure_strain") = 0.0, py::arg("failure_stress") = 0.0,
           py::arg("critical_stretch") = 0.0, py::arg("jc_d1") = 0.0, py::arg("jc_d2") = 0.0,
           py::arg("jc_d3") = 0.0, py::arg("jc_d4") = 0.0, py::arg("jc_d5") = 0.0,
           py::arg("jc_reference_rate") = 1.0, py::arg("fracture_energy") = 0.0, py::arg("bond_ends") = "mean",
           py::arg("nonlocal_radius") = 0.0, py::arg("erosion_sound_speed_ratio") = 0.0)
      .def_property_readonly("bond_ends", [](const FailureParameters& f) { return f.bond_max_end ? "max" : "mean"; })
      .def_property_readonly("criterion", [](const FailureParameters& f) { return failure_kind_name(f.kind); })
      .def_readonly("failure_strain", &FailureParameters::failure_strain)
      .def_readonly("failure_stress", &FailureParameters::failure_stress)
      .def_readonly("critical_stretch", &FailureParameters::critical_stretch)
      .def_readonly("jc_d1", &FailureParameters::jc_d1)
      .def_readonly("jc_d2", &FailureParameters::jc_d2)
      .def_readonly("jc_d3", &FailureParameters::jc_d3)
      .def_readonly("jc_d4", &FailureParameters::jc_d4)
      .def_readonly("jc_d5", &FailureParameters::jc_d5)
      .def_readonly("jc_reference_rate", &FailureParameters::jc_reference_rate)
      .def_readonly("fracture_energy", &FailureParameters::fracture_energy)
      .def_readonly("nonlocal_radius", &FailureParameters::nonlocal_radius)
      .def_readonly("erosion_sound_speed_ratio", &FailureParameters::erosion_sound_speed_ratio)
      .def("failure_indicator",
           [](const FailureParameters& f, double plastic_strain, double johnson_cook_damage,
              double largest_principal_stress, double largest_principal_strain) {
             return failure_indicator(f, FailurePoint{plastic_strain, johnson_cook_damage,
                                                      largest_principal_stress, largest_principal_strain});
           },
           py::arg("plastic_strain") = 0.0, py::arg("johnson_cook_damage") = 0.0,
           py::arg("largest_principal_stress") = 0.0, py::arg("largest_principal_strain") = 0.0,
           "Failure indicator of one material point (1 at onset; 0 for the bond criterion 'stretch').")
      .def("johnson_cook_failure_strain", &johnson_cook_failure_strain, py::arg("triaxiality"),
           py::arg("plastic_strain_rate"), py::arg("homologous_temperature") = 0.0,
           "Johnson-Cook failure strain at a triaxiality, plastic strain rate (1/s) and T* in [0, 1].")
      .def("johnson_cook_damage_increment", &johnson_cook_damage_increment, py::arg("plastic_increment"),
           py::arg("triaxiality"), py::arg("plastic_strain_rate"), py::arg("homologous_temperature") = 0.0);

  m.def("failure_criterion_table", []() {
    py::list out;
    for (const FailureCriterionInfo& c : failure_criterion_table) {
      py::dict d;
      d["name"] = c.name; d["doc"] = c.doc;
      py::list params;
      for (py::handle word : py::str(c.parameters).attr("split")()) params.append(word);
      d["parameters"] = py::tuple(params);
      out.append(d);
    }
    return out;
  }, "The failure criteria: name, the parameters (keywords of FailureParameters) it reads, one-line doc.");
  m.def("failure_parameter_table", []() {
    py::list out;
    for (const FailureParameterInfo& p : failure_parameter_table) {
      py::dict d;
      d["name"] = p.name; d["unit"] = p.unit; d["doc"] = p.doc;
      out.append(d);
    }
    return out;
  }, "The parameters of the failure criteria: keyword, SI unit (\"\" dimensionless), one-line doc.");

  m.def("triaxiality", &triaxiality, py::arg("deviatoric_stress"), py::arg("pressure"),
        "sigma_m / sigma_eq, positive in tension (pressure positive in compression).");
  m.def("largest_principal", &largest_principal, py::arg("symmetric_tensor"));
  m.def("largest_principal_strain", &largest_principal_strain, py::arg("deformation_gradient"),
        "Largest principal engineering strain: sqrt(largest eigenvalue of F^T F) - 1.");
  m.def("softening_opening", &softening_opening, py::arg("fracture_energy"), py::arg("onset_traction"),
        "Crack opening (m) of linear softening that dissipates G_c (J/m^2) from the onset traction (Pa).");
  m.def("cohesive_damage", &cohesive_damage, py::arg("previous"), py::arg("opening"), py::arg("softening_width"),
        py::arg("onset_traction"), py::arg("traction"),
        "Damage of a softening bond whose carried traction (1 - D) traction follows the linear cohesive law.");
  m.def("nonlocal_average",
        [](const py::array_t<double, py::array::c_style | py::array::forcecast>& X, const std::vector<double>& volume,
           const std::vector<std::int32_t>& body, const std::vector<double>& radius, const std::vector<double>& z) {
          if (X.ndim() != 2 || (X.shape(1) != 2 && X.shape(1) != 3))
            throw std::invalid_argument("positions must have shape (n, 2) or (n, 3)");
          return X.shape(1) == 2 ? nonlocal_average_of<2>(X, volume, body, radius, z)
                                 : nonlocal_average_of<3>(X, volume, body, radius, z);
        },
        py::arg("positions"), py::arg("volumes"), py::arg("bodies"), py::arg("radii"), py::arg("values"),
        "The nonlocal average of values over the points within radii[body] of each point (reference\n"
        "positions, m; volumes m^3), with the weights a run's onset uses; a body of radius 0 keeps its values.");
  m.def("fragment_labels",
        [](int n, const std::vector<int>& pair_i, const std::vector<int>& pair_j, const std::vector<double>& damage) {
          if (n < 0) throw std::invalid_argument("n must be >= 0, got " + std::to_string(n));
          std::vector<int> label = fragment_labels(n, pair_i, pair_j, damage);
          return py::array_t<int>(static_cast<py::ssize_t>(label.size()), label.data());
        },
        py::arg("n"), py::arg("pair_i"), py::arg("pair_j"), py::arg("damage"),
        "Fragment label of each particle: connected components over the bonds with damage < 1.");
}

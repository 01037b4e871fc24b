// The fibre beam (cpp/sphimpact/beam): parameters, stepping, copies of its arrays.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "sphimpact/beam/FibreBeam.h"

namespace py = pybind11;
using namespace sphimpact;

namespace {

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

py::array_t<double> copy(const std::vector<double>& v) {
  return py::array_t<double>(static_cast<py::ssize_t>(v.size()), v.data());
}

std::vector<double> vec(const DoubleArray& a, size_t n, const char* name) {
  if (a.ndim() != 1 || static_cast<size_t>(a.shape(0)) != n)
    throw std::invalid_argument(std::string(name) + " must be a 1-D array of " + std::to_string(n) + " values");
  return std::vector<double>(a.data(), a.data() + n);
}

}  // namespace

void bind_beam(py::module_& m) {
  py::class_<FibreBeam>(m, "FibreBeam")
      .def(py::init([](double length, double width, double depth, double density, double youngs_modulus,
                       double shear_modulus, const StrengthParameters& strength, int elements, int fibres,
                       double shear_factor, bool plastic_shear, const std::string& kinematics, double tip_mass,
                       double rotary_inertia_factor, double safety, double damping, double tip_rotary_inertia) {
             BeamParameters p;
             p.length = length; p.width = width; p.depth = depth; p.density = density;
             p.youngs_modulus = youngs_modulus; p.shear_modulus = shear_modulus; p.strength = strength;
             p.elements = elements; p.fibres = fibres; p.shear_factor = shear_factor; p.plastic_shear = plastic_shear;
             if (kinematics == "corotational") p.kinematics = Kinematics::Corotational;
             else if (kinematics == "linear") p.kinematics = Kinematics::Linear;
             else throw std::invalid_argument("kinematics must be 'corotational' or 'linear', got '" + kinematics + "'");
             p.tip_mass = tip_mass; p.rotary_inertia_factor = rotary_inertia_factor; p.safety = safety;
             p.damping = damping; p.tip_rotary_inertia = tip_rotary_inertia;
             return FibreBeam(p);
           }),
           py::arg("length"), py::arg("width"), py::arg("depth"), py::arg("density"), py::arg("youngs_modulus"),
           py::arg("shear_modulus"), py::arg("strength"), py::arg("elements"), py::arg("fibres"),
           py::arg("shear_factor") = 1.0, py::arg("plastic_shear") = false, py::arg("kinematics") = "corotational",
           py::arg("tip_mass") = 0.0, py::arg("rotary_inertia_factor") = 1.0, py::arg("safety") = 0.8,
           py::arg("damping") = 0.0, py::arg("tip_rotary_inertia") = 0.0)
      .def_property_readonly("n_nodes", &FibreBeam::n_nodes)
      .def_property_readonly("n_elements", &FibreBeam::n_elements)
      .def_property_readonly("n_fibres", &FibreBeam::n_fibres)
      .def_property_readonly("time", &FibreBeam::time)
      .def_property_readonly("stable_dt", &FibreBeam::stable_dt)
      .def_property_readonly("step_count", &FibreBeam::step_count)
      .def("set_velocities", [](FibreBeam& b, const DoubleArray& vx, const DoubleArray& vz, const DoubleArray& om) {
        const size_t n = b.n_nodes();
        b.set_velocities(vec(vx, n, "vx"), vec(vz, n, "vz"), vec(om, n, "omega"));
      }, py::arg("vx"), py::arg("vz"), py::arg("omega"))
      .def("set_nodal_load", &FibreBeam::set_nodal_load, py::arg("node"), py::arg("fx"), py::arg("fz"),
           py::arg("moment"))
      .def("advance", &FibreBeam::advance, py::arg("t"), py::call_guard<py::gil_scoped_release>())
      .def("energies", [](const FibreBeam& b) {
        const BeamEnergies e = b.energies();
        return py::dict(py::arg("kinetic") = e.kinetic, py::arg("elastic") = e.elastic,
                        py::arg("plastic_work") = e.plastic_work, py::arg("external_work") = e.external_work,
                        py::arg("damping_work") = e.damping_work, py::arg("total") = e.total());
      })
      .def("get", [](const FibreBeam& b, const std::string& name) {
        if (name == "x") return copy(b.x());
        if (name == "z") return copy(b.z());
        if (name == "theta") return copy(b.theta());
        if (name == "vx") return copy(b.vx());
        if (name == "vz") return copy(b.vz());
        if (name == "omega") return copy(b.omega());
        if (name == "reference_x") return copy(b.reference_x());
        if (name == "axial_force") return copy(b.axial_force());
        if (name == "bending_moment") return copy(b.bending_moment());
        if (name == "shear_force") return copy(b.shear_force());
        if (name == "axial_strain") return copy(b.axial_strain());
        if (name == "curvature") return copy(b.curvature());
        if (name == "shear_strain") return copy(b.shear_strain());
        if (name == "section_plastic_strain") return copy(b.section_plastic_strain());
        if (name == "section_plastic_work") return copy(b.section_plastic_work());
        if (name == "fibre_stress") return copy(b.fibre_stress());
        if (name == "fibre_shear_stress") return copy(b.fibre_shear_stress());
        if (name == "fibre_plastic_strain") return copy(b.fibre_plastic_strain());
        if (name == "fibre_z") return copy(b.layout().z);
        throw std::invalid_argument("unknown beam field '" + name + "'");
      }, py::arg("name"), "A copy of a node, element or fibre (element-major) array.");
}

// Material parameters and the single-material-point update, bound for set-up and for tests.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "sphimpact/materials/Elastic.h"

namespace py = pybind11;
using namespace sphimpact;

namespace {

EosKind eos_from_name(const std::string& s) {
  if (s == "linear") return EosKind::Linear;
  if (s == "mie_gruneisen") return EosKind::MieGruneisen;
  throw std::invalid_argument("eos must be 'linear' or 'mie_gruneisen', got '" + s + "'");
}
PlaneKind plane_from_name(const std::string& s) {
  if (s == "strain") return PlaneKind::Strain;
  if (s == "stress") return PlaneKind::Stress;
  throw std::invalid_argument("plane must be 'strain' or 'stress', got '" + s + "'");
}

}  // namespace

void bind_materials(py::module_& m) {
  py::class_<ElasticParameters>(m, "ElasticParameters")
      .def(py::init([](double density, double youngs_modulus, double poisson_ratio, const std::string& eos,
                       double mg_sound_speed, double mg_slope, double mg_gamma) {
             ElasticParameters p;
             p.density = density; p.youngs_modulus = youngs_modulus; p.poisson_ratio = poisson_ratio;
             p.eos = eos_from_name(eos);
             p.mg_sound_speed = mg_sound_speed; p.mg_slope = mg_slope; p.mg_gamma = mg_gamma;
             p.validate();
             return p;
           }),
           py::arg("density"), py::arg("youngs_modulus"), py::arg("poisson_ratio"), py::arg("eos") = "linear",
           py::arg("mg_sound_speed") = 0.0, py::arg("mg_slope") = 0.0, py::arg("mg_gamma") = 0.0)
      .def_readonly("density", &ElasticParameters::density)
      .def_readonly("youngs_modulus", &ElasticParameters::youngs_modulus)
      .def_readonly("poisson_ratio", &ElasticParameters::poisson_ratio)
      .def_property_readonly("eos", [](const ElasticParameters& p) {
        return p.eos == EosKind::Linear ? "linear" : "mie_gruneisen";
      })
      .def_readonly("mg_sound_speed", &ElasticParameters::mg_sound_speed)
      .def_readonly("mg_slope", &ElasticParameters::mg_slope)
      .def_readonly("mg_gamma", &ElasticParameters::mg_gamma)
      .def_property_readonly("shear_modulus", &ElasticParameters::shear_modulus)
      .def_property_readonly("bulk_modulus", &ElasticParameters::bulk_modulus)
      .def_property_readonly("longitudinal_speed", &ElasticParameters::longitudinal_speed);

  m.def("elastic_update",
        [](const ElasticParameters& mat, int dim, const std::string& plane, const Eigen::Matrix3d& L, double dt,
           const Eigen::Matrix3d& S, double density, double thickness_ratio, double internal_energy) {
          MaterialPoint mp;
          mp.S = S; mp.density = density; mp.thickness_ratio = thickness_ratio; mp.internal_energy = internal_energy;
          const PlaneKind pk = plane_from_name(plane);
          const MaterialResponse r = with_eos(mat, [&](const auto& eos) {
            return hypoelastic_update(mat, eos, dim, pk, L, dt, mp);
          });
          py::dict out;
          out["deviatoric_stress"] = mp.S;
          out["density"] = mp.density;
          out["thickness_ratio"] = mp.thickness_ratio;
          out["pressure"] = r.pressure;
          out["sound_speed"] = r.sound_speed;
          out["d_zz"] = r.d_zz;
          return out;
        },
        py::arg("material"), py::arg("dim"), py::arg("plane"), py::arg("velocity_gradient"), py::arg("dt"),
        py::arg("deviatoric_stress"), py::arg("density"), py::arg("thickness_ratio") = 1.0,
        py::arg("internal_energy") = 0.0,
        "Advance one material point by dt (pure function; for tests and single-point studies).");
}

#pragma once
// Numerical options of the SPH solver (either formulation), and their table: name, type, allowed
// range or choices, unit and a one-line doc of every option, which validate() checks against and the
// bindings export (`_core.option_table()`), so that the Python API, the case tables, the CLI and the
// generated docs take every name, default and range from here. SI units; validated once at set-up.
// Adding an option: its member below (the initialiser is its default) and its row in option_table().
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "sphimpact/kernels/Kernels.h"
#include "sphimpact/materials/Material.h"

namespace sphimpact {

/// Updated-Lagrangian SPH (neighbours and gradients in the current configuration) or the
/// total-Lagrangian variant (in the reference configuration; see TotalLagrangian.cpp).
enum class Formulation { UpdatedLagrangian, TotalLagrangian };

/// 2D only: a planar body (plane strain or plane stress) or a body of revolution about the y axis,
/// its particles rings in the meridian plane (x = r > 0, y = z); see TotalLagrangian.cpp. Masses,
/// volumes, forces and energies of an axisymmetric run are per radian of revolution.
enum class Geometry { Planar, Axisymmetric };

/// Artificial viscosity switch: none (the Monaghan term as it is) or Balsara's (1995) factor
/// f_i = |div v| / (|div v| + |curl v| + 1e-4 c_i / h), the pair's term times (f_i + f_j) / 2, so
/// that the viscosity acts in compression and fades in shear and rotation (plastic flow, which is
/// isochoric, then sees almost none of it).
enum class ViscositySwitch { None, Balsara };

struct SolverOptions {
  // Total-Lagrangian by default, as the impact and fracture cases use it: no tensile instability
  // (the updated-Lagrangian scheme needs artificial stress in tension).
  Formulation formulation = Formulation::TotalLagrangian;
  PlaneKind plane = PlaneKind::Strain;  // 2D only: plane strain or plane stress
  Geometry geometry = Geometry::Planar;
  KernelKind kernel = KernelKind::CubicSpline;
  double spacing = 0.0;          // m, initial particle spacing dx (also the artificial-stress reference)
  double h_factor = 1.3;         // smoothing length h = h_factor * spacing
  double cfl = 0.3;              // dt = cfl * h / max(c + |v|)  (and <= 0.25 sqrt(h / |a|max))
  double fixed_dt = 0.0;         // s; > 0 replaces the automatic time step
  double av_alpha = 1.0;         // Monaghan artificial viscosity, linear term
  double av_beta = 1.0;          // quadratic term
  double av_eta = 0.1;           // singularity guard, eta^2 h^2 added to r^2
  ViscositySwitch viscosity_switch = ViscositySwitch::None;
  double as_epsilon = 0.3;       // Gray-Monaghan artificial stress factor (0 switches it off; UL only)
  double as_exponent = 4.0;      // n in f_ij^n = (W(r_ij) / W(dx))^n
  bool xsph = false;             // XSPH position smoothing
  double xsph_epsilon = 0.5;
  bool kernel_correction = true; // Randles-Libersky / Bonet-Lok gradient correction
  // Total-Lagrangian reference gradient: 1 = the corrected kernel gradient above (exact for linear
  // fields); 2 = quadratic moving-least-squares weights (exact for quadratic fields, so for the
  // bending field at a free surface, where the linear correction is first order; QuadraticWeights.cpp).
  int gradient_order = 1;
  // Guard of the correction: where det(K)^(1/Dim) of the moment matrix K (1 in the bulk, ~0.5 at a
  // corner) falls below this, the particle keeps the uncorrected gradient (isolated particles, lines).
  double correction_threshold = 0.2;
  double skin_factor = 0.1;      // Verlet skin as a fraction of the kernel support radius
  double speed_limit = 5.0;      // a particle faster than this many times its sound speed = blow-up
  // Penalty contact between bodies (PenaltyContact.h): modulus k in Pa (0: the largest Young's
  // modulus of the bodies) and contact distance r_c = contact_distance_factor * spacing.
  double contact_modulus = 0.0;
  // Coulomb friction in that contact (contact/Friction.h): static and kinetic coefficients (0 =
  // frictionless), the decay of mu from static to kinetic with slip speed (s/m) and the stick
  // branch's viscous regularisation as a fraction of the normal spring's critical damping.
  double contact_friction_static = 0.0;
  double contact_friction_kinetic = 0.0;
  double contact_friction_decay = 100.0;
  double contact_friction_damping = 0.5;
  // A uniform body force per unit mass (m/s^2) on every particle, e.g. gravity; its work is in
  // the energy balance (Energies::gravity_work). 2D runs have no z component.
  double gravity_x = 0.0, gravity_y = 0.0, gravity_z = 0.0;
  // Total-Lagrangian hourglass control (Ganzenmueller 2015): penalty factor alpha (0 = off).
  double hourglass_alpha = 1.0;
  // In elastic-plastic bodies each pair's hourglass spring yields: its strain stays within the
  // pair's yield strain (flow stress / E), beyond which it slips (TotalLagrangian.cpp). Off: the
  // elastic penalty throughout, stiffening plastic flow in proportion to E / flow stress.
  bool hourglass_yield = true;
  double contact_distance_factor = 1.0;
  // Re-sort particles along a space-filling curve (SpatialOrder.h) for cache locality: updated-
  // Lagrangian at every neighbour-list rebuild, total-Lagrangian once before the reference list is
  // built (a long total-Lagrangian body along its length instead: sweep_order). Never while Python
  // views pin the store. Public accessors return particles in creation
  // (id) order either way; only the storage order changes.
  bool reorder = true;
  // Total-Lagrangian: a step of a single elastic body in ring mode (a long body in sweep order)
  // runs as one wavefront over memory (Wavefront.h) instead of four sweeps: the same results bit
  // for bit, the force pass reading the state the rates just wrote while it is still in cache.
  bool fused_step = true;

  double h() const { return h_factor * spacing; }
  bool has_gravity() const { return gravity_x != 0.0 || gravity_y != 0.0 || gravity_z != 0.0; }
  bool axisymmetric() const { return geometry == Geometry::Axisymmetric; }
  bool balsara() const { return viscosity_switch == ViscositySwitch::Balsara; }
  /// The 2D kind of the material update: the hoop rate of an axisymmetric body takes the zz slot.
  PlaneKind material_plane() const { return axisymmetric() ? PlaneKind::Axisymmetric : plane; }

  /// Every option within its range (the table's), then the rules between options; a one-line
  /// std::invalid_argument naming the option, its value and what is allowed otherwise.
  void validate() const;
};

/// One row of the option table. Real and integer options carry their allowed range (an infinite
/// bound: none; open: strict), a choice option its names in the order of its enum's values. The
/// default is not repeated here: it is a default-constructed SolverOptions' value.
struct OptionInfo {
  enum class Type { Real, Integer, Flag, Choice };
  const char* name = "";
  Type type = Type::Real;
  const char* unit = "";  // SI unit, "" for dimensionless, flags and choices
  const char* doc = "";   // one line
  // Offered by every case of the Python package as a parameter (--set); the others are set by the
  // case's own set-up (spacing, plane, geometry) or left to the Simulation API.
  bool case_parameter = false;
  double low = -std::numeric_limits<double>::infinity(), high = std::numeric_limits<double>::infinity();
  bool low_open = false, high_open = false;
  double SolverOptions::*real = nullptr;
  int SolverOptions::*integer = nullptr;
  bool SolverOptions::*flag = nullptr;
  std::vector<std::string> choices;
  int (*get_index)(const SolverOptions&) = nullptr;
  void (*set_index)(SolverOptions&, int) = nullptr;

  /// Value of a real or integer option.
  double number(const SolverOptions& o) const { return real ? o.*real : static_cast<double>(o.*integer); }
  /// Value of a choice option, by name.
  const std::string& choice(const SolverOptions& o) const { return choices.at(static_cast<std::size_t>(get_index(o))); }
  /// Set a choice option by name; a one-line error listing the names otherwise.
  void set_choice(SolverOptions& o, const std::string& value) const {
    for (std::size_t k = 0; k < choices.size(); ++k)
      if (choices[k] == value) return set_index(o, static_cast<int>(k));
    throw std::invalid_argument(std::string(name) + " must be " + describe() + ", got '" + value + "'");
  }
  bool bounded_below() const { return std::isfinite(low); }
  bool bounded_above() const { return std::isfinite(high); }

  /// What is allowed, as the error messages say it: "in [0.8, 3]", "a finite value > 0 m", "one of a, b".
  std::string describe() const {
    if (type == Type::Choice) {
      std::string s = "one of ";
      for (std::size_t k = 0; k < choices.size(); ++k) s += (k ? ", " : "") + choices[k];
      return s;
    }
    if (type == Type::Flag) return "true or false";
    const std::string unit_ = *unit ? std::string(" ") + unit : std::string();
    if (bounded_below() && bounded_above())
      return std::string("in ") + (low_open ? "(" : "[") + format(low) + ", " + format(high) + (high_open ? ")" : "]") + unit_;
    if (bounded_below()) return std::string("a finite value ") + (low_open ? "> " : ">= ") + format(low) + unit_;
    if (bounded_above()) return std::string("a finite value ") + (high_open ? "< " : "<= ") + format(high) + unit_;
    return "a finite value" + unit_;
  }

  /// Throws std::invalid_argument unless a real or integer option is finite and within its range.
  void check(const SolverOptions& o) const {
    if (type != Type::Real && type != Type::Integer) return;
    const double v = number(o);
    const bool ok = std::isfinite(v) && (low_open ? v > low : v >= low) && (high_open ? v < high : v <= high);
    if (!ok) throw std::invalid_argument(std::string(name) + " must be " + describe() + ", got " + format(v));
  }

  static std::string format(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
  }
};

namespace option_rows {
// Row builders of option_table(): name, member, range (none for flags and choices), unit, doc and
// whether every case offers the option.
struct Range {
  double low, high;
  bool low_open, high_open;
};
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr Range closed(double a, double b) { return {a, b, false, false}; }        // [a, b]
constexpr Range left_open(double a, double b) { return {a, b, true, false}; }      // (a, b]
constexpr Range open(double a, double b) { return {a, b, true, true}; }            // (a, b)
constexpr Range above(double a) { return {a, kInf, true, false}; }                 // > a
constexpr Range at_least(double a) { return {a, kInf, false, false}; }             // >= a

inline OptionInfo row(const char* name, OptionInfo::Type type, const char* unit, const char* doc, bool case_parameter) {
  OptionInfo o;
  o.name = name; o.type = type; o.unit = unit; o.doc = doc; o.case_parameter = case_parameter;
  return o;
}
inline OptionInfo ranged(const char* name, OptionInfo::Type type, Range r, const char* unit, const char* doc,
                         bool case_parameter) {
  OptionInfo o = row(name, type, unit, doc, case_parameter);
  o.low = r.low; o.high = r.high; o.low_open = r.low_open; o.high_open = r.high_open;
  return o;
}
inline OptionInfo real(const char* name, double SolverOptions::*m, Range r, const char* unit, const char* doc,
                       bool case_parameter) {
  OptionInfo o = ranged(name, OptionInfo::Type::Real, r, unit, doc, case_parameter);
  o.real = m;
  return o;
}
inline OptionInfo integer(const char* name, int SolverOptions::*m, Range r, const char* doc, bool case_parameter) {
  OptionInfo o = ranged(name, OptionInfo::Type::Integer, r, "", doc, case_parameter);
  o.integer = m;
  return o;
}
inline OptionInfo flag(const char* name, bool SolverOptions::*m, const char* doc, bool case_parameter) {
  OptionInfo o = row(name, OptionInfo::Type::Flag, "", doc, case_parameter);
  o.flag = m;
  return o;
}
/// A choice over the enum member M; names[k] is the enum's value k.
template <auto M>
OptionInfo choice(const char* name, std::vector<std::string> names, const char* doc, bool case_parameter) {
  using Enum = std::remove_reference_t<decltype(std::declval<SolverOptions&>().*M)>;
  OptionInfo o = row(name, OptionInfo::Type::Choice, "", doc, case_parameter);
  o.choices = std::move(names);
  o.get_index = [](const SolverOptions& s) { return static_cast<int>(s.*M); };
  o.set_index = [](SolverOptions& s, int k) { s.*M = static_cast<Enum>(k); };
  return o;
}
inline std::vector<std::string> kernel_names() {
  std::vector<std::string> names;
  for (const KernelInfo& k : kernel_table) names.emplace_back(k.name);
  return names;
}
}  // namespace option_rows

/// Every option of SolverOptions, in the order the API and the case tables list them. The ranges
/// are the checks of validate(); the docs are those `sphimpact run CASE --help` prints.
inline const std::vector<OptionInfo>& option_table() {
  using namespace option_rows;
  using S = SolverOptions;
  static const std::vector<OptionInfo> table = {
      real("spacing", &S::spacing, above(0.0), "m", "initial particle spacing dx (also the artificial-stress reference)",
           false),
      choice<&S::plane>("plane", {"strain", "stress"}, "2D only: plane strain or plane stress", false),
      choice<&S::geometry>("geometry", {"planar", "axisymmetric"},
                           "2D only: planar, or a body of revolution about the y axis (extensive quantities per radian)",
                           false),
      choice<&S::kernel>("kernel", kernel_names(), "smoothing kernel", true),
      real("h_factor", &S::h_factor, closed(0.8, 3.0), "", "smoothing length h / dx", true),
      real("cfl", &S::cfl, left_open(0.0, 1.0), "", "Courant factor of the automatic time step", true),
      real("fixed_dt", &S::fixed_dt, at_least(0.0), "s", "fixed time step (0 = automatic)", false),
      real("av_alpha", &S::av_alpha, at_least(0.0), "", "artificial viscosity, linear coefficient", true),
      real("av_beta", &S::av_beta, at_least(0.0), "", "artificial viscosity, quadratic coefficient", true),
      real("av_eta", &S::av_eta, left_open(0.0, 1.0), "", "artificial viscosity singularity guard (eta^2 h^2 added to r^2)",
           false),
      choice<&S::viscosity_switch>("viscosity_switch", {"none", "balsara"},
                                   "artificial viscosity switch: none, or balsara (each pair's term times its ends' "
                                   "mean |div v| / (|div v| + |curl v| + 1e-4 c / h): off in shear and rotation)",
                                   true),
      real("as_epsilon", &S::as_epsilon, closed(0.0, 1.0), "", "artificial stress factor (0 = off)", true),
      real("as_exponent", &S::as_exponent, closed(1.0, 8.0), "", "artificial stress exponent n of (W(r) / W(dx))^n",
           false),
      flag("xsph", &S::xsph, "XSPH position smoothing", true),
      real("xsph_epsilon", &S::xsph_epsilon, closed(0.0, 1.0), "", "XSPH factor", true),
      flag("kernel_correction", &S::kernel_correction, "corrected kernel gradients (Bonet-Lok)", true),
      real("correction_threshold", &S::correction_threshold, open(0.0, 1.0), "",
           "a particle whose det(K)^(1/dim) falls below this keeps the uncorrected gradient", false),
      choice<&S::formulation>("formulation", {"updated", "total"}, "updated- or total-Lagrangian SPH", true),
      real("hourglass_alpha", &S::hourglass_alpha, closed(0.0, 100.0), "",
           "total-Lagrangian hourglass penalty (0 = off)", true),
      flag("hourglass_yield", &S::hourglass_yield, "hourglass spring of plastic pairs yields at their flow stress",
           true),
      integer("gradient_order", &S::gradient_order, closed(1, 2),
              "total-Lagrangian reference gradient: 1 corrected kernel gradient, 2 quadratic-consistent (MLS) weights",
              true),
      real("speed_limit", &S::speed_limit, above(0.0), "",
           "a particle faster than this many times its sound speed stops the run as unstable (exit status 3)", true),
      real("skin_factor", &S::skin_factor, closed(0.0, 1.0), "", "Verlet skin as a fraction of the kernel support radius",
           false),
      real("contact_modulus", &S::contact_modulus, at_least(0.0), "Pa",
           "penalty contact modulus between bodies (0 = the largest Young's modulus of the bodies)", false),
      real("contact_distance_factor", &S::contact_distance_factor, left_open(0.0, 2.0), "", "contact distance / dx",
           false),
      real("contact_friction_static", &S::contact_friction_static, closed(0.0, 10.0), "",
           "static Coulomb friction coefficient of the contact (0 = frictionless)", true),
      real("contact_friction_kinetic", &S::contact_friction_kinetic, closed(0.0, 10.0), "",
           "kinetic Coulomb friction coefficient of the contact, at most the static one", true),
      real("contact_friction_decay", &S::contact_friction_decay, at_least(0.0), "s/m",
           "decay of the friction coefficient from static to kinetic with slip speed s: exp(-decay s)", true),
      real("contact_friction_damping", &S::contact_friction_damping, left_open(0.0, 1.0), "",
           "friction's stick branch: viscous regularisation, a fraction of the normal spring's critical damping",
           false),
      real("gravity_x", &S::gravity_x, closed(-1e6, 1e6), "m/s^2", "uniform body force per unit mass, x", false),
      real("gravity_y", &S::gravity_y, closed(-1e6, 1e6), "m/s^2", "uniform body force per unit mass, y", false),
      real("gravity_z", &S::gravity_z, closed(-1e6, 1e6), "m/s^2", "uniform body force per unit mass, z (3D only)",
           false),
      flag("reorder", &S::reorder, "re-sort the particles along a space-filling curve for cache locality", false),
      flag("fused_step", &S::fused_step,
           "total-Lagrangian: a single elastic body in sweep order steps as one wavefront (same results)", false),
  };
  return table;
}

inline void SolverOptions::validate() const {
  for (const OptionInfo& o : option_table()) o.check(*this);
  auto need = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(what);
  };
  need(!(formulation == Formulation::TotalLagrangian && xsph),
       "xsph must be off with the total-Lagrangian formulation (positions follow the velocity)");
  need(gradient_order == 1 || (formulation == Formulation::TotalLagrangian && kernel_correction),
       "gradient_order 2 needs the total-Lagrangian formulation with kernel_correction on");
  need(!axisymmetric() || formulation == Formulation::TotalLagrangian,
       "geometry axisymmetric needs formulation total (the total-Lagrangian scheme)");
  need(!axisymmetric() || gradient_order == 1, "geometry axisymmetric needs gradient_order 1");
  if (contact_friction_kinetic > contact_friction_static)
    throw std::invalid_argument("contact_friction_kinetic must be at most contact_friction_static (" +
                                OptionInfo::format(contact_friction_static) + "), got " +
                                OptionInfo::format(contact_friction_kinetic));
  need(!axisymmetric() || gravity_x == 0.0,
       "geometry axisymmetric takes gravity along its axis only: gravity_x must be 0");
  need(!axisymmetric() || plane == PlaneKind::Strain,
       "geometry axisymmetric takes no plane option: plane must stay 'strain' (the default)");
}

}  // namespace sphimpact

#pragma once
// Structure-of-arrays particle data. Every field is one contiguous std::vector<double> laid out
// component-major: component c of particle i is field[c * n + i]. A pair loop therefore streams
// through x[0..n), then y[0..n), ..., which vectorises and keeps each component's cache lines hot.
//
// Ownership: the ParticleStore owns every array. The arrays are reallocated only by append(), which
// refuses while Python views of them are alive (pin count > 0), so a view can never dangle.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace sphimpact {

/// What a particle's motion obeys. Fixed particles (clamps) never move; prescribed-velocity
/// particles move with a given constant velocity. Both still carry stress: they are material.
enum class ParticleKind : std::int32_t { Free = 0, Fixed = 1, PrescribedVelocity = 2 };

/// Number of stored components of the symmetric deviatoric stress: 2D keeps S_zz (plane strain
/// has a non-zero S_zz; plane stress needs it to hold sigma_zz = 0). Order xx, yy, zz, xy[, yz, zx].
template <int Dim>
constexpr int sym_components() { return Dim == 2 ? 4 : 6; }

template <int Dim>
struct ParticleStore {
  static constexpr int kSym = sym_components<Dim>();
  std::size_t n = 0;

  // --- state (SI units) -------------------------------------------------------------------
  std::vector<double> position;            // m, Dim components
  std::vector<double> reference_position;  // m, position when the particle was created
  std::vector<double> velocity;            // m/s
  std::vector<double> prescribed_velocity; // m/s, used by PrescribedVelocity particles
  std::vector<double> mass;                // kg (2D: kg per metre of depth)
  std::vector<double> density;             // kg/m^3, SPH (in-plane) density: mass / volume
  std::vector<double> thickness_ratio;     // current / initial out-of-plane thickness (plane stress), else 1
  std::vector<double> deviatoric_stress;   // Pa, kSym components
  std::vector<double> internal_energy;     // J/kg, elastic + heat (includes viscous heating)
  std::vector<double> viscous_heat;        // J/kg, the part of internal_energy from artificial viscosity
  std::vector<double> plastic_strain;      // -, equivalent plastic strain
  std::vector<double> plastic_work;        // J/kg, the part of internal_energy dissipated by plastic flow
  std::vector<double> added_mass;          // kg (2D: kg/m), inertia carried without volume (lumped masses)
  // --- derived each step -----------------------------------------------------------------
  std::vector<double> pressure;            // Pa
  std::vector<double> sound_speed;         // m/s, longitudinal
  std::vector<double> acceleration;        // m/s^2
  std::vector<double> force;               // N (2D: N/m), internal force; for fixed particles the reaction
  std::vector<double> velocity_gradient;   // 1/s, Dim*Dim components, row-major (dv_a/dx_b at a*Dim+b)
  std::vector<double> correction;          // Dim*Dim kernel-gradient correction matrix (identity if off)
  std::vector<double> xsph_velocity;       // m/s, XSPH smoothing term applied at the next drift
  std::vector<double> plastic_strain_rate; // 1/s, d eps_p / dt over the last step
  std::vector<double> flow_stress;         // Pa, current yield stress (0 for elastic bodies)
  std::vector<double> deformation_gradient;  // Dim*Dim, row-major; total-Lagrangian only (else 0)
  // --- identity --------------------------------------------------------------------------
  std::vector<std::int32_t> kind;          // ParticleKind
  std::vector<std::int32_t> body;          // index of the body the particle belongs to
  std::vector<std::int64_t> id;            // stable identity (survives reordering)

  int pins = 0;               // live Python views; append() refuses while > 0
  std::int64_t next_id = 0;   // ids are never reused, whatever reordering does to indices

  /// A named float field and its component count, for bindings and writers.
  struct FieldRef {
    std::vector<double>* data = nullptr;
    int components = 0;
  };
  FieldRef field(const std::string& name) {
    if (name == "position") return {&position, Dim};
    if (name == "reference_position") return {&reference_position, Dim};
    if (name == "velocity") return {&velocity, Dim};
    if (name == "prescribed_velocity") return {&prescribed_velocity, Dim};
    if (name == "mass") return {&mass, 1};
    if (name == "density") return {&density, 1};
    if (name == "thickness_ratio") return {&thickness_ratio, 1};
    if (name == "deviatoric_stress") return {&deviatoric_stress, kSym};
    if (name == "internal_energy") return {&internal_energy, 1};
    if (name == "viscous_heat") return {&viscous_heat, 1};
    if (name == "pressure") return {&pressure, 1};
    if (name == "sound_speed") return {&sound_speed, 1};
    if (name == "acceleration") return {&acceleration, Dim};
    if (name == "force") return {&force, Dim};
    if (name == "velocity_gradient") return {&velocity_gradient, Dim * Dim};
    if (name == "correction") return {&correction, Dim * Dim};
    if (name == "xsph_velocity") return {&xsph_velocity, Dim};
    if (name == "plastic_strain") return {&plastic_strain, 1};
    if (name == "plastic_work") return {&plastic_work, 1};
    if (name == "added_mass") return {&added_mass, 1};
    if (name == "plastic_strain_rate") return {&plastic_strain_rate, 1};
    if (name == "flow_stress") return {&flow_stress, 1};
    if (name == "deformation_gradient") return {&deformation_gradient, Dim * Dim};
    throw std::invalid_argument("unknown particle field '" + name + "'");
  }
  static std::vector<std::string> field_names() {
    return {"position", "reference_position", "velocity", "prescribed_velocity", "mass", "density",
            "thickness_ratio", "deviatoric_stress", "internal_energy", "viscous_heat", "pressure",
            "sound_speed", "acceleration", "force", "velocity_gradient", "correction", "xsph_velocity",
            "plastic_strain", "plastic_work", "added_mass", "plastic_strain_rate", "flow_stress",
            "deformation_gradient"};
  }

  double* comp(std::vector<double>& f, int c) { return f.data() + static_cast<std::size_t>(c) * n; }
  const double* comp(const std::vector<double>& f, int c) const {
    return f.data() + static_cast<std::size_t>(c) * n;
  }

  /// Grow every field by `add` particles; new entries are zero (kind Free, body -1, fresh ids).
  void append(std::size_t add) {
    if (pins > 0)
      throw std::runtime_error("cannot add particles while " + std::to_string(pins) +
                               " view(s) of the particle arrays are alive; delete the views first");
    const std::size_t old = n, nn = n + add;
    auto grow = [&](std::vector<double>& f, int ncomp) {
      std::vector<double> g(static_cast<std::size_t>(ncomp) * nn, 0.0);
      for (int c = 0; c < ncomp; ++c)
        for (std::size_t i = 0; i < old; ++i) g[c * nn + i] = f[c * old + i];
      f.swap(g);
    };
    grow(position, Dim); grow(reference_position, Dim); grow(velocity, Dim);
    grow(prescribed_velocity, Dim); grow(mass, 1); grow(density, 1); grow(thickness_ratio, 1);
    grow(deviatoric_stress, kSym); grow(internal_energy, 1); grow(viscous_heat, 1);
    grow(pressure, 1); grow(sound_speed, 1); grow(acceleration, Dim); grow(force, Dim);
    grow(velocity_gradient, Dim * Dim); grow(correction, Dim * Dim); grow(xsph_velocity, Dim);
    grow(plastic_strain, 1); grow(plastic_work, 1); grow(added_mass, 1); grow(plastic_strain_rate, 1);
    grow(flow_stress, 1); grow(deformation_gradient, Dim * Dim);
    kind.resize(nn, static_cast<std::int32_t>(ParticleKind::Free));
    body.resize(nn, -1);
    id.resize(nn);
    for (std::size_t i = old; i < nn; ++i) id[i] = next_id++;
    n = nn;
  }
};

}  // namespace sphimpact

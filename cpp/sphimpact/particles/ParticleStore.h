#pragma once
// Structure-of-arrays particle data. Every field is one contiguous std::vector<double> laid out
// component-major: component c of particle i is field[c * n + i]. A pair loop therefore streams
// through x[0..n), then y[0..n), ..., which vectorises and keeps each component's cache lines hot.
//
// Ownership: the ParticleStore owns every array. The arrays are reallocated only by append(), which
// refuses while Python views of them are alive (pin count > 0), so a view can never dangle.
#include <algorithm>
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
  std::vector<double> johnson_cook_damage; // -, sum d eps_p / eps_f of a johnson_cook failure criterion
  std::vector<double> damage;              // -, the largest damage D of the particle's bonds (0 intact, 1 broken)
  std::vector<double> broken_bonds;        // -, how many of the particle's bonds are fully broken
  std::vector<double> failed;              // 1 where the material point has failed (no stress, contact only), else 0
  std::vector<double> spacing;             // m, the particle's own reference spacing (graded total-
                                           // Lagrangian body: h_i = h_factor spacing_i); 0 = the options'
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

  /// Visit every float field as f(name, vector, components), in the order of field_names(). The one
  /// list of fields: lookup by name, growth and reordering all go through it.
  template <class F>
  void for_each_field(F&& f) {
    f("position", position, Dim); f("reference_position", reference_position, Dim);
    f("velocity", velocity, Dim); f("prescribed_velocity", prescribed_velocity, Dim);
    f("mass", mass, 1); f("density", density, 1); f("thickness_ratio", thickness_ratio, 1);
    f("deviatoric_stress", deviatoric_stress, kSym); f("internal_energy", internal_energy, 1);
    f("viscous_heat", viscous_heat, 1); f("pressure", pressure, 1); f("sound_speed", sound_speed, 1);
    f("acceleration", acceleration, Dim); f("force", force, Dim);
    f("velocity_gradient", velocity_gradient, Dim * Dim); f("correction", correction, Dim * Dim);
    f("xsph_velocity", xsph_velocity, Dim); f("plastic_strain", plastic_strain, 1);
    f("plastic_work", plastic_work, 1); f("added_mass", added_mass, 1);
    f("plastic_strain_rate", plastic_strain_rate, 1); f("flow_stress", flow_stress, 1);
    f("deformation_gradient", deformation_gradient, Dim * Dim);
    f("johnson_cook_damage", johnson_cook_damage, 1); f("damage", damage, 1); f("broken_bonds", broken_bonds, 1);
    f("failed", failed, 1);
    f("spacing", spacing, 1);
  }

  /// A named float field and its component count, for bindings and writers.
  struct FieldRef {
    std::vector<double>* data = nullptr;
    int components = 0;
  };
  FieldRef field(const std::string& name) {
    FieldRef out;
    for_each_field([&](const char* nm, std::vector<double>& v, int c) {
      if (name == nm) out = {&v, c};
    });
    if (!out.data) throw std::invalid_argument("unknown particle field '" + name + "'");
    return out;
  }
  static std::vector<std::string> field_names() {
    std::vector<std::string> names;
    ParticleStore<Dim>().for_each_field([&](const char* nm, std::vector<double>&, int) { names.push_back(nm); });
    return names;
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
    for_each_field([&](const char*, std::vector<double>& f, int ncomp) {
      std::vector<double> g(static_cast<std::size_t>(ncomp) * nn, 0.0);
      for (int c = 0; c < ncomp; ++c)
        for (std::size_t i = 0; i < old; ++i) g[c * nn + i] = f[c * old + i];
      f.swap(g);
    });
    kind.resize(nn, static_cast<std::int32_t>(ParticleKind::Free));
    body.resize(nn, -1);
    id.resize(nn);
    for (std::size_t i = old; i < nn; ++i) id[i] = next_id++;
    n = nn;
  }

  /// Reorder the particles: the particle at index order[k] moves to index k (order is a permutation
  /// of 0..n-1). Every field moves with it, ids included, so identities survive. In place for the
  /// caller (a live view keeps its memory but would see other particles: the solver does not reorder
  /// while the store is pinned).
  void permute(const std::vector<std::uint32_t>& order) {
    if (order.size() != n) throw std::invalid_argument("permute: order must list every particle once");
    std::vector<double> tmp;
    for_each_field([&](const char*, std::vector<double>& f, int ncomp) { permute_field(f, ncomp, order, tmp); });
    auto permute_int = [&](auto& v) {
      auto g = v;
      for (std::size_t k = 0; k < n; ++k) g[k] = v[order[k]];
      v.swap(g);
    };
    permute_int(kind);
    permute_int(body);
    permute_int(id);
  }

  /// Reorder one component-major array of ncomp components the same way (for solver-side state).
  void permute_field(std::vector<double>& f, int ncomp, const std::vector<std::uint32_t>& order,
                     std::vector<double>& tmp) const {
    if (f.empty()) return;
    tmp.resize(f.size());
    for (int c = 0; c < ncomp; ++c)
      for (std::size_t k = 0; k < n; ++k) tmp[c * n + k] = f[c * n + order[k]];
    std::copy(tmp.begin(), tmp.end(), f.begin());  // keep f's buffer: a view of it stays valid
  }
};

}  // namespace sphimpact

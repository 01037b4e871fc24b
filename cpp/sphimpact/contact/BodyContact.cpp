#include "sphimpact/contact/BodyContact.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "sphimpact/geometry/Geometry.h"
#include "sphimpact/solver/FieldAccess.h"

namespace sphimpact {
using namespace detail;

template <int Dim>
void BodyContact<Dim>::build(const SolverContext<Dim>& c, double skin,
                             const std::function<std::size_t(std::size_t, std::size_t)>& bond_of) {
  if (c.bodies.size() > 1 || c.fracturing()) {
    // Different groups meet: each body is one group, except that in a fracturing body every
    // particle is its own (groups of bodies are negative, of particles their index).
    group_.resize(c.p.n);
    for (std::size_t i = 0; i < c.p.n; ++i) {
      const int b = c.p.body[i];
      group_[i] = c.bodies[b].material.failure.active() ? static_cast<std::int32_t>(i) : -1 - b;
    }
    build_neighbour_list<Dim>(c.p.position.data(), c.p.n, law(c).distance + skin, group_.data(), GroupMode::Different,
                              list_);
    candidate_bond_.assign(list_.size(), kNoBond);
    for (std::size_t i = 0; i < c.p.n; ++i)
      for (std::size_t q = list_.offset[i]; q < list_.offset[i + 1]; ++q)
        if (c.p.body[i] == c.p.body[list_.index[q]] && bond_of) candidate_bond_[q] = bond_of(i, list_.index[q]);
  } else {
    list_ = NeighbourList{std::vector<std::size_t>(c.p.n + 1, 0), {}};
  }
}

template <int Dim>
PenaltyContact BodyContact<Dim>::law(const SolverContext<Dim>& c) const {
  PenaltyContact pc;
  pc.modulus = c.opt.contact_modulus;
  if (pc.modulus == 0.0)
    for (const Body& b : c.bodies) pc.modulus = std::max(pc.modulus, b.material.youngs_modulus);
  // Graded: the widest pair's law, which the candidates' radius needs; each pair takes its own.
  const double dx = c.graded() ? c.dx_max : c.opt.spacing;
  pc.area = std::pow(dx, Dim - 1);
  pc.distance = c.opt.contact_distance_factor * dx;
  return pc;
}

// Gathered per particle over its contact candidates.
template <int Dim>
void BodyContact<Dim>::apply(SolverContext<Dim>& c, const double* damage, const double* break_length) {
  energy_ = 0.0;
  if (list_.size() == 0) return;
  PhaseTimer timer(c.times.forces);
  const PenaltyContact law = this->law(c);
  pot_.assign(c.p.n, 0.0);
  with_geometry<Dim>(c.opt.geometry, [&](auto geometry) { apply_pairs(c, damage, break_length, law, geometry); });
  for (std::size_t i = 0; i < c.p.n; ++i) energy_ += pot_[i];  // serial: thread-independent sum
}

template <int Dim>
template <class G>
void BodyContact<Dim>::apply_pairs(SolverContext<Dim>& c, const double* damage, const double* break_length,
                                   const PenaltyContact law, G) {
  ParticleStore<Dim>& p = c.p;
  const std::size_t N = p.n;
  const std::int64_t NN = static_cast<std::int64_t>(N);
  std::vector<double>& pot = pot_;
  const double* const dx_of = c.graded() ? c.dx_of.data() : nullptr;
  const double factor = c.opt.contact_distance_factor;
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < NN; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    const Vec<Dim> xi = load_vec<Dim>(p.position, N, i);
    Vec<Dim> F = Vec<Dim>::Zero();
    double u = 0.0;
    for (std::size_t q = list_.offset[i]; q < list_.offset[i + 1]; ++q) {
      const std::size_t j = list_.index[q];
      const Vec<Dim> xij = xi - load_vec<Dim>(p.position, N, j);
      const double r = xij.norm();
      PenaltyContact pair_law = law;
      if (dx_of) {  // graded: the distance and area of the pair's mean spacing (fixed: still a potential)
        const double dx = 0.5 * (dx_of[i] + dx_of[j]);
        pair_law.area = std::pow(dx, Dim - 1);
        pair_law.distance = factor * dx;
      }
      if (r >= pair_law.distance || r == 0.0) continue;
      if (damage) {
        const std::size_t b = candidate_bond_[q];
        if (b != kNoBond) {
          if (damage[b] < 1.0) continue;  // still bonded: the bond holds the pair
          // A broken bond's contact starts at its length when it broke, so that breaking stores
          // no contact energy (a bond may break shorter than r_c, e.g. across a Poisson contraction).
          pair_law.distance = std::min(pair_law.distance, break_length[b]);
          if (r >= pair_law.distance) continue;
        }
      }
      // A body of revolution: the rings' contact per radian, over the arc of their mean radius.
      const double arc = G::contact_arc(xi(0), p.position[j]);
      F += (arc * pair_law.force(r) / r) * xij;
      u += 0.5 * arc * pair_law.potential(r);  // half: the pair is met again from j
    }
    if (u == 0.0) continue;
    const double inertia = p.mass[i] + p.added_mass[i];
    for (int a = 0; a < Dim; ++a) {
      p.force[a * N + i] += F(a);
      p.acceleration[a * N + i] += F(a) / inertia;
    }
    pot[i] = u;
  }
}

template class BodyContact<2>;
template class BodyContact<3>;

}  // namespace sphimpact

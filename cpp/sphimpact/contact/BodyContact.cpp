#include "sphimpact/contact/BodyContact.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sphimpact/distributed/Domain.h"
#include "sphimpact/geometry/Geometry.h"
#include "sphimpact/solver/FieldAccess.h"

namespace sphimpact {
using namespace detail;

template <int Dim>
void BodyContact<Dim>::build(const SolverContext<Dim>& c, double skin,
                             const std::function<std::size_t(std::size_t, std::size_t)>& bond_of,
                             const SearchScope<Dim>* scope) {
  if (lists(c)) {
    // Different groups meet: each body is one group, except that in a fracturing body every
    // particle is its own (groups of bodies are negative, of particles their index).
    group_.resize(c.p.n);
    for (std::size_t i = 0; i < c.p.n; ++i) {
      const int b = c.p.body[i];
      group_[i] = c.bodies[b].material.failure.active() ? static_cast<std::int32_t>(i) : -1 - b;
    }
    const double radius = candidate_radius(c, skin);
    if (scope)
      build_neighbour_rows<Dim>(c.p.position.data(), c.p.n, scope->grid, radius, scope->points.data(),
                                scope->points.size(), scope->row_begin, scope->row_end, group_.data(),
                                GroupMode::Different, list_);
    else
      build_neighbour_list<Dim>(c.p.position.data(), c.p.n, radius, group_.data(), GroupMode::Different, list_);
    candidate_bond_.assign(list_.size(), kNoBond);
    for (std::size_t i = 0; i < c.p.n; ++i)
      for (std::size_t q = list_.offset[i]; q < list_.offset[i + 1]; ++q)
        if (c.p.body[i] == c.p.body[list_.index[q]] && bond_of) candidate_bond_[q] = bond_of(i, list_.index[q]);
  } else {
    list_ = NeighbourList{std::vector<std::size_t>(c.p.n + 1, 0), {}};
  }
  double listed = list_.size() > 0 ? 1.0 : 0.0;
  if (c.domain) c.domain->max(&listed, 1);
  listed_anywhere_ = listed > 0.0;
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
void BodyContact<Dim>::apply(SolverContext<Dim>& c, const double* damage, const double* break_length, double dt) {
  energy_ = 0.0;
  const Friction friction = BodyContact::friction(c.opt);
  const std::size_t N = c.p.n;
  if (friction.active() && friction_force_.size() != static_cast<std::size_t>(Dim) * N) {
    // First evaluation (or bodies added since): no force yet that a kick has used.
    friction_force_.assign(static_cast<std::size_t>(Dim) * N, 0.0);
    friction_power_.assign(N, 0.0);
  }
  if (friction.active() && walls_move_ && wall_drag_.size() != N) wall_drag_.assign(N, 0.0);
  if (!listed_anywhere_ && walls_.empty()) return;
  PhaseTimer timer(c.times.forces);
  const PenaltyContact law = this->law(c);
  pot_.assign(N, 0.0);
  with_geometry<Dim>(c.opt.geometry, [&](auto geometry) {
    if (walls_.empty()) {
      if (friction.active()) apply_pairs<true, false>(c, damage, break_length, law, friction, geometry);
      else apply_pairs<false, false>(c, damage, break_length, law, friction, geometry);
    } else {
      wall_force_.resize(walls_.size() * Dim * N);
      if (friction.active()) apply_pairs<true, true>(c, damage, break_length, law, friction, geometry);
      else apply_pairs<false, true>(c, damage, break_length, law, friction, geometry);
    }
  });
  // Over fixed blocks up a fixed tree (distributed/BlockSums.h): the same bits on any threads and ranks.
  const double* const pot = pot_.data();
  sum_.sum(c.domain, N, 1, [pot](std::size_t i, double* s) { s[0] += pot[i]; }, &energy_);
  if (friction.active() && dt > 0.0) {
    const double* const fp = friction_power_.data();
    double power = 0.0;
    sum_.sum(c.domain, N, 1, [fp](std::size_t i, double* s) { s[0] += fp[i]; }, &power);
    friction_work_ -= 0.5 * dt * power;
  }
  for (std::size_t k = 0; k < walls_.size() * Dim; ++k) {  // reaction = minus the sum of the walls' forces
    // A body of revolution's radial forces cancel around the circle: its walls' net force is axial.
    const bool radial = c.axisymmetric() && k % Dim == 0;
    const double r = radial ? 0.0 : -fixed_order_sum(&wall_force_[k * N], N);
    if (dt > 0.0) {
      const double impulse = 0.5 * dt * (reaction_[k] + r);
      impulse_[k] += impulse;
      RigidWall& w = walls_[k / Dim];
      // The particles' push on a wall of prescribed motion over the step, against its velocity: the
      // work it does on them. A free wall instead takes its closing kick from the new reaction.
      if (w.mass > 0.0) w.velocity[k % Dim] += 0.5 * dt * r / w.mass;
      else if (walls_move_) wall_work_ -= w.velocity[k % Dim] * impulse;
    }
    reaction_[k] = r;
  }
}

template <int Dim>
void BodyContact<Dim>::move_walls_to(double time) {
  wall_time_ = time;
  for (RigidWall& w : walls_)
    if (w.mass == 0.0)
      for (int a = 0; a < Dim; ++a) w.shift[a] = (time - w.given_time) * w.velocity[a];
}

template <int Dim>
void BodyContact<Dim>::advance_walls_to(double time) {
  const double dt = time - wall_time_;
  for (std::size_t k = 0; k < walls_.size(); ++k) {
    RigidWall& w = walls_[k];
    if (w.mass == 0.0) continue;
    for (int a = 0; a < Dim; ++a) {
      w.velocity[a] += 0.5 * dt * reaction_[k * Dim + a] / w.mass;
      w.shift[a] += dt * w.velocity[a];
    }
  }
  move_walls_to(time);
}

template <int Dim>
double BodyContact<Dim>::wall_kinetic() const {
  double e = 0.0;
  for (const RigidWall& w : walls_)
    for (int a = 0; a < Dim; ++a) e += 0.5 * w.mass * w.velocity[a] * w.velocity[a];
  return e;
}

template <int Dim>
void BodyContact<Dim>::restore_wall_motion(const std::vector<double>& velocity, const std::vector<double>& shift) {
  for (std::size_t k = 0; k < walls_.size(); ++k)
    for (int a = 0; a < Dim; ++a) {
      walls_[k].velocity[a] = velocity[k * Dim + a];
      walls_[k].shift[a] = shift[k * Dim + a];
    }
}

namespace {
// Copies a wall's velocity (nullptr: fixed) and mass, refusing what the run cannot hold.
template <int Dim>
void set_wall_motion(RigidWall& w, const SolverContext<Dim>& c, const double* velocity, double mass) {
  if (!(std::isfinite(mass) && mass >= 0.0))
    throw std::invalid_argument("rigid wall: mass must be >= 0 kg (0: prescribed motion), got " + std::to_string(mass));
  w.mass = mass;
  if (!velocity) return;
  for (int a = 0; a < Dim; ++a) {
    if (!std::isfinite(velocity[a])) throw std::invalid_argument("rigid wall: velocity must be finite");
    w.velocity[a] = velocity[a];
  }
  if (c.axisymmetric() && w.velocity[0] != 0.0)
    throw std::invalid_argument("rigid wall: axisymmetric walls move along the axis only (velocity's r component 0), got " +
                                std::to_string(w.velocity[0]) + " m/s");
}
}  // namespace

template <int Dim>
std::size_t BodyContact<Dim>::add_plane(const SolverContext<Dim>& c, const double* point, const double* normal,
                                        const double* velocity, double mass) {
  double n2 = 0.0;
  for (int a = 0; a < Dim; ++a) {
    if (!std::isfinite(point[a]) || !std::isfinite(normal[a]))
      throw std::invalid_argument("rigid plane: point and normal must be finite");
    n2 += normal[a] * normal[a];
  }
  if (!(n2 > 0.0)) throw std::invalid_argument("rigid plane: normal must be a nonzero vector, got length 0");
  RigidWall w;
  for (int a = 0; a < Dim; ++a) {
    w.point[a] = point[a];
    w.normal[a] = normal[a] / std::sqrt(n2);
  }
  set_wall_motion(w, c, velocity, mass);
  return push_wall(w);
}

template <int Dim>
std::size_t BodyContact<Dim>::add_surface(const SolverContext<Dim>& c, std::vector<double> vertices,
                                          std::vector<std::int64_t> faces, const double* velocity, double mass) {
  if (Dim != 3) throw std::invalid_argument("rigid surface: a triangulated surface needs a 3D simulation (2D: planes, polylines)");
  return add_wall_surface(c, std::move(vertices), std::move(faces), velocity, mass);
}

template <int Dim>
std::size_t BodyContact<Dim>::add_wall_surface(const SolverContext<Dim>& c, std::vector<double> vertices,
                                               std::vector<std::int64_t> faces, const double* velocity, double mass) {
  RigidWall w;
  set_wall_motion(w, c, velocity, mass);  // checked before the surface is kept
  surfaces_.emplace_back(std::move(vertices), std::move(faces), 0.5 * law(c).distance);
  w.surface = static_cast<std::int32_t>(surfaces_.size() - 1);
  return push_wall(w);
}

template <int Dim>
std::size_t BodyContact<Dim>::push_wall(RigidWall w) {
  w.given_time = wall_time_;
  walls_move_ = walls_move_ || w.moves();
  walls_.push_back(w);
  reaction_.resize(walls_.size() * Dim, 0.0);
  impulse_.resize(walls_.size() * Dim, 0.0);
  return walls_.size() - 1;
}

template <int Dim>
std::size_t BodyContact<Dim>::add_polyline(const SolverContext<Dim>& c, const std::vector<double>& points, bool closed,
                                           const double* velocity, double mass) {
  if (Dim != 2) throw std::invalid_argument("rigid polyline: a polyline wall is for 2D simulations (3D: a surface)");
  const std::size_t k = points.size() / 2;
  if (points.size() % 2 || k < 2) throw std::invalid_argument("rigid polyline: needs at least 2 points of 2 coordinates");
  if (closed && k < 3) throw std::invalid_argument("rigid polyline: a closed polyline needs at least 3 points");
  for (double v : points)
    if (!std::isfinite(v)) throw std::invalid_argument("rigid polyline: points must be finite");
  if (c.axisymmetric())
    for (std::size_t q = 0; q < k; ++q)
      if (points[2 * q] < 0.0)
        throw std::invalid_argument("rigid polyline: axisymmetric points need r = x >= 0, got " +
                                    std::to_string(points[2 * q]) + " m");
  // Each segment p -> q as a rectangle across z = 0, twice the reach high, wound so that its normal
  // is the segment's right-hand one: a query in z = 0 finds the segment's nearest point and side.
  const double half = 0.5 * law(c).distance;
  const std::size_t segments = closed ? k : k - 1;
  std::vector<double> vertices;
  std::vector<std::int64_t> faces;
  for (std::size_t q = 0; q < k; ++q)
    for (double z : {-half, half}) vertices.insert(vertices.end(), {points[2 * q], points[2 * q + 1], z});
  for (std::size_t s = 0; s < segments; ++s) {
    const auto a = static_cast<std::int64_t>(2 * s), b = static_cast<std::int64_t>(2 * ((s + 1) % k));
    if (points[2 * s] == points[b] && points[2 * s + 1] == points[b + 1])
      throw std::invalid_argument("rigid polyline: segment " + std::to_string(s) + " has no length (repeated point)");
    faces.insert(faces.end(), {a, b, b + 1, a, b + 1, a + 1});
  }
  return add_wall_surface(c, std::move(vertices), std::move(faces), velocity, mass);
}

template <int Dim>
void BodyContact<Dim>::gather(Domain& d, std::size_t n, bool everyone) {
  if (friction_force_.size() != static_cast<std::size_t>(Dim) * n) return;  // no friction (or not evaluated yet)
  for (int a = 0; a < Dim; ++a) d.gather(friction_force_.data() + static_cast<std::size_t>(a) * n, 1, d.cuts(), everyone);
}

template <int Dim>
void BodyContact<Dim>::permute(const ParticleStore<Dim>& p, const std::vector<std::uint32_t>& order) {
  std::vector<double> tmp;
  p.permute_field(friction_force_, Dim, order, tmp);
  p.permute_field(friction_power_, 1, order, tmp);
  if (!wall_drag_.empty()) p.permute_field(wall_drag_, 1, order, tmp);
}

template <int Dim>
template <bool kFriction, bool kWalls, class G>
void BodyContact<Dim>::apply_pairs(SolverContext<Dim>& c, const double* damage, const double* break_length,
                                   const PenaltyContact law, const Friction friction, G) {
  ParticleStore<Dim>& p = c.p;
  const std::size_t N = p.n;
  std::vector<double>& pot = pot_;
  const double* const dx_of = c.graded() ? c.dx_of.data() : nullptr;
  const double factor = c.opt.contact_distance_factor;
  const std::int64_t LO = static_cast<std::int64_t>(c.owned_begin()), HI = static_cast<std::int64_t>(c.owned_end());
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = LO; ii < HI; ++ii) {  // on ranks: its own particles
    const std::size_t i = static_cast<std::size_t>(ii);
    const Vec<Dim> xi = load_vec<Dim>(p.position, N, i);
    Vec<Dim> F = Vec<Dim>::Zero();
    double u = 0.0;
    [[maybe_unused]] Vec<Dim> vi, Ft;
    [[maybe_unused]] double drag = 0.0;  // v_w . (the moving walls' friction on i)
    if constexpr (kFriction) {
      vi = load_vec<Dim>(p.velocity, N, i);
      Ft = Vec<Dim>::Zero();
    }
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
          // Its stiffness is at most that of a spring over half the contact distance: a bond broken
          // far shorter (crushed failed points) would otherwise ring faster than the step resolves
          // and make energy.
          const double full = pair_law.distance;
          pair_law.distance = std::min(full, break_length[b]);
          if (r >= pair_law.distance) continue;
          if (pair_law.distance < kStiffestShare * full) pair_law.stiffness_length = kStiffestShare * full;
        }
      }
      // A body of revolution: the rings' contact per radian, over the arc of their mean radius.
      const double arc = G::contact_arc(xi(0), p.position[j]);
      const double normal = arc * pair_law.force(r);
      F += (normal / r) * xij;
      u += 0.5 * arc * pair_law.potential(r);  // half: the pair is met again from j
      if constexpr (kFriction) {
        // Every quantity below is the same seen from j (negated vectors, symmetric scalars), so
        // j's gather adds exactly minus this force.
        const Vec<Dim> n = xij / r;
        const Vec<Dim> vij = vi - load_vec<Dim>(p.velocity, N, j);
        const Vec<Dim> vt = vij - vij.dot(n) * n;
        const double s = vt.norm();
        if (s > 0.0) {
          const double mi = p.mass[i] + p.added_mass[i], mj = p.mass[j] + p.added_mass[j];
          const double stiffness = arc * pair_law.modulus * pair_law.area / pair_law.stiffness_over();
          Ft -= friction.factor(normal, stiffness, mi * mj / (mi + mj), s) * vt;
        }
      }
    }
    if constexpr (kWalls) {
      // The mirrored pair: the law at half the contact distance, the particle's own arc and mass.
      PenaltyContact wall_law = law;
      wall_law.distance = 0.5 * law.distance;
      const double arc = G::contact_arc(xi(0), xi(0));
      const double mi = p.mass[i] + p.added_mass[i];
      for (std::size_t w = 0; w < walls_.size(); ++w) {
        // The wall's signed distance d and the direction n it pushes in: a plane's normal, or the
        // nearest point of a surface (3D only).
        Vec<Dim> n = Vec<Dim>::Zero();
        double d = wall_law.distance;
        // A moving wall: the particle seen from where the wall was given.
        const Vec<Dim> vw = Eigen::Map<const Vec<Dim>>(walls_[w].velocity);
        const Vec<Dim> xw = walls_move_ ? Vec<Dim>(xi - Eigen::Map<const Vec<Dim>>(walls_[w].shift)) : xi;
        if (walls_[w].surface < 0) {
          n = Eigen::Map<const Vec<Dim>>(walls_[w].normal);
          d = (xw - Eigen::Map<const Vec<Dim>>(walls_[w].point)).dot(n);
        } else if constexpr (Dim == 3) {
          if (!surfaces_[static_cast<std::size_t>(walls_[w].surface)].nearest(xw, d, n)) d = wall_law.distance;
        } else {  // a 2D polyline, held as its extrusion across z = 0 (add_polyline)
          Eigen::Vector3d n3;
          if (surfaces_[static_cast<std::size_t>(walls_[w].surface)].nearest(Eigen::Vector3d(xw(0), xw(1), 0.0), d, n3))
            n = n3.template head<Dim>();
          else
            d = wall_law.distance;
        }
        Vec<Dim> Fw = Vec<Dim>::Zero();
        if (d < wall_law.distance) {
          const double normal = arc * wall_law.force(d);
          Fw = normal * n;
          u += arc * wall_law.potential(d);  // whole: the wall has no gather of its own
          if constexpr (kFriction) {
            const Vec<Dim> vr = walls_move_ ? Vec<Dim>(vi - vw) : vi;  // the slip relative to the wall
            const Vec<Dim> vt = vr - vr.dot(n) * n;
            const double s = vt.norm();
            if (s > 0.0) {
              const double stiffness = arc * wall_law.modulus * wall_law.area / wall_law.distance;
              const Vec<Dim> f = -friction.factor(normal, stiffness, mi, s) * vt;
              Ft += f;
              Fw += f;
              if (walls_move_) drag += vw.dot(f);
            }
          }
          F += normal * n;
          if constexpr (G::kind == Geometry::Axisymmetric) {
            // The ring's stored energy r U(d) grows with its radius: minus its r-derivative too,
            // so that the wall's force derives from it (a ring expanding in contact does work).
            const double hoop = -wall_law.potential(d);
            F(0) += hoop;
            Fw(0) += hoop;
          }
        }
        for (int a = 0; a < Dim; ++a) wall_force_[(w * Dim + a) * N + i] = Fw(a);
      }
    }
    if constexpr (kFriction) {
      // Stored whether or not i is in contact now: the next step's trapezoid starts from it.
      double power = 0.0;
      for (int a = 0; a < Dim; ++a) {
        power += vi(a) * (friction_force_[a * N + i] + Ft(a));
        friction_force_[a * N + i] = Ft(a);
      }
      if constexpr (kWalls) {
        // A moving wall's friction dissipates at its slip relative to the wall: take off its own
        // power (the wall's share, in wall_work).
        if (walls_move_) {
          power -= wall_drag_[i] + drag;
          wall_drag_[i] = drag;
        }
      }
      friction_power_[i] = power;
      F += Ft;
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

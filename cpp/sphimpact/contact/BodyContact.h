#pragma once
// Penalty contact between bodies (internal to the solver): the candidate list of pairs of
// particles of different bodies and the pass that adds the pair law of PenaltyContact.h to the
// forces. Each pair is seen from both sides, so the forces are equal and opposite to round-off
// and thread-independent. A fracturing body is in contact with itself too, between particles no
// longer bonded (broken bonds and pairs that were never neighbours): the law pushes apart and
// never pulls, so crack faces neither pass through each other nor glue back together. With the
// friction options (Friction.h) each pair also takes a tangential force against its relative slip,
// by the same gather from both sides, and the work friction dissipates is integrated here.
// Rigid walls (planes, and in 3D triangulated surfaces, RigidSurface.h) take part in the same
// gather: a particle at signed distance d < r_c/2 from a wall (its mirror image at 2d) is pushed out
// by the pair law with r_c / 2, the mirrored pair's spring, and takes the same friction; each
// wall's reaction and its impulse are summed. A wall may translate, at a constant velocity or freely
// with a mass: the slip is then taken relative to it, and its work (or kinetic energy) enters the balance.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include "sphimpact/contact/Friction.h"
#include "sphimpact/contact/PenaltyContact.h"
#include "sphimpact/contact/RigidSurface.h"
#include "sphimpact/distributed/BlockSums.h"
#include "sphimpact/neighbours/CellList.h"
#include "sphimpact/solver/SolverContext.h"

namespace sphimpact {

/// A rigid wall: a plane, the half-space (x - point) . normal < 0 solid (normal a unit vector), or
/// (surface >= 0) the triangulated surface of that index, shifted by `shift` from where it was
/// given. Without a mass it translates at a constant velocity (0: fixed), shift = velocity (t -
/// given_time); with one (a free rigid body, translating only) its reaction drives it, by the same
/// kick-drift-kick as the particles.
struct RigidWall {
  double point[3] = {0.0, 0.0, 0.0};     // m, where given
  double normal[3] = {0.0, 0.0, 0.0};    // unit, out of the solid
  double velocity[3] = {0.0, 0.0, 0.0};  // m/s
  double shift[3] = {0.0, 0.0, 0.0};     // m, since given
  double given_time = 0.0;               // s: when it lay where given
  double mass = 0.0;                     // kg (2D kg/m, axisymmetric kg/rad); 0: prescribed motion
  std::int32_t surface = -1;
  bool moves() const { return mass > 0.0 || velocity[0] != 0.0 || velocity[1] != 0.0 || velocity[2] != 0.0; }
};

template <int Dim>
class BodyContact {
 public:
  /// The pair law of these bodies (the stiffest body's modulus unless the options give one).
  PenaltyContact law(const SolverContext<Dim>& c) const;
  /// The friction law of the options (inactive with contact_friction_static 0).
  static Friction friction(const SolverOptions& o) {
    return Friction{o.contact_friction_static, o.contact_friction_kinetic, o.contact_friction_decay,
                    o.contact_friction_damping};
  }
  /// Whether these bodies have candidates to list at all (several bodies, or one that fractures).
  static bool lists(const SolverContext<Dim>& c) { return c.bodies.size() > 1 || c.fracturing(); }
  /// The candidates' radius, m: the contact distance plus skin.
  double candidate_radius(const SolverContext<Dim>& c, double skin) const { return law(c).distance + skin; }
  /// Candidates: other bodies' particles within the contact distance plus skin, and a fracturing
  /// body's own (none with one body that does not fracture). bond_of(i, j): the scheme's bond
  /// index of a same-body pair, or kNoBond (asked once per candidate here, not per step). scope (on
  /// ranks): the rank's own rows only, searched among its halo on the whole run's grid, which lists
  /// them as a serial build does; nullptr: every row, among every particle.
  void build(const SolverContext<Dim>& c, double skin, const std::function<std::size_t(std::size_t, std::size_t)>& bond_of,
             const SearchScope<Dim>* scope = nullptr);
  /// Adds the contact forces to force and acceleration and sums the stored contact energy. damage,
  /// break_length: the scheme's per-bond arrays (a bond with D < 1 holds its pair, which is not in
  /// contact; a broken one's contact starts at its length when it broke), or nullptr. With friction,
  /// dt > 0 adds the step's dissipated work: trapezoidal in the force (the one the opening kick
  /// used and the new one) with the half-step velocity, as the hourglass work; dt = 0 (a set-up or
  /// the forces again after damage) only replaces the stored force.
  void apply(SolverContext<Dim>& c, const double* damage, const double* break_length, double dt);
  /// A rigid plane through point (where it lies at the walls' current time) with the outward normal
  /// (any length > 0), moving at velocity (m/s; nullptr: fixed), free with a mass > 0 (RigidWall);
  /// returns its wall index.
  std::size_t add_plane(const SolverContext<Dim>& c, const double* point, const double* normal,
                        const double* velocity = nullptr, double mass = 0.0);
  /// A rigid triangulated surface (3D only; RigidSurface.h): vertices m (where they lie now), 3 per
  /// vertex; faces 3 vertex indices each, counter-clockwise seen from outside; its motion as a
  /// plane's. Returns its wall index.
  std::size_t add_surface(const SolverContext<Dim>& c, std::vector<double> vertices, std::vector<std::int64_t> faces,
                          const double* velocity = nullptr, double mass = 0.0);
  /// A rigid polyline (2D): points m (x y per point, at least 2), open or closed, the particles on
  /// the right of each segment's direction (a closed obstacle counter-clockwise); its motion as a
  /// plane's. Held as a surface across z = 0. Returns its wall index.
  std::size_t add_polyline(const SolverContext<Dim>& c, const std::vector<double>& points, bool closed,
                           const double* velocity = nullptr, double mass = 0.0);
  /// A surface wall as given (a 3D surface, or a 2D polyline's extrusion), without the dimension check.
  std::size_t add_wall_surface(const SolverContext<Dim>& c, std::vector<double> vertices,
                               std::vector<std::int64_t> faces, const double* velocity, double mass);
  /// Places the walls at time (s) for the evaluations that follow, the free ones where they are.
  void move_walls_to(double time);
  /// A step to time: the free walls' opening kick (half the step at their last reaction over their
  /// mass) and drift, then move_walls_to(time); the closing kick is apply's, with the new reaction.
  void advance_walls_to(double time);
  /// Work the walls of prescribed motion have done on the particles since the start, J (2D J/m,
  /// axisymmetric J/rad): velocity . (minus the impulse of their reactions), step by step.
  double wall_work() const { return wall_work_; }
  /// Kinetic energy of the free walls, J (2D J/m, axisymmetric J/rad).
  double wall_kinetic() const;
  /// Checkpoint: each wall's velocity and shift as saved (Dim each), after the walls are added.
  void restore_wall_motion(const std::vector<double>& velocity, const std::vector<double>& shift);
  const std::vector<RigidWall>& walls() const { return walls_; }
  const std::vector<RigidSurface>& surfaces() const { return surfaces_; }
  /// The force the particles exert on wall w at the last evaluation, N (2D N/m, axisymmetric N/rad,
  /// where its radial component, which cancels around the circle, is 0).
  const double* reaction(std::size_t w) const { return &reaction_[w * Dim]; }
  /// Its time integral since the start, N s (trapezoidal over the forces each step's kicks used).
  const double* impulse(std::size_t w) const { return &impulse_[w * Dim]; }
  /// Checkpoint: the walls' carried sums, as saved (per wall Dim components each).
  void restore_walls(std::vector<double> reaction, std::vector<double> impulse) {
    reaction_ = std::move(reaction);
    impulse_ = std::move(impulse);
  }
  const std::vector<double>& reactions() const { return reaction_; }
  const std::vector<double>& impulses() const { return impulse_; }
  /// Friction state moves with its particles (Simulation::reorder_particles).
  void permute(const ParticleStore<Dim>& p, const std::vector<std::uint32_t>& order);
  /// Energy friction has dissipated since the start, J (2D J/m, axisymmetric J/rad), >= 0.
  double friction_work() const { return friction_work_; }
  /// The per-particle friction force of the last evaluation (component-major; empty without friction).
  const std::vector<double>& friction_force() const { return friction_force_; }
  /// On ranks: each rank's particles of the carried friction force into rank 0's array (everyone:
  /// into every rank's), as Simulation::gather does for the particle fields; n particles in all.
  void gather(Domain& d, std::size_t n, bool everyone);
  /// Per particle: the moving walls' friction force on it dotted with their velocities (W), last
  /// evaluation (empty unless a wall moves and there is friction).
  const std::vector<double>& wall_drag() const { return wall_drag_; }
  /// Checkpoint: the carried friction and moving-wall state, as saved.
  void restore_friction(std::vector<double> force, double work, std::vector<double> wall_drag, double wall_work) {
    friction_power_.assign(force.size() / Dim, 0.0);  // scratch, recomputed from the force before it is read
    friction_force_ = std::move(force);
    friction_work_ = work;
    wall_drag_ = std::move(wall_drag);
    wall_work_ = wall_work;
  }
  static constexpr std::size_t kNoBond = ~std::size_t{0};
  // A broken bond's contact spring is at most as stiff as one over this share of the contact distance.
  static constexpr double kStiffestShare = 0.5;
  double energy() const { return energy_; }
  std::size_t candidates() const { return list_.size(); }  // on ranks: of the rank's own rows
  const NeighbourList& list() const { return list_; }

 private:
  // apply's loop over the candidates in the geometry G (Geometry.h: the contact arc of a pair).
  // kFriction: the tangential law too; kWalls: the rigid walls too (separate instantiations, so
  // that runs without either keep their loop as it was).
  // walls_move_ adds the walls' motion (their place, the slip relative to them, their drag).
  template <bool kFriction, bool kWalls, class G>
  void apply_pairs(SolverContext<Dim>& c, const double* damage, const double* break_length, PenaltyContact law,
                   Friction friction, G);

  // Adds wall w (its shape and motion set), given at the walls' current time; returns its index.
  std::size_t push_wall(RigidWall w);

  NeighbourList list_;       // pairs of particles of different bodies (or a fracturing one) within r_c + skin
  bool listed_anywhere_ = false;  // some rank's list has a candidate (every rank then takes the contact pass's sums)
  std::vector<std::int32_t> group_;  // the candidates' grouping: the body, or each particle its own
  std::vector<std::size_t> candidate_bond_;  // per candidate entry its bond, or kNoBond
  double energy_ = 0.0;      // sum of the contact pair potentials, last evaluation
  distributed::BlockReduction sum_;  // the potentials' and the friction power's sums over blocks
  std::vector<double> pot_;  // per particle: its half of the contact potentials
  std::vector<double> friction_force_;  // per particle (Dim components): the friction force of the last evaluation
  std::vector<double> friction_power_;  // per particle: v . (old + new friction force), the trapezoid's integrand
  double friction_work_ = 0.0;          // dissipated by friction since the start
  std::vector<double> wall_drag_;  // per particle: sum over moving walls of v_w . (their friction on it)
  double wall_work_ = 0.0;          // done by the moving walls since the start
  double wall_time_ = 0.0;          // where the moving walls are: at their velocity times it
  bool walls_move_ = false;
  std::vector<RigidWall> walls_;
  std::vector<RigidSurface> surfaces_;
  std::vector<double> wall_force_;     // per wall, per component, per particle: the wall's force on it
  std::vector<double> reaction_, impulse_;  // per wall Dim components
};

}  // namespace sphimpact

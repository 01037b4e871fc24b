// The driver's side of a run over several ranks (distributed/Domain.h): what it refuses, handing it
// a domain, the exchange of positions and velocities after the drift, the contact candidates (each
// rank's own rows, listed among its halo; their x and v then received from their owners each
// evaluation), the time step's maxima over ranks, and the gather before output. No MPI here: the
// domain's implementation has it.
#include <algorithm>
#include <array>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "sphimpact/distributed/Domain.h"
#include "sphimpact/distributed/Partition.h"
#include "sphimpact/solver/Simulation.h"

namespace sphimpact {
using namespace detail;

namespace {
constexpr double kHaloMargin = 1e-6;  // relative
}  // namespace

// What a run over several ranks does not take yet, in one line each (checked again at the set-up,
// after every body was added).
template <int Dim>
void Simulation<Dim>::check_distributable() const {
  if (!domain_ || domain_->ranks() < 1) return;
  auto refuse = [](const std::string& what) { throw std::invalid_argument("ranks > 1: " + what + " is not distributed yet"); };
  if (!c_.total_lagrangian() && c_.fracturing()) refuse("a failure criterion with the updated-Lagrangian scheme");
  if (!contact_.walls().empty()) refuse("contact with rigid walls");
  if (c_.opt.has_gravity()) refuse("the body force (gravity_*)");
  if (has_prescribed_) refuse("a body with prescribed-velocity particles");
}

template <int Dim>
void Simulation<Dim>::distribute(std::shared_ptr<Domain> d) {
  if (!d) throw std::invalid_argument("distribute needs a domain");
  if (initialised_ || n_steps_ > 0) throw std::invalid_argument("distribute must come before the first step");
  domain_ = std::move(d);
  check_distributable();
  with_scheme([](auto& s) {
    if constexpr (std::is_same_v<std::decay_t<decltype(s)>, TotalLagrangian<Dim>>) s.set_distributed();
  });
}

template <int Dim>
void Simulation<Dim>::partition_ranks(const NeighbourList& family) {
  check_distributable();
  domain_->partition(family, c_.p.n, c_.p.id.data());
  c_.own_begin = domain_->begin();
  c_.own_end = domain_->end();
  c_.domain = domain_.get();  // from here on the passes take the rank's range
  with_scheme([&](auto& s) {
    if constexpr (std::is_same_v<std::decay_t<decltype(s)>, TotalLagrangian<Dim>>) s.partitioned(c_);
  });
  // The contact route is set by the list build that follows (evaluate's at the set-up, load_state's
  // or the next rebuild after a resume).
}

// Each rank's contact candidates owned elsewhere are its contact ghosts: the candidates are
// symmetric (i lists j where j lists i), so the family's plan applies to the rank's own rows as it is.
template <int Dim>
void Simulation<Dim>::contact_route() {
  if (contact_.list().offset.size() != c_.p.n + 1) return;  // not listed yet (a resumed run): set at its build
  domain_->set_route(Route::Contact, distributed::ghost_plan(contact_.list(), domain_->cuts(), domain_->rank()), c_.p.n);
}

// On ranks each lists its own rows only, among its halo: the particles of other ranks within the
// candidates' radius of one of its boxes (one per body, of its own particles of that body), whose
// positions their owners send. The search runs on the whole run's grid (from the ranks' boxes,
// exact as MIN and MAX are), so the rows are a serial build's.
template <int Dim>
void Simulation<Dim>::build_contact(double skin) {
  if (!c_.domain || !BodyContact<Dim>::lists(c_)) {
    contact_.build(c_, skin, bond_lookup());
    if (c_.domain) contact_route();
    return;
  }
  SearchScope<Dim> scope;
  {
    PhaseTimer timer(c_.times.exchange);
    const std::size_t n = c_.p.n, b = c_.own_begin, e = c_.own_end, K = c_.bodies.size();
    const double* x = c_.p.position.data();
    scope.points.resize(e - b);
    for (std::size_t i = b; i < e; ++i) scope.points[i - b] = static_cast<std::uint32_t>(i);
    std::array<double, Dim> lo, hi;
    const std::vector<double> boxes = rank_body_boxes(lo, hi);
    const double radius = contact_.candidate_radius(c_, skin);
    // A margin over the radius, so that rounding in the gaps to a box never drops a candidate.
    c_.domain->set_route_from_sends(
        Route::Halo, distributed::halo_sends<Dim>(x, n, boxes, K, b, e, c_.domain->rank(), radius * (1.0 + kHaloMargin)), n);
    for (const std::vector<std::uint32_t>& items : c_.domain->plan(Route::Halo).recv)
      scope.points.insert(scope.points.end(), items.begin(), items.end());
    std::sort(scope.points.begin(), scope.points.end());
    const FieldRef position{c_.p.position.data(), Dim};
    c_.domain->exchange_route(Route::Halo, 0, &position, 1);
    scope.grid = cell_grid<Dim>(lo, hi, radius, n);
    scope.row_begin = b;
    scope.row_end = e;
  }
  contact_.build(c_, skin, bond_lookup(), &scope);
  contact_route();
}

template <int Dim>
std::vector<double> Simulation<Dim>::rank_body_boxes(std::array<double, Dim>& lo, std::array<double, Dim>& hi) const {
  const std::size_t n = c_.p.n, b = c_.own_begin, e = c_.own_end, R = static_cast<std::size_t>(c_.domain->ranks());
  const std::size_t K = c_.bodies.size(), W = 2 * Dim, me = static_cast<std::size_t>(c_.domain->rank());
  std::vector<double> boxes(R * K * W);
  for (std::size_t k = 0; k < K; ++k) {
    const std::size_t b0 = std::clamp(c_.bodies[k].begin, b, e), b1 = std::clamp(c_.bodies[k].end, b, e);
    bounding_box<Dim>(c_.p.position.data(), n, b0, b1, lo, hi);  // none: lo > hi
    std::copy(lo.begin(), lo.end(), boxes.begin() + static_cast<std::ptrdiff_t>((me * K + k) * W));
    std::copy(hi.begin(), hi.end(), boxes.begin() + static_cast<std::ptrdiff_t>((me * K + k) * W + Dim));
  }
  std::vector<std::size_t> starts(R + 1);
  for (std::size_t r = 0; r <= R; ++r) starts[r] = r;
  c_.domain->gather(boxes.data(), K * W, starts, true);
  lo.fill(std::numeric_limits<double>::infinity());
  hi.fill(-std::numeric_limits<double>::infinity());
  for (std::size_t q = 0; q < R * K; ++q)
    for (int a = 0; a < Dim; ++a) {
      lo[a] = std::min(lo[a], boxes[q * W + a]);
      hi[a] = std::max(hi[a], boxes[q * W + Dim + a]);
    }
  return boxes;
}

template <int Dim>
void Simulation<Dim>::exchange_contact() {
  PhaseTimer timer(c_.times.exchange);
  FieldRef fields[] = {{c_.p.position.data(), Dim}, {c_.p.velocity.data(), Dim}};
  c_.domain->exchange_route(Route::Contact, 0, fields, 2);
}

template <int Dim>
void Simulation<Dim>::exchange_motion() {
  PhaseTimer timer(c_.times.exchange);
  FieldRef fields[3] = {{c_.p.position.data(), Dim}, {c_.p.velocity.data(), Dim}};
  int count = 2;
  with_scheme([&](auto& s) {  // updated-Lagrangian: the step's volumes, stored by the opening kick
    if constexpr (std::decay_t<decltype(s)>::kStepVolumes) fields[count++] = {s.volumes(), 1};
  });
  c_.domain->exchange(0, fields, count);
}

template <int Dim>
void Simulation<Dim>::reduce_motion(MotionStats& m) const {
  double v[4] = {m.max_signal_speed, m.max_acceleration2, m.max_speed_ratio, m.finite ? 0.0 : 1.0};
  c_.domain->max(v, 4);
  m = MotionStats{v[0], v[1], v[2], v[3] == 0.0};
}

template <int Dim>
void Simulation<Dim>::gather(bool everyone) {
  if (!c_.domain) return;
  const std::vector<std::size_t>& cuts = c_.domain->cuts();
  const std::size_t N = c_.p.n;
  auto field = [&](std::vector<double>& f, int components) {
    if (f.size() != static_cast<std::size_t>(components) * N) return;  // an empty optional array
    for (int a = 0; a < components; ++a) c_.domain->gather(f.data() + static_cast<std::size_t>(a) * N, 1, cuts, everyone);
  };
  c_.p.for_each_field([&](const char*, std::vector<double>& f, int components) { field(f, components); });
  field(c_.tau_B, Dim * Dim);
  field(c_.art_stress, Dim * Dim);  // updated-Lagrangian (empty otherwise)
  field(c_.visc_factor, 1);
  field(prescribed_power_, 1);
  contact_.gather(*c_.domain, N, everyone);
  with_scheme([&](auto& s) { s.gather(c_, everyone); });
}

// The positions at the last list build are read only by the rank that moved them (maybe_rebuild
// takes its own range), so they travel with a checkpoint only, not with every output.
template <int Dim>
void Simulation<Dim>::gather_for_checkpoint() {
  if (!c_.domain) return;
  gather(false);
  if (x_at_build_.size() != static_cast<std::size_t>(Dim) * c_.p.n) return;
  for (int a = 0; a < Dim; ++a)
    c_.domain->gather(x_at_build_.data() + static_cast<std::size_t>(a) * c_.p.n, 1, c_.domain->cuts(), false);
}

template void Simulation<2>::check_distributable() const;
template void Simulation<3>::check_distributable() const;
template void Simulation<2>::distribute(std::shared_ptr<Domain>);
template void Simulation<3>::distribute(std::shared_ptr<Domain>);
template void Simulation<2>::partition_ranks(const NeighbourList&);
template void Simulation<3>::partition_ranks(const NeighbourList&);
template void Simulation<2>::contact_route();
template void Simulation<3>::contact_route();
template void Simulation<2>::build_contact(double);
template void Simulation<3>::build_contact(double);
template std::vector<double> Simulation<2>::rank_body_boxes(std::array<double, 2>&, std::array<double, 2>&) const;
template std::vector<double> Simulation<3>::rank_body_boxes(std::array<double, 3>&, std::array<double, 3>&) const;
template void Simulation<2>::exchange_contact();
template void Simulation<3>::exchange_contact();
template void Simulation<2>::exchange_motion();
template void Simulation<3>::exchange_motion();
template void Simulation<2>::reduce_motion(MotionStats&) const;
template void Simulation<3>::reduce_motion(MotionStats&) const;
template void Simulation<2>::gather(bool);
template void Simulation<3>::gather(bool);
template void Simulation<2>::gather_for_checkpoint();
template void Simulation<3>::gather_for_checkpoint();

}  // namespace sphimpact

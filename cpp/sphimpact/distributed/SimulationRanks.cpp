// The driver's side of a run over several ranks (distributed/Domain.h): what it refuses, handing it
// a domain, the exchange of positions and velocities after the drift, the contact candidates (listed
// from every rank's positions, their x and v then received from their owners each evaluation), the
// time step's maxima over ranks, and the gather before output. No MPI here: the domain's
// implementation has it.
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "sphimpact/distributed/Domain.h"
#include "sphimpact/distributed/Partition.h"
#include "sphimpact/solver/Simulation.h"

namespace sphimpact {
using namespace detail;

// What a run over several ranks does not take yet, in one line each (checked again at the set-up,
// after every body was added).
template <int Dim>
void Simulation<Dim>::check_distributable() const {
  if (!domain_ || domain_->ranks() < 1) return;
  auto refuse = [](const std::string& what) { throw std::invalid_argument("ranks > 1: " + what + " is not distributed yet"); };
  if (!c_.total_lagrangian()) refuse("the updated-Lagrangian scheme (formulation='updated')");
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
  if (keeps_current_list()) contact_route();
}

// Each rank's contact candidates owned elsewhere are its contact ghosts: the list is the same on
// every rank and symmetric, so the family's plan applies to it as it is.
template <int Dim>
void Simulation<Dim>::contact_route() {
  if (contact_.list().offset.size() != c_.p.n + 1) return;  // not listed yet (a resumed run): set at its build
  domain_->set_route(Route::Contact, distributed::ghost_plan(contact_.list(), domain_->cuts(), domain_->rank()), c_.p.n);
}

template <int Dim>
void Simulation<Dim>::build_contact(double skin) {
  if (c_.domain) {  // the candidates from every rank's current positions, the same list on each
    PhaseTimer timer(c_.times.exchange);
    for (int a = 0; a < Dim; ++a) c_.domain->gather(c_.p.position.data() + static_cast<std::size_t>(a) * c_.p.n, 1, c_.domain->cuts(), true);
  }
  contact_.build(c_, skin, bond_lookup());
  if (c_.domain) contact_route();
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
  FieldRef fields[] = {{c_.p.position.data(), Dim}, {c_.p.velocity.data(), Dim}};
  c_.domain->exchange(0, fields, 2);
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
  field(c_.visc_factor, 1);
  field(prescribed_power_, 1);
  with_scheme([&](auto& s) {
    if constexpr (std::is_same_v<std::decay_t<decltype(s)>, TotalLagrangian<Dim>>) s.gather(c_, everyone);
  });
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
template void Simulation<2>::exchange_contact();
template void Simulation<3>::exchange_contact();
template void Simulation<2>::exchange_motion();
template void Simulation<3>::exchange_motion();
template void Simulation<2>::reduce_motion(MotionStats&) const;
template void Simulation<3>::reduce_motion(MotionStats&) const;
template void Simulation<2>::gather(bool);
template void Simulation<3>::gather(bool);

}  // namespace sphimpact

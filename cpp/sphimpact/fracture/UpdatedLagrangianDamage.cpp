// Pair damage of the updated-Lagrangian scheme: the pseudo-spring model as the founding group
// wrote it (Chakraborty & Shaw 2013). A fracturing body's bonds are its neighbour pairs at the start
// of the run; pairs that become neighbours later are never cohesive (f = 0: they meet only in the
// compression-only contact). Each bond's damage D never decreases and f_ij = 1 - D_ij scales every
// pair term of both passes (B and L, stress, viscosity, artificial stress). Once per step, from the
// state at its end, the same as the total-Lagrangian pass (TotalLagrangianDamage.cpp) on the bonds the current
// list holds: onset and cohesive softening (BondLaw.h), the fracture work, degenerate families
// broken, the per-particle outputs; where bonds changed the passes run again (no time passing) so
// that the next opening kick pushes with the forces of the new f. A bond whose ends left each
// other's support is broken (it no longer interacts). Bonds are kept by id pair, so re-sorting the
// storage never mixes them; every bond is written by its owner (the lower index) only.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "sphimpact/fracture/BondLaw.h"
#include "sphimpact/fracture/FailedPoints.h"
#include "sphimpact/solver/FieldAccess.h"
#include "sphimpact/solver/updated_lagrangian/UpdatedLagrangian.h"

namespace sphimpact {
using namespace detail;

template <int Dim>
void UpdatedLagrangian<Dim>::start_bonds(const SolverContext<Dim>& c, const PairFactors& factors) {
  bonds_started_ = true;
  bond_ends_ = BondEnds{};
  std::vector<double> damage, break_length;
  std::vector<std::size_t> ends;  // the bonds' two ends, by storage index now
  const ParticleStore<Dim>& p = c.p;
  const std::size_t N = p.n;
  const double support = c.support_radius();
  for (std::size_t i = 0; i < N; ++i) {
    if (!c.bodies[p.body[i]].material.failure.active()) continue;
    for (std::size_t q = list_.offset[i]; q < list_.offset[i + 1]; ++q) {
      const std::size_t j = list_.index[q];
      if (j < i) continue;
      const double r = (load_vec<Dim>(p.position, N, i) - load_vec<Dim>(p.position, N, j)).norm();
      if (!(r < support)) continue;
      const auto b = static_cast<std::uint32_t>(bond_ends_.id_a.size());
      bond_ends_.index.emplace(PairFactors::key(p.id[i], p.id[j]), b);
      bond_ends_.id_a.push_back(p.id[i]);
      bond_ends_.id_b.push_back(p.id[j]);
      bond_ends_.length.push_back(r);
      ends.push_back(i);
      ends.push_back(j);
      const double d = 1.0 - factors.get(p.id[i], p.id[j]);
      damage.push_back(d);
      break_length.push_back(d >= 1.0 ? r : 0.0);
    }
  }
  bonds_.start(c.fracturing(), bond_ends_.id_a.size(), N);
  bonds_.damage = std::move(damage);
  bonds_.break_length = std::move(break_length);
  bonds_.set_crack_areas<Dim>(
      N, [&](std::size_t b, std::size_t& i, std::size_t& j) { i = ends[2 * b]; j = ends[2 * b + 1]; },
      [&](std::size_t i) { return p.mass[i] / c.bodies[p.body[i]].material.density; },
      [&](std::size_t b) { return bond_ends_.length[b]; });
}

template <int Dim>
void UpdatedLagrangian<Dim>::expand_factors(SolverContext<Dim>& c, const PairFactors& factors) {
  const std::int64_t* ids = c.p.id.data();
  factors.expand(list_, ids, pair_f_);
  if (!bonds_.fracturing()) return;
  const ParticleStore<Dim>& p = c.p;
  const std::size_t N = p.n;
  entry_bond_.assign(list_.size(), -1);
  std::vector<std::uint8_t> listed(bonds_.size(), 0);
  for (std::size_t i = 0; i < N; ++i) {
    if (!c.bodies[p.body[i]].material.failure.active()) continue;
    for (std::size_t q = list_.offset[i]; q < list_.offset[i + 1]; ++q) {
      const auto it = bond_ends_.index.find(PairFactors::key(ids[i], ids[list_.index[q]]));
      if (it == bond_ends_.index.end()) {
        pair_f_[q] = 0.0;  // became neighbours in the run: never cohesive
        continue;
      }
      entry_bond_[q] = it->second;
      listed[it->second] = 1;
      pair_f_[q] = 1.0 - bonds_.damage[it->second];
    }
  }
  // A bond whose ends are no longer within the list's radius of each other interacts no more.
  const double support = c.support_radius();
  for (std::size_t b = 0; b < listed.size(); ++b)
    if (!listed[b] && bonds_.damage[b] < 1.0) {
      bonds_.damage[b] = 1.0;
      bonds_.break_length[b] = support;
    }
  damage_outputs(c);
}

template <int Dim>
std::size_t UpdatedLagrangian<Dim>::bond_of(const SolverContext<Dim>& c, std::size_t i, std::size_t j) const {
  const auto it = bond_ends_.index.find(PairFactors::key(c.p.id[i], c.p.id[j]));
  return it == bond_ends_.index.end() ? npos : it->second;
}

template <int Dim>
void UpdatedLagrangian<Dim>::merge_factor(SolverContext<Dim>& c, std::int64_t id_a, std::int64_t id_b, double f) {
  const auto it = bond_ends_.index.find(PairFactors::key(id_a, id_b));
  if (it == bond_ends_.index.end()) return;  // not a bond: already without cohesion
  double& d = bonds_.damage[it->second];
  d = std::max(d, 1.0 - f);
  if (d >= 1.0 && bonds_.break_length[it->second] == 0.0) bonds_.break_length[it->second] = bond_ends_.length[it->second];
  damage_outputs(c);
}

template <int Dim>
void UpdatedLagrangian<Dim>::set_bond(std::size_t q, std::size_t b, double d) {
  bonds_.damage[b] = d;
  pair_f_[q] = 1.0 - d;
  bonds_.changed[b] = 1;
}

template <int Dim>
bool UpdatedLagrangian<Dim>::damage(SolverContext<Dim>& c, double dt) {
  if (!bonds_.fracturing() || !(dt > 0.0)) return false;
  PhaseTimer timer(c.times.damage);
  ParticleStore<Dim>& p = c.p;
  const std::size_t N = p.n;
  const std::int64_t NN = static_cast<std::int64_t>(N);
  bonds_.clear_changed();
  std::vector<double>& point_indicator = bonds_.point_indicator;
  particle_failure_inputs(c, dt, point_indicator);
  const double h = c.opt.h();
  bool changed = false;
  with_kernel<Dim>(c.opt.kernel, [&](auto kernel) {
#pragma omp parallel for schedule(static) reduction(|| : changed)
    for (std::int64_t ii = 0; ii < NN; ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      const FailureParameters& f = c.bodies[p.body[i]].material.failure;
      double power = 0.0;
      if (f.active()) {
        const Vec<Dim> xi = load_vec<Dim>(p.position, N, i), vi = load_vec<Dim>(p.velocity, N, i);
        const Mat<Dim> Pi = load_mat<Dim>(c.tau_B, N, i);
        for (std::size_t q = list_.offset[i]; q < list_.offset[i + 1]; ++q) {
          const std::size_t j = list_.index[q];
          const std::int64_t b = entry_bond_[q];
          if (j < i || b < 0 || bonds_.damage[b] >= 1.0) continue;
          const bool softening = bonds_.onset_length[b] > 0.0;
          if (!bond_may_fail(f, softening, point_indicator[i], point_indicator[j]) || !bond_can_fail(p, i, j)) continue;
          const Vec<Dim> xij = xi - load_vec<Dim>(p.position, N, j);
          const double r = xij.norm();
          const auto onset_force = [&] {  // the pair's stress force along the bond, as the force pass has it
            if (!(r > 0.0)) return 0.0;
            const Vec<Dim> gradW = (pair_f_[q] * kernel.dW(r, h) / r) * xij;
            const Vec<Dim> force = (volume_[i] * volume_[j]) * ((Pi + load_mat<Dim>(c.tau_B, N, j)) * gradW);
            return std::abs(force.dot(xij)) / r;
          };
          const double d = detail::bond_damage(f, p, i, j, xij, bond_ends_.length[b], Vec<Dim>(Vec<Dim>::Zero()),
                                               bonds_.state(static_cast<std::size_t>(b)), onset_force);
          if (d == bonds_.damage[b]) continue;
          if (softening && r > 0.0) {  // cohesive work, as in TotalLagrangianDamage.cpp: the pair's stress force
            const Vec<Dim> gradW = (pair_f_[q] * kernel.dW(r, h) / r) * xij;
            const double bond_power = Bonds::cohesive_power<Dim>(volume_[i] * volume_[j], Pi, load_mat<Dim>(c.tau_B, N, j),
                                                                 gradW, vi - load_vec<Dim>(p.velocity, N, j));
            power += bond_power;
            bonds_.work[static_cast<std::size_t>(b)] += dt * bond_power;
          }
          if (d >= 1.0) bonds_.break_length[b] = r;
          set_bond(q, static_cast<std::size_t>(b), d);
          // The same pair's entry in j's row.
          for (std::size_t k = list_.offset[j]; k < list_.offset[j + 1]; ++k)
            if (list_.index[k] == i) pair_f_[k] = 1.0 - d;
          changed = true;
        }
      }
      bonds_.fracture_power[i] = power;
    }
  });
  bonds_.add_fracture_work(dt);

  // Breaks particle i's remaining bonds (both entries of each), flagging them changed.
  const auto break_row = [&](std::size_t i) {
    for (std::size_t q = list_.offset[i]; q < list_.offset[i + 1]; ++q) {
      const std::int64_t b = entry_bond_[q];
      if (b < 0 || bonds_.damage[b] >= 1.0) continue;
      const std::size_t j = list_.index[q];
      bonds_.break_length[b] = (load_vec<Dim>(p.position, N, i) - load_vec<Dim>(p.position, N, j)).norm();
      set_bond(q, static_cast<std::size_t>(b), 1.0);
      for (std::size_t k = list_.offset[j]; k < list_.offset[j + 1]; ++k)
        if (list_.index[k] == i) pair_f_[k] = 0.0;
    }
  };
  // Points whose state ran away fail (as in TotalLagrangianDamage.cpp).
  for (const std::size_t i : runaway_points(c)) {
    break_row(i);
    changed = true;
  }
  if (!changed) return false;

  // Degenerate families (as in TotalLagrangianDamage.cpp), on the current configuration's moment matrix.
  const double min_det = std::pow(c.opt.correction_threshold, Dim);
  with_kernel<Dim>(c.opt.kernel, [&](auto kernel) {
    break_degenerate_families(
        N, bonds_.degenerate,
        [&](std::size_t i) {
          for (std::size_t q = list_.offset[i]; q < list_.offset[i + 1]; ++q)
            if (entry_bond_[q] >= 0 && bonds_.changed[entry_bond_[q]]) return true;
          return false;
        },
        [&](std::size_t i) {
          bool intact = false;  // any bond left?
          for (std::size_t q = list_.offset[i]; q < list_.offset[i + 1] && !intact; ++q)
            intact = entry_bond_[q] >= 0 && bonds_.damage[entry_bond_[q]] < 1.0;
          if (!intact) return false;
          Mat<Dim> Km = Mat<Dim>::Zero();
          const Vec<Dim> xi = load_vec<Dim>(p.position, N, i);
          for (std::size_t q = list_.offset[i]; q < list_.offset[i + 1]; ++q) {
            const std::size_t j = list_.index[q];
            const Vec<Dim> xji = load_vec<Dim>(p.position, N, j) - xi;
            const double r = xji.norm();
            if (!(r > 0.0) || !(r < kernel.support() * h)) continue;
            Km.noalias() += (pair_f_[q] * p.mass[j] / p.density[j] * xji) * ((-kernel.dW(r, h) / r) * xji).transpose();
          }
          const double det = Km.determinant();
          return !(std::isfinite(det) && det > min_det);
        },
        [&] { bonds_.clear_changed(); }, break_row);
  });
  damage_outputs(c);
  return true;
}

template <int Dim>
void UpdatedLagrangian<Dim>::damage_outputs(SolverContext<Dim>& c) {
  ParticleStore<Dim>& p = c.p;
  std::vector<std::int64_t> row(static_cast<std::size_t>(p.next_id), -1);
  for (std::size_t i = 0; i < p.n; ++i) row[static_cast<std::size_t>(p.id[i])] = static_cast<std::int64_t>(i);
  std::fill(p.damage.begin(), p.damage.end(), 0.0);
  std::fill(p.broken_bonds.begin(), p.broken_bonds.end(), 0.0);
  std::vector<double> family(p.n, 0.0);
  std::size_t broken = 0;
  for (std::size_t b = 0; b < bonds_.size(); ++b) {
    const double d = bonds_.damage[b];
    for (std::int64_t id : {bond_ends_.id_a[b], bond_ends_.id_b[b]}) {
      const std::size_t i = static_cast<std::size_t>(row[static_cast<std::size_t>(id)]);
      p.damage[i] = std::max(p.damage[i], d);
      p.broken_bonds[i] += d >= 1.0 ? 1.0 : 0.0;
      family[i] += 1.0;
    }
    broken += d >= 1.0 ? 1 : 0;
  }
  bonds_.set_broken(broken);
  // No bond left: no cohesive neighbour, no stress (FailedPoints.h).
  for (std::size_t i = 0; i < p.n; ++i)
    if (p.failed[i] == 0.0 && p.broken_bonds[i] == family[i] && c.bodies[p.body[i]].material.failure.active())
      fail_point(c, i);
}

template void UpdatedLagrangian<2>::start_bonds(const SolverContext<2>&, const PairFactors&);
template void UpdatedLagrangian<3>::start_bonds(const SolverContext<3>&, const PairFactors&);
template void UpdatedLagrangian<2>::expand_factors(SolverContext<2>&, const PairFactors&);
template void UpdatedLagrangian<3>::expand_factors(SolverContext<3>&, const PairFactors&);
template std::size_t UpdatedLagrangian<2>::bond_of(const SolverContext<2>&, std::size_t, std::size_t) const;
template std::size_t UpdatedLagrangian<3>::bond_of(const SolverContext<3>&, std::size_t, std::size_t) const;
template void UpdatedLagrangian<2>::merge_factor(SolverContext<2>&, std::int64_t, std::int64_t, double);
template void UpdatedLagrangian<3>::merge_factor(SolverContext<3>&, std::int64_t, std::int64_t, double);
template bool UpdatedLagrangian<2>::damage(SolverContext<2>&, double);
template bool UpdatedLagrangian<3>::damage(SolverContext<3>&, double);

}  // namespace sphimpact

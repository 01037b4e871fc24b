// Pair damage of the total-Lagrangian scheme (the pseudo-spring model of Chakraborty & Shaw 2013):
// a body's bonds are its reference pairs, each with a damage D_ij in [0, 1] that never decreases,
// and f_ij = 1 - D_ij scales every pair term (F, Fdot and B0; stress, viscosity and hourglass
// forces). Once per step, from the state at its end:
//   1. Johnson-Cook damage of the particles, sum d eps_p / eps_f; where a body has a nonlocal
//      radius, the state its bonds' onset reads averaged over it (NonlocalFailure.h);
//   2. each bond, by its owner: onset by its criterion and cohesive softening (BondLaw.h). The
//      work its stress force does on its ends while it opens further is the fracture work (a part
//      of the internal energy, as plastic work is);
//   3. B0 of every particle with a changed bond, from its f-weighted family. A family that no
//      longer spans the plane (or space) cannot give a deformation gradient: its remaining bonds
//      break too, and the particle is debris;
//   4. the per-particle outputs (largest damage of its bonds, broken bonds); a particle whose bonds
//      are all broken, or whose state ran away (its bonds then cut), fails (FailedPoints.h).
// Every bond is written by its owner only and every particle by its own iteration; the degenerate
// families of step 3 are broken in a serial loop in index order: the same bits for any number of
// threads.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "sphimpact/fracture/BondLaw.h"
#include "sphimpact/fracture/FailedPoints.h"
#include "sphimpact/solver/FieldAccess.h"
#include "sphimpact/solver/MaterialPass.h"
#include "sphimpact/solver/total_lagrangian/TLGradient.h"
#include "sphimpact/solver/total_lagrangian/TotalLagrangian.h"

namespace sphimpact {
using namespace detail;

template <int Dim>
void TotalLagrangian<Dim>::start_damage(SolverContext<Dim>& c) {
  bonds_.start(c.fracturing(), pairs_.pairs(), c.p.n);
  nonlocal_.setup(c);
  if (!bonds_.fracturing()) return;
  double* const D = bonds_.damage.data();
  const std::size_t N = c.p.n;
  const NeighbourList& list = pairs_.list();
  for (std::size_t i = 0; i < N; ++i)  // pairs cut from outside are broken bonds
    for (std::size_t q = pairs_.split(i); q < list.offset[i + 1]; ++q) {
      const std::size_t u = pairs_.entry_pairs()[q];
      D[u] = 1.0 - pairs_.factor(u);
    }
  start_cut_contacts(c);
  std::vector<std::uint32_t> owner(pairs_.pairs()), partner(pairs_.pairs());
  for (std::size_t i = 0; i < N; ++i)
    for (std::size_t q = pairs_.split(i); q < list.offset[i + 1]; ++q) {
      owner[pairs_.entry_pairs()[q]] = static_cast<std::uint32_t>(i);
      partner[pairs_.entry_pairs()[q]] = list.index[q];
    }
  bonds_.set_crack_areas<Dim>(
      N, [&](std::size_t u, std::size_t& i, std::size_t& j) { i = owner[u]; j = partner[u]; },
      [&](std::size_t i) { return c.p.mass[i] / c.bodies[c.p.body[i]].material.density; },
      [&](std::size_t u) {
        return (load_vec<Dim>(c.p.reference_position, N, owner[u]) -
                load_vec<Dim>(c.p.reference_position, N, partner[u])).norm();
      });
  damage_outputs(c);
}

// A pair cut from outside (at the set-up or later) keeps a compression-only contact from the length
// it has when cut, as a bond that breaks in the run does, rather than none.
template <int Dim>
void TotalLagrangian<Dim>::start_cut_contacts(SolverContext<Dim>& c) {
  const std::size_t N = c.p.n;
  const NeighbourList& list = pairs_.list();
  for (std::size_t i = 0; i < N; ++i)
    for (std::size_t q = pairs_.split(i); q < list.offset[i + 1]; ++q) {
      const std::size_t u = pairs_.entry_pairs()[q];
      if (bonds_.damage[u] >= 1.0 && bonds_.break_length[u] == 0.0)
        bonds_.break_length[u] =
            (load_vec<Dim>(c.p.position, N, i) - load_vec<Dim>(c.p.position, N, list.index[q])).norm();
    }
}

template <int Dim>
bool TotalLagrangian<Dim>::damage(SolverContext<Dim>& c, double dt) {
  if (!bonds_.fracturing() || !(dt > 0.0)) return false;
  PhaseTimer timer(c.times.damage);
  ParticleStore<Dim>& p = c.p;
  const std::size_t N = p.n;
  const NeighbourList& list = pairs_.list();
  const std::vector<std::uint32_t>& pair_of = pairs_.entry_pairs();
  double* const D = bonds_.damage.data();
  const double* const onset_length = bonds_.onset_length.data();
  double* const break_length = bonds_.break_length.data();
  std::vector<std::uint8_t>& bond_changed = bonds_.changed;
  std::vector<double>& point_indicator = bonds_.point_indicator;
  bonds_.clear_changed();

  // 1. Per particle: Johnson-Cook damage and the bound of its bonds' indicators.
  particle_failure_inputs(c, dt, point_indicator);
  if (c.domain) exchange_fracture_inputs(c);  // on ranks: the ghost ends' state, from their owners
  if (nonlocal_.active()) nonlocal_.update(c, point_indicator, list);
  const NonlocalFailure<Dim>* const nonlocal = nonlocal_.active() ? &nonlocal_ : nullptr;

  // 2. Each bond by its owner (on ranks: the bonds this rank owns).
  bool changed = false;
#pragma omp parallel for schedule(static) reduction(|| : changed)
  for (std::int64_t ii = static_cast<std::int64_t>(c.owned_begin()); ii < static_cast<std::int64_t>(c.owned_end()); ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    const FailureParameters& f = c.bodies[p.body[i]].material.failure;
    double power = 0.0;
    if (f.active()) {
      const Vec<Dim> xi = load_vec<Dim>(p.position, N, i), vi = load_vec<Dim>(p.velocity, N, i);
      const Vec<Dim> Xi = load_vec<Dim>(p.reference_position, N, i);
      const Mat<Dim> PBi = load_mat<Dim>(c.tau_B, N, i);
      for (std::size_t q = pairs_.split(i); q < list.offset[i + 1]; ++q) {
        const std::size_t j = list.index[q];
        const std::size_t u = pair_of[q];
        const bool softening = onset_length[u] > 0.0;
        if (D[u] >= 1.0 || !bond_may_fail(f, softening, point_indicator[i], point_indicator[j]) ||
            !bond_can_fail(p, i, j))
          continue;
        const Vec<Dim> xij = xi - load_vec<Dim>(p.position, N, j);
        const Vec<Dim> Xij = Xi - load_vec<Dim>(p.reference_position, N, j);
        // The pair's stress force along the bond, as the force pass has it (sets the softening width).
        const auto onset_force = [&] {
          const Vec<Dim> force = (pairs_.factor(u) * ref_volume_[i] * ref_volume_[j]) *
                                 ((PBi + load_mat<Dim>(c.tau_B, N, j)) * pairs_.gradient(p.reference_position, i, j, u));
          const double r = xij.norm();
          return r > 0.0 ? std::abs(force.dot(xij)) / r : 0.0;
        };
        const double d = bond_damage(f, p, i, j, xij, Xij.norm(), Xij, bonds_.state(u), onset_force, nonlocal);
        if (d == D[u]) continue;
        if (softening) {
          // Opening further: the power its stress force takes from its ends is cohesive work (not
          // while the crack stands or closes, when a part-damaged bond only passes elastic waves).
          const Vec<Dim> g = pairs_.gradient(p.reference_position, i, j, u);
          const double bond_power = Bonds::cohesive_power<Dim>(pairs_.factor(u) * ref_volume_[i] * ref_volume_[j], PBi,
                                                               load_mat<Dim>(c.tau_B, N, j), g,
                                                               vi - load_vec<Dim>(p.velocity, N, j));
          power += bond_power;
          bonds_.work[u] += dt * bond_power;
        }
        D[u] = d;
        if (d >= 1.0) break_length[u] = xij.norm();
        pairs_.set_factor(u, 1.0 - d);
        bond_changed[u] = 1;
        changed = true;
      }
    }
    bonds_.fracture_power[i] = power;
  }
  // The cohesive work over fixed blocks up a fixed tree (BlockSums.h): the same bits on any ranks.
  const double* const fp = bonds_.fracture_power.data();
  double power = 0.0;
  fracture_sum_.sum(c.domain, N, 1, [fp](std::size_t i, double* s) { s[0] += fp[i]; }, &power);
  bonds_.add_fracture_work(dt, power);

  // Breaks particle i's remaining bonds, flagging them changed.
  const auto break_row = [&](std::size_t i) {
    for (std::size_t q = list.offset[i]; q < list.offset[i + 1]; ++q) {
      const std::size_t u = pair_of[q];
      if (D[u] >= 1.0) continue;
      D[u] = 1.0;
      break_length[u] = (load_vec<Dim>(p.position, N, i) - load_vec<Dim>(p.position, N, list.index[q])).norm();
      pairs_.set_factor(u, 0.0);
      bond_changed[u] = 1;
    }
  };
  // A point whose state ran away fails: its remaining bonds break (serially, in index order), and
  // it is marked failed with the others whose bonds are all broken (damage_outputs).
  if (c.domain) {  // on ranks: its mark to its bonds' owners, who break and ship them
    const std::vector<std::size_t> runaway = runaway_points(c);
    double any[2] = {changed ? 1.0 : 0.0, runaway.empty() ? 0.0 : 1.0};
    c.domain->max(any, 2);
    if (any[1] != 0.0) {
      for (const std::size_t i : runaway) marks_[i] = 1.0;
      FieldRef marks[] = {{marks_.data(), 1}};
      c.domain->exchange(3, marks, 1);
      break_marked_rows(c, marks_);
      for (const std::size_t i : runaway) marks_[i] = 0.0;
    }
    if (any[0] == 0.0 && any[1] == 0.0) return false;
    row_changed_.assign(N, 0);
    ship_pairs(c, true);
    break_degenerate_on_ranks(c);  // step 3 over ranks
    mark_received_rows(row_changed_);
    pairs_.rows_not_unit(row_changed_);
    damage_outputs(c, &row_changed_);
    return true;
  }
  for (const std::size_t i : runaway_points(c)) {
    break_row(i);
    changed = true;
  }
  if (!changed) return false;

  // 3. B0 of the particles whose bonds changed; a degenerate family breaks its remaining bonds,
  //    which changes its neighbours' families in turn: repeated until none is left.
  row_changed_.assign(N, 0);
  break_degenerate_families(
      N, bonds_.degenerate,
      [&](std::size_t i) {
        for (std::size_t q = list.offset[i]; q < list.offset[i + 1]; ++q)
          if (bond_changed[pair_of[q]]) return true;
        return false;
      },
      [&](std::size_t i) {
        row_changed_[i] = 1;
        return changed_family_degenerate(c, i);
      },
      [&] { bonds_.clear_changed(); }, break_row);
  pairs_.rows_not_unit(row_changed_);  // a changed bond's f is below 1 for good
  damage_outputs(c, &row_changed_);
  return true;
}

template <int Dim>
void TotalLagrangian<Dim>::reforce(SolverContext<Dim>& c) {
  ParticleStore<Dim>& p = c.p;
  const std::size_t N = p.n;
  const bool identity = c.identity_correction();
  with_geometry<Dim>(c.opt.geometry, [&](auto geometry) {
    with_gradient(c, [&](const auto& gradient) {
#pragma omp parallel for schedule(static)
      for (std::int64_t ii = static_cast<std::int64_t>(c.owned_begin()); ii < static_cast<std::int64_t>(c.owned_end()); ++ii) {
        const std::size_t i = static_cast<std::size_t>(ii);
        if (!row_changed_[i]) continue;
        gradient(i);
        const Mat<Dim> sigma = load_sym<Dim>(p.deviatoric_stress, N, i).template topLeftCorner<Dim, Dim>() -
                               p.pressure[i] * Mat<Dim>::Identity();
        store_mat<Dim>(c.tau_B, N, i, piola_input<Dim>(p, i, Mat<Dim>(p.thickness_ratio[i] * sigma), identity, geometry));
      }
    });
  });
  if (c.domain) exchange_inputs(c);  // the ghosts' new inputs, as after the material pass
  forces(c, 0.0);  // no time passes: no viscous heat, and the hourglass work is not summed
}

template <int Dim>
void TotalLagrangian<Dim>::damage_outputs(SolverContext<Dim>& c, const std::vector<std::uint8_t>* rows) {
  ParticleStore<Dim>& p = c.p;
  const NeighbourList& list = pairs_.list();
  const std::vector<std::uint32_t>& pair_of = pairs_.entry_pairs();
  const double* const D = bonds_.damage.data();
  double ends = 0.0;  // each broken bond counted at both ends: whole numbers, exact in any order
#pragma omp parallel for schedule(static) reduction(+ : ends)
  for (std::int64_t ii = static_cast<std::int64_t>(c.owned_begin()); ii < static_cast<std::int64_t>(c.owned_end()); ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    if (!rows || (*rows)[i]) {
      double largest = 0.0, broken = 0.0;
      for (std::size_t q = list.offset[i]; q < list.offset[i + 1]; ++q) {
        const double d = D[pair_of[q]];
        largest = std::max(largest, d);
        broken += d >= 1.0 ? 1.0 : 0.0;
      }
      p.damage[i] = largest;
      p.broken_bonds[i] = broken;
      // No bond left: no deformation gradient, no stress (FailedPoints.h).
      const std::size_t family = list.offset[i + 1] - list.offset[i];
      if (p.failed[i] == 0.0 && broken == static_cast<double>(family) && c.bodies[p.body[i]].material.failure.active())
        fail_point(c, i);
    }
    ends += p.broken_bonds[i];
  }
  if (c.domain) {  // every rank's count (whole numbers: exact)
    const double* const broken = p.broken_bonds.data();
    fracture_sum_.sum(c.domain, p.n, 1, [broken](std::size_t i, double* s) { s[0] += broken[i]; }, &ends);
  }
  bonds_.set_broken(static_cast<std::size_t>(std::llround(0.5 * ends)));
}

template void TotalLagrangian<2>::start_damage(SolverContext<2>&);
template void TotalLagrangian<3>::start_damage(SolverContext<3>&);
template bool TotalLagrangian<2>::damage(SolverContext<2>&, double);
template bool TotalLagrangian<3>::damage(SolverContext<3>&, double);
template void TotalLagrangian<2>::reforce(SolverContext<2>&);
template void TotalLagrangian<3>::reforce(SolverContext<3>&);
template void TotalLagrangian<2>::damage_outputs(SolverContext<2>&, const std::vector<std::uint8_t>*);
template void TotalLagrangian<3>::damage_outputs(SolverContext<3>&, const std::vector<std::uint8_t>*);

}  // namespace sphimpact

#pragma once
// Failed material points (internal to the solver), handled inside the step for both schemes. A
// point fails when all its bonds are broken (a family that no longer spans, or in TL no longer
// carries the point's deformation, breaks its last ones: BondLaw.h,
// TotalLagrangian::changed_family_degenerate) or when its state runs away: its sound speed above
// erosion_sound_speed_ratio times its material's longitudinal speed, its remaining bonds then cut.
// A failed point carries no stress for good: the material pass holds its deviator, pressure and
// sound speed at zero and its force input at zero, so it is mass in contact only (broken bonds keep
// a compression-only contact, other bodies meet it in the contact pass). Its momentum and kinetic
// energy stay in the balance; its internal energy stays as it was (the elastic energy it held is
// kept there, as heat); with no sound speed it no longer sets the time step, and the speed-limit
// check passes it by.
#include <algorithm>
#include <cstddef>
#include <vector>

#include "sphimpact/solver/FieldAccess.h"
#include "sphimpact/solver/SolverContext.h"

namespace sphimpact::detail {

// The state a failed point holds (no stress, no rates), written by its own iteration only.
template <int Dim>
SPHIMPACT_INLINE inline void hold_failed_point(SolverContext<Dim>& c, std::size_t i) {
  ParticleStore<Dim>& p = c.p;
  const std::size_t N = p.n;
  for (int k = 0; k < ParticleStore<Dim>::kSym; ++k) p.deviatoric_stress[k * N + i] = 0.0;
  for (int k = 0; k < Dim * Dim; ++k) {
    p.velocity_gradient[k * N + i] = 0.0;
    c.tau_B[k * N + i] = 0.0;
    if (!c.art_stress.empty()) c.art_stress[k * N + i] = 0.0;
  }
  p.pressure[i] = p.sound_speed[i] = p.flow_stress[i] = p.plastic_strain_rate[i] = 0.0;
  if (!c.visc_factor.empty()) c.visc_factor[i] = 0.0;
}

// Marks point i failed and zeroes its stress state (hold_failed_point).
template <int Dim>
void fail_point(SolverContext<Dim>& c, std::size_t i) {
  c.p.failed[i] = 1.0;
  hold_failed_point(c, i);
}

// The points of bodies with an erosion_sound_speed_ratio, not yet failed, whose sound speed has run
// past it, in index order (on ranks: of its own particles).
template <int Dim>
std::vector<std::size_t> runaway_points(const SolverContext<Dim>& c) {
  std::vector<std::size_t> out;
  for (const Body& b : c.bodies) {
    const double ratio = b.material.failure.erosion_sound_speed_ratio;
    if (!b.material.failure.active() || !(ratio > 0.0)) continue;
    const double limit = ratio * b.material.longitudinal_speed();
    for (std::size_t i = std::max(b.begin, c.owned_begin()); i < std::min(b.end, c.owned_end()); ++i)  // ranks: its own
      if (c.p.failed[i] == 0.0 && c.p.sound_speed[i] > limit) out.push_back(i);
  }
  return out;
}

}  // namespace sphimpact::detail

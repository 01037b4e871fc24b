#pragma once
// The per-particle pieces of the kick-drift-kick step (internal to the solver): the kicks, the
// drift, and the motion maxima the next time step needs. Simulation::advance runs them in its
// own loops; the fused total-Lagrangian step runs the same functions inside its wavefront.
#include <algorithm>
#include <cmath>
#include <cstddef>

#include "sphimpact/particles/ParticleStore.h"
#include "sphimpact/solver/FieldAccess.h"

namespace sphimpact::detail {

// What the time step needs from the motion: max (c + |v|), max |a|^2, max |v| / (speed_limit c),
// and whether all of it was finite.
struct MotionStats {
  double max_signal_speed = 0.0, max_acceleration2 = 0.0, max_speed_ratio = 0.0;
  bool finite = true;
};

// Particle i's contribution to the MotionStats maxima (inside a max-reduction loop). Inline by
// force: called in the driver's loops inside the scheme's dispatch, g++ kept it out of line in 3D.
template <int Dim>
SPHIMPACT_INLINE inline void measure_point(const ParticleStore<Dim>& p, std::size_t i, double limit, double& smax,
                                           double& amax, double& over, bool& finite) {
  const std::size_t N = p.n;
  double v2 = 0.0, a2 = 0.0;
  for (int a = 0; a < Dim; ++a) {
    v2 += p.velocity[a * N + i] * p.velocity[a * N + i];
    a2 += p.acceleration[a * N + i] * p.acceleration[a * N + i];
  }
  const double v = std::sqrt(v2), c = p.sound_speed[i];
  finite = finite && std::isfinite(v + c) && std::isfinite(a2);
  smax = std::max(smax, c + v);
  amax = std::max(amax, a2);
  if (c > 0.0) over = std::max(over, v / (limit * c));  // a failed point has none (FailedPoints.h)
}

// Half a step's kick of particle i (free: v += half a; fixed: v = 0; prescribed: v = v_prescribed).
template <int Dim>
void kick_point(ParticleStore<Dim>& p, std::size_t i, double half) {
  const std::size_t N = p.n;
  const int k = p.kind[i];
  for (int a = 0; a < Dim; ++a) {
    double& v = p.velocity[a * N + i];
    if (k == static_cast<int>(ParticleKind::Free)) v += half * p.acceleration[a * N + i];
    else if (k == static_cast<int>(ParticleKind::Fixed)) v = 0.0;
    else v = p.prescribed_velocity[a * N + i];
  }
}

// The opening kick and the drift x += dt (v + xsph) of particle i.
template <int Dim>
void open_point(ParticleStore<Dim>& p, std::size_t i, double half, double dt) {
  const std::size_t N = p.n;
  kick_point(p, i, half);
  if (p.kind[i] == static_cast<int>(ParticleKind::Fixed)) return;
  for (int a = 0; a < Dim; ++a) p.position[a * N + i] += dt * (p.velocity[a * N + i] + p.xsph_velocity[a * N + i]);
}

}  // namespace sphimpact::detail
